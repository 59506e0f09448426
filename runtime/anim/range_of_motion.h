// SPDX-License-Identifier: MIT
// Human range of motion and joint speed: the table every motion Flinch makes or imports is held
// to (library checks, synthesis tests) and that the ragdoll's joint limits come from. Angles are
// anatomical_angles() (runtime/anim/joint_angles.h): the same flex / twist / side numbers a clip
// file uses. Sources are cited in the .cpp.
#pragma once

#include <span>
#include <string>

#include "runtime/anim/humanoid.h"
#include "runtime/anim/joint_angles.h"
#include "runtime/anim/pose.h"

namespace flinch {

/// Range of motion of a joint in anatomical_angles() terms. [Units: degrees]
struct RomLimits {
  float flex_min, flex_max, twist_min, twist_max, side_min, side_max;
};
/// The range-of-motion table (sources in the .cpp). The pelvis is the root, not a joint: no
/// limits.
const RomLimits& rom_limits(Role role);

struct RomMeasure {
  float worst_excess_deg = 0.0f;  ///< How far the worst value lies outside its range (0: none).
  std::string what;               ///< e.g. "neck flex 52.1 > 35 (frame 31)"; empty when inside.
  int frame = -1;
};
/// Every joint's anatomical angles against the table, plus the regional totals of the neck
/// (neck + head) and of the thoracolumbar spine (spine + chest).
RomMeasure range_of_motion(std::span<const Pose> poses);

/// Peak angular speed a joint may reach (sources in the .cpp). [Units: degrees/s]
float speed_limit(Role role);

struct SpeedMeasure {
  float worst_ratio = 0.0f;  ///< Largest peak speed / limit over the joints.
  Role role = Role::kPelvis;
  float peak_deg_s = 0.0f;  ///< That joint's peak speed.
  int frame = -1;
};
/// Angular speed of each joint's local rotation (the pelvis: its rotation in the character
/// frame) between consecutive frames.
SpeedMeasure peak_angular_speed(std::span<const Pose> poses, float dt);

}  // namespace flinch
