#include "agv/safety.h"

#include <algorithm>
#include <cmath>

namespace qocsim::agv {
namespace {

using core::Point2;

double Dot(Point2 a, Point2 b) { return a.x * b.x + a.y * b.y; }
double Norm(Point2 a) { return std::hypot(a.x, a.y); }

// Below this consensus speed a robot is where the consensus wants it: a hold there is no
// deadlock.
constexpr double kHoldSpeed = 0.02;  // [m/s]
// A command changed by more than this is an intervention.
constexpr double kChanged = 1e-3;  // [m/s]
// Above this yaw rate a body's corners sweep its turning disc.
constexpr double kTurning = 0.05;  // [rad/s]
constexpr double kFeasibleTol = 1e-9;

// The velocity of a body's controlled point: forward speed along the heading plus the turn's
// sweep of the look-ahead arm.
Point2 PointVelocity(const SensedBody& b, double lookahead) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  return {b.forward * c - b.yaw_rate * lookahead * s, b.forward * s + b.yaw_rate * lookahead * c};
}

}  // namespace

SafetyLayer::SafetyLayer(const SafetyParams& safety, const AgvParams& agv, int robots)
    : p_(safety),
      agv_(agv),
      barrier_distance_(
          core::HeadingFreeDistance(agv.length / 2, agv.width / 2, agv.lookahead, safety.margin)),
      sweep_radius_(std::hypot(agv.length, agv.width) / 2),
      robots_(robots) {}

double SafetyLayer::StoppingDistance(double speed) const {
  const double v = std::abs(speed);
  return v * (p_.scan_period + p_.reaction_time) + v * v / (2 * agv_.a_max) + p_.margin;
}

int SafetyLayer::deadlocked() const {
  return static_cast<int>(std::count_if(robots_.begin(), robots_.end(), [](const Robot& r) {
    return r.state == SafetyState::kDeadlocked;
  }));
}

void SafetyLayer::Filter(double t, double dt, const std::vector<SensedBody>& bodies,
                         std::vector<Point2>& u) {
  if (p_.mode == SafetyMode::kOff) return;
  if (t >= next_scan_ - 1e-12) {
    Scan(t, bodies);
    next_scan_ = t + p_.scan_period;
  }
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    Robot& r = robots_[i];
    // The command as the drive would take it: clipped to v_max, its direction kept.
    Point2 nominal = u[i];
    if (const double speed = Norm(nominal); speed > agv_.v_max) {
      nominal = {nominal.x * agv_.v_max / speed, nominal.y * agv_.v_max / speed};
    }
    if (t < r.detour_until) {
      if (p_.mode == SafetyMode::kFields) {
        // Yielding: back away along the heading at the restart speed.
        nominal = {-p_.slow_speed * std::cos(bodies[i].yaw),
                   -p_.slow_speed * std::sin(bodies[i].yaw)};
      } else {  // the right-hand detour: the command turned clockwise
        const double c = std::cos(p_.detour_angle), s = std::sin(p_.detour_angle);
        nominal = {c * nominal.x + s * nominal.y, -s * nominal.x + c * nominal.y};
      }
    }
    if (r.stop_at >= 0 && t >= r.stop_at - 1e-12) r.stopped = true;
    // The direction of travel the consensus asks for: the sign of v = heading . u.
    const double ahead = std::cos(bodies[i].yaw) * nominal.x + std::sin(bodies[i].yaw) * nominal.y;
    if (Norm(nominal) > kHoldSpeed) r.dir = ahead >= 0 ? 1.0 : -1.0;
    // Whether the command turns the body (omega of the look-ahead map): its corners then sweep.
    const double across =
        -std::sin(bodies[i].yaw) * nominal.x + std::cos(bodies[i].yaw) * nominal.y;
    r.turn_wanted = std::abs(across) / agv_.lookahead > kTurning;
    const Point2 out = p_.mode == SafetyMode::kBarrier
                           ? ClosestFeasible(nominal, r.a, r.b)
                           : ApplyFields(static_cast<int>(i), bodies[i], nominal);
    Account(static_cast<int>(i), t, dt, nominal, out);
    u[i] = out;
  }
}

