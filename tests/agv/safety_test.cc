#include "agv/safety.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace qocsim::agv {
namespace {

using core::Point2;

// S(v) = v (T_scan + T_react) + v^2 / (2 a_max) + margin with the defaults (40 ms, 0.1 s,
// a_max 1 m/s^2, 0.1 m), by hand.
TEST(SafetyFields, StoppingDistanceIsTheScannersFormula) {
  const SafetyLayer layer(SafetyParams{}, AgvParams{}, 1);
  EXPECT_NEAR(layer.StoppingDistance(0.0), 0.1, 1e-12);
  EXPECT_NEAR(layer.StoppingDistance(0.3), 0.042 + 0.045 + 0.1, 1e-12);
  EXPECT_NEAR(layer.StoppingDistance(1.0), 0.14 + 0.5 + 0.1, 1e-12);
  EXPECT_NEAR(layer.StoppingDistance(-1.5), 0.21 + 1.125 + 0.1, 1e-12);
  AgvParams slow_brake;
  slow_brake.a_max = 0.5;
  EXPECT_NEAR(SafetyLayer(SafetyParams{}, slow_brake, 1).StoppingDistance(1.0), 0.14 + 1.0 + 0.1,
              1e-12);
}

TEST(Barrier, DistanceCoversTheBodyAndTheLookahead) {
  // diagonal hypot(0.89, 0.58) + 2 * 0.3 + 0.1
  EXPECT_NEAR(SafetyLayer(SafetyParams{}, AgvParams{}, 1).BarrierDistance(),
              std::hypot(0.89, 0.58) + 0.7, 1e-12);
}

TEST(ClosestFeasible, LeavesAFeasibleCommandUnchanged) {
  const Point2 u{0.7, -0.2};
  const Point2 out = ClosestFeasible(u, {{1, 0}, {0, 1}}, {1.0, 0.5});
  EXPECT_EQ(out.x, u.x);
  EXPECT_EQ(out.y, u.y);
  EXPECT_EQ(ClosestFeasible(u, {}, {}).x, u.x);
}

TEST(ClosestFeasible, ProjectsOnOneConstraintAndOntoACorner) {
  // x <= 0.5: (1, 1) -> (0.5, 1).
  Point2 out = ClosestFeasible({1, 1}, {{1, 0}}, {0.5});
  EXPECT_NEAR(out.x, 0.5, 1e-12);
  EXPECT_NEAR(out.y, 1.0, 1e-12);
  // x + y <= 1: (1, 1) -> (0.5, 0.5).
  out = ClosestFeasible({1, 1}, {{1, 1}}, {1.0});
  EXPECT_NEAR(out.x, 0.5, 1e-12);
  EXPECT_NEAR(out.y, 0.5, 1e-12);
  // x <= 0.2 and y <= 0.3: the corner.
  out = ClosestFeasible({1, 1}, {{1, 0}, {0, 1}}, {0.2, 0.3});
  EXPECT_NEAR(out.x, 0.2, 1e-12);
  EXPECT_NEAR(out.y, 0.3, 1e-12);
  // x <= -1 and -x <= -1 (x >= 1): empty, the layer stops.
  out = ClosestFeasible({1, 1}, {{1, 0}, {-1, 0}}, {-1.0, -1.0});
  EXPECT_EQ(out.x, 0.0);
  EXPECT_EQ(out.y, 0.0);
}

TEST(SafetyLayer, PassesTheCommandThroughWhenNoConstraintIsActive) {
  // Two robots 4 m apart driving side by side (parallel, 1 m/s): the barrier's h = 16 - D^2 is
  // positive and neither closes in, so the filtered command is the consensus one, bit for bit;
  // fields see nothing ahead. A third robot beyond sensor range is not a neighbour.
  for (SafetyMode mode : {SafetyMode::kBarrier, SafetyMode::kFields}) {
    SafetyParams p;
    p.mode = mode;
    SafetyLayer layer(p, AgvParams{}, 3);
    const std::vector<SensedBody> bodies = {
        {{0, 0}, 0.0, 1.0, 0.0}, {{0, 4}, 0.0, 1.0, 0.0}, {{30, 0}, M_PI, 1.0, 0.0}};
    std::vector<Point2> u = {{1.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}};
    const std::vector<Point2> before = u;
    for (int k = 0; k < 10; ++k) layer.Filter(k * 0.001, 0.001, bodies, u);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(u[i].x, before[i].x);
      EXPECT_EQ(u[i].y, before[i].y);
      EXPECT_EQ(layer.state(i), SafetyState::kFree);
    }
  }
}

// Robots driven by a proportional law toward goals, through the safety layer, in the wheeled
// model: what the closed loop does, without the network.
struct Drill {
  std::vector<Point2> start, goal;
  std::vector<double> yaw;
};

struct DrillResult {
  double least_gap = 1e9;
  double worst_miss = 0;  // farthest any robot ends from its goal [m]
  std::size_t contacts = 0;
  long deadlocks = 0;
};

