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
  int ul_symbols = 14;  // tbs method: PUSCH symbols per slot
  int dl_symbols = 12;  // PDSCH symbols per slot (2 left for the PDCCH)
  int dmrs_re = 12;     // DM-RS REs per PRB
  int overhead_re = 0;  // N_oh per PRB
  int split_slots = 1;  // tbs method: a packet spread over this many slots, >= 1
};

struct DimensioningConfig {
  int robots = 80;
  double bandwidth_hz = 50e6;
  SlotGridConfig grid;  // mu, period, TDD pattern
  DimensioningMethod method = DimensioningMethod::kRate;
  LinkConfig link;
};

// One direction (UL or DL).
struct DirectionNeed {
  double prb_exact = 0.0;  // rate: required rate / rate per PRB; tbs: = prb_per_robot
  int prb_per_robot = 0;   // rate: per period; tbs: per slot allocation (0: does not fit)
  long long tbs_bits = 0;  // tbs: TBS of that allocation
  int robots_per_slot = 0;
  int slots_needed = 0;     // per period, for the whole fleet
  int slots_available = 0;  // full slots of this direction in one period
  int max_robots = 0;
};

struct Suggestion {
  std::string field;  // "robots", "bandwidth", "mcs", "period", "split_slots"
  std::string value;  // e.g. "100MHz", "<= 48"
  std::string detail;
};

struct DimensioningResult {
  int prb_capacity = 0;  // R: PRBs per slot for the bandwidth and SCS
  DirectionNeed ul, dl;
  int max_robots = 0;
  bool feasible = false;
  std::vector<Suggestion> suggestions;  // for an infeasible request: single changes that fit
};

core::Result<DimensioningResult> Dimension(const DimensioningConfig& config);

// One robot's link when its SINR picks the MCS: the highest MCS whose block error is at most
// `target_bler`, the PRBs it then needs, and its per-direction success probability 1 - BLER.
struct RobotLink {
  double sinr_db = 0.0;
  int mcs = 0;
  int prb_ul = 0, prb_dl = 0;
  double q_ul = 1.0, q_dl = 1.0;
};

// A fleet of robots with their own SINRs (same SINR up and down): per-robot links, and whether
// the fleet fits. rate: the PRBs of all robots over the slots of each direction. tbs: each
// allocation sits in one slot; packed first-fit by decreasing size (exact for equal robots, an
// upper bound on the slots needed otherwise).
struct FleetDimensioning {
  std::vector<RobotLink> robots;
  int prb_capacity = 0;
  int ul_slots_needed = 0, dl_slots_needed = 0;
  int ul_slots_available = 0, dl_slots_available = 0;
  bool feasible = false;
};

core::Result<FleetDimensioning> DimensionFleet(const DimensioningConfig& config,
                                               const std::vector<double>& sinr_db,
                                               double target_bler = 0.1);

core::Result<DimensioningMethod> ParseDimensioningMethod(const std::string& text);
const char* ToString(DimensioningMethod method);

}  // namespace qocsim::network
