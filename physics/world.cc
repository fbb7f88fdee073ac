#include "physics/world.h"

#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <set>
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
  std::vector<std::unique_ptr<btBoxShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motions;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::set<std::pair<int, int>> touching;  // robot pairs in contact after the last step
  bool robot_contacts;
};

World::World(bool robot_contacts) : impl_(std::make_unique<Impl>()) {
  impl_->robot_contacts = robot_contacts;
  impl_->world.setGravity(btVector3(0, 0, -9.81));
  impl_->world.getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;  // reproducible
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, &impl_->floor_shape);
  impl_->floor = std::make_unique<btRigidBody>(info);
  impl_->floor->setFriction(1.0);
  impl_->world.addRigidBody(impl_->floor.get(), kFloorGroup, kRobotGroup);
}

World::~World() {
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
  body->setAngularFactor(btVector3(0, 0, 1));        // stays upright: planar AGV
  const int mask = kFloorGroup | (impl_->robot_contacts ? kRobotGroup : 0);
  impl_->world.addRigidBody(body.get(), kRobotGroup, mask);
  body->setUserIndex(static_cast<int>(impl_->bodies.size()));
  impl_->shapes.push_back(std::move(shape));
  impl_->motions.push_back(std::move(motion));
  impl_->bodies.push_back(std::move(body));
  return static_cast<int>(impl_->bodies.size()) - 1;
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
  return {t.getOrigin().x(), t.getOrigin().y(), yaw, v.x(), v.y(), w.z()};
}

void World::Step(double dt) {
  impl_->world.stepSimulation(static_cast<btScalar>(dt), 0);  // exactly one fixed step
  std::set<std::pair<int, int>> now;
  const int manifolds = impl_->dispatcher.getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* pm = impl_->dispatcher.getManifoldByIndexInternal(m);
    if (pm->getNumContacts() == 0) continue;
    const auto* a = static_cast<const btCollisionObject*>(pm->getBody0());
    const auto* b = static_cast<const btCollisionObject*>(pm->getBody1());
    if (a == impl_->floor.get() || b == impl_->floor.get()) continue;
    bool touching = false;
    for (int c = 0; c < pm->getNumContacts(); ++c) touching |= pm->getContactPoint(c).getDistance() <= 0.0;
    if (!touching) continue;
    const int i = a->getUserIndex(), j = b->getUserIndex();
    now.insert({std::min(i, j), std::max(i, j)});
  }
  new_contacts_ = 0;
  for (const auto& pair : now) new_contacts_ += impl_->touching.count(pair) == 0;
  total_contacts_ += new_contacts_;
  impl_->touching = std::move(now);
}

}  // namespace qocsim::physics
