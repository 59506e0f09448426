// SPDX-License-Identifier: MIT
// Interpolation synthesis (paper, "Balance Adjustment"): the transition from the motion a
// character follows now into an example clip, without foot sliding.
//
//   0 .. balance_time         the source keeps playing while the pelvis eases over the support
//                             foot (balance_pelvis), both feet held by leg IK;
//   balance_time .. + blend   the example, aligned at the support foot (position and facing),
//                             is blended in: joint rotations slerped with an ease-in/ease-out
//                             weight, the pelvis placed from the pinned support foot, its balance
//                             offset fading so the centre of mass returns to the example's path,
//                             the other foot kept on the ground by IK (or stepped, when the
//                             example wants it elsewhere) unless the example lifts it;
//   after                     the aligned example, untouched.
//
// The same function serves the game and the bake's what-if simulations: a Transition is a pure
// function of (source, example, timing), and evaluate() is a pure function of time, so a bake
// reproduces bit for bit what the game will play.
#pragma once

#include <array>
#include <span>

#include "runtime/anim/clip.h"
#include "runtime/anim/math.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "runtime/body/body_model.h"
#include "runtime/core/result.h"
#include "runtime/synthesis/balance.h"

namespace flinch {

/// What a transition needs to know of the character: its canonical skeleton and body model.
/// Immutable and shareable between threads.
struct SynthesisRig {
  const Skeleton* skeleton = nullptr;
  const BodyModel* body = nullptr;
};

/// A clip being played: the character's current motion (the idle, a guard stance, the previous
/// example) or the example to go into. The clip's own frame is placed in the character's model
/// frame by `placement` (a yaw and a ground translation).
struct ClipPlayback {
  const Clip* clip = nullptr;
  float start_time = 0.0f;  ///< Clip time at the transition start. [Units: s]
  float time_scale = 1.0f;  ///< Clip seconds per output second.
  Transform placement;      ///< Clip frame to model frame.

  float clip_time(float t) const { return start_time + time_scale * t; }
};

/// The playback's pose `t` seconds after its start: the clip sampled at clip_time(t), its root
/// placed by `placement`.
void sample_playback(const ClipPlayback& playback, float t, Pose& out);

struct TransitionTiming {
  float balance_time = 0.10f;  ///< Weight shift before the blend. [Units: s] [Limit: 0..1]
  float blend_time =
      0.25f;  ///< Ease-in/ease-out blend into the example. [Units: s] [Limit: 0.02..2]
  /// How far the centre of mass moves from where it is toward the middle of the support foot.
  float balance_fraction = 0.85f;  ///< [Limit: 0..1]
  /// Retiming: when >= 0, the example plays faster or slower (within the bounds) so that its apex
  /// falls at this many seconds after the transition start. < 0: natural speed. [Units: s]
  float apex_at = -1.0f;
  float min_time_scale = 0.8f;  ///< [Limit: 0.25..1]
  float max_time_scale = 1.3f;  ///< [Limit: 1..4]
  /// The non-support foot steps (lifts, moves, lands) instead of sliding when the example wants
  /// it further than this from where it stands. [Units: m]
  float step_threshold_m = 0.01f;
  float step_lift_m = 0.04f;  ///< Clearance of such a step. [Units: m]

  /// Rules: the limits above; finite values.
  Status validate() const;
  bool operator==(const TransitionTiming&) const = default;
};

/// Which foot an example stands on: the one carrying more weight up to its apex, never one it
/// lifts before then.
struct SupportChoice {
  int side = 0;                  ///< kLeftLeg or kRightLeg.
  float weight_fraction = 0.5f;  ///< Mean share of the weight on that foot up to the apex.
  bool lifts_other = false;      ///< The example lifts the other foot before its apex.
};
/// `pose` and `model` (joint_count transforms) are working memory, so that planning allocates
/// nothing; the short form makes its own.
SupportChoice choose_support_foot(const SynthesisRig& rig, const Clip& example, Pose& pose,
                                  std::span<Transform> model);
SupportChoice choose_support_foot(const SynthesisRig& rig, const Clip& example);

/// Poses and FK arrays a transition works in. One per character (or per thread); evaluate()
/// allocates nothing once it exists.
struct SynthesisScratch {
  explicit SynthesisScratch(int joint_count);
  Pose source, example;
  std::vector<Transform> source_model, example_model, model;
  BalanceSolver balance;
};

class Transition {
 public:
  /// Plans the transition from `from` (at its start_time) into `example` started at
  /// `example_start` seconds of its own time. Computes the support foot, the balance offset
  /// (L-BFGS), the alignment and the retiming. Fails on an invalid timing or a rig / clip
  /// mismatch, naming it.
  /// `planted_side`: when the source stands on one foot only (kLeftLeg or kRightLeg: a captured
  /// walk, the other foot swinging), the example is aligned on that foot, unless the example
  /// itself lifts it; -1 (both feet down) leaves the choice to the example.
  static Result<Transition> plan(const SynthesisRig& rig, const ClipPlayback& from,
                                 const Clip& example, float example_start,
                                 const TransitionTiming& timing, SynthesisScratch& scratch,
                                 int planted_side = -1);

  /// The synthesised pose `t` seconds after the transition start (model frame), written to
  /// `out` (joint_count rotations). Deterministic; allocates nothing.
  void evaluate(float t, SynthesisScratch& scratch, Pose& out) const;

  /// The example as it plays after the blend (aligned and retimed): a source for the next
  /// transition (for instance back to the idle).
  ClipPlayback example_playback_at(float t) const;

  const SupportChoice& support() const { return support_; }
  const BalanceResult& balance() const { return balance_; }
  const Transform& alignment() const { return target_.placement; }
  float time_scale() const { return target_.time_scale; }
  float blend_start() const { return timing_.balance_time; }
  float blend_end() const { return timing_.balance_time + timing_.blend_time; }
  /// Output time at which the example reaches its apex.
  float apex_time() const;
  /// Output time at which the example ends (its last frame; loops never end: +inf).
  float end_time() const;
  bool steps_other_foot() const { return steps_other_; }

 private:
  Transition() = default;

  void source_pose(float t, SynthesisScratch& s) const;
  void example_pose(float t, SynthesisScratch& s) const;
  void blend(float t, SynthesisScratch& s, Pose& out) const;

  SynthesisRig rig_;
  ClipPlayback source_;
  ClipPlayback target_;
  TransitionTiming timing_;
  SupportChoice support_;
  BalanceResult balance_;
  // The source's feet at the transition start (model frame), where the transition holds them.
  std::array<FootTarget, 2> pinned_feet_{};
  bool steps_other_ = false;
  bool swinging_other_ = false;  ///< The other foot swings through the weight shift (planted_side).
};

/// The naive blend the paper improves on, for comparison: the example aligned at the source's
/// pelvis (position and facing), root and joints slerped with the same EIEO weight over
/// blend_time from t = 0, no balance step and no IK.
void naive_blend(const SynthesisRig& rig, const ClipPlayback& from, const Clip& example,
                 float example_start, const TransitionTiming& timing, float t,
                 SynthesisScratch& scratch, Pose& out);

}  // namespace flinch
