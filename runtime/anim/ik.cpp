// SPDX-License-Identifier: MIT
#include "runtime/anim/ik.h"

#include <algorithm>
#include <cmath>

#include "runtime/anim/skeleton.h"

namespace flinch {
namespace {

float angle_of(const Vec3& a, const Vec3& b) {
  const float c = a.normalized().dot(b.normalized());
  return std::acos(std::clamp(c, -1.0f, 1.0f));
}

bool descends_from(const Skeleton& skeleton, int joint, int ancestor) {
  for (int j = joint; j >= 0; j = skeleton.parent(j)) {
    if (j == ancestor) return true;
  }
  return false;
}

}  // namespace

void update_model_from(const Skeleton& skeleton, const Pose& pose, int joint,
                       std::span<Transform> model) {
  for (int j = joint; j < skeleton.joint_count(); ++j) {
    if (!descends_from(skeleton, j, joint)) continue;
    const size_t jj = static_cast<size_t>(j);
    if (j == 0) {
      model[0] = {pose.rotations[0], pose.root_translation};
      continue;
    }
    const Transform& parent = model[static_cast<size_t>(skeleton.parent(j))];
    model[jj].rotation = parent.rotation * pose.rotations[jj];
    model[jj].translation = parent.apply(skeleton.bind_local(j).translation);
  }
}

float solve_two_bone_ik(const Skeleton& skeleton, const TwoBoneChain& chain, const Vec3& target,
                        const Vec3& bend_direction, Pose& pose, std::span<Transform> model) {
  const size_t ui = static_cast<size_t>(chain.upper);
  const size_t li = static_cast<size_t>(chain.lower);
  const size_t ei = static_cast<size_t>(chain.end);
  const Vec3 a = model[ui].translation;
  const Vec3 b = model[li].translation;
  const Vec3 c = model[ei].translation;
  const float upper_len = (b - a).norm();
  const float lower_len = (c - b).norm();
  // Stop 0.1 % short of straight: a fully straight hinge has no bending plane to come back from.
  const float max_reach = (upper_len + lower_len) * 0.999f;
  const float min_reach = std::abs(upper_len - lower_len) * 1.001f + 1e-5f;
  const float reach = std::clamp((target - a).norm(), min_reach, max_reach);

  // 1. Bend the hinge so that the end sits at distance `reach` from the upper joint. Rotating
  //    (c - b) about (a - b) x (c - b) by +phi opens the interior angle at the hinge by phi.
  const Vec3 to_upper = a - b;
  const Vec3 to_end = c - b;
  Vec3 hinge_axis = to_upper.cross(to_end);
  if (hinge_axis.squaredNorm() < 1e-10f * upper_len * upper_len * lower_len * lower_len) {
    hinge_axis = bend_direction.cross(to_upper);  // straight chain: bend toward bend_direction
  }
  if (hinge_axis.squaredNorm() < 1e-12f) hinge_axis = to_upper.unitOrthogonal();
  hinge_axis.normalize();
  const float current_interior = angle_of(to_upper, to_end);
  const float cos_wanted = (upper_len * upper_len + lower_len * lower_len - reach * reach) /
                           (2.0f * upper_len * lower_len);
  const float wanted_interior = std::acos(std::clamp(cos_wanted, -1.0f, 1.0f));
  const Quat bend(Eigen::AngleAxisf(wanted_interior - current_interior, hinge_axis));
  const Quat upper_global = model[ui].rotation;
  const Quat lower_global = (bend * model[li].rotation).normalized();
  pose.rotations[li] = (upper_global.conjugate() * lower_global).normalized();

  // 2. Swing the whole chain about the upper joint so the end points at the target.
  const Vec3 bent_end = b + bend * to_end;
  const Quat swing = rotation_between(bent_end - a, target - a);
  const Quat parent_global =
      chain.upper == 0 ? Quat::Identity()
                       : model[static_cast<size_t>(skeleton.parent(chain.upper))].rotation;
  pose.rotations[ui] = (parent_global.conjugate() * swing * upper_global).normalized();

  update_model_from(skeleton, pose, chain.upper, model);
  return (model[ei].translation - target).norm();
}

}  // namespace flinch
