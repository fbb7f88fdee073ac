#include "studies/validity.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace qocsim::studies {
namespace {

sim::SceneConfig SmallScene(const std::string& model) {
  const auto path = std::filesystem::temp_directory_path() / "qocsim_validity_scene.yaml";
  std::ofstream(path) << "robots:\n  count: 6\n  layout: slots\n  jitter: 0.01\n  model: " << model
                      << "\nformation:\n  shape: circle\nscheduler:\n  table_runs: 3\n"
                         "simulation:\n  horizon: 1s\n";
  auto scene = sim::LoadScene(path.string());
  EXPECT_TRUE(scene.ok()) << scene.error().What();
  return *scene;
}

// A 2 x 2 map: the kinematic model follows the ideal one at a low gain and small spread (the
// table predicts it) and falls behind at a high gain and large spread (the limits take over);
// the network costs more at the higher gain; the same map twice is the same.
TEST(Validity, TwoByTwoMapSeparatesTheRegimes) {
  ValidityConfig c;
  c.gains = {0.05, 0.8};
  c.spreads = {0.5, 8.0};
  auto plan = PrepareValidity(SmallScene("limited"), c);
  ASSERT_TRUE(plan.ok()) << plan.error().What();
  const auto map = RunValidity(*plan);
  ASSERT_TRUE(map.ok()) << map.error().What();
  ASSERT_EQ(map->cells.size(), 4u);
  const ValidityCell &gentle = map->cells[0], &hard = map->cells[3];
  EXPECT_DOUBLE_EQ(gentle.gain, 0.05);
  EXPECT_DOUBLE_EQ(gentle.spread, 0.5);
  EXPECT_DOUBLE_EQ(hard.gain, 0.8);
  EXPECT_DOUBLE_EQ(hard.spread, 8.0);
  EXPECT_NEAR(gentle.spread_m, 0.005, 1e-15);
  EXPECT_LE(gentle.ratio, c.valid_ratio);
  EXPECT_GT(hard.ratio, 2.0);
  for (const ValidityCell& v : map->cells) {
    EXPECT_GE(v.ratio, 1.0 - 1e-9);  // limits never help
    EXPECT_GT(v.q_net_ideal, 0.0);
    EXPECT_LE(v.q_net_ideal, 1.0);
    EXPECT_EQ(v.faults, 0);
  }
  EXPECT_LT(map->cells[2].q_net_ideal, map->cells[0].q_net_ideal);  // the network costs more
  const auto again = RunValidity(*plan);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(ValidityCsv(*map), ValidityCsv(*again));
}

TEST(Validity, BadInputNamesTheField) {
  ValidityConfig c;
  const auto ideal = PrepareValidity(SmallScene("ideal"), c);  // nothing to compare
  ASSERT_FALSE(ideal.ok());
  EXPECT_NE(ideal.error().message.find("robots.model"), std::string::npos);
  c.gains = {0.1, -1.0};
  EXPECT_EQ(PrepareValidity(SmallScene("limited"), c).error().where, "gains");
  c.gains = {0.1};
  c.spreads = {};
  EXPECT_EQ(PrepareValidity(SmallScene("limited"), c).error().where, "spreads");
  c.spreads = {1e9};
  EXPECT_EQ(PrepareValidity(SmallScene("limited"), c).error().where, "spreads");
}

}  // namespace
}  // namespace qocsim::studies
