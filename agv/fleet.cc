#include "agv/fleet.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "agv/drive.h"
#include "physics/world.h"

namespace qocsim::agv {
namespace {

double Clamp(double v, double limit) { return std::clamp(v, -limit, limit); }

// A differential drive that gives its body the forward force f [N] and yaw torque tz [N m]
// while moving at (v, omega): the power its motors deliver and the larger wheel torque.
DriveOutput DriveOf(double f, double tz, double v, double omega, double track) {
  const double torque = (std::abs(f) / 2 + std::abs(tz) / track) * kWheelRadius;
  return {f * v + tz * omega, torque};
}

// Kinematic unicycles with speed, yaw-rate and acceleration limits.
class LimitedFleet final : public Fleet {
 public:
  LimitedFleet(const AgvParams& p, const std::vector<Point2>& points,
               const std::vector<double>& yaw)
      : p_(p),
        shaper_(p, DriveTrack(p)),
        pose_(points.size()),
        drive_(points.size()),
        output_(points.size()),
        cmd_(points.size()) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      pose_[i].x = points[i].x - p.lookahead * std::cos(yaw[i]);
      pose_[i].y = points[i].y - p.lookahead * std::sin(yaw[i]);
      pose_[i].yaw = yaw[i];
    }
  }
  void SetCommand(int i, Point2 u) override { cmd_[i] = u; }
  void Step(double dt) override {
    const double inertia_z = p_.mass * (p_.length * p_.length + p_.width * p_.width) / 12.0;
    for (std::size_t i = 0; i < pose_.size(); ++i) {
      const DriveState before = drive_[i];
      shaper_.Step(cmd_[i], pose_[i].yaw, dt, drive_[i]);
      output_[i] = DriveOf(p_.mass * (drive_[i].v - before.v) / dt,
                           inertia_z * (drive_[i].omega - before.omega) / dt, drive_[i].v,
                           drive_[i].omega, shaper_.track());
      // Exact unicycle motion over dt for constant (v, w).
      const double v = drive_[i].v, w = drive_[i].omega;
      Pose& q = pose_[i];
      if (std::abs(w) < 1e-12) {
        q.x += v * dt * std::cos(q.yaw);
        q.y += v * dt * std::sin(q.yaw);
      } else {
        const double yaw1 = q.yaw + w * dt;
        q.x += v / w * (std::sin(yaw1) - std::sin(q.yaw));
        q.y -= v / w * (std::cos(yaw1) - std::cos(q.yaw));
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
    const double v = drive_[i].v;
    return {v * std::cos(pose_[i].yaw), v * std::sin(pose_[i].yaw), v, drive_[i].omega, 0.0, 0.0};
  }
  DriveOutput Drive(int i) const override { return output_[i]; }
  int size() const override { return static_cast<int>(pose_.size()); }

 private:
  AgvParams p_;
  DriveShaper shaper_;
  std::vector<Pose> pose_;
  std::vector<DriveState> drive_;
  std::vector<DriveOutput> output_;  // over the last step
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
constexpr double kWheelWidth = 0.06;  // [m], drawn only (the physics' wheels are spheres)
double MaxWheelForce(const AgvParams& p) { return 1.5 * p.mass * p.a_max; }  // [N] per wheel

// What the Bullet fleets share: the world, one body per AGV, and reading the controlled point.
class BulletFleet : public Fleet {
 public:
  // `underside_z`: the box underside's height in the body's coordinates.
  BulletFleet(const AgvParams& p, std::size_t n, double underside_z)
      : p_(p),
        shaper_(p, DriveTrack(p)),
        world_(p.collisions),
        cmd_(n),
        drive_(n),
        output_(n),
        underside_z_(underside_z) {
    world_.SetSolverIterations(p.solver_iterations);
  }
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
  DriveOutput Drive(int i) const override { return output_[i]; }
  int size() const override { return static_cast<int>(bodies_.size()); }
  std::vector<ContactEpisode> Contacts() const override {
    std::vector<ContactEpisode> out = world_.Contacts();
    for (ContactEpisode& e : out) e.a = RobotOf(e.a), e.b = RobotOf(e.b);
    return out;
  }
  bool InContact(int i) const override { return world_.Touching(bodies_[i]); }

 protected:
  // The shaped (v, omega) of robot i after this step's command, at its body's heading now.
  const DriveState& Shape(std::size_t i, double yaw, double dt) {
    shaper_.Step(cmd_[i], yaw, dt, drive_[i]);
    return drive_[i];
  }

  // The robot whose chassis has this handle (the handles grow with the robot index).
  int RobotOf(int handle) const {
    return static_cast<int>(std::lower_bound(bodies_.begin(), bodies_.end(), handle) -
                            bodies_.begin());
  }

  AgvParams p_;
  DriveShaper shaper_;
  physics::World world_;
  std::vector<int> bodies_;
  std::vector<Point2> cmd_;
  std::vector<DriveState> drive_;
  std::vector<DriveOutput> output_;  // over the last step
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
      const DriveState& ref = Shape(i, s.yaw, dt);
      const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
      const double v_fwd = c * s.vx + sn * s.vy, v_side = -sn * s.vx + c * s.vy;
      // Reach the shaped reference within one step, within what the tyres and motors can give:
      // the planar force on the friction circle |f| <= mu m g, the drive along the heading.
      double f_fwd = Clamp(p_.mass * (ref.v - v_fwd) / dt, drive);
      double f_side = -p_.mass * v_side / dt;
      if (const double f = std::hypot(f_fwd, f_side); f > traction) {
        f_fwd *= traction / f, f_side *= traction / f;
      }
      const double tz = Clamp(inertia_z_ * (ref.omega - s.wz) / dt, drive * p_.width / 2);
      output_[i] = DriveOf(f_fwd, tz, v_fwd, s.wz, shaper_.track());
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
      : BulletFleet(p, points.size(), 0.0) {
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
      s.track = shaper_.track();
      s.wheel_friction = p.friction;
      s.max_wheel_torque = MaxWheelForce(p) * kWheelRadius;
      track_ = s.track;
      bodies_.push_back(world_.AddWheeled(s));
    }
  }
  void Step(double dt) override {
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      // Motor profiles: the wheel-speed references of the shaped (v, omega).
      const DriveState& ref = Shape(i, world_.State(bodies_[i]).yaw, dt);
      const double left = (ref.v - ref.omega * track_ / 2) / kWheelRadius;
      const double right = (ref.v + ref.omega * track_ / 2) / kWheelRadius;
      world_.SetWheelSpeeds(bodies_[i], left, right);
    }
    world_.Step(dt);
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      const physics::WheelDrive d = world_.Drive(bodies_[i]);
      output_[i] = {d.power, std::max(std::abs(d.torque[0]), std::abs(d.torque[1]))};
    }
  }
  // The wheel spheres at the axle, the chassis origin (its box rests on the axle).
  std::vector<Wheel> Wheels() const override {
    return {{0, track_ / 2, 0, kWheelRadius, kWheelWidth},
            {0, -track_ / 2, 0, kWheelRadius, kWheelWidth}};
  }

