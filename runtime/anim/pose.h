// SPDX-License-Identifier: MIT
// A pose: one local rotation per joint plus the root's translation in the character's space.
#pragma once

#include <span>

#include "runtime/anim/math.h"
#include "runtime/core/containers.h"

namespace flinch {

class Skeleton;

struct Pose {
  Vec3 root_translation = Vec3::Zero();  ///< Position of joint 0 (the pelvis). [Units: m]
  Vector<Quat> rotations;                ///< Local rotation of each joint in its parent.

  explicit Pose(std::pmr::memory_resource* memory = default_resource()) : rotations(memory) {}
  Pose(int joint_count, std::pmr::memory_resource* memory = default_resource())
      : rotations(static_cast<size_t>(joint_count), Quat::Identity(), memory) {}

  int joint_count() const { return static_cast<int>(rotations.size()); }
};

/// The skeleton's bind pose as a Pose.
Pose bind_pose(const Skeleton& skeleton);

/// Forward kinematics: model-space (character-space) transform of every joint. The root's
/// translation comes from the pose, every other joint's from its bind offset. `out` must hold
/// skeleton.joint_count() transforms. Allocates nothing.
void local_to_model(const Skeleton& skeleton, const Pose& pose, std::span<Transform> out);

/// Per-joint shortest-path slerp of rotations and lerp of the root: out = a·(1-t) + b·t.
/// a, b and out must have the same joint count; out may alias a or b.
void blend_poses(const Pose& a, const Pose& b, float t, Pose& out);

/// Ease-in/ease-out weight: 0 at u <= 0, 1 at u >= 1, with zero slope *and* zero curvature at
/// both ends (the quintic "smootherstep" 6u^5 - 15u^4 + 10u^3). A cubic smoothstep has zero slope
/// too, but its acceleration jumps at the ends: a blend starting or ending with it kicks every
/// joint that the two motions place differently.
inline float ease_in_out(float u) {
  if (u <= 0.0f) return 0.0f;
  if (u >= 1.0f) return 1.0f;
  return u * u * u * (u * (6.0f * u - 15.0f) + 10.0f);
}

}  // namespace flinch
