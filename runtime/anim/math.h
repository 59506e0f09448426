// SPDX-License-Identifier: MIT
// The few math types the runtime shares. Flinch's frame: metres, right-handed, +Y up, the
// character faces +Z at rest, so its left is +X.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace flinch {

using Vec3 = Eigen::Vector3f;
using Quat = Eigen::Quaternionf;

inline const Vec3 kUp{0.0f, 1.0f, 0.0f};
inline const Vec3 kForward{0.0f, 0.0f, 1.0f};
// The character's left (+X). Named kAxisLeft, not kLeft, so that it never shadows
// Direction::kLeft (clip_tags.h) under -Wshadow.
inline const Vec3 kAxisLeft{1.0f, 0.0f, 0.0f};

/// A rigid transform: rotate, then translate.
struct Transform {
  Quat rotation = Quat::Identity();
  Vec3 translation = Vec3::Zero();

  static Transform identity() { return {}; }
  Vec3 apply(const Vec3& p) const { return rotation * p + translation; }
  Transform operator*(const Transform& child) const {
    return {(rotation * child.rotation).normalized(), rotation * child.translation + translation};
  }
  Transform inverse() const {
    const Quat inv = rotation.conjugate();
    return {inv, -(inv * translation)};
  }
};

/// q or -q, whichever is closer to `reference`, so that interpolation takes the short way.
inline Quat same_hemisphere(const Quat& q, const Quat& reference) {
  return q.dot(reference) < 0.0f ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

/// Shortest-path slerp; t in [0, 1].
inline Quat slerp_shortest(const Quat& a, const Quat& b, float t) {
  return a.slerp(t, same_hemisphere(b, a)).normalized();
}

/// Normalised lerp on the short way: for the small angles between a clip's neighbouring frames it
/// is slerp to within 1e-4 rad (the default library's worst is 8.6e-5 rad over key steps of up to
/// 0.28 rad, clip_tests) at a fraction of the cost: no acos, no sines. ozz-animation samples its
/// keys the same way. Wide blends (a transition, a pose blend) keep slerp, whose even angular speed
/// they need.
inline Quat nlerp_shortest(const Quat& a, const Quat& b, float t) {
  const Quat near_b = same_hemisphere(b, a);
  return Quat(a.coeffs() + t * (near_b.coeffs() - a.coeffs())).normalized();
}

inline bool is_finite(const Vec3& v) { return v.allFinite(); }
inline bool is_finite(const Quat& q) { return q.coeffs().allFinite(); }

/// q made unit length, leaving it bit-for-bit alone when it already is (to float precision), so
/// that building an object from its own saved data reproduces the same bytes: renormalising an
/// already-normalised float quaternion can move it by an ulp, which would change archive checksums.
inline Quat canonical_unit(const Quat& q) {
  const float n2 = q.squaredNorm();
  return std::abs(n2 - 1.0f) <= 1e-6f ? q : q.normalized();
}

/// Minimal rotation that takes direction `from` to direction `to` (both non-zero).
inline Quat rotation_between(const Vec3& from, const Vec3& to) {
  return Quat::FromTwoVectors(from, to).normalized();
}

}  // namespace flinch
