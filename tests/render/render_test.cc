#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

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
  s.camera = CameraPreset::kPerspective;
  s.extent = 6;
  s.meeting_point = {0.5, -0.5};
  for (int i = 0; i < 6; ++i) {
    const double a = i * 1.0472;
    s.agvs.push_back(
        {3 * std::cos(a), 3 * std::sin(a), a + 1.57, {0.2f + 0.1f * i, 0.6f, 0.3f}, i == 2});
  }
  s.trails = {{{3, 0}, {2.5, 0.2}, {2, 0.3}}};
  s.curve_t = {0, 0.5, 1, 1.5, 2};
  s.curve_value = {1, 0.6, 0.3, 0.15, 0.05};
  s.curve_t_max = 2;
  s.curve_value_max = 1;
  s.slot_pattern = "UUUDDUUUDD";
  s.current_slot = 3;
  return s;
}

std::unique_ptr<Renderer> MakeRenderer(int w, int h, int msaa = 1) {
  auto mesh = LoadMesh(kSource + "/assets/meshes/agv.obj", 0.89, 0.58, 0.35);
  EXPECT_TRUE(mesh.ok()) << (mesh.ok() ? "" : mesh.error().What());
  auto r = Renderer::Create({w, h, msaa}, *mesh);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().What());
  return std::move(r.value());
}

// A golden image with a tolerance: llvmpipe is deterministic, but a Mesa update may move a
// few edge pixels. QOCSIM_UPDATE_GOLDEN=1 rewrites the golden file.
TEST(Renderer, MatchesTheGoldenImageWithoutADisplay) {
  unsetenv("DISPLAY");
  auto renderer = MakeRenderer(320, 180);
  const Image& img = renderer->Draw(FixedScene());
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.rgba.size(), 320u * 180 * 4);
  const std::string golden = kSource + "/tests/render/golden/fixed_scene.png";
  if (std::getenv("QOCSIM_UPDATE_GOLDEN")) {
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

// The meeting point is a red ring of 0.6 m, measured in a top view: 2 * extent metres span the
// image height, so a pixel is 2 * extent / height metres.
TEST(Renderer, TheMeetingRingHasItsRadius) {
  auto renderer = MakeRenderer(400, 400);
  RenderScene s;
  s.camera = CameraPreset::kTop;
  s.extent = 2;
  s.meeting_point = {0, 0};
  const Image& img = renderer->Draw(s);
  double sum = 0;
  int count = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* px = &img.rgba[(static_cast<std::size_t>(y) * img.width + x) * 4];
      const double r = std::hypot(x + 0.5 - 200, y + 0.5 - 200) * 2 * s.extent / img.height;
      if (r < 1.5 && px[0] > 180 && px[1] < 80 && px[2] < 80) sum += r, ++count;
    }
  }
  ASSERT_GT(count, 50);
  EXPECT_NEAR(sum / count, 0.6, 0.03);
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
    for (auto& a : scene.agvs) a.x += 0.05;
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
      "buffers": [{"uri": ")" << uri << R"(", "byteLength": 36}]})";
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
