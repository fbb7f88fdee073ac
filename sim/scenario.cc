#include "sim/scenario.h"

#include <fmt/format.h>

namespace qocsim::sim {

control::QocTableConfig TableConfigFor(const ScenarioConfig& c) {
  control::QocTableConfig t;
  static_cast<control::TableOptions&>(t) = c.table;
  static_cast<control::ConsensusLaw&>(t.consensus) = c.table.consensus;
  t.consensus.robots = c.cell.robots;
  t.consensus.period_ns = c.cell.grid.period_ns;
  t.slot_grid = network::SlotPattern::Of(c.cell.grid);
  t.curves = {c.rule == scheduler::ReliabilityRule::kAlloc ? control::Curve::kGrid
                                                           : control::Curve::kStochastic};
  t.backhaul = network::BackhaulWithinPeriod(t.backhaul, c.cell.grid.period_ns);
  if (c.PerPacketDelays()) {
    // The paper's assumed network beside the measured one: AUC_max stays the paper's.
    t.curves = {control::Curve::kStochastic, control::Curve::kMeasured};
    // A Gaussian radio delay may exceed the period: confined to [0, 100 tau].
    t.uplink.hi_ns = t.downlink.hi_ns = 100 * c.cell.grid.period_ns;
  }
  return t;
}

core::Result<ScenarioModel> CompileScenario(const ScenarioConfig& c, const LocateError& locate) {
  auto in = [&](const char* section, const core::Error& e) {
    return locate ? locate(section, e) : e;
  };
  // The QoC table's own keys (its flags: --method, --runs) as the scene names them.
  auto in_table = [&](const char* section, core::Error e) {
    if (!e.AtField()) return in(section, e);
    if (e.where == "method" || e.where == "runs") e.where = "table_" + e.where;
    if (e.where == "table_method" || e.where == "table_runs" || e.where == "normalisation") {
      return in("scheduler", e);
    }
    if (e.where == "horizon" || e.where == "seed") return in("simulation", e);
    for (const char* link_key : {"uplink", "downlink", "backhaul", "q_ul", "q_dl"}) {
      if (e.where.rfind(link_key, 0) == 0) return in("network", e);
    }
    return in(section, e);
  };
  ScenarioModel m;
  auto grid = network::SlotGrid::Make(c.cell.grid);
  if (!grid.ok()) return in("network", grid.error());
  m.grid = std::move(*grid);
  const control::QocTableConfig table = TableConfigFor(c);
  if (!c.PerPacketDelays()) {
    for (auto [law, name] : {std::pair{&c.table.uplink, "network.uplink"},
                             std::pair{&c.table.downlink, "network.downlink"}}) {
      if (!control::QocTableConfig::IsZeroDelay(*law)) {
        return in(name, core::BadInput("is read only by network.link: measured (the slot plan "
                                       "sets the radio delays): set the link, or drop it",
                                       core::AtKey("law")));
      }
    }
  }
  if (c.link == LinkModel::kMeasured) {  // no cell to dimension, no slot plan
    auto law = network::MakeDelayLaw(table.backhaul);
    if (!law.ok()) return in("network.backhaul", law.error());
    m.backhaul = std::move(*law);
    auto compiled = control::CompileQocTable(table, m.backhaul);
    if (!compiled.ok()) return in_table("controller", compiled.error());
    m.table = std::move(*compiled);
    return m;
  }
  auto dim = network::Dimension(c.cell);
  if (!dim.ok()) return in("network", dim.error());
  if (dim->ul.prb_per_robot == 0 || dim->dl.prb_per_robot == 0) {
    return in("network",
              core::BadInput("one robot's packet does not fit in a slot at this MCS and bandwidth",
                             core::AtKey("mcs")));
  }
  m.dimensioning = std::move(*dim);
  auto law = network::MakeDelayLaw(table.backhaul);
  if (!law.ok()) return in("network.backhaul", law.error());
  m.backhaul = std::move(*law);
  auto compiled = control::CompileQocTable(table, m.backhaul);
  if (!compiled.ok()) return in_table("controller", compiled.error());
  m.table = std::move(*compiled);
  return m;
}

core::Status ValidateScenario(const ScenarioConfig& c) {
  auto m = CompileScenario(c);
  if (!m.ok()) return m.error();
  return core::Ok{};
}

core::Result<scheduler::SlotProblem> MakeSlotProblem(const ScenarioConfig& c,
                                                     const ScenarioModel& m,
                                                     const control::QocTable& table) {
  auto lookup = scheduler::QocLookup::FromTable(table, c.rule, m.grid.slot_ns());
  if (!lookup.ok()) return lookup.error();
  scheduler::SlotProblem p;
  p.grid = m.grid;
  p.capacity = m.dimensioning.prb_capacity;
  p.robots.assign(c.cell.robots,
                  {m.dimensioning.ul.prb_per_robot, m.dimensioning.dl.prb_per_robot});
  p.qoc = std::move(*lookup);
  p.scheme = c.scheme;
  p.allow_split = c.AllowSplit();
  return p;
}

core::Result<Scenario> BuildScenario(const ScenarioConfig& c,
                                     const control::QocTable* table_override) {
  auto m = CompileScenario(c);
  if (!m.ok()) return m.error();
  Scenario s;
  s.dimensioning = m->dimensioning;
  s.backhaul = m->backhaul;
  s.table = table_override ? *table_override : control::ComputeQocTable(m->table);
  auto problem = MakeSlotProblem(c, *m, s.table);
  if (!problem.ok()) return problem.error();
  s.problem = std::move(*problem);
  return s;
}

}  // namespace qocsim::sim
