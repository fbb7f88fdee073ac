// Milliseconds per 1280x720 frame for 80 and 1000 AGVs: rendering alone, and rendering plus
// H.264 encoding through ffmpeg (the ffmpeg process runs on the other core).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "render/gl_renderer.h"
#include "render/video.h"

using namespace qocsim::render;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  const std::string mesh_path = argc > 1 ? argv[1] : "assets/meshes/agv.obj";
  auto mesh = LoadMesh(mesh_path, 0.89, 0.58, 0.35);
  if (!mesh.ok()) {
    std::fprintf(stderr, "%s\n", mesh.error().What().c_str());
    return 1;
  }
  std::printf("agvs,frames,render_ms,render_encode_ms,fps_with_encoding\n");
  for (int n : {80, 1000}) {
    auto renderer = Renderer::Create({1280, 720, 1}, *mesh);
    if (!renderer.ok()) return 1;
    RenderScene s;
    s.camera.distance = std::sqrt(n) * 2.6;
    s.floor_extent = std::sqrt(n) * 1.2;
    const int w = static_cast<int>(std::ceil(std::sqrt(n)));
    auto place = [&](int f) {
      s.bodies.clear();
      s.lines.clear();
      for (int i = 0; i < n; ++i) {
        const double x = (i % w - w / 2.0) * 2.2 + 0.01 * f, y = (i / w - w / 2.0) * 2.2;
        const Rgb c = (i + f) % 37 == 0 ? Rgb{1, 0.85f, 0.1f} : Rgb{0.3f, 0.6f, 0.3f};
        s.bodies.push_back({{x, y, 0, 0, 0, 0.02 * f + i}, 1, 1, 1, c});
        if (i < 200) {
          for (int k = 0; k < 30; ++k) {
            s.lines.push_back({static_cast<float>(x - 0.01 * k), static_cast<float>(y), 0.02f,
                               static_cast<float>(x - 0.01 * (k + 1)), static_cast<float>(y),
                               0.02f, {0.3f, 0.4f, 0.6f}});
          }
        }
      }
    };
    const int frames = 120;
    auto start = Clock::now();
    for (int f = 0; f < frames; ++f) {
      place(f);
      (*renderer)->Draw(s);
    }
    const double render_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - start).count() / frames;
    const std::string path =
        (std::filesystem::temp_directory_path() / "qocsim_render_bench.mp4").string();
    auto video = VideoWriter::Open(path, 1280, 720, 30);
    if (!video.ok()) return 1;
    start = Clock::now();
    for (int f = 0; f < frames; ++f) {
      place(f);
      if (!video->Add((*renderer)->Draw(s)).ok()) return 1;
    }
    if (!video->Close().ok()) return 1;
    const double both_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - start).count() / frames;
    std::printf("%d,%d,%.2f,%.2f,%.1f\n", n, frames, render_ms, both_ms, 1000.0 / both_ms);
    std::filesystem::remove(path);
  }
  return 0;
}
