// SPDX-License-Identifier: MIT
// The host's axes and units against Flinch's (metres, +Y up, right-handed, the character faces +Z
// and its left is +X). Every position, velocity, impulse and rotation that crosses the C ABI goes
// through one of these functions, and nothing else in the plugin knows about host conventions.
//
// A convention is an orthogonal matrix M (a signed permutation of the axes) and a unit length:
//   p_host = M p_flinch · units_per_metre           (points, velocities, impulses)
//   R_host = M R_flinch Mᵀ                          (rotations; a proper rotation also when M is a
//                                                    reflection, det M = -1)
// For a quaternion (w, v) that is (w, det(M) · M v): a rotation by θ about axis a is, seen in the
// other frame, a rotation by θ about the pseudo-vector det(M) · M a.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "flinch/flinch.h"
#include "runtime/anim/math.h"

namespace flinch::capi {

class AxesConversion {
 public:
  /// The conversion of a FLINCH_AXES_* value, or nullopt for a value outside the enum.
  static std::optional<AxesConversion> of(uint32_t axes);
  /// Why `of` refuses the value an argument holds: "<argument> is 7; it must be ...", listing
  /// the values it takes.
  static std::string refusal(std::string_view argument, uint32_t axes);
  static AxesConversion identity() { return AxesConversion(Eigen::Matrix3f::Identity(), 1.0f); }
  /// The transform of host axes from Flinch's (rows: the host's axes in Flinch's frame).
  const Eigen::Matrix3f& matrix() const { return m_; }

  /// Host length units in a metre: 1, or 100 for centimetres. A scale by a whole number, divided
  /// on the way in and multiplied on the way out, so that a value converted to the host and
  /// back is (almost always) bit-identical; multiplying by 0.01f would not be.
  float units_per_metre() const { return units_per_metre_; }

  /// Points, velocities and impulses (all carry one length unit).
  Vec3 to_flinch(const Vec3& host) const { return m_.transpose() * (host / units_per_metre_); }
  Vec3 to_host(const Vec3& flinch) const { return (m_ * flinch) * units_per_metre_; }
  Vec3 to_flinch(const float host[3]) const { return to_flinch(Vec3(host[0], host[1], host[2])); }
  void to_host(const Vec3& flinch, float out[3]) const;

  /// Lengths (a radius).
  float length_to_flinch(float host) const { return host / units_per_metre_; }
  float length_to_host(float flinch) const { return flinch * units_per_metre_; }

  /// Rotations: R_flinch = Mᵀ R_host M and R_host = M R_flinch Mᵀ.
  Quat rotation_to_flinch(const Quat& host) const;
  Quat rotation_to_host(const Quat& flinch) const;

  Transform to_flinch(const Transform& host) const {
    return {rotation_to_flinch(host.rotation), to_flinch(host.translation)};
  }
  Transform to_host(const Transform& flinch) const {
    return {rotation_to_host(flinch.rotation), to_host(flinch.translation)};
  }
  /// A flinch_transform (translation[3], rotation[4] as x, y, z, w), read without any check:
  /// callers validate first.
  Transform to_flinch(const flinch_transform& host) const;
  void to_host(const Transform& flinch, flinch_transform& out) const;

  /// The host's up axis (a unit vector in host axes).
  Vec3 host_up() const { return m_ * kUp; }

 private:
  AxesConversion(const Eigen::Matrix3f& m, float units_per_metre);

  Eigen::Matrix3f m_;      // host axes = m_ · Flinch axes
  float det_;              // +1 or -1 (a reflection)
  float units_per_metre_;  // 1 for metres, 100 for centimetres
};

}  // namespace flinch::capi
