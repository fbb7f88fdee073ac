#include "agv/fleet.h"

#include <gtest/gtest.h>

#include <cmath>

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
                                           FleetKind::kWheeled));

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
      EXPECT_GE(fleet->collisions(), 1);
      EXPECT_LT(fleet->BodyPose(0).x, fleet->BodyPose(1).x);  // they did not pass through
    } else {
      EXPECT_EQ(fleet->collisions(), 0);
      EXPECT_GT(fleet->BodyPose(0).x, fleet->BodyPose(1).x);  // ghosts pass each other
    }
  }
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

}  // namespace
}  // namespace qocsim::agv
