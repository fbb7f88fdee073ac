#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "render/camera.h"
#include "render/gl_renderer.h"
#include "render/image.h"
#include "render/mesh.h"
#include "render/video.h"

namespace qocsim::render {
namespace {
namespace fs = std::filesystem;

const std::string kSource = QOCSIM_SOURCE_DIR;

RenderScene FixedScene() {
  RenderScene s;
  s.camera.distance = 13;
  s.camera.azimuth_deg = -101;
  s.camera.elevation_deg = 41;
  s.floor_extent = 6;
  for (int i = 0; i < 6; ++i) {
    const double a = i * 1.0472;
    MeshInstance m;
    m.pose = {3 * std::cos(a),    3 * std::sin(a), i == 4 ? 1.0 : 0.0, 0,
              i == 5 ? 0.4 : 0.0, a + 1.57};
    m.colour = i == 2 ? Rgb{1.0f, 0.85f, 0.1f} : Rgb{0.2f + 0.1f * i, 0.6f, 0.3f};
    s.bodies.push_back(m);
    for (const double side : {-0.19, 0.19}) {
      MeshInstance w;
      w.pose = m.pose;
      w.pose.x += -side * std::sin(m.pose.yaw), w.pose.y += side * std::cos(m.pose.yaw);
      w.sx = w.sz = 0.1f, w.sy = 0.06f;
      s.wheels.push_back(w);
    }
  }
  MeshInstance disc;
  disc.pose = {0.5, -0.5, 0, 0, 0, 0};
  disc.sx = disc.sy = 0.4f, disc.sz = 0.03f;
  disc.colour = {0.1f, 0.3f, 0.9f};
  s.discs.push_back(disc);
  s.lines.push_back({3, 0, 0.02f, 2.5f, 0.2f, 0.02f, {0.3f, 0.4f, 0.6f}});
  s.rects.push_back({10, 10, 150, 40, {1, 1, 1}, 0.8f});
  s.overlay_lines.push_back({20, 150, 120, 170, {0.1f, 0.1f, 0.1f}, 2});
  s.texts.push_back({"t = 1.25 s", 16, 30, 14, {0.1f, 0.1f, 0.12f}});
  return s;
}

std::unique_ptr<Renderer> MakeRenderer(int w, int h, int msaa = 1,
                                       GlBackend backend = GlBackend::kAuto) {
  auto mesh = LoadMesh(kSource + "/assets/meshes/agv.obj", 0.89, 0.58, 0.35);
  EXPECT_TRUE(mesh.ok()) << (mesh.ok() ? "" : mesh.error().What());
  RendererConfig config;
  config.width = w, config.height = h, config.msaa_samples = msaa, config.backend = backend;
  auto r = Renderer::Create(config, *mesh);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().What());
  return std::move(r.value());
}

// A golden image with a tolerance, the same file for both GL backends: llvmpipe is
// deterministic, but EGL and OSMesa (and a Mesa update) may move a few edge pixels.
// QOCSIM_UPDATE_GOLDEN=1 rewrites the golden file from the OSMesa backend.
class Backends : public ::testing::TestWithParam<GlBackend> {};

TEST_P(Backends, MatchTheGoldenImageWithoutADisplay) {
  unsetenv("DISPLAY");
  auto renderer = MakeRenderer(320, 180, 1, GetParam());
  EXPECT_EQ(renderer->backend().substr(0, 3), GetParam() == GlBackend::kEgl ? "egl" : "osm");
  const Image& img = renderer->Draw(FixedScene());
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.rgba.size(), 320u * 180 * 4);
  const std::string golden = kSource + "/tests/render/golden/fixed_scene.png";
  if (std::getenv("QOCSIM_UPDATE_GOLDEN") && GetParam() == GlBackend::kOsmesa) {
    ASSERT_TRUE(WritePng(img, golden).ok());
  }
  const auto expected = ReadPng(golden);
  ASSERT_TRUE(expected.ok()) << expected.error().What();
  const auto diff = Compare(img, *expected);
  ASSERT_TRUE(diff.ok());
  EXPECT_LT(diff->mean_abs, 0.5);
  EXPECT_LT(diff->fraction_over, 0.005);
  // The scene is really drawn: the floor is light, the AGVs are not.
  int dark = 0;
  for (std::size_t p = 0; p < img.rgba.size(); p += 4)
    dark += img.rgba[p] < 100 && img.rgba[p + 1] < 160;
  EXPECT_GT(dark, 200);
}

