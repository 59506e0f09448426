// SPDX-License-Identifier: MIT
// The anticipation scene: what the C ABI's world is. It holds characters (one anticipation
// controller each) and threats (balls that Flinch flies), and steps them on a fixed physics step.
//
// Threats fly as BallFlight (exactly what Bullet would integrate, floor bounces included) until
// one comes within reach of a character's capsules; that character then hands its body to a
// ragdoll in its own Bullet world, the ball moves into that world, and the ragdoll tracks the
// animation (the anticipation, or the idle) with lowered gains while the impact plays out. When
// the ball can no longer reach the body, the ball flies free again and the character crossfades
// from the ragdoll back to its animation. A private world per responding character keeps every
// response deterministic and independent of the others (and of how many characters there are),
// and idle characters own no Bullet objects at all.
//
// Everything here is in Flinch's frame (metres, seconds, +Y up, right-handed, the ground at
// y = 0); the C ABI converts the host's axes and units at its boundary.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "runtime/anim/pose.h"
#include "runtime/control/controller.h"
#include "runtime/control/scene_records.h"
#include "runtime/control/threat_broadphase.h"
#include "runtime/core/result.h"
#include "runtime/core/slot_map.h"
#include "runtime/selection/classifier.h"

namespace flinch {

struct SceneDef {
  /// The response model's step limit: a character's response runs at the scene's step.
  static constexpr FieldLimit kPhysicsStepLimit{"physics_step", ResponseModel::kStepLimit.lowest,
                                                ResponseModel::kStepLimit.highest, "s"};
  float physics_step = 1.0f / 240.0f;
  /// CPU a step() may spend verifying choices (simulating the classifier's shortlist against
  /// the throw), shared among the characters that verify; 0 turns verification off (the
  /// paper's selector). Counted in WhatIfCost's model of the reference machine, so that the
  /// same inputs make the same choices on any machine. The default serves one character a full
  /// shortlist within its reaction delay (docs/decisions.md, "Verification at run time").
  /// [Units: µs per step() call] [Default: 1000]
  static constexpr FieldLimit kVerifyBudgetLimit{"verify_budget_us", {0.0f}, {100000.0f}, "us"};
  float verify_budget_us = 1000.0f;
  /// Rules: the limits above.
  Status validate() const;
};

/// How the last step() spent its verification budget.
struct VerificationStats {
  int64_t budget = 0;  ///< This step's budget, less what the step before overran. [Units: ns]
  int64_t spent = 0;   ///< Modelled. [Units: ns]
  int served = 0;      ///< Characters verifying that got a share.
  int waiting = 0;     ///< Characters verifying that got none (they play their choice on).
};

/// Characters and threats, each in a SlotMap: an id (slot and generation) finds its object in
/// O(1) and never a later one. The C ABI wraps them in handles. Not thread-safe: one thread at a
/// time.
class Scene {
 public:
  explicit Scene(const SceneDef& def = {});
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// Adds a character standing at `placement` (its model frame in the scene: a yaw about +Y and a
  /// ground position), idling from `idle_phase` seconds into the idle clip.
  Result<SlotId> add_character(const CharacterAssets& assets, const ControllerDef& def,
                               const Transform& placement, float idle_phase = 0.0f);
  Status remove_character(SlotId id);
  bool has_character(SlotId id) const;

  /// Throws a ball into the scene; Flinch flies it, or, with flight.host_flown, the host does
  /// (update_threat). Fails on an invalid def (NaN, out of range) or host_contact without
  /// host_flown.
  Result<SlotId> spawn_threat(const ThreatDef& ball, const ThreatFlight& flight = {});

  /// A host update puts the ball on a new path when it lands this far from where Flinch flew it
  /// since the last one (a host integrator at 60 Hz parts from Flinch's by millimetres a frame).
  static constexpr float kPathChangePosition = 0.02f;  ///< [Units: m]
  static constexpr float kPathChangeVelocity = 0.1f;   ///< [Units: m/s]
  /// The host's state of a ball it flies, now (scene frame). While a character's physics holds
  /// the ball (it touches the body, Flinch's contact) the update is not applied: the ball's state
  /// then comes from that physics (threat_state). Fails for an unknown ball, one that Flinch
  /// flies, or a non-finite state.
  Status update_threat(SlotId id, const Vec3& position, const Vec3& velocity);
  /// Fails while a character's physics world holds the ball (see remove_threat_when_free).
  Status remove_threat(SlotId id);
  /// Removes the ball now, or, while a character holds it, as soon as it flies free.
  Status remove_threat_when_free(SlotId id);
  bool has_threat(SlotId id) const;
  /// Sets the ball's kind (SceneThreat::kind). A character that recognised the ball as another
  /// kind recognises it again. Fails for an unknown ball.
  Status set_threat_kind(SlotId id, uint32_t kind);
  /// The ball's downward acceleration from now on (ThreatDef::gravity: a host's own). A
  /// character that recognised it on its old path recognises it again. Fails for an unknown
  /// ball, a value outside ThreatDef::kGravityLimit, or a ball a character's physics holds (its
  /// flight there is that physics'); nothing changes then.
  Status set_threat_gravity(SlotId id, float gravity);
  /// One more kind of threat the character anticipates, with its classifier
  /// (CharacterController::add_threat_kind says what is refused).
  Status add_threat_kind(SlotId character, const ThreatKindAssets& kind);
  /// The ball's state now.
  Result<ThreatDef> threat_state(SlotId id) const;
  /// Keeps the id from naming any later ball, even once the scene retires this one, until
  /// release_threat_id: for a caller that hands the id out (the C ABI's threat handle is built
  /// from it) and must still tell it apart after the ball is gone.
  Status hold_threat_id(SlotId id);
  /// Ends hold_threat_id; the slot may be reused once the ball is gone. Does not remove the ball.
  Status release_threat_id(SlotId id);

