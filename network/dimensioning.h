#pragma once
// How many radio resources a robot fleet needs per control period, and whether it fits
// (docs/model.md §3). Two methods:
//  - rate (the paper's, 3GPP TS 38.306 Release 17 §4.1.2): PRBs = ceil(required rate / rate per
//    PRB), with rate per PRB = v Qm f R 12 / T_s (1 - OH), T_s = 1 ms / (14 * 2^mu). The PRBs
//    of a period may be spread over its slots. Deviation: OH defaults to the FR1 values (0.08 UL,
//    0.14 DL) at every numerology; FR2 (mu 3) has 0.10 / 0.18 in the spec.
//  - tbs (physical, TS 38.214 Release 17 §5.1.3.2): the smallest n_PRB whose transport block in
//    one slot carries the packet (or 1/k of it, when a packet is split over k slots of its
//    direction). Deviation: DL keeps 2 of 14 symbols for the PDCCH in every DL slot.
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/fields.h"
#include "core/result.h"
#include "network/nr_tables.h"
#include "network/slot_grid.h"

namespace qocsim::network {

enum class DimensioningMethod { kRate, kTbs };
inline constexpr core::EnumName<DimensioningMethod> kDimensioningNames[] = {
    {DimensioningMethod::kRate, "rate"}, {DimensioningMethod::kTbs, "tbs"}};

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

// The cell's fields (scene section network; the flags of dimension, schedule and paper). The
// fleet size is the robots' own field.
// Leaves every fleet's field list shares (the scene, the table's, stability's, dimension's,
// schedule's and the paper's flags), each declared once here with its one range.
inline constexpr int kMaxRobots = 1'000'000;
// N: a consensus needs two robots, so every command asks for two or more.
template <typename A>
void FleetSizeField(A& a, int& robots, const char* key = "robots") {
  a.Field(key, robots, core::fields::Int(2, kMaxRobots), "N, the fleet size");
}
template <typename A>
void PeriodField(A& a, core::TimeNs& period_ns) {
  a.Field("period", period_ns, core::fields::Duration(), "control period tau, whole slots");
}

template <typename A>
void CellFields(A& a, DimensioningConfig& c) {
  namespace f = core::fields;
  a.Field("mu", c.grid.mu, f::Int(0, 4), "NR numerology: SCS 15 * 2^mu kHz, slot 1 ms / 2^mu");
  a.Field("bandwidth", c.bandwidth_hz, f::Frequency(),
          "channel bandwidth (TS 38.101-1/-2 tables), e.g. 50MHz");
  PeriodField(a, c.grid.period_ns);
  a.Field("pattern", c.grid.pattern, f::Text(),
          "TDD pattern over U/D/S, repeated from each period");
  a.Field("mcs", c.link.mcs, f::Int(0, 31), "MCS index (TS 38.214 §5.1.3.1)");
  a.Field("mcs_table", c.link.mcs_table, f::Choice(kMcsTableNames, "modulation table"),
          "1: 64QAM (TS 38.214 Table 5.1.3.1-1), 2: 256QAM (Table 5.1.3.1-2)");
  a.Field("payload", c.link.payload_bits, f::DataSize(),
          "packet per robot, per period and direction, e.g. 640B");
  a.Field("dimensioning", c.method, f::Choice(kDimensioningNames, "dimensioning method"),
          "PRBs per robot: rate (TS 38.306 §4.1.2, the paper's) | tbs (one TB per slot)");
}

// The link's radio details (the flags of dimension).
template <typename A>
void LinkFields(A& a, LinkConfig& c) {
  namespace f = core::fields;
  a.Field("headers", c.header_bits, f::DataSize(),
          "protocol headers added to each packet, e.g. 48B");
  a.Field("split", c.split_slots, f::Int(1, 1000), "tbs: spread each packet over this many slots");
  a.Field("layers", c.layers, f::Int(1, 4), "MIMO layers v");
  a.Field("ul_symbols", c.ul_symbols, f::Int(1, 14), "tbs: PUSCH symbols per slot");
  a.Field("dl_symbols", c.dl_symbols, f::Int(1, 14), "tbs: PDSCH symbols per slot");
  a.Field("dmrs_re", c.dmrs_re, f::Int(0, 144), "tbs: DM-RS REs per PRB");
  a.Field("overhead_re", c.overhead_re, f::Int(0, 18), "tbs: N_oh REs per PRB (0, 6, 12, 18)");
  a.Field("ul_overhead", c.ul_overhead, f::Real(0.0, 0.99), "rate: UL overhead OH (TS 38.306)");
  a.Field("dl_overhead", c.dl_overhead, f::Real(0.0, 0.99), "rate: DL overhead OH (TS 38.306)");
}

}  // namespace qocsim::network
