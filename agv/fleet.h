#pragma once
// AGV fleets behind one interface: the consensus loop commands a planar velocity for each
// robot's controlled point and reads that point back. A differential-drive AGV cannot follow
// an arbitrary planar velocity, so the controlled point is a look-ahead point at distance l
// ahead of the axle: with P = p + l (cos th, sin th), v = cos th u_x + sin th u_y and
// omega = (-sin th u_x + cos th u_y) / l make P move with u exactly (the standard
// single-integrator-to-unicycle map).
#include <memory>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/rectangle.h"
#include "core/result.h"
#include "physics/world.h"

namespace qocsim::agv {

using core::Point2;

struct AgvParams {
  double v_max = 1.5;                                              // [m/s]
  double a_max = 1.0;                                              // [m/s^2]
  double omega_max = 2.0;                                          // [rad/s]
  double lookahead = 0.3;                                          // [m]
  double length = 0.89, width = 0.58, height = 0.35, mass = 67.0;  // MiR100-like body [m], [kg]
  double friction = 0.8;       // traction coefficient (rigid: caps the tracking forces)
  double lateral_accel = 0.0;  // |v omega| limit [m/s^2]; 0: a_max (agv/drive.h)
  double rest_speed = 0.001;   // commands slower than this bring the robot to rest [m/s]
  bool collisions = true;      // robot-robot contacts
  int solver_iterations = 10;  // Bullet's constraint-solver iterations per physics step
};

using physics::ContactEpisode;

enum class FleetKind { kLimited, kRigid, kWheeled, kTyre };

// The chassis frame: origin at the centre of the body box's underside, +x forward, z up (the
// frame AGV meshes are fitted in). z is 0 for a body resting on the floor.
using Pose = core::Pose3;

// A wheel in the chassis frame, for drawing: its centre, radius and width [m]; the axle is y.
struct Wheel {
  double x = 0, y = 0, z = 0, radius = 0, width = 0;
};

// How a body moves, for checking it against the declared limits and the floor.
struct BodyMotion {
  double vx = 0, vy = 0;   // planar velocity of the body's origin [m/s]
  double forward = 0;      // its component along the heading [m/s]
  double yaw_rate = 0;     // [rad/s]
  double lift = 0;         // height above its rest height [m] (0 for kinematic models)
  double penetration = 0;  // deepest contact in the last step [m]
};

// What a robot's drive did over the last step: the mechanical power its motors delivered [W]
// (negative when braking) and its largest wheel torque [N m] (magnitude).
struct DriveOutput {
  double power = 0;
  double torque = 0;
};

class Fleet {
 public:
  virtual ~Fleet() = default;
  // Commanded velocity of robot i's controlled point, held until the next call.
  virtual void SetCommand(int i, Point2 u) = 0;
  virtual void Step(double dt) = 0;
  virtual Point2 Position(int i) const = 0;  // the controlled (look-ahead) point
  virtual Pose BodyPose(int i) const = 0;
  // Where the model's wheels are (empty: the model has none).
  virtual std::vector<Wheel> Wheels() const { return {}; }
  virtual BodyMotion Motion(int i) const = 0;
  virtual DriveOutput Drive(int i) const = 0;
  virtual int size() const = 0;
  // Robot-robot contact episodes so far, a and b robot indices (none for kinematic models).
  virtual std::vector<ContactEpisode> Contacts() const { return {}; }
  // Whether robot i touched another robot in the last step.
  virtual bool InContact(int /*i*/) const { return false; }
};

// The body's footprint on the floor when its controlled point is at `point`, heading `yaw`.
core::Rectangle BodyFootprint(const AgvParams& params, Point2 point, double yaw);

// (v, omega) that move the look-ahead point of a body at `yaw` with velocity u.
void LookaheadToUnicycle(Point2 u, double yaw, double lookahead, double& v, double& omega);

// A fleet whose controlled points start at `points`, bodies facing `yaw` (one per robot).
core::Result<std::unique_ptr<Fleet>> MakeFleet(FleetKind kind, const AgvParams& params,
                                               const std::vector<Point2>& points,
                                               const std::vector<double>& yaw);

}  // namespace qocsim::agv
