#pragma once
// 3GPP reference tables: maximum PRBs per channel bandwidth (TS 38.101-1 V17.5.0, Release 17,
// Table 5.3.2-1 for FR1; TS 38.101-2 Release 17 Table 5.3.2-1 for 120 kHz in FR2) and the
// PDSCH/PUSCH MCS tables (TS 38.214 Release 17 Tables 5.1.3.1-1 and 5.1.3.1-2, unchanged since
// Release 15). Not tabled: 480/960 kHz (FR2-2) and the low-spectral-efficiency Table 5.1.3.1-3.
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/result.h"

namespace qocsim::network {

// Maximum transmission bandwidth N_RB for numerology mu (SCS 15 * 2^mu kHz) and a channel
// bandwidth in Hz. mu 0..2: FR1; mu 3: FR2 (120 kHz). An unlisted pair is an error that lists
// the bandwidths the SCS has.
core::Result<int> MaxPrbs(int mu, double bandwidth_hz);
// The channel bandwidths [Hz] that numerology mu has in the tables, ascending.
std::vector<double> ChannelBandwidths(int mu);

enum class McsTable { kQam64 = 1, kQam256 = 2 };  // Table 5.1.3.1-1 and 5.1.3.1-2
inline constexpr core::EnumName<McsTable> kMcsTableNames[] = {{McsTable::kQam64, "1"},
                                                              {McsTable::kQam256, "2"}};

struct Mcs {
  int index = 0;
  int qm = 2;               // modulation order (bits per symbol)
  double rate_x1024 = 120;  // target code rate R x 1024
  double rate() const { return rate_x1024 / 1024.0; }
  double spectral_efficiency() const { return qm * rate(); }
};

core::Result<Mcs> LookupMcs(McsTable table, int index);
int McsCount(McsTable table);
core::Result<McsTable> ParseMcsTable(int number);

}  // namespace qocsim::network
