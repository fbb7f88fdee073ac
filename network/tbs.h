#pragma once
// Transport block size of one allocation (3GPP TS 38.214 Release 17 §5.1.3.2, unchanged since
// Release 15) and its LDPC code-block count (TS 38.212 Release 17 §5.2.2 segmentation, §6.2.2 /
// §7.2.2 base-graph choice). Deviation: one TB per allocation; no TB over several slots (the
// split method of network/dimensioning.h divides the packet instead).
#include <cstdint>

#include "core/result.h"

namespace qocsim::network {

struct TbsParams {
  int prbs = 1;                // n_PRB, >= 1
  int qm = 2;                  // modulation order: 1 (pi/2-BPSK), 2, 4, 6, 8
  double rate = 526.0 / 1024;  // target code rate R in (0, 1)
  int symbols = 14;            // N_symb^sh, 1..14
  int dmrs_re = 12;            // N_DMRS^PRB: DM-RS REs per PRB over the allocation
  int overhead_re = 0;         // N_oh^PRB: 0, 6, 12 or 18
  int layers = 1;              // v, 1..4
  double scaling = 1.0;        // S: 1, 0.5 or 0.25 (TS 38.214 Table 5.1.3.2-2)
};

struct TbsResult {
  std::int64_t tbs = 0;           // bits
  double n_info = 0.0;            // N_info
  double n_info_quantized = 0.0;  // N_info'
  int n_re = 0;                   // N_RE
  int code_blocks = 1;            // C
  int base_graph = 1;             // LDPC base graph 1 or 2
};

core::Result<TbsResult> ComputeTbs(const TbsParams& params);

// Smallest n_PRB (1..max_prbs) whose transport block carries `bits`; an error if none does.
core::Result<int> PrbsForBits(double bits, TbsParams params, int max_prbs);

}  // namespace qocsim::network
