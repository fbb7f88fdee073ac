#pragma once
// The on-board command shaper every AGV model shares (limited, rigid, wheeled, tyre): the
// consensus velocity of the controlled point becomes a speed and turn rate a differential drive
// can follow, shaped in this order:
//   1. the commanded vector clipped in magnitude to v_max, its direction kept;
//   2. below rest_speed the robot comes to rest (the deadband: a settled robot does not keep
//      turning after millimetres);
//   3. the look-ahead map to (v, omega), then v and omega scaled together (the path's curvature
//      kept) so that |v| <= v_max, |omega| <= omega_max, each wheel's surface speed
//      |v| + |omega| track / 2 <= v_max and the lateral acceleration |v omega| <= lateral_accel;
//   4. speed and turn rate each toward their target at their own rate, |dv| <= a_max dt and
//      |domega| <= 2 a_max / width dt (scaled as one, a speed still ramping up held the turn
//      back and it overshot: a weave); each wheel and |v omega| again within their limits;
//   5. the friction circle: the acceleration asked of the tyres, |(dv/dt, v omega)|, within
//      kTractionShare mu g (the turn first, then the speed change): a drive that asks its tyres
//      for more than they hold slides, so a deployed one is configured below it.
#include "agv/fleet.h"

namespace qocsim::agv {

struct DriveState {
  double v = 0.0;      // forward speed [m/s]
  double omega = 0.0;  // turn rate [rad/s]
};

class DriveShaper {
 public:
  DriveShaper(const AgvParams& params, double track);
  // One step of `dt` [s] toward command `u` for a body at `yaw`: updates `state` in place.
  void Step(Point2 u, double yaw, double dt, DriveState& state) const;
  double track() const { return track_; }
  double lateral_accel() const { return lateral_; }

 private:
  AgvParams p_;
  double track_, lateral_, traction_;
  double yaw_arm_;  // [m]: a wheel's force per unit of its mass share, per rad/s^2 of turn
};

// The drive's wheels: their radius, and the distance between them for the body's width [m].
inline constexpr double kWheelRadius = 0.1;
inline constexpr double kGravity = 9.81;       // [m/s^2]
inline constexpr double kTractionShare = 0.9;  // of mu g a command may ask of the tyres
double DriveTrack(const AgvParams& params);
// The turn rate's largest change [rad/s^2]: 2 a_max / width, so the body's corners accelerate
// by at most a_max.
double TurnAcceleration(const AgvParams& params);

}  // namespace qocsim::agv
