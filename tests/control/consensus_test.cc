#include "control/consensus.h"

#include <gtest/gtest.h>

#include <cmath>

namespace qocsim::control {
namespace {

constexpr core::TimeNs kMs = core::kNsPerMs;

struct Scenario {
  ConsensusConfig config;
  std::vector<Point2> initial;
  std::vector<LoopParams> loops{LoopParams::SingleP(0, 1.0)};
  std::vector<Point2> offsets;
  std::uint64_t seed = 1;

  explicit Scenario(int robots = 80, std::uint64_t layout_seed = 1) {
    config.robots = robots;
    config.kappa = 1.0 / (robots * 0.010);  // kappa N tau = 1
    core::RandomStream rng(layout_seed, {});
    initial = UniformSquareLayout(robots, 20.0, rng);
  }
  RunMetrics Run(std::vector<std::vector<PathPoint>>* paths = nullptr) const {
    auto model = ConsensusModel::Make(config);
    EXPECT_TRUE(model.ok());
    core::RandomLanes rng(seed, {});
    return SimulateRun(*model, {&initial, offsets.empty() ? nullptr : &offsets, &loops}, rng,
                       paths);
  }
};

Point2 Centroid(const std::vector<Point2>& p) {
  Point2 c;
  for (const auto& q : p) c.x += q.x / p.size(), c.y += q.y / p.size();
  return c;
}

// The layout is uniform on [-side/2, side/2]^2: it fills the square (a shifted or shrunk square
// leaves a margin empty) and its mean is 0 within 4 standard errors (side / sqrt(12 n) each).
TEST(Consensus, UniformLayoutFillsTheCentredSquare) {
  const int n = 20000;
  const double side = 20.0;
  core::RandomStream rng(7, {});
  const std::vector<Point2> p = UniformSquareLayout(n, side, rng);
  double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
  for (const auto& q : p) {
    lo_x = std::min(lo_x, q.x), hi_x = std::max(hi_x, q.x);
    lo_y = std::min(lo_y, q.y), hi_y = std::max(hi_y, q.y);
  }
  for (double lo : {lo_x, lo_y}) EXPECT_TRUE(lo >= -0.5 * side && lo < -0.499 * side) << lo;
  for (double hi : {hi_x, hi_y}) EXPECT_TRUE(hi <= 0.5 * side && hi > 0.499 * side) << hi;
  const Point2 c = Centroid(p);
  const double se = side / std::sqrt(12.0 * n);
  EXPECT_LT(std::abs(c.x), 4 * se);
  EXPECT_LT(std::abs(c.y), 4 * se);
}

TEST(Consensus, DeadbeatLoopHasAucTauOverThree) {
  // d = 0, p = 1, kappa N tau = 1: every robot reaches the centroid in one period along a
  // straight line, so |delta(t)| = |delta(0)| (1 - t / tau) and AUC = tau / 3.
  const Scenario s;
  std::vector<std::vector<PathPoint>> paths;
  const RunMetrics m = s.Run(&paths);
  ASSERT_FALSE(m.diverged);
  for (const RobotMetrics& r : m.robots) {
    EXPECT_NEAR(r.auc, 0.010 / 3.0, 1e-14);
    EXPECT_NEAR(r.settling_time, 0.99 * 0.010, 1e-12);  // 1% left at 0.99 tau
    EXPECT_FALSE(r.unstable);
  }
  EXPECT_EQ(m.loops, 80 * 200);
  EXPECT_EQ(m.uplinks_lost + m.commands_lost, 0);
}

TEST(Consensus, DeadbeatEnergyIsHandComputed) {
  // u_i = -delta_i(0) / tau for one period: E_i = |delta_i(0)|^2 / tau.
  const Scenario s(4);
  const RunMetrics m = s.Run();
  const Point2 c = Centroid(s.initial);
  for (int i = 0; i < 4; ++i) {
    const double dx = s.initial[i].x - c.x, dy = s.initial[i].y - c.y;
    EXPECT_NEAR(m.robots[i].energy, (dx * dx + dy * dy) / 0.010, 1e-9);
  }
}

TEST(Consensus, NoLoopEverSucceedsGivesAucT) {
  Scenario s;
  s.loops = {LoopParams::SingleP(0, 0.0)};
  const RunMetrics m = s.Run();
  for (const RobotMetrics& r : m.robots) {
    EXPECT_NEAR(r.auc, 2.0, 1e-12);
    EXPECT_EQ(r.energy, 0.0);
    EXPECT_TRUE(r.unstable);  // 2 s > 1 s threshold
  }
  EXPECT_EQ(m.uplinks_lost, 80 * 200);
}

// With a one-period delay the disagreement obeys delta_{k+2} = delta_{k+1} - a delta_k,
// a = kappa N tau: bounded iff a < 1.
TEST(Consensus, OnePeriodDelayIsStableIffGainBelowOne) {
  for (double a : {0.98, 1.02}) {
    Scenario s(16);
    s.config.kappa = a / (16 * 0.010);
    s.config.horizon_ns = 200 * core::kNsPerS;
    s.loops = {LoopParams::SingleP(10 * kMs, 1.0)};
    const RunMetrics m = s.Run();
    if (a < 1.0) {
      EXPECT_FALSE(m.diverged) << a;
      for (const auto& r : m.robots) EXPECT_TRUE(std::isfinite(r.auc)) << a;
    } else {
      EXPECT_TRUE(m.diverged) << a;
      EXPECT_GT(m.diverged_at, 1.0);
      for (const auto& r : m.robots) EXPECT_TRUE(r.unstable);
    }
  }
}

TEST(Consensus, CentroidIsPreservedWhenEveryLoopSucceeds) {
  Scenario s;
  s.loops = {LoopParams::SingleP(3 * kMs + 500'000, 1.0)};
  const RunMetrics m = s.Run();
  const Point2 c = Centroid(s.initial);
  EXPECT_NEAR(m.consensus_point.x, c.x, 1e-12);
  EXPECT_NEAR(m.consensus_point.y, c.y, 1e-12);
}

TEST(Consensus, CompleteGraphDeterministicAucDoesNotDependOnLayout) {
  for (core::TimeNs d : {core::TimeNs{0}, 2 * kMs, 7 * kMs + 500'000}) {
    Scenario a(80, 1), b(80, 99);
    a.loops = b.loops = {LoopParams::SingleP(d, 1.0)};
    const RunMetrics ma = a.Run(), mb = b.Run();
    EXPECT_NEAR(ma.MeanAuc(), mb.MeanAuc(), 1e-12 * ma.MeanAuc());
    for (const auto& r : ma.robots) EXPECT_NEAR(r.auc, ma.MeanAuc(), 1e-9 * r.auc);
  }
}

TEST(Consensus, SameSeedSameBitsDifferentSeedDifferent) {
  Scenario s;
  s.loops = {LoopParams::Decomposed(2 * kMs, 0.99, 0.9, 0.99)};
  const RunMetrics a = s.Run(), b = s.Run();
  s.seed = 2;
  const RunMetrics c = s.Run();
  bool differs = false;
  for (int i = 0; i < 80; ++i) {
    EXPECT_EQ(a.robots[i].auc, b.robots[i].auc);
    EXPECT_EQ(a.robots[i].energy, b.robots[i].energy);
    differs |= a.robots[i].auc != c.robots[i].auc;
  }
  EXPECT_EQ(a.uplinks_lost, b.uplinks_lost);
  EXPECT_TRUE(differs);
}

TEST(Consensus, LossCountsFollowTheProbabilities) {
  Scenario s;
  s.config.horizon_ns = 50 * core::kNsPerS;
  s.loops = {LoopParams{1 * kMs, 0.9, 0.8}};
  const RunMetrics m = s.Run();
  const double n = static_cast<double>(m.loops);
  EXPECT_NEAR(m.uplinks_lost / n, 0.1, 4 * std::sqrt(0.09 / n));
  EXPECT_NEAR(m.commands_lost / n, 0.1, 4 * std::sqrt(0.09 / n));
}

TEST(Consensus, OnLossModes) {
  Scenario hold;
  hold.loops = {LoopParams::SingleP(0, 0.7)};
  Scenario zero = hold, timeout0 = hold;
  zero.config.on_loss.mode = OnLossConfig::Mode::kZero;
  timeout0.config.on_loss = {OnLossConfig::Mode::kTimeout, 0};
  const RunMetrics mh = hold.Run(), mz = zero.Run(), mt = timeout0.Run();
  for (int i = 0; i < 80; ++i) EXPECT_EQ(mz.robots[i].auc, mt.robots[i].auc);
  EXPECT_NE(mh.MeanAuc(), mz.MeanAuc());
  // Stopping on a loss never overshoots: with a deadbeat gain it cannot be worse than T.
  EXPECT_LT(mz.MeanAuc(), 2.0);
}

TEST(Consensus, PerRobotLoopsApplyToEachRobot) {
  Scenario s(8);
  s.loops.assign(8, LoopParams::SingleP(0, 1.0));
  s.loops[3] = LoopParams::SingleP(0, 0.0);  // robot 3 never hears back
  const RunMetrics m = s.Run();
  EXPECT_EQ(m.robots[3].energy, 0.0);
  EXPECT_GT(m.robots[2].energy, 0.0);
  EXPECT_EQ(m.uplinks_lost, 200);
}

TEST(Consensus, FormationOffsetsMeetAroundTheCentroid) {
  Scenario s(6);
  for (int i = 0; i < 6; ++i) s.offsets.push_back({std::cos(i * 1.0472), std::sin(i * 1.0472)});
  const RunMetrics m = s.Run();
  for (const auto& r : m.robots) EXPECT_NEAR(r.auc, 0.010 / 3.0, 1e-13);
}

TEST(Topology, NeighbourListsAndConnectivity) {
  std::vector<Point2> pts(9);
  for (int i = 0; i < 9; ++i) pts[i] = {static_cast<double>(i % 3), static_cast<double>(i / 3)};
  const Graph ring = MakeGraph({TopologyKind::kRing}, pts);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(ring.degree(i), 2);
  const Graph grid = MakeGraph({TopologyKind::kGrid}, pts);
  EXPECT_EQ(grid.degree(4), 4);
  EXPECT_EQ(grid.degree(0), 2);
  EXPECT_TRUE(IsConnected(grid, 9));
  const Graph near = MakeGraph({TopologyKind::kRandomGeometric, 1.01}, pts);
  EXPECT_EQ(near.degree(4), 4);
  const Graph none = MakeGraph({TopologyKind::kRandomGeometric, 0.5}, pts);
  EXPECT_FALSE(IsConnected(none, 9));
}

TEST(Consensus, RingConvergesAndKeepsTheCentroid) {
  Scenario s(12);
  s.config.topology.kind = TopologyKind::kRing;
  s.config.kappa = 20.0;  // 2 kappa tau < 1
  s.config.horizon_ns = 20 * core::kNsPerS;
  const RunMetrics m = s.Run();
  const Point2 c = Centroid(s.initial);
  EXPECT_FALSE(m.diverged);
  EXPECT_NEAR(m.consensus_point.x, c.x, 1e-9);
  for (const auto& r : m.robots) EXPECT_LT(r.auc, 1.0);
}

TEST(ConsensusModel, BadConfigNamesTheField) {
  ConsensusConfig c;
  c.robots = 1;
  EXPECT_EQ(ConsensusModel::Make(c).error().where, "robots");
  c = {};
  c.kappa = 0;
  EXPECT_EQ(ConsensusModel::Make(c).error().where, "kappa");
  c = {};
  c.sample_offset_ns = c.period_ns;
  EXPECT_EQ(ConsensusModel::Make(c).error().where, "sample_offset");
}

TEST(SettlingTime, CrossingOnASegment) {
  // From (1,0) to (0,0) over 1 s, then still: 1% of |delta(0)| is crossed at t = 0.99.
  const std::vector<PathPoint> path{{0.0, {1, 0}}, {1.0, {0, 0}}, {2.0, {0, 0}}};
  EXPECT_NEAR(SettlingTime(path, {0, 0}, 0.01), 0.99, 1e-12);
  const std::vector<PathPoint> unsettled{{0.0, {1, 0}}, {1.0, {0.5, 0}}};
  EXPECT_TRUE(std::isnan(SettlingTime(unsettled, {0, 0}, 0.01)));
}

TEST(RobotQoc, ClosedForm) {
  EXPECT_DOUBLE_EQ(RobotQoc(0.25, 1.0, 1.0), 0.75);
  EXPECT_EQ(RobotQoc(1.5, 2.0, 1.0), 0.0);  // unstable
  EXPECT_EQ(RobotQoc(std::numeric_limits<double>::infinity(), 1.0, 1.0), 0.0);
  EXPECT_EQ(RobotQoc(0.9, 0.5, 1.0), 0.0);  // worse than the table's worst stable: clipped
}

}  // namespace
}  // namespace qocsim::control
