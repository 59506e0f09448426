// SPDX-License-Identifier: MIT
// A BVH motion-capture file read the way a game's own animation system would hold it: the
// skeleton (names, parents, rest offsets) and, per frame, every joint's local transform. It is the
// host's animation in the samples that drive a character with their own motion
// (flinch_character_set_base_pose), so it depends on nothing of Flinch's.
#pragma once

#include <string>
#include <vector>

#include "common/take.h"

namespace sample_files {

struct MocapClip {
  TakeSkeleton skeleton;     ///< End sites are dropped; the rest pose has identity rotations.
  float frame_rate = 30.0f;  ///< [Units: frames/s]
  /// Per frame, each joint's local transform in its parent (the root's in the file's frame).
  std::vector<std::vector<Rigid>> frames;
};

/// Reads a BVH file's text. `metres_per_unit` scales every offset and position (CMU's files:
/// 0.056444). On failure returns false and says what and where (line) in `error`.
bool read_bvh(const std::string& text, float metres_per_unit, MocapClip& out, std::string& error);
/// The same from a file on disk.
bool read_bvh_file(const std::string& path, float metres_per_unit, MocapClip& out,
                   std::string& error);

}  // namespace sample_files

namespace sample_files {

/// Root motion, the way a game's locomotion takes it out of a mocap root: the point on the ground
/// under the root and the heading its +Z axis points to over the ground (a yaw about +Y).
Rigid ground_placement(const Rigid& root);

/// `root` seen from `placement`: what a host hands Flinch as the root's local transform once the
/// root motion moves the character instead.
Rigid relative_to(const Rigid& placement, const Rigid& root);

}  // namespace sample_files
