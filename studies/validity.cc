#include "studies/validity.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/columns.h"
#include "core/json.h"
#include "sim/resources.h"
#include "sim/run_io.h"

namespace qocsim::studies {
namespace {

using nlohmann::ordered_json;

// The layout parameter that sets the initial spread.
double* SpreadParameter(sim::SceneConfig& s) {
  switch (s.robots.layout) {
    case sim::Layout::kUniform:
      return &s.robots.square;
    case sim::Layout::kGrid:
      return &s.robots.spacing;
    case sim::Layout::kSlots:
      return &s.robots.jitter;
    case sim::Layout::kCsv:
      return nullptr;
  }
  return nullptr;
}

struct CellRun {
  core::Result<sim::ClosedLoopResult> result = core::RuntimeFailure("not run");
};

}  // namespace

core::Result<ValidityPlan> PrepareValidity(const sim::SceneConfig& scene, const ValidityConfig& c) {
  if (scene.robots.model == sim::RobotModel::kIdeal) {
    return scene.Fail("robots.model",
                      "the validity map compares a physical model with the "
                      "ideal one: give limited, rigid or wheeled");
  }
  sim::SceneConfig probe = scene;
  if (!SpreadParameter(probe)) {
    return scene.Fail("robots.layout", "the validity map scales a uniform, grid or slots layout");
  }
  if (c.gains.empty()) return core::BadInput("give at least one gain", core::AtKey("gains"));
  if (c.spreads.empty()) return core::BadInput("give at least one spread", core::AtKey("spreads"));
  for (double g : c.gains) {
    if (!(g > 0.0 && g < 1e3))
      return core::BadInput(fmt::format("{} is not in (0, 1000)", g), core::AtKey("gains"));
  }
  for (double s : c.spreads) {
    if (!(s > 0.0 && s < 1e3)) {
      return core::BadInput(fmt::format("{} is not in (0, 1000)", s), core::AtKey("spreads"));
    }
  }
  if (c.seeds < 1) return core::BadInput("must be >= 1", core::AtKey("seeds"));
  if (!(c.valid_ratio >= 1.0)) return core::BadInput("must be >= 1", core::AtKey("valid_ratio"));
  ValidityPlan plan{scene, c, *SpreadParameter(probe), {}};
  const double base = plan.base_spread;
  const double n_tau = scene.robots_count() * core::ToSeconds(scene.period_ns());
  for (double g : c.gains) {
    for (double s : c.spreads) {
      sim::SceneConfig cell = scene;
      cell.scenario.table.consensus.kappa = g / n_tau;
      *SpreadParameter(cell) = base * s;
      auto e = sim::CompileExperiment(cell, sim::Stage::kLoop);
      if (!e.ok()) {
        return core::BadInput(fmt::format("at gain {} and spread x{}: {}", g, s, e.error().message),
                              core::Where{e.error().where, e.error().kind});
      }
      plan.cells.push_back(std::move(*e));
    }
  }
  return plan;
}

core::Result<ValidityMap> RunValidity(const ValidityPlan& plan,
                                      const control::ProgressFn& progress) {
  const sim::SceneConfig& scene = plan.scene;
  const ValidityConfig& c = plan.config;
  const std::vector<sim::Experiment>& cells = plan.cells;
  const double base = plan.base_spread;
  const double n_tau = scene.robots_count() * core::ToSeconds(scene.period_ns());
  // Work item (cell, 4 seed + kind): kind 0 ideal, 1 ideal perfect, 2 physical, 3 physical perfect.
  const std::size_t per_cell = 4 * static_cast<std::size_t>(c.seeds);
  // Seed k's own headings and layout in every cell (the scene seed's for k = 0).
  std::vector<std::vector<sim::Experiment>> layouts(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (int k = 0; k < c.seeds; ++k) {
      if (c.fixed_layout || k == 0) {
        layouts[i].push_back(cells[i]);
        continue;
      }
      auto drawn = sim::WithLayoutOf(cells[i], scene.seed() + k);
      if (!drawn.ok()) return drawn.error();
      layouts[i].push_back(std::move(*drawn));
    }
  }
  const std::vector<CellRun> runs = control::RunMonteCarlo<CellRun>(
      cells.size(), per_cell, 0,
      [&](std::size_t i, std::size_t k) {
        const bool physical = k % 4 >= 2, perfect = k % 2 == 1;
        return CellRun{sim::RunExperiment(layouts[i][k / 4],
                                          physical ? scene.robots.model : sim::RobotModel::kIdeal,
                                          scene.seed() + k / 4, 0, perfect)};
      },
      progress);
  ValidityMap map;
  map.scene = scene.source;
  map.model = ToString(scene.robots.model);
  map.robots = scene.robots_count();
  map.seeds = c.seeds;
  map.valid_ratio = c.valid_ratio;
  map.gains = c.gains;
  map.spreads = c.spreads;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    ValidityCell v;
    v.gain = c.gains[i / c.spreads.size()];
    v.spread = c.spreads[i % c.spreads.size()];
    v.kappa = v.gain / n_tau;
    v.spread_m = base * v.spread;
    double* sums[4] = {&v.ideal, &v.ideal_perfect, &v.physical, &v.physical_perfect};
    for (std::size_t k = 0; k < per_cell; ++k) {
      const auto& r = runs[i * per_cell + k].result;
      if (!r.ok()) return r.error();
      *sums[k % 4] += sim::FleetAuc(*r) / c.seeds;
      if (k % 4 >= 2) v.faults += !r->physical_fault.empty(), v.diverged += r->diverged;
      if (k % 4 == 2) {
        const double rate = sim::DisagreementGrowthRate(*r);
        v.growth_rate = k == 2 ? rate : std::max(v.growth_rate, rate);
        v.unstable = v.unstable || sim::GrowsUnstably(rate) || r->diverged;
      }
    }
    v.ratio = v.physical / v.ideal;
    v.q_net_ideal = v.ideal_perfect / v.ideal;
    v.q_net_physical = v.physical_perfect / v.physical;
    v.valid = v.ratio <= c.valid_ratio && !v.unstable;
    map.cells.push_back(v);
  }
  return map;
}

