// SPDX-License-Identifier: MIT
#include "runtime/body/capsule_distance.h"

#include <algorithm>

namespace flinch {

PlacedCapsules place_capsules(const BodyModel& body, std::span<const Transform> joint_model) {
  std::array<Transform, kSegmentCount> frames;
  segment_transforms(body, joint_model, frames);
  PlacedCapsules placed;
  for (Segment s : all_segments()) {
    const size_t i = static_cast<size_t>(index_of(s));
    const Capsule& c = body.segment(s).capsule;
    placed.a[i] = frames[i].apply(Vec3(0.0f, -c.half_length, 0.0f));
    placed.b[i] = frames[i].apply(Vec3(0.0f, c.half_length, 0.0f));
    placed.radius[i] = c.radius;
  }
  placed.root = joint_model[0].translation;
  return placed;
}

CapsuleDistance nearest_capsule(const PlacedCapsules& capsules, const Vec3& p) {
  CapsuleDistance best;
  for (Segment s : all_segments()) {
    const size_t i = static_cast<size_t>(index_of(s));
    const Vec3& a = capsules.a[i];
    const Vec3 ab = capsules.b[i] - a;
    const float t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-9f), 0.0f, 1.0f);
    const Vec3 q = a + t * ab;
    const float d = (p - q).norm() - capsules.radius[i];
    if (d < best.clearance) best = {d, s, q};
  }
  return best;
}

CapsuleDistance nearest_capsule(const BodyModel& body, std::span<const Transform> joint_model,
                                const Vec3& p) {
  return nearest_capsule(place_capsules(body, joint_model), p);
}

}  // namespace flinch
