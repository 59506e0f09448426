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

/// The leg's length, hip to ankle (thigh plus shin bone), from the skeleton's bind offsets.
/// [Units: m]
float leg_length(const Skeleton& skeleton, int side);

/// How the knee's bending plane is chosen.
enum class KneeSeed {
  kAlongFoot,    ///< Re-seeded along the foot's heading: the knee points over the toes.
  kKeepCurrent,  ///< The pose's own knee plane is kept (a target already reached is a no-op).
};

/// Solves one leg of `pose` (canonical skeleton): with KneeSeed::kAlongFoot the thigh is seeded
/// along the foot's heading with the knee slightly bent, so that the knee bends forward over the
/// toes, with kKeepCurrent the pose's own leg is the seed; analytic two-bone
/// IK puts the ankle (the foot joint) on `ankle_target`; the foot joint's local rotation is then
/// set so that the foot has `foot_world` (model space). `foot_heading` is the foot's yaw only
/// (where its toes point), which sets the knee direction. `model` is the pose's current FK and is
/// updated from the thigh down. Returns the distance left between ankle and target (non-zero only
/// when the target is out of reach). Allocates nothing.
float solve_leg(const Skeleton& skeleton, int side, const Vec3& ankle_target,
                const Quat& foot_world, const Quat& foot_heading, Pose& pose,
                std::span<Transform> model, KneeSeed seed = KneeSeed::kAlongFoot);

/// Where a leg's knee points: the knee's offset from the hip-ankle line, unit length (model
/// space). Zero when the leg is straight.
Vec3 knee_direction(std::span<const Transform> model, int side);

/// Turns a solved leg about its hip-ankle line so that the knee points toward `pole` (model
/// space; its component along the line is ignored). Feet stay where they are; the foot joint's
/// local rotation is recomputed so the foot keeps its world rotation. Allocates nothing.
void aim_knee(const Skeleton& skeleton, int side, const Vec3& pole, Pose& pose,
              std::span<Transform> model);

/// The yaw part of a rotation (about +Y), e.g. a foot's heading from its world rotation.
Quat yaw_of(const Quat& rotation);

}  // namespace flinch
