#include "sim/scene.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "sim/experiment.h"

namespace qocsim::sim {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

core::Status LoadAndCompile(const std::string& path);

TEST(Scene, ShippedScenesLoadAndCompile) {
  for (const char* f : {"paper_d1.yaml", "paper_d2.yaml", "formation_80_wheeled.yaml",
                        "benchmark_1000_rigid.yaml", "formation_keeping_80_wheeled.yaml",
                        "rendezvous_80_wheeled_slow.yaml", "crossing_16_wheeled.yaml"}) {
    const auto s = LoadAndCompile(std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes/" + f);
    EXPECT_TRUE(s.ok()) << f << ": " << (s.ok() ? "" : s.error().What());
  }
}

// The shipped physical scenes keep every body on the floor (no body above its rest height plus
// 5 cm) over their first seconds, where the spawns and the first contacts are, for three seeds.
TEST(Scene, ShippedPhysicalScenesKeepBodiesOnTheFloor) {
  for (const auto& [file, horizon] : {std::pair{"formation_80_wheeled.yaml", "3s"},
                                      std::pair{"formation_keeping_80_wheeled.yaml", "1s"},
                                      std::pair{"rendezvous_80_wheeled_slow.yaml", "1s"},
                                      std::pair{"benchmark_1000_rigid.yaml", "0.5s"}}) {
    for (const int seed : {1, 2, 3}) {
      auto scene = LoadScene(
          std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes/" + file,
          {fmt::format("simulation.horizon={}", horizon), fmt::format("simulation.seed={}", seed)});
      ASSERT_TRUE(scene.ok()) << scene.error().What();
      auto e = CompileExperiment(*scene, Stage::kLoop);
      ASSERT_TRUE(e.ok()) << file << " seed " << seed << ": " << e.error().What();
      const auto r = RunExperiment(*e, scene->robots.model, scene->seed());
      ASSERT_TRUE(r.ok());
      EXPECT_TRUE(r->physical_fault.empty())
          << file << " seed " << seed << ": " << r->physical_fault;
      for (const auto& o : r->robots) ASSERT_LT(o.max_lift, kAirborneLift) << file;
    }
  }
}

// The slots layout puts every robot within its jitter of its own slot, and keeps that slot.
TEST(Scene, SlotsLayoutStartsEachRobotNearItsOwnSlot) {
  const auto path =
      Write("qocsim_scene_slots.yaml",
            "robots:\n  count: 12\n  layout: slots\n  jitter: 0.01\n  model: limited\n"
            "formation:\n  shape: circle\n");
  auto scene = LoadScene(path);
  ASSERT_TRUE(scene.ok()) << scene.error().What();
  auto e = CompileExperiment(*scene, Stage::kModel);
  ASSERT_TRUE(e.ok()) << e.error().What();
  ASSERT_EQ(e->offsets.size(), 12u);
  double largest = 0.0;
  for (int i = 0; i < 12; ++i) {
    const double dx = e->initial[i].x - e->offsets[i].x, dy = e->initial[i].y - e->offsets[i].y;
    EXPECT_LE(std::max(std::abs(dx), std::abs(dy)), 0.01) << "robot " << i;
    largest = std::max(largest, std::hypot(dx, dy));
  }
  EXPECT_GT(largest, 0.001);  // a disturbance, not the slots themselves
}

TEST(Scene, ReadsValuesAndResolvesBack) {
  const auto path =
      Write("qocsim_scene_ok.yaml",
            "robots:\n  count: 12\n  model: rigid\n  sinr_db: 9.5\nnetwork:\n  pattern: UDUUD\n"
            "  backhaul:\n    sigma: 0.25ms\nsimulation:\n  physics_dt: 0.25ms\n  seed: 9\n");
  const auto s = LoadScene(path);
  ASSERT_TRUE(s.ok()) << s.error().What();
  EXPECT_EQ(s->robots_count(), 12);
  EXPECT_EQ(s->robots.model, RobotModel::kRigid);
  EXPECT_EQ(s->scenario.cell.grid.pattern, "UDUUD");
  EXPECT_EQ(s->scenario.table.backhaul.sigma_ns, 250'000);
  EXPECT_EQ(s->physics_dt_ns, 250'000);
  EXPECT_EQ(s->seed(), 9u);
  // The resolved YAML reads back to the same scene.
  const auto again = LoadScene(Write("qocsim_scene_resolved.yaml", SceneToYaml(*s)));
  ASSERT_TRUE(again.ok()) << again.error().What();
  EXPECT_EQ(SceneToYaml(*again).substr(SceneToYaml(*again).find('\n')),
            SceneToYaml(*s).substr(SceneToYaml(*s).find('\n')));
}

// The field list is the one place a key exists: every key it lists can be set with --set, is
// written to the resolved YAML and is described in docs/scenes.md.
TEST(Scene, EveryKeyIsSettableWrittenAndDocumented) {
  std::ifstream doc_file(std::string(QOCSIM_SOURCE_DIR) + "/docs/scenes.md");
  const std::string doc((std::istreambuf_iterator<char>(doc_file)), {});
  ASSERT_FALSE(doc.empty());
  const auto path = Write("qocsim_scene_keys.yaml", "");
  const std::string resolved = SceneToYaml(*LoadScene(path));
  std::istringstream keys(SceneKeys());
  int count = 0;
  for (std::string line; std::getline(keys, line); ++count) {
    const std::string key = line.substr(0, line.find('\t'));
    const std::string leaf = key.substr(key.rfind('.') + 1);
    const std::string value =
        line.substr(key.size() + 1, line.find('\t', key.size() + 1) - key.size() - 1);
    EXPECT_TRUE(doc.find("`" + leaf + "`") != std::string::npos ||
                doc.find("." + leaf + "`") != std::string::npos)
        << key << " is not in docs/scenes.md";
    if (value == "none") continue;  // optional files and lists
    EXPECT_NE(resolved.find(" " + leaf + ": " + value + "\n"), std::string::npos) << key;
    const auto set = LoadScene(path, {key + "=" + value});
    EXPECT_TRUE(set.ok()) << key << ": " << (set.ok() ? "" : set.error().What());
  }
  EXPECT_EQ(count, 102);  // 57 + lateral_accel, rest_speed, solver_iterations, late_command,
                          // command_deadline, backhaul.format, backhaul.unit, link, trace, the 10
                          // keys of uplink and of downlink, loss_model and loss_burst, the 12
                          // keys of robots.safety, formation.csv and formation.assignment
  const auto unknown = LoadScene(path, {"robots.colour=red"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().where, "--set robots.colour");
}

TEST(Scene, OverridesApply) {
  const auto path = Write("qocsim_scene_set.yaml", "robots:\n  count: 12\n");
  const auto s = LoadScene(path, {"robots.count=20", "network.pattern=UUDUD"});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->robots_count(), 20);
  EXPECT_EQ(s->scenario.cell.grid.pattern, "UUDUD");
  const auto bad = LoadScene(path, {"robots.count=-3"});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where, "--set robots.count");
  EXPECT_EQ(bad.error().kind, core::WhereKind::kFlag);
  // The same value in the file is located at its line, as a file.
  const auto in_file = LoadScene(Write("qocsim_scene_bad_count.yaml", "robots:\n  count: -3\n"));
  ASSERT_FALSE(in_file.ok());
  EXPECT_EQ(in_file.error().kind, core::WhereKind::kFile);
  EXPECT_NE(in_file.error().where.find("qocsim_scene_bad_count.yaml:2"), std::string::npos)
      << in_file.error().What();
}

struct BadCase {
  const char* text;
  const char* field;
  int line;
};

class MalformedScene : public ::testing::TestWithParam<BadCase> {};

// A scene is read (LoadScene) and then compiled (CompileExperiment); an error at either step
// names the key and its file:line.
core::Status LoadAndCompile(const std::string& path) {
  auto scene = LoadScene(path);
  if (!scene.ok()) return scene.error();
  auto e = CompileExperiment(*scene, Stage::kModel);
  if (!e.ok()) return e.error();
  return core::Ok{};
}

TEST_P(MalformedScene, NamesTheFieldWithFileAndLine) {
  const BadCase c = GetParam();
  // One file per case: CTest runs the cases in parallel processes.
  const auto path =
      Write(fmt::format("qocsim_scene_bad_{}.yaml", std::hash<std::string>{}(c.text)), c.text);
  const auto s = LoadAndCompile(path);
  ASSERT_FALSE(s.ok()) << c.text;
  EXPECT_NE(s.error().message.find(c.field), std::string::npos) << s.error().What();
  EXPECT_EQ(s.error().where, path + ":" + std::to_string(c.line)) << s.error().What();
}

INSTANTIATE_TEST_SUITE_P(
    Catalogue, MalformedScene,
    ::testing::Values(
        BadCase{"robots:\n  count: 10\n  cuont: 3\n", "robots.cuont", 3},
        BadCase{"robots:\n  count: ten\n", "robots.count", 2},
        BadCase{"robots:\n  count: -4\n", "robots.count", 2},
        BadCase{"simulation:\n  physics_dt: 0.3ms\n", "simulation.physics_dt", 2},
        BadCase{"simulation:\n  horizon: 2\n", "simulation.horizon", 2},
        BadCase{"network:\n  pattern: UUXDD\n", "network.pattern", 2},
        BadCase{"network:\n  bandwidth: 7MHz\n", "network.bandwidth", 2},
        BadCase{"network:\n  backhaul:\n    sigma: 0ms\n", "network.backhaul.sigma", 3},
        BadCase{"robots:\n  model: hovercraft\n", "robots.model", 2},
        BadCase{"controller:\n  kappa: -1\n", "controller.kappa", 2},
        BadCase{"scheduler:\n  scheme: 7\n", "scheduler.scheme", 2},
        BadCase{"robots:\n  count: 3\n  sinr_db: [1, 2]\n", "robots.sinr_db", 3},
        BadCase{"sensors: {}\n", "sensors", 1}, BadCase{"robots: [1, 2]\n", "robots", 1},
        // A repeated key is named at its second line, with its first.
        BadCase{"robots:\n  count: 4\n  count: 5\n", "first at", 3},
        BadCase{"robots:\n  count: 4\nrobots:\n  count: 5\n", "robots: given twice", 3},
        BadCase{"robots:\n  count: 4\n? [a, b]\n: 1\n", "plain names", 3},
        BadCase{"robots:\n  layout: slots\n", "needs a formation", 2},
        // The safety layer needs a body; formation csv needs its file; given needs csv slots.
        BadCase{"robots:\n  safety:\n    mode: barrier\n", "robots.safety.mode: the ideal model",
                3},
        BadCase{"robots:\n  model: wheeled\n  safety:\n    mode: shield\n", "robots.safety.mode",
                4},
        BadCase{"robots:\n  model: wheeled\n  safety:\n    barrier_gain: 0\n",
                "robots.safety.barrier_gain", 4},
        BadCase{"formation:\n  shape: csv\n", "formation.csv: shape csv needs a file", 2},
        BadCase{"formation:\n  shape: circle\n  assignment: given\n", "formation.assignment", 3}));

// Formation slots from a file: read as the layout file is, each slot pair at least one slot
// pitch apart, else an error naming the rows.
TEST(Scene, CsvFormationSlotsAreCheckedAndGivenInOrder) {
  const std::string dir = ::testing::TempDir();
  std::ofstream(dir + "/qocsim_slots_near.csv") << "x,y\n0,0\n1,0\n4,0\n";
  std::ofstream(dir + "/qocsim_slots_ok.csv") << "x,y\n-4,0\n0,0\n4,0\n";
  std::ofstream(dir + "/qocsim_start.csv") << "x,y\n4,0\n0,4\n-4,0\n";
  const std::string common =
      "robots:\n  count: 3\n  model: wheeled\n  layout: csv\n  csv: " + dir +
      "/qocsim_start.csv\nformation:\n  shape: csv\n  assignment: given\n  csv: ";
  const auto near = LoadAndCompile(
      Write("qocsim_scene_csv_near.yaml", common + dir + "/qocsim_slots_near.csv\n"));
  ASSERT_FALSE(near.ok());
  EXPECT_NE(near.error().message.find("data rows 1 and 2"), std::string::npos)
      << near.error().What();
  auto scene =
      LoadScene(Write("qocsim_scene_csv_ok.yaml", common + dir + "/qocsim_slots_ok.csv\n"));
  ASSERT_TRUE(scene.ok()) << scene.error().What();
  const auto e = CompileExperiment(*scene, Stage::kModel);
  ASSERT_TRUE(e.ok()) << e.error().What();
  // Given: robot i takes slot i, whatever the distances (robot 0 at x = 4 goes to x = -4).
  ASSERT_EQ(e->offsets.size(), 3u);
  EXPECT_EQ(e->offsets[0].x, -4.0);
  EXPECT_EQ(e->offsets[2].x, 4.0);
}

TEST(Scene, NotYamlOrMissing) {
  EXPECT_FALSE(LoadScene("/nonexistent/scene.yaml").ok());
  const auto s = LoadScene(Write("qocsim_scene_broken.yaml", "robots:\n  count: [1,\n"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().where.find("qocsim_scene_broken.yaml:"), std::string::npos);
}

}  // namespace
}  // namespace qocsim::sim
