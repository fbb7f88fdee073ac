#pragma once
// The validity map of the QoC abstraction (docs/model.md §9): over a grid of gains and initial
// spreads, the scene runs with ideal robots (what the paper's table assumes) and with its
// physical model, each with its network and with a perfect one, on the same packet traces. Where
// the physical fleet AUC is close to the ideal one, the table predicts the AGVs' QoC; where the
// network's Q_net stays near 1, the network does not matter there.
#include <string>
#include <vector>

#include "control/monte_carlo.h"
#include "core/columns.h"
#include "core/resources.h"
#include "sim/experiment.h"
#include "sim/scene.h"

namespace qocsim::studies {

struct ValidityConfig {
  std::vector<double> gains{0.05, 0.1, 0.2, 0.4, 0.8};  // kappa N tau
  // Multipliers of the scene's initial spread: its square (uniform), spacing (grid) or jitter
  // (slots) layout parameter.
  std::vector<double> spreads{0.25, 0.5, 1.0, 2.0, 4.0};
  int seeds = 1;  // per cell, from the scene's seed on; seed k draws its own layout and packets
  bool fixed_layout = false;  // every seed on the scene seed's layout (packets only)
  // A cell is inside the abstraction's validity region when physical / ideal fleet AUC is at most
  // this.
  double valid_ratio = 1.25;
};

struct ValidityCell {
  double gain = 0, kappa = 0, spread = 0;  // kappa N tau, kappa [1/s], multiplier
  double spread_m = 0;                     // the layout parameter it gives [m]
  // Fleet AUCs (means over seeds) with the scene's network and a perfect one.
  double ideal = 0, ideal_perfect = 0, physical = 0, physical_perfect = 0;
  double ratio = 0;        // physical / ideal, with the scene's network
  double q_net_ideal = 0;  // ideal_perfect / ideal
  double q_net_physical = 0;
  // The physical loop with the scene's network grows (sim::GrowsUnstably) in some seed: its AUC
  // is a transient's, not a ratio the table could predict. growth_rate: the largest over seeds.
  bool unstable = false;
  double growth_rate = 0;        // [1/s]
  bool valid = false;            // ratio <= valid_ratio, and not unstable
  int faults = 0, diverged = 0;  // physical runs
};

struct ValidityMap {
  std::string scene, model;
  int robots = 0, seeds = 0;
  double valid_ratio = 0;
  std::vector<double> gains, spreads;
  std::vector<ValidityCell> cells;  // gain-major: cells[g * spreads.size() + s]
};

// Every cell compiled (its own table and plan), so all input is checked before any run.
// The cells table: the CSV and the JSON cells follow it.
const core::Columns<ValidityCell>& ValidityColumns();

struct ValidityPlan {
  sim::SceneConfig scene;
  ValidityConfig config;
  double base_spread = 0;              // the scene's layout parameter [m]
  std::vector<sim::Experiment> cells;  // gain-major
};

// The scene's model must be physical, its layout uniform, grid or slots.
core::Result<ValidityPlan> PrepareValidity(const sim::SceneConfig& scene,
                                           const ValidityConfig& config);
core::Result<ValidityMap> RunValidity(const ValidityPlan& plan,
                                      const control::ProgressFn& progress = {});

std::string ValidityCsv(const ValidityMap& map);
std::string ValidityJson(const ValidityMap& map);
std::string ValidityMarkdown(const ValidityMap& map);

// Its work (sim/resources.h): every (gain, spread) cell, its seeds, ideal and physical, each with
// its twin.
core::WorkEstimate EstimateValidity(const sim::SceneConfig& scene, sim::RobotModel physical,
                                    const ValidityConfig& config);
}  // namespace qocsim::studies
