#include "sim/run_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "core/columns.h"
#include "core/json.h"

namespace qocsim::sim {
namespace {

using nlohmann::ordered_json;

}  // namespace

namespace {

// The per-robot extremes whose fleet value is the largest over the robots: one name, unit and
// meaning for metrics.json's robots and its fleet, and the reduction in Summarise.
struct Extreme {
  std::string_view name, unit, meaning;
  double RobotOutcome::*robot;
  double FleetSummary::*fleet;
};
constexpr Extreme kExtremes[] = {
    {"point_peak_speed_mps", "m/s", "peak speed of the controlled (look-ahead) point",
     &RobotOutcome::peak_speed, &FleetSummary::peak_speed},
    {"body_peak_speed_mps", "m/s", "peak planar speed of the body", &RobotOutcome::peak_body_speed,
     &FleetSummary::peak_body_speed},
    {"drive_peak_accel_mps2", "m/s^2",
     "largest forward-speed change over 50 ms (the drive's acceleration)",
     &RobotOutcome::drive_peak_accel, &FleetSummary::drive_peak_accel},
    {"peak_step_accel_mps2", "m/s^2",
     "largest forward-speed change over one physics step (contact impulses)",
     &RobotOutcome::peak_accel, &FleetSummary::peak_accel},
    {"peak_lateral_accel_mps2", "m/s^2", "largest |v omega| of the body",
     &RobotOutcome::peak_lateral_accel, &FleetSummary::peak_lateral_accel},
    {"peak_wheel_speed_mps", "m/s", "fastest wheel surface, |v| + |omega| track / 2",
     &RobotOutcome::peak_wheel_speed, &FleetSummary::peak_wheel_speed},
    {"peak_yaw_rate_radps", "rad/s", "largest yaw rate of the body", &RobotOutcome::peak_yaw_rate,
     &FleetSummary::peak_yaw_rate},
    {"peak_motor_torque_nm", "N m", "largest wheel torque", &RobotOutcome::peak_motor_torque,
     &FleetSummary::peak_motor_torque},
    {"max_lift_m", "m", "highest the body rose off the floor", &RobotOutcome::max_lift,
     &FleetSummary::max_lift},
    {"max_penetration_m", "m", "deepest contact penetration", &RobotOutcome::max_penetration,
     &FleetSummary::max_penetration},
};

// The columns of kExtremes for a row type, read through `of`.
template <class Row, class Of>
void AppendExtremes(core::Columns<Row>& columns, Of of) {
  for (const Extreme& e : kExtremes) {
    columns.push_back({std::string(e.name), std::string(e.unit), core::CellKind::kNumber,
                       std::string(e.meaning),
                       [e, of](const Row& r) { return core::Cell(of(r, e)); }});
  }
}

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
    for (const Extreme& e : kExtremes) f.*e.fleet = std::max(f.*e.fleet, o.*e.robot);
    f.saturation += o.saturated_s;
    f.drive_energy += o.drive_energy;
    f.airborne_s += o.airborne_s;
  }
  f.least_gap = r.robots.empty() ? 0.0 : kGapCap;
  for (const auto& o : r.robots) {
    f.safety_slowed_s += o.safety.slowed_s, f.safety_stopped_s += o.safety.stopped_s;
    f.deadlocked_s += o.safety.deadlocked_s, f.deadlocks += o.safety.deadlocks;
    f.safety_interventions += o.safety.interventions;
    f.least_gap = std::min(f.least_gap, o.least_gap);
  }
  for (const auto& robot : r.delta) {
    if (!robot.empty()) f.final_max_disagreement = std::max(f.final_max_disagreement, robot.back());
  }
  std::set<std::pair<int, int>> pairs;
  for (const agv::ContactEpisode& e : r.contacts) {
    pairs.insert({e.a, e.b});
    f.contact_time += e.end - e.start;
    f.max_closing_speed = std::max(f.max_closing_speed, e.closing_speed);
    f.peak_contact_force = std::max(f.peak_contact_force, e.peak_force);
  }
  f.contact_pairs = static_cast<long>(pairs.size());
  f.contact_episodes = static_cast<long>(r.contacts.size());
  const double length = r.times.empty() ? 0.0 : r.times.back();  // T, or when it diverged
  if (length > 0 && !r.robots.empty()) f.saturation /= length * r.robots.size();
  if (f.included) {
    f.auc /= f.included, f.qoc /= f.included, f.energy /= f.included;
    f.achieved_energy /= f.included;
  }
  f.settling = f.settled ? f.settling / f.settled : std::nan("");
  return f;
}

