// SPDX-License-Identifier: MIT
#include "runtime/physics/world.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>

namespace flinch {
namespace {

btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 from_bt(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }

}  // namespace

float ImpulseLedger::total_magnitude() const {
  float sum = 0.0f;
  for (const Vec3& j : impulse) sum += j.norm();
  return sum;
}

namespace {

// Bullet's default pools hold 4,096 manifolds and 4,096 collision algorithms, and allocating them
// was most of the cost of building a world. One ragdoll and a few balls need far fewer; past the
// pool Bullet falls back to the heap, so this is a cost, not a limit.
btDefaultCollisionConstructionInfo small_pools() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 64;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 64;
  return info;
}

}  // namespace

// Bullet's solver, counting the iterations it runs. It stops when converged, so a step costs
// what its iterations cost: a few for a body standing on its motion, all 40 for a heavy ball on a
// planted foot. Bullet keeps no count of its own.
class CountingSolver final : public btSequentialImpulseConstraintSolver {
 public:
  btScalar solveSingleIteration(int iteration, btCollisionObject** bodies, int body_count,
                                btPersistentManifold** manifolds, int manifold_count,
                                btTypedConstraint** constraints, int constraint_count,
                                const btContactSolverInfo& info, btIDebugDraw* debug) override {
    ++iterations_run;
    return btSequentialImpulseConstraintSolver::solveSingleIteration(
        iteration, bodies, body_count, manifolds, manifold_count, constraints, constraint_count,
        info, debug);
  }

  int64_t iterations_run = 0;
};

PhysicsWorld::PhysicsWorld(float step) : step_(step) {
  WorldArena::install_hook();
  WorldArena::Scope scope(arena_);
  config_ = std::make_unique<btDefaultCollisionConfiguration>(small_pools());
  dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<CountingSolver>();
  world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                     solver_.get(), config_.get());
  world_->setGravity(btVector3(0, -9.81f, 0));
  world_->getDispatchInfo().m_deterministicOverlappingPairs = true;
  // Iterated until converged rather than a fixed count: a fixed 14 left the hardest steps (a
  // body landing on a foot, a heavy ball on a planted one) unconverged, so welded feet slid and
  // sank, while the easy ones, most steps, paid for 14 they did not need (docs/decisions.md).
  world_->getSolverInfo().m_numIterations = kSolverIterations;
  world_->getSolverInfo().m_leastSquaresResidualThreshold = kSolverResidual;
  // Every penetration is resolved by split impulse (Bullet's default does so only past 4 cm), so
  // pushing bodies apart never shows as a contact impulse: the ledger holds momentum exchange only.
  world_->getSolverInfo().m_splitImpulse = true;
  world_->getSolverInfo().m_splitImpulsePenetrationThreshold = 0.0f;
  ground_shape_ = std::make_unique<btStaticPlaneShape>(btVector3(0, 1, 0), 0);
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, ground_shape_.get());
  info.m_friction = 0.9f;
  info.m_restitution = 0.5f;
  ground_ = std::make_unique<btRigidBody>(info);
  ground_->setUserIndex(kGroundTag);
  world_->addRigidBody(ground_.get(), kGroupGround, kGroupCharacter | kGroupThreat);
}

PhysicsWorld::~PhysicsWorld() {
  for (Threat& t : threats_) {
    if (t.body->isInWorld()) world_->removeRigidBody(t.body.get());  // not a released one
  }
  world_->removeRigidBody(ground_.get());
  // Character bodies and constraints are removed by their owner (Ragdoll) before this runs.
}