DrillResult RunDrill(const Drill& d, SafetyMode mode, double seconds, double dt = 0.001) {
  AgvParams agv;
  SafetyParams sp;
  sp.mode = mode;
  auto made = MakeFleet(FleetKind::kWheeled, agv, d.start, d.yaw);
  EXPECT_TRUE(made.ok());
  Fleet& fleet = **made;
  const int n = fleet.size();
  SafetyLayer layer(sp, agv, n);
  DrillResult out;
  std::vector<SensedBody> sensed(n);
  std::vector<Point2> u(n);
  std::vector<core::Rectangle> rects(n);
  std::vector<double> least(n, 2.0);
  const long steps = std::lround(seconds / dt);
  for (long k = 0; k < steps; ++k) {
    for (int i = 0; i < n; ++i) {
      const Point2 p = fleet.Position(i);
      const BodyMotion m = fleet.Motion(i);
      sensed[i] = {p, fleet.BodyPose(i).yaw, m.forward, m.yaw_rate};
      u[i] = {0.5 * (d.goal[i].x - p.x), 0.5 * (d.goal[i].y - p.y)};
      rects[i] = BodyFootprint(agv, p, sensed[i].yaw);
    }
    LowerLeastGaps(rects, 2.0, least);
    layer.Filter(k * dt, dt, sensed, u);
    for (int i = 0; i < n; ++i) fleet.SetCommand(i, u[i]);
    fleet.Step(dt);
  }
  out.least_gap = *std::min_element(least.begin(), least.end());
  for (int i = 0; i < n; ++i) {
    const Point2 p = fleet.Position(i);
    out.worst_miss = std::max(out.worst_miss, std::hypot(p.x - d.goal[i].x, p.y - d.goal[i].y));
    out.deadlocks += layer.stats(i).deadlocks;
  }
  out.contacts = fleet.Contacts().size();
  return out;
}

TEST(SafetyLayer, TwoRobotsHeadOnStopClearOfEachOther) {
  // Facing each other 6 m apart, each told to go to the other's start.
  const Drill d{{{-3, 0}, {3, 0}}, {{3, 0}, {-3, 0}}, {0.0, M_PI}};
  const DrillResult off = RunDrill(d, SafetyMode::kOff, 6.0);
  EXPECT_GE(off.contacts, 1u);  // without the layer they crash
  for (SafetyMode mode : {SafetyMode::kFields, SafetyMode::kBarrier}) {
    const DrillResult r = RunDrill(d, mode, 6.0);
    EXPECT_EQ(r.contacts, 0u);
    EXPECT_GT(r.least_gap, 0.05);
  }
}

// A symmetric swap: each robot to the opposite side of a 3 m circle, through the centre.
Drill FourWaySwap() {
  Drill d;
  for (int k = 0; k < 4; ++k) {
    const double a = k * M_PI / 2;
    d.start.push_back({3 * std::cos(a), 3 * std::sin(a)});
    d.goal.push_back({-3 * std::cos(a), -3 * std::sin(a)});
    d.yaw.push_back(a + M_PI);
  }
  return d;
}

TEST(SafetyLayer, FourRobotsSwappingDoNotDeadlockUnderTheRightHandRule) {
  const DrillResult r = RunDrill(FourWaySwap(), SafetyMode::kBarrier, 60.0);
  EXPECT_EQ(r.contacts, 0u);
  EXPECT_GT(r.least_gap, 0.0);
  EXPECT_LT(r.worst_miss, 0.05) << "a robot did not reach its goal (deadlocks " << r.deadlocks
                                << ")";
}

TEST(SafetyLayer, FieldsStopAFourWaySwapWithoutContactAndReportTheDeadlock) {
  // Scanner fields only stop or slow: four robots meeting head-on in pairs jam at the centre
  // (docs/model.md §9b). The layer keeps them apart and says so.
  const DrillResult r = RunDrill(FourWaySwap(), SafetyMode::kFields, 60.0);
  EXPECT_EQ(r.contacts, 0u);
  EXPECT_GT(r.least_gap, 0.0);
  EXPECT_GE(r.deadlocks, 1);
  EXPECT_GT(r.worst_miss, 0.05);
}

TEST(ContactEpisodes, AreTheSameAtEveryPhysicsStep) {
  // Two AGVs driven at each other, pushing for 1 s, backing off for 1.5 s, driven again: two
  // episodes at 0.5, 1 and 2 ms, starting at the same times within a step or two.
  std::vector<std::vector<ContactEpisode>> runs;
  for (double dt : {0.0005, 0.001, 0.002}) {
    auto fleet = MakeFleet(FleetKind::kWheeled, AgvParams{}, {{-1.5, 0}, {1.5, 0}}, {0.0, M_PI});
    ASSERT_TRUE(fleet.ok());
    const long steps = std::lround(6.0 / dt);
    for (long k = 0; k < steps; ++k) {
      const double t = k * dt;
      const double s = t < 2.5 ? 1.0 : t < 4.0 ? -1.0 : 1.0;
      (*fleet)->SetCommand(0, {s, 0});
      (*fleet)->SetCommand(1, {-s, 0});
      (*fleet)->Step(dt);
    }
    runs.push_back((*fleet)->Contacts());
  }
  for (const auto& run : runs) {
    ASSERT_EQ(run.size(), 2u);
    for (std::size_t e = 0; e < 2; ++e) {
      EXPECT_NEAR(run[e].start, runs[1][e].start, 0.005);
      EXPECT_NEAR(run[e].closing_speed, runs[1][e].closing_speed, 0.1);
    }
  }
}

}  // namespace
}  // namespace qocsim::agv
