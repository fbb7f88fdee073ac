#include "agv/drive.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace qocsim::agv {
namespace {

// The command shaper against hand-computed steps (MiR100-like defaults: v_max 1.5, a_max 1,
// omega_max 2, width 0.58, lookahead 0.3; track 0.58 - 0.2 - 0.02 = 0.36 m).
TEST(DriveShaper, ClipsTheCommandVectorBeforeTheMapAndRampsWithinAMax) {
  const AgvParams p;
  const DriveShaper shaper(p, DriveTrack(p));
  EXPECT_DOUBLE_EQ(shaper.track(), 0.36);
  DriveState s;
  shaper.Step({30.0, 0.0}, 0.0, 0.001, s);  // along the heading, 20x v_max
  EXPECT_DOUBLE_EQ(s.v, 0.001);             // a_max dt
  EXPECT_DOUBLE_EQ(s.omega, 0.0);
  for (int k = 0; k < 2000; ++k) shaper.Step({30.0, 0.0}, 0.0, 0.001, s);
  EXPECT_DOUBLE_EQ(s.v, 1.5);  // v_max, reached after 1.5 s
}

TEST(DriveShaper, KeepsTheDirectionOfAnOversizedDiagonalCommand) {
  // u = (30, 30) at heading 0: clipped to |u| = 1.5 along 45 deg, v = 1.5 cos 45 = 1.0607,
  // omega = 1.5 sin 45 / 0.3 = 3.536; the turn rate limit 2 scales both: (0.6, 2);
  // then |v| + |omega| track/2 = 0.96 <= 1.5 and |v omega| = 1.2 > 1 scales both by
  // sqrt(1 / 1.2): the target keeps omega / v = 3.333 (the curvature of the clipped command).
  const AgvParams p;
  const DriveShaper shaper(p, DriveTrack(p));
  DriveState s;
  for (int k = 0; k < 5000; ++k) shaper.Step({30.0, 30.0}, 0.0, 0.001, s);  // heading held at 0
  EXPECT_NEAR(s.omega / s.v, 1.5 * std::sin(M_PI / 4) / 0.3 / (1.5 * std::cos(M_PI / 4)), 1e-9);
  EXPECT_NEAR(s.v * s.omega, 1.0, 1e-9);  // lateral_accel = a_max
}

TEST(DriveShaper, ASpeedAndTurnGrowingFromRestShareOneScale) {
  // The target of KeepsTheDirectionOfAnOversizedDiagonalCommand, (0.6, 2) sqrt(1 / 1.2) =
  // (0.5477, 1.8257), from rest: the speed's step a_max dt = 0.001 binds (0.001 / 0.5477 <
  // alpha dt / 1.8257 with alpha = 2 / 0.58), and the turn takes the same share, so the
  // controlled point starts along the command (omega / v = 3.333).
  const AgvParams p;
  const DriveShaper shaper(p, DriveTrack(p));
  DriveState s;
  shaper.Step({30.0, 30.0}, 0.0, 0.001, s);
  EXPECT_DOUBLE_EQ(s.v, 0.001);
  EXPECT_NEAR(s.omega / s.v, 1.0 / 0.3, 1e-12);
}

TEST(DriveShaper, AShrinkingTurnIsNotHeldBackByAGrowingSpeed) {
  // At (0.2 m/s, 2 rad/s), commanded straight ahead: the target is (1.5, 0). The speed grows by
  // a_max dt = 0.001 and the turn shrinks by its own alpha dt = 2 / 0.58 * 0.001 (scaled as one
  // with the speed, it would shrink by 0.001 * 2 / 1.3 only, and overshoot the heading).
  const AgvParams p;
  const DriveShaper shaper(p, DriveTrack(p));
  DriveState s{0.2, 2.0};
  shaper.Step({30.0, 0.0}, 0.0, 0.001, s);
  EXPECT_NEAR(s.v, 0.201, 1e-15);
  EXPECT_NEAR(s.omega, 2.0 - 2.0 / 0.58 * 0.001, 1e-15);
}

TEST(DriveShaper, ATurnTowardAFixedCommandDoesNotOvershoot) {
  // A unicycle at rest facing 100 deg away from a fixed command at full speed: the heading
  // reaches the command's direction and does not swing past it (the old shaper, which scaled
  // the speed's and the turn's steps as one, swung 13.9 deg past it in this manoeuvre).
  const AgvParams p;
  const DriveShaper shaper(p, DriveTrack(p));
  DriveState s;
  double yaw = 100.0 * M_PI / 180.0, least = yaw;
  for (int k = 0; k < 8000; ++k) {
    shaper.Step({30.0, 0.0}, yaw, 0.001, s);
    yaw += s.omega * 0.001;
    least = std::min(least, yaw);
  }
  EXPECT_NEAR(yaw, 0.0, 1e-3);
  EXPECT_GT(least, -0.5 * M_PI / 180.0);
}

TEST(DriveShaper, WheelsStayWithinVMaxAndTheFrictionCircleHolds) {
  AgvParams p;
  p.friction = 0.05;  // mu g = 0.49 m/s^2: 0.9 of it is 0.441 m/s^2, below a_max
  const DriveShaper shaper(p, DriveTrack(p));
  DriveState s;
  shaper.Step({3.0, 0.0}, 0.0, 0.001, s);
  EXPECT_NEAR(s.v, 0.9 * 0.05 * kGravity * 0.001, 1e-15);
  EXPECT_NEAR(shaper.lateral_accel(), 0.9 * 0.05 * kGravity, 1e-15);  // min(a_max, 0.9 mu g)
  const AgvParams grip;
  const DriveShaper fast(grip, DriveTrack(grip));
  DriveState t{1.5, 0.0};
  for (int k = 0; k < 3000; ++k) {
    fast.Step({0.0, 1.5}, 0.0, 0.001, t);  // a hard left at full speed
    EXPECT_LE(std::abs(t.v) + std::abs(t.omega) * fast.track() / 2, 1.5 + 1e-12);
    EXPECT_LE(std::abs(t.v * t.omega), 1.0 + 1e-12);
  }
}

TEST(DriveShaper, ATurnFromRestStaysWithinEachWheelsFrictionCircle) {
  // mu 0.15: a wheel may take 0.9 mu g = 1.3244 m/s^2 per unit of its mass share. A turn in
  // place at alpha = 2 / 0.58 rad/s^2 would ask each wheel for alpha (l^2 + b^2) / (6 track) =
  // 3.448 * 1.1285 / 2.16 = 1.80 m/s^2 (the body's yaw inertia), so the turn rate grows by
  // 1.3244 / 0.52245 = 2.535 rad/s^2 only.
  AgvParams p;
  p.friction = 0.15;
  const DriveShaper shaper(p, DriveTrack(p));
  DriveState s;
  shaper.Step({0.0, 1.5}, 0.0, 0.001, s);  // 90 deg to the left, from rest
  EXPECT_EQ(s.v, 0.0);
  const double arm = (0.89 * 0.89 + 0.58 * 0.58) / (6 * 0.36);
  EXPECT_NEAR(s.omega, 0.9 * 0.15 * kGravity * 0.001 / arm, 1e-15);
}

TEST(DriveShaper, ComesToRestBelowTheRestSpeed) {
  const AgvParams p;  // rest_speed 1 mm/s
  const DriveShaper shaper(p, DriveTrack(p));
  DriveState s{0.002, 0.01};
  for (int k = 0; k < 100; ++k) shaper.Step({0.0, 0.0009}, 0.0, 0.001, s);
  EXPECT_EQ(s.v, 0.0);
  EXPECT_EQ(s.omega, 0.0);
  shaper.Step({0.0, 0.0011}, 0.0, 0.001, s);  // above it: turns toward the command
  EXPECT_GT(s.omega, 0.0);
}

}  // namespace
}  // namespace qocsim::agv
