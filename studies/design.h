#pragma once
// qocsim design: the control period and gain that minimise a measured network's fleet AUC, per
// late-command policy. A grid over (period, kappa N tau), then a finer grid around each policy's
// best stable cell; every point is exact where the method covers it (drop: a command takes effect
// within its period or never) and Monte-Carlo elsewhere (apply_if_newer past the period).
#include <functional>
#include <optional>
#include <vector>

#include "studies/periods.h"

namespace qocsim::studies {

struct DesignConfig {
  std::vector<core::TimeNs> periods;  // the grid's periods, increasing, whole slots
  std::vector<double> products;       // the grid's kappa N tau, increasing
  std::vector<control::LateCommand> policies;
  int refine = 7;  // points per axis of the finer grid (odd: the best cell at its centre)
};

struct PolicyDesign {
  control::LateCommand late = control::LateCommand::kDrop;
  std::vector<PeriodRow> grid;     // period-major, products within
  std::vector<PeriodRow> refined;  // around the best grid cell
  std::optional<PeriodRow> best;   // the smallest stable fleet AUC of both grids
  PeriodRow scene;                 // the scene's own period and gain
};

struct Design {
  std::vector<PolicyDesign> policies;
  double unstable_auc = 1.0;
  core::TimeNs slot_ns = 0;  // the finer grid's period step: whole slots and physics steps
};

// `progress(done, total)` after each point.
core::Result<Design> ComputeDesign(const sim::SceneConfig& scene, const DesignConfig& config,
                                   const std::function<void(std::size_t, std::size_t)>& progress);

// design.csv: every point of every policy (grid, then refined), in the columns of periods.csv.
std::string DesignCsv(const Design& design);
// design.json: per policy, its best point and the scene's, and how far apart they are.
std::string DesignJson(const Design& design, const std::string& command_line);

}  // namespace qocsim::studies