const core::Columns<ValidityCell>& ValidityColumns() {
  using core::Cell, core::CellKind;
  using V = ValidityCell;
  static const core::Columns<ValidityCell> columns = {
      {"gain", "", CellKind::kNumber, "kappa N tau", [](const V& v) { return Cell(v.gain); }},
      {"kappa", "1/s", CellKind::kNumber, "the consensus gain",
       [](const V& v) { return Cell(v.kappa); }},
      {"spread", "", CellKind::kNumber, "layout multiplier",
       [](const V& v) { return Cell(v.spread); }},
      {"spread_m", "m", CellKind::kNumber, "the layout parameter it gives",
       [](const V& v) { return Cell(v.spread_m); }},
      {"fleet_auc_ideal", "s", CellKind::kNumber, "ideal robots, the scene's network",
       [](const V& v) { return Cell(v.ideal); }},
      {"fleet_auc_ideal_perfect", "s", CellKind::kNumber, "ideal robots, a perfect network",
       [](const V& v) { return Cell(v.ideal_perfect); }},
      {"fleet_auc_physical", "s", CellKind::kNumber, "the scene's robots and network",
       [](const V& v) { return Cell(v.physical); }},
      {"fleet_auc_physical_perfect", "s", CellKind::kNumber,
       "the scene's robots, a perfect network",
       [](const V& v) { return Cell(v.physical_perfect); }},
      {"ratio", "", CellKind::kNumber, "fleet_auc_physical / fleet_auc_ideal",
       [](const V& v) { return Cell(v.ratio); }},
      {"q_net_ideal", "", CellKind::kNumber, "Q_net of ideal robots",
       [](const V& v) { return Cell(v.q_net_ideal); }},
      {"q_net_physical", "", CellKind::kNumber, "Q_net of the scene's robots",
       [](const V& v) { return Cell(v.q_net_physical); }},
      {"unstable", "", CellKind::kFlag,
       "the physical loop's disagreement grows (growth_rate_per_s > 0.1) or diverged",
       [](const V& v) { return Cell(v.unstable); }},
      {"growth_rate_per_s", "1/s", CellKind::kNumber,
       "slope of ln max |delta| over the physical run's last half, largest over seeds",
       [](const V& v) { return Cell(v.growth_rate); }},
      {"valid", "", CellKind::kFlag,
       "stable and ratio <= valid_ratio: the table predicts the robots",
       [](const V& v) { return Cell(v.valid); }},
      {"physical_faults", "", CellKind::kInteger, "physical runs in which a body left the floor",
       [](const V& v) { return core::Integer(v.faults); }},
      {"diverged_runs", "", CellKind::kInteger, "physical runs that diverged",
       [](const V& v) { return core::Integer(v.diverged); }},
  };
  return columns;
}

