#include "physics/world.h"

#include <BulletCollision/CollisionDispatch/btSimulationIslandManager.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace qocsim::physics {

namespace {
constexpr int kFloorGroup = 1;
constexpr int kRobotGroup = 2;
}  // namespace

struct World::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btStaticPlaneShape floor_shape{btVector3(0, 0, 1), 0};
  std::unique_ptr<btRigidBody> floor;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  struct Wheels {
    btHingeConstraint* left;
    btHingeConstraint* right;
    double max_impulse_per_s;  // max torque
    // The constraint forces of each hinge after a step: about the axle, only the motor acts.
    std::unique_ptr<btJointFeedback> feedback[2];
  };
  std::vector<std::unique_ptr<btHingeConstraint>> hinges;
  std::map<int, Wheels> wheels;  // chassis body -> its motors
  int wheel_bodies_start = 1 << 30;
  std::vector<std::unique_ptr<btDefaultMotionState>> motions;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<ContactEpisode> contacts;
  std::map<std::pair<int, int>, std::size_t> episode;  // pair -> its latest episode
  std::vector<char> touching;                          // per body handle, in the last step
  double time = 0;
  long steps = 0;
  std::vector<btVector3> velocity_before;  // per body handle, reused by every step
  std::vector<double> rest_z;              // per body handle
  std::vector<double> penetration;         // per body handle, deepest in the last step [m]
  bool robot_contacts;
};

World::World(bool robot_contacts, Islands islands) : impl_(std::make_unique<Impl>()) {
  impl_->robot_contacts = robot_contacts;
  impl_->world.getSimulationIslandManager()->setSplitIslands(islands == Islands::kPerIsland);
  impl_->world.setGravity(btVector3(0, 0, -9.81));
  impl_->world.getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;  // reproducible
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, &impl_->floor_shape);
  impl_->floor = std::make_unique<btRigidBody>(info);
  impl_->floor->setFriction(1.0);
  impl_->world.addRigidBody(impl_->floor.get(), kFloorGroup, kRobotGroup);
}

void World::SetSolverIterations(int iterations) {
  impl_->world.getSolverInfo().m_numIterations = iterations;
}

World::~World() {
  for (auto& h : impl_->hinges) impl_->world.removeConstraint(h.get());
  for (auto& b : impl_->bodies) impl_->world.removeRigidBody(b.get());
  impl_->world.removeRigidBody(impl_->floor.get());
}

int World::AddBox(const BoxSpec& s) {
  auto shape = std::make_unique<btBoxShape>(btVector3(s.length / 2, s.width / 2, s.height / 2));
  btVector3 inertia(0, 0, 0);
  shape->calculateLocalInertia(s.mass, inertia);
  btTransform start;
  start.setIdentity();
  start.setOrigin(btVector3(s.x, s.y, s.height / 2));
  start.setRotation(btQuaternion(btVector3(0, 0, 1), s.yaw));
  auto motion = std::make_unique<btDefaultMotionState>(start);
  btRigidBody::btRigidBodyConstructionInfo info(s.mass, motion.get(), shape.get(), inertia);
  auto body = std::make_unique<btRigidBody>(info);
  body->setFriction(s.friction);
  body->setActivationState(DISABLE_DEACTIVATION);  // never sleep while commanded
  body->setAngularFactor(btVector3(0, 0, 1));      // stays upright: planar AGV
  const int mask = kFloorGroup | (impl_->robot_contacts ? kRobotGroup : 0);
  impl_->world.addRigidBody(body.get(), kRobotGroup, mask);
  body->setUserIndex(static_cast<int>(impl_->bodies.size()));
  impl_->rest_z.push_back(s.height / 2);
  impl_->penetration.push_back(0.0);
  impl_->shapes.push_back(std::move(shape));
  impl_->motions.push_back(std::move(motion));
  impl_->bodies.push_back(std::move(body));
  return static_cast<int>(impl_->bodies.size()) - 1;
}

