#include "agv/drive.h"

#include <algorithm>
#include <cmath>

namespace qocsim::agv {

namespace {
constexpr double kWheelClearance = 0.02;  // [m] between a wheel and the body's side
}  // namespace

double DriveTrack(const AgvParams& p) {
  return std::max(0.1, p.width - 2 * kWheelRadius - kWheelClearance);
}

DriveShaper::DriveShaper(const AgvParams& params, double track)
    : p_(params),
      track_(track),
      lateral_(params.lateral_accel > 0 ? params.lateral_accel : params.a_max),
      traction_(kTractionShare * params.friction * kGravity) {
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
  const double dv = v - s.v, dw = w - s.omega;
  // The change toward the target scaled as one (its direction in (v, omega) kept) so that the
  // speed changes by at most a_max dt and the turn rate by 2 a_max / width dt (the body's
  // corners then accelerate by at most a_max).
  const double alpha = 2.0 * p_.a_max / p_.width;
  double r = 1.0;
  if (std::abs(dv) > p_.a_max * dt) r = std::min(r, p_.a_max * dt / std::abs(dv));
  if (std::abs(dw) > alpha * dt) r = std::min(r, alpha * dt / std::abs(dw));
  const double v0 = s.v;
  s.v += r * dv;
  s.omega += r * dw;
  if (std::abs(s.v * s.omega) > lateral_) {
    s.omega = std::copysign(lateral_ / std::abs(s.v), s.omega);
  }
  // The friction circle: the planar acceleration asked of the tyres, speed change and turning
  // together, within kTractionShare of mu g; turning keeps the path, so it is served first.
  const double a_lat = std::abs(s.v * s.omega);
  const double room = std::sqrt(std::max(0.0, traction_ * traction_ - a_lat * a_lat));
  if (std::abs(s.v - v0) > room * dt) s.v = v0 + std::copysign(room * dt, s.v - v0);
}

}  // namespace qocsim::agv
