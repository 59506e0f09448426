// SPDX-License-Identifier: MIT
// A recorded take as plain data: a skeleton (joint names, parent indices, bind transforms) and,
// per frame, each joint's local transform and the ball. It is what a host gets from Flinch's C
// ABI (flinch_library_skeleton, flinch_character_get_pose, flinch_threat_get_state), so the
// writers beside it (glTF, BVH, filmstrip PNG) need neither the runtime nor the editor tools.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/rigid_math.h"

namespace sample_files {

struct TakeSkeleton {
  std::vector<std::string> names;  ///< One per joint; unique, no white space (BVH cannot hold it).
  /// One per joint: the parent's index, -1 for the root. Parents come before their children and
  /// joint 0 is the only root.
  std::vector<int32_t> parents;
  std::vector<Rigid> bind_local;  ///< One per joint: its rest transform in its parent. [Units: m]

  int joint_count() const { return static_cast<int>(names.size()); }
};

/// The ball on one frame. A radius <= 0 hides it (not thrown yet, or gone).
struct BallFrame {
  Vec3 position;          ///< In the scene frame. [Units: m]
  float radius_m = 0.0f;  ///< [Units: m]
};

struct Take {
  std::string name = "take";  ///< The glTF scene and animation name.
  TakeSkeleton skeleton;
  float frame_rate = 60.0f;  ///< [Units: frames/s] [Limit: > 0, <= 1000] [Default: 60]
  /// Per frame, one local transform per joint, as FLINCH_POSE_LOCAL gives them, except that the
  /// root's is already placed in the scene (the character's placement applied). Only the root's
  /// translation is read: every other joint keeps its bind translation, as Flinch's poses do.
  std::vector<std::vector<Rigid>> frames;
  std::vector<BallFrame> ball;  ///< Empty, or one per frame.
};

/// Empty when the take can be written, else what is wrong with it, naming the frame or joint:
/// at least one joint and one frame; names, parents and bind transforms one per joint; a single
/// root at index 0 and every other parent an earlier joint; unique names without white space;
/// a frame rate in (0, 1000]; every frame with one transform per joint; finite numbers; unit
/// rotations (within 1e-3); a ball track empty or one per frame.
std::string take_problem(const Take& take);

/// Model-space (scene-frame) transforms of every joint on one frame.
std::vector<Rigid> scene_transforms(const Take& take, size_t frame);

/// Model-space transforms of every joint in the bind (rest) pose.
std::vector<Rigid> rest_transforms(const TakeSkeleton& skeleton);

/// The children of every joint, in joint order.
std::vector<std::vector<int>> joint_children(const TakeSkeleton& skeleton);

}  // namespace sample_files