void SafetyLayer::Scan(double t, const std::vector<SensedBody>& bodies) {
  const int n = static_cast<int>(bodies.size());
  std::vector<std::vector<int>> near(n);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const Point2 d{bodies[i].point.x - bodies[j].point.x, bodies[i].point.y - bodies[j].point.y};
      // Controlled points within range + 2 lookahead: the centres may be within range.
      if (Norm(d) <= p_.sensor_range + 2 * agv_.lookahead)
        near[i].push_back(j), near[j].push_back(i);
    }
  }
  if (p_.mode == SafetyMode::kFields) {
    // Every robot's protective field now, in its direction of travel.
    protective_.resize(n), moving_.resize(n);
    for (int i = 0; i < n; ++i) {
      const double v = bodies[i].forward;
      moving_[i] = std::abs(v) > kChanged;
      protective_[i] = Field(bodies[i], v >= 0 ? 1.0 : -1.0, StoppingDistance(v));
    }
  }
  near_ = near;
  for (int i = 0; i < n; ++i) {
    if (p_.mode == SafetyMode::kFields) {
      ScanFields(i, t, bodies, near[i]);
      continue;
    }
    Robot& r = robots_[i];
    r.a.clear(), r.b.clear();
    for (int j : near[i]) {
      const Point2 d{bodies[i].point.x - bodies[j].point.x, bodies[i].point.y - bodies[j].point.y};
      const double h = Dot(d, d) - barrier_distance_ * barrier_distance_;
      r.a.push_back({-2 * d.x, -2 * d.y});
      // Inside the barrier (bodies spawned closer than D): do not close in (h' >= 0). A
      // neighbour that moves away (sensed) makes room at its own rate: robots in a moving crowd
      // are not slowed as if the others stood still. b >= 0 either way, so u = 0 stays
      // feasible.
      const Point2 vj = PointVelocity(bodies[j], agv_.lookahead);
      const double receding = std::max(0.0, -2 * Dot(d, vj));
      r.b.push_back(p_.barrier_gain * std::max(h, 0.0) / 2 + receding);
    }
  }
}

core::Rectangle SafetyLayer::Field(const SensedBody& body, double dir, double length) const {
  const core::Rectangle self = BodyFootprint(agv_, body.point, body.yaw);
  const double c = std::cos(body.yaw), s = std::sin(body.yaw);
  const double reach = self.half_length + length / 2;  // field centre ahead of the body centre
  return {{self.centre.x + dir * reach * c, self.centre.y + dir * reach * s},
          body.yaw,
          length / 2,
          self.half_width + p_.margin};
}

bool SafetyLayer::FieldOccupied(const SensedBody& body, double dir, double length, bool turning,
                                const std::vector<SensedBody>& bodies,
                                const std::vector<int>& near) const {
  const core::Rectangle self = BodyFootprint(agv_, body.point, body.yaw);
  const core::Rectangle field = Field(body, dir, length);
  for (int j : near) {
    const core::Rectangle other = BodyFootprint(agv_, bodies[j].point, bodies[j].yaw);
    if (core::Overlap(field, other)) return true;
    // A moving neighbour may take the space of its own protective field before it stops.
    if (moving_[j] && core::Overlap(field, protective_[j])) return true;
    if (turning) {  // the disc the body sweeps, against the other's body or, turning, its disc
      if (core::Gap(other, self.centre) < sweep_radius_ + p_.margin) return true;
      if (std::abs(bodies[j].yaw_rate) > kTurning &&
          std::hypot(other.centre.x - self.centre.x, other.centre.y - self.centre.y) <
              2 * sweep_radius_ + p_.margin) {
        return true;
      }
    }
  }
  return false;
}

void SafetyLayer::ScanFields(int i, double t, const std::vector<SensedBody>& bodies,
                             const std::vector<int>& near) {
  Robot& r = robots_[i];
  const SensedBody& b = bodies[i];
  const double speed = std::abs(b.forward);
  const double dir = speed > kChanged ? (b.forward > 0 ? 1.0 : -1.0) : r.dir;
  const bool turning = std::abs(b.yaw_rate) > kTurning || r.turn_wanted;
  if (!r.stopped) {
    if (r.stop_at < 0 && FieldOccupied(b, dir, StoppingDistance(speed), turning, bodies, near)) {
      r.stop_at = t + p_.reaction_time;
    }
    r.slowed =
        FieldOccupied(b, dir, StoppingDistance(speed) + p_.warning_extra, false, bodies, near);
    return;
  }
  // Stopped: turning in place is allowed while the swept disc is clear; the restart waits for
  // the field at the restart speed to be clear for the dwell time.
  r.may_turn = !FieldOccupied(b, dir, 0.0, true, bodies, near);
  if (FieldOccupied(b, r.dir, StoppingDistance(p_.slow_speed), r.turn_wanted, bodies, near)) {
    r.clear_since = -1;
    return;
  }
  if (r.clear_since < 0) r.clear_since = t;
  if (t - r.clear_since >= p_.dwell - 1e-12) {
    r.stopped = false, r.stop_at = -1, r.clear_since = -1;
  }
}