Result<int> PhysicsWorld::add_threat(const ThreatDef& def) {
  if (Status s = def.validate(); !s.ok()) return s.error();
  WorldArena::Scope scope(arena_);
  Threat t;
  t.shape = std::make_unique<btSphereShape>(def.radius);
  btVector3 inertia(0, 0, 0);
  t.shape->calculateLocalInertia(def.mass, inertia);
  btRigidBody::btRigidBodyConstructionInfo info(def.mass, nullptr, t.shape.get(), inertia);
  info.m_startWorldTransform.setIdentity();
  info.m_startWorldTransform.setOrigin(bt(def.position));
  info.m_restitution = def.restitution;
  info.m_friction = 0.5f;
  t.body = std::make_unique<btRigidBody>(info);
  t.body->setLinearVelocity(bt(def.velocity));
  t.body->setActivationState(DISABLE_DEACTIVATION);
  t.body->setCcdMotionThreshold(def.radius);
  t.body->setCcdSweptSphereRadius(0.9f * def.radius);
  const int index = static_cast<int>(threats_.size());
  t.body->setUserIndex(kThreatTagBase + index);
  world_->addRigidBody(t.body.get(), kGroupThreat, kGroupGround | kGroupCharacter);
  // The ball's own gravity (BallFlight's), not the world's, which pulls the ragdoll.
  t.body->setFlags(t.body->getFlags() | BT_DISABLE_WORLD_GRAVITY);
  t.body->setGravity(btVector3(0, -def.gravity, 0));
  threats_.push_back(std::move(t));
  return index;
}

void PhysicsWorld::release_threat(int threat) {
  WorldArena::Scope scope(arena_);
  btRigidBody* body = threats_[static_cast<size_t>(threat)].body.get();
  if (body->isInWorld()) world_->removeRigidBody(body);
}

Vec3 PhysicsWorld::threat_position(int threat) const {
  return from_bt(threats_[static_cast<size_t>(threat)].body->getWorldTransform().getOrigin());
}

Vec3 PhysicsWorld::threat_velocity(int threat) const {
  return from_bt(threats_[static_cast<size_t>(threat)].body->getLinearVelocity());
}

void PhysicsWorld::set_solver_iterations(int iterations) {
  world_->getSolverInfo().m_numIterations = std::clamp(iterations, 1, 100);
}

void PhysicsWorld::register_segment_body(btRigidBody* body, int segment) {
  body->setUserIndex(segment);
}

int64_t PhysicsWorld::solver_iterations_run() const { return solver_->iterations_run; }

void PhysicsWorld::step() {
  WorldArena::Scope scope(arena_);
  // Exactly one internal step: with substeps the manifolds would hold only the last one's
  // impulses (engineering facts §1.5).
  world_->stepSimulation(step_, 0, step_);
  time_ += step_;
  book_contacts();
}

void PhysicsWorld::book_contacts() {
  btDispatcher* dispatcher = world_->getDispatcher();
  const int manifolds = dispatcher->getNumManifolds();
  for (int i = 0; i < manifolds; ++i) {
    btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    const int tag0 = m->getBody0()->getUserIndex();
    const int tag1 = m->getBody1()->getUserIndex();
    // Only a threat against a character segment counts.
    const bool threat0 = tag0 >= kThreatTagBase, threat1 = tag1 >= kThreatTagBase;
    const bool segment0 = tag0 >= 0 && tag0 < kSegmentCount;
    const bool segment1 = tag1 >= 0 && tag1 < kSegmentCount;
    if (!((threat0 && segment1) || (threat1 && segment0))) continue;
    const int segment = segment0 ? tag0 : tag1;
    for (int p = 0; p < m->getNumContacts(); ++p) {
      const btManifoldPoint& pt = m->getContactPoint(p);
      // Impulse on body0; the segment gets it when it is body0, the opposite otherwise.
      const btVector3 on_body0 = pt.m_normalWorldOnB * pt.getAppliedImpulse() +
                                 pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                 pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
      const Vec3 on_segment = segment0 ? from_bt(on_body0) : Vec3(-from_bt(on_body0));
      if (on_segment.squaredNorm() <= 0.0f) continue;
      ledger_.impulse[static_cast<size_t>(segment)] += on_segment;
      if (!ledger_.contact) {
        ledger_.contact = true;
        ledger_.first_contact_time = time_;
        ledger_.first_contact_point =
            from_bt(segment0 ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
        ledger_.first_contact_segment = segment;
      }
    }
  }
}

}  // namespace flinch
