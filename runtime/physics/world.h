// SPDX-License-Identifier: MIT
// A Bullet world for one simulation: a ground plane, a fixed time step, the threat bodies (balls)
// and the impulse ledger that records what the threats did to the character. One world per
// simulation and per thread: Bullet's solver keeps warm-start data and pair-cache order, so a
// fresh world is what makes a what-if bit-for-bit reproducible (engineering facts §1.7).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "runtime/anim/math.h"
#include "runtime/body/body_model.h"
#include "runtime/core/result.h"
#include "runtime/physics/ball.h"
#include "runtime/physics/bullet_memory.h"

class btBroadphaseInterface;
class btCollisionDispatcher;
class btDefaultCollisionConfiguration;
class btDiscreteDynamicsWorld;
class btRigidBody;
class btCollisionShape;

namespace flinch {

class CountingSolver;

/// What the threats did to each body segment: impulse received from threat contacts only (never
/// from the ground, never from the character itself), with the first contact.
struct ImpulseLedger {
  ImpulseLedger() { impulse.fill(Vec3::Zero()); }  // Eigen vectors do not zero themselves

  std::array<Vec3, kSegmentCount> impulse;  ///< Sum of impulses on each segment. [Units: N·s]
  bool contact = false;
  float first_contact_time = -1.0f;  ///< Seconds since the world started. [Units: s]
  Vec3 first_contact_point = Vec3::Zero();
  int first_contact_segment = -1;  ///< index_of(Segment), -1 when no contact.

  /// Magnitude of a segment's impulse. [Units: N·s]
  float magnitude(int segment) const { return impulse[static_cast<size_t>(segment)].norm(); }
  float total_magnitude() const;
};

/// Collision groups: the character does not collide with itself (its joints hold it together and
/// self contacts never count), threats collide with the character and the ground.
enum CollisionGroup : int {
  kGroupGround = 1 << 0,
  kGroupCharacter = 1 << 1,
  kGroupThreat = 1 << 2,
};

/// Solver iterations of every world at most, the bake's what-ifs included: the solver stops
/// earlier once an iteration changes the impulses by less than kSolverResidual (docs/decisions.md,
/// "Ragdoll step cost"). A body standing on its motion converges in a few; a heavy ball on a foot
/// pressed to the floor takes them all.
inline constexpr int kSolverIterations = 40;
/// The solver's stop: the sum over its constraints of the squared change of impulse in one
/// iteration. [Units: N²·s²]
inline constexpr float kSolverResidual = 1.0f;

class PhysicsWorld {
 public:
  /// `step` is the fixed time step (default 1/240 s).
  explicit PhysicsWorld(float step = 1.0f / 240.0f);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  float step_size() const { return step_; }
  float time() const { return time_; }
  btDiscreteDynamicsWorld& bullet() { return *world_; }
  /// The ground plane's static body: what a constraint holding a body to the floor attaches to
  /// (not Bullet's process-wide fixed body, which every world's thread would share).
  btRigidBody& ground() { return *ground_; }
  /// Where this world's Bullet objects live: hold a WorldArena::Scope on it while adding objects
  /// (Ragdoll::build does), or they go to the general heap.
  WorldArena& arena() { return arena_; }

  /// Adds a ball; CCD is on so that a 30 m/s throw does not pass through a forearm in one step.
  /// Returns its index. Fails on an invalid def.
  Result<int> add_threat(const ThreatDef& def);
  /// The ball leaves the simulation: it no longer moves nor touches anything here, and its
  /// index stays its own (threat_position and the ledger still name it). Once only.
  void release_threat(int threat);
  Vec3 threat_position(int threat) const;
  Vec3 threat_velocity(int threat) const;

  /// Solver iterations from the next step on (kSolverIterations unless changed). [Limit: 1..100]
  void set_solver_iterations(int iterations);
  /// Solver iterations run since the world was made, over all its steps: what its steps cost,
  /// since the solver stops when converged (the what-if's cost model, WhatIfCost, charges them).
  int64_t solver_iterations_run() const;

  /// Registers a character body so that contacts with it are booked to `segment`.
  void register_segment_body(btRigidBody* body, int segment);

  /// One fixed step; books threat contacts into the ledger.
  void step();

  const ImpulseLedger& ledger() const { return ledger_; }

 private:
  void book_contacts();

  float step_;
  float time_ = 0.0f;
  WorldArena arena_;  // first: every Bullet object below lives in it, so it goes last
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<CountingSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::unique_ptr<btCollisionShape> ground_shape_;
  std::unique_ptr<btRigidBody> ground_;
  struct Threat {
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btRigidBody> body;
  };
  std::vector<Threat> threats_;
  ImpulseLedger ledger_;
};

/// User-index tags on Bullet objects: segment bodies carry their segment index, threats and the
/// ground these values.
inline constexpr int kGroundTag = -1;
inline constexpr int kThreatTagBase = 1000;

}  // namespace flinch
