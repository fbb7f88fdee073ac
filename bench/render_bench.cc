// Milliseconds per 1280x720 frame of a recorded run, for 80 and 1000 wheeled AGVs: composing
// and drawing the frame, then the same plus H.264 encoding through ffmpeg (on the other core).
// The baseline is the same frames without the overlay (no text, legend, inset, scale bar or
// network strip), measured in the same run; the overlay's cost is quoted as a ratio.
//   build/bench/render_bench [mesh] [--gl auto|egl|osmesa]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "bench/bench_csv.h"
#include "render/gl_renderer.h"
#include "render/video.h"
#include "viz/frame_scene.h"

using namespace qocsim;
using Clock = std::chrono::steady_clock;

namespace {

// A 4 s recording at 30 fps of n wheeled AGVs closing on a grid of slots, with losses.
sim::Recording Synthetic(int n) {
  sim::Recording r;
  r.robots = n;
  r.pattern = "UUUDDUUUDDUUUDDUUUDD";
  r.slot_ns = 500'000, r.period_ns = 10'000'000, r.sample_offset_ns = 1'000'000;
  r.length = 0.89, r.width = 0.58, r.height = 0.35, r.lookahead = 0.3;
  r.scene = "bench", r.model = sim::RobotModel::kWheeled, r.scheme = "max_qoc", r.rule = "alloc";
  r.wheels = {{0, 0.18, 0, 0.1, 0.06}, {0, -0.18, 0, 0.1, 0.06}};
  const int w = static_cast<int>(std::ceil(std::sqrt(n)));
  for (int i = 0; i < n; ++i)
    r.offsets.push_back({(i % w - w / 2.0) * 2.2, (i / w - w / 2.0) * 2.2});
  r.ul_slots.assign(n, {0});
  r.dl_slots.assign(n, {3});
  for (int k = 0; k < 400; ++k) r.period_losses.push_back({k % 3, (k * 7) % 5, k % 2});
  for (int f = 0; f <= 120; ++f) {
    sim::Frame fr;
    fr.t = f / 30.0;
    const double closing = std::exp(-0.5 * fr.t);
    for (int i = 0; i < n; ++i) {
      const double x = r.offsets[i].x * (1 + closing), y = r.offsets[i].y * (1 + closing);
      const double yaw = 0.02 * f + i;
      fr.points.push_back({x + 0.3 * std::cos(yaw), y + 0.3 * std::sin(yaw)});
      fr.yaw.push_back(yaw);
      fr.lost.push_back((i + f) % 37 == 0);
      fr.bodies.push_back({x, y, 0.1, 0, 0, yaw});
    }
    r.frames.push_back(std::move(fr));
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_path = "assets/meshes/agv.obj";
  render::GlBackend backend = render::GlBackend::kAuto;
  for (int k = 1; k < argc; ++k) {
    if (!std::strcmp(argv[k], "--gl") && k + 1 < argc) {
      backend = *render::ParseGlBackend(argv[++k]);
    } else {
      mesh_path = argv[k];
    }
  }
  auto mesh = render::LoadMesh(mesh_path, 0.89, 0.58, 0.35);
  if (!mesh.ok()) {
    std::fprintf(stderr, "%s\n", mesh.error().What().c_str());
    return 1;
  }
  struct Row {
    int agvs;
    bool overlay;
    std::string backend;
    std::size_t frames;
    double render_ms, both_ms;
  };
  using bench::Rounded, core::CellKind;
  const core::Columns<Row> columns = {
      {"agvs", "", CellKind::kInteger, "", [](const Row& r) { return core::Integer(r.agvs); }},
      {"overlay", "", CellKind::kText, "",
       [](const Row& r) { return core::Cell(std::string(r.overlay ? "yes" : "no")); }},
      {"backend", "", CellKind::kText, "", [](const Row& r) { return core::Cell(r.backend); }},
      {"frames", "", CellKind::kInteger, "", [](const Row& r) { return core::Integer(r.frames); }},
      {"render_ms", "ms", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.render_ms, 2); }},
      {"render_encode_ms", "ms", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.both_ms, 2); }},
      {"fps_with_encoding", "1/s", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(1000.0 / r.both_ms, 1); }},
  };
  bench::PrintHeader(columns);
  for (const int n : {80, 1000}) {
    const sim::Recording rec = Synthetic(n);
    double base_ms = 0;
    for (const bool overlay : {false, true}) {
      render::RendererConfig config;
      config.backend = backend;
      config.text = overlay;
      auto renderer = render::Renderer::Create(config, *mesh);
      if (!renderer.ok()) {
        std::fprintf(stderr, "%s\n", renderer.error().What().c_str());
        return 1;
      }
      render::Renderer& gl = **renderer;
      viz::FrameOptions fo;
      fo.overlay = overlay;
      const viz::FrameComposer frames(
          rec, fo, 1280, 720, [&gl](const std::string& t, int px) { return gl.TextWidth(t, px); });
      auto start = Clock::now();
      for (std::size_t f = 0; f < rec.frames.size(); ++f) gl.Draw(frames.Compose(f));
      const double render_ms =
          std::chrono::duration<double, std::milli>(Clock::now() - start).count() /
          rec.frames.size();
      const std::string path =
          (std::filesystem::temp_directory_path() / "qocsim_render_bench.mp4").string();
      auto video = render::VideoWriter::Open(path, 1280, 720, 30);
      if (!video.ok()) return 1;
      start = Clock::now();
      for (std::size_t f = 0; f < rec.frames.size(); ++f) {
        if (!video->Add(gl.Draw(frames.Compose(f))).ok()) return 1;
      }
      if (!video->Close().ok()) return 1;
      const double both_ms =
          std::chrono::duration<double, std::milli>(Clock::now() - start).count() /
          rec.frames.size();
      bench::PrintRow(columns,
                      Row{n, overlay, gl.backend(), rec.frames.size(), render_ms, both_ms});
      if (!overlay) {
        base_ms = both_ms;
      } else {
        std::printf("# %d AGVs: the overlay costs %.2fx the frame without it (with encoding)\n", n,
                    both_ms / base_ms);
      }
      std::filesystem::remove(path);
    }
  }
  return 0;
}