double DisagreementGrowthRate(const ClosedLoopResult& r) {
  if (r.diverged || r.times.empty() || r.delta.empty()) return std::nan("");
  const double half = r.times.back() / 2;
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t k = 0; k < r.times.size(); ++k) {
    if (r.times[k] < half) continue;
    double worst = 0;
    for (const auto& robot : r.delta) worst = std::max(worst, robot[k]);
    if (!(worst > 0) || !std::isfinite(worst)) continue;
    const double t = r.times[k], y = std::log(worst);
    n += 1, st += t, sy += y, stt += t * t, sty += t * y;
  }
  const double denominator = n * stt - st * st;
  if (n < 4 || !(denominator > 0)) return std::nan("");
  return (n * sty - st * sy) / denominator;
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

const core::Columns<FleetRow>& FleetMetricColumns() {
  using core::Cell, core::CellKind;
  using R = FleetRow;
  auto number = [](std::string_view name, std::string_view unit, std::string_view meaning,
                   double FleetSummary::*field) {
    return core::Column<FleetRow>{std::string(name), std::string(unit), CellKind::kNumber,
                                  std::string(meaning),
                                  [field](const R& r) { return Cell(r.summary.*field); }};
  };
  auto count = [](std::string_view name, std::string_view meaning, auto FleetSummary::*field) {
    return core::Column<FleetRow>{std::string(name), "", CellKind::kInteger, std::string(meaning),
                                  [field](const R& r) { return core::Integer(r.summary.*field); }};
  };
  static const core::Columns<FleetRow> columns = [&] {
    core::Columns<FleetRow> c = {
        number("auc_mean", "s", "mean robot AUC", &FleetSummary::auc),
        {"fleet_auc", "s", CellKind::kNumber, "sum_i J_i / sum_i |delta_i(0)|^2",
         [](const R& r) { return Cell(r.fleet_auc); }},
        {"fleet_auc_perfect_network", "s", CellKind::kNumber,
         "fleet AUC of the same run with a perfect network (when it was run)",
         [](const R& r) { return Cell(r.perfect_auc); }},
        {"q_net", "", CellKind::kNumber, "fleet_auc_perfect_network / fleet_auc (1: free network)",
         [](const R& r) { return Cell(r.q_net()); }},
        number("qoc_mean", "", "mean robot QoC", &FleetSummary::qoc),
        number("control_effort_mean", "m^2/s", "mean commanded control effort, integral |u|^2",
               &FleetSummary::energy),
        number("achieved_control_effort_mean", "m^2/s",
               "mean achieved control effort, integral |v|^2 of the controlled point",
               &FleetSummary::achieved_energy),
        number("drive_energy_j", "J", "mechanical work the drives delivered, summed over robots",
               &FleetSummary::drive_energy),
        number("saturation_share", "", "share of robot-time with the command above v_max",
               &FleetSummary::saturation),
        number("airborne_robot_s", "s", "time bodies spent off the floor, summed over robots",
               &FleetSummary::airborne_s),
        number("settling_time_mean_s", "s", "mean settling time of the settled robots",
               &FleetSummary::settling),
        count("settled_robots", "robots that settled", &FleetSummary::settled),
        count("unstable_robots", "robots unstable", &FleetSummary::unstable),
        {"growth_rate_per_s", "1/s", CellKind::kNumber,
         "slope of ln max |delta| over the run's last half (> 0.1: unstable by growth)",
         [](const R& r) { return Cell(r.growth_rate); }},
        {"unstable_growth", "", CellKind::kInteger,
         "1 if the disagreement grows (growth_rate_per_s > 0.1), else 0: a sweep's mean is the "
         "share",
         [](const R& r) { return core::Integer(GrowsUnstably(r.growth_rate)); }},
        count("packets_sent", "loops started", &FleetSummary::sent),
        count("uplink_lost", "uplink packets lost", &FleetSummary::ul_lost),
        count("late", "commands discarded as late", &FleetSummary::late),
        count("downlink_lost", "downlink packets lost", &FleetSummary::dl_lost),
        count("applied_late", "commands applied in a later period", &FleetSummary::applied_late),
        count("out_of_order", "commands discarded as out of order", &FleetSummary::out_of_order),
        count("contact_pairs", "robot pairs that touched", &FleetSummary::contact_pairs),
        count("contact_episodes", "robot-robot contact episodes (gaps under 0.25 s merged)",
              &FleetSummary::contact_episodes),
        number("contact_time_s", "s", "the contact episodes' durations, summed",
               &FleetSummary::contact_time),
        number("max_closing_speed_mps", "m/s",
               "the largest closing speed along the contact normal at a first contact",
               &FleetSummary::max_closing_speed),
        number("peak_contact_force_n", "N",
               "the largest robot-robot contact impulse of one physics step / dt",
               &FleetSummary::peak_contact_force),
        number("least_gap_m", "m",
               "the least gap between two bodies over the run (exact footprints; 2: 2 m or more)",
               &FleetSummary::least_gap),
        number("final_max_disagreement_m", "m",
               "max_i |delta_i(T)|: the farthest any robot ends from its slot",
               &FleetSummary::final_max_disagreement),
        count("safety_interventions", "times the safety layer started to act, summed over robots",
              &FleetSummary::safety_interventions),
        number("safety_slowed_robot_s", "s",
               "time robots were slowed by the safety layer, summed over robots",
               &FleetSummary::safety_slowed_s),
        number("safety_stopped_robot_s", "s",
               "time robots were held (stopped) by the safety layer, summed over robots",
               &FleetSummary::safety_stopped_s),
        count("deadlocks", "deadlocks detected (held > deadlock_time while commanded to move)",
              &FleetSummary::deadlocks),
        number("deadlocked_robot_s", "s", "time robots spent deadlocked, summed over robots",
               &FleetSummary::deadlocked_s),
        {"deadlocked_at_end", "", CellKind::kInteger, "robots deadlocked when the run ended",
         [](const R& r) { return core::Integer(r.result->deadlocked_at_end); }},
        {"physics_steps", "", CellKind::kInteger, "physics steps taken",
         [](const R& r) { return core::Integer(r.result->physics_steps); }},
    };
    AppendExtremes(c, [](const R& r, const Extreme& e) { return r.summary.*e.fleet; });
    return c;
  }();
  return columns;
}

