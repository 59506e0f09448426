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

float solve_leg(const Skeleton& skeleton, int side, const Vec3& ankle_target,
                const Quat& foot_world, const Quat& foot_heading, Pose& pose,
                std::span<Transform> model) {
  const LegRoles leg = leg_roles(side);
  const Quat pelvis = model[at(Role::kPelvis)].rotation;
  pose.rotations[at(leg.thigh)] = (pelvis.conjugate() * foot_heading).normalized();
  pose.rotations[at(leg.shin)] = Quat(Eigen::AngleAxisf(kSeedKneeBend, Vec3::UnitX()));
  update_model_from(skeleton, pose, index_of(leg.thigh), model);
  const TwoBoneChain chain{index_of(leg.thigh), index_of(leg.shin), index_of(leg.foot)};
  const float error =
      solve_two_bone_ik(skeleton, chain, ankle_target, foot_heading * kForward, pose, model);
  pose.rotations[at(leg.foot)] =
      (model[at(leg.shin)].rotation.conjugate() * foot_world).normalized();
  update_model_from(skeleton, pose, index_of(leg.foot), model);
  return error;
}

Quat yaw_of(const Quat& rotation) {
  const Vec3 forward = rotation * kForward;
  const float yaw = std::atan2(forward.x(), forward.z());
  return Quat(Eigen::AngleAxisf(yaw, Vec3::UnitY()));
}

}  // namespace flinch
