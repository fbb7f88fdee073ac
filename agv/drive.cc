#include "agv/drive.h"

#include <algorithm>
#include <cmath>

namespace qocsim::agv {

namespace {
constexpr double kWheelClearance = 0.02;  // [m] between a wheel and the body's side
}  // namespace

double TurnAcceleration(const AgvParams& p) { return 2.0 * p.a_max / p.width; }

double DriveTrack(const AgvParams& p) {
  return std::max(0.1, p.width - 2 * kWheelRadius - kWheelClearance);
}

DriveShaper::DriveShaper(const AgvParams& params, double track)
    : p_(params),
      track_(track),
      lateral_(params.lateral_accel > 0 ? params.lateral_accel : params.a_max),
      traction_(kTractionShare * params.friction * kGravity),
      // A box of length l and width b: I = m (l^2 + b^2) / 12, over (m / 2) track.
      yaw_arm_((params.length * params.length + params.width * params.width) / (6.0 * track)) {
  lateral_ = std::min(lateral_, traction_);
}

void DriveShaper::Step(Point2 u, double yaw, double dt, DriveState& s) const {
  const double half = track_ / 2;
  double v = 0, w = 0;
  const double speed = std::hypot(u.x, u.y);
  if (speed >= p_.rest_speed) {
    if (speed > p_.v_max) u.x *= p_.v_max / speed, u.y *= p_.v_max / speed;
    LookaheadToUnicycle(u, yaw, p_.lookahead, v, w);
    double scale = 1.0;
    const double av = std::abs(v), aw = std::abs(w);
    if (av > p_.v_max) scale = std::min(scale, p_.v_max / av);
    if (aw > p_.omega_max) scale = std::min(scale, p_.omega_max / aw);
    if (av + aw * half > p_.v_max) scale = std::min(scale, p_.v_max / (av + aw * half));
    if (av * aw > lateral_) scale = std::min(scale, std::sqrt(lateral_ / (av * aw)));
    v *= scale, w *= scale;
  }
  // Speed and turn rate toward their target within their largest rates, a_max and alpha =
  // 2 a_max / width (the body's corners then accelerate by at most a_max). Those that grow in
  // magnitude share one scale, so a start keeps the controlled point's direction; one that
  // shrinks takes its own full rate: held back by a speed still ramping up, a turn overshot its
  // heading and the fleet weaved.
  const double alpha = TurnAcceleration(p_);
  const double v0 = s.v, w0 = s.omega;
  const double dv = v - s.v, dw = w - s.omega;
  const bool v_grows = std::abs(v) > std::abs(s.v), w_grows = std::abs(w) > std::abs(s.omega);
  double r = 1.0;
  if (v_grows && std::abs(dv) > p_.a_max * dt) r = std::min(r, p_.a_max * dt / std::abs(dv));
  if (w_grows && std::abs(dw) > alpha * dt) r = std::min(r, alpha * dt / std::abs(dw));
  s.v += v_grows ? r * dv : std::clamp(dv, -p_.a_max * dt, p_.a_max * dt);
  s.omega += w_grows ? r * dw : std::clamp(dw, -alpha * dt, alpha * dt);
  // The friction circle of each wheel: its force per unit of its share of the mass is the
  // speed change plus the turn rate's change times yaw_arm_ (the body's yaw inertia over half
  // the mass and the track) along it, and v omega across it, all within kTractionShare of
  // mu g. Turning keeps the path, so it is served first, then the change of turn rate, then the
  // speed change.
  const double a_lat = std::abs(s.v * s.omega);
  double room = std::sqrt(std::max(0.0, traction_ * traction_ - a_lat * a_lat)) * dt;
  const double turn_room = room / yaw_arm_;
  if (std::abs(s.omega - w0) > turn_room) s.omega = w0 + std::copysign(turn_room, s.omega - w0);
  room -= std::abs(s.omega - w0) * yaw_arm_;
  if (std::abs(s.v - v0) > room) s.v = v0 + std::copysign(std::max(0.0, room), s.v - v0);
  // Each wheel within v_max: the target is, and the turn rate changes by at most
  // alpha dt track / 2 < a_max dt a step, so this never asks v for more than a_max.
  const double wheel_room = std::max(0.0, p_.v_max - std::abs(s.omega) * half);
  s.v = std::clamp(s.v, -wheel_room, wheel_room);
  if (std::abs(s.v * s.omega) > lateral_) {
    s.omega = std::copysign(lateral_ / std::abs(s.v), s.omega);
  }
}

}  // namespace qocsim::agv
