// qocsim compare: the same scene run in two or more variants on the same seed (so the same
// packet draws), drawn side by side with each panel labelled: ideal against physical robots,
// one ablation level or scheme against another, the actual network against a perfect one.
#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/video_flags.h"
#include "core/atomic_file.h"
#include "sim/experiment.h"
#include "sim/recording.h"
#include "sim/resources.h"
#include "sim/run_io.h"
#include "viz/curves_figure.h"
#include "viz/html_report.h"
#include "viz/video_output.h"

namespace qocsim::app {
namespace {

struct CompareOptions {
  std::string scene, out = "out/compare", seed;
  std::vector<std::string> panels;  // "LABEL: key=value; key=value"
  bool force = false;
  viz::VideoOptions video;
};

// One panel: its label, its scene overrides, whether its network is perfect.
struct PanelSpec {
  std::string label;
  std::vector<std::string> set;
  bool perfect_network = false;
};

std::string Trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

core::Result<PanelSpec> ParsePanel(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || Trim(text.substr(0, colon)).empty()) {
    return core::BadInput(
        fmt::format("'{}' is not LABEL: key=value; ... (e.g. 'ideal: robots.model=ideal', "
                    "'perfect: network=perfect')",
                    text),
        core::AtFlag("--panel"));
  }
  PanelSpec p;
  p.label = Trim(text.substr(0, colon));
  std::string rest = text.substr(colon + 1);
  for (std::size_t start = 0; start <= rest.size();) {
    const auto end = std::min(rest.find(';', start), rest.size());
    const std::string item = Trim(rest.substr(start, end - start));
    start = end + 1;
    if (item.empty()) continue;
    if (item == "network=perfect") {
      p.perfect_network = true;
    } else if (item.find('=') == std::string::npos) {
      return core::BadInput(fmt::format("panel '{}': '{}' is not key=value", p.label, item),
                            core::AtFlag("--panel"));
    } else {
      p.set.push_back(item);
    }
  }
  return p;
}

// Every panel's scene compiled, and comparable (one fleet over one time), before any output
// exists; `work` gains each panel's run.
core::Status CompilePanels(const CompareOptions& o, core::TimeNs frame_interval_ns,
                           std::vector<PanelSpec>& specs, std::vector<sim::Experiment>& runs,
                           core::WorkEstimate& work) {
  for (const std::string& text : o.panels) {
    auto spec = ParsePanel(text);
    if (!spec.ok()) return spec.error();
    auto scene = LoadSceneWithFlags(o.scene, spec->set, o.seed, "");
    if (!scene.ok()) {
      core::Error e = scene.error();
      e.message = fmt::format("panel '{}': {}", spec->label, e.message);
      return e;
    }
    auto run = sim::CompileExperiment(*scene, sim::Stage::kModel);
    if (!run.ok()) return run.error();
    if (!runs.empty()) {
      const sim::SceneConfig& a = runs.front().scene;
      const sim::SceneConfig& b = run->scene;
      const auto differs = [&](const char* what, auto x, auto y) {
        return core::BadInput(fmt::format("panel '{}' has {} {} where panel '{}' has {}: panels "
                                          "must show the same fleet over the same time",
                                          spec->label, what, y, specs.front().label, x),
                              core::AtFlag("--panel"));
      };
      if (a.robots_count() != b.robots_count()) {
        return differs("robots", a.robots_count(), b.robots_count());
      }
      if (a.period_ns() != b.period_ns()) {
        return differs("period_ns", a.period_ns(), b.period_ns());
      }
      if (a.horizon_ns() != b.horizon_ns()) {
        return differs("horizon_ns", a.horizon_ns(), b.horizon_ns());
      }
    }
    work = core::Combine(work, sim::EstimateRun(run->scene, 1, frame_interval_ns));
    specs.push_back(std::move(*spec));
    runs.push_back(std::move(*run));
  }
  return core::Ok{};
}

// Each panel's closed loop, its recording and files under panel_K/, and its summary.
core::Status RunPanels(const CompareOptions& o, core::TimeNs frame_interval_ns,
                       const std::vector<PanelSpec>& specs, std::vector<sim::Experiment>& runs,
                       core::OutputDir& outputs, std::vector<sim::Recording>& recordings,
                       std::vector<std::pair<std::string, sim::DisagreementCurve>>& curves,
                       nlohmann::ordered_json& summary) {
  const std::string name = std::filesystem::path(o.scene).stem().string();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    sim::Experiment& run = runs[k];
    Note(fmt::format("qocsim compare: panel '{}'...", specs[k].label));
    QOCSIM_TRY(sim::CompileTo(run, sim::Stage::kLoop));
    auto result = sim::RunExperiment(run, run.scene.robots.model, run.scene.seed(),
                                     frame_interval_ns, specs[k].perfect_network);
    if (!result.ok()) return result.error();
    recordings.push_back(sim::MakeRecording(run, run.scene.robots.model, *result, name));
    const std::string dir = fmt::format("panel_{}", k + 1);
    for (const auto& st :
         {outputs.Write(dir + "/trajectory.csv", sim::TrajectoryCsv(recordings.back())),
          outputs.Write(dir + "/recording.json", sim::RecordingJson(recordings.back())),
          outputs.Write(dir + "/scene.resolved.yaml", sim::SceneToYaml(run.scene))}) {
      QOCSIM_TRY(st);
    }
    const sim::FleetSummary f = sim::Summarise(*result);
    curves.emplace_back(specs[k].label, sim::DisagreementCurves(*result));
    summary.push_back({{"label", specs[k].label},
                       {"directory", dir},
                       {"set", specs[k].set},
                       {"perfect_network", specs[k].perfect_network},
                       {"model", sim::ToString(run.scene.robots.model)},
                       {"fleet_auc_s", sim::FleetAuc(*result)},
                       {"qoc", f.qoc},
                       {"loops_lost", f.ul_lost + f.late + f.dl_lost},
                       {"loops_sent", f.sent},
                       {"contact_episodes", f.contact_episodes},
                       {"safety_interventions", f.safety_interventions},
                       {"deadlocks", f.deadlocks},
                       {"diverged", result->diverged},
                       {"physical_fault", result->physical_fault}});
  }
  return core::Ok{};
}

