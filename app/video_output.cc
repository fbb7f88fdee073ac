#include "app/video_output.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "core/atomic_file.h"
#include "render/gl_renderer.h"
#include "render/video.h"
#include "sim/resources.h"

namespace qocsim::app {
namespace {

core::Result<std::pair<int, int>> ParseSize(const std::string& s) {
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(s.c_str(), "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w < 16 || h < 16 ||
      w > 7680 || h > 4320) {
    return core::BadInput(fmt::format("'{}' is not WIDTHxHEIGHT within 16x16..7680x4320", s),
                          "--size");
  }
  return std::pair{w, h};
}

core::Result<render::CameraPreset> ParseCamera(const std::string& s) {
  if (s == "top") return render::CameraPreset::kTop;
  if (s == "perspective") return render::CameraPreset::kPerspective;
  if (s == "follow") return render::CameraPreset::kFollow;
  return core::BadInput(fmt::format("'{}' is not top, perspective or follow", s), "--camera");
}

}  // namespace

core::Status ValidateVideoOptions(const VideoOptions& o) {
  auto size = ParseSize(o.size);
  if (!size.ok()) return size.error();
  if (!o.video.empty() && (size->first % 2 || size->second % 2)) {
    return core::BadInput("video width and height must be even", "--size");
  }
  auto cam = ParseCamera(o.camera);
  if (!cam.ok()) return cam.error();
  if (o.fps < 1 || o.fps > 240)
    return core::BadInput(fmt::format("must be 1..240, got {}", o.fps), "--fps");
  if (o.msaa != 1 && o.msaa != 2 && o.msaa != 4 && o.msaa != 8)
    return core::BadInput("must be 1, 2, 4 or 8", "--msaa");
  if (!o.mesh.empty()) {
    auto mesh = render::LoadMesh(o.mesh, 1.0, 1.0, 1.0);  // readable; fitted to the body later
    if (!mesh.ok()) {
      core::Error e = mesh.error();
      e.where = "--mesh " + e.where;
      return e;
    }
  }
  return core::Ok{};
}

core::WorkEstimate RenderWork(std::size_t frames, int robots, const VideoOptions& o) {
  const auto size = ParseSize(o.size);
  return sim::EstimateRender(frames, robots, size.ok() ? size->first : 0,
                             size.ok() ? size->second : 0);
}

core::Result<VideoTargets> VideoTargets::Prepare(const VideoOptions& o,
                                                 const core::OutputDir* out) {
  VideoTargets t;
  t.staged_ = o;
  if (!o.video.empty()) {
    const auto inside = out ? out->StagedPath(o.video) : std::filesystem::path();
    if (out && inside == out->staging()) {
      return core::BadInput("is the output directory itself: give a file path", "--video");
    }
    if (inside.empty()) {
      QOCSIM_TRY(core::CheckOutputFile(o.video, "--video"));
    } else {
      t.staged_.video = inside.string();
    }
  }
  if (!o.frames_dir.empty()) {
    const auto inside = out ? out->StagedPath(o.frames_dir) : std::filesystem::path();
    if (inside.empty()) {
      auto frames = core::OutputDir::Open(o.frames_dir, "--frames");
      if (!frames.ok()) return frames.error();
      t.frames_.emplace(std::move(*frames));
      t.staged_.frames_dir = t.frames_->staging().string();
    } else {
      t.staged_.frames_dir = inside.string();
    }
  }
  // Directories of the staged paths (e.g. --video out/videos/a.mp4) exist before anything opens.
  for (const std::filesystem::path& dir :
       {std::filesystem::path(t.staged_.frames_dir),
        std::filesystem::path(t.staged_.video).parent_path()}) {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    if (ec) return core::RuntimeFailure("cannot create: " + ec.message(), dir.string());
  }
  return t;
}

core::Status VideoTargets::Publish() { return frames_ ? frames_->Publish() : core::Ok{}; }

render::RenderScene SceneOfFrame(const sim::Recording& r, std::size_t f,
                                 render::CameraPreset camera, const std::vector<double>& mean_delta,
                                 double extent) {
  const sim::Frame& fr = r.frames[f];
  render::RenderScene s;
  s.camera = camera;
  s.meeting_point = r.consensus_point;
  s.extent = extent;
  core::Point2 c;
  for (const auto& p : fr.points) c.x += p.x / r.robots, c.y += p.y / r.robots;
  s.centre = camera == render::CameraPreset::kFollow ? c : r.consensus_point;
  for (int i = 0; i < r.robots; ++i) {
    // Colour by disagreement relative to the start: green when met, red when as far as at t = 0.
    const double d0 = std::max(sim::Disagreement(r, 0, i), 1e-9);
    const float k = static_cast<float>(std::clamp(sim::Disagreement(r, f, i) / d0, 0.0, 1.0));
    s.agvs.push_back({fr.points[i].x,
                      fr.points[i].y,
                      fr.yaw[i],
                      {0.15f + 0.7f * k, 0.65f - 0.45f * k, 0.3f - 0.1f * k},
                      fr.lost[i] != 0});
  }
  if (r.robots <= 200) {  // trails of the last second of simulated time
    const double interval = r.frames.size() > 1 ? r.frames[1].t - r.frames[0].t : 1.0;
    const std::size_t per_second = static_cast<std::size_t>(std::lround(1.0 / interval));
    const std::size_t from = f >= per_second ? f - per_second : 0;
    s.trails.resize(r.robots);
    for (int i = 0; i < r.robots; ++i) {
      for (std::size_t g = from; g <= f; ++g) s.trails[i].push_back(r.frames[g].points[i]);
    }
  }
  s.curve_t_max = std::max(r.frames.back().t, 1e-9);
  s.curve_value_max = std::max(mean_delta.front(), 1e-9);
  for (std::size_t g = 0; g <= f; ++g)
    s.curve_t.push_back(r.frames[g].t), s.curve_value.push_back(mean_delta[g]);
  s.slot_pattern = r.pattern;
  const auto t_ns = static_cast<core::TimeNs>(std::llround(fr.t * 1e9));
  s.current_slot = static_cast<int>((t_ns % r.period_ns) / r.slot_ns);
  return s;
}

core::Status RenderRecording(const sim::Recording& r, const VideoOptions& o) {
  QOCSIM_TRY(ValidateVideoOptions(o));
  const auto [w, h] = *ParseSize(o.size);
  const render::CameraPreset camera = *ParseCamera(o.camera);
  render::Mesh mesh = render::BoxMesh(r.length, r.width, r.height);
  if (!o.mesh.empty()) mesh = *render::LoadMesh(o.mesh, r.length, r.width, r.height);
  auto renderer = render::Renderer::Create({w, h, o.msaa}, mesh);
  if (!renderer.ok()) return renderer.error();
  std::vector<double> mean_delta;
  for (std::size_t f = 0; f < r.frames.size(); ++f) {
    double sum = 0;
    for (int i = 0; i < r.robots; ++i) sum += sim::Disagreement(r, f, i);
    mean_delta.push_back(sum / r.robots);
  }
  double extent = 2.0;
  for (int i = 0; i < r.robots; ++i) {
    const auto& p = r.frames.front().points[i];
    extent =
        std::max(extent, std::hypot(p.x - r.consensus_point.x, p.y - r.consensus_point.y) + 1.0);
  }
  if (camera == render::CameraPreset::kFollow) extent *= 0.6;
  std::optional<render::VideoWriter> video;
  if (!o.video.empty()) {
    auto v = render::VideoWriter::Open(o.video, w, h, o.fps);
    if (!v.ok()) return v.error();
    video.emplace(std::move(*v));
  }
  for (std::size_t f = 0; f < r.frames.size(); ++f) {
    const render::Image& img = (*renderer)->Draw(SceneOfFrame(r, f, camera, mean_delta, extent));
    if (video) QOCSIM_TRY(video->Add(img));
    if (!o.frames_dir.empty()) {
      QOCSIM_TRY(render::WritePng(img, fmt::format("{}/frame_{:05d}.png", o.frames_dir, f)));
    }
  }
  if (video) QOCSIM_TRY(video->Close());
  return core::Ok{};
}

}  // namespace qocsim::app