FleetRow MakeFleetRow(const ClosedLoopResult& r, const ClosedLoopResult* reference) {
  return {&r, Summarise(r), FleetAuc(r), reference ? FleetAuc(*reference) : std::nan(""),
          DisagreementGrowthRate(r)};
}

ordered_json FleetMetrics(const Experiment& run, const ClosedLoopResult& r,
                          const ClosedLoopResult* reference) {
  ordered_json out = core::JsonObject(FleetMetricColumns(), MakeFleetRow(r, reference));
  // The declared limits beside the metrics, and what is not a number.
  const agv::AgvParams& agv = run.scene.robots.agv;
  out["v_max_mps"] = agv.v_max;
  out["a_max_mps2"] = agv.a_max;
  out["omega_max_radps"] = agv.omega_max;
  out["physical_fault"] =
      r.physical_fault.empty() ? ordered_json(nullptr) : ordered_json(r.physical_fault);
  out["diverged"] = r.diverged;
  out["diverged_reason"] = r.diverged_reason;
  out["consensus_point"] = {r.consensus_point.x, r.consensus_point.y};
  return out;
}

const core::Columns<agv::ContactEpisode>& ContactColumns() {
  using core::Cell, core::CellKind;
  using E = agv::ContactEpisode;
  static const core::Columns<E> columns = {
      {"robot_a", "", CellKind::kInteger, "the pair's lower robot index",
       [](const E& e) { return core::Integer(e.a); }},
      {"robot_b", "", CellKind::kInteger, "the pair's higher robot index",
       [](const E& e) { return core::Integer(e.b); }},
      {"start_s", "s", CellKind::kNumber, "start of the first touching physics step",
       [](const E& e) { return Cell(e.start); }},
      {"end_s", "s", CellKind::kNumber,
       "end of the last touching step (touches less than 0.25 s apart are one episode)",
       [](const E& e) { return Cell(e.end); }},
      {"closing_speed_mps", "m/s", CellKind::kNumber,
       "relative speed along the contact normal before the first touch",
       [](const E& e) { return Cell(e.closing_speed); }},
      {"peak_force_n", "N", CellKind::kNumber, "the largest contact impulse of one step / dt",
       [](const E& e) { return Cell(e.peak_force); }},
  };
  return columns;
}

std::string ContactsCsv(const ClosedLoopResult& r) {
  return core::Csv(ContactColumns(), r.contacts);
}