int World::AddWheeled(const WheeledSpec& w) {
  const BoxSpec& c = w.chassis;
  const double caster_r = 0.04;
  // Chassis: a box floating at wheel-axle height on two caster spheres (one compound body,
  // frictionless so the casters carry load but no traction).
  auto compound = std::make_unique<btCompoundShape>();
  auto box = std::make_unique<btBoxShape>(btVector3(c.length / 2, c.width / 2, c.height / 2));
  auto caster = std::make_unique<btSphereShape>(caster_r);
  btTransform local;
  local.setIdentity();
  const double box_z =
      w.wheel_radius + c.height / 2 - caster_r;  // box centre above the chassis origin
  local.setOrigin(btVector3(0, 0, box_z - (w.wheel_radius - caster_r)));
  compound->addChildShape(local, box.get());
  // Casters 3 mm above the floor: touching casters steal the load from the drive wheels (the
  // wheels then slip in place); raised, they only catch the chassis when it pitches.
  for (double sx : {0.4 * c.length, -0.4 * c.length}) {
    local.setOrigin(btVector3(sx, 0, -(w.wheel_radius - caster_r) + 0.003));
    compound->addChildShape(local, caster.get());
  }
  btVector3 inertia(0, 0, 0);
  box->calculateLocalInertia(c.mass, inertia);
  btTransform start;
  start.setIdentity();
  start.setOrigin(btVector3(c.x, c.y, w.wheel_radius));
  start.setRotation(btQuaternion(btVector3(0, 0, 1), c.yaw));
  auto motion = std::make_unique<btDefaultMotionState>(start);
  btRigidBody::btRigidBodyConstructionInfo info(c.mass, motion.get(), compound.get(), inertia);
  auto chassis = std::make_unique<btRigidBody>(info);
  chassis->setFriction(0.0);
  chassis->setActivationState(DISABLE_DEACTIVATION);
  // No pitch or roll: a shove from another AGV must not tip the chassis onto its side (a tipped
  // AGV's wheels would drive it off on its own).
  chassis->setAngularFactor(btVector3(0, 0, 1));
  const int mask = kFloorGroup | (impl_->robot_contacts ? kRobotGroup : 0);
  impl_->world.addRigidBody(chassis.get(), kRobotGroup, mask);
  const int handle = static_cast<int>(impl_->bodies.size());
  chassis->setUserIndex(handle);
  impl_->rest_z.push_back(w.wheel_radius);
  impl_->penetration.push_back(0.0);
  btRigidBody* chassis_ptr = chassis.get();
  impl_->shapes.push_back(std::move(compound));
  impl_->shapes.push_back(std::move(box));
  impl_->shapes.push_back(std::move(caster));
  impl_->motions.push_back(std::move(motion));
  impl_->bodies.push_back(std::move(chassis));
  // Wheels: spheres hinged about the chassis's lateral axis at +-track/2.
  auto wheel_shape = std::make_unique<btSphereShape>(w.wheel_radius);
  btVector3 wheel_inertia(0, 0, 0);
  wheel_shape->calculateLocalInertia(w.wheel_mass, wheel_inertia);
  btHingeConstraint* motors[2];
  int k = 0;
  for (double side : {+1.0, -1.0}) {  // left (+y), right (-y)
    btTransform wheel_local;
    wheel_local.setIdentity();
    wheel_local.setOrigin(btVector3(0, side * w.track / 2, 0));
    auto wheel_motion = std::make_unique<btDefaultMotionState>(start * wheel_local);
    btRigidBody::btRigidBodyConstructionInfo winfo(w.wheel_mass, wheel_motion.get(),
                                                   wheel_shape.get(), wheel_inertia);
    auto wheel = std::make_unique<btRigidBody>(winfo);
    wheel->setFriction(w.wheel_friction);
    wheel->setActivationState(DISABLE_DEACTIVATION);
    wheel->setUserIndex(handle);
    // Wheels touch only the floor: robots meet chassis to chassis (the wheels sit inside the
    // footprint), and a wheel caught in another robot cannot fling its AGV.
    impl_->world.addRigidBody(wheel.get(), kRobotGroup, kFloorGroup);
    auto hinge = std::make_unique<btHingeConstraint>(
        *chassis_ptr, *wheel, btVector3(0, side * w.track / 2, 0), btVector3(0, 0, 0),
        btVector3(0, 1, 0), btVector3(0, 1, 0));
    impl_->world.addConstraint(hinge.get(), true);  // no collision between chassis and wheel
    motors[k++] = hinge.get();
    impl_->hinges.push_back(std::move(hinge));
    impl_->motions.push_back(std::move(wheel_motion));
    impl_->bodies.push_back(std::move(wheel));
    impl_->rest_z.push_back(w.wheel_radius);
    impl_->penetration.push_back(0.0);
  }
  impl_->shapes.push_back(std::move(wheel_shape));
  Impl::Wheels& drive = impl_->wheels[handle];
  drive = {motors[0], motors[1], w.max_wheel_torque, {}};
  for (int side = 0; side < 2; ++side) {
    drive.feedback[side] = std::make_unique<btJointFeedback>();
    motors[side]->setJointFeedback(drive.feedback[side].get());
    motors[side]->enableFeedback(true);
  }
  impl_->world.getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
  return handle;
}

