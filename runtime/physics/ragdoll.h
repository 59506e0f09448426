// SPDX-License-Identifier: MIT
// The ragdoll: one rigid body per body-model segment (16 capsules, de Leva masses and inertias),
// Generic6DofSpring2 ball joints limited by the range-of-motion table, and a tracking controller
// in the style of Zordan & Hodgins 2002 that follows a kinematic pose stream (the synthesis) with
// per-joint gains and lowers them on impact, ramping them back.
//
// The controller works at the velocity level, as impulses: for every joint, the angular impulse
// pair (+J on the child, -J on the parent: internal, momentum-conserving) that would bring the
// relative angular velocity to the target's plus a correction of the angle error over
// `servo_time`, computed with the exact effective inertia of the two bodies and scaled by the
// joint's gain (0..1) and capped by its strength. Unlike explicit PD torques, which blow up at
// the stiffness tracking needs (engineering facts §1.4), this is stable for any gain <= 1. The
// root (pelvis) is held the same way with an external impulse on the whole body's mass and
// inertia; the tracked body is gravity-compensated because the synthesis keeps it balanced by
// construction. The hold stands for what the feet do against the ground, so it is no stronger
// than their friction and holds only while a foot is planted: planted feet are pinned where they
// stand, a hit pushes the body by its impulse, and the stance (runtime/response/stance.h) decides
// when the body steps or falls (knock_down: passive, under gravity). See docs/decisions.md.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <vector>

#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "runtime/body/body_model.h"
#include "runtime/core/result.h"
#include "runtime/physics/world.h"

class btRigidBody;
class btCompoundShape;
class btCapsuleShape;
class btGeneric6DofSpring2Constraint;

namespace flinch {

struct JointGain {
  float servo = 0.5f;    ///< Fraction of the velocity error removed per step. [Limit: 0..1]
  float strength = 300;  ///< Largest torque the joint produces. [Units: N·m]
  bool operator==(const JointGain&) const = default;
};

struct RagdollDef {
  float servo_time = 2.0f / 240.0f;  ///< Angle errors are corrected over this time. [Units: s]
  float root_servo = 0.5f;           ///< Root hold, like JointGain::servo.
  float root_force = 4000.0f;        ///< Largest hold force on the root. [Units: N]
  float root_torque = 1500.0f;       ///< Largest hold torque on the root. [Units: N·m]
  /// The pushable body (issue 19): the hold below is limited by the ground, planted feet are
  /// welded and a stance steps or fells the body (runtime/response/stance.h). Off, the root is
  /// held in place whatever hits it, as classifiers before it were labelled (a version 2
  /// `.fcls` reads with it off) (docs/decisions.md, "The pushable body").
  bool pushable = true;
  /// With `pushable`, the hold pushes the body the way its feet can push against the ground: its
  /// horizontal force
  /// is at most this friction coefficient times the body's weight, and it holds nothing while no
  /// foot stands on the floor (foot_on_ground). A hit therefore moves the centre of mass by its
  /// impulse over the body's mass, and only the ground's friction takes that back.
  float ground_friction = 0.9f;
  /// On a threat contact every gain is multiplied by this, then ramps back to 1 over
  /// recovery_time: the body gives under the hit and then takes its motion up again.
  float impact_gain_scale = 0.1f;
  float recovery_time = 0.35f;  ///< [Units: s]
  float limit_margin_deg = 15.0f;
  bool joint_limits = true;  ///< Off only to measure what the limits cost.  ///< Joint limits =
                             ///< range of motion widened by this. [Units: deg]
  /// Per segment (index_of(Segment)), the gain of the joint to its parent; the pelvis entry is
  /// unused (the root has its own). Defaults after the proportions of Zordan & Hodgins' gains.
  std::array<JointGain, kSegmentCount> joints = default_joint_gains();

  static std::array<JointGain, kSegmentCount> default_joint_gains();
  bool operator==(const RagdollDef&) const = default;
};

/// The segment a segment hangs from (the pelvis: itself).
Segment parent_segment(Segment s);

class Ragdoll {
 public:
  /// Builds the ragdoll in `world` at the pose `joint_model` (model transforms of the canonical
  /// skeleton) moving as from `previous` one world step earlier. Fails on a non-canonical skeleton
  /// or non-finite transforms.
  static Result<std::unique_ptr<Ragdoll>> build(PhysicsWorld& world, const Skeleton& skeleton,
                                                const BodyModel& body, const RagdollDef& def,
                                                std::span<const Transform> joint_model,
                                                std::span<const Transform> previous);
  ~Ragdoll();
  Ragdoll(const Ragdoll&) = delete;
  Ragdoll& operator=(const Ragdoll&) = delete;

  /// Applies the tracking impulses toward the target pose (model transforms) for the next step;
  /// call once before each PhysicsWorld::step(). Velocities come from the previous target.
  void track(std::span<const Transform> target_joint_model);

