#pragma once
// The Bullet world behind the physical AGVs. Bullet types never leave this folder: bodies are
// handles, poses and velocities plain numbers. Fixed dt, one solver step per call, no sleeping,
// a fresh world per run (docs/model.md §9; docs/performance.md has the measured costs).
#include <memory>
#include <vector>

#include "core/geometry.h"

namespace qocsim::physics {

struct BoxSpec {
  double length = 1.0, width = 1.0, height = 1.0;  // [m]; the AGV's come from agv::AgvParams
  double mass = 1.0;                               // [kg]
  double x = 0.0, y = 0.0, yaw = 0.0;              // initial pose on the floor
  double friction = 0.0;                           // box-floor friction (0: tracked by forces)
};

// A differential drive's motors over the last step: each wheel's torque [N m] (left, right;
// positive drives forward) and the mechanical power they delivered together [W].
struct WheelDrive {
  double torque[2] = {0, 0};
  double power = 0;
};

// One contact between two robots: from the step they first touch to the last step they touch,
// gaps shorter than kContactEpisodeGap merged (a body that bounces and is pushed back is one
// crash, whatever the physics step).
struct ContactEpisode {
  int a = 0, b = 0;           // body handles, a < b
  double start = 0, end = 0;  // [s]: the start of the first touching step, the end of the last
  double closing_speed = 0;   // relative speed along the contact normal before it [m/s]
  double peak_force = 0;      // the largest contact impulse of one step / dt [N]
};
inline constexpr double kContactEpisodeGap = 0.25;  // [s]

struct PlanarState {
  double x = 0, y = 0, yaw = 0;   // pose
  double vx = 0, vy = 0, wz = 0;  // world-frame velocity, yaw rate
  double z = 0;                   // height of the body's origin (a planar AGV keeps its spawn z)
};

// A differential-drive AGV: a chassis resting on two frictionless casters (front and back) and
// two driven sphere wheels on hinges at the axle, whose motors track wheel speeds.
struct WheeledSpec {
  BoxSpec chassis;            // pose, size, mass (wheels excluded)
  double wheel_radius = 0.1;  // [m]
  double wheel_mass = 2.0;    // [kg], >= chassis mass / 40: lighter wheels make the solver jitter
  double track = 0.5;         // distance between the wheels [m]
  double wheel_friction = 0.8;
  double max_wheel_torque = 30.0;  // [N m] per motor
};

class World {
 public:
  // `robot_contacts`: whether bodies collide with each other (they always rest on the floor).
  // How the constraint solver takes the world's islands (bodies linked by contacts or joints).
  // Bullet's default solves each island on its own, but finds an island's joints by scanning
  // every joint of the world: N hinged AGVs, N islands, cost N^2. Islands share no movable
  // body, so one group solves the same equations; per island is kept as the benchmarks'
  // baseline (docs/performance.md).
  enum class Islands { kOneGroup, kPerIsland };
  explicit World(bool robot_contacts, Islands islands = Islands::kOneGroup);
  // Bullet's sequential-impulse iterations per step (default 10). A hinged wheel chain
  // (chassis - hinge - wheel - floor) converges slowly: docs/model.md §9 gives the measured
  // effect on the wheeled model.
  void SetSolverIterations(int iterations);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  int AddBox(const BoxSpec& spec);  // returns the body's handle
  // Force at the centre of mass [N] and yaw torque [N m] for the next step only.
  void Push(int body, double fx, double fy, double torque_z);
  PlanarState State(int body) const;
  // The world pose of the frame at (0, 0, local_z) in the body's coordinates, rotated with it.
  core::Pose3 FramePose(int body, double local_z) const;
  // Returns the chassis handle; its wheels are driven with SetWheelSpeeds.
  int AddWheeled(const WheeledSpec& spec);
  // Target wheel spin rates [rad/s] (positive rolls forward) for the next step.
  void SetWheelSpeeds(int chassis, double left, double right);
  // What the wheel motors did in the last step.
  WheelDrive Drive(int chassis) const;

  void Step(double dt);
  // The body's origin height at spawn: z - RestHeight is how far it left the floor.
  double RestHeight(int body) const;
  // The deepest contact of the body (its wheels included) in the last step, with the floor or
  // another robot [m] (0 if none penetrates).
  double Penetration(int body) const;
  // Every robot-robot contact episode so far, in order of start (the last ones may go on).
  const std::vector<ContactEpisode>& Contacts() const;
  // Whether the body touched another robot in the last step.
  bool Touching(int body) const;
  double time() const;  // simulated time: the sum of the steps [s]

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace qocsim::physics
