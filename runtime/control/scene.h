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

#include "runtime/anim/library.h"
#include "runtime/anim/pose.h"
#include "runtime/body/body_model.h"
#include "runtime/body/damage.h"
#include "runtime/core/result.h"
#include "runtime/physics/ragdoll.h"
#include "runtime/physics/what_if.h"
#include "runtime/physics/world.h"
#include "runtime/selection/classifier.h"
#include "runtime/synthesis/transition.h"

namespace flinch {

/// How a character anticipates. The last four fields are the paper's remedies for characters that
/// react "super-humanly": all seeded, so a run is deterministic.
struct ControllerDef {
  /// A threat is recognised once its predicted time to impact is below this. [Units: s]
  /// [Limit: 0.05..5]
  float recognition_horizon_s = 1.6f;
  /// Threats that pass farther than this from the body are not acted on. [Units: m] [Limit: 0..2]
  float miss_tolerance_m = 0.25f;
  /// From recognition to the choice and the start of the anticipation. [Units: s] [Limit: 0..1]
  float reaction_delay_s = 0.08f;
  /// Probability that the choice is a random clip of the target region instead of the
  /// classifier's. [Limit: 0..1]
  float selection_noise = 0.0f;
  /// Probability of not anticipating a threat at all (the character still responds to the hit).
  /// [Limit: 0..1]
  float failure_rate = 0.0f;
  uint64_t seed = 1;
  /// False: the character never anticipates, and only responds physically (a baseline).
  bool anticipate = true;
  /// The ragdoll keeps the body this long after the last threat contact. [Units: s] [Limit: 0..3]
  float response_hold_s = 0.35f;
  /// Crossfade from the ragdoll's pose back to the animation. [Units: s] [Limit: 0.02..2]
  float return_blend_s = 0.25f;
  /// Crossfade when a more urgent threat re-plans an anticipation. [Units: s] [Limit: 0.02..1]
  float replan_blend_s = 0.15f;
  /// Once the threat is over, the anticipation holds this long past its apex before the
  /// character transitions back to the idle. [Units: s] [Limit: 0..3]
  float apex_hold_s = 0.15f;
  /// Solver iterations while a response settles: no held ball can touch the body any more and
  /// settle_after_s passed since the last contact. The bake never simulates this phase (a what-if
  /// stops once no contact is possible), so it can be cheaper than the impact, which always runs
  /// the bake's kSolverIterations. [Limit: 1..kSolverIterations]
  int settle_solver_iterations = 6;
  /// [Units: s] [Limit: 0..1]
  float settle_after_s = 0.05f;

  Status validate() const;
};

/// What a character is made of; shared by every character using the same library and classifier.
/// The library, body model and classifier must outlive every character built on them.
struct CharacterAssets {
  const Library* library = nullptr;
  const BodyModel* body = nullptr;
  const Classifier* classifier = nullptr;  ///< Labels: library clip indices, -1 = keep idling.
  /// Clip work, ragdoll, vulnerability and damage settings, timing: the same that the bake used.
  const WhatIfContext* what_if = nullptr;

