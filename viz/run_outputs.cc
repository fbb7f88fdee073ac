#include "viz/run_outputs.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "render/plot.h"
#include "scheduler/plan_io.h"
#include "sim/run_io.h"
#include "viz/curves_figure.h"
#include "viz/html_report.h"
#include "viz/run_findings.h"

namespace qocsim::viz {

// A run's files into its staged output directory: the recording, metrics, curves, plan, resolved
// scene and report.
core::Status WriteRunFiles(const std::string& scene_name, const sim::Experiment& run,
                           const sim::SceneRun& runs, const sim::Recording& recording,
                           const std::string& video, core::OutputDir& outputs) {
  const sim::SceneConfig* scene = &run.scene;
  const sim::ClosedLoopResult* result = &runs.result;
  const bool timed = scene->scenario.PerPacketDelays();
  for (const auto& st : {outputs.Write("trajectory.csv", sim::TrajectoryCsv(recording)),
                         outputs.Write("recording.json", sim::RecordingJson(recording)),
                         outputs.Write("contacts.csv", sim::ContactsCsv(*result))}) {
    QOCSIM_TRY(st);
  }
  const sim::DisagreementCurve curve = sim::DisagreementCurves(*result);
  const std::string metrics = sim::MetricsJson(run, *result, scene->robots.model, runs.twin());
  const std::string curves_svg = render::RenderSvg(
      CurvesFigure({{sim::ToString(scene->robots.model), curve}},
                   fmt::format("{} ({} robots, {})", scene_name, scene->robots_count(),
                               sim::ToString(scene->robots.model))));
  const std::string resolved = sim::SceneToYaml(*scene);
  HtmlReport report;
  report.title = fmt::format("qocsim run: {}", scene_name);
  report.command_line = CommandLine();
  report.seed = std::to_string(scene->seed());
  report.metrics = nlohmann::ordered_json::parse(metrics);
  report.findings = RunFindings(sim::MakeFleetRow(*result, runs.twin()), scene->robots.agv);
  report.figures = {{"Disagreement |delta_i(t)| of every robot (curves.csv)", curves_svg}};
  report.video = ReportVideoPath(outputs, video);
  report.text_title = "Resolved scene (scene.resolved.yaml)";
  report.text = resolved;
  for (const auto& st :
       {outputs.Write("metrics.json", metrics),
        outputs.Write("curves.csv", sim::CurvesCsv(*result, scene->per_robot_curves)),
        timed ? core::Status(core::Ok{})
              : outputs.Write("plan.json", scheduler::PlanToJson(run.problem, run.plan)),
        outputs.Write("scene.resolved.yaml", resolved), outputs.Write("curves.svg", curves_svg),
        outputs.Write("report.html", RenderHtmlReport(report))}) {
    QOCSIM_TRY(st);
  }
  return core::Ok{};
}

std::string RunSummaryLine(const std::string& scene_name, const sim::SceneConfig& scene_config,
                           const sim::ClosedLoopResult& run_result,
                           const sim::ClosedLoopResult* reference, const std::string& out_dir) {
  const sim::SceneConfig* scene = &scene_config;
  const sim::ClosedLoopResult* result = &run_result;
  const bool timed = scene->scenario.PerPacketDelays();
  const sim::FleetRow row = sim::MakeFleetRow(*result, reference);
  const sim::FleetSummary& f = row.summary;
  const agv::AgvParams& agv = scene->robots.agv;
  const std::string body =
      scene->robots.model == sim::RobotModel::kIdeal
          ? ""
          : fmt::format(
                "bodies: peak speed {:.3g} m/s (v_max {:.3g}), drive acceleration {:.3g} m/s^2 "
                "(a_max {:.3g}; one-step peak {:.3g}), lateral {:.3g} m/s^2, wheel {:.3g} m/s, "
                "{:.3g} rad/s (omega_max {:.3g}), drive energy {:.4g} J, lift {:.3g} m, "
                "penetration {:.3g} m, ",
                f.peak_body_speed, agv.v_max, f.drive_peak_accel, agv.a_max, f.peak_accel,
                f.peak_lateral_accel, f.peak_wheel_speed, f.peak_yaw_rate, agv.omega_max,
                f.drive_energy, f.max_lift, f.max_penetration);
  std::string contacts;
  if (scene->robots.model != sim::RobotModel::kIdeal) {
    contacts = fmt::format(
        ", {} contact episodes ({} pairs, closing up to {:.3g} m/s), least gap "
        "{:.3g} m",
        f.contact_episodes, f.contact_pairs, f.max_closing_speed, f.least_gap);
    if (scene->robots.safety.mode != agv::SafetyMode::kOff) {
      contacts += fmt::format(", safety: {} interventions, {:.4g} robot-s held, {} deadlocks",
                              f.safety_interventions, f.safety_stopped_s, f.deadlocks);
    }
  }
  std::string verdict;
  if (result->deadlocked_at_end > 0) {
    verdict += fmt::format(", ENDED DEADLOCKED: {} robots held by the safety layer",
                           result->deadlocked_at_end);
  }
  if (result->diverged) verdict += ", DIVERGED: " + result->diverged_reason;
  if (!result->physical_fault.empty()) verdict += ", PHYSICAL FAULT: " + result->physical_fault;
  const std::string q_net = reference ? fmt::format("Q_net {:.4f}", row.q_net())
                                      : std::string("no Q_net: --no-reference");
  // An ideal point follows u = kappa sum (x_j - x_i) at once: its speed has no limit to meet.
  const char* unlimited =
      scene->robots.model == sim::RobotModel::kIdeal ? " (ideal robots: no speed limit)" : "";
  const std::string late =
      timed ? fmt::format(", {} applied late, {} out of order", f.applied_late, f.out_of_order)
            : "";
  return fmt::format(
      "{}: AUC {:.6g} s (fleet {:.6g} s, {}), QoC {:.4f}, control effort {:.6g} commanded / "
      "{:.6g} achieved m^2/s, controlled point peak speed {:.3g} m/s{}, {}"
      "{}/{} packets lost (UL {}, late {}, DL {}){}{}, {:.2f}x real time{}; wrote {}",
      scene_name, f.auc, row.fleet_auc, q_net, f.qoc, f.energy, f.achieved_energy, f.peak_speed,
      unlimited, body, f.ul_lost + f.late + f.dl_lost, f.sent, f.ul_lost, f.late, f.dl_lost, late,
      contacts, core::ToSeconds(scene->horizon_ns()) / std::max(result->wall_s, 1e-9), verdict,
      out_dir);
}

}  // namespace qocsim::viz
