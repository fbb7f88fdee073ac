#include "viz/video_output.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "core/atomic_file.h"
#include "core/enum_names.h"
#include "render/font.h"
#include "render/gl_renderer.h"
#include "render/video.h"
#include "sim/resources.h"

namespace qocsim::viz {
namespace {}  // namespace

core::Result<std::pair<int, int>> ParseSize(const std::string& s) {
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(s.c_str(), "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w < 16 || h < 16 ||
      w > 7680 || h > 4320) {
    return core::BadInput(fmt::format("'{}' is not WIDTHxHEIGHT within 16x16..7680x4320", s),
                          core::AtFlag("--size"));
  }
  return std::pair{w, h};
}

namespace {

constexpr core::EnumName<CameraMode> kCameraNames[] = {{CameraMode::kTop, "top"},
                                                       {CameraMode::kPerspective, "perspective"},
                                                       {CameraMode::kFollow, "follow"}};

core::Result<CameraMode> ParseCamera(const std::string& s) {
  auto camera = core::ParseName(kCameraNames, s, "camera");
  if (!camera.ok()) return core::BadInput(camera.error().message, core::AtFlag("--camera"));
  return camera;
}

}  // namespace

FrameOptions ToFrameOptions(const VideoOptions& o) {
  FrameOptions f;
  f.camera = *ParseCamera(o.camera);
  f.follow = o.follow;
  if (!o.camera_path.empty()) f.path = *LoadCameraPath(o.camera_path);
  f.ideal_size = o.ideal_size;
  f.show_lookahead = o.show_lookahead;
  f.overlay = !o.no_overlay;
  f.fps = o.fps;
  return f;
}

core::Status ValidateVideoOptions(const VideoOptions& o, int robots) {
  auto size = ParseSize(o.size);
  if (!size.ok()) return size.error();
  if (!o.video.empty() && (size->first % 2 || size->second % 2)) {
    return core::BadInput("video width and height must be even", core::AtFlag("--size"));
  }
  auto cam = ParseCamera(o.camera);
  if (!cam.ok()) return cam.error();
  if (*cam == CameraMode::kFollow && o.follow < 0 && o.camera_path.empty()) {
    return core::BadInput("follow needs --follow ROBOT", core::AtFlag("--camera"));
  }
  if (o.follow < -1 || (robots > 0 && o.follow >= robots)) {
    return core::BadInput(fmt::format("robot {} is not one of the {} robots (ids 0..{})", o.follow,
                                      robots, robots - 1),
                          core::AtFlag("--follow"));
  }
  if (!o.camera_path.empty()) QOCSIM_TRY(LoadCameraPath(o.camera_path));
  if (!render::ParseGlBackend(o.gl).ok()) return render::ParseGlBackend(o.gl).error();
  if (!(o.ideal_size > 0 && o.ideal_size <= 100)) {
    return core::BadInput("must be in (0, 100] m", core::AtFlag("--ideal-size"));
  }
  if (!o.no_overlay) QOCSIM_TRY(render::Font::Load(o.font));
  if (o.fps < 1 || o.fps > 240)
    return core::BadInput(fmt::format("must be 1..240, got {}", o.fps), core::AtFlag("--fps"));
  if (o.msaa != 1 && o.msaa != 2 && o.msaa != 4 && o.msaa != 8)
    return core::BadInput("must be 1, 2, 4 or 8", core::AtFlag("--msaa"));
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
      return core::BadInput("is the output directory itself: give a file path",
                            core::AtFlag("--video"));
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
  for (const std::filesystem::path& dir : {std::filesystem::path(t.staged_.frames_dir),
                                           std::filesystem::path(t.staged_.video).parent_path()}) {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    if (ec)
      return core::RuntimeFailure("cannot create: " + ec.message(), core::AtFile(dir.string()));
  }
  return t;
}

core::Status VideoTargets::Publish() { return frames_ ? frames_->Publish() : core::Ok{}; }

namespace {

// The renderer of a recording's frames (options already validated).
core::Result<std::unique_ptr<render::Renderer>> MakeRenderer(const sim::Recording& r,
                                                             const VideoOptions& o, int w, int h) {
  render::Mesh mesh = render::BoxMesh(r.length, r.width, r.height);
  if (!o.mesh.empty()) mesh = *render::LoadMesh(o.mesh, r.length, r.width, r.height);
  return render::Renderer::Create(
      {w, h, o.msaa, *render::ParseGlBackend(o.gl), !o.no_overlay, o.font}, mesh);
}

}  // namespace

core::Status RenderRecording(const sim::Recording& r, const VideoOptions& o,
                             const control::ProgressFn& progress) {
  return RenderPanels({{&r, ""}}, o, progress);
}

core::Result<std::size_t> RenderRunDirectory(const std::string& dir, const VideoOptions& o,
                                             const control::ProgressFn& progress) {
  if (o.video.empty() && o.frames_dir.empty()) {
    return core::BadInput("nothing to write: give --video and/or --frames",
                          core::AtFlag("--video"));
  }
  QOCSIM_TRY(ValidateVideoOptions(o));
  auto recording = sim::LoadRecording(dir);
  if (!recording.ok()) return recording.error();
  QOCSIM_TRY(ValidateVideoOptions(o, recording->robots));
  QOCSIM_TRY(core::CheckResources(RenderWork(recording->frames.size(), recording->robots, o),
                                  o.force, core::AtFlag("--size")));
  auto targets = VideoTargets::Prepare(o, nullptr);
  if (!targets.ok()) return targets.error();
  // Nothing is published when drawing fails.
  QOCSIM_TRY(RenderRecording(*recording, targets->staged(), progress));
  QOCSIM_TRY(targets->Publish());
  return recording->frames.size();
}

core::Status RenderPanels(const std::vector<Panel>& panels, const VideoOptions& o,
                          const control::ProgressFn& progress) {
  QOCSIM_TRY(ValidateVideoOptions(o, panels.front().recording->robots));
  const auto [w, h] = *ParseSize(o.size);
  const int n = static_cast<int>(panels.size());
  if (w / n < 16) {
    return core::BadInput(fmt::format("{} px do not hold {} panels of 16 px or more", w, n),
                          core::AtFlag("--size"));
  }
  // Panel k spans columns [k w / n, (k + 1) w / n), each drawn by its own renderer.
  struct Drawn {
    std::unique_ptr<render::Renderer> gl;
    std::unique_ptr<FrameComposer> frames;
    int x0 = 0;
  };
  std::vector<Drawn> drawn;
  for (int k = 0; k < n; ++k) {
    const sim::Recording& r = *panels[k].recording;
    const int x0 = k * w / n, pw = (k + 1) * w / n - x0;
    auto renderer = MakeRenderer(r, o, pw, h);
    if (!renderer.ok()) return renderer.error();
    FrameOptions fo = ToFrameOptions(o);
    fo.label = panels[k].label;
    render::Renderer* gl = renderer->get();
    auto composer = std::make_unique<FrameComposer>(
        r, fo, pw, h, [gl](const std::string& t, int px) { return gl->TextWidth(t, px); });
    drawn.push_back({std::move(*renderer), std::move(composer), x0});
  }
  std::optional<render::VideoWriter> video;
  if (!o.video.empty()) {
    auto v = render::VideoWriter::Open(o.video, w, h, o.fps);
    if (!v.ok()) return v.error();
    video.emplace(std::move(*v));
  }
  render::Image combined;
  combined.width = w, combined.height = h;
  combined.rgba.assign(static_cast<std::size_t>(w) * h * 4, 255);
  const std::size_t frames = panels.front().recording->frames.size();
  for (std::size_t f = 0; f < frames; ++f) {
    const render::Image* img = nullptr;
    for (Drawn& d : drawn) {
      img = &d.gl->Draw(d.frames->Compose(f));
      if (n == 1) break;
      for (int y = 0; y < h; ++y) {
        std::copy_n(&img->rgba[static_cast<std::size_t>(y) * img->width * 4], img->width * 4,
                    &combined.rgba[(static_cast<std::size_t>(y) * w + d.x0) * 4]);
      }
    }
    const render::Image& out = n == 1 ? *img : combined;
    if (video) QOCSIM_TRY(video->Add(out));
    if (!o.frames_dir.empty()) {
      QOCSIM_TRY(render::WritePng(out, fmt::format("{}/frame_{:05d}.png", o.frames_dir, f)));
    }
    if (progress) progress(f + 1, frames);
  }
  if (video) QOCSIM_TRY(video->Close());
  return core::Ok{};
}

}  // namespace qocsim::viz