  Status validate() const;
};

enum class ControllerState : uint8_t { kIdle, kAnticipate, kRespond, kRecover };
const char* to_string(ControllerState s);

struct SceneEvent {
  enum class Type : uint8_t {
    kAnticipationStarted,  ///< clip (library index), threat, time.
    kContact,              ///< A response ended: segment first touched, impulse, damage, threat.
    kRecovered,            ///< Back to the idle.
    kHostHit,              ///< The host reported a hit (its own physics); a response starts.
    /// The choice was made (after the reaction delay): the predicted target segment and point,
    /// and the clip chosen, -1 when the character keeps idling (the classifier's choice, or an
    /// occasional failure). A kAnticipationStarted with the same fields follows for a clip.
    kThreatRecognised,
  };
  Type type = Type::kAnticipationStarted;
  uint32_t character = 0;  ///< Scene character id.
  uint32_t threat = 0;     ///< Scene threat id (0 for host hits).
  /// Scene time of the event; for kContact, of the first contact (the event itself comes when
  /// the response ends, with the whole impulse). [Units: s]
  float time = 0.0f;
  int clip = -1;           ///< kAnticipationStarted: the clip chosen.
  /// kContact and kHostHit: the body segment touched first; kAnticipationStarted: the one the
  /// threat is predicted to hit (the recognised target).
  int segment = -1;
  /// kContact, kHostHit: first contact point; kAnticipationStarted: the ball's predicted centre
  /// at the contact. Scene frame. [Units: m]
  Vec3 point = Vec3::Zero();
  Vec3 impulse = Vec3::Zero();  ///< kContact: total threat impulse on the body. [Units: N·s]
  float damage = 0.0f;          ///< kContact: paper eq. 1 with the clip's effort.
};

struct SceneDef {
  float physics_step = 1.0f / 240.0f;  ///< [Units: s] [Limit: 1/1000..1/30]
  Status validate() const;
};

class CharacterController;

/// A ball as the scene keeps it: its state now (scene frame) and who holds it.
struct SceneThreat {
  uint32_t id = 0;
  ThreatDef ball;
  uint32_t holder = 0;  ///< Character whose physics world flies it now; 0 = the scene flies it.
  float age = 0.0f;     ///< [Units: s]
  bool leaving = false;  ///< Removed while held: it leaves once it flies free.
};

/// Characters and threats. Ids are small integers stable for an object's life; the C ABI wraps
/// them in generation-checked handles. Not thread-safe: one thread at a time.
class Scene {
 public:
  explicit Scene(const SceneDef& def = {});
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// Adds a character standing at `placement` (its model frame in the scene: a yaw about +Y and a
  /// ground position), idling from `idle_phase` seconds into the idle clip.
  Result<uint32_t> add_character(const CharacterAssets& assets, const ControllerDef& def,
                                 const Transform& placement, float idle_phase = 0.0f);
  Status remove_character(uint32_t id);
  bool has_character(uint32_t id) const;

  /// Throws a ball into the scene; Flinch flies it. Fails on an invalid def (NaN, out of range).
  Result<uint32_t> spawn_threat(const ThreatDef& ball);
  /// Fails while a character's physics world holds the ball (see remove_threat_when_free).
  Status remove_threat(uint32_t id);
  /// Removes the ball now, or, while a character holds it, as soon as it flies free.
  Status remove_threat_when_free(uint32_t id);
  bool has_threat(uint32_t id) const;
  /// The ball's state now.
  Result<ThreatDef> threat_state(uint32_t id) const;

  /// The host's own physics hit the character: `impulse` at `point` (scene frame) on the body
  /// segment of canonical joint `joint`. The character responds physically.
  Status report_hit(uint32_t character, Role joint, const Vec3& point, const Vec3& impulse);

  /// Advances the scene by `dt` (any positive value; the physics runs at the fixed step and
  /// carries the remainder to the next call). [Units: s] [Limit: 0 < dt <= 0.25]
  Status step(float dt);
  float time() const { return time_; }

  /// The character's pose now, canonical joints, in its own model frame (placement applied by
  /// the caller with character_placement).
  Result<const Pose*> character_pose(uint32_t id) const;
  Result<Transform> character_placement(uint32_t id) const;
  Result<ControllerState> character_state(uint32_t id) const;
  const CharacterController* character(uint32_t id) const;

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

 private:
  CharacterController* find_character(uint32_t id) const;
  SceneThreat* find_threat(uint32_t id);
  const SceneThreat* find_threat(uint32_t id) const;
  void fly_threats(int steps);
  void expire_threats();
  ClassifierScratch& scratch_for(const Classifier* classifier);

  SceneDef def_;
  float time_ = 0.0f;
  float carry_ = 0.0f;
  uint64_t step_count_ = 0;
  // Slots: a character's id is its slot and the slot's generation (see scene.cpp).
  std::vector<std::unique_ptr<CharacterController>> characters_;  // null = free slot
  std::vector<uint32_t> character_generations_;
  std::vector<uint8_t> threat_alive_;
  std::vector<uint32_t> threat_generations_;
  std::vector<SceneThreat> live_threats_;  // in spawn order
  std::vector<SceneEvent> events_;
  // One classifier scratch per classifier in use, shared by its characters.
  std::vector<std::pair<const Classifier*, std::unique_ptr<ClassifierScratch>>> scratch_;
};

}  // namespace flinch