Point2 SafetyLayer::ApplyFields(int i, const SensedBody& body, Point2 u) const {
  const Robot& r = robots_[i];
  if (r.stopped) {
    if (!r.may_turn) return {0, 0};
    // Only the turn: the part of u across the heading (omega = that / lookahead, v = 0).
    const Point2 across{-std::sin(body.yaw), std::cos(body.yaw)};
    const double k = Dot(u, across);
    return {k * across.x, k * across.y};
  }
  const double speed = Norm(u);
  if (r.slowed && speed > p_.slow_speed)
    return {u.x * p_.slow_speed / speed, u.y * p_.slow_speed / speed};
  return u;
}

bool SafetyLayer::Yields(int i) const {
  for (int j : near_[i]) {
    if (j < i && robots_[j].state >= SafetyState::kStopped) return true;
  }
  return false;
}

void SafetyLayer::Account(int i, double t, double dt, Point2 nominal, Point2 out) {
  Robot& r = robots_[i];
  const double wanted = Norm(nominal);
  const bool changed = std::hypot(out.x - nominal.x, out.y - nominal.y) > kChanged;
  const bool held = wanted > kHoldSpeed && (r.stopped || Norm(out) < 0.25 * wanted);
  const SafetyState before = r.state;
  r.state = held ? SafetyState::kStopped : changed ? SafetyState::kSlowed : SafetyState::kFree;
  if (held) {
    if (r.held_since < 0) r.held_since = t;
    if (t - r.held_since >= p_.deadlock_time - 1e-12) {
      if (!r.counted) ++r.stats.deadlocks, r.counted = true;
      r.held_since = t;  // a deadlock that persists is resolved again after deadlock_time
      if (p_.mode == SafetyMode::kBarrier || Yields(i)) r.detour_until = t + p_.detour_time;
    }
    if (r.counted) r.state = SafetyState::kDeadlocked, r.stats.deadlocked_s += dt;
    r.stats.stopped_s += dt;
  } else {
    r.held_since = -1, r.counted = false;
  }
  if (r.state == SafetyState::kSlowed) r.stats.slowed_s += dt;
  if (before == SafetyState::kFree && r.state != SafetyState::kFree) ++r.stats.interventions;
}

void LowerLeastGaps(const std::vector<core::Rectangle>& rects, double cap,
                    std::vector<double>& least) {
  const std::size_t n = rects.size();
  // Sweep along x: pairs whose centres are farther apart in x than cap + both circumradii
  // cannot be within cap.
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = k;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return rects[a].centre.x < rects[b].centre.x; });
  double radius = 0;
  for (const core::Rectangle& r : rects)
    radius = std::max(radius, std::hypot(r.half_length, r.half_width));
  for (std::size_t a = 0; a < n; ++a) {
    const core::Rectangle& ra = rects[order[a]];
    for (std::size_t b = a + 1; b < n; ++b) {
      const core::Rectangle& rb = rects[order[b]];
      if (rb.centre.x - ra.centre.x > cap + 2 * radius) break;
      if (std::hypot(rb.centre.x - ra.centre.x, rb.centre.y - ra.centre.y) > cap + 2 * radius)
        continue;
      const double g = core::Gap(ra, rb);
      least[order[a]] = std::min(least[order[a]], g);
      least[order[b]] = std::min(least[order[b]], g);
    }
  }
}

Point2 ClosestFeasible(Point2 u, const std::vector<Point2>& a, const std::vector<double>& b) {
  const std::size_t m = a.size();
  auto feasible = [&](Point2 x) {
    for (std::size_t k = 0; k < m; ++k) {
      if (Dot(a[k], x) > b[k] + kFeasibleTol * (1 + std::abs(b[k]))) return false;
    }
    return true;
  };
  if (feasible(u)) return u;
  Point2 best{0, 0};
  double best_d = INFINITY;
  auto consider = [&](Point2 x) {
    const double d = std::hypot(x.x - u.x, x.y - u.y);
    if (d < best_d && feasible(x)) best = x, best_d = d;
  };
  for (std::size_t k = 0; k < m; ++k) {
    const double aa = Dot(a[k], a[k]);
    if (aa <= 0) continue;
    const double excess = (Dot(a[k], u) - b[k]) / aa;
    consider({u.x - excess * a[k].x, u.y - excess * a[k].y});
  }
  for (std::size_t k = 0; k < m; ++k) {
    for (std::size_t l = k + 1; l < m; ++l) {
      const double det = a[k].x * a[l].y - a[k].y * a[l].x;
      if (std::abs(det) < 1e-12 * (Dot(a[k], a[k]) + Dot(a[l], a[l]))) continue;
      consider({(b[k] * a[l].y - a[k].y * b[l]) / det, (a[k].x * b[l] - b[k] * a[l].x) / det});
    }
  }
  return best;
}

}  // namespace qocsim::agv