INSTANTIATE_TEST_SUITE_P(Gl, Backends, ::testing::Values(GlBackend::kOsmesa, GlBackend::kEgl),
                         [](const ::testing::TestParamInfo<GlBackend>& p) {
                           return p.param == GlBackend::kEgl ? "Egl" : "Osmesa";
                         });

TEST(Renderer, SameSceneSameBitsAndMsaaSmoothsEdges) {
  auto a = MakeRenderer(160, 90);
  const Image first = a->Draw(FixedScene());
  const Image second = a->Draw(FixedScene());
  EXPECT_EQ(first.rgba, second.rgba);
  auto b = MakeRenderer(160, 90, 4);
  const Image smooth = b->Draw(FixedScene());
  const auto diff = Compare(first, smooth);
  ASSERT_TRUE(diff.ok());
  EXPECT_GT(diff->mean_abs, 0.0);   // MSAA changes edge pixels...
  EXPECT_LT(diff->mean_abs, 15.0);  // ...but the picture stays the same
}

// The pixels of one colour: their count and centroid.
struct Blob {
  int count = 0;
  double x = 0, y = 0;
};
template <typename Pred>
Blob Find(const Image& img, Pred is) {
  Blob b;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* px = &img.rgba[(static_cast<std::size_t>(y) * img.width + x) * 4];
      if (is(px)) b.x += x + 0.5, b.y += y + 0.5, ++b.count;
    }
  }
  if (b.count) b.x /= b.count, b.y /= b.count;
  return b;
}

// A ring of 0.6 m seen from the top: 2 half_height metres span the image height.
TEST(Renderer, TheTopCameraHasItsScale) {
  auto renderer = MakeRenderer(400, 400);
  RenderScene s;
  s.camera.orthographic = true;
  s.camera.half_height = 2;
  for (int k = 0; k < 64; ++k) {
    const float a0 = static_cast<float>(2 * M_PI * k / 64),
                a1 = static_cast<float>(2 * M_PI * (k + 1) / 64);
    s.lines.push_back({0.6f * std::cos(a0),
                       0.6f * std::sin(a0),
                       0.01f,
                       0.6f * std::cos(a1),
                       0.6f * std::sin(a1),
                       0.01f,
                       {0.85f, 0.1f, 0.1f}});
  }
  const Image& img = renderer->Draw(s);
  double sum = 0;
  int count = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* px = &img.rgba[(static_cast<std::size_t>(y) * img.width + x) * 4];
      const double r =
          std::hypot(x + 0.5 - 200, y + 0.5 - 200) * 2 * s.camera.half_height / img.height;
      if (r < 1.5 && px[0] > 180 && px[1] < 80 && px[2] < 80) sum += r, ++count;
    }
  }
  ASSERT_GT(count, 50);
  EXPECT_NEAR(sum / count, 0.6, 0.03);
  EXPECT_NEAR(MetresPerPixel(s.camera, 400), 0.01, 1e-12);
}

// A body is drawn at its pose: a box lifted, pitched and turned lands where the camera math
// (render/camera.h, what overlays place labels with) projects its centre, and +y of the image
// is north in the top view.
TEST(Renderer, BodiesAreDrawnAtTheirPose) {
  auto renderer = MakeRenderer(480, 270);
  for (const core::Pose3 pose :
       {core::Pose3{1, 0.5, 0, 0, 0, 0.3}, core::Pose3{-2, 1, 1.5, 0.2, 0.3, 2.0},
        core::Pose3{0.5, -1.5, 3, 0, 0, -1}}) {
    RenderScene s;
    s.camera.distance = 12;
    s.bodies.push_back({pose, 1, 1, 1, {0.9f, 0.1f, 0.9f}});
    const Image& img = renderer->Draw(s);
    const Blob b = Find(img, [](const std::uint8_t* p) { return p[1] < 60 && p[0] > 2 * p[1]; });
    ASSERT_GT(b.count, 30);
    const core::Pose3 centre = InBodyFrame(pose, 0, 0, 0.35 / 2);
    float px, py;
    ASSERT_TRUE(ProjectToPixel(ViewProjection(s.camera, 480, 270), 480, 270, centre.x, centre.y,
                               centre.z, px, py));
    EXPECT_NEAR(b.x, px, 4.0) << pose.z;
    EXPECT_NEAR(b.y, py, 4.0) << pose.z;
  }
  RenderScene top;
  top.camera.orthographic = true;
  top.camera.half_height = 3;
  top.discs.push_back({{0, 2, 0, 0, 0, 0}, 0.5f, 0.5f, 0.05f, {0.1f, 0.2f, 0.95f}});
  const Blob north =
      Find(renderer->Draw(top), [](const std::uint8_t* p) { return p[2] > 150 && p[0] < 80; });
  EXPECT_NEAR(north.y, 135 - 2.0 / 6 * 270, 3.0);  // above the centre row
  EXPECT_NEAR(north.x, 240, 3.0);
}

