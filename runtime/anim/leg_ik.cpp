// SPDX-License-Identifier: MIT
#include "runtime/anim/leg_ik.h"

#include <cmath>
#include <numbers>

#include "runtime/anim/ik.h"
#include "runtime/anim/skeleton.h"

namespace flinch {
namespace {

// Knee bend the IK starts each solve from, so the knee always bends forward along the foot.
constexpr float kSeedKneeBend = 5.0f * (std::numbers::pi_v<float> / 180.0f);

size_t at(Role r) { return static_cast<size_t>(index_of(r)); }

}  // namespace

LegRoles leg_roles(int side) {
  if (side == kLeftLeg) return {Role::kThighL, Role::kShinL, Role::kFootL, Role::kToeL};
  return {Role::kThighR, Role::kShinR, Role::kFootR, Role::kToeR};
}

float leg_length(const Skeleton& skeleton, int side) {
  const LegRoles leg = leg_roles(side);
  return skeleton.bind_local(index_of(leg.shin)).translation.norm() +
         skeleton.bind_local(index_of(leg.foot)).translation.norm();
}

float solve_leg(const Skeleton& skeleton, int side, const Vec3& ankle_target,
                const Quat& foot_world, const Quat& foot_heading, Pose& pose,
                std::span<Transform> model, KneeSeed seed) {
  const LegRoles leg = leg_roles(side);
  if (seed == KneeSeed::kAlongFoot) {
    const Quat pelvis = model[at(Role::kPelvis)].rotation;
    pose.rotations[at(leg.thigh)] = (pelvis.conjugate() * foot_heading).normalized();
    pose.rotations[at(leg.shin)] = Quat(Eigen::AngleAxisf(kSeedKneeBend, Vec3::UnitX()));
    update_model_from(skeleton, pose, index_of(leg.thigh), model);
  }
  const TwoBoneChain chain{index_of(leg.thigh), index_of(leg.shin), index_of(leg.foot)};
  const float error =
      solve_two_bone_ik(skeleton, chain, ankle_target, foot_heading * kForward, pose, model);
  pose.rotations[at(leg.foot)] =
      (model[at(leg.shin)].rotation.conjugate() * foot_world).normalized();
  update_model_from(skeleton, pose, index_of(leg.foot), model);
  return error;
}

Vec3 knee_direction(std::span<const Transform> model, int side) {
  const LegRoles leg = leg_roles(side);
  const Vec3 hip = model[at(leg.thigh)].translation;
  const Vec3 knee = model[at(leg.shin)].translation;
  const Vec3 ankle = model[at(leg.foot)].translation;
  const Vec3 axis = (ankle - hip).normalized();
  const Vec3 off = (knee - hip) - axis * axis.dot(knee - hip);
  const float n = off.norm();
  return n > 1e-6f ? Vec3(off / n) : Vec3::Zero();
}

void aim_knee(const Skeleton& skeleton, int side, const Vec3& pole, Pose& pose,
              std::span<Transform> model) {
  const LegRoles leg = leg_roles(side);
  const Vec3 hip = model[at(leg.thigh)].translation;
  const Vec3 axis = (model[at(leg.foot)].translation - hip).normalized();
  const Vec3 now = knee_direction(model, side);
  Vec3 wanted = pole - axis * axis.dot(pole);
  if (now.isZero() || wanted.squaredNorm() < 1e-12f) return;
  wanted.normalize();
  // Both directions are perpendicular to the axis, so this turns about it.
  const Quat turn = rotation_between(now, wanted);
  const Quat foot_world = model[at(leg.foot)].rotation;
  const Quat parent = model[static_cast<size_t>(skeleton.parent(index_of(leg.thigh)))].rotation;
  pose.rotations[at(leg.thigh)] =
      (parent.conjugate() * turn * model[at(leg.thigh)].rotation).normalized();
  update_model_from(skeleton, pose, index_of(leg.thigh), model);
  pose.rotations[at(leg.foot)] =
      (model[at(leg.shin)].rotation.conjugate() * foot_world).normalized();
  update_model_from(skeleton, pose, index_of(leg.foot), model);
}

Quat yaw_of(const Quat& rotation) {
  const Vec3 forward = rotation * kForward;
  const float yaw = std::atan2(forward.x(), forward.z());
  return Quat(Eigen::AngleAxisf(yaw, Vec3::UnitY()));
}

}  // namespace flinch
