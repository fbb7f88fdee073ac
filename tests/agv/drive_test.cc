#include "agv/drive.h"

#include <gtest/gtest.h>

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
