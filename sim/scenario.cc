#include "sim/scenario.h"

#include <fmt/format.h>

namespace qocsim::sim {

control::QocTableConfig TableConfigFor(const ScenarioConfig& c) {
  control::QocTableConfig t = c.table;
  t.consensus.robots = c.cell.robots;
  t.consensus.period_ns = c.cell.grid.period_ns;
  t.slot_grid = c.cell.grid;
  t.curves = {c.rule == scheduler::ReliabilityRule::kAlloc ? control::Curve::kGrid
                                                           : control::Curve::kStochastic};
  t.backhaul.hi_ns = c.cell.grid.period_ns;
  return t;
}

core::Status ValidateScenario(const ScenarioConfig& c) {
  if (auto dim = network::Dimension(c.cell); !dim.ok()) return dim.error();
  return control::ValidateQocTableConfig(TableConfigFor(c));
}

core::Result<Scenario> BuildScenario(const ScenarioConfig& c,
                                     const control::QocTable* table_override) {
  Scenario s;
  auto dim = network::Dimension(c.cell);
  if (!dim.ok()) return dim.error();
  s.dimensioning = *dim;
  if (dim->ul.prb_per_robot == 0 || dim->dl.prb_per_robot == 0) {
    return core::BadInput("one robot's packet does not fit in a slot at this MCS and bandwidth",
                          "mcs");
  }
  auto grid = network::SlotGrid::Make(c.cell.grid);
  if (!grid.ok()) return grid.error();
  if (table_override) {
    s.table = *table_override;
  } else {
    auto table = control::ComputeQocTable(TableConfigFor(c));
    if (!table.ok()) return table.error();
    s.table = std::move(*table);
  }
  auto lookup = scheduler::QocLookup::FromTable(s.table, c.rule, grid->slot_ns());
  if (!lookup.ok()) return lookup.error();
  s.problem.grid = *grid;
  s.problem.capacity = dim->prb_capacity;
  s.problem.robots.assign(c.cell.robots, {dim->ul.prb_per_robot, dim->dl.prb_per_robot});
  s.problem.qoc = std::move(*lookup);
  s.problem.scheme = c.scheme;
  s.problem.allow_split = c.allow_split;
  return s;
}

}  // namespace qocsim::sim
