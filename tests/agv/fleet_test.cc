#include "agv/fleet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "physics/world.h"

namespace qocsim::agv {
namespace {

std::unique_ptr<Fleet> Make(FleetKind kind, std::vector<core::Point2> pts, std::vector<double> yaw,
                            AgvParams p = {}) {
  auto f = MakeFleet(kind, p, pts, yaw);
  EXPECT_TRUE(f.ok());
  return std::move(*f);
}

TEST(Lookahead, MapsPlanarVelocityExactly) {
  double v, w;
  LookaheadToUnicycle({1.0, 0.0}, 0.0, 0.3, v, w);
  EXPECT_DOUBLE_EQ(v, 1.0);
  EXPECT_DOUBLE_EQ(w, 0.0);
  LookaheadToUnicycle({0.0, 0.6}, 0.0, 0.3, v, w);  // sideways: turn in place at 2 rad/s
  EXPECT_DOUBLE_EQ(v, 0.0);
  EXPECT_DOUBLE_EQ(w, 2.0);
}

class StepResponse : public ::testing::TestWithParam<FleetKind> {};

// Commanded 3 m/s straight ahead: the AGV accelerates at a_max = 1 m/s^2 to v_max = 1.5 m/s
// and holds it, without drifting sideways.
TEST_P(StepResponse, ReachesTheSpeedLimitWithinItsAcceleration) {
  auto fleet = Make(GetParam(), {{0.3, 0.0}}, {0.0});
  const double dt = 0.001;
  double x_prev = fleet->Position(0).x;
  double v_at_1s = 0, v_end = 0;
  for (int k = 1; k <= 3000; ++k) {
    fleet->SetCommand(0, {3.0, 0.0});
    fleet->Step(dt);
    const double x = fleet->Position(0).x;
    const double v = (x - x_prev) / dt;
    x_prev = x;
    if (k == 1000) v_at_1s = v;
    v_end = v;
  }
  EXPECT_NEAR(v_at_1s, 1.0, 0.02);  // a_max * 1 s
  EXPECT_NEAR(v_end, 1.5, 0.01);    // v_max
  EXPECT_NEAR(fleet->Position(0).y, 0.0, 1e-3);
  EXPECT_NEAR(fleet->BodyPose(0).yaw, 0.0, 1e-3);
  // Distance: 0.5 m accelerating over 1.5 s (0.5 * 1 * 1.5^2 = 1.125 m), then 1.5 s at 1.5 m/s.
  EXPECT_NEAR(fleet->Position(0).x - 0.3, 1.125 + 2.25, 0.05);
}

TEST_P(StepResponse, TurnsTowardALateralCommand) {
  auto fleet = Make(GetParam(), {{0.3, 0.0}}, {0.0});
  for (int k = 0; k < 3000; ++k) {
    fleet->SetCommand(0, {0.0, 0.5});
    fleet->Step(0.001);
  }
  // The look-ahead point moves along +y; the body ends up facing it.
  EXPECT_GT(fleet->Position(0).y, 0.8);
  EXPECT_NEAR(std::abs(fleet->Position(0).x - 0.3), 0.0, 0.35);
}

INSTANTIATE_TEST_SUITE_P(Models, StepResponse,
                         ::testing::Values(FleetKind::kLimited, FleetKind::kRigid,
                                           FleetKind::kWheeled, FleetKind::kTyre));

TEST(RigidFleet, CountsCollisionsOnlyWhenContactsAreOn) {
  for (bool contacts : {true, false}) {
    AgvParams p;
    p.collisions = contacts;
    // Two AGVs 3 m apart, facing each other, driven at each other.
    auto fleet = Make(FleetKind::kRigid, {{-1.2, 0.0}, {1.2, 0.0}}, {0.0, M_PI}, p);
    for (int k = 0; k < 4000; ++k) {
      fleet->SetCommand(0, {1.0, 0.0});
      fleet->SetCommand(1, {-1.0, 0.0});
      fleet->Step(0.001);
    }
    if (contacts) {
      // One crash: they touch and push against each other to the end, one episode.
      ASSERT_EQ(fleet->Contacts().size(), 1u);
      EXPECT_NEAR(fleet->Contacts()[0].end, 4.0, 1e-9);
      EXPECT_GT(fleet->Contacts()[0].closing_speed, 0.5);
      EXPECT_LT(fleet->BodyPose(0).x, fleet->BodyPose(1).x);  // they did not pass through
    } else {
      EXPECT_TRUE(fleet->Contacts().empty());
      EXPECT_GT(fleet->BodyPose(0).x, fleet->BodyPose(1).x);  // ghosts pass each other
    }
  }
}

// The tyre model (one body, wheel-ground forces from slip) against the hinged-wheel model on
// the same manoeuvres: straight-line acceleration on a grippy and on a slippery floor (where
// friction, not a_max, limits it), turning toward a lateral command and at the yaw-rate limit,
// and a head-on collision. Tolerances: 5% of the value (+ 0.02 absolute).
struct Trace {
  std::vector<double> forward, yaw, yaw_rate;
};

Trace Drive(FleetKind kind, AgvParams p, core::Point2 command, int steps) {
  auto fleet = Make(kind, {{0.3, 0.0}}, {0.0}, p);
  Trace t;
  for (int k = 1; k <= steps; ++k) {
    fleet->SetCommand(0, command);
    fleet->Step(0.001);
    if (k % 250 == 0) {
      const BodyMotion m = fleet->Motion(0);
      t.forward.push_back(m.forward);
      t.yaw.push_back(fleet->BodyPose(0).yaw);
      t.yaw_rate.push_back(m.yaw_rate);
    }
  }
  return t;
}

void ExpectClose(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_NEAR(a[k], b[k], 0.05 * std::abs(b[k]) + 0.02)
        << what << " at " << 0.25 * (k + 1) << " s";
  }
}

TEST(TyreFleet, MatchesTheHingedWheelsOnTheSameManoeuvres) {
  for (const double friction : {0.8, 0.05}) {  // 0.05 g = 0.49 m/s^2 < a_max: friction-limited
    AgvParams p;
    p.friction = friction;
    const Trace hinge = Drive(FleetKind::kWheeled, p, {3.0, 0.0}, 2000);
    const Trace tyre = Drive(FleetKind::kTyre, p, {3.0, 0.0}, 2000);
    ExpectClose(tyre.forward, hinge.forward, friction > 0.5 ? "speed, grip" : "speed, slip");
    if (friction < 0.5) {
      EXPECT_LT(tyre.forward[3], 0.6);  // 1 s at about mu g
    }
  }
  for (const core::Point2 lateral : {core::Point2{0.0, 0.5}, core::Point2{0.0, 1.2}}) {
    const Trace hinge = Drive(FleetKind::kWheeled, {}, lateral, 2000);
    const Trace tyre = Drive(FleetKind::kTyre, {}, lateral, 2000);
    ExpectClose(tyre.yaw, hinge.yaw, "yaw");
    ExpectClose(tyre.forward, hinge.forward, "speed while turning");
    for (double w : tyre.yaw_rate) EXPECT_LE(std::abs(w), 2.0 * 1.02);  // omega_max
  }
  // At 1.2 m/s sideways the look-ahead map asks for 4 rad/s: both turn toward the 2 rad/s limit,
  // alike, and the shaper's lateral limit |v omega| <= a_max caps the turn as the speed builds
  // (at 0.58 s, when the turn rate could reach 2, the heading is 33 deg in, v's target 0.65 m/s
  // and the turn's 1.75 rad/s).
  double hinge_peak = 0, tyre_peak = 0;
  for (double w : Drive(FleetKind::kWheeled, {}, {0.0, 1.2}, 1000).yaw_rate)
    hinge_peak = std::max(hinge_peak, std::abs(w));
  for (double w : Drive(FleetKind::kTyre, {}, {0.0, 1.2}, 1000).yaw_rate)
    tyre_peak = std::max(tyre_peak, std::abs(w));
  EXPECT_GT(hinge_peak, 1.6);
  EXPECT_LE(hinge_peak, 2.0 * 1.02);
  EXPECT_NEAR(tyre_peak, hinge_peak, 0.05 * hinge_peak);
  // Head on: both stop against each other, nose to nose, without passing through.
  double gap[2];
  for (int m = 0; m < 2; ++m) {
    auto fleet = Make(m == 0 ? FleetKind::kWheeled : FleetKind::kTyre, {{-1.2, 0.0}, {1.2, 0.0}},
                      {0.0, M_PI});
    for (int k = 0; k < 4000; ++k) {
      fleet->SetCommand(0, {1.0, 0.0});
      fleet->SetCommand(1, {-1.0, 0.0});
      fleet->Step(0.001);
    }
    EXPECT_EQ(fleet->Contacts().size(), 1u);
    gap[m] = fleet->BodyPose(1).x - fleet->BodyPose(0).x;
    EXPECT_GT(gap[m], AgvParams{}.length - 0.02);
  }
  EXPECT_NEAR(gap[1], gap[0], 0.05);
}

// How far a model's heading trails the shaped profile, as a time: a turn in place from rest
// (0.02 m/s sideways: 0.067 rad/s), read once the turn rate is steady. The kinematic model
// integrates the profile exactly, so it is the reference.
double YawLagSeconds(FleetKind kind, int solver_iterations) {
  AgvParams p;
  p.solver_iterations = solver_iterations;
  auto exact = Make(FleetKind::kLimited, {{0.3, 0.0}}, {0.0}, p);
  auto model = Make(kind, {{0.3, 0.0}}, {0.0}, p);
  for (int k = 0; k < 80; ++k) {
    for (Fleet* f : {exact.get(), model.get()}) {
      f->SetCommand(0, {0.0, 0.02});
      f->Step(0.001);
    }
  }
  return (exact->BodyPose(0).yaw - model->BodyPose(0).yaw) / exact->Motion(0).yaw_rate;
}

// The hinged chain (chassis - hinge - wheel - floor) converges slowly in Bullet's iterative
// solver: its heading lags by 10 ms at the default 10 iterations, 0.8 ms at 100 (one period's
// settling on formation_keeping) and 0.06 ms at 400. The tyre model has no lag, so the hinged
// model converges to it; the tyre matrix (tests/physics_validation) takes 400 as its reference
// where fast corrections matter.
TEST(WheeledFleet, ConvergesToTheTyreModelsResponseAsTheSolverConverges) {
  EXPECT_LT(std::abs(YawLagSeconds(FleetKind::kTyre, 10)), 2e-5);
  const double lag10 = YawLagSeconds(FleetKind::kWheeled, 10);
  const double lag100 = YawLagSeconds(FleetKind::kWheeled, 100);
  const double lag400 = YawLagSeconds(FleetKind::kWheeled, 400);
  EXPECT_GT(lag10, 5e-3);
  EXPECT_GT(lag100, 4e-4);
  EXPECT_LT(lag100, 1.5e-3);
  EXPECT_LT(lag400, 1.5e-4);
}

TEST(RigidFleet, TwoFreshWorldsGiveIdenticalBits) {
  auto run = [] {
    auto fleet = Make(FleetKind::kRigid, {{0, 0}, {2, 1}, {-1, 3}}, {0.1, 2.0, -1.0});
    for (int k = 0; k < 500; ++k) {
      for (int i = 0; i < 3; ++i)
        fleet->SetCommand(i, {std::sin(0.01 * k + i), std::cos(0.02 * k)});
      fleet->Step(0.001);
    }
    return fleet->Position(1);
  };
  const auto a = run(), b = run();
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
}

// One solver group solves the equations Bullet's per-island solve does: hinged AGVs apart (one
// island each) follow the same trajectories to the bit, turning at different wheel speeds.
TEST(World, OneSolverGroupMatchesThePerIslandSolveBitForBit) {
  auto run = [](physics::World::Islands islands) {
    physics::World world(true, islands);
    std::vector<int> chassis;
    for (int i = 0; i < 5; ++i) {
      physics::WheeledSpec w;
      w.chassis.x = 3.0 * i, w.chassis.y = 0.5 * i, w.chassis.yaw = 0.7 * i;
      w.track = 0.36;
      chassis.push_back(world.AddWheeled(w));
    }
    for (int k = 0; k < 500; ++k) {
      for (int i = 0; i < 5; ++i) world.SetWheelSpeeds(chassis[i], 2.0 + i, 4.0 - 0.5 * i);
      world.Step(0.001);
    }
    std::vector<physics::PlanarState> states;
    for (int c : chassis) states.push_back(world.State(c));
    return states;
  };
  const auto one = run(physics::World::Islands::kOneGroup);
  const auto per_island = run(physics::World::Islands::kPerIsland);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(one[i].x, per_island[i].x) << i;
    EXPECT_EQ(one[i].y, per_island[i].y) << i;
    EXPECT_EQ(one[i].yaw, per_island[i].yaw) << i;
    EXPECT_GT(std::hypot(one[i].x - 3.0 * i, one[i].y - 0.5 * i), 0.05) << i;  // it drove
  }
}

}  // namespace
}  // namespace qocsim::agv
