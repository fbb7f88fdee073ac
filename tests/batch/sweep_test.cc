#include "batch/sweep.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

namespace qocsim::batch {
namespace {

const char* kSpec =
    "base: scene.yaml\n"
    "set: {simulation.horizon: 1s}\n"
    "axes:\n"
    "  - key: controller.kappa\n"
    "    range: {from: 0.25, to: 1, step: 0.25}\n"
    "  - zip:\n"
    "      - {key: network.q_ul, values: [0.9, 0.99]}\n"
    "      - {key: network.period, range: {from: 10, to: 20, step: 10, unit: ms}}\n"
    "seeds: {from: 7, count: 3}\n";

TEST(SweepSpec, PointsAreTheAxesProductFirstAxisSlowestZippedAxesTogether) {
  auto spec = ParseSweepSpec(kSpec, "spec.yaml");
  ASSERT_TRUE(spec.ok()) << spec.error().What();
  EXPECT_EQ(spec->points(), 8u);  // 4 gains x 2 zipped pairs
  EXPECT_EQ(spec->runs(), 3u);
  EXPECT_EQ(spec->items(), 24u);
  EXPECT_EQ(spec->AxisKeys(),
            (std::vector<std::string>{"controller.kappa", "network.q_ul", "network.period"}));
  EXPECT_EQ(spec->PointValues(0), (std::vector<std::string>{"0.25", "0.9", "10ms"}));
  EXPECT_EQ(spec->PointValues(1), (std::vector<std::string>{"0.25", "0.99", "20ms"}));
  EXPECT_EQ(spec->PointValues(7), (std::vector<std::string>{"1", "0.99", "20ms"}));
  // Item 5 is point 1, seed 7 + 2: the fixed set first, then the axes, then the seed.
  EXPECT_EQ(
      spec->ItemOverrides(5),
      (std::vector<std::string>{"simulation.horizon=1s", "controller.kappa=0.25",
                                "network.q_ul=0.99", "network.period=20ms", "simulation.seed=9"}));
}

TEST(SweepSpec, ARangeEndsAtItsLastWholeStepWithoutFloatingDrift) {
  auto spec = ParseSweepSpec(
      "base: s.yaml\naxes:\n  - key: controller.kappa\n    range: {from: 0.1, to: 0.7, step: "
      "0.1}\n",
      "spec.yaml");
  ASSERT_TRUE(spec.ok()) << spec.error().What();
  ASSERT_EQ(spec->points(), 7u);  // 0.1 + 6 x 0.1 = 0.7000000000000001 still counts
  EXPECT_EQ(spec->PointValues(2)[0], "0.3");
  EXPECT_EQ(spec->PointValues(6)[0], "0.7");
}

TEST(SweepSpec, ErrorsNameTheKeyAndLine) {
  auto bad = ParseSweepSpec(
      "base: s.yaml\naxes:\n  - key: controller.kappa\n    values: [1]\n"
      "  - key: controller.kappa\n    values: [2]\n",
      "spec.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where, "spec.yaml:5");
  EXPECT_NE(bad.error().message.find("axes[1].key: 'controller.kappa' is given twice"),
            std::string::npos);
  auto seed_twice = ParseSweepSpec(
      "base: s.yaml\naxes:\n  - key: simulation.seed\n    values: [1]\nseeds: [1]\n", "spec.yaml");
  ASSERT_FALSE(seed_twice.ok());
  EXPECT_EQ(seed_twice.error().where, "spec.yaml:5");
}

TEST(SweepSpec, ShippedSpecsLoadAndCheckEveryValueOnTheirScenes) {
  const std::string dir = std::string(QOCSIM_SOURCE_DIR) + "/assets/sweeps/";
  auto gain = LoadSweepSpec(dir + "gain_seeds.yaml");
  ASSERT_TRUE(gain.ok()) << gain.error().What();
  EXPECT_EQ(gain->points(), 12u);  // kappa 0.25..1.5 step 0.25 x two reliabilities
  EXPECT_EQ(gain->items(), 96u);
  auto table = LoadSweepSpec(dir + "table_period.yaml");
  ASSERT_TRUE(table.ok()) << table.error().What();
  EXPECT_EQ(table->compute, SweepCompute::kTable);
  EXPECT_EQ(table->items(), table->points());
}

TEST(SweepShards, TileTheItemsForAnyCountAndBalanceTheirCost) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> cost(0.01, 5.0);
  for (std::size_t points : {1u, 5u, 37u}) {
    std::vector<double> costs(points);
    for (double& c : costs) c = cost(rng);
    for (std::size_t runs : {1u, 4u}) {
      double total = 0, largest = 0;
      for (double c : costs) total += c * static_cast<double>(runs), largest = std::max(largest, c);
      for (std::size_t n = 1; n <= 9 && n <= points * runs; ++n) {
        std::size_t next = 0;
        for (std::size_t k = 0; k < n; ++k) {
          const ItemRange r = ShardItems(costs, runs, k, n);
          EXPECT_EQ(r.first, next) << points << " " << runs << " " << n << " " << k;
          EXPECT_LE(r.first, r.last);
          double mine = 0;
          for (std::size_t i = r.first; i < r.last; ++i) mine += costs[i / runs];
          // Midpoint assignment: a shard's cost is within one item of its share.
          EXPECT_LE(std::abs(mine - total / static_cast<double>(n)), largest + 1e-9);
          next = r.last;
        }
        EXPECT_EQ(next, points * runs);
      }
    }
  }
}

// The results' files written into `files` by name (appends appended).
OutputWriter IntoMap(std::map<std::string, std::string>& files) {
  return [&files](const std::string& n, const std::string& c, bool append) {
    files[n] = append ? files[n] + c : c;
    return core::Status(core::Ok{});
  };
}

TEST(SweepRecords, TheItemIsReadFromTheRecordsPrefix) {
  EXPECT_EQ(*RecordItem("{\"item\":42,\"point\":3}"), 42u);
  EXPECT_FALSE(RecordItem("{\"item\":,\"point\":3}").ok());
  EXPECT_FALSE(RecordItem("{\"point\":3,\"item\":42}").ok());
  EXPECT_FALSE(RecordItem("garbage").ok());
}

// Merged results from hand-made records: the mean and CI over seeds, and a metric one run lacks.
TEST(SweepResults, PointsAggregateTheirSeedsWithTheCiAndAMissingMetricHasNoMean) {
  auto spec = ParseSweepSpec(
      "base: s.yaml\naxes:\n  - key: controller.kappa\n    values: [1, 2]\nseeds: [1, 2, 3]\n"
      "metrics: [fleet_auc, settling_time_mean_s]\n",
      "spec.yaml");
  ASSERT_TRUE(spec.ok()) << spec.error().What();
  auto record = [&](std::size_t item) -> core::Result<std::string> {
    const std::size_t p = item / 3, r = item % 3;
    nlohmann::ordered_json fleet = nlohmann::ordered_json::object();
    for (const auto& m : SweepMetricNames()) fleet[m] = 0.0;
    fleet["fleet_auc"] = static_cast<double>(p * 10 + r + 1);  // 1,2,3 and 11,12,13
    fleet["settling_time_mean_s"] =
        p == 1 && r == 2 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(0.5);
    fleet["diverged"] = false;
    return nlohmann::ordered_json{{"item", item},
                                  {"point", p},
                                  {"seed", r + 1},
                                  {"fleet", fleet},
                                  {"plan", {{"objective", 1.0}}}}
        .dump();
  };
  std::map<std::string, std::string> files;
  ASSERT_TRUE(WriteSweepResults(*spec, record, IntoMap(files)).ok());
  const double ci = 1.96 * 1.0 / std::sqrt(3.0);  // sample sd of {1,2,3} is 1
  EXPECT_EQ(files["sweep.csv"],
            fmt::format("point,controller.kappa,runs,diverged_runs,fleet_auc_mean,fleet_auc_ci95,"
                        "settling_time_mean_s_mean,settling_time_mean_s_ci95\n"
                        "0,1,3,0,2,{0},0.5,0\n1,2,3,0,12,{0},,\n",
                        ci));
  const auto point = nlohmann::json::parse(files["points/1/metrics.json"]);
  EXPECT_EQ(point["fleet"]["settling_time_mean_s"]["runs"], 2);
  EXPECT_TRUE(point["fleet"]["settling_time_mean_s"]["mean"].is_null());
  EXPECT_EQ(point["per_run"].size(), 3u);
  EXPECT_EQ(files["spec.yaml"], spec->text);
  // A damaged record (the wrong item) is refused, not merged.
  auto wrong = [&](std::size_t item) { return record(item == 4 ? 5 : item); };
  EXPECT_FALSE(WriteSweepResults(*spec, wrong, [](const std::string&, const std::string&, bool) {
                 return core::Status(core::Ok{});
               }).ok());
}

// The spec's metric order is not SweepMetricNames' order: each column still holds its own metric.
TEST(SweepResults, ColumnsFollowTheSpecsMetricOrderNotTheInternalOne) {
  auto spec = ParseSweepSpec(
      "base: s.yaml\naxes:\n  - key: controller.kappa\n    values: [1]\nseeds: [1, 2]\n"
      "metrics: [uplink_lost, qoc_mean, fleet_auc]\n",
      "spec.yaml");
  ASSERT_TRUE(spec.ok()) << spec.error().What();
  auto record = [&](std::size_t item) -> core::Result<std::string> {
    nlohmann::ordered_json fleet = nlohmann::ordered_json::object();
    for (const auto& m : SweepMetricNames()) fleet[m] = 0.0;
    fleet["fleet_auc"] = 0.25 + 0.5 * static_cast<double>(item);  // 0.25, 0.75: mean 0.5
    fleet["qoc_mean"] = 0.125;
    fleet["uplink_lost"] = 3.0 + 2 * static_cast<double>(item);  // 3, 5: mean 4
    fleet["diverged"] = false;
    return nlohmann::ordered_json{{"item", item},
                                  {"point", 0},
                                  {"seed", item + 1},
                                  {"fleet", fleet},
                                  {"plan", {{"objective", 1.0}}}}
        .dump();
  };
  std::map<std::string, std::string> files;
  ASSERT_TRUE(WriteSweepResults(*spec, record, IntoMap(files)).ok());
  // sample sd of {3, 5} is sqrt(2), of {0.25, 0.75} sqrt(2)/4; CI = 1.96 sd / sqrt(2)
  EXPECT_EQ(
      files["sweep.csv"],
      fmt::format("point,controller.kappa,runs,diverged_runs,uplink_lost_mean,uplink_lost_ci95,"
                  "qoc_mean_mean,qoc_mean_ci95,fleet_auc_mean,fleet_auc_ci95\n"
                  "0,1,2,0,4,{},0.125,0,0.5,{}\n",
                  1.96, 1.96 / 4));
}

}  // namespace
}  // namespace qocsim::batch
