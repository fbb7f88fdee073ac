#include "agv/fleet.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "physics/world.h"

namespace qocsim::agv {
namespace {

double Clamp(double v, double limit) { return std::clamp(v, -limit, limit); }
double Toward(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

// Kinematic unicycles with speed, yaw-rate and acceleration limits.
class LimitedFleet final : public Fleet {
 public:
  LimitedFleet(const AgvParams& p, const std::vector<Point2>& points,
               const std::vector<double>& yaw)
      : p_(p), pose_(points.size()), v_(points.size()), w_(points.size()), cmd_(points.size()) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      pose_[i].x = points[i].x - p.lookahead * std::cos(yaw[i]);
      pose_[i].y = points[i].y - p.lookahead * std::sin(yaw[i]);
      pose_[i].yaw = yaw[i];
    }
  }
  void SetCommand(int i, Point2 u) override { cmd_[i] = u; }
  void Step(double dt) override {
    // Wheel acceleration a_max bounds the yaw acceleration by 2 a_max / width.
    const double alpha_max = 2.0 * p_.a_max / p_.width;
    for (std::size_t i = 0; i < pose_.size(); ++i) {
      double v_ref, w_ref;
      LookaheadToUnicycle(cmd_[i], pose_[i].yaw, p_.lookahead, v_ref, w_ref);
      v_[i] = Toward(v_[i], Clamp(v_ref, p_.v_max), p_.a_max * dt);
      w_[i] = Toward(w_[i], Clamp(w_ref, p_.omega_max), alpha_max * dt);
      // Exact unicycle motion over dt for constant (v, w).
      Pose& q = pose_[i];
      if (std::abs(w_[i]) < 1e-12) {
        q.x += v_[i] * dt * std::cos(q.yaw);
        q.y += v_[i] * dt * std::sin(q.yaw);
      } else {
        const double yaw1 = q.yaw + w_[i] * dt;
        q.x += v_[i] / w_[i] * (std::sin(yaw1) - std::sin(q.yaw));
        q.y -= v_[i] / w_[i] * (std::cos(yaw1) - std::cos(q.yaw));
        q.yaw = yaw1;
      }
    }
  }
  Point2 Position(int i) const override {
    return {pose_[i].x + p_.lookahead * std::cos(pose_[i].yaw),
            pose_[i].y + p_.lookahead * std::sin(pose_[i].yaw)};
  }
  Pose BodyPose(int i) const override { return pose_[i]; }
  BodyMotion Motion(int i) const override {
    return {v_[i] * std::cos(pose_[i].yaw), v_[i] * std::sin(pose_[i].yaw), v_[i], w_[i], 0.0, 0.0};
  }
  int size() const override { return static_cast<int>(pose_.size()); }

 private:
  AgvParams p_;
  std::vector<Pose> pose_;
  std::vector<double> v_, w_;
  std::vector<Point2> cmd_;
};

// The AGV's body as a Bullet box, its axle `lookahead` behind the controlled point.
physics::BoxSpec BodyBox(const AgvParams& p, Point2 point, double yaw) {
  physics::BoxSpec b;
  b.length = p.length;
  b.width = p.width;
  b.height = p.height;
  b.mass = p.mass;
  b.x = point.x - p.lookahead * std::cos(yaw);
  b.y = point.y - p.lookahead * std::sin(yaw);
  b.yaw = yaw;
  return b;
}

// The drive of both wheeled models: wheels inside the footprint, motors with enough force for
// a_max with margin (the tyres' friction is the real limit).
constexpr double kWheelRadius = 0.1;  // [m]
constexpr double kWheelWidth = 0.06;  // [m], drawn only (the physics' wheels are spheres)
double Track(const AgvParams& p) { return std::max(0.1, p.width - 2 * kWheelRadius - 0.02); }
double MaxWheelForce(const AgvParams& p) { return 1.5 * p.mass * p.a_max; }  // [N] per wheel

// What the Bullet fleets share: the world, one body per AGV, and reading the controlled point.
class BulletFleet : public Fleet {
 public:
  // `underside_z`: the box underside's height in the body's coordinates.
  BulletFleet(const AgvParams& p, std::size_t n, double underside_z)
      : p_(p), world_(p.collisions), cmd_(n), underside_z_(underside_z) {}
  void SetCommand(int i, Point2 u) override { cmd_[i] = u; }
  Point2 Position(int i) const override {
    const physics::PlanarState s = world_.State(bodies_[i]);
    return {s.x + p_.lookahead * std::cos(s.yaw), s.y + p_.lookahead * std::sin(s.yaw)};
  }
  Pose BodyPose(int i) const override { return world_.FramePose(bodies_[i], underside_z_); }
  BodyMotion Motion(int i) const override {
    const physics::PlanarState s = world_.State(bodies_[i]);
    return {s.vx,
            s.vy,
            std::cos(s.yaw) * s.vx + std::sin(s.yaw) * s.vy,
            s.wz,
            s.z - world_.RestHeight(bodies_[i]),
            world_.Penetration(bodies_[i])};
  }
  int size() const override { return static_cast<int>(bodies_.size()); }
  long collisions() const override { return world_.TotalContacts(); }

