// SPDX-License-Identifier: MIT
// A skinned model with animations of Flinch's poses: the model's own file (mesh, skin,
// materials, textures, other nodes) kept, its own animations kept or dropped, and new ones keyed
// on its joint nodes from per-frame host-skeleton poses, as flinch_character_get_pose gives them
// for a character created on the model's skin (skin_rig). A thrown ball can ride along as a node.
#pragma once

#include <string>
#include <vector>

#include "common/gltf_model.h"
#include "common/rigid_math.h"
#include "common/take.h"

namespace sample_files {

/// One animation: per key, the pose of every joint of the rig (in the rig's joint order), each
/// in its parent joint as FLINCH_POSE_LOCAL gives it, the root's with the character's placement
/// applied (in the scene: metres, +Y up, Flinch's frame, which is glTF's).
struct PosedAnimation {
  std::string name;
  std::vector<float> times;               ///< Key times from 0, increasing. [Units: s]
  std::vector<std::vector<Rigid>> poses;  ///< One per key.
  std::vector<BallFrame> ball;            ///< Empty, or one per key (radius <= 0 hides it).
};

struct SkinnedExport {
  bool keep_model_animations = false;  ///< Keep the model's own (e.g. CesiumMan's walk).
  std::string copyright;               ///< When not empty, asset.copyright (the model's credit).
  /// When not empty, the name given to a kept animation of the model that has none.
  std::string unnamed_model_animation;
};

/// Writes `model` with `animations` added into `out`: a .glb's bytes when `glb`, else .gltf text
/// with the buffer embedded. For each animation: a rotation, translation and scale channel per
/// joint node (LINEAR), the root's pose taken out of the nodes above it (CesiumMan's Z_UP and
/// Armature), so that the joints land in the scene where the poses put them; translations of
/// the other joints are the poses' (their bind ones), scales the nodes' rest scales. With a ball
/// track, one "ball" node at the scene root (a sphere scaled by the radius: translation LINEAR,
/// scale STEP). Returns an empty string, or what is wrong with the input (naming the animation,
/// key or joint); nothing is written then.
std::string write_skinned_gltf(const GltfModel& model, const SkinRig& rig,
                               const std::vector<PosedAnimation>& animations,
                               const SkinnedExport& options, bool glb, std::string& out);

}  // namespace sample_files
