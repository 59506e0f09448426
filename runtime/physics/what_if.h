// SPDX-License-Identifier: MIT
// What-if simulation (paper, "Implementation"): one threat against one candidate response — a
// library clip played through the real synthesis, or "keep idling" — tracked by the ragdoll in a
// fresh Bullet world, scored by the damage metric. The bake labels its training data with it and
// the evaluation compares choices with it. Deterministic: the same inputs give a bit-identical
// ledger, on any thread; simulate() shares nothing mutable, so many threads may call it at once
// with the same context.
//
// The fast path sweeps the ball's flight (gravity and ground bounces included) against the
// synthesised motion's capsules with a margin before touching Bullet: no possible contact means
// no physics at all, and otherwise the physics starts only shortly before the earliest possible
// contact.
#pragma once

#include <array>
#include <vector>

#include "runtime/anim/library.h"
#include "runtime/body/damage.h"
#include "runtime/physics/ragdoll.h"
#include "runtime/physics/world.h"
#include "runtime/synthesis/transition.h"

namespace flinch {

/// Everything a what-if needs that does not change between scenarios. Build once, share.
struct WhatIfContext {
  const Library* library = nullptr;
  const BodyModel* body = nullptr;
  RagdollDef ragdoll;
  VulnerabilityTable vulnerability = VulnerabilityTable::default_ball();
  DamageSettings damage;
  TransitionTiming timing;
  float step = 1.0f / 240.0f;  ///< Physics step. [Units: s]
  /// clip_work of every library clip, index by clip (filled by make_what_if_context).
  std::vector<std::array<float, kSegmentCount>> clip_work;
  /// Bounds how far the pelvis of any what-if motion gets from where it starts: the library's
  /// largest pelvis excursion within a clip, plus slack for the alignment, the balance offset and
  /// the blend (filled by make_what_if_context). The sweep skips synthesising a frame while the
  /// ball is farther than this plus the body's reach from the start. [Units: m] [Default: 2, safe
  /// for any library; make_what_if_context measures a tighter one]
  float pelvis_travel = 2.0f;

  SynthesisRig rig() const { return {&library->skeleton(), body}; }
};

/// Builds the context for `library` (computes every clip's work). Fails on a library without an
/// idle or a body model that does not match.
Result<WhatIfContext> make_what_if_context(const Library& library, const BodyModel& body);

struct Scenario {
  ThreatDef ball;             ///< The threat at t = 0 (its state when recognised).
  float start_phase = 0.0f;   ///< Where in the idle the character is at t = 0. [Units: s]
  float impact_time = -1.0f;  ///< Predicted time to impact, for retiming (< 0: none). [Units: s]
  float duration = 1.5f;      ///< Simulated time. [Units: s] [Limit: 0.05..10]
};

/// A candidate response: a library clip, or keep idling.
struct Candidate {
  int clip = -1;  ///< Library clip index; kKeepIdling for the idle.
  static constexpr int kKeepIdling = -1;
};

struct WhatIfOptions {
  bool fast_path = true;
  /// Added to capsule radii in the sweep. The ragdoll folds the clavicles and the neck into fixed
  /// pivots on the chest, so its shoulders and head can sit several centimetres from where the
  /// animation has them during a shrug or a nod; 12 cm covers that and the tracking lag.
  float sweep_margin = 0.12f;  ///< [Units: m]
  float lead_time = 0.04f;     ///< Physics starts this long before the earliest contact. [Units: s]
};

struct WhatIfResult {
  ImpulseLedger ledger;
  std::array<float, kSegmentCount> impulse{};  ///< |I_i| per segment. [Units: N·s]
  std::array<float, kSegmentCount>
      work{};                  ///< W_i the candidate costs (0 to keep idling). [Units: J]
  float damage = 0.0f;         ///< Eq. 1: impact and effort.
  float impact_damage = 0.0f;  ///< The impact part alone, sum (1 - h) v_i |I_i|.
  bool contact = false;
  int contact_segment = -1;
  float contact_time = -1.0f;  ///< Since t = 0. [Units: s]
  bool simulated = false;      ///< False when the fast path proved there is no contact.
  float physics_start = 0.0f;  ///< Where the physics started. [Units: s]
  int physics_steps = 0;
  /// Where the time went (CPU seconds of this call), for the bake's per-stage report.
  struct StageTimes {
    double synthesis_s = 0.0;  ///< Transition plan and every evaluated frame with its FK.
    double sweep_s = 0.0;      ///< The fast path's capsule tests.
    double physics_s = 0.0;    ///< Bullet: world and ragdoll build, tracking, steps.
  } times;
};

/// Runs one what-if. Fails on an invalid scenario or candidate (naming it).
Result<WhatIfResult> simulate(const WhatIfContext& context, const Scenario& scenario,
                              const Candidate& candidate, const WhatIfOptions& options = {});

}  // namespace flinch
