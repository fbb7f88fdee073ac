// qocsim run / validate / ablation: scene files through the closed loop.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/video_output.h"
#include "core/atomic_file.h"
#include "core/parallel.h"
#include "render/plot.h"
#include "scheduler/plan_io.h"
#include "sim/recording.h"
#include "sim/run.h"

namespace qocsim::app {
namespace {

using nlohmann::ordered_json;

ordered_json Num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

struct FleetSummary {
  double auc = 0, q = 0, energy = 0, settling = 0;
  long sent = 0, ul_lost = 0, late = 0, dl_lost = 0;
  int included = 0, unstable = 0, settled = 0;
};

FleetSummary Summarise(const sim::ClosedLoopResult& r) {
  FleetSummary f;
  for (const auto& o : r.robots) {
    f.sent += o.sent, f.ul_lost += o.uplink_lost, f.late += o.late, f.dl_lost += o.downlink_lost;
    if (o.excluded) continue;
    ++f.included;
    f.auc += o.auc, f.q += o.q, f.energy += o.energy, f.unstable += o.unstable;
    if (std::isfinite(o.settling_time)) f.settling += o.settling_time, ++f.settled;
  }
  if (f.included) f.auc /= f.included, f.q /= f.included, f.energy /= f.included;
  f.settling = f.settled ? f.settling / f.settled : std::nan("");
  return f;
}

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * (v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

struct Curve {
  std::vector<double> t, mean, p50, p90, max;
};

Curve Disagreement(const sim::ClosedLoopResult& r) {
  Curve c;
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

std::string CurvesCsv(const sim::ClosedLoopResult& r, bool per_robot) {
  const Curve c = Disagreement(r);
  std::string out = "time_s,mean_m,p50_m,p90_m,max_m";
  if (per_robot) {
    for (std::size_t i = 0; i < r.delta.size(); ++i) out += fmt::format(",robot{}_m", i);
  }
  out += "\n";
  for (std::size_t k = 0; k < c.t.size(); ++k) {
    out += fmt::format("{},{},{},{},{}", c.t[k], c.mean[k], c.p50[k], c.p90[k], c.max[k]);
    if (per_robot) {
      for (const auto& robot : r.delta) out += fmt::format(",{}", robot[k]);
    }
    out += "\n";
  }
  return out;
}

std::string MetricsJson(const sim::SceneRun& run, const sim::ClosedLoopResult& r,
                        sim::RobotModel model) {
  const FleetSummary f = Summarise(r);
  ordered_json robots = ordered_json::array();
  for (std::size_t i = 0; i < r.robots.size(); ++i) {
    const auto& o = r.robots[i];
    robots.push_back({{"robot", i},
                      {"auc", Num(o.auc)},
                      {"qoc", o.q},
                      {"energy", o.energy},
                      {"settling_time_s", Num(o.settling_time)},
                      {"excluded", o.excluded},
                      {"unstable", o.unstable},
                      {"packets_sent", o.sent},
                      {"uplink_lost", o.uplink_lost},
                      {"late", o.late},
                      {"downlink_lost", o.downlink_lost},
                      {"d_e2e_ms", core::ToMs(run.plan.robots[i].d_e2e_ns)},
                      {"p", run.setup.loops[i].p}});
  }
  const double horizon = core::ToSeconds(run.scene.simulation.horizon_ns);
  ordered_json doc = {
      {"qocsim_version", QOCSIM_VERSION},
      {"scene", run.scene.source},
      {"model", sim::ToString(model)},
      {"seed", run.scene.simulation.seed},
      {"fleet",
       {{"auc_mean", Num(f.auc)},
        {"qoc_mean", f.q},
        {"energy_mean", Num(f.energy)},
        {"settling_time_mean_s", Num(f.settling)},
        {"settled_robots", f.settled},
        {"unstable_robots", f.unstable},
        {"packets_sent", f.sent},
        {"uplink_lost", f.ul_lost},
        {"late", f.late},
        {"downlink_lost", f.dl_lost},
        {"collisions", r.collisions},
        {"diverged", r.diverged},
        {"diverged_reason", r.diverged_reason},
        {"consensus_point", {r.consensus_point.x, r.consensus_point.y}},
        {"physics_steps", r.physics_steps}}},
      // The only part that changes from one identical run to the next.
      {"timing", {{"wall_s", r.wall_s}, {"real_time_factor", horizon / std::max(r.wall_s, 1e-9)}}},
      {"plan",
       {{"scheme", static_cast<int>(run.scenario.problem.scheme)},
        {"objective", run.plan.objective},
        {"solver", run.plan.solver},
        {"status", run.plan.status},
        {"s0", run.plan.s0},
        {"su", run.plan.su}}},
      {"auc_max", run.scenario.table.auc_max},
      {"robots", robots}};
  return doc.dump(2) + "\n";
}

render::Figure CurvesFigure(const std::vector<std::pair<std::string, Curve>>& curves,
                            const std::string& title) {
  render::Figure fig;
  fig.title = title;
  render::Panel panel{"disagreement |x_i - r_i - x_C|", "time [s]", "|delta| [m]", true, {}};
  for (const auto& [name, c] : curves) {
    render::Series s{name + " mean", c.t, c.mean, {}, {}, "", false, false};
    panel.series.push_back(s);
    if (curves.size() == 1) {
      panel.series.push_back({"p50", c.t, c.p50, {}, {}, "", true, false});
      panel.series.push_back({"p90", c.t, c.p90, {}, {}, "", true, false});
      panel.series.push_back({"max", c.t, c.max, {}, {}, "", true, false});
    }
  }
  fig.panels.push_back(panel);
  fig.panel_width = 760;
  return fig;
}

struct RunOptions {
  std::string scene, out = "out/run";
  std::vector<std::string> set;
  std::optional<std::uint64_t> seed;
  std::string model;
  int seeds = 3;
  VideoOptions video;
};

std::string SlotTypes(const network::SlotGrid& grid) {
  std::string types;
  for (int j = 0; j < grid.slots_per_period(); ++j) types += static_cast<char>(grid.type(j));
  return types;
}

void AddVideoOptions(CLI::App& app, VideoOptions& v, bool with_video_flag) {
  if (with_video_flag) app.add_option("--video", v.video, "Write an MP4 (H.264) of the run");
  app.add_option("--frames", v.frames_dir, "Write every frame as PNG into this directory");
  app.add_option("--fps", v.fps, "Frames per second (recording and video)")->capture_default_str();
  app.add_option("--size", v.size, "Frame size WIDTHxHEIGHT")->capture_default_str();
  app.add_option("--camera", v.camera, "top | perspective | follow")->capture_default_str();
  app.add_option("--msaa", v.msaa, "Multisampling: 1, 2, 4, 8")->capture_default_str();
  app.add_option("--mesh", v.mesh, "AGV mesh (OBJ, glTF, STL); default a box of the AGV's size");
}

core::Result<sim::SceneConfig> Load(const RunOptions& o) {
  std::vector<std::string> overrides = o.set;
  if (o.seed) overrides.push_back(fmt::format("simulation.seed={}", *o.seed));
  if (!o.model.empty()) overrides.push_back("robots.model=" + o.model);
  return sim::LoadScene(o.scene, overrides);
}

int RunScene(const RunOptions& o) {
  auto scene = Load(o);
  if (!scene.ok()) return ReportError(scene.error());
  if (auto st = ValidateVideoOptions(o.video); !st.ok()) return ReportError(st.error());
  const std::filesystem::path dir(o.out);
  if (auto st = core::EnsureDirectory(dir); !st.ok()) return ReportError(st.error());
  std::fprintf(stderr, "qocsim run: %s: QoC table and slot plan...\n", o.scene.c_str());
  auto run = sim::PrepareScene(*scene);
  if (!run.ok()) return ReportError(run.error());
  std::fprintf(stderr, "qocsim run: closed loop, %d robots, model %s...\n", scene->robots.count,
               sim::ToString(scene->robots.model));
  run->setup.frame_interval_ns = static_cast<core::TimeNs>(std::llround(1e9 / o.video.fps));
  auto result = sim::RunPrepared(*run, scene->robots.model, scene->simulation.seed);
  if (!result.ok()) return ReportError(result.error());
  run->result = *result;
  const sim::Recording recording =
      sim::MakeRecording(run->setup, *result, SlotTypes(run->scenario.problem.grid),
                         run->scenario.problem.grid.slot_ns());
  core::OutputSet outputs(dir);
  for (auto st : {outputs.Stage("trajectory.csv", sim::TrajectoryCsv(recording)),
                  outputs.Stage("recording.json", sim::RecordingJson(recording))}) {
    if (!st.ok()) return ReportError(st.error());
  }
  const Curve curve = Disagreement(*result);
  for (auto st :
       {outputs.Stage("metrics.json", MetricsJson(*run, *result, scene->robots.model)),
        outputs.Stage("curves.csv", CurvesCsv(*result, scene->per_robot_curves)),
        outputs.Stage("plan.json", scheduler::PlanToJson(run->scenario.problem, run->plan)),
        outputs.Stage("scene.resolved.yaml", sim::SceneToYaml(*scene)),
        outputs.Stage("curves.svg",
                      render::RenderSvg(CurvesFigure(
                          {{sim::ToString(scene->robots.model), curve}},
                          fmt::format("{} ({} robots, {})", o.scene, scene->robots.count,
                                      sim::ToString(scene->robots.model)))))}) {
    if (!st.ok()) return ReportError(st.error());
  }
  if (auto st = outputs.Commit(); !st.ok()) return ReportError(st.error());
  if (!o.video.video.empty() || !o.video.frames_dir.empty()) {
    std::fprintf(stderr, "qocsim run: rendering %zu frames...\n", recording.frames.size());
    if (auto st = RenderRecording(recording, o.video); !st.ok()) return ReportError(st.error());
  }
  const FleetSummary f = Summarise(*result);
  std::printf(
      "%s: AUC %.6g s, QoC %.4f, energy %.6g, %ld/%ld packets lost (UL %ld, late %ld, DL %ld), "
      "%ld collisions, %.2fx real time%s; wrote %s\n",
      o.scene.c_str(), f.auc, f.q, f.energy, f.ul_lost + f.late + f.dl_lost, f.sent, f.ul_lost,
      f.late, f.dl_lost, result->collisions,
      core::ToSeconds(scene->simulation.horizon_ns) / std::max(result->wall_s, 1e-9),
      result->diverged ? (", DIVERGED: " + result->diverged_reason).c_str() : "", o.out.c_str());
  return result->diverged ? 1 : 0;
}

int Validate(const RunOptions& o) {
  auto scene = Load(o);
  if (!scene.ok()) return ReportError(scene.error());
  std::printf("%s: valid (%d robots, model %s, scheme %d, pattern %s)\n", o.scene.c_str(),
              scene->robots.count, sim::ToString(scene->robots.model),
              static_cast<int>(scene->scheduler.scheme), scene->cell.grid.pattern.c_str());
  return 0;
}

int Ablation(const RunOptions& o) {
  auto scene = Load(o);
  if (!scene.ok()) return ReportError(scene.error());
  if (o.seeds < 2)
    return ReportError(core::BadInput(fmt::format("must be >= 2, got {}", o.seeds), "--seeds"));
  const std::filesystem::path dir(o.out);
  if (auto st = core::EnsureDirectory(dir); !st.ok()) return ReportError(st.error());
  auto prepared = sim::PrepareScene(*scene);
  if (!prepared.ok()) return ReportError(prepared.error());
  // Effect levels, each driven by the same packet trace (same seed -> same draws).
  struct Level {
    const char* name;
    sim::RobotModel model;
    bool collisions;
  };
  // MODEL.md §9: ideal -> + limits -> + rigid-body dynamics -> + wheels with friction and
  // slip -> + robot-robot collisions.
  const std::vector<Level> levels{{"ideal", sim::RobotModel::kIdeal, false},
                                  {"+limits", sim::RobotModel::kLimited, false},
                                  {"+rigid body", sim::RobotModel::kRigid, false},
                                  {"+wheels", sim::RobotModel::kWheeled, false},
                                  {"+collisions", sim::RobotModel::kWheeled, true}};
  std::vector<sim::ClosedLoopResult> results(levels.size() * o.seeds);
  std::vector<std::string> errors(results.size());
  Progress progress("qocsim ablation", "runs");
  core::ParallelFor(
      results.size(), 0,
      [&](std::size_t item) {
        const Level& level = levels[item / o.seeds];
        sim::SceneRun run = *prepared;
        run.setup.agv.collisions = level.collisions;
        auto r = sim::RunPrepared(run, level.model, scene->simulation.seed + item % o.seeds);
        if (r.ok()) {
          results[item] = std::move(*r);
        } else {
          errors[item] = r.error().What();
        }
      },
      [&](std::size_t done) { progress.Update(done, results.size()); });
  for (const auto& e : errors) {
    if (!e.empty()) return ReportError(core::RuntimeFailure(e));
  }
  std::string csv =
      "level,auc_mean,auc_ci95,qoc_mean,qoc_ci95,energy_mean,energy_ci95,settling_s,collisions_"
      "mean,real_time_factor\n";
  std::string md = fmt::format(
      "# Physical-effects ablation: {}\n\n{} robots, {} seeds per level, the same packet "
      "trace at every level.\n\n| level | AUC [s] | QoC | energy | settling [s] | collisions | x "
      "real time |\n|---|---|---|---|---|---|---|\n",
      o.scene, scene->robots.count, o.seeds);
  ordered_json levels_json = ordered_json::array();
  std::vector<std::pair<std::string, Curve>> curves;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    std::vector<FleetSummary> fs;
    double collisions = 0, rtf = 0;
    for (int k = 0; k < o.seeds; ++k) {
      const auto& r = results[l * o.seeds + k];
      fs.push_back(Summarise(r));
      collisions += r.collisions;
      rtf += core::ToSeconds(scene->simulation.horizon_ns) / std::max(r.wall_s, 1e-9);
    }
    auto stat = [&](auto field) {
      double m = 0, sq = 0;
      for (const auto& f : fs) m += field(f), sq += field(f) * field(f);
      m /= fs.size();
      const double var = std::max(0.0, (sq - fs.size() * m * m) / (fs.size() - 1));
      return std::pair{m, 1.96 * std::sqrt(var / fs.size())};
    };
    const auto auc = stat([](const FleetSummary& f) { return f.auc; });
    const auto q = stat([](const FleetSummary& f) { return f.q; });
    const auto e = stat([](const FleetSummary& f) { return f.energy; });
    const auto st = stat([](const FleetSummary& f) { return f.settling; });
    collisions /= o.seeds;
    rtf /= o.seeds;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", levels[l].name, auc.first, auc.second,
                       q.first, q.second, e.first, e.second, st.first, collisions, rtf);
    md += fmt::format(
        "| {} | {:.5g} ± {:.2g} | {:.4f} ± {:.2g} | {:.5g} ± {:.2g} | {:.3f} | {:.1f} | {:.1f} |\n",
        levels[l].name, auc.first, auc.second, q.first, q.second, e.first, e.second, st.first,
        collisions, rtf);
    levels_json.push_back({{"level", levels[l].name},
                           {"auc_mean", Num(auc.first)},
                           {"auc_ci95", Num(auc.second)},
                           {"qoc_mean", q.first},
                           {"qoc_ci95", q.second},
                           {"energy_mean", Num(e.first)},
                           {"energy_ci95", Num(e.second)},
                           {"settling_s", Num(st.first)},
                           {"collisions_mean", collisions},
                           {"real_time_factor", rtf}});
    curves.emplace_back(levels[l].name, Disagreement(results[l * o.seeds]));
  }
  core::OutputSet outputs(dir);
  for (auto stg :
       {outputs.Stage("ablation.csv", csv), outputs.Stage("ablation.md", md),
        outputs.Stage(
            "ablation.json",
            ordered_json{{"scene", o.scene}, {"seeds", o.seeds}, {"levels", levels_json}}.dump(2) +
                "\n"),
        outputs.Stage("ablation.svg", render::RenderSvg(CurvesFigure(
                                          curves, "Disagreement per effect level (seed 1)")))}) {
    if (!stg.ok()) return ReportError(stg.error());
  }
  if (auto stc = outputs.Commit(); !stc.ok()) return ReportError(stc.error());
  std::printf("%s", md.c_str());
  return 0;
}

int RenderDir(const std::string& dir, const VideoOptions& v) {
  if (v.video.empty() && v.frames_dir.empty()) {
    return ReportError(core::BadInput("nothing to write: give --video and/or --frames", "--video"));
  }
  if (auto st = ValidateVideoOptions(v); !st.ok()) return ReportError(st.error());
  auto recording = sim::LoadRecording(dir);
  if (!recording.ok()) return ReportError(recording.error());
  if (auto st = RenderRecording(*recording, v); !st.ok()) return ReportError(st.error());
  std::printf("rendered %zu frames of %s%s%s\n", recording->frames.size(), dir.c_str(),
              v.video.empty() ? "" : (" to " + v.video).c_str(),
              v.frames_dir.empty() ? "" : (" and " + v.frames_dir).c_str());
  return 0;
}

}  // namespace

CommandRunner RegisterRenderCommand(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto v = std::make_shared<VideoOptions>();
  app.add_option("dir", *dir, "Output directory of a qocsim run")->required();
  app.add_option("--video", v->video, "Write an MP4 (H.264)");
  AddVideoOptions(app, *v, false);
  return [dir, v] { return RenderDir(*dir, *v); };
}

CommandRunner RegisterRunCommand(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  app.add_option("scene", o->scene, "Scene file (YAML)")->required();
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  app.add_option("--seed", o->seed, "Override simulation.seed");
  app.add_option("--model", o->model, "Override robots.model: ideal | limited | rigid | wheeled");
  app.add_option("--set", o->set, "Override any scene value: key.path=value (repeatable)");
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
  app.add_option("--set", o->set, "Override any scene value: key.path=value (repeatable)");
  return [o] { return Ablation(*o); };
}

}  // namespace qocsim::app