void World::SetWheelSpeeds(int chassis, double left, double right) {
  const auto& w = impl_->wheels.at(chassis);
  // Bullet's hinge motor drives the wheel relative to the chassis with the opposite sign of a
  // forward roll about the chassis's +y here (pinned by the AGV step-response test).
  // Its limit is an impulse per step (torque * dt), set in Step().
  w.left->enableAngularMotor(true, static_cast<btScalar>(-left), 0);
  w.right->enableAngularMotor(true, static_cast<btScalar>(-right), 0);
}

WheelDrive World::Drive(int chassis) const {
  const auto& w = impl_->wheels.at(chassis);
  WheelDrive out;
  const btRigidBody* body = impl_->bodies[chassis].get();
  const btVector3 axle = body->getWorldTransform().getBasis().getColumn(1);  // chassis +y
  for (int side = 0; side < 2; ++side) {
    const btHingeConstraint* hinge = side == 0 ? w.left : w.right;
    const btRigidBody& wheel = hinge->getRigidBodyB();
    // A forward roll is a negative spin about +y (SetWheelSpeeds): both signs flipped.
    const double torque = -w.feedback[side]->m_appliedTorqueBodyB.dot(axle);
    const double spin = -(wheel.getAngularVelocity() - body->getAngularVelocity()).dot(axle);
    out.torque[side] = torque;
    out.power += torque * spin;
  }
  return out;
}

void World::Push(int body, double fx, double fy, double torque_z) {
  btRigidBody* b = impl_->bodies[body].get();
  b->applyCentralForce(btVector3(fx, fy, 0));
  b->applyTorque(btVector3(0, 0, torque_z));
}

PlanarState World::State(int body) const {
  const btRigidBody* b = impl_->bodies[body].get();
  const btTransform& t = b->getWorldTransform();
  btScalar yaw, pitch, roll;
  t.getBasis().getEulerZYX(yaw, pitch, roll);
  const btVector3 v = b->getLinearVelocity();
  const btVector3 w = b->getAngularVelocity();
  return {t.getOrigin().x(), t.getOrigin().y(), yaw, v.x(), v.y(), w.z(), t.getOrigin().z()};
}

core::Pose3 World::FramePose(int body, double local_z) const {
  const btTransform& t = impl_->bodies[body]->getWorldTransform();
  const btVector3 p = t * btVector3(0, 0, static_cast<btScalar>(local_z));
  btScalar yaw, pitch, roll;
  t.getBasis().getEulerZYX(yaw, pitch, roll);
  return {p.x(), p.y(), p.z(), roll, pitch, yaw};
}

