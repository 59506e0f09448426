// SPDX-License-Identifier: MIT
// A ball's flight as Bullet integrates it (gravity, then position, per fixed step; floor bounces
// with the combined restitution), and the distance from a point to the body's capsules. Shared by
// the what-if fast path (which must predict exactly what the physics will do) and threat
// recognition (time to impact and target body part).
#pragma once

#include <array>
#include <span>

#include "runtime/anim/math.h"
#include "runtime/body/body_model.h"

namespace flinch {

inline constexpr float kGravity = 9.81f;
/// The floor's restitution (PhysicsWorld); Bullet multiplies it with the ball's.
inline constexpr float kGroundRestitution = 0.5f;

struct BallFlight {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  float radius = 0.1f;
  float restitution = 0.5f;

  /// One step: velocity first, then position, as Bullet's integrator; bounces off y = 0.
  /// Returns true when it bounced in this step.
  bool advance(float dt);
};

struct CapsuleDistance {
  float clearance = 1e9f;  ///< From the point to the nearest capsule's surface. [Units: m]
  Segment segment = Segment::kPelvis;
  Vec3 closest = Vec3::Zero();  ///< Nearest point on that capsule's axis.
};

/// The nearest capsule of the body in `joint_model` (model transforms of the canonical skeleton).
CapsuleDistance nearest_capsule(const BodyModel& body, std::span<const Transform> joint_model,
                                const Vec3& point);

/// A pose's capsules placed once (axis end points and radii), for sweeping many points against
/// one pose: nearest_capsule(placed, p) equals nearest_capsule(body, joint_model, p) bit for bit.
struct PlacedCapsules {
  std::array<Vec3, kSegmentCount> a, b;  ///< Axis end points. [Units: m]
  std::array<float, kSegmentCount> radius{};
};
PlacedCapsules place_capsules(const BodyModel& body, std::span<const Transform> joint_model);
CapsuleDistance nearest_capsule(const PlacedCapsules& capsules, const Vec3& point);

}  // namespace flinch