 protected:
  AgvParams p_;
  physics::World world_;
  std::vector<int> bodies_;
  std::vector<Point2> cmd_;
  double underside_z_;
};

// Rigid boxes in Bullet, tracked by a force/torque controller capped by traction.
class RigidFleet final : public BulletFleet {
 public:
  RigidFleet(const AgvParams& p, const std::vector<Point2>& points, const std::vector<double>& yaw)
      : BulletFleet(p, points.size(), -p.height / 2) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      physics::BoxSpec b = BodyBox(p, points[i], yaw[i]);
      bodies_.push_back(world_.AddBox(b));
    }
    inertia_z_ = p.mass * (p.length * p.length + p.width * p.width) / 12.0;
  }
  void Step(double dt) override {
    const double traction = p_.friction * p_.mass * 9.81;         // total tyre force available
    const double drive = std::min(traction, p_.mass * p_.a_max);  // motors: a_max at full mass
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      const physics::PlanarState s = world_.State(bodies_[i]);
      double v_ref, w_ref;
      LookaheadToUnicycle(cmd_[i], s.yaw, p_.lookahead, v_ref, w_ref);
      v_ref = Clamp(v_ref, p_.v_max);
      w_ref = Clamp(w_ref, p_.omega_max);
      const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
      const double v_fwd = c * s.vx + sn * s.vy, v_side = -sn * s.vx + c * s.vy;
      // Reach the reference within one step, within what the tyres and motors can give.
      double f_fwd = Clamp(p_.mass * (v_ref - v_fwd) / dt, drive);
      double f_side = Clamp(-p_.mass * v_side / dt, traction);
      const double tz = Clamp(inertia_z_ * (w_ref - s.wz) / dt, drive * p_.width / 2);
      world_.Push(bodies_[i], c * f_fwd - sn * f_side, sn * f_fwd + c * f_side, tz);
    }
    world_.Step(dt);
  }

 private:
  double inertia_z_ = 1.0;
};

// Differential-drive AGVs in Bullet: chassis on casters, two motor-driven wheels tracking the
// wheel speeds of (v, omega); slip and traction come from the contact model.
class WheeledFleet final : public BulletFleet {
 public:
  WheeledFleet(const AgvParams& p, const std::vector<Point2>& points,
               const std::vector<double>& yaw)
      : BulletFleet(p, points.size(), 0.0), v_(points.size()), w_(points.size()) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      physics::WheeledSpec s;
      s.chassis.length = p.length;
      s.chassis.width = p.width;
      s.chassis.height = p.height;
      s.chassis.mass = p.mass;
      s.chassis.x = points[i].x - p.lookahead * std::cos(yaw[i]);
      s.chassis.y = points[i].y - p.lookahead * std::sin(yaw[i]);
      s.chassis.yaw = yaw[i];
      s.wheel_radius = kWheelRadius;
      s.wheel_mass = std::max(2.0, p.mass / 30.0);
      s.track = Track(p);
      s.wheel_friction = p.friction;
      s.max_wheel_torque = MaxWheelForce(p) * kWheelRadius;
      track_ = s.track;
      bodies_.push_back(world_.AddWheeled(s));
    }
  }
  void Step(double dt) override {
    const double alpha_max = 2.0 * p_.a_max / p_.width;
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      const physics::PlanarState s = world_.State(bodies_[i]);
      double v_ref, w_ref;
      LookaheadToUnicycle(cmd_[i], s.yaw, p_.lookahead, v_ref, w_ref);
      // Motor profiles: the wheel-speed references respect the speed and acceleration limits.
      v_[i] = Toward(v_[i], Clamp(v_ref, p_.v_max), p_.a_max * dt);
      w_[i] = Toward(w_[i], Clamp(w_ref, p_.omega_max), alpha_max * dt);
      const double left = (v_[i] - w_[i] * track_ / 2) / kWheelRadius;
      const double right = (v_[i] + w_[i] * track_ / 2) / kWheelRadius;
      world_.SetWheelSpeeds(bodies_[i], left, right);
    }
    world_.Step(dt);
  }
  // The wheel spheres at the axle, the chassis origin (its box rests on the axle).
  std::vector<Wheel> Wheels() const override {
    return {{0, track_ / 2, 0, kWheelRadius, kWheelWidth},
            {0, -track_ / 2, 0, kWheelRadius, kWheelWidth}};
  }

 private:
  std::vector<double> v_, w_;
  double track_ = 0.5;
};

