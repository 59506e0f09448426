// SPDX-License-Identifier: MIT
// The distance from a point to the body's capsules in a pose: what the threat sweep asks at every
// step of a ball's flight.
#pragma once

#include <array>
#include <span>

#include "runtime/anim/math.h"
#include "runtime/body/body_model.h"

namespace flinch {

struct CapsuleDistance {
  float clearance = 1e9f;  ///< From the point to the nearest capsule's surface. [Units: m]
  Segment segment = Segment::kPelvis;
  Vec3 closest = Vec3::Zero();  ///< Nearest point on that capsule's axis.
};

/// A pose's capsules placed once (axis end points and radii), for sweeping many points against
/// one pose: nearest_capsule(placed, p) equals nearest_capsule(body, joint_model, p) bit for bit.
struct PlacedCapsules {
  std::array<Vec3, kSegmentCount> a, b;  ///< Axis end points. [Units: m]
  std::array<float, kSegmentCount> radius{};
  Vec3 root = Vec3::Zero();  ///< The root joint (the pelvis) of the pose. [Units: m]
};
PlacedCapsules place_capsules(const BodyModel& body, std::span<const Transform> joint_model);
CapsuleDistance nearest_capsule(const PlacedCapsules& capsules, const Vec3& point);

/// The nearest capsule of the body in `joint_model` (model transforms of the canonical skeleton).
CapsuleDistance nearest_capsule(const BodyModel& body, std::span<const Transform> joint_model,
                                const Vec3& point);

}  // namespace flinch
