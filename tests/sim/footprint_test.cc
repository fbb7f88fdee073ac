#include "sim/footprint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "sim/experiment.h"

namespace qocsim::sim {
namespace {

const Footprint kMir{0.89, 0.58, 0.3};

TEST(Footprint, ClearanceOfTwoBodiesByHand) {
  // Side by side, both facing +x: the gap between the long sides is 1.0 - 0.58 = 0.42 m.
  EXPECT_TRUE(Clear(kMir, {0, 0}, 0, {0, 1.0}, 0, 0.4));
  EXPECT_FALSE(Clear(kMir, {0, 0}, 0, {0, 1.0}, 0, 0.45));
  // Nose to tail along x: gap 1.0 - 0.89 = 0.11 m.
  EXPECT_TRUE(Clear(kMir, {0, 0}, 0, {1.0, 0}, 0, 0.1));
  EXPECT_FALSE(Clear(kMir, {0, 0}, 0, {1.0, 0}, 0, 0.12));
  // Facing each other, controlled points 1.2 m apart: body centres 1.8 m apart, gap 0.91 m.
  EXPECT_TRUE(Clear(kMir, {0, 0}, 0, {1.2, 0}, M_PI, 0.9));
  EXPECT_FALSE(Clear(kMir, {0, 0}, 0, {1.2, 0}, M_PI, 0.92));
  EXPECT_NEAR(SlotPitch(kMir, 0.2), std::hypot(0.89, 0.58) + 0.6 + 0.2, 1e-12);
}

std::string Write(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

core::Result<Experiment> Compile(const std::string& path, std::vector<std::string> set) {
  auto scene = LoadScene(path, set);
  if (!scene.ok()) return scene.error();
  return CompileExperiment(*scene, Stage::kModel);
}

// No two bodies overlap at t = 0, for every layout over 100 seeds, and formation slots are a
// slot pitch apart.
TEST(LegalInitialStates, NoOverlapForEveryLayoutOver100Seeds) {
  const std::string csv = Write("qocsim_layout_ok.csv", "x,y\n0,0\n3,0\n0,3\n3,3\n");
  const std::string base =
      Write("qocsim_layout_base.yaml", "robots:\n  model: rigid\n  count: 40\n  square: 14\n");
  const std::string csv_scene =
      Write("qocsim_layout_csv.yaml",
            "robots:\n  model: rigid\n  count: 4\n  layout: csv\n  csv: " + csv + "\n");
  for (int seed = 1; seed <= 100; ++seed) {
    const std::string s = "simulation.seed=" + std::to_string(seed);
    for (const auto& [path, set] :
         {std::pair{base, std::vector<std::string>{s}},
          std::pair{base, std::vector<std::string>{s, "robots.layout=grid", "robots.spacing=1.9"}},
          std::pair{csv_scene, std::vector<std::string>{s}},
          std::pair{base, std::vector<std::string>{s, "robots.layout=slots", "robots.jitter=0.05",
                                                   "formation.shape=circle"}}}) {
      const auto e = Compile(path, set);
      ASSERT_TRUE(e.ok()) << (e.ok() ? "" : e.error().What()) << " " << path;
      EXPECT_FALSE(FirstOverlap(kMir, e->initial, e->yaw, 0.2)) << "seed " << seed;
    }
  }
  const auto circle = Compile(base, {"formation.shape=circle"});
  ASSERT_TRUE(circle.ok());
  const auto& slots = circle->offsets;
  double nearest = 1e9;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      nearest = std::min(nearest, std::hypot(slots[i].x - slots[j].x, slots[i].y - slots[j].y));
    }
  }
  EXPECT_GE(nearest, SlotPitch(kMir, 0.2) * (1 - 1e-9));
  // Ideal robots are points: the paper's layout, untouched.
  const auto ideal = Compile(base, {"robots.model=ideal"});
  core::RandomStream rng = control::LayoutStream(1, 0);
  EXPECT_EQ(ideal->initial[39].x, control::UniformSquareLayout(40, 14, rng)[39].x);
}

// A layout that cannot hold the bodies is an error naming the key, with file:line.
TEST(LegalInitialStates, LayoutsThatCannotFitAreErrors) {
  const std::string base =
      Write("qocsim_layout_bad.yaml", "robots:\n  model: rigid\n  count: 40\n  square: 4\n");
  const auto crowded = Compile(base, {});
  ASSERT_FALSE(crowded.ok());
  EXPECT_EQ(crowded.error().where, base + ":4");  // the square key
  EXPECT_NE(crowded.error().message.find("robots.square"), std::string::npos);
  const auto grid = Compile(base, {"robots.layout=grid", "robots.spacing=0.7"});
  ASSERT_FALSE(grid.ok());
  EXPECT_EQ(grid.error().where, "--set robots.spacing");
  const auto circle =
      Compile(base, {"robots.square=30", "formation.shape=circle", "formation.radius=5"});
  ASSERT_FALSE(circle.ok());
  EXPECT_NE(circle.error().message.find("formation.radius"), std::string::npos);
  const auto grid_slots =
      Compile(base, {"robots.square=30", "formation.shape=grid", "formation.spacing=1.5"});
  ASSERT_FALSE(grid_slots.ok());
  EXPECT_NE(grid_slots.error().message.find("formation.spacing"), std::string::npos);
  EXPECT_FALSE(LoadScene(base, {"robots.clearance=-0.1"}).ok());
  const std::string csv = Write("qocsim_layout_bad.csv", "x,y\n0,0\n0.5,0\n");
  const auto rows =
      Compile(Write("qocsim_layout_badcsv.yaml",
                    "robots:\n  model: rigid\n  count: 2\n  layout: csv\n  csv: " + csv + "\n"),
              {});
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.error().where, csv);
}

}  // namespace
}  // namespace qocsim::sim