// Text lands where its anchor says and is as wide as the font measures it.
TEST(Renderer, TextIsDrawnAtItsAnchorAndWidth) {
  auto renderer = MakeRenderer(400, 100);
  for (const Anchor anchor : {Anchor::kLeft, Anchor::kCentre, Anchor::kRight}) {
    RenderScene s;
    s.texts.push_back({"qocsim 1.25 s", 200, 60, 24, {0, 0, 0}, anchor});
    const Image& img = renderer->Draw(s);
    int x0 = 400, x1 = -1, y0 = 100, y1 = -1;
    for (int y = 0; y < 100; ++y) {
      for (int x = 0; x < 400; ++x) {
        if (img.rgba[(static_cast<std::size_t>(y) * 400 + x) * 4] < 100) {
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
      }
    }
    const float width = renderer->TextWidth("qocsim 1.25 s", 24);
    ASSERT_GT(width, 100);
    EXPECT_NEAR(x1 - x0, width, 6);
    const float expected_left = anchor == Anchor::kLeft     ? 200
                                : anchor == Anchor::kCentre ? 200 - width / 2
                                                            : 200 - width;
    EXPECT_NEAR(x0, expected_left, 4);
    EXPECT_LE(y1, 66);  // the baseline at 60 (the q's descender below it)
    EXPECT_GE(y0, 60 - 24);
  }
}

TEST(Renderer, AMissingFontOrUnknownBackendIsBadInput) {
  RendererConfig config;
  config.width = 64, config.height = 64, config.font = "/nonexistent/font.ttf";
  const auto r = Renderer::Create(config, BoxMesh(1, 1, 1));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "--font");
  EXPECT_EQ(r.error().code, core::ErrorCode::kBadInput);
  EXPECT_FALSE(ParseGlBackend("vulkan").ok());
  EXPECT_EQ(ParseGlBackend("vulkan").error().where, "--gl");
}

TEST(Renderer, BadSizesAreRejected) {
  EXPECT_FALSE(Renderer::Create({8, 8, 1}, BoxMesh(1, 1, 1)).ok());
  EXPECT_FALSE(Renderer::Create({320, 180, 3}, BoxMesh(1, 1, 1)).ok());
}

TEST(Video, DecodesWithTheExpectedFramesAndSize) {
  const fs::path path = fs::temp_directory_path() / "qocsim_test_video.mp4";
  fs::remove(path);
  auto renderer = MakeRenderer(320, 180);
  auto video = VideoWriter::Open(path.string(), 320, 180, 25);
  ASSERT_TRUE(video.ok()) << video.error().What();
  RenderScene scene = FixedScene();
  for (int f = 0; f < 12; ++f) {
    for (auto& a : scene.bodies) a.pose.x += 0.05;
    ASSERT_TRUE(video->Add(renderer->Draw(scene)).ok());
  }
  ASSERT_TRUE(video->Close().ok());
  const std::string cmd =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,width,height,codec_name -of csv=p=0 " +
      path.string();
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 256> buf{};
  std::string out;
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  pclose(pipe);
  EXPECT_EQ(out, "h264,320,180,12\n");
  EXPECT_FALSE(VideoWriter::Open(path.string(), 321, 180, 25).ok());  // H.264 needs even sizes
}

