#pragma once
// A slot plan run in closed loop: the consensus Monte-Carlo of control/ with each robot's own
// planned delay and reliability (not only the table lookup), sampling at the plan's first UL
// slot. Gives the simulated QoC beside the plan's prediction.
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "control/consensus.h"
#include "network/delay_law.h"
#include "scheduler/slot_problem.h"
#include "sim/scenario.h"

namespace qocsim::studies {

struct PlanEvaluationConfig {
  const sim::ScenarioConfig* scenario = nullptr;  // gain, T, layouts, links, rule, seed, threads
  std::shared_ptr<const network::DelayLaw> backhaul;  // D_back, the scenario's
  int runs = 200;                                     // closed-loop runs, >= 2
  double auc_max = 1.0;  // the QoC table's: Q_i = (AUC_max - AUC_i) / AUC_max
};

struct PlanEvaluation {
  double qoc_pred_mean = 0.0;  // mean planned q
  double qoc_sim_mean = 0.0;   // mean Q_i over robots and runs
  double qoc_sim_ci95 = 0.0;   // from the run means
  double delay_mean_ms = 0.0;  // mean planned d_e2e
  double auc_mean = 0.0;       // over every run (infinite when a run diverged)
  double energy_mean = 0.0;    // idem
  double unstable_fraction = 0.0;
  int diverged_runs = 0;
  // What survives divergence: the share of runs that diverged, and the AUC and energy (each a
  // run's mean over its robots) over the runs that did not, mean and median.
  double diverged_share = 0.0;
  double auc_mean_stable = std::numeric_limits<double>::quiet_NaN();
  double auc_median_stable = std::numeric_limits<double>::quiet_NaN();
  double energy_mean_stable = std::numeric_limits<double>::quiet_NaN();
  double energy_median_stable = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> robot_qoc_sim;  // per robot, mean over runs
  // The fleet metric (sum_i J_i / sum_i |delta_i(0)|^2, docs/model.md §7), its QoC against the
  // same AUC_max. Predicted: exact moments of the loop with every robot's planned delay and
  // reliability and the rest before the first sample (NaN where exactness does not reach).
  // Simulated: over the closed-loop runs, with the delta-method CI.
  double fleet_auc_exact = std::numeric_limits<double>::quiet_NaN();
  double qoc_fleet_exact = std::numeric_limits<double>::quiet_NaN();
  double fleet_auc_sim = 0.0, fleet_auc_sim_ci95 = 0.0;
  double qoc_fleet_sim = 0.0, qoc_fleet_sim_ci95 = 0.0;
};

core::Result<PlanEvaluation> EvaluatePlan(const scheduler::SlotProblem& problem,
                                          const scheduler::SlotPlan& plan,
                                          const PlanEvaluationConfig& config);

}  // namespace qocsim::studies
