// SPDX-License-Identifier: MIT
// The response model: every setting that a physical response's outcome (and so a what-if label)
// depends on, in one value. The bake labels its observations with one, the .fcls carries it to
// the game, and the game's responses run and score with the same one: a character is never
// trained on one physics and played with another.
#pragma once

#include "runtime/body/damage.h"
#include "runtime/core/limits.h"
#include "runtime/core/result.h"
#include "runtime/physics/ragdoll.h"
#include "runtime/response/stance.h"
#include "runtime/synthesis/transition.h"

namespace flinch {

struct ResponseModel {
  RagdollDef ragdoll;  ///< The ragdoll and how it tracks the motion.
  StanceDef stance;    ///< When a pushed body steps or falls.
  VulnerabilityTable vulnerability = VulnerabilityTable::default_ball();
  DamageSettings damage;    ///< Brawn and the effort's reference speed.
  TransitionTiming timing;  ///< How the anticipation blends in (apex_at is set per threat).
  /// Physics step; a scene's (SceneDef::physics_step) has the same limit.
  static constexpr FieldLimit kStepLimit{"step", {1.0f, 1000.0f}, {1.0f, 30.0f}, "s"};
  float step = 1.0f / 240.0f;
  /// Added to capsule radii in the contact sweep. The ragdoll folds the clavicles and the neck
  /// into fixed pivots on the chest, so its shoulders and head can sit several centimetres from
  /// where the animation has them during a shrug or a nod; 12 cm covers that and the tracking lag.
  static constexpr FieldLimit kSweepMarginLimit{"sweep_margin", {0.0f}, {0.5f}, "m"};
  float sweep_margin = 0.12f;
  /// The physics starts this long before the earliest possible contact, so that the ragdoll has
  /// settled onto the animation when the ball arrives.
  static constexpr FieldLimit kLeadTimeLimit{"lead_time", {0.0f}, {0.5f}, "s"};
  float lead_time = 0.04f;

  /// lead_time in whole physics steps.
  int lead_steps() const;
  /// Rules: the limits above; each part's own validate(); the ragdoll's servo_time within
  /// [1e-4, 1] s, root_servo and impact_gain_scale within [0, 1], root force and torque within
  /// [0, 1e6], recovery_time within [1e-3, 10] s, limit_margin_deg within [0, 90],
  /// ground_friction within [0, 10], and per joint a servo within [0, 1] and a strength within
  /// [0, 1e5] N·m; the stance's settings within the ranges its messages name; every value finite.
  Status validate() const;
};

/// The first part in which two response models' physics differ ("ragdoll", "stance", "timing",
/// "step", "sweep_margin", "lead_time"), or nullptr when they move a body the same way: they may
/// then differ only in what a hit costs (vulnerability and damage settings). One character responds
/// with one physics whatever the kind of threat (CharacterController::add_threat_kind).
const char* physics_difference(const ResponseModel& a, const ResponseModel& b);

}  // namespace flinch
