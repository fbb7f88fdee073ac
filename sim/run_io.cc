#include "sim/run_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/columns.h"
#include "core/json.h"

namespace qocsim::sim {
namespace {

using nlohmann::ordered_json;

}  // namespace

FleetSummary Summarise(const ClosedLoopResult& r) {
  FleetSummary f;
  for (const auto& o : r.robots) {
    f.sent += o.sent, f.ul_lost += o.uplink_lost, f.late += o.late, f.dl_lost += o.downlink_lost;
    f.applied_late += o.applied_late, f.out_of_order += o.out_of_order;
    if (o.excluded) continue;
    ++f.included;
    f.auc += o.auc, f.qoc += o.qoc, f.energy += o.energy, f.unstable += o.unstable;
    f.achieved_energy += o.achieved_energy;
    if (std::isfinite(o.settling_time)) f.settling += o.settling_time, ++f.settled;
  }
  for (const auto& o : r.robots) {
    f.peak_speed = std::max(f.peak_speed, o.peak_speed);
    f.saturation += o.saturated_s;
    f.peak_body_speed = std::max(f.peak_body_speed, o.peak_body_speed);
    f.peak_accel = std::max(f.peak_accel, o.peak_accel);
    f.peak_yaw_rate = std::max(f.peak_yaw_rate, o.peak_yaw_rate);
    f.max_lift = std::max(f.max_lift, o.max_lift);
    f.max_penetration = std::max(f.max_penetration, o.max_penetration);
    f.airborne_s += o.airborne_s;
  }
  const double length = r.times.empty() ? 0.0 : r.times.back();  // T, or when it diverged
  if (length > 0 && !r.robots.empty()) f.saturation /= length * r.robots.size();
  if (f.included) {
    f.auc /= f.included, f.qoc /= f.included, f.energy /= f.included;
    f.achieved_energy /= f.included;
  }
  f.settling = f.settled ? f.settling / f.settled : std::nan("");
  return f;
}

namespace {

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * (v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

}  // namespace

DisagreementCurve DisagreementCurves(const ClosedLoopResult& r) {
  DisagreementCurve c;
  c.t = r.times;
  for (std::size_t k = 0; k < r.times.size(); ++k) {
    std::vector<double> d;
    for (const auto& robot : r.delta) d.push_back(robot[k]);
    double sum = 0;
    for (double x : d) sum += x;
    c.mean.push_back(sum / d.size());
    c.p50.push_back(Percentile(d, 0.5));
    c.p90.push_back(Percentile(d, 0.9));
    c.max.push_back(*std::max_element(d.begin(), d.end()));
  }
  return c;
}

std::string CurvesCsv(const ClosedLoopResult& r, bool per_robot) {
  using core::Cell, core::CellKind;
  const DisagreementCurve c = DisagreementCurves(r);
  // A row is a sample index; the per-robot columns depend on the fleet.
  auto of = [](const std::vector<double>& v) {
    return [&v](const std::size_t& k) { return Cell(v[k]); };
  };
  core::Columns<std::size_t> columns = {
      {"time_s", "s", CellKind::kNumber, "sample time", of(c.t)},
      {"mean_m", "m", CellKind::kNumber, "mean |delta_i| over robots", of(c.mean)},
      {"p50_m", "m", CellKind::kNumber, "median |delta_i|", of(c.p50)},
      {"p90_m", "m", CellKind::kNumber, "90th percentile |delta_i|", of(c.p90)},
      {"max_m", "m", CellKind::kNumber, "largest |delta_i|", of(c.max)}};
  std::vector<std::string> names;
  if (per_robot) {
    for (std::size_t i = 0; i < r.delta.size(); ++i) names.push_back(fmt::format("robot{}_m", i));
    for (std::size_t i = 0; i < r.delta.size(); ++i) {
      columns.push_back({names[i], "m", CellKind::kNumber, "|delta_i| of robot i", of(r.delta[i])});
    }
  }
  std::vector<std::size_t> rows(c.t.size());
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = k;
  return core::Csv(columns, rows);
}

ordered_json FleetMetrics(const Experiment& run, const ClosedLoopResult& r,
                          const ClosedLoopResult* reference) {
  const FleetSummary f = Summarise(r);
  const double fleet_auc = FleetAuc(r);
  const double perfect = reference ? FleetAuc(*reference) : std::nan("");
  return ordered_json(
      {{"auc_mean", core::JsonNumber(f.auc)},
       {"fleet_auc", core::JsonNumber(fleet_auc)},
       // Q_net = the perfect network's fleet AUC / this run's: 1 when the network costs nothing.
       {"fleet_auc_perfect_network", core::JsonNumber(perfect)},
       {"q_net", core::JsonNumber(perfect / fleet_auc)},
       {"qoc_mean", f.qoc},
       {"energy_mean", core::JsonNumber(f.energy)},
       {"achieved_energy_mean", core::JsonNumber(f.achieved_energy)},
       {"peak_speed_mps", f.peak_speed},
       {"v_max_mps", run.scene.robots.agv.v_max},
       {"saturation_share", f.saturation},
       // The bodies against the declared limits and the floor (physics models).
       {"peak_body_speed_mps", f.peak_body_speed},
       {"peak_accel_mps2", f.peak_accel},
       {"a_max_mps2", run.scene.robots.agv.a_max},
       {"peak_yaw_rate_radps", f.peak_yaw_rate},
       {"omega_max_radps", run.scene.robots.agv.omega_max},
       {"max_lift_m", f.max_lift},
       {"max_penetration_m", f.max_penetration},
       {"airborne_robot_s", f.airborne_s},
       {"physical_fault",
        r.physical_fault.empty() ? ordered_json(nullptr) : ordered_json(r.physical_fault)},
       {"settling_time_mean_s", core::JsonNumber(f.settling)},
       {"settled_robots", f.settled},
       {"unstable_robots", f.unstable},
       {"packets_sent", f.sent},
       {"uplink_lost", f.ul_lost},
       {"late", f.late},
       {"downlink_lost", f.dl_lost},
       {"applied_late", f.applied_late},
       {"out_of_order", f.out_of_order},
       {"collisions", r.collisions},
       {"diverged", r.diverged},
       {"diverged_reason", r.diverged_reason},
       {"consensus_point", {r.consensus_point.x, r.consensus_point.y}},
       {"physics_steps", r.physics_steps}});
}

std::string MetricsJson(const Experiment& run, const ClosedLoopResult& r, RobotModel model,
                        const ClosedLoopResult* reference) {
  const bool timed = run.scene.scenario.PerPacketDelays();
  ordered_json robots = ordered_json::array();
  for (std::size_t i = 0; i < r.robots.size(); ++i) {
    const auto& o = r.robots[i];
    robots.push_back({{"robot", i},
                      {"auc", core::JsonNumber(o.auc)},
                      {"qoc", o.qoc},
                      {"energy", o.energy},
                      {"achieved_energy", o.achieved_energy},
                      {"peak_speed_mps", o.peak_speed},
                      {"saturated_s", o.saturated_s},
                      {"peak_body_speed_mps", o.peak_body_speed},
                      {"peak_accel_mps2", o.peak_accel},
                      {"peak_yaw_rate_radps", o.peak_yaw_rate},
                      {"max_lift_m", o.max_lift},
                      {"max_penetration_m", o.max_penetration},
                      {"airborne_s", o.airborne_s},
                      {"settling_time_s", core::JsonNumber(o.settling_time)},
                      {"excluded", o.excluded},
                      {"unstable", o.unstable},
                      {"packets_sent", o.sent},
                      {"uplink_lost", o.uplink_lost},
                      {"late", o.late},
                      {"downlink_lost", o.downlink_lost},
                      {"applied_late", o.applied_late},
                      {"out_of_order", o.out_of_order},
                      {"d_e2e_ms", timed ? ordered_json(nullptr)
                                         : ordered_json(core::ToMs(run.plan.robots[i].d_e2e_ns))},
                      {"p", timed ? ordered_json(nullptr) : ordered_json(run.loop.loops[i].p)}});
  }
  const double horizon = core::ToSeconds(run.scene.horizon_ns());
  ordered_json doc = {
      {"qocsim_version", QOCSIM_VERSION},
      {"scene", run.scene.source},
      {"model", ToString(model)},
      {"seed", run.scene.seed()},
      {"fleet", FleetMetrics(run, r, reference)},
      // The only part that changes from one identical run to the next.
      {"timing", {{"wall_s", r.wall_s}, {"real_time_factor", horizon / std::max(r.wall_s, 1e-9)}}},
      {"link", timed ? (run.scene.scenario.trace.empty() ? "measured" : "trace") : "slots"},
      {"plan",
       {{"scheme", static_cast<int>(run.problem.scheme)},
        {"objective", run.plan.objective},
        {"solver", run.plan.solver},
        {"status", scheduler::ToString(run.plan.status)},
        {"s0", run.plan.s0},
        {"su", run.plan.su}}},
      {"auc_max", run.table.auc_max},
      {"robots", robots}};
  return doc.dump(2) + "\n";
}

}  // namespace qocsim::sim