  /// A reported hit's impulse magnitude: more than any thrown ball gives, so a host that passes a
  /// momentum or a force by mistake is told.
  static constexpr FieldLimit kReportedImpulseLimit{"impulse", {0.0f}, {1000.0f}, "N·s"};
  /// The host's own physics hit the character: `impulse` at `point` (scene frame) on the body
  /// segment of canonical joint `joint`. The character responds physically. [Limit: finite; the
  /// impulse's magnitude kReportedImpulseLimit]
  /// `threat`, when not 0, names the scene's ball that hit (a host-flown one with host_contact):
  /// the events then name it, and the character stops anticipating it.
  Status report_hit(SlotId character, Role joint, const Vec3& point, const Vec3& impulse,
                    SlotId threat = 0);

  /// A knocked-down character (SceneEvent::Type::kKnockedDown) stands again where it lies
  /// (CharacterController::get_up). Fails for an unknown character or one that is not down.
  Status get_up(SlotId character);

  /// The character's hit reactions from now on (CharacterController::set_reactions; nullptr:
  /// none). Fails for an unknown character or a library it cannot play.
  Status set_reactions(SlotId character, const Library* reactions);

  /// Largest distance of a placement from the ground plane. [Units: m]
  static constexpr float kGroundTolerance = 1e-3f;
  /// The host moves the character: its model frame in the scene now, a yaw about +Y and a point
  /// on the ground (CharacterController::set_host_placement says when it applies, and what a
  /// teleport does). Fails for an unknown character, a non-finite value, a rotation that is not
  /// unit length (1e-3) or not about +Y (1e-3), or a point more than kGroundTolerance off the
  /// ground; nothing changes then.
  Status set_character_placement(SlotId id, const Transform& placement);
  /// The host's own animation of the character now, on the canonical skeleton, in the frame of
  /// its placement. Fails for an unknown character, a pose of another joint count, or non-finite
  /// or non-unit (1e-3) values, naming the joint; nothing changes then.
  Status set_character_host_pose(SlotId id, const Pose& canonical);
  /// Only the root of the host's pose: enough while the character does not need the rotations
  /// (CharacterController::needs_host_rotations). Fails for an unknown character or a
  /// non-finite root.
  Status set_character_host_root(SlotId id, const Vec3& root_translation);
  /// True: the character follows the host's pose (set_character_host_pose, which must have come
  /// first) instead of playing its idle clip. Fails for an unknown character, or when asked to
  /// follow before any host pose.
  Status set_character_follows_host(SlotId id, bool follow);

  static constexpr FieldLimit kStepDtLimit{"dt", {0.0f}, {0.25f}, "s", true};
  /// Advances the scene by `dt` (any positive value; the physics runs at the fixed step and
  /// carries the remainder to the next call). [Limit: kStepDtLimit]
  Status step(float dt);
  float time() const { return time_; }
  /// Physics steps taken since the scene was made.
  int64_t step_count() const { return step_count_; }

  /// The character's pose now, canonical joints, in its own model frame (placement applied by
  /// the caller with character_placement).
  Result<const Pose*> character_pose(SlotId id) const;
  Result<Transform> character_placement(SlotId id) const;
  Result<ControllerState> character_state(SlotId id) const;
  const CharacterController* character(SlotId id) const;

  /// Events since the last clear_events(), oldest first.
  std::span<const SceneEvent> events() const { return events_; }
  /// Forgets the events; the queue keeps its capacity, so a game loop allocates nothing here.
  void clear_events() { events_.clear(); }
  /// events() copied, then clear_events(): for callers that keep them.
  std::vector<SceneEvent> take_events();
  size_t pending_event_count() const { return events_.size(); }

  size_t character_count() const;
  /// Classifier working memories held: one per classifier that a character uses.
  size_t classifier_scratch_count() const { return scratch_.size(); }
  size_t threat_count() const;
  const VerificationStats& last_verification() const { return verification_stats_; }

  /// A verifying character gets at least this much of a step's budget, or none: a share too
  /// small to finish a unit of work would only delay every character. [Units: ns, modelled]
  static constexpr int64_t kMinVerifyShare = 250'000;

 private:
  CharacterController* find_character(SlotId id) const;
  void fly_threats(int steps);
  void expire_threats();
  void apply_handovers(SlotId character);
  void build_broadphase(int steps);
  void share_verification_budget();
  int64_t verification_share(SlotId id) const;

  SceneDef def_;
  float time_ = 0.0f;
  float carry_ = 0.0f;
  int64_t step_count_ = 0;
  SlotMap<std::unique_ptr<CharacterController>> characters_;
  ThreatMap threats_;
  std::vector<ThreatHandover> handovers_;  // of the character being updated
  std::vector<SlotId> expired_;            // scratch of expire_threats
  ThreatBroadphase broadphase_;
  std::vector<Vec3> pelvis_;  // scratch of step: each character's pelvis, in slot order
  std::vector<SceneEvent> events_;
  // One classifier scratch per classifier in use, shared by its characters.
  ClassifierScratchPool scratch_;
  // This step's shares of the verification budget, and what the last step overran.
  std::vector<std::pair<float, SlotId>> verify_order_;
  std::vector<std::pair<SlotId, int64_t>> verify_shares_;
  int64_t verify_debt_ = 0;
  VerificationStats verification_stats_;
};

}  // namespace flinch