std::string ValidityCsv(const ValidityMap& m) { return core::Csv(ValidityColumns(), m.cells); }

std::string ValidityJson(const ValidityMap& m) {
  const ordered_json cells = core::JsonArray(ValidityColumns(), m.cells);
  return ordered_json{{"qocsim_version", QOCSIM_VERSION},
                      {"scene", m.scene},
                      {"model", m.model},
                      {"robots", m.robots},
                      {"seeds", m.seeds},
                      {"valid_ratio", m.valid_ratio},
                      {"cells", cells}}
             .dump(2) +
         "\n";
}

std::string ValidityMarkdown(const ValidityMap& m) {
  std::string md = fmt::format(
      "# Validity map of the QoC abstraction: {}\n\n{} robots, model {}, {} seed(s) per cell. "
      "Each cell: physical / ideal fleet AUC (the table assumes ideal robots; * marks a ratio "
      "<= {}, where it predicts the AGVs), or `unstable` with the growth rate of ln max |delta| "
      "where the physical loop's disagreement grows and, in brackets, the physical fleet's Q_net "
      "(perfect "
      "network / scene's network; 1: the network costs nothing).\n\n| kappa N tau \\\\ spread |",
      m.scene, m.robots, m.model, m.seeds, m.valid_ratio);
  for (double s : m.spreads) md += fmt::format(" x{:g} |", s);
  md += "\n|---|";
  for (std::size_t j = 0; j < m.spreads.size(); ++j) md += "---|";
  md += "\n";
  for (std::size_t g = 0; g < m.gains.size(); ++g) {
    md += fmt::format("| {:g} |", m.gains[g]);
    for (std::size_t s = 0; s < m.spreads.size(); ++s) {
      const ValidityCell& v = m.cells[g * m.spreads.size() + s];
      if (v.unstable) {
        md += fmt::format(" unstable ({:+.2f}/s){} |", v.growth_rate, v.faults ? " fault" : "");
        continue;
      }
      md += fmt::format(" {:.3g}{} ({:.3f}){} |", v.ratio, v.valid ? "*" : "", v.q_net_physical,
                        v.faults ? " fault" : "");
    }
    md += "\n";
  }
  return md;
}

core::WorkEstimate EstimateValidity(const sim::SceneConfig& scene, sim::RobotModel physical,
                                    const ValidityConfig& c) {
  const std::size_t cells = c.gains.size() * c.spreads.size();
  const std::size_t per_kind = cells * 2 * static_cast<std::size_t>(std::max(c.seeds, 0));
  core::WorkEstimate e;
  e.seconds = sim::EstimateClosedLoops(scene, sim::RobotModel::kIdeal, per_kind, 0).seconds +
              sim::EstimateClosedLoops(scene, physical, per_kind, 0).seconds;
  e.bytes = sim::EstimateClosedLoops(scene, sim::RobotModel::kIdeal, 1, 0, 2 * per_kind).bytes;
  e.what = fmt::format("{} cells x {} seeds x 4 runs of {} robots", cells, c.seeds,
                       scene.robots_count());
  e.field = "--gains, --spreads or --seeds";
  return e;
}

}  // namespace qocsim::studies