  /// Scales every gain by `scale` now; it ramps back to 1 over recovery_time. The world's ledger
  /// is watched by track(): a new threat contact triggers this with impact_gain_scale.
  void soften(float scale);
  float gain_scale() const { return gain_scale_; }

  /// An impulse from outside Flinch (the host's own physics) at `point` (world) on segment `s`,
  /// applied now; the gains soften as on a threat contact. [Units: N·s, m]
  void apply_impulse(Segment s, const Vec3& point, const Vec3& impulse);

  /// The ragdoll's pose as canonical joint rotations: each segment's joint follows its body, and
  /// the joints no body carries (spine, neck, clavicles, toes) keep their pose relative to their
  /// parent from `target_joint_model` (the pose last tracked, model transforms). `out` holds the
  /// skeleton's joints. Allocates nothing.
  void read_pose(const Skeleton& skeleton, std::span<const Transform> target_joint_model,
                 Pose& out) const;

  /// Current world transform of a segment's body frame (COM, principal axes).
  Transform body_transform(Segment s) const;
  /// The threats' impulse on a segment so far (the world's ledger). [Units: N·s]
  float threat_impulse(Segment s) const;
  /// Current velocity of a segment's centre of mass. [Units: m/s]
  Vec3 body_velocity(Segment s) const;
  /// The same for the target last tracked.
  const Transform& target_transform(Segment s) const {
    return target_[static_cast<size_t>(index_of(s))];
  }
  /// Angle between the body's and the target's rotation relative to the parent. [Units: rad]
  float joint_error(Segment s) const;
  /// Distance between the two bodies' copies of a joint's pivot. [Units: m]
  float joint_gap(Segment s) const;
  /// Pins a foot's body where it is now, as it is turned (a planted foot: welded to the floor),
  /// or lets it go. The hold spends its force only while a foot stands on the floor (pinned, or
  /// touching it). No-op once knocked down.
  void pin_foot(int side, bool pinned);
  bool foot_pinned(int side) const { return pins_[static_cast<size_t>(side)] != nullptr; }
  /// Whether a foot stands on the floor: pinned, or its sole within 2 cm of it.
  bool foot_on_ground(int side) const;
  /// Whether the motion tracked has a foot on the floor (its sole within 2 cm of it): false in
  /// the air of an authored hop.
  bool motion_on_ground() const;
  /// Where a pinned foot is held (world). [Units: m]
  Vec3 foot_pin(int side) const;
  /// The body falls: every gain goes to zero and stays there, the root is no longer held, the feet
  /// are let go and gravity acts on every body. Irreversible: a fallen ragdoll stays down.
  void knock_down();
  /// A pushable body: lifts every body that the step left below the floor back onto it and
  /// stops it sinking further; call after each PhysicsWorld::step(). No-op for a held body.
  void keep_above_floor();
  /// A pushable body: puts every pinned foot back where and as it was pinned and stops it; call
  /// after each PhysicsWorld::step(), before keep_above_floor(). No-op for a held body.
  void keep_planted_feet();
  bool knocked_down() const { return knocked_down_; }

  /// Largest body angular speed. [Units: rad/s]
  float max_angular_speed() const;
  /// Largest body linear speed. [Units: m/s]
  float max_linear_speed() const;
  /// The whole body's mass. [Units: kg]
  float mass() const;
  /// Velocity of the whole body's centre of mass: its momentum over its mass. [Units: m/s]
  Vec3 com_velocity() const;
  /// The whole body's centre of mass (world). [Units: m]
  Vec3 com() const;
  bool finite() const;

 private:
  Ragdoll(PhysicsWorld& world, const BodyModel& body, const RagdollDef& def);
  void servo_joint(size_t child, float scale);
  void servo_root(float scale);

  PhysicsWorld& world_;
  const BodyModel& body_model_;
  RagdollDef def_;
  std::array<std::unique_ptr<btCompoundShape>, kSegmentCount> shapes_;
  std::array<std::unique_ptr<btCapsuleShape>, kSegmentCount> capsules_;
  std::array<std::unique_ptr<btRigidBody>, kSegmentCount> bodies_;
  std::array<std::unique_ptr<btGeneric6DofSpring2Constraint>, kSegmentCount> joints_;
  std::array<std::unique_ptr<btGeneric6DofSpring2Constraint>, 2> pins_;  // planted feet, by side
  std::array<Vec3, kSegmentCount> pivot_in_parent_{};  // the joint, in the parent body frame
  std::array<Vec3, kSegmentCount> pivot_in_child_{};   // the joint, in the child body frame
  std::array<Transform, kSegmentCount> target_{};
  std::array<Transform, kSegmentCount> previous_target_{};
  float gain_scale_ = 1.0f;
  bool saw_contact_ = false;
  bool knocked_down_ = false;
};

}  // namespace flinch
