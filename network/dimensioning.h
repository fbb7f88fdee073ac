#pragma once
// How many radio resources a robot fleet needs per control period, and whether it fits
// (MODEL.md §3). Two methods:
//  - rate (the paper's, TS 38.306 §4.1.2): PRBs = ceil(required rate / rate per PRB), with
//    rate per PRB = v Qm f R 12 / T_s (1 - OH), T_s = 1 ms / (14 * 2^mu). The PRBs of a period
//    may be spread over its slots.
//  - tbs (physical, TS 38.214 §5.1.3.2): the smallest n_PRB whose transport block in one slot
//    carries the packet (or 1/k of it, when a packet is split over k slots of its direction).
#include <string>
#include <vector>

#include "core/result.h"
#include "network/nr_tables.h"
#include "network/slot_grid.h"

namespace qocsim::network {

enum class DimensioningMethod { kRate, kTbs };

struct LinkConfig {
  McsTable mcs_table = McsTable::kQam64;
  int mcs = 7;
  double payload_bits = 640 * 8;  // per robot, per period, in each direction
  double header_bits = 0;         // protocol headers added to every packet
  int layers = 1;                 // v, 1..4
  double scaling = 1.0;           // f (rate) / S (tbs): 1, 0.5, 0.25
  double ul_overhead = 0.08;      // rate method OH (TS 38.306)
  double dl_overhead = 0.14;
  int ul_symbols = 14;            // tbs method: PUSCH symbols per slot
  int dl_symbols = 12;            // PDSCH symbols per slot (2 left for the PDCCH)
  int dmrs_re = 12;               // DM-RS REs per PRB
  int overhead_re = 0;            // N_oh per PRB
  int split_slots = 1;            // tbs method: a packet spread over this many slots, >= 1
};

struct DimensioningConfig {
  int robots = 80;
  double bandwidth_hz = 50e6;
  SlotGridConfig grid;            // mu, period, TDD pattern
  DimensioningMethod method = DimensioningMethod::kRate;
  LinkConfig link;
};

// One direction (UL or DL).
struct DirectionNeed {
  double prb_exact = 0.0;         // rate: required rate / rate per PRB; tbs: = prb_per_robot
  int prb_per_robot = 0;          // rate: per period; tbs: per slot allocation (0: does not fit)
  long long tbs_bits = 0;         // tbs: TBS of that allocation
  int robots_per_slot = 0;
  int slots_needed = 0;           // per period, for the whole fleet
  int slots_available = 0;        // full slots of this direction in one period
  int max_robots = 0;
};

struct Suggestion {
  std::string field;              // "robots", "bandwidth", "mcs", "period", "split_slots"
  std::string value;              // e.g. "100MHz", "<= 48"
  std::string detail;
};

struct DimensioningResult {
  int prb_capacity = 0;           // R: PRBs per slot for the bandwidth and SCS
  DirectionNeed ul, dl;
  int max_robots = 0;
  bool feasible = false;
  std::vector<Suggestion> suggestions;  // for an infeasible request: single changes that fit
};

core::Result<DimensioningResult> Dimension(const DimensioningConfig& config);

core::Result<DimensioningMethod> ParseDimensioningMethod(const std::string& text);
const char* ToString(DimensioningMethod method);

}  // namespace qocsim::network