// The path reaches ffmpeg as one argument: quotes and semicolons are part of the name, never
// shell syntax.
TEST(Video, APathIsNeverShellSyntax) {
  const fs::path dir = fs::temp_directory_path() / "qocsim_video_path";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "it's; touch pwned; echo '.mp4";
  auto renderer = MakeRenderer(64, 36);
  auto video = VideoWriter::Open(path.string(), 64, 36, 25);
  ASSERT_TRUE(video.ok()) << video.error().What();
  for (int f = 0; f < 3; ++f) ASSERT_TRUE(video->Add(renderer->Draw(FixedScene())).ok());
  ASSERT_TRUE(video->Close().ok());
  EXPECT_GT(fs::file_size(path), 0u);
  EXPECT_FALSE(fs::exists("pwned"));
  EXPECT_FALSE(fs::exists(dir / "pwned"));
  fs::remove_all(dir);
}

TEST(Mesh, ShippedAgvFitsThePhysicsBody) {
  const auto mesh = LoadMesh(kSource + "/assets/meshes/agv.obj", 0.89, 0.58, 0.35);
  ASSERT_TRUE(mesh.ok());
  float lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (std::size_t v = 0; v < mesh->vertices.size(); v += 6) {
    for (int c = 0; c < 3; ++c)
      lo[c] = std::min(lo[c], mesh->vertices[v + c]),
      hi[c] = std::max(hi[c], mesh->vertices[v + c]);
  }
  EXPECT_NEAR(hi[0] - lo[0], 0.89, 1e-5);
  EXPECT_NEAR(hi[1] - lo[1], 0.58, 1e-5);
  EXPECT_NEAR(hi[2] - lo[2], 0.35, 1e-5);
  EXPECT_NEAR(lo[2], 0.0, 1e-6);
  EXPECT_NEAR(lo[0] + hi[0], 0.0, 1e-5);
}

TEST(Mesh, BadFilesGiveAClearError) {
  const fs::path dir = fs::temp_directory_path();
  EXPECT_NE(LoadMesh("/nonexistent/agv.obj", 1, 1, 1).error().message.find("no such"),
            std::string::npos);
  std::ofstream(dir / "qocsim_bad.fbx") << "x";
  EXPECT_NE(
      LoadMesh((dir / "qocsim_bad.fbx").string(), 1, 1, 1).error().message.find("OBJ, glTF, STL"),
      std::string::npos);
  std::ofstream(dir / "qocsim_bad.obj") << "this is not\n a mesh \x01\x02\n";
  EXPECT_FALSE(LoadMesh((dir / "qocsim_bad.obj").string(), 1, 1, 1).ok());
  { std::ofstream big(dir / "qocsim_big.stl"); }
  fs::resize_file(dir / "qocsim_big.stl", kMaxMeshFileBytes + 1);
  const auto big = LoadMesh((dir / "qocsim_big.stl").string(), 1, 1, 1);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message.find("limit"), std::string::npos);
  fs::remove(dir / "qocsim_big.stl");
}

// A glTF's buffer is read only from a regular file beside the mesh: the same one-triangle mesh
// loads with its buffer next to it, and fails when its uri climbs out to /etc/passwd.
TEST(Mesh, FilesAMeshNamesStayInItsDirectory) {
  const fs::path dir = fs::temp_directory_path() / "qocsim_mesh_confined";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const float triangle[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::ofstream(dir / "tri.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(triangle), sizeof triangle);
  auto gltf = [&](const std::string& uri) {
    const fs::path p = dir / "tri.gltf";
    std::ofstream(p) << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
      "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                     "min": [0, 0, 0], "max": [1, 1, 0]}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "buffers": [{"uri": ")"
                     << uri << R"(", "byteLength": 36}]})";
    return LoadMesh(p.string(), 1, 1, 1);
  };
  const auto inside = gltf("tri.bin");
  EXPECT_TRUE(inside.ok()) << inside.error().What();
  EXPECT_FALSE(gltf("../../../../../../../../etc/passwd").ok());
  fs::create_directory_symlink("/etc", dir / "etc");
  EXPECT_FALSE(gltf("etc/passwd").ok());  // a link out of the directory is outside too
  fs::remove_all(dir);
}

}  // namespace
}  // namespace qocsim::render
