// SPDX-License-Identifier: MIT
// Leg IK of the canonical humanoid: put an ankle on a target with the foot at a given world
// rotation, the knee pointing over the toes. One implementation for every caller: clip authoring
// (planted and stepping feet), the synthesis (feet held during balance adjustment and blends).
#pragma once

#include <span>

#include "runtime/anim/humanoid.h"
#include "runtime/anim/math.h"
#include "runtime/anim/pose.h"

namespace flinch {

class Skeleton;

inline constexpr int kLeftLeg = 0;
inline constexpr int kRightLeg = 1;

struct LegRoles {
  Role thigh, shin, foot, toe;
};
LegRoles leg_roles(int side);

/// Solves one leg of `pose` (canonical skeleton): the thigh is seeded along the foot's heading
/// with the knee slightly bent, so that the knee bends forward over the toes; analytic two-bone
/// IK puts the ankle (the foot joint) on `ankle_target`; the foot joint's local rotation is then
/// set so that the foot has `foot_world` (model space). `foot_heading` is the foot's yaw only
/// (where its toes point), which sets the knee direction. `model` is the pose's current FK and is
/// updated from the thigh down. Returns the distance left between ankle and target (non-zero only
/// when the target is out of reach). Allocates nothing.
float solve_leg(const Skeleton& skeleton, int side, const Vec3& ankle_target,
                const Quat& foot_world, const Quat& foot_heading, Pose& pose,
                std::span<Transform> model);

/// The yaw part of a rotation (about +Y), e.g. a foot's heading from its world rotation.
Quat yaw_of(const Quat& rotation);

}  // namespace flinch
