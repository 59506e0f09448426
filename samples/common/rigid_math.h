// SPDX-License-Identifier: MIT
// The little rigid-body math the sample file writers need: 3-vectors, unit quaternions and
// transforms as plain floats. The samples see Flinch through its C ABI only, so they cannot use
// the runtime's Eigen types; this is just enough to chain joints and convert rotations.
#pragma once

#include <cmath>

namespace sample_files {

struct Vec3 {
  float x = 0.0f, y = 0.0f, z = 0.0f;
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(float s, const Vec3& v) { return {s * v.x, s * v.y, s * v.z}; }
inline float dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(const Vec3& v) { return std::sqrt(dot(v, v)); }

/// A rotation as a unit quaternion, x y z w: the order of flinch_transform and of glTF.
struct Quat {
  float x = 0.0f, y = 0.0f, z = 0.0f, w = 1.0f;
};

inline Quat operator*(const Quat& a, const Quat& b) {
  return {
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
      a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
inline Quat conjugate(const Quat& q) { return {-q.x, -q.y, -q.z, q.w}; }
inline Quat normalized(const Quat& q) {
  const float n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}
/// q v q*, for a unit q.
inline Vec3 rotate(const Quat& q, const Vec3& v) {
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = 2.0f * cross(u, v);
  return v + q.w * t + cross(u, t);
}
/// The shortest rotation taking unit vector `from` onto unit vector `to`.
inline Quat rotation_between(const Vec3& from, const Vec3& to) {
  const float c = dot(from, to);
  if (c < -0.999999f) {
    // Opposite: half a turn about any axis perpendicular to `from`.
    Vec3 axis = cross(from, Vec3{1.0f, 0.0f, 0.0f});
    if (length(axis) < 1e-3f) axis = cross(from, Vec3{0.0f, 0.0f, 1.0f});
    axis = (1.0f / length(axis)) * axis;
    return {axis.x, axis.y, axis.z, 0.0f};
  }
  const Vec3 a = cross(from, to);
  return normalized(Quat{a.x, a.y, a.z, 1.0f + c});
}

/// `q` or `-q` (one rotation), whichever lies in `previous`'s hemisphere: keyframes kept so take
/// the short way under a viewer's linear interpolation.
inline Quat same_hemisphere(const Quat& q, const Quat& previous) {
  if (q.x * previous.x + q.y * previous.y + q.z * previous.z + q.w * previous.w >= 0.0f) return q;
  return {-q.x, -q.y, -q.z, -q.w};
}

/// Rotate, then translate: the convention of flinch_transform.
struct Rigid {
  Quat rotation;
  Vec3 translation;
};

/// Writes `r` in the layout of flinch_transform (translation x y z, rotation x y z w), which
/// these plain-number helpers do not include.
inline void write_transform(const Rigid& r, float translation[3], float rotation[4]) {
  translation[0] = r.translation.x;
  translation[1] = r.translation.y;
  translation[2] = r.translation.z;
  rotation[0] = r.rotation.x;
  rotation[1] = r.rotation.y;
  rotation[2] = r.rotation.z;
  rotation[3] = r.rotation.w;
}

/// parent ∘ child: the child's frame expressed in the parent's parent.
inline Rigid compose(const Rigid& parent, const Rigid& child) {
  return {normalized(parent.rotation * child.rotation),
          parent.translation + rotate(parent.rotation, child.translation)};
}

/// The transform that undoes `r`.
inline Rigid inverse(const Rigid& r) {
  const Quat back = conjugate(r.rotation);
  return {back, -1.0f * rotate(back, r.translation)};
}

}  // namespace sample_files