double World::RestHeight(int body) const { return impl_->rest_z[body]; }
double World::Penetration(int body) const { return impl_->penetration[body]; }

void World::Step(double dt) {
  for (auto& [chassis, w] : impl_->wheels) {
    w.left->setMaxMotorImpulse(static_cast<btScalar>(w.max_impulse_per_s * dt));
    w.right->setMaxMotorImpulse(static_cast<btScalar>(w.max_impulse_per_s * dt));
  }
  // Velocities before the step: a first contact's closing speed is the one the solver removes.
  std::vector<btVector3>& before = impl_->velocity_before;
  before.resize(impl_->bodies.size());
  for (std::size_t k = 0; k < before.size(); ++k) before[k] = impl_->bodies[k]->getLinearVelocity();
  impl_->world.stepSimulation(static_cast<btScalar>(dt), 0);  // exactly one fixed step
  impl_->time = static_cast<double>(++impl_->steps) * dt;     // fixed dt: no summed drift

  std::fill(impl_->penetration.begin(), impl_->penetration.end(), 0.0);
  impl_->touching.assign(impl_->bodies.size(), 0);
  const int manifolds = impl_->dispatcher.getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* pm = impl_->dispatcher.getManifoldByIndexInternal(m);
    if (pm->getNumContacts() == 0) continue;
    const auto* a = static_cast<const btCollisionObject*>(pm->getBody0());
    const auto* b = static_cast<const btCollisionObject*>(pm->getBody1());
    double depth = 0.0;
    for (int c = 0; c < pm->getNumContacts(); ++c)
      depth = std::max(depth, -static_cast<double>(pm->getContactPoint(c).getDistance()));
    for (const btCollisionObject* o : {a, b}) {  // charged to the robot (wheels: their chassis)
      if (o != impl_->floor.get()) {
        double& d = impl_->penetration[o->getUserIndex()];
        d = std::max(d, depth);
      }
    }
    if (a == impl_->floor.get() || b == impl_->floor.get()) continue;
    if (a->getUserIndex() == b->getUserIndex()) continue;  // a robot's own parts
    bool touching = false;
    double impulse = 0.0;
    btVector3 normal(0, 0, 0);
    for (int c = 0; c < pm->getNumContacts(); ++c) {
      const btManifoldPoint& pt = pm->getContactPoint(c);
      if (pt.getDistance() > 0.0) continue;
      touching = true;
      impulse += pt.getAppliedImpulse();
      normal = pt.m_normalWorldOnB;
    }
    if (!touching) continue;
    const int i = std::min(a->getUserIndex(), b->getUserIndex());
    const int j = std::max(a->getUserIndex(), b->getUserIndex());
    impl_->touching[i] = impl_->touching[j] = 1;
    const double force = impulse / dt;
    auto found = impl_->episode.find({i, j});
    if (found != impl_->episode.end() &&
        impl_->time - impl_->contacts[found->second].end < kContactEpisodeGap + dt / 2) {
      ContactEpisode& e = impl_->contacts[found->second];
      e.end = impl_->time;
      e.peak_force = std::max(e.peak_force, force);
      continue;
    }
    // The normal points from b to a: the bodies close when a moves against it relative to b.
    const btVector3 rel = before[a->getUserIndex()] - before[b->getUserIndex()];
    const double closing = std::max(0.0, -static_cast<double>(rel.dot(normal)));
    impl_->episode[{i, j}] = impl_->contacts.size();
    impl_->contacts.push_back({i, j, impl_->time - dt, impl_->time, closing, force});
  }
}

const std::vector<ContactEpisode>& World::Contacts() const { return impl_->contacts; }
bool World::Touching(int body) const {
  return body < static_cast<int>(impl_->touching.size()) && impl_->touching[body] != 0;
}
double World::time() const { return impl_->time; }

}  // namespace qocsim::physics
