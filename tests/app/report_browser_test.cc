// report.html in a real browser: headless Chromium (Debian's chromium, installed by
// `scripts/setup --browser`) loads a run's report offline, its DOM holds every figure, the
// metrics tables and the video, and its screenshot matches a golden one within a tolerance
// (fonts and Chromium updates move some pixels). QOCSIM_UPDATE_GOLDEN=1 rewrites the golden.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "render/image.h"
#include "tests/app/qocsim_process.h"

namespace {
namespace fs = std::filesystem;
using qocsim::testing::Qocsim;

std::string Shell(const std::string& cmd) {
  FILE* pipe = popen((cmd + " 2>/dev/null").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), pipe) != nullptr) out += buf.data();
  pclose(pipe);
  return out;
}

const char* kScene =
    "robots:\n  count: 6\n  model: rigid\n  layout: uniform\n  square: 8\n"
    "controller:\n  kappa: 2\nscheduler:\n  table_runs: 3\nsimulation:\n  horizon: 1s\n";

TEST(ReportInABrowser, LoadsOfflineWithEveryFigureAndTable) {
  ASSERT_EQ(std::system(QOCSIM_SOURCE_DIR "/scripts/setup --browser"), 0);
  const fs::path dir = fs::temp_directory_path() / "qocsim_report_browser";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "scene.yaml") << kScene;
  const fs::path run = dir / "run";
  const auto o =
      Qocsim("run " + (dir / "scene.yaml").string() + " --no-reference --fps 10 " +
             "--size 320x180 --out " + run.string() + " --video " + (run / "run.mp4").string());
  ASSERT_EQ(o.code, 0) << o.output;
  const std::string chromium =
      "chromium --headless --no-sandbox --disable-gpu --allow-file-access-from-files "
      "--user-data-dir=" +
      (dir / "profile").string() + " ";
  const std::string url = "file://" + (run / "report.html").string();
  const std::string dom = Shell(chromium + "--dump-dom " + url);
  ASSERT_FALSE(dom.empty()) << "chromium printed no DOM";
  for (const char* id : {"id=\"title\"", "id=\"provenance\"", "id=\"findings\"", "id=\"figure-1\"",
                         "<svg", "id=\"metrics\"", "id=\"metrics-fleet\"", "id=\"metrics-robots\"",
                         "id=\"video\"", "id=\"text\""}) {
    EXPECT_NE(dom.find(id), std::string::npos) << id;
  }
  EXPECT_NE(dom.find("fleet_auc"), std::string::npos);
  const fs::path shot = dir / "shot.png";
  Shell(chromium + "--hide-scrollbars --window-size=1000,1400 --screenshot=" + shot.string() + " " +
        url);
  auto image = qocsim::render::ReadPng(shot.string());
  ASSERT_TRUE(image.ok()) << image.error().What();
  const std::string golden = QOCSIM_SOURCE_DIR "/tests/app/golden/report_screenshot.png";
  if (std::getenv("QOCSIM_UPDATE_GOLDEN")) {
    ASSERT_TRUE(qocsim::render::WritePng(*image, golden).ok());
  }
  const auto expected = qocsim::render::ReadPng(golden);
  ASSERT_TRUE(expected.ok()) << expected.error().What();
  const auto diff = qocsim::render::Compare(*image, *expected);
  ASSERT_TRUE(diff.ok()) << diff.error().What();
  EXPECT_LT(diff->mean_abs, 4.0);
  EXPECT_LT(diff->fraction_over, 0.05);
  fs::remove_all(dir);
}

}  // namespace
