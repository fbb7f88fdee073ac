#include "studies/ablation.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <utility>

#include "sim/scene.h"

namespace qocsim::studies {
namespace {

sim::Experiment SmallExperiment() {
  const auto path = std::filesystem::temp_directory_path() / "qocsim_ablation_scene.yaml";
  std::ofstream(path) << "robots:\n  count: 6\n  model: wheeled\n  layout: uniform\n  square: 12\n"
                         "controller:\n  kappa: 2\nscheduler:\n  table_runs: 3\n"
                         "simulation:\n  horizon: 1s\n";
  auto scene = sim::LoadScene(path.string());
  EXPECT_TRUE(scene.ok()) << scene.error().What();
  auto e = sim::CompileExperiment(*scene, sim::Stage::kLoop);
  EXPECT_TRUE(e.ok()) << e.error().What();
  return std::move(*e);
}

// The levels in order, each with the scene's network and a perfect one: the perfect half is the
// same run as sim::RunExperiment's perfect network; the network costs the ideal fleet something (a
// lossy, delayed link); the speed limits slow a saturated fleet's convergence at every network;
// no body leaves the floor; and the same call gives the same numbers.
TEST(Ablation, LevelsWithAndWithoutTheNetwork) {
  const sim::Experiment e = SmallExperiment();
  const auto r = RunAblation(e, 2);
  ASSERT_TRUE(r.ok()) << r.error().What();
  ASSERT_EQ(r->levels.size(), 6u);
  const char* names[] = {"ideal", "+limits", "+rigid body", "+wheels", "+collisions", "+safety"};
  for (int l = 0; l < 6; ++l) {
    const LevelResult& level = r->levels[l];
    EXPECT_STREQ(level.level.name, names[l]);
    EXPECT_EQ(level.physical_faults, 0) << names[l];
    EXPECT_EQ(level.diverged, 0) << names[l];
    EXPECT_GT(level.q_net.mean, 0.0);
  }
  const LevelResult &ideal = r->levels[0], &limits = r->levels[1];
  // Below +collisions bodies pass through each other; +safety keeps them from touching.
  EXPECT_EQ(r->levels[3].contact_episodes_mean, 0.0);
  EXPECT_LE(r->levels[5].contact_episodes_mean, r->levels[4].contact_episodes_mean);
  EXPECT_LT(ideal.q_net.mean, 1.0);  // the scene's network delays and loses packets
  EXPECT_GT(ideal.fleet_auc.mean, ideal.fleet_auc_perfect.mean);
  EXPECT_GT(limits.fleet_auc.mean, ideal.fleet_auc.mean);
  EXPECT_GT(limits.fleet_auc_perfect.mean, ideal.fleet_auc_perfect.mean);
  for (const auto& [model, level] : {std::pair{sim::RobotModel::kIdeal, &ideal},
                                     std::pair{sim::RobotModel::kLimited, &limits}}) {
    double perfect = 0.0, ratio = 0.0;
    for (const std::uint64_t seed : {e.scene.seed(), e.scene.seed() + 1}) {
      // Seed k on its own layout: the scene's for the first, seed k's draw for the next.
      const auto layout = sim::WithLayoutOf(e, seed);
      ASSERT_TRUE(layout.ok());
      const auto p = sim::RunExperiment(*layout, model, seed, 0, true);
      const auto a = sim::RunExperiment(*layout, model, seed, 0, false);
      ASSERT_TRUE(p.ok() && a.ok());
      perfect += sim::FleetAuc(*p) / 2;
      ratio += sim::FleetAuc(*p) / sim::FleetAuc(*a) / 2;
    }
    EXPECT_DOUBLE_EQ(level->fleet_auc_perfect.mean, perfect);
    EXPECT_DOUBLE_EQ(level->q_net.mean, ratio);
  }
  const auto again = RunAblation(e, 2);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(AblationCsv(*r).substr(0, 200), AblationCsv(*again).substr(0, 200));
}

// Seeds that vary the layout: with a physical model the perfect network's fleet AUC differs
// between the two layouts (CI above 0); with the layout fixed it is the same run twice (CI 0).
TEST(Ablation, SeedsDrawTheirOwnLayoutUnlessItIsFixed) {
  const sim::Experiment e = SmallExperiment();
  const auto drawn = RunAblation(e, 2);
  const auto fixed = RunAblation(e, 2, {}, true);
  ASSERT_TRUE(drawn.ok() && fixed.ok());
  const LevelResult &moving = drawn->levels[1], &still = fixed->levels[1];  // +limits
  EXPECT_GT(moving.fleet_auc_perfect.ci95, 0.0);
  EXPECT_EQ(still.fleet_auc_perfect.ci95, 0.0);
  // The first seed is the scene's layout either way.
  const auto first = sim::WithLayoutOf(e, e.scene.seed());
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->initial.size(), e.initial.size());
  for (std::size_t i = 0; i < e.initial.size(); ++i) {
    EXPECT_EQ(first->initial[i].x, e.initial[i].x);
    EXPECT_EQ(first->yaw[i], e.yaw[i]);
  }
}

}  // namespace
}  // namespace qocsim::studies
