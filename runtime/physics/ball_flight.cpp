// SPDX-License-Identifier: MIT
#include "runtime/physics/ball_flight.h"

#include <algorithm>
#include <array>

namespace flinch {

bool BallFlight::advance(float dt) {
  velocity.y() -= kGravity * dt;
  position += velocity * dt;
  if (position.y() < radius && velocity.y() < 0.0f) {
    position.y() = radius;
    velocity.y() = -velocity.y() * restitution * kGroundRestitution;
    return true;
  }
  return false;
}

CapsuleDistance nearest_capsule(const BodyModel& body, std::span<const Transform> joint_model,
                                const Vec3& p) {
  std::array<Transform, kSegmentCount> frames;
  segment_transforms(body, joint_model, frames);
  CapsuleDistance best;
  for (Segment s : all_segments()) {
    const Capsule& c = body.segment(s).capsule;
    const Transform& f = frames[static_cast<size_t>(index_of(s))];
    const Vec3 a = f.apply(Vec3(0.0f, -c.half_length, 0.0f));
    const Vec3 b = f.apply(Vec3(0.0f, c.half_length, 0.0f));
    const Vec3 ab = b - a;
    const float t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-9f), 0.0f, 1.0f);
    const Vec3 q = a + t * ab;
    const float d = (p - q).norm() - c.radius;
    if (d < best.clearance) best = {d, s, q};
  }
  return best;
}

}  // namespace flinch
