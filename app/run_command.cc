// qocsim run / validate / ablation: scene files through the closed loop.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "api/requests.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "app/video_flags.h"
#include "core/atomic_file.h"
#include "render/plot.h"
#include "sim/experiment.h"
#include "sim/packet_trace.h"
#include "sim/recording.h"
#include "sim/resources.h"
#include "sim/run_io.h"
#include "studies/ablation.h"
#include "viz/ablation_figure.h"
#include "viz/curves_figure.h"
#include "viz/run_outputs.h"
#include "viz/video_output.h"

namespace qocsim::app {
namespace {

// A user path staged inside --out (--video, --frames, --trace) must not take one of the run's own
// files.
core::Status CheckNotOwnFile(const std::filesystem::path& staged, const core::OutputDir& out,
                             const char* flag) {
  const std::filesystem::path rel = staged.lexically_relative(out.staging());
  for (const char* own :
       {"trajectory.csv", "recording.json", "metrics.json", "curves.csv", "contacts.csv",
        "plan.json", "scene.resolved.yaml", "curves.svg", "report.html"}) {
    if (rel == own) {
      return core::BadInput(fmt::format("would replace the run's own {}: give another name", own),
                            core::AtFlag(flag));
    }
  }
  return core::Ok{};
}

// A trace inside --out must not replace one of the run's own files, the video or the frames.
core::Status CheckTraceInside(const std::filesystem::path& staged, const core::OutputDir& out,
                              const viz::VideoOptions& video) {
  QOCSIM_TRY(CheckNotOwnFile(staged, out, "--trace"));
  const std::filesystem::path rel = staged.lexically_relative(out.staging());
  const bool is_video = !video.video.empty() && staged == out.StagedPath(video.video);
  const std::string frames =
      video.frames_dir.empty() ? "" : out.StagedPath(video.frames_dir).string();
  const bool in_frames = !frames.empty() && staged.string().rfind(frames, 0) == 0;
  if (rel.empty() || rel == "." || is_video || in_frames) {
    return core::BadInput("is the output directory, the video or inside the frames",
                          core::AtFlag("--trace"));
  }
  return core::Ok{};
}

struct RunOptions {
  std::string scene, out = "out/run";
  std::vector<std::string> set;
  std::string seed;  // checked as a whole number >= 0 (LoadSceneWithFlags)
  std::string model;
  int seeds = 3;
  bool fixed_layout = false;  // ablation: every seed on the scene seed's layout
  bool no_reference = false;  // skip the perfect-network run
  bool force = false;         // run work above the resource limits
  std::string trace;          // write every loop's packet history here
  viz::VideoOptions video;
};

// The scene of a command, checked whole (every model compiled) before any output exists.
core::Result<sim::Experiment> Compile(const RunOptions& o) {
  auto scene = LoadSceneWithFlags(o.scene, o.set, o.seed, o.model);
  if (!scene.ok()) return scene.error();
  return sim::CompileExperiment(*scene, sim::Stage::kModel);
}

// The --video, --frames and --trace targets, checked before any work: none may be a file the
// run itself writes, and a trace needs per-packet delays.
core::Status CheckRunTargets(const RunOptions& o, const sim::SceneConfig& scene,
                             const core::OutputDir& outputs) {
  for (const auto& [path, flag] :
       {std::pair{o.video.video, "--video"}, std::pair{o.video.frames_dir, "--frames"}}) {
    if (const auto inside = outputs.StagedPath(path); !inside.empty()) {
      QOCSIM_TRY(CheckNotOwnFile(inside, outputs, flag));
    }
  }
  if (o.trace.empty()) return core::Ok{};
  if (!scene.scenario.PerPacketDelays()) {
    return core::BadInput(
        "the slot model draws no packet times: trace a scene with network.link: measured (or "
        "network.trace)",
        core::AtFlag("--trace"));
  }
  const std::filesystem::path trace_inside = outputs.StagedPath(o.trace);
  if (trace_inside.empty()) return core::CheckOutputFile(o.trace, "--trace");
  return CheckTraceInside(trace_inside, outputs, o.video);
}

int RunScene(const RunOptions& o) {
  auto run = Compile(o);
  if (!run.ok()) return ReportError(run.error());
  if (auto st = viz::ValidateVideoOptions(o.video, run->scene.robots_count()); !st.ok()) {
    return ReportError(st.error());
  }
  const sim::SceneConfig* scene = &run->scene;
  const auto frame_interval_ns = static_cast<core::TimeNs>(std::llround(1e9 / o.video.fps));
  core::WorkEstimate work = sim::EstimateRun(*scene, o.no_reference ? 1 : 2, frame_interval_ns);
  if (!o.video.video.empty() || !o.video.frames_dir.empty()) {
    const auto frames = static_cast<std::size_t>(scene->horizon_ns() / frame_interval_ns + 1);
    work = core::Combine(work, viz::RenderWork(frames, scene->robots_count(), o.video));
  }
  if (auto st = core::CheckResources(work, o.force, scene->Where("simulation.horizon")); !st.ok()) {
    return ReportError(st.error());
  }
  auto outputs = core::OutputDir::Open(o.out);
  if (!outputs.ok()) return ReportError(outputs.error());
  if (auto st = CheckRunTargets(o, *scene, *outputs); !st.ok()) return ReportError(st.error());
  auto video = viz::VideoTargets::Prepare(o.video, &*outputs);
  if (!video.ok()) return ReportError(video.error());
  const bool timed = scene->scenario.PerPacketDelays();
  const std::filesystem::path trace_inside = outputs->StagedPath(o.trace);
  Note(fmt::format("qocsim run: {}: QoC table{}...", o.scene, timed ? "" : " and slot plan"));
  if (auto st = sim::CompileTo(*run, sim::Stage::kLoop); !st.ok()) return ReportError(st.error());
  run->loop.keep_trace = !o.trace.empty();
  Note(fmt::format("qocsim run: closed loop, {} robots, model {}...", scene->robots_count(),
                   sim::ToString(scene->robots.model)));
  // Progress over the periods of the run and its twin (a 20 s wheeled scene is a minute).
  const std::size_t periods =
      static_cast<std::size_t>((scene->horizon_ns() + scene->period_ns() - 1) / scene->period_ns());
  const std::size_t total = periods * (o.no_reference ? 1 : 2);
  Progress progress("qocsim run", "periods");
  std::size_t done = 0;
  auto runs = sim::RunSceneWithTwin(
      *run, !o.no_reference, frame_interval_ns,
      [&] { progress.Update(std::min(++done, total), total); },
      [&] {
        done = periods;  // the run's last period may be short: the twin starts at its half
        Note("qocsim run: the same run with a perfect network (Q_net)...");
      });
  if (!runs.ok()) return ReportError(runs.error());
  const sim::ClosedLoopResult* result = &runs->result;
  const sim::ClosedLoopResult* reference = runs->twin();
  const sim::Recording recording = sim::MakeRecording(
      *run, scene->robots.model, *result, std::filesystem::path(o.scene).stem().string());
  if (auto st = viz::WriteRunFiles(o.scene, *run, *runs, recording, o.video.video, *outputs);
      !st.ok()) {
    return ReportError(st.error());
  }
  const std::string trace_csv = o.trace.empty() ? "" : sim::TraceCsv(result->trace);
  if (!trace_inside.empty()) {
    const std::string name = trace_inside.lexically_relative(outputs->staging()).string();
    if (auto st = outputs->Write(name, trace_csv); !st.ok()) return ReportError(st.error());
  }
  if (!o.video.video.empty() || !o.video.frames_dir.empty()) {
    Note(fmt::format("qocsim run: rendering {} frames...", recording.frames.size()));
    Progress frames("qocsim run", "frames");
    if (auto st = viz::RenderRecording(recording, video->staged(), frames.Callback()); !st.ok()) {
      return ReportError(st.error());
    }
  }
  if (auto st = outputs->Publish(); !st.ok()) return ReportError(st.error());
  if (auto st = video->Publish(); !st.ok()) return ReportError(st.error());
  if (!o.trace.empty() && trace_inside.empty()) {
    if (auto st = core::WriteFileAtomically(o.trace, trace_csv); !st.ok()) {
      return ReportError(st.error());
    }
  }
  std::printf("%s\n", viz::RunSummaryLine(o.scene, *scene, *result, reference, o.out).c_str());
  // Written either way; the status says the numbers are not a converging planar fleet's.
  if (result->diverged) return 1;
  return result->physical_fault.empty() ? 0 : kExitPhysicalFault;
}

int Validate(const RunOptions& o) {
  auto run = Compile(o);
  if (!run.ok()) return ReportError(run.error());
  const sim::SceneConfig& scene = run->scene;
  const std::string link =
      scene.scenario.PerPacketDelays()
          ? fmt::format("{} link, late commands {}",
                        scene.scenario.trace.empty() ? "measured" : "trace-replay",
                        control::ToString(scene.scenario.table.consensus.late_command))
          : fmt::format("scheme {}, pattern {}", static_cast<int>(scene.scenario.scheme),
                        scene.scenario.cell.grid.pattern);
  std::printf("%s: valid (%d robots, model %s, %s)\n", o.scene.c_str(), scene.robots_count(),
              sim::ToString(scene.robots.model), link.c_str());
  return 0;
}

}  // namespace

namespace {

int Ablation(const RunOptions& o) {
  auto prepared = Compile(o);
  if (!prepared.ok()) return ReportError(prepared.error());
  if (auto st = api::CheckAblation(*prepared, o.seeds, o.force, "--seeds"); !st.ok()) {
    return ReportError(st.error());
  }
  auto outputs = core::OutputDir::Open(o.out);
  if (!outputs.ok()) return ReportError(outputs.error());
  if (auto st = sim::CompileTo(*prepared, sim::Stage::kLoop); !st.ok()) {
    return ReportError(st.error());
  }
  Progress progress("qocsim ablation", "runs");
  auto result = studies::RunAblation(*prepared, o.seeds, progress.Callback(), o.fixed_layout);
  if (!result.ok()) return ReportError(result.error());
  std::vector<std::pair<std::string, sim::DisagreementCurve>> curves;
  for (const auto& l : result->levels) {
    curves.emplace_back(l.level.name, sim::DisagreementCurves(l.first_seed));
  }
  const std::string md = studies::AblationMarkdown(*result);
  for (const auto& stg :
       {outputs->Write("ablation.csv", studies::AblationCsv(*result)),
        outputs->Write("ablation.md", md),
        outputs->Write("ablation.json", studies::AblationJson(*result)),
        outputs->Write("ablation.svg", render::RenderSvg(viz::CurvesFigure(
                                           curves, "Disagreement per effect level (seed 1)"))),
        outputs->Write("ablation_network.svg",
                       render::RenderSvg(viz::AblationNetworkFigure(*result)))}) {
    if (!stg.ok()) return ReportError(stg.error());
  }
  if (auto stc = outputs->Publish(); !stc.ok()) return ReportError(stc.error());
  std::printf("%s", md.c_str());
  return 0;
}

int RenderDir(const std::string& dir, const viz::VideoOptions& v) {
  Progress progress("qocsim render", "frames");
  auto frames = viz::RenderRunDirectory(dir, v, progress.Callback());
  if (!frames.ok()) return ReportError(frames.error());
  std::printf("rendered %zu frames of %s%s%s\n", *frames, dir.c_str(),
              v.video.empty() ? "" : (" to " + v.video).c_str(),
              v.frames_dir.empty() ? "" : (" and " + v.frames_dir).c_str());
  return 0;
}

}  // namespace

CommandRunner RegisterRenderCommand(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto v = std::make_shared<viz::VideoOptions>();
  app.add_option("dir", *dir, "Output directory of a qocsim run")->required();
  AddVideoOptions(app, *v, true);
  AddForceFlag(app, v->force);
  return [dir, v] { return RenderDir(*dir, *v); };
}

CommandRunner RegisterRunCommand(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  app.add_option("scene", o->scene, "Scene file (YAML)")->required();
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  app.add_option("--seed", o->seed, "Override simulation.seed");
  app.add_option("--trace", o->trace,
                 "Write every loop's packet history (CSV, docs/model.md §4b; per-packet delays)");
  app.add_option("--model", o->model,
                 "Override robots.model: ideal | limited | rigid | wheeled | tyre");
  app.add_option("--set", o->set, "Override any scene value: key.path=value (repeatable)");
  app.add_flag("--no-reference", o->no_reference,
               "Skip the perfect-network run behind Q_net (halves the time of physical runs)");
  AddForceFlag(app, o->force);
  AddVideoOptions(app, o->video, true);
  return [o] { return RunScene(*o); };
}

CommandRunner RegisterValidateCommand(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  app.add_option("scene", o->scene, "Scene file (YAML)")->required();
  app.add_option("--set", o->set, "Override any scene value: key.path=value (repeatable)");
  return [o] { return Validate(*o); };
}

CommandRunner RegisterAblationCommand(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  o->out = "out/ablation";
  app.add_option("scene", o->scene, "Scene file (YAML)")->required();
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  app.add_option("--seeds", o->seeds, "Seeds per effect level")->capture_default_str();
  app.add_flag("--fixed-layout", o->fixed_layout,
               "Every seed on the scene seed's layout and headings (seeds then vary the packets "
               "only)");
  AddForceFlag(app, o->force);
  app.add_option("--set", o->set, "Override any scene value: key.path=value (repeatable)");
  return [o] { return Ablation(*o); };
}

}  // namespace qocsim::app
