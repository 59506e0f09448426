// SPDX-License-Identifier: MIT
// A glTF 2.0 model read whole: its JSON document and its binary buffers, from a .glb (12-byte
// header, a JSON chunk, a BIN chunk) or a .gltf whose buffers are embedded data URIs or files
// beside it. Also what a host needs of a skinned model to drive it with Flinch: the skin's
// joints as a host skeleton (names, parents, bind transforms in metres, +Y up, the nodes above
// the skeleton baked into its root), and the rest transforms of the nodes.
//
// A model file is untrusted: every index, offset and length is checked, and a malformed,
// truncated or bit-flipped file gives an error naming the part (e.g. "accessors[12].count"),
// never a crash.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "common/json.h"
#include "common/rigid_math.h"
#include "common/take.h"

namespace sample_files {

struct GltfModel {
  JsonValue json;
  std::vector<std::vector<unsigned char>> buffers;  ///< One per entry of "buffers".
};

/// Reads a .glb or .gltf (told apart by the GLB magic) from `bytes` into `out`. A buffer URI
/// that is not a data URI is read as a file relative to `base_dir`; an empty base_dir refuses
/// such URIs. Returns an empty string on success, else the problem.
std::string read_gltf(const std::vector<unsigned char>& bytes, GltfModel& out,
                      const std::filesystem::path& base_dir = {});

/// read_gltf on a file's bytes (its folder the base for buffer files); errors name the path.
std::string read_gltf_file(const std::filesystem::path& path, GltfModel& out);

/// Concatenates every buffer into buffer 0 (views re-pointed, each buffer 4-byte aligned), as a
/// GLB's single BIN chunk and an embedded .gltf need. Precondition: read_gltf accepted the model.
void merge_buffers(GltfModel& model);

/// The model as a .glb: the JSON chunk and one BIN chunk. Precondition: one buffer at most.
std::string glb_bytes(const GltfModel& model);
/// The model as .gltf text with its one buffer embedded as a base64 data URI.
std::string gltf_text(const GltfModel& model);

/// The floats of a FLOAT accessor of `components` per element (3 for VEC3, 4 for VEC4, 16 for
/// MAT4), `count` × components of them, bounds-checked against its view and buffer (a
/// byteStride is honoured). Sparse accessors are refused.
std::string read_floats(const GltfModel& model, size_t accessor, size_t components,
                        std::vector<float>& out);

/// Each node's rest transform in its parent (rotation and translation; matrix or TRS) and its
/// parent index (-1 for a root), checked: indices in range, no node under two parents, no
/// cycle, matrices rigid. Scales are returned apart; a non-unit one is refused by skin_rig.
struct NodeRest {
  std::vector<Rigid> local;
  std::vector<Vec3> scale;
  std::vector<int> parent;
};
std::string node_rest(const GltfModel& model, NodeRest& out);

/// Each node's rest transform in the scene.
std::vector<Rigid> node_world(const NodeRest& rest);

/// A skin's joints as a host skeleton for flinch_character_def, and where they are in the file.
struct SkinRig {
  /// names, parents (indices into this skeleton, parents first), bind_local: each joint in its
  /// parent joint, the root in the scene (the nodes above it baked in).
  TakeSkeleton skeleton;
  std::vector<int> nodes;              ///< The glTF node of each joint.
  std::vector<Vec3> scale;             ///< Each joint node's rest scale, kept by the animations.
  Rigid root_parent_world;             ///< The scene transform of the root joint's parent node.
  std::vector<Rigid> node_rest_world;  ///< Every node's rest transform in the scene.
};

/// The rig of skin `skin`. Refused: a skin without joints, joints under more than one root, a
/// joint whose parent node is neither a joint nor above the root, a scale off 1 by more than
/// 1e-3 on a joint or above the root (Flinch's poses are rigid).
std::string skin_rig(const GltfModel& model, size_t skin, SkinRig& out);

}  // namespace sample_files
