// SPDX-License-Identifier: MIT
#include "runtime/anim/joint_angles.h"

#include <array>
#include <cmath>
#include <numbers>

namespace flinch {
namespace {

constexpr float kDegToRad = std::numbers::pi_v<float> / 180.0f;
constexpr float kRadToDeg = 180.0f / std::numbers::pi_v<float>;

// Axes of the centre joints and of the left side, written so that a positive angle is the
// anatomical direction named in joint_angles.h. Worked out from the rest frame (+X left, +Y up,
// +Z forward): e.g. a thigh points down (-Y), and a right-handed turn about -X swings it to +Z,
// so hip flexion is about -X; a left upper arm at rest points along +X, and a turn about +Z
// raises it, so abduction is about +Z.
JointAxes axes(Vec3 flex, Vec3 twist, Vec3 side, AngleChannel spin) {
  return JointAxes{flex, twist, side, spin};
}

JointAxes left_or_centre_axes(Role role) {
  const Vec3 x = Vec3::UnitX(), y = Vec3::UnitY(), z = Vec3::UnitZ();
  switch (role) {
    case Role::kPelvis:
    case Role::kSpine:
    case Role::kChest:
    case Role::kNeck:
    case Role::kHead:  // flex: bend forward; twist: turn left; side: lean left
      return axes(x, y, -z, AngleChannel::kTwist);
    case Role::kClavicleL:  // flex: protract (shoulder forward); side: elevate (shrug)
      return axes(-y, x, z, AngleChannel::kTwist);
    case Role::kUpperArmL:  // flex: raise forward; twist: external rotation; side: abduct
    case Role::kForearmL:   // flex: bend the elbow; twist: supinate; side: swing outward
      return axes(-y, -x, z, AngleChannel::kTwist);
    case Role::kHandL:  // flex: toward the palm (palms face the thighs at the sides); side: radial
      return axes(-z, -x, -y, AngleChannel::kTwist);
    case Role::kThighL:  // flex: thigh forward; twist: external rotation; side: abduct
      return axes(-x, y, z, AngleChannel::kTwist);
    case Role::kShinL:  // flex: bend the knee (heel back)
      return axes(x, y, z, AngleChannel::kTwist);
    case Role::kFootL:  // flex: toes up (dorsiflexion); twist: toe out; side: invert (spins)
      return axes(-x, y, -z, AngleChannel::kSide);
    case Role::kToeL:  // flex: curl the toes down; negative bends them up
      return axes(x, y, -z, AngleChannel::kSide);
    default:
      return axes(x, y, -z, AngleChannel::kTwist);  // right roles never come here
  }
}

Vec3 mirrored(const Vec3& a) { return Vec3(a.x(), -a.y(), -a.z()); }

bool is_right(Role role) {
  const std::string_view name = role_name(role);
  return name.size() > 2 && name.substr(name.size() - 2) == "_r";
}

const std::array<JointAxes, kRoleCount>& axes_table() {
  static const std::array<JointAxes, kRoleCount> table = [] {
    std::array<JointAxes, kRoleCount> t{};
    for (Role role : all_roles()) {
      JointAxes a = left_or_centre_axes(is_right(role) ? mirror_role(role) : role);
      if (is_right(role)) {
        a.flex = mirrored(a.flex);
        a.twist = mirrored(a.twist);
        a.side = mirrored(a.side);
      }
      t[static_cast<size_t>(index_of(role))] = a;
    }
    return t;
  }();
  return table;
}

const Vec3& axis_of(const JointAxes& a, AngleChannel c) {
  return c == AngleChannel::kFlex ? a.flex : c == AngleChannel::kTwist ? a.twist : a.side;
}

// The two channels that make the swing, in a fixed order.
std::array<AngleChannel, 2> swing_channels(AngleChannel spin) {
  switch (spin) {
    case AngleChannel::kFlex:
      return {AngleChannel::kTwist, AngleChannel::kSide};
    case AngleChannel::kTwist:
      return {AngleChannel::kFlex, AngleChannel::kSide};
    default:
      return {AngleChannel::kFlex, AngleChannel::kTwist};
  }
}

}  // namespace

std::string_view to_string(AngleChannel channel) {
  switch (channel) {
    case AngleChannel::kFlex:
      return "flex";
    case AngleChannel::kTwist:
      return "twist";
    default:
      return "side";
  }
}

std::optional<AngleChannel> angle_channel_from_string(std::string_view name) {
  if (name == "flex") return AngleChannel::kFlex;
  if (name == "twist") return AngleChannel::kTwist;
  if (name == "side") return AngleChannel::kSide;
  return std::nullopt;
}

const JointAxes& joint_axes(Role role) { return axes_table()[static_cast<size_t>(index_of(role))]; }

Quat rotation_from_angles(Role role, const JointAngles& angles) {
  const JointAxes& a = joint_axes(role);
  const auto [s0, s1] = swing_channels(a.spin);
  const Vec3 swing =
      (angles[s0] * kDegToRad) * axis_of(a, s0) + (angles[s1] * kDegToRad) * axis_of(a, s1);
  const float swing_angle = swing.norm();
  const Quat swing_q = swing_angle > 1e-9f
                           ? Quat(Eigen::AngleAxisf(swing_angle, swing / swing_angle))
                           : Quat::Identity();
  const Quat spin_q(Eigen::AngleAxisf(angles[a.spin] * kDegToRad, axis_of(a, a.spin)));
  return (swing_q * spin_q).normalized();
}

JointAngles angles_from_rotation(Role role, const Quat& rotation) {
  const JointAxes& a = joint_axes(role);
  Quat q = rotation.normalized();
  if (q.w() < 0.0f) q = Quat(-q.w(), -q.x(), -q.y(), -q.z());
  const Vec3& spin_axis = axis_of(a, a.spin);
  const float along = q.vec().dot(spin_axis);
  JointAngles out;
  Quat spin_q = Quat::Identity();
  // With w and the along-axis part both ~0 the swing is 180 degrees and the spin is undefined;
  // report it as zero.
  if (std::hypot(q.w(), along) > 1e-6f) {
    out[a.spin] = 2.0f * std::atan2(along, q.w()) * kRadToDeg;
    spin_q = Quat(q.w(), along * spin_axis.x(), along * spin_axis.y(), along * spin_axis.z());
    spin_q.normalize();
  }
  Quat swing_q = q * spin_q.conjugate();
  if (swing_q.w() < 0.0f) swing_q = Quat(-swing_q.w(), -swing_q.x(), -swing_q.y(), -swing_q.z());
  const float s = swing_q.vec().norm();
  if (s > 1e-9f) {
    const Vec3 swing = (2.0f * std::atan2(s, swing_q.w()) / s) * swing_q.vec();
    for (AngleChannel c : swing_channels(a.spin)) out[c] = swing.dot(axis_of(a, c)) * kRadToDeg;
  }
  return out;
}

Quat anatomical_neutral(Role role) {
  if (role == Role::kUpperArmL || role == Role::kUpperArmR) {
    return rotation_from_angles(role, JointAngles{0.0f, 0.0f, -90.0f});
  }
  return Quat::Identity();
}

JointAngles anatomical_angles(Role role, const Quat& local) {
  return angles_from_rotation(role, anatomical_neutral(role).conjugate() * local);
}

bool is_ik_driven(Role role) {
  return role == Role::kThighL || role == Role::kThighR || role == Role::kShinL ||
         role == Role::kShinR;
}

}  // namespace flinch