// Differential-drive AGVs as one Bullet body each (contacts with the floor and each other)
// driven by a tyre model instead of hinged wheel bodies: each wheel's motor holds its surface
// speed on the speed/acceleration profile, and the ground force at its contact follows the slip
// between that surface and the ground, linear up to kSlipRef and then at the friction limit mu N
// on the friction circle, capped by the motor's torque. No wheel bodies and no hinge
// constraints, so the solver carries one body per AGV.
class TyreFleet final : public BulletFleet {
 public:
  TyreFleet(const AgvParams& p, const std::vector<Point2>& points, const std::vector<double>& yaw)
      : BulletFleet(p, points.size(), -p.height / 2), v_(points.size()), w_(points.size()) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      physics::BoxSpec b = BodyBox(p, points[i], yaw[i]);
      b.friction = 0.0;  // the tyre forces below are the only grip
      bodies_.push_back(world_.AddBox(b));
    }
    track_ = Track(p);
    max_drive_ = MaxWheelForce(p);
  }
  void Step(double dt) override {
    const double alpha_max = 2.0 * p_.a_max / p_.width;
    const double load = p_.mass * 9.81 / 2;  // per wheel: the casters carry none
    const double grip = p_.friction * load, stiffness = grip / kSlipRef;
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      const physics::PlanarState s = world_.State(bodies_[i]);
      double v_ref, w_ref;
      LookaheadToUnicycle(cmd_[i], s.yaw, p_.lookahead, v_ref, w_ref);
      v_[i] = Toward(v_[i], Clamp(v_ref, p_.v_max), p_.a_max * dt);
      w_[i] = Toward(w_[i], Clamp(w_ref, p_.omega_max), alpha_max * dt);
      const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
      double fx = 0, fy = 0, tz = 0;
      for (const double side : {+1.0, -1.0}) {  // left wheel at +y in the body frame
        const double surface = v_[i] - side * w_[i] * track_ / 2;  // turning left: left slower
        const double rx = -sn * side * track_ / 2, ry = c * side * track_ / 2;
        const double vcx = s.vx - s.wz * ry, vcy = s.vy + s.wz * rx;  // the contact's velocity
        double f_long = stiffness * (surface - (c * vcx + sn * vcy));
        double f_lat = -stiffness * (-sn * vcx + c * vcy);
        const double f = std::hypot(f_long, f_lat);
        if (f > grip) f_long *= grip / f, f_lat *= grip / f;
        f_long = Clamp(f_long, max_drive_);
        const double gx = c * f_long - sn * f_lat, gy = sn * f_long + c * f_lat;
        fx += gx, fy += gy, tz += rx * gy - ry * gx;
      }
      world_.Push(bodies_[i], fx, fy, tz);
    }
    world_.Step(dt);
  }
  // The tyres' contacts are under the axle, inside the footprint of the box resting on the floor.
  std::vector<Wheel> Wheels() const override {
    return {{0, track_ / 2, kWheelRadius, kWheelRadius, kWheelWidth},
            {0, -track_ / 2, kWheelRadius, kWheelRadius, kWheelWidth}};
  }

 private:
  static constexpr double kSlipRef = 0.05;  // [m/s] slip at which a tyre reaches mu N
  std::vector<double> v_, w_;
  double track_ = 0.5, max_drive_ = 0.0;
};

}  // namespace

void LookaheadToUnicycle(Point2 u, double yaw, double lookahead, double& v, double& omega) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  v = c * u.x + s * u.y;
  omega = (-s * u.x + c * u.y) / lookahead;
}

core::Result<std::unique_ptr<Fleet>> MakeFleet(FleetKind kind, const AgvParams& p,
                                               const std::vector<Point2>& points,
                                               const std::vector<double>& yaw) {
  if (points.size() != yaw.size() || points.empty())
    return core::BadInput("one heading per robot", "robots");
  if (!(p.lookahead > 0)) return core::BadInput("must be > 0", "robots.lookahead");
  switch (kind) {
    case FleetKind::kLimited:
      return std::unique_ptr<Fleet>(std::make_unique<LimitedFleet>(p, points, yaw));
    case FleetKind::kRigid:
      return std::unique_ptr<Fleet>(std::make_unique<RigidFleet>(p, points, yaw));
    case FleetKind::kWheeled:
      return std::unique_ptr<Fleet>(std::make_unique<WheeledFleet>(p, points, yaw));
    case FleetKind::kTyre:
      return std::unique_ptr<Fleet>(std::make_unique<TyreFleet>(p, points, yaw));
  }
  return core::BadInput("unknown AGV model", "robots.model");
}

}  // namespace qocsim::agv