const core::Columns<RobotRow>& RobotMetricColumns() {
  using core::Cell, core::CellKind;
  using R = RobotRow;
  auto number = [](std::string_view name, std::string_view unit, std::string_view meaning,
                   double RobotOutcome::*field) {
    return core::Column<RobotRow>{std::string(name), std::string(unit), CellKind::kNumber,
                                  std::string(meaning),
                                  [field](const R& r) { return Cell(r.outcome->*field); }};
  };
  auto count = [](std::string_view name, std::string_view meaning, auto RobotOutcome::*field) {
    return core::Column<RobotRow>{std::string(name), "", CellKind::kInteger, std::string(meaning),
                                  [field](const R& r) { return core::Integer(r.outcome->*field); }};
  };
  auto flag = [](std::string_view name, std::string_view meaning, bool RobotOutcome::*field) {
    return core::Column<RobotRow>{std::string(name), "", CellKind::kFlag, std::string(meaning),
                                  [field](const R& r) { return Cell(r.outcome->*field); }};
  };
  static const core::Columns<RobotRow> columns = [&] {
    core::Columns<RobotRow> c = {
        {"robot", "", CellKind::kInteger, "the robot",
         [](const R& r) { return core::Integer(r.index); }},
        number("auc", "s", "the robot's AUC", &RobotOutcome::auc),
        number("qoc", "", "(AUC_max - AUC) / AUC_max; 0 when unstable", &RobotOutcome::qoc),
        number("control_effort", "m^2/s", "commanded control effort, integral |u|^2",
               &RobotOutcome::energy),
        number("achieved_control_effort", "m^2/s", "achieved control effort, integral |v|^2",
               &RobotOutcome::achieved_energy),
        number("drive_energy_j", "J", "mechanical work the drive delivered",
               &RobotOutcome::drive_energy),
        number("saturated_s", "s", "time with the commanded speed above v_max",
               &RobotOutcome::saturated_s),
        number("airborne_s", "s", "time off the floor", &RobotOutcome::airborne_s),
        count("contact_episodes", "contact episodes it took part in",
              &RobotOutcome::contact_episodes),
        number("least_gap_m", "m", "its least gap to any other body (2: 2 m or more)",
               &RobotOutcome::least_gap),
        {"safety_interventions", "", CellKind::kInteger, "times the safety layer started to act",
         [](const R& r) { return core::Integer(r.outcome->safety.interventions); }},
        {"safety_slowed_s", "s", CellKind::kNumber, "time slowed by the safety layer",
         [](const R& r) { return Cell(r.outcome->safety.slowed_s); }},
        {"safety_stopped_s", "s", CellKind::kNumber, "time held by the safety layer",
         [](const R& r) { return Cell(r.outcome->safety.stopped_s); }},
        {"deadlocks", "", CellKind::kInteger, "deadlocks detected",
         [](const R& r) { return core::Integer(r.outcome->safety.deadlocks); }},
        {"deadlocked_s", "s", CellKind::kNumber, "time deadlocked",
         [](const R& r) { return Cell(r.outcome->safety.deadlocked_s); }},
        number("settling_time_s", "s", "when |delta| settled (nan: never)",
               &RobotOutcome::settling_time),
        flag("excluded", "|delta(0)| ~ 0: not counted in the fleet's means",
             &RobotOutcome::excluded),
        flag("unstable", "AUC above the threshold, or diverged", &RobotOutcome::unstable),
        count("packets_sent", "loops started", &RobotOutcome::sent),
        count("uplink_lost", "uplink packets lost", &RobotOutcome::uplink_lost),
        count("late", "commands discarded as late", &RobotOutcome::late),
        count("downlink_lost", "downlink packets lost", &RobotOutcome::downlink_lost),
        count("applied_late", "commands applied in a later period", &RobotOutcome::applied_late),
        count("out_of_order", "commands discarded as out of order", &RobotOutcome::out_of_order),
        {"d_e2e_ms", "ms", CellKind::kNumber, "the planned loop delay (empty: per-packet delays)",
         [](const R& r) {
           return r.timed ? Cell(core::NoValue{})
                          : Cell(core::ToMs(r.run->plan.robots[r.index].d_e2e_ns));
         }},
        {"p", "", CellKind::kNumber, "the planned loop reliability (empty: per-packet delays)",
         [](const R& r) {
           return r.timed ? Cell(core::NoValue{}) : Cell(r.run->loop.loops[r.index].p);
         }},
    };
    AppendExtremes(c, [](const R& r, const Extreme& e) { return r.outcome->*e.robot; });
    return c;
  }();
  return columns;
}

std::string MetricsJson(const Experiment& run, const ClosedLoopResult& r, RobotModel model,
                        const ClosedLoopResult* reference) {
  const bool timed = run.scene.scenario.PerPacketDelays();
  std::vector<RobotRow> rows;
  for (std::size_t i = 0; i < r.robots.size(); ++i) rows.push_back({&run, &r.robots[i], i, timed});
  const ordered_json robots = core::JsonArray(RobotMetricColumns(), rows);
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
