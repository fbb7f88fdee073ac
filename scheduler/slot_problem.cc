#include "scheduler/slot_problem.h"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "core/enum_names.h"

namespace qocsim::scheduler {
namespace {
using core::AtKey;
using core::BadInput;
}  // namespace

core::Result<QocLookup> QocLookup::FromTable(const control::QocTable& table, ReliabilityRule rule,
                                             core::TimeNs slot_ns) {
  QocLookup lookup;
  lookup.rule_ = rule;
  const control::Curve wanted =
      rule == ReliabilityRule::kAlloc ? control::Curve::kGrid : control::Curve::kStochastic;
  for (const auto& row : table.rows) {
    if (row.curve != wanted) continue;
    if (row.d_e2e_ns % slot_ns != 0 || (row.d_alloc_ns && *row.d_alloc_ns % slot_ns != 0)) {
      return BadInput("table delays are not on the slot grid", AtKey("qoc_table"));
    }
    const int e2e = static_cast<int>(row.d_e2e_ns / slot_ns);
    const int alloc = row.d_alloc_ns ? static_cast<int>(*row.d_alloc_ns / slot_ns) : -1;
    lookup.Set(e2e, alloc, {row.qoc, row.p});
  }
  if (lookup.entries_.empty()) {
    return BadInput(fmt::format("the table has no {} curve for the {} rule",
                                control::ToString(wanted), ToString(rule)),
                    AtKey("qoc_table"));
  }
  return lookup;
}

std::optional<QocLookup::Entry> QocLookup::Find(int e2e, int alloc) const {
  const auto it = entries_.find(Key(e2e, alloc));
  if (it == entries_.end()) return std::nullopt;
  return it->second;
}

core::Status Validate(const SlotProblem& p) {
  if (p.capacity < 1)
    return BadInput(fmt::format("must be >= 1, got {}", p.capacity), AtKey("capacity"));
  if (p.robots.empty()) return BadInput("no robots", AtKey("robots"));
  for (std::size_t i = 0; i < p.robots.size(); ++i) {
    const RobotDemand& r = p.robots[i];
    if (r.ul_prbs < 1 || r.dl_prbs < 1) {
      return BadInput(fmt::format("PRB needs must be >= 1, got UL {} DL {}", r.ul_prbs, r.dl_prbs),
                      AtKey(fmt::format("robots[{}]", i)));
    }
    if (!p.allow_split && (r.ul_prbs > p.capacity || r.dl_prbs > p.capacity)) {
      return BadInput(
          fmt::format("needs more PRBs than a slot has ({}) and may not split", p.capacity),
          AtKey(fmt::format("robots[{}]", i)));
    }
  }
  if (p.qoc.entries().empty()) return BadInput("empty QoC table", AtKey("qoc_table"));
  return core::Ok{};
}

bool Maximises(Scheme scheme) { return scheme == Scheme::kMaxQoc || scheme == Scheme::kMaxDelay; }

std::optional<double> RobotObjective(const SlotProblem& problem, int e2e, int alloc) {
  const auto entry = problem.qoc.Find(e2e, alloc);
  if (!entry) return std::nullopt;
  const double e2e_ms = core::ToMs(e2e * problem.grid.slot_ns());
  switch (problem.scheme) {
    case Scheme::kMaxQoc:
      return entry->q;
    case Scheme::kMinDelay:
    case Scheme::kMaxDelay:
      return e2e_ms;
    case Scheme::kMinDelayStable:
      if (!(entry->q > 0.0)) return std::nullopt;
      return e2e_ms;
  }
  return std::nullopt;
}

core::Status Evaluate(const SlotProblem& problem, SlotPlan& plan) {
  plan.s0 = -1;
  plan.su = -1;
  for (const RobotPlan& r : plan.robots) {
    for (const Allocation& a : r.ul) {
      if (a.prbs <= 0) continue;
      plan.s0 = plan.s0 < 0 ? a.slot : std::min(plan.s0, a.slot);
      plan.su = std::max(plan.su, a.slot);
    }
  }
  if (plan.s0 < 0) return core::RuntimeFailure("the plan has no uplink", core::AtKey("plan"));
  const core::TimeNs h = problem.grid.slot_ns();
  plan.objective = 0.0;
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    RobotPlan& r = plan.robots[i];
    int f = -1, l = -1;
    for (const Allocation& a : r.dl) {
      if (a.prbs <= 0) continue;
      f = f < 0 ? a.slot : std::min(f, a.slot);
      l = std::max(l, a.slot);
    }
    if (f < 0)
      return core::RuntimeFailure("no downlink", core::AtKey(fmt::format("plan.robots[{}]", i)));
    r.e2e_slots = l + 1 - plan.s0;
    r.alloc_slots = f - plan.su - 1;
    r.d_e2e_ns = r.e2e_slots * h;
    r.d_alloc_ns = r.alloc_slots * h;
    const auto entry = problem.qoc.Find(r.e2e_slots, r.alloc_slots);
    if (!entry) {
      return core::RuntimeFailure(
          fmt::format("delays ({}, {}) slots are not in the QoC table", r.e2e_slots, r.alloc_slots),
          core::AtKey(fmt::format("plan.robots[{}]", i)));
    }
    r.q = entry->q;
    r.p = entry->p;
    const auto value = RobotObjective(problem, r.e2e_slots, r.alloc_slots);
    plan.objective += value.value_or(0.0);
  }
  return core::Ok{};
}