int Compare(const CompareOptions& o) {
  if (o.panels.size() < 2 || o.panels.size() > 6) {
    return ReportError(core::BadInput(fmt::format("give 2 to 6 panels, got {}", o.panels.size()),
                                      core::AtFlag("--panel")));
  }
  if (o.video.video.empty() && o.video.frames_dir.empty()) {
    return ReportError(
        core::BadInput("nothing to draw: give --video and/or --frames", core::AtFlag("--video")));
  }
  std::vector<PanelSpec> specs;
  std::vector<sim::Experiment> runs;
  core::WorkEstimate work;
  const auto frame_interval_ns = static_cast<core::TimeNs>(std::llround(1e9 / o.video.fps));
  if (auto st = CompilePanels(o, frame_interval_ns, specs, runs, work); !st.ok()) {
    return ReportError(st.error());
  }
  if (auto st = viz::ValidateVideoOptions(o.video, runs.front().scene.robots_count()); !st.ok()) {
    return ReportError(st.error());
  }
  const auto frames =
      static_cast<std::size_t>(runs.front().scene.horizon_ns() / frame_interval_ns + 1);
  work = core::Combine(work, viz::RenderWork(frames, runs.front().scene.robots_count(), o.video));
  if (auto st = core::CheckResources(work, o.force, core::AtFlag("--panel")); !st.ok()) {
    return ReportError(st.error());
  }
  auto outputs = core::OutputDir::Open(o.out);
  if (!outputs.ok()) return ReportError(outputs.error());
  auto video = viz::VideoTargets::Prepare(o.video, &*outputs);
  if (!video.ok()) return ReportError(video.error());
  std::vector<sim::Recording> recordings;
  std::vector<std::pair<std::string, sim::DisagreementCurve>> curves;
  nlohmann::ordered_json summary = nlohmann::ordered_json::array();
  if (auto st = RunPanels(o, frame_interval_ns, specs, runs, *outputs, recordings, curves, summary);
      !st.ok()) {
    return ReportError(st.error());
  }
  const nlohmann::ordered_json doc{
      {"scene", o.scene}, {"seed", runs.front().scene.seed()}, {"panels", summary}};
  // report.html: the panels' metrics, their disagreement curves on one plot, the video.
  const std::string curves_svg = render::RenderSvg(viz::CurvesFigure(
      curves, fmt::format("{}: {} panels on the same seed", o.scene, runs.size())));
  viz::HtmlReport report;
  report.title = fmt::format("qocsim compare: {}", o.scene);
  report.command_line = viz::CommandLine();
  report.seed = std::to_string(runs.front().scene.seed());
  report.metrics = doc;
  report.figures = {{"Mean disagreement of each panel (curves.svg)", curves_svg}};
  report.video = viz::ReportVideoPath(*outputs, o.video.video);
  for (const auto& st : {outputs->Write("compare.json", doc.dump(2) + "\n"),
                         outputs->Write("curves.svg", curves_svg),
                         outputs->Write("report.html", viz::RenderHtmlReport(report))}) {
    if (!st.ok()) return ReportError(st.error());
  }
  std::vector<viz::Panel> panels;
  for (std::size_t k = 0; k < recordings.size(); ++k) {
    panels.push_back({&recordings[k], specs[k].label});
  }
  Note(fmt::format("qocsim compare: rendering {} frames of {} panels...",
                   recordings.front().frames.size(), panels.size()));
  if (auto st = viz::RenderPanels(panels, video->staged()); !st.ok())
    return ReportError(st.error());
  if (auto st = outputs->Publish(); !st.ok()) return ReportError(st.error());
  if (auto st = video->Publish(); !st.ok()) return ReportError(st.error());
  for (const auto& p : summary) {
    std::printf(
        "%-24s fleet AUC %.6g s, QoC %.4f, %ld/%ld loops lost, %ld contact episodes, %ld safety "
        "interventions, %ld deadlocks\n",
        p["label"].get<std::string>().c_str(), p["fleet_auc_s"].get<double>(),
        p["qoc"].get<double>(), p["loops_lost"].get<long>(), p["loops_sent"].get<long>(),
        p["contact_episodes"].get<long>(), p["safety_interventions"].get<long>(),
        p["deadlocks"].get<long>());
  }
  std::printf("wrote %s\n", o.out.c_str());
  return 0;
}

}  // namespace

CommandRunner RegisterCompareCommand(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  o->video.size = "1920x720";
  app.add_option("scene", o->scene, "Scene file (YAML)")->required();
  app.add_option("--panel", o->panels,
                 "A panel: 'LABEL: key=value; ...' (scene overrides as --set; network=perfect "
                 "for a perfect network); 2 to 6, left to right")
      ->required();
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  app.add_option("--seed", o->seed, "Override simulation.seed (the same for every panel)");
  AddForceFlag(app, o->force);
  AddVideoOptions(app, o->video, true);
  return [o] { return Compare(*o); };
}

}  // namespace qocsim::app
