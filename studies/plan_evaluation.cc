#include "studies/plan_evaluation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "control/dense_moments.h"
#include "control/monte_carlo.h"

namespace qocsim::studies {
namespace {

constexpr std::uint64_t kPlanStream = 0x504C414EULL;  // "PLAN"

}  // namespace

core::Result<PlanEvaluation> EvaluatePlan(const scheduler::SlotProblem& problem,
                                          const scheduler::SlotPlan& plan,
                                          const PlanEvaluationConfig& c) {
  const int n = static_cast<int>(plan.robots.size());
  if (n == 0 || plan.s0 < 0) return core::BadInput("the plan has no robots", core::AtKey("plan"));
  if (!c.scenario) return core::BadInput("no scenario", core::AtKey("scenario"));
  const sim::ScenarioConfig& sc = *c.scenario;
  const control::QocTableConfig t = sim::TableConfigFor(sc);
  control::ConsensusConfig k = t.consensus;
  k.robots = n;
  k.sample_offset_ns = problem.grid.SlotStart(plan.s0);
  auto model = control::ConsensusModel::Make(k);
  if (!model.ok()) return model.error();
  if (!c.backhaul) return core::BadInput("no backhaul delay law", core::AtKey("backhaul"));
  const network::DelayLaw& backhaul = *c.backhaul;
  if (c.runs < 2)
    return core::BadInput(fmt::format("must be >= 2, got {}", c.runs), core::AtKey("runs"));

  std::vector<control::LoopParams> loops;
  PlanEvaluation out;
  for (const auto& r : plan.robots) {
    const core::TimeNs deadline =
        sc.rule == scheduler::ReliabilityRule::kAlloc ? r.d_alloc_ns : r.d_e2e_ns;
    loops.push_back(control::LoopParams::Decomposed(
        r.d_e2e_ns, t.q_ul, backhaul.Cdf(core::ToSeconds(deadline)), t.q_dl));
    out.qoc_pred_mean += r.q;
    out.delay_mean_ms += core::ToMs(r.d_e2e_ns);
  }
  out.qoc_pred_mean /= n;
  out.delay_mean_ms /= n;
  struct RunSummary {
    double qoc_sum = 0, auc_sum = 0, energy_sum = 0;
    control::RunMetrics::FleetSums fleet;
    int included = 0, unstable = 0;
    bool diverged = false;
    std::vector<double> robot_qoc;
  };
  const std::vector<RunSummary> runs = control::RunMonteCarlo<
      RunSummary>(1, static_cast<std::size_t>(c.runs), t.threads, [&](std::size_t, std::size_t r) {
    core::RandomStream layout_rng = control::LayoutStream(t.seed, r);
    const auto initial = control::UniformSquareLayout(n, t.square_side, layout_rng);
    core::RandomLanes rng(t.seed, {kPlanStream, r});
    const control::RunMetrics m = control::SimulateRun(*model, {&initial, nullptr, &loops}, rng);
    RunSummary s;
    s.diverged = m.diverged;
    s.fleet = m.Fleet();
    s.robot_qoc.assign(n, 0.0);
    for (int i = 0; i < n; ++i) {
      const auto& rm = m.robots[i];
      const double q = control::RobotQoc(rm.auc, c.auc_max, k.unstable_auc);
      s.robot_qoc[i] = q;
      if (rm.excluded) continue;
      s.qoc_sum += q;
      s.auc_sum += rm.auc;
      s.energy_sum += rm.energy;
      s.unstable += rm.unstable;
      ++s.included;
    }
    return s;
  });
  double included = 0, qoc = 0, auc = 0, energy = 0, unstable = 0;
  std::vector<double> run_means, costs, spreads, stable_auc, stable_energy;
  out.robot_qoc_sim.assign(n, 0.0);
  for (const RunSummary& s : runs) {
    if (!s.diverged && s.included > 0) {
      stable_auc.push_back(s.auc_sum / s.included);
      stable_energy.push_back(s.energy_sum / s.included);
    }
    costs.push_back(s.fleet.cost);
    spreads.push_back(s.fleet.delta0_sq);
    included += s.included;
    qoc += s.qoc_sum;
    auc += s.auc_sum;
    energy += s.energy_sum;
    unstable += s.unstable;
    out.diverged_runs += s.diverged;
    run_means.push_back(s.included ? s.qoc_sum / s.included : 0.0);
    for (int i = 0; i < n; ++i) out.robot_qoc_sim[i] += s.robot_qoc[i] / c.runs;
  }
  out.qoc_sim_mean = qoc / included;
  out.auc_mean = auc / included;
  out.energy_mean = energy / included;
  out.unstable_fraction = unstable / included;
  out.qoc_sim_ci95 = control::EstimateMean(run_means).ci95;
  out.diverged_share = static_cast<double>(out.diverged_runs) / c.runs;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  if (!stable_auc.empty()) {
    out.auc_mean_stable = control::EstimateMean(stable_auc).mean;
    out.energy_mean_stable = control::EstimateMean(stable_energy).mean;
    out.auc_median_stable = median(stable_auc);
    out.energy_median_stable = median(stable_energy);
  }
  const control::Estimate fleet = control::EstimateRatio(costs, spreads);
  out.fleet_auc_sim = fleet.mean;
  out.fleet_auc_sim_ci95 = fleet.ci95;
  auto fleet_qoc = [&](double a) { return control::RobotQoc(a, c.auc_max, k.unstable_auc); };
  out.qoc_fleet_sim = fleet_qoc(fleet.mean);
  // Q is clipped to [0, 1]: its CI is the image of the AUC's, half its width. A diverged run
  // makes the mean AUC infinite and Q exactly 0.
  if (!std::isfinite(fleet.mean)) {
    out.qoc_fleet_sim_ci95 = 0.0;
  } else if (std::isfinite(fleet.ci95)) {
    out.qoc_fleet_sim_ci95 = 0.5 * (fleet_qoc(std::max(fleet.mean - fleet.ci95, 0.0)) -
                                    fleet_qoc(fleet.mean + fleet.ci95));
  } else {
    out.qoc_fleet_sim_ci95 = std::numeric_limits<double>::quiet_NaN();
  }
  if (const auto exact = control::ExactForUniformSquare(*model, loops, t.square_side); exact.ok()) {
    out.fleet_auc_exact = exact->fleet_auc;
    out.qoc_fleet_exact = fleet_qoc(exact->fleet_auc);
  }
  return out;
}

}  // namespace qocsim::studies