 private:
  double track_ = 0.5;
};

// Differential-drive AGVs as one Bullet body each (contacts with the floor and each other)
// driven by a tyre model instead of hinged wheel bodies: each wheel's motor holds its surface
// speed on the shaped profile, and the ground force at its contact is Coulomb friction: the
// force that makes the contact roll without slip within this step (no sideways slip either)
// while it is within mu N on the friction circle and the motor's force, and mu N (sliding)
// beyond. No wheel bodies and no hinge constraints, so the solver carries one body per AGV.
class TyreFleet final : public BulletFleet {
 public:
  TyreFleet(const AgvParams& p, const std::vector<Point2>& points, const std::vector<double>& yaw)
      : BulletFleet(p, points.size(), -p.height / 2) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      physics::BoxSpec b = BodyBox(p, points[i], yaw[i]);
      b.friction = 0.0;  // the tyre forces below are the only grip
      bodies_.push_back(world_.AddBox(b));
    }
    track_ = shaper_.track();
    max_drive_ = MaxWheelForce(p);
    inertia_z_ = p.mass * (p.length * p.length + p.width * p.width) / 12.0;
  }
  void Step(double dt) override {
    const double grip = p_.friction * p_.mass * kGravity / 2;  // per wheel: the casters carry none
    const double half = track_ / 2;
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      const physics::PlanarState s = world_.State(bodies_[i]);
      const DriveState& ref = Shape(i, s.yaw, dt);
      const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
      const double v_fwd = c * s.vx + sn * s.vy, v_side = -sn * s.vx + c * s.vy;
      // What rolling without slip at both contacts needs over this step: the body at the
      // profile's (v, omega), no sideways velocity; shared between the wheels.
      const double f_fwd = p_.mass * (ref.v - v_fwd) / dt;
      const double f_side = -p_.mass * v_side / dt;
      const double torque = inertia_z_ * (ref.omega - s.wz) / dt;
      double fx = 0, fy = 0, tz = 0;
      output_[i] = {};
      for (const double side : {+1.0, -1.0}) {  // left wheel at +y in the body frame
        double f_long = f_fwd / 2 - side * torque / track_;
        double f_lat = f_side / 2;
        if (const double f = std::hypot(f_long, f_lat); f > grip) {
          f_long *= grip / f, f_lat *= grip / f;  // sliding: Coulomb friction at mu N
        }
        f_long = Clamp(f_long, max_drive_);
        // The motor holds the wheel's surface at the profile's speed against f_long.
        output_[i].power += f_long * (ref.v - side * ref.omega * half);
        output_[i].torque = std::max(output_[i].torque, std::abs(f_long) * kWheelRadius);
        const double rx = -sn * side * half, ry = c * side * half;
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
  double track_ = 0.5, max_drive_ = 0.0, inertia_z_ = 1.0;
};

}  // namespace

core::Rectangle BodyFootprint(const AgvParams& p, Point2 point, double yaw) {
  return core::RectangleBehind(point, yaw, p.lookahead, p.length / 2, p.width / 2);
}

void LookaheadToUnicycle(Point2 u, double yaw, double lookahead, double& v, double& omega) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  v = c * u.x + s * u.y;
  omega = (-s * u.x + c * u.y) / lookahead;
}

core::Result<std::unique_ptr<Fleet>> MakeFleet(FleetKind kind, const AgvParams& p,
                                               const std::vector<Point2>& points,
                                               const std::vector<double>& yaw) {
  if (points.size() != yaw.size() || points.empty())
    return core::BadInput("one heading per robot", core::AtKey("robots"));
  if (!(p.lookahead > 0)) return core::BadInput("must be > 0", core::AtKey("robots.lookahead"));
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
  return core::BadInput("unknown AGV model", core::AtKey("robots.model"));
}

}  // namespace qocsim::agv
