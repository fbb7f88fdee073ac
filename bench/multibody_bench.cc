// Is Bullet's reduced-coordinate btMultiBody a faster hinged AGV? The same differential-drive AGV
// (a chassis on two raised casters, two driven sphere wheels at the axle, MiR100-like masses) in
// two worlds, on the same workload in the same run: physics::World's maximal-coordinate chassis
// and wheels joined by hinge constraints (what `robots.model: wheeled` runs), and a btMultiBody
// per AGV with two revolute wheel links driven by joint motors (Featherstone). N AGVs on a 2 m
// grid, each facing the grid's centre, drive straight at 0.5 m/s for 2 s at 1 kHz (they meet and
// push in the middle, as in physics_bench), 10 solver iterations (the default), robot contacts
// on. Printed: cost per AGV-step, and the mean speed after 0.3 s, before the fleet meets, so the
// two drive alike before their costs are compared.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "bench/bench_csv.h"
#include "physics/world.h"

using namespace qocsim;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kWheelRadius = 0.1, kTrack = 0.36, kCasterRadius = 0.04;
constexpr double kWheelSpeed = 5.0;  // rad/s: 0.5 m/s
constexpr double kDt = 0.001;
constexpr int kSteps = 2000, kSpeedAt = 300;

struct Result {
  double us_per_agv_step, mean_speed;
};

struct Pose {
  double x, y, yaw;
};

// A 2 m grid, every AGV facing its centre.
std::vector<Pose> Grid(int n) {
  const int w = static_cast<int>(std::ceil(std::sqrt(n)));
  std::vector<Pose> p;
  for (int i = 0; i < n; ++i) {
    const double x = (i % w - w / 2.0) * 2.0, y = (i / w - w / 2.0) * 2.0;
    p.push_back({x, y, std::atan2(-y, -x)});
  }
  return p;
}

// physics::World's hinged AGVs.
Result Hinged(int n) {
  qocsim::physics::World world(true);
  std::vector<int> agvs;
  for (const Pose& p : Grid(n)) {
    qocsim::physics::WheeledSpec w;
    w.chassis.x = p.x, w.chassis.y = p.y, w.chassis.yaw = p.yaw, w.track = kTrack;
    agvs.push_back(world.AddWheeled(w));
  }
  double speed = 0;
  const auto start = Clock::now();
  for (int k = 0; k < kSteps; ++k) {
    for (int a : agvs) world.SetWheelSpeeds(a, kWheelSpeed, kWheelSpeed);
    world.Step(kDt);
    if (k + 1 == kSpeedAt) {
      for (int a : agvs) speed += std::hypot(world.State(a).vx, world.State(a).vy) / n;
    }
  }
  const double s = std::chrono::duration<double>(Clock::now() - start).count();
  return {s / kSteps / n * 1e6, speed};
}

