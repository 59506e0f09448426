// SPDX-License-Identifier: MIT
// A take's character as BVH text, for animation packages (the ball is left out: BVH holds a
// skeleton, no props).
#pragma once

#include <string>

#include "common/take.h"

namespace sample_files {

/// Units are metres, the scene's own, so Blender (1 BVH unit = 1 m) shows the figure at its true
/// size. The ROOT is joint 0 with OFFSET 0 0 0 and channels Xposition Yposition Zposition
/// Zrotation Xrotation Yrotation holding the root's scene position and rotation: with a zero
/// OFFSET the position means the same to readers that add the OFFSET and to those that replace
/// it. Every other joint has its bind translation as OFFSET and Zrotation Xrotation Yrotation
/// (R = Rz · Rx · Ry in the OFFSET frame). Leaves end in an End Site along their bone. Angles
/// continue from frame to frame (no ±180° jumps). Precondition: take_problem(take) is empty.
std::string bvh_document(const Take& take);

/// Intrinsic Z-X-Y Euler angles, R = Rz(z) · Rx(x) · Ry(y). [Units: degrees]
struct EulerZxy {
  double z = 0.0, x = 0.0, y = 0.0;
};

/// The angles of q: without `previous`, z and y in (-180, 180] and x in [-90, 90]; with it, of
/// the two solutions and their 360° turns the one nearest `previous`, so a sequence of frames
/// gives continuous curves. At gimbal lock (x = ±90°) only z ± y is defined: z is kept from
/// `previous` (0 without one) and y solved from the rest.
EulerZxy euler_zxy(const Quat& q, const EulerZxy* previous = nullptr);

}  // namespace sample_files