core::Status CheckPlan(const SlotProblem& problem, const SlotPlan& plan) {
  auto fail = [](std::string what) {
    return core::RuntimeFailure(std::move(what), core::AtStage("plan check"));
  };
  const network::SlotGrid& g = problem.grid;
  const int slots = g.slots_per_period();
  if (plan.robots.size() != problem.robots.size()) return fail("wrong number of robots");
  std::vector<long long> used(slots, 0);
  int s0 = slots, su = -1;
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    long long ul = 0;
    std::set<int> ul_slots;
    for (const Allocation& a : plan.robots[i].ul) {
      if (a.slot < 0 || a.slot >= slots || g.type(a.slot) != network::SlotType::kUplink) {
        return fail(fmt::format("robot {}: UL PRBs in slot {}, not an UL slot", i, a.slot));
      }
      if (a.prbs < 1) return fail(fmt::format("robot {}: empty UL allocation", i));
      used[a.slot] += a.prbs;
      ul += a.prbs;
      ul_slots.insert(a.slot);
      s0 = std::min(s0, a.slot);
      su = std::max(su, a.slot);
    }
    if (ul != problem.robots[i].ul_prbs) {
      return fail(
          fmt::format("robot {}: {} UL PRBs for a need of {}", i, ul, problem.robots[i].ul_prbs));
    }
    if (!problem.allow_split && ul_slots.size() != 1) {
      return fail(fmt::format("robot {}: UL split over slots", i));
    }
  }
  if (s0 != plan.s0 || su != plan.su) return fail("s0 / sU do not match the allocations");
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    const RobotPlan& r = plan.robots[i];
    long long dl = 0;
    int f = slots, l = -1;
    std::set<int> dl_slots;
    for (const Allocation& a : r.dl) {
      if (a.slot <= su || a.slot >= slots || g.type(a.slot) != network::SlotType::kDownlink) {
        return fail(fmt::format("robot {}: DL PRBs in slot {} (DL slots after sU = {} only)", i,
                                a.slot, su));
      }
      if (a.prbs < 1) return fail(fmt::format("robot {}: empty DL allocation", i));
      used[a.slot] += a.prbs;
      dl += a.prbs;
      dl_slots.insert(a.slot);
      f = std::min(f, a.slot);
      l = std::max(l, a.slot);
    }
    if (dl != problem.robots[i].dl_prbs) {
      return fail(
          fmt::format("robot {}: {} DL PRBs for a need of {}", i, dl, problem.robots[i].dl_prbs));
    }
    if (!problem.allow_split && dl_slots.size() != 1) {
      return fail(fmt::format("robot {}: DL split over slots", i));
    }
    if (r.e2e_slots != l + 1 - s0 || r.alloc_slots != f - su - 1 ||
        r.d_e2e_ns != r.e2e_slots * g.slot_ns() || r.d_alloc_ns != r.alloc_slots * g.slot_ns()) {
      return fail(fmt::format("robot {}: delays do not follow from its slots", i));
    }
    const auto entry = problem.qoc.Find(r.e2e_slots, r.alloc_slots);
    if (!entry || entry->q != r.q || entry->p != r.p) {
      return fail(fmt::format("robot {}: Q or p not as in the table", i));
    }
    if (!RobotObjective(problem, r.e2e_slots, r.alloc_slots)) {
      return fail(fmt::format("robot {}: delay pair forbidden by scheme {}", i,
                              static_cast<int>(problem.scheme)));
    }
  }
  for (int j = 0; j < slots; ++j) {
    if (used[j] > problem.capacity) {
      return fail(
          fmt::format("slot {} carries {} PRBs, capacity {}", j, used[j], problem.capacity));
    }
  }
  double objective = 0.0;
  for (const RobotPlan& r : plan.robots) {
    objective += *RobotObjective(problem, r.e2e_slots, r.alloc_slots);
  }
  if (std::abs(objective - plan.objective) > 1e-9 * std::max(1.0, std::abs(objective))) {
    return fail(fmt::format("objective {} reported, {} from the plan", plan.objective, objective));
  }
  return core::Ok{};
}

namespace {
constexpr core::EnumName<Scheme> kSchemeNames[] = {{Scheme::kMaxQoc, "max_qoc"},
                                                   {Scheme::kMinDelay, "min_delay"},
                                                   {Scheme::kMaxDelay, "max_delay"},
                                                   {Scheme::kMinDelayStable, "min_delay_stable"}};
}  // namespace

const char* ToString(Scheme scheme) { return core::NameOf(kSchemeNames, scheme); }

core::Result<Scheme> ParseScheme(int number) {
  if (number >= 1 && number <= 4) return static_cast<Scheme>(number);
  return BadInput(fmt::format("must be 1..4, got {}", number), AtKey("scheme"));
}

const char* ToString(ReliabilityRule rule) { return core::NameOf(kRuleNames, rule); }

core::Result<ReliabilityRule> ParseReliabilityRule(const std::string& text) {
  auto r = core::ParseName(kRuleNames, text, "reliability rule");
  if (!r.ok()) return core::BadInput(r.error().message, core::AtKey("reliability_rule"));
  return r;
}

}  // namespace qocsim::scheduler
