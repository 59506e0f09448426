// SPDX-License-Identifier: MIT
#include "axes.h"

namespace flinch::capi {
namespace {

// Rows: each host axis in Flinch's. Flinch: +X left, +Y up, +Z forward.
Eigen::Matrix3f rows(const Vec3& x, const Vec3& y, const Vec3& z) {
  Eigen::Matrix3f m;
  m.row(0) = x.transpose();
  m.row(1) = y.transpose();
  m.row(2) = z.transpose();
  return m;
}

}  // namespace

AxesConversion::AxesConversion(const Eigen::Matrix3f& m, float units_per_metre)
    : m_(m), det_(m.determinant() < 0.0f ? -1.0f : 1.0f), units_per_metre_(units_per_metre) {}

std::optional<AxesConversion> AxesConversion::of(uint32_t axes) {
  switch (axes) {
    case FLINCH_AXES_FLINCH:
      return identity();
    case FLINCH_AXES_UNITY:
      // +X right = Flinch -X, +Y up, +Z forward: a reflection of x.
      return AxesConversion(rows(-kAxisLeft, kUp, kForward), 1.0f);
    case FLINCH_AXES_UNREAL:
      // +X forward = Flinch +Z, +Y right = Flinch -X, +Z up = Flinch +Y, in centimetres.
      return AxesConversion(rows(kForward, -kAxisLeft, kUp), 100.0f);
    default:
      return std::nullopt;
  }
}

std::string AxesConversion::refusal(std::string_view argument, uint32_t axes) {
  return std::string(argument) + " is " + std::to_string(axes) +
         "; it must be FLINCH_AXES_FLINCH (0), FLINCH_AXES_UNITY (1) or FLINCH_AXES_UNREAL (2)";
}

void AxesConversion::to_host(const Vec3& flinch, float out[3]) const {
  const Vec3 h = to_host(flinch);
  out[0] = h.x();
  out[1] = h.y();
  out[2] = h.z();
}

Quat AxesConversion::rotation_to_flinch(const Quat& host) const {
  const Vec3 v = det_ * (m_.transpose() * host.vec());
  return Quat(host.w(), v.x(), v.y(), v.z());
}

Quat AxesConversion::rotation_to_host(const Quat& flinch) const {
  const Vec3 v = det_ * (m_ * flinch.vec());
  return Quat(flinch.w(), v.x(), v.y(), v.z());
}

Transform AxesConversion::to_flinch(const flinch_transform& host) const {
  const Quat q(host.rotation[3], host.rotation[0], host.rotation[1], host.rotation[2]);
  return {rotation_to_flinch(q), to_flinch(host.translation)};
}

void AxesConversion::to_host(const Transform& flinch, flinch_transform& out) const {
  to_host(flinch.translation, out.translation);
  const Quat q = rotation_to_host(flinch.rotation);
  out.rotation[0] = q.x();
  out.rotation[1] = q.y();
  out.rotation[2] = q.z();
  out.rotation[3] = q.w();
}

}  // namespace flinch::capi
