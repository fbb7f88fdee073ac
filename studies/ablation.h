#pragma once
// The physical-effects ablation (docs/model.md §9): the same scene, plan and packet trace (same
// seeds, same draws) run at each effect level, from the ideal integrator to wheeled AGVs with
// robot-robot collisions and then their on-board safety layer, with each metric's mean and 95% CI
// over the seeds. Every run is repeated with a perfect network (no delay, no loss) on the same
// physics and seed, so each level also says what the network costs there (Q_net).
#include <string>
#include <vector>

#include "control/monte_carlo.h"
#include "core/columns.h"
#include "core/resources.h"
#include "sim/closed_loop.h"
#include "sim/experiment.h"

namespace qocsim::studies {

struct AblationLevel {
  const char* name;
  sim::RobotModel model;
  bool collisions;
  bool safety;  // the scene's safety layer (barrier if the scene has none); off below
};

// ideal -> + speed/acceleration limits -> + rigid-body dynamics -> + wheels with friction and
// slip -> + robot-robot collisions -> + the on-board safety layer. Each level adds one effect;
// safety comes last because it acts on contacts the level before shows.
const std::vector<AblationLevel>& AblationLevels();

struct LevelResult {
  AblationLevel level{};
  control::Estimate auc, qoc, energy, settling;  // over seeds
  control::Estimate achieved_energy;
  // The fleet AUC with the scene's network and with a perfect one, and per seed their ratio
  // Q_net = perfect / actual (1: the network costs nothing at this level).
  control::Estimate fleet_auc, fleet_auc_perfect, q_net;
  int physical_faults = 0;             // runs (of either network) in which a body left the floor
  int diverged = 0;                    // runs that diverged
  double contact_episodes_mean = 0.0;  // per run, mean over seeds
  double deadlocks_mean = 0.0;
  double real_time_factor = 0.0;     // mean over seeds
  sim::ClosedLoopResult first_seed;  // for the curves figure
};

struct AblationResult {
  std::string scene;
  int robots = 0, seeds = 0;
  std::vector<LevelResult> levels;
};

// Seeds scene seed, seed + 1, ..., seed + seeds - 1 at every level. Seed k draws its own
// headings, initial layout and packets (seed 0 is the scene's), so the CIs cover layout
// variance; `fixed_layout` keeps the scene seed's layout for every seed (packets only).
core::Result<AblationResult> RunAblation(const sim::Experiment& experiment, int seeds,
                                         const control::ProgressFn& progress = {},
                                         bool fixed_layout = false);

// The levels table: the CSV and the JSON levels follow it.
const core::Columns<LevelResult>& AblationColumns();
std::string AblationCsv(const AblationResult& result);
std::string AblationMarkdown(const AblationResult& result);
std::string AblationJson(const AblationResult& result);

// Its work (sim/resources.h): every level's own model, `seeds` seeds, each with its twin.
core::WorkEstimate EstimateAblation(const sim::SceneConfig& scene, int seeds);
}  // namespace qocsim::studies
