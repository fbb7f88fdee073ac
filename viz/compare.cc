#include "viz/compare.h"

#include <fmt/format.h>

#include <boost/algorithm/string/classification.hpp>
#include <boost/algorithm/string/trim.hpp>
#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/resources.h"
#include "render/plot.h"
#include "sim/experiment.h"
#include "sim/recording.h"
#include "sim/resources.h"
#include "sim/run_io.h"
#include "sim/scene.h"
#include "viz/curves_figure.h"
#include "viz/html_report.h"
#include "viz/video_output.h"

namespace qocsim::viz {
namespace {

// One panel: its label, its scene overrides, whether its network is perfect.
struct PanelSpec {
  std::string label;
  std::vector<std::string> set;
  bool perfect_network = false;
};

std::string Trim(const std::string& s) {
  return boost::algorithm::trim_copy_if(s, boost::algorithm::is_any_of(" \t"));
}

core::Result<PanelSpec> ParsePanel(const std::string& text, const core::Where& where) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || Trim(text.substr(0, colon)).empty()) {
    return core::BadInput(
        fmt::format("'{}' is not LABEL: key=value; ... (e.g. 'ideal: robots.model=ideal', "
                    "'perfect: network=perfect')",
                    text),
        where);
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
      return core::BadInput(fmt::format("panel '{}': '{}' is not key=value", p.label, item), where);
    } else {
      p.set.push_back(item);
    }
  }
  return p;
}

// Every panel's scene compiled, and comparable (one fleet over one time), before any output
// exists; `work` gains each panel's run.
core::Status CompilePanels(const CompareRequest& r, core::TimeNs frame_interval_ns,
                           std::vector<PanelSpec>& specs, std::vector<sim::Experiment>& runs,
                           core::WorkEstimate& work) {
  const core::Where where = core::AtFlag(r.panels_name);
  for (const std::string& text : r.panels) {
    auto spec = ParsePanel(text, where);
    if (!spec.ok()) return spec.error();
    std::vector<std::string> set = r.set;
    set.insert(set.end(), spec->set.begin(), spec->set.end());
    auto scene = sim::LoadScene(r.scene, set);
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
                              where);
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
core::Status RunPanels(const CompareRequest& r, core::TimeNs frame_interval_ns,
                       const std::vector<PanelSpec>& specs, std::vector<sim::Experiment>& runs,
                       core::OutputDir& outputs, std::vector<sim::Recording>& recordings,
                       std::vector<std::pair<std::string, sim::DisagreementCurve>>& curves,
                       nlohmann::ordered_json& summary,
                       const std::function<void(const std::string&)>& note) {
  const std::string name = std::filesystem::path(r.scene).stem().string();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    sim::Experiment& run = runs[k];
    note(fmt::format("qocsim compare: panel '{}'...", specs[k].label));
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

}  // namespace

core::Result<nlohmann::ordered_json> RunCompare(const CompareRequest& r,
                                                const std::function<void(const std::string&)>& note,
                                                const control::ProgressFn& progress) {
  if (r.panels.size() < 2 || r.panels.size() > 6) {
    return core::BadInput(fmt::format("give 2 to 6 panels, got {}", r.panels.size()),
                          core::AtFlag(r.panels_name));
  }
  const bool draws = !r.video.video.empty() || !r.video.frames_dir.empty();
  std::vector<PanelSpec> specs;
  std::vector<sim::Experiment> runs;
  core::WorkEstimate work;
  const auto frame_interval_ns = static_cast<core::TimeNs>(std::llround(1e9 / r.video.fps));
  QOCSIM_TRY(CompilePanels(r, frame_interval_ns, specs, runs, work));
  QOCSIM_TRY(ValidateVideoOptions(r.video, runs.front().scene.robots_count()));
  if (draws) {
    const auto frames =
        static_cast<std::size_t>(runs.front().scene.horizon_ns() / frame_interval_ns + 1);
    work = core::Combine(work, RenderWork(frames, runs.front().scene.robots_count(), r.video));
  }
  QOCSIM_TRY(core::CheckResources(work, r.force, core::AtFlag(r.panels_name)));
  auto outputs = core::OutputDir::Open(r.out);
  if (!outputs.ok()) return outputs.error();
  auto video = VideoTargets::Prepare(r.video, &*outputs);
  if (!video.ok()) return video.error();
  std::vector<sim::Recording> recordings;
  std::vector<std::pair<std::string, sim::DisagreementCurve>> curves;
  nlohmann::ordered_json summary = nlohmann::ordered_json::array();
  QOCSIM_TRY(
      RunPanels(r, frame_interval_ns, specs, runs, *outputs, recordings, curves, summary, note));
  nlohmann::ordered_json doc{
      {"scene", r.scene}, {"seed", runs.front().scene.seed()}, {"panels", summary}};
  // report.html: the panels' metrics, their disagreement curves on one plot, the video.
  const std::string curves_svg = render::RenderSvg(
      CurvesFigure(curves, fmt::format("{}: {} panels on the same seed", r.scene, runs.size())));
  HtmlReport report;
  report.title = fmt::format("qocsim compare: {}", r.scene);
  report.command_line = CommandLine();
  report.seed = std::to_string(runs.front().scene.seed());
  report.metrics = doc;
  report.figures = {{"Mean disagreement of each panel (curves.svg)", curves_svg}};
  report.video = ReportVideoPath(*outputs, r.video.video);
  for (const auto& st : {outputs->Write("compare.json", doc.dump(2) + "\n"),
                         outputs->Write("curves.svg", curves_svg),
                         outputs->Write("report.html", RenderHtmlReport(report))}) {
    QOCSIM_TRY(st);
  }
  if (draws) {
    std::vector<Panel> panels;
    for (std::size_t k = 0; k < recordings.size(); ++k) {
      panels.push_back({&recordings[k], specs[k].label});
    }
    note(fmt::format("qocsim compare: rendering {} frames of {} panels...",
                     recordings.front().frames.size(), panels.size()));
    QOCSIM_TRY(RenderPanels(panels, video->staged(), progress));
  }
  QOCSIM_TRY(outputs->Publish());
  QOCSIM_TRY(video->Publish());
  return doc;
}

}  // namespace qocsim::viz