// The same AGVs as btMultiBody: base = chassis (box + casters), links 0, 1 = wheels.
class MultiBodyFleet {
 public:
  explicit MultiBodyFleet(int n)
      : dispatcher_(&config_), world_(&dispatcher_, &broadphase_, &solver_, &config_) {
    world_.setGravity(btVector3(0, 0, -9.81));
    world_.getSolverInfo().m_numIterations = 10;
    world_.getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
    floor_shape_ = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0);
    floor_ = std::make_unique<btRigidBody>(0.0, nullptr, floor_shape_.get());
    floor_->setFriction(1.0);
    world_.addRigidBody(floor_.get(), kFloor, kRobot);
    box_ = std::make_unique<btBoxShape>(btVector3(0.89 / 2, 0.58 / 2, 0.35 / 2));
    caster_ = std::make_unique<btSphereShape>(kCasterRadius);
    wheel_ = std::make_unique<btSphereShape>(kWheelRadius);
    chassis_ = std::make_unique<btCompoundShape>();
    btTransform local;
    local.setIdentity();
    local.setOrigin(btVector3(0, 0, 0.35 / 2 - kCasterRadius));
    chassis_->addChildShape(local, box_.get());
    for (double sx : {0.4 * 0.89, -0.4 * 0.89}) {
      local.setOrigin(btVector3(sx, 0, -(kWheelRadius - kCasterRadius) + 0.003));
      chassis_->addChildShape(local, caster_.get());
    }
    for (const Pose& p : Grid(n)) Add(p);
  }
  ~MultiBodyFleet() {
    for (auto& m : motors_) world_.removeMultiBodyConstraint(m.get());
    for (auto& c : colliders_) world_.removeCollisionObject(c.get());
    for (auto& b : bodies_) world_.removeMultiBody(b.get());
    world_.removeRigidBody(floor_.get());
  }

  void Step() { world_.stepSimulation(kDt, 0); }
  double MeanSpeed() const {
    double v = 0;
    for (const auto& b : bodies_) {
      v += std::hypot(b->getBaseVel().x(), b->getBaseVel().y()) /
           static_cast<double>(bodies_.size());
    }
    return v;
  }

 private:
  static constexpr int kFloor = 1, kRobot = 2;

  void Add(const Pose& p) {
    btVector3 inertia;
    box_->calculateLocalInertia(67.0, inertia);
    auto body = std::make_unique<btMultiBody>(2, 67.0, inertia, false, false);
    btTransform start;
    start.setIdentity();
    start.setOrigin(btVector3(p.x, p.y, kWheelRadius));
    start.setRotation(btQuaternion(btVector3(0, 0, 1), p.yaw));
    body->setBaseWorldTransform(start);
    btVector3 wheel_inertia;
    wheel_->calculateLocalInertia(2.0, wheel_inertia);
    for (int k = 0; k < 2; ++k) {
      const double side = k == 0 ? 1.0 : -1.0;
      body->setupRevolute(k, 2.0, wheel_inertia, -1, btQuaternion::getIdentity(),
                          btVector3(0, 1, 0), btVector3(0, side * kTrack / 2, 0),
                          btVector3(0, 0, 0), true);
    }
    body->finalizeMultiDof();
    body->setCanSleep(false);
    world_.addMultiBody(body.get());
    auto base = std::make_unique<btMultiBodyLinkCollider>(body.get(), -1);
    base->setCollisionShape(chassis_.get());
    base->setWorldTransform(start);
    base->setFriction(0.0);
    world_.addCollisionObject(base.get(), kRobot, kFloor | kRobot);
    body->setBaseCollider(base.get());
    colliders_.push_back(std::move(base));
    for (int k = 0; k < 2; ++k) {
      auto wheel = std::make_unique<btMultiBodyLinkCollider>(body.get(), k);
      wheel->setCollisionShape(wheel_.get());
      btTransform at = start;
      at.setOrigin(start * btVector3(0, (k == 0 ? 1.0 : -1.0) * kTrack / 2, 0));
      wheel->setWorldTransform(at);
      wheel->setFriction(0.8);
      world_.addCollisionObject(wheel.get(), kRobot, kFloor);
      body->getLink(k).m_collider = wheel.get();
      // The hinge motor's limit: 30 N m per motor, an impulse per step.
      auto motor = std::make_unique<btMultiBodyJointMotor>(body.get(), k, kWheelSpeed, 30.0 * kDt);
      world_.addMultiBodyConstraint(motor.get());
      motors_.push_back(std::move(motor));
      colliders_.push_back(std::move(wheel));
    }
    bodies_.push_back(std::move(body));
  }

  btDefaultCollisionConfiguration config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btMultiBodyConstraintSolver solver_;
  btMultiBodyDynamicsWorld world_;
  std::unique_ptr<btCollisionShape> floor_shape_, box_, caster_, wheel_;
  std::unique_ptr<btCompoundShape> chassis_;
  std::unique_ptr<btRigidBody> floor_;
  std::vector<std::unique_ptr<btMultiBody>> bodies_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors_;
};

Result MultiBody(int n) {
  MultiBodyFleet fleet(n);
  double speed = 0;
  const auto start = Clock::now();
  for (int k = 0; k < kSteps; ++k) {
    fleet.Step();
    if (k + 1 == kSpeedAt) speed = fleet.MeanSpeed();
  }
  const double s = std::chrono::duration<double>(Clock::now() - start).count();
  return {s / kSteps / n * 1e6, speed};
}

struct Row {
  int agvs;
  Result hinged, multibody;
};

const core::Columns<Row>& Columns() {
  using bench::Rounded, core::CellKind;
  static const core::Columns<Row> columns = {
      {"agvs", "", CellKind::kInteger, "", [](const Row& r) { return core::Integer(r.agvs); }},
      {"hinged_us_per_agv_step", "us", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.hinged.us_per_agv_step, 3); }},
      {"hinged_speed_mps", "m/s", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.hinged.mean_speed, 3); }},
      {"multibody_us_per_agv_step", "us", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.multibody.us_per_agv_step, 3); }},
      {"multibody_speed_mps", "m/s", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.multibody.mean_speed, 3); }},
      {"hinged_over_multibody", "", CellKind::kNumber, "",
       [](const Row& r) {
         return Rounded(r.hinged.us_per_agv_step / r.multibody.us_per_agv_step, 3);
       }},
  };
  return columns;
}

}  // namespace

int main() {
  bench::PrintHeader(Columns());
  for (int n : {80, 500}) bench::PrintRow(Columns(), Row{n, Hinged(n), MultiBody(n)});
  return 0;
}
