// SPDX-License-Identifier: MIT
#include "runtime/synthesis/transition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "runtime/anim/leg_ik.h"

namespace flinch {
namespace {

size_t at(Role r) { return static_cast<size_t>(index_of(r)); }

// A foot counts as lifted by the example once its ankle is this far above where it started.
constexpr float kLiftThreshold = 0.01f;
// A stepping foot spends the first and last fifth of its swing rising and setting down with no
// horizontal travel, so that it is clear of the floor (sole above the 1 cm contact height) while
// it moves: it is placed, not slid.
constexpr float kStepLead = 0.2f;
// Fraction of the blend a step takes.
constexpr float kStepEnd = 0.8f;
// Peak pelvis speed of a weight shift: quick voluntary weight shifts move the pelvis at about
// 0.3-0.5 m/s (the upper end of the limits-of-stability tests' movement velocities); the quintic
// ease peaks at 1.875 times its mean speed.
constexpr float kMaxShiftSpeed = 0.5f;
constexpr float kEasePeakSpeed = 1.875f;
// A swinging foot lands through the weight shift no faster than this on average. [Units: m/s]
constexpr float kLandingSpeed = 0.8f;
// A swinging foot that finishes its step into the example's stance travels there no faster than
// this on average (a walking swing foot moves at about twice the walking speed). [Units: m/s]
constexpr float kSwingSpeed = 2.0f;
// ... and it steps, rather than pivots on the floor, when it has to turn by more than this.
constexpr float kStepTurn = 5.0f * std::numbers::pi_v<float> / 180.0f;

Status fail(const std::string& what) { return Error{ErrorCode::kInvalidArgument, what}; }

bool finite(float v) { return std::isfinite(v); }

Vec3 lerp(const Vec3& a, const Vec3& b, float w) { return a + w * (b - a); }

// Samples a playback at output time t (clip time = start + scale * t) into `pose`, placed in the
// model frame, and computes its FK.
void sample_playback(const Skeleton& skeleton, const ClipPlayback& p, float t, Pose& pose,
                     std::span<Transform> model) {
  p.clip->sample(p.clip_time(t), pose);
  pose.root_translation = p.placement.apply(pose.root_translation);
  pose.rotations[0] = (p.placement.rotation * pose.rotations[0]).normalized();
  local_to_model(skeleton, pose, model);
}

FootTarget foot_of(std::span<const Transform> model, int side) {
  const Transform& f = model[at(leg_roles(side).foot)];
  return {f.translation, f.rotation};
}

// The middle of a foot, halfway from the ankle to the toe joint (`toe_local`: the toe's offset
// in the foot's frame).
Vec3 mid_foot(const FootTarget& foot, const Vec3& toe_local) {
  return foot.ankle + foot.rotation * (0.5f * toe_local);
}

using Vec2f = Eigen::Vector2f;
Vec2f ground(const Vec3& p) { return Vec2f(p.x(), p.z()); }

}  // namespace

Status TransitionTiming::validate() const {
  const float values[] = {balance_time,   blend_time,     balance_fraction, apex_at,
                          min_time_scale, max_time_scale, step_threshold_m, step_lift_m};
  for (float v : values) {
    if (!finite(v)) return fail("transition timing: a value is not finite");
  }
  if (balance_time < 0.0f || balance_time > 1.0f) {
    return fail("transition timing: balance_time must be within [0, 1] s");
  }
  if (blend_time < 0.02f || blend_time > 2.0f) {
    return fail("transition timing: blend_time must be within [0.02, 2] s");
  }
  if (balance_fraction < 0.0f || balance_fraction > 1.0f) {
    return fail("transition timing: balance_fraction must be within [0, 1]");
  }
  if (min_time_scale < 0.25f || min_time_scale > 1.0f || max_time_scale < 1.0f ||
      max_time_scale > 4.0f) {
    return fail("transition timing: time scale bounds must be within [0.25, 1] and [1, 4]");
  }
  if (step_threshold_m < 0.0f || step_lift_m < 0.0f || step_lift_m > 0.3f) {
    return fail("transition timing: step_threshold_m >= 0 and step_lift_m within [0, 0.3] m");
  }
  return {};
}

SynthesisScratch::SynthesisScratch(int joint_count)
    : source(joint_count),
      example(joint_count),
      source_model(static_cast<size_t>(joint_count)),
      example_model(static_cast<size_t>(joint_count)),
      model(static_cast<size_t>(joint_count)) {}

SupportChoice choose_support_foot(const SynthesisRig& rig, const Clip& example) {
  Pose pose(rig.skeleton->joint_count());
  std::vector<Transform> model(static_cast<size_t>(rig.skeleton->joint_count()));
  return choose_support_foot(rig, example, pose, model);
}

SupportChoice choose_support_foot(const SynthesisRig& rig, const Clip& example, Pose& pose,
                                  std::span<Transform> model) {
  const Skeleton& skeleton = *rig.skeleton;
  const float apex =
      example.tags().apex_time > 0.0f ? example.tags().apex_time : example.duration();
  const int last = std::clamp(static_cast<int>(std::ceil(apex * example.frame_rate())), 0,
                              example.frame_count() - 1);
  std::array<float, 2> start_height{};
  std::array<bool, 2> lifted{false, false};
  double right_share = 0.0;
  for (int f = 0; f <= last; ++f) {
    example.frame_pose(f, pose);
    local_to_model(skeleton, pose, model);
    const Vec3 left = model[at(Role::kFootL)].translation;
    const Vec3 right = model[at(Role::kFootR)].translation;
    for (int side = 0; side < 2; ++side) {
      const float h = (side == kLeftLeg ? left : right).y();
      if (f == 0) start_height[static_cast<size_t>(side)] = h;
      if (h > start_height[static_cast<size_t>(side)] + kLiftThreshold) {
        lifted[static_cast<size_t>(side)] = true;
      }
    }
    // Share of the weight on the right foot: where the COM lies between the ankles.
    const Vec2f across = ground(right) - ground(left);
    const Vec2f com = ground(center_of_mass(*rig.body, model));
    const float s =
        across.squaredNorm() > 1e-8f
            ? std::clamp((com - ground(left)).dot(across) / across.squaredNorm(), 0.0f, 1.0f)
            : 0.5f;
    right_share += static_cast<double>(s);
  }
  right_share /= static_cast<double>(last + 1);
  SupportChoice choice;
  if (lifted[0] != lifted[1]) {
    choice.side = lifted[0] ? kRightLeg : kLeftLeg;
    choice.lifts_other = true;
  } else {
    choice.side = right_share > 0.5 ? kRightLeg : kLeftLeg;
  }
  const float share = static_cast<float>(right_share);
  choice.weight_fraction = choice.side == kRightLeg ? share : 1.0f - share;
  return choice;
}

Result<Transition> Transition::plan(const SynthesisRig& rig, const ClipPlayback& from,
                                    const Clip& example, float example_start,
                                    const TransitionTiming& timing, SynthesisScratch& scratch,
                                    int planted_side) {
  if (Status s = timing.validate(); !s.ok()) return s.error();
  if (rig.skeleton == nullptr || rig.body == nullptr || from.clip == nullptr) {
    return Error{ErrorCode::kInvalidArgument,
                 "transition: the rig and the source clip are required"};
  }
  const int joints = rig.skeleton->joint_count();
  if (from.clip->joint_count() != joints || example.joint_count() != joints) {
    return Error{ErrorCode::kInvalidArgument,
                 "transition: clip '" + std::string(example.name()) + "' or the source clip '" +
                     std::string(from.clip->name()) + "' does not animate the rig's skeleton"};
  }
  if (!finite(example_start) || example_start < 0.0f || example_start > example.duration()) {
    return Error{ErrorCode::kInvalidArgument, "transition: example start time is outside clip '" +
                                                  std::string(example.name()) + "'"};
  }
  if (!finite(from.start_time) || !finite(from.time_scale) || from.time_scale <= 0.0f ||
      !is_finite(from.placement.translation) || !is_finite(from.placement.rotation)) {
    return Error{ErrorCode::kInvalidArgument, "transition: the source playback is not finite"};
  }

  Transition tr;
  tr.rig_ = rig;
  tr.source_ = from;
  tr.timing_ = timing;
  tr.support_ = choose_support_foot(rig, example, scratch.example, scratch.example_model);
  const bool example_lifts_planted =
      tr.support_.lifts_other && planted_side == 1 - tr.support_.side;
  if ((planted_side == kLeftLeg || planted_side == kRightLeg) && planted_side != tr.support_.side &&
      !example_lifts_planted) {
    // The swinging foot cannot carry the weight: the example stands on the planted one.
    tr.support_.side = planted_side;
    tr.support_.weight_fraction = 1.0f - tr.support_.weight_fraction;
  }
  const int support = tr.support_.side;
  const int other = 1 - support;
  // Standing on the planted foot of a walk, the other foot is in its swing: it carries on from
  // where the source moves it through the weight shift and lands where the example stands it
  // (unless the example lifts it). Landing where the walk would carry it held the feet a stride
  // apart, wider than any example's stance: the legs could not reach both with the pelvis
  // moving over the support foot, and the body sank.
  tr.swinging_other_ = planted_side == support;
  const bool lands_in_stance = tr.swinging_other_ && !tr.support_.lifts_other;

  // The feet are pinned where the source has them at the start: the transition holds them there
  // (the source's own foot jitter, say of motion capture, does not reach the output).
  const Skeleton& skeleton = *rig.skeleton;
  sample_playback(skeleton, from, 0.0f, scratch.source, scratch.source_model);
  for (int side = 0; side < 2; ++side) {
    tr.pinned_feet_[static_cast<size_t>(side)] = foot_of(scratch.source_model, side);
  }

  // Alignment: the example's support foot onto the pinned one, position and heading, so that
  // the support foot does not move or turn at all.
  ClipPlayback aligned{&example, example_start, 1.0f, Transform::identity()};
  sample_playback(skeleton, aligned, 0.0f, scratch.example, scratch.example_model);
  const FootTarget& pinned = tr.pinned_feet_[static_cast<size_t>(support)];
  const FootTarget example_foot = foot_of(scratch.example_model, support);
  const Quat facing =
      (yaw_of(pinned.rotation) * yaw_of(example_foot.rotation).conjugate()).normalized();
  // Positions match at the middle of the foot, between ankle and toe (see mid_foot).
  const Vec3 toe_local = skeleton.bind_local(index_of(leg_roles(support).toe)).translation;
  Vec3 offset = mid_foot(pinned, toe_local) - facing * mid_foot(example_foot, toe_local);
  offset.y() = 0.0f;  // both stand on the same floor
  aligned.placement = Transform{facing, offset};

  // Does the other foot have to step to where the example wants it (place or heading)?
  const FootTarget& other_now = tr.pinned_feet_[static_cast<size_t>(other)];
  const FootTarget other_foot = foot_of(scratch.example_model, other);
  const Vec3 wanted = aligned.placement.apply(other_foot.ankle);
  const Quat wanted_rotation = facing * other_foot.rotation;
  tr.steps_other_ =
      !lands_in_stance &&
      ((ground(wanted) - ground(other_now.ankle)).norm() > timing.step_threshold_m ||
       yaw_of(wanted_rotation).angularDistance(yaw_of(other_now.rotation)) > kStepTurn);

  // Balance, solved on the source where the blend starts: the centre of mass toward the middle
  // of the support foot (between ankle and toe). All the way (balance_fraction) when the other
  // foot is about to leave the floor, by the example's lift or our step; otherwise as far as the
  // example itself loads the support foot (none for an even stance), so that a two-footed
  // example does not start with a needless sway.
  sample_playback(skeleton, from, timing.balance_time, scratch.source, scratch.source_model);
  const bool frees_other = tr.support_.lifts_other || tr.steps_other_;
  const float share = std::clamp(2.0f * tr.support_.weight_fraction - 1.0f, 0.0f, 1.0f);
  const float fraction = timing.balance_fraction * (frees_other ? 1.0f : share);
  const Vec3 com = center_of_mass(*rig.body, scratch.source_model);
  const Vec3 foot_middle = 0.5f * (scratch.source_model[at(leg_roles(support).foot)].translation +
                                   scratch.source_model[at(leg_roles(support).toe)].translation);
  const Vec2f goal = ground(com) + fraction * (ground(foot_middle) - ground(com));
  Pose& balanced = scratch.example;  // the example's pose is not needed any more
  balanced = scratch.source;
  tr.balance_ = balance_pelvis(skeleton, *rig.body, tr.pinned_feet_, goal, balanced, scratch.model,
                               scratch.balance);
  // A weight shift takes the time its distance needs at a human pelvis speed (the ease's peak
  // speed is 1.875 times its mean), never less than the configured time.
  const float shift = tr.balance_.pelvis_offset.norm();
  tr.timing_.balance_time = std::max(timing.balance_time, kEasePeakSpeed * shift / kMaxShiftSpeed);
  if (tr.swinging_other_) {
    // The swinging foot comes down where the source carries it, on the planted foot's floor and
    // with its tilt, by the end of the weight shift, which lasts as long as the landing needs.
    const FootTarget& planted = tr.pinned_feet_[static_cast<size_t>(support)];
    FootTarget swing_start = tr.pinned_feet_[static_cast<size_t>(other)];
    const float drop = std::max(swing_start.ankle.y() - planted.ankle.y(), 0.0f);
    tr.timing_.balance_time = std::max(tr.timing_.balance_time, drop / kLandingSpeed);
    FootTarget landed{wanted, wanted_rotation};
    if (lands_in_stance) {
      const float travel = (ground(wanted) - ground(swing_start.ankle)).norm();
      tr.timing_.balance_time = std::max(tr.timing_.balance_time, travel / kSwingSpeed);
    } else {
      sample_playback(skeleton, from, tr.timing_.balance_time, scratch.source,
                      scratch.source_model);
      landed = foot_of(scratch.source_model, other);
      landed.ankle.y() = planted.ankle.y();
      landed.rotation =
          (yaw_of(landed.rotation) * yaw_of(planted.rotation).conjugate() * planted.rotation)
              .normalized();
    }
    tr.pinned_feet_[static_cast<size_t>(other)] = landed;
  }

  // Retiming: the apex at timing.apex_at, within the bounds.
  aligned.time_scale = 1.0f;
  const float apex = example.tags().apex_time;
  if (timing.apex_at >= 0.0f && apex > example_start) {
    const float available = std::max(timing.apex_at - tr.timing_.balance_time, 1e-3f);
    aligned.time_scale = std::clamp((apex - example_start) / available, timing.min_time_scale,
                                    timing.max_time_scale);
  }
  tr.target_ = aligned;
  return tr;
}

void Transition::source_pose(float t, SynthesisScratch& s) const {
  sample_playback(*rig_.skeleton, source_, t, s.source, s.source_model);
}

void Transition::example_pose(float t, SynthesisScratch& s) const {
  sample_playback(*rig_.skeleton, target_, t - timing_.balance_time, s.example, s.example_model);
}

void Transition::evaluate(float t, SynthesisScratch& s, Pose& out) const {
  const Skeleton& skeleton = *rig_.skeleton;
  if (t >= blend_end()) {
    example_pose(t, s);
    out = s.example;
    return;
  }
  if (t < timing_.balance_time) {
    // Weight shift: the source with its pelvis easing over the support foot, feet held.
    source_pose(t, s);
    out = s.source;
    out.root_translation += ease_in_out(t / timing_.balance_time) * balance_.pelvis_offset;
    const std::array<Vec3, 2> poles{knee_direction(s.source_model, kLeftLeg),
                                    knee_direction(s.source_model, kRightLeg)};
    std::array<FootTarget, 2> feet = pinned_feet_;
    if (swinging_other_) {
      // From where the source swings it to where it lands (see plan()).
      const auto other = static_cast<size_t>(1 - support_.side);
      const FootTarget swing = foot_of(s.source_model, 1 - support_.side);
      const float w = ease_in_out(t / timing_.balance_time);
      feet[other] = {lerp(swing.ankle, pinned_feet_[other].ankle, w),
                     slerp_shortest(swing.rotation, pinned_feet_[other].rotation, w)};
    }
    hold_feet(skeleton, feet, out, s.model, &poles);
    return;
  }
  blend(t, s, out);
}

void Transition::blend(float t, SynthesisScratch& s, Pose& out) const {
  const Skeleton& skeleton = *rig_.skeleton;
  source_pose(t, s);
  example_pose(t, s);
  const float u = (t - timing_.balance_time) / timing_.blend_time;
  const float w = ease_in_out(u);
  const int support = support_.side;
  const int other = 1 - support;
  const size_t foot_s = at(leg_roles(support).foot);
  const size_t foot_o = at(leg_roles(other).foot);

  const size_t n = s.source.rotations.size();
  for (size_t j = 0; j < n; ++j) {
    out.rotations[j] = slerp_shortest(s.source.rotations[j], s.example.rotations[j], w);
  }

  // The support foot is the fixed root of the blend: pinned where it stood, moving only if the
  // example moves it; the pelvis is placed from it.
  const FootTarget& pinned = pinned_feet_[static_cast<size_t>(support)];
  std::array<FootTarget, 2> feet;
  // The foot turns about its middle: when the two motions hold the foot at different pitches (a
  // captured foot is rarely exactly level), turning about the ankle would swing the toes along the
  // floor, turning about the middle moves ankle and toes by half as much each.
  const Vec3 toe_local = skeleton.bind_local(index_of(leg_roles(support).toe)).translation;
  const FootTarget example_support{s.example_model[foot_s].translation,
                                   s.example_model[foot_s].rotation};
  const Quat support_rotation = slerp_shortest(pinned.rotation, example_support.rotation, w);
  const Vec3 middle = lerp(mid_foot(pinned, toe_local), mid_foot(example_support, toe_local), w);
  feet[static_cast<size_t>(support)] = {middle - support_rotation * (0.5f * toe_local),
                                        support_rotation};
  const Vec3 source_rel = s.source_model[0].translation + balance_.pelvis_offset - pinned.ankle;
  const Vec3 example_rel = s.example_model[0].translation - s.example_model[foot_s].translation;
  out.root_translation =
      feet[static_cast<size_t>(support)].ankle + lerp(source_rel, example_rel, w);

  // The other foot: on the floor, sliding into place when the difference is tiny, stepping
  // otherwise; lifted only when the example lifts it.
  const FootTarget& other_pinned = pinned_feet_[static_cast<size_t>(other)];
  const Vec3 from = other_pinned.ankle;
  const Vec3 to = s.example_model[foot_o].translation;
  Vec3 ankle = lerp(from, to, w);
  if (steps_other_) {
    // The step is over a little before the blend: the foot is down and still while the body
    // finishes, and it lands with zero speed (a standing leg is nearly straight, so a foot still
    // coming down at the last moment would swing the knee fast).
    const float p = std::clamp(u / kStepEnd, 0.0f, 1.0f);
    const float travel = ease_in_out((p - kStepLead) / (1.0f - 2.0f * kStepLead));
    const float rise = std::sin(std::numbers::pi_v<float> * p);
    ankle.x() = from.x() + travel * (to.x() - from.x());
    ankle.z() = from.z() + travel * (to.z() - from.z());
    ankle.y() += timing_.step_lift_m * rise * rise;
  }
  feet[static_cast<size_t>(other)] = {
      ankle, slerp_shortest(other_pinned.rotation, s.example_model[foot_o].rotation, w)};
  // Knees point between where the two motions point them: the minimal swing of the IK alone
  // can spin a knee quickly about the hip-ankle line when the blended leg is far from its target.
  std::array<Vec3, 2> poles;
  for (int side = 0; side < 2; ++side) {
    const Vec3 a = knee_direction(s.source_model, side);
    const Vec3 b = knee_direction(s.example_model, side);
    const Vec3 pole = lerp(a, b, w);
    poles[static_cast<size_t>(side)] = pole.squaredNorm() > 1e-8f ? pole : b;
  }
  hold_feet(skeleton, feet, out, s.model, &poles);
}

ClipPlayback Transition::example_playback_at(float t) const {
  ClipPlayback p = target_;
  p.start_time = target_.clip_time(t - timing_.balance_time);
  return p;
}

float Transition::apex_time() const {
  return timing_.balance_time +
         (target_.clip->tags().apex_time - target_.start_time) / target_.time_scale;
}

float Transition::end_time() const {
  if (target_.clip->looping()) return std::numeric_limits<float>::infinity();
  return timing_.balance_time +
         (target_.clip->duration() - target_.start_time) / target_.time_scale;
}

void naive_blend(const SynthesisRig& rig, const ClipPlayback& from, const Clip& example,
                 float example_start, const TransitionTiming& timing, float t, SynthesisScratch& s,
                 Pose& out) {
  const Skeleton& skeleton = *rig.skeleton;
  // Root alignment at t = 0: the example's pelvis onto the source's (ground position, facing).
  sample_playback(skeleton, from, 0.0f, s.source, s.source_model);
  ClipPlayback raw{&example, example_start, 1.0f, Transform::identity()};
  sample_playback(skeleton, raw, 0.0f, s.example, s.example_model);
  const Quat facing =
      yaw_of(s.source_model[0].rotation) * yaw_of(s.example_model[0].rotation).conjugate();
  Vec3 offset = s.source_model[0].translation - facing * s.example_model[0].translation;
  offset.y() = 0.0f;
  raw.placement = Transform{facing.normalized(), offset};

  sample_playback(skeleton, from, t, s.source, s.source_model);
  sample_playback(skeleton, raw, t, s.example, s.example_model);
  blend_poses(s.source, s.example, ease_in_out(t / timing.blend_time), out);
}

void sample_playback(const ClipPlayback& playback, float t, Pose& out) {
  playback.clip->sample(playback.clip_time(t), out);
  out.root_translation = playback.placement.apply(out.root_translation);
  out.rotations[0] = (playback.placement.rotation * out.rotations[0]).normalized();
}

}  // namespace flinch
