// SPDX-License-Identifier: MIT
// The joint-angle convention of authored clips (assets/library/README.md): every joint has three
// named channels in degrees, "flex", "twist" and "side", each a right-handed rotation about a
// fixed axis of the joint's local frame (world-aligned at rest, since canonical rest rotations
// are identity). One channel of each joint spins the bone about its own length; the other two
// form a swing. A rotation is swing * spin, with the swing taken as one rotation about the
// combined axis (an exponential map) rather than two Euler steps, so that there is no gimbal lock
// below 180 degrees of swing and angles_from_rotation() is the exact inverse of
// rotation_from_angles(). The motion checks use the same decomposition, so a limit in the range of
// motion table and a number in a clip file mean the same thing.
//
// Signs are anatomical and the same on both sides: "flex" is flexion (forward bend for the spine,
// forward raise for the arm and thigh, bending for elbow and knee, toes up for the ankle), "side"
// is abduction / lean to the character's left for the spine, "twist" is external rotation / turn
// to the left for the spine. The right side's axes are the mirror images (x, -y, -z) of the left
// side's, so mirror_clip() of a clip is the clip authored with the same numbers on the other side.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "runtime/anim/clip_tags.h"
#include "runtime/anim/humanoid.h"
#include "runtime/anim/math.h"

namespace flinch {

enum class AngleChannel : uint8_t { kFlex, kTwist, kSide };
inline constexpr int kAngleChannelCount = 3;

std::string_view to_string(AngleChannel channel);
std::optional<AngleChannel> angle_channel_from_string(std::string_view name);

/// Angles of one joint. [Units: degrees]
struct JointAngles {
  float flex = 0.0f;
  float twist = 0.0f;
  float side = 0.0f;

  float& operator[](AngleChannel c) {
    return c == AngleChannel::kFlex ? flex : c == AngleChannel::kTwist ? twist : side;
  }
  float operator[](AngleChannel c) const {
    return c == AngleChannel::kFlex ? flex : c == AngleChannel::kTwist ? twist : side;
  }
};

/// The axes of one joint's channels in its local frame, and which channel spins the bone.
struct JointAxes {
  Vec3 flex = Vec3::UnitX();
  Vec3 twist = Vec3::UnitY();
  Vec3 side = Vec3::UnitZ();
  AngleChannel spin = AngleChannel::kTwist;
};

const JointAxes& joint_axes(Role role);

/// Local rotation for `angles` on `role`: exp(swing) * spin.
Quat rotation_from_angles(Role role, const JointAngles& angles);

/// Inverse of rotation_from_angles (swing-twist decomposition about the spin axis). Exact for
/// swings below 180 degrees; spin in (-180, 180].
JointAngles angles_from_rotation(Role role, const Quat& rotation);

/// The anatomical zero of a joint relative to the canonical T-pose rest, where range-of-motion
/// tables measure from: the rest itself, except that the upper arms hang at the sides (side -90).
Quat anatomical_neutral(Role role);

/// Angles of a canonical local rotation measured from the anatomical zero:
/// angles_from_rotation(role, anatomical_neutral(role)^-1 * local).
JointAngles anatomical_angles(Role role, const Quat& local);

/// True for the thighs and shins, which leg IK drives from the feet and the pelvis.
bool is_ik_driven(Role role);

}  // namespace flinch
