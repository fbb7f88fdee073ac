#include "network/dimensioning.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/enum_names.h"
#include "network/link_loss.h"
#include "network/tbs.h"

namespace qocsim::network {
namespace {

using core::AtKey;
using core::BadInput;

core::Status Validate(const DimensioningConfig& c) {
  if (c.robots < 1) return BadInput(fmt::format("must be >= 1, got {}", c.robots), AtKey("robots"));
  const LinkConfig& l = c.link;
  if (!(l.payload_bits > 0)) return BadInput("must be > 0", AtKey("payload"));
  if (!(l.header_bits >= 0)) return BadInput("must be >= 0", AtKey("headers"));
  if (l.layers < 1 || l.layers > 4) return BadInput("must be 1..4", AtKey("layers"));
  if (l.split_slots < 1) return BadInput("must be >= 1", AtKey("split_slots"));
  for (auto [oh, name] :
       {std::pair{l.ul_overhead, "ul_overhead"}, std::pair{l.dl_overhead, "dl_overhead"}}) {
    if (!(oh >= 0 && oh < 1))
      return BadInput(fmt::format("must be in [0, 1), got {}", oh), AtKey(name));
  }
  QOCSIM_TRY(LookupMcs(l.mcs_table, l.mcs));
  return core::Ok{};
}

DirectionNeed DimensionDirection(const DimensioningConfig& c, const Mcs& mcs, int capacity,
                                 int slots_available, bool uplink) {
  const LinkConfig& l = c.link;
  DirectionNeed d;
  d.slots_available = slots_available;
  const double bits = l.payload_bits + l.header_bits;
  if (c.method == DimensioningMethod::kRate) {
    const double symbol_s = 1e-3 / (14.0 * std::ldexp(1.0, c.grid.mu));
    const double overhead = uplink ? l.ul_overhead : l.dl_overhead;
    const double rate_per_prb =
        l.layers * mcs.qm * l.scaling * mcs.rate() * 12.0 / symbol_s * (1.0 - overhead);
    d.prb_exact = bits / core::ToSeconds(c.grid.period_ns) / rate_per_prb;
    d.prb_per_robot = static_cast<int>(std::ceil(d.prb_exact - 1e-9));
    if (d.prb_per_robot > capacity * slots_available) d.prb_per_robot = 0;  // never fits
    if (d.prb_per_robot > 0) {
      d.robots_per_slot = capacity / d.prb_per_robot;
      d.slots_needed =
          static_cast<int>(std::ceil(static_cast<double>(c.robots) * d.prb_per_robot / capacity));
      d.max_robots = capacity * slots_available / d.prb_per_robot;
    }
    return d;
  }
  TbsParams p;
  p.qm = mcs.qm;
  p.rate = mcs.rate();
  p.symbols = uplink ? l.ul_symbols : l.dl_symbols;
  p.dmrs_re = l.dmrs_re;
  p.overhead_re = l.overhead_re;
  p.layers = l.layers;
  p.scaling = l.scaling;
  auto prbs = PrbsForBits(std::ceil(bits / l.split_slots), p, capacity);
  if (!prbs.ok()) return d;  // even the whole slot is too small
  p.prbs = *prbs;
  d.prb_per_robot = *prbs;
  d.prb_exact = *prbs;
  d.tbs_bits = ComputeTbs(p)->tbs;
  d.robots_per_slot = capacity / d.prb_per_robot;
  d.slots_needed = static_cast<int>(
      std::ceil(static_cast<double>(c.robots) * l.split_slots / d.robots_per_slot));
  d.max_robots =
      l.split_slots <= slots_available ? slots_available * d.robots_per_slot / l.split_slots : 0;
  return d;
}

// The numbers without suggestions; errors only for invalid input.
core::Result<DimensioningResult> Evaluate(const DimensioningConfig& c) {
  QOCSIM_TRY(Validate(c));
  auto grid = SlotGrid::Make(c.grid);
  if (!grid.ok()) return grid.error();
  auto capacity = MaxPrbs(c.grid.mu, c.bandwidth_hz);
  if (!capacity.ok()) return capacity.error();
  const Mcs mcs = *LookupMcs(c.link.mcs_table, c.link.mcs);
  DimensioningResult r;
  r.prb_capacity = *capacity;
  r.ul =
      DimensionDirection(c, mcs, r.prb_capacity, static_cast<int>(grid->ul_slots().size()), true);
  r.dl =
      DimensionDirection(c, mcs, r.prb_capacity, static_cast<int>(grid->dl_slots().size()), false);
  r.max_robots = std::min(r.ul.max_robots, r.dl.max_robots);
  r.feasible = r.max_robots >= c.robots;
  return r;
}

bool Fits(const DimensioningConfig& c) {
  auto r = Evaluate(c);
  return r.ok() && r->feasible;
}

void Suggest(const DimensioningConfig& c, DimensioningResult& r) {
  if (r.max_robots > 0) {
    r.suggestions.push_back({"robots", fmt::format("<= {}", r.max_robots),
                             fmt::format("at most {} robots fit as configured", r.max_robots)});
  }
  for (double bw : ChannelBandwidths(c.grid.mu)) {
    if (bw <= c.bandwidth_hz) continue;
    DimensioningConfig v = c;
    v.bandwidth_hz = bw;
    if (Fits(v)) {
      r.suggestions.push_back({"bandwidth", fmt::format("{}MHz", bw / 1e6),
                               fmt::format("{} PRBs per slot", *MaxPrbs(c.grid.mu, bw))});
      break;
    }
  }
  for (int m = c.link.mcs + 1; m < McsCount(c.link.mcs_table); ++m) {
    DimensioningConfig v = c;
    v.link.mcs = m;
    if (Fits(v)) {
      const Mcs mcs = *LookupMcs(c.link.mcs_table, m);
      r.suggestions.push_back(
          {"mcs", std::to_string(m),
           fmt::format("Qm {}, R {}/1024: needs a better channel", mcs.qm, mcs.rate_x1024)});
      break;
    }
  }
  const core::TimeNs slot = SlotLengthNs(c.grid.mu);
  for (core::TimeNs period = c.grid.period_ns + slot; period <= core::kNsPerS; period += slot) {
    DimensioningConfig v = c;
    v.grid.period_ns = period;
    if (Fits(v)) {
      r.suggestions.push_back({"period", core::FormatDuration(period),
                               "a longer control period (slower loop, larger delays)"});
      break;
    }
  }
  if (c.method == DimensioningMethod::kTbs) {
    for (int k = c.link.split_slots + 1; k <= 20; ++k) {
      DimensioningConfig v = c;
      v.link.split_slots = k;
      if (Fits(v)) {
        r.suggestions.push_back(
            {"split_slots", std::to_string(k), "spread each packet over this many slots"});
        break;
      }
    }
  }
}

}  // namespace

core::Result<DimensioningResult> Dimension(const DimensioningConfig& c) {
  auto r = Evaluate(c);
  if (!r.ok()) return r.error();
  if (!r->feasible) Suggest(c, *r);
  return r;
}

namespace {

// Slots needed to carry allocations of the given PRB sizes: summed over slots (rate) or packed
// whole into slots, first fit by decreasing size (tbs).
int SlotsNeeded(std::vector<int> sizes, int capacity, DimensioningMethod method) {
  if (method == DimensioningMethod::kRate) {
    long long total = 0;
    for (int s : sizes) total += s;
    return static_cast<int>((total + capacity - 1) / capacity);
  }
  std::sort(sizes.begin(), sizes.end(), std::greater<>());
  std::vector<int> free;
  for (int s : sizes) {
    auto slot = std::find_if(free.begin(), free.end(), [s](int f) { return f >= s; });
    if (slot == free.end()) {
      free.push_back(capacity - s);
    } else {
      *slot -= s;
    }
  }
  return static_cast<int>(free.size());
}

}  // namespace

core::Result<FleetDimensioning> DimensionFleet(const DimensioningConfig& config,
                                               const std::vector<double>& sinr_db,
                                               double target_bler) {
  if (sinr_db.empty()) return BadInput("no robots", AtKey("robots"));
  FleetDimensioning fleet;
  std::vector<int> ul_sizes, dl_sizes;
  for (std::size_t i = 0; i < sinr_db.size(); ++i) {
    const std::string where = fmt::format("robots[{}].sinr_db", i);
    auto mcs = HighestMcsFor(config.link.mcs_table, sinr_db[i], target_bler);
    if (!mcs.ok()) return BadInput(mcs.error().message, AtKey(where));
    DimensioningConfig one = config;
    one.robots = 1;
    one.link.mcs = *mcs;
    auto r = Evaluate(one);
    if (!r.ok()) return r.error();
    if (r->ul.prb_per_robot == 0 || r->dl.prb_per_robot == 0) {
      return BadInput(fmt::format("at MCS {} one packet does not fit in a slot", *mcs),
                      AtKey(where));
    }
    const double bler = *BlockErrorRate(config.link.mcs_table, *mcs, sinr_db[i]);
    fleet.robots.push_back(
        {sinr_db[i], *mcs, r->ul.prb_per_robot, r->dl.prb_per_robot, 1.0 - bler, 1.0 - bler});
    for (int k = 0; k < (config.method == DimensioningMethod::kTbs ? config.link.split_slots : 1);
         ++k) {
      ul_sizes.push_back(r->ul.prb_per_robot);
      dl_sizes.push_back(r->dl.prb_per_robot);
    }
    fleet.prb_capacity = r->prb_capacity;
    fleet.ul_slots_available = r->ul.slots_available;
    fleet.dl_slots_available = r->dl.slots_available;
  }
  fleet.ul_slots_needed = SlotsNeeded(ul_sizes, fleet.prb_capacity, config.method);
  fleet.dl_slots_needed = SlotsNeeded(dl_sizes, fleet.prb_capacity, config.method);
  fleet.feasible = fleet.ul_slots_needed <= fleet.ul_slots_available &&
                   fleet.dl_slots_needed <= fleet.dl_slots_available;
  return fleet;
}

core::Result<DimensioningMethod> ParseDimensioningMethod(const std::string& text) {
  auto m = core::ParseName(kDimensioningNames, text, "dimensioning method");
  if (!m.ok()) return core::BadInput(m.error().message, core::AtKey("dimensioning"));
  return m;
}
const char* ToString(DimensioningMethod m) { return core::NameOf(kDimensioningNames, m); }

}  // namespace qocsim::network
