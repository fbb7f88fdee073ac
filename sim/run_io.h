#pragma once
// What `qocsim run` writes of a closed-loop run: the fleet summary, the disagreement curves
// (curves.csv) and metrics.json with its schema.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/columns.h"
#include "sim/closed_loop.h"
#include "sim/experiment.h"

namespace qocsim::sim {

// Fleet means over the robots that are not excluded; packet counts over all robots.
struct FleetSummary {
  double auc = 0, qoc = 0, energy = 0, settling = 0;
  double achieved_energy = 0;  // mean over the included robots [m^2/s]
  double peak_speed = 0;       // the fastest robot's controlled point [m/s]
  double saturation = 0;       // share of robot-time with the command above v_max
  // The extremes over the robots' bodies (physics models).
  double peak_body_speed = 0, peak_accel = 0, peak_yaw_rate = 0, max_lift = 0;
  double max_penetration = 0, airborne_s = 0;  // airborne: summed over the robots [s]
  double drive_peak_accel = 0, peak_lateral_accel = 0, peak_wheel_speed = 0;
  double peak_motor_torque = 0;  // [N m]
  double drive_energy = 0;       // summed over the robots [J]
  long sent = 0, ul_lost = 0, late = 0, dl_lost = 0;
  long applied_late = 0, out_of_order = 0;  // per-packet delays
  int included = 0, unstable = 0, settled = 0;
  // Contacts between robots (physics models): distinct pairs, episodes, their summed duration
  // [s], the largest closing speed at a first contact [m/s] and contact force [N].
  long contact_pairs = 0, contact_episodes = 0;
  double contact_time = 0, max_closing_speed = 0, peak_contact_force = 0;
  // The safety layer, summed over the robots: robot-seconds slowed, held and deadlocked.
  double safety_slowed_s = 0, safety_stopped_s = 0, deadlocked_s = 0;
  long safety_interventions = 0, deadlocks = 0;
  double least_gap = 0;               // between any two bodies over the run [m], up to kGapCap
  double final_max_disagreement = 0;  // max_i |delta_i(T)| [m]: the farthest from its slot
};
FleetSummary Summarise(const ClosedLoopResult& result);

// Instability by growth: the least-squares slope of ln max_i |delta_i(t)| over the last half of
// the run [1/s]. A converging loop has a negative slope, one at its noise floor about 0; a loop
// whose disagreement grows (an unstable or limit-cycling loop on its way out) a positive one.
// NaN for a run too short to fit (fewer than 4 samples in its last half) or that diverged.
double DisagreementGrowthRate(const ClosedLoopResult& result);
// The rate above which a run is unstable: ln max |delta| rising by 0.01 per second (1% a second
// over the run's last half: its disagreement is not decaying). The validity map's kappa N tau =
// 0.8 cells on formation_keeping_80_wheeled grow at 0.044-0.41 /s; 60 runs of the shipped
// wheeled scenes (the tyre matrix) stay below 0.00076 /s.
inline constexpr double kUnstableGrowthPerS = 0.01;
inline bool GrowsUnstably(double growth_rate) { return growth_rate > kUnstableGrowthPerS; }

// |delta| over time: mean and percentiles over the robots at every sample.
struct DisagreementCurve {
  std::vector<double> t, mean, p50, p90, max;
};
DisagreementCurve DisagreementCurves(const ClosedLoopResult& result);

// curves.csv: time_s,mean_m,p50_m,p90_m,max_m (and robot<i>_m columns when `per_robot`).
std::string CurvesCsv(const ClosedLoopResult& result, bool per_robot);

// metrics.json: per robot and for the fleet; the timing block is the only part that changes
// from one identical run to the next.
// `reference`: the same run with a perfect network (Q_net), when it was run.
// The fleet block of metrics.json: its numeric metrics (what a sweep may average) in these
// columns, then the declared limits, the fault, divergence and the consensus point.
struct FleetRow {
  const ClosedLoopResult* result;
  FleetSummary summary;
  double fleet_auc, perfect_auc;  // perfect: NaN when the twin was not run
  double growth_rate;             // DisagreementGrowthRate, found once per row
  double q_net() const { return perfect_auc / fleet_auc; }  // 1: the network costs nothing
};
// The row of a run and, when it was run, its perfect-network twin.
FleetRow MakeFleetRow(const ClosedLoopResult& result, const ClosedLoopResult* reference);
const core::Columns<FleetRow>& FleetMetricColumns();
nlohmann::ordered_json FleetMetrics(const Experiment& experiment, const ClosedLoopResult& result,
                                    const ClosedLoopResult* reference = nullptr);
// contacts.csv: a row per robot-robot contact episode, in these columns.
const core::Columns<agv::ContactEpisode>& ContactColumns();
std::string ContactsCsv(const ClosedLoopResult& result);

// metrics.json's robots, in these columns.
struct RobotRow {
  const Experiment* run;
  const RobotOutcome* outcome;
  std::size_t index;
  bool timed;  // per-packet delays: no planned delay or reliability
};
const core::Columns<RobotRow>& RobotMetricColumns();
std::string MetricsJson(const Experiment& experiment, const ClosedLoopResult& result,
                        RobotModel model, const ClosedLoopResult* reference = nullptr);

}  // namespace qocsim::sim
