// SPDX-License-Identifier: MIT
// A take as a glTF 2.0 scene that Blender or any glTF viewer opens: the joints as a node
// hierarchy, a bone glyph (a double pyramid) from every joint to each child, a ball for the head
// and one for the thrown ball, and one animation. Flinch's frame (metres, +Y up, right-handed,
// front +Z) is glTF's own, so nothing is converted.
#pragma once

#include <string>

#include "common/take.h"

namespace sample_files {

/// The glTF document as JSON text, its one buffer embedded as a base64 data URI (one
/// self-contained file that can be dropped into a viewer alone). Layout:
///   - nodes 0 .. joint_count-1 are the joints in skeleton order, named after them, their rest
///     translation and rotation the bind transform;
///   - every bone is a glyph node under its parent joint, stretched to the child joint: blue on
///     the character's left (+X at rest), red on its right, grey on the centre line; the leaf
///     that points up at rest (the head) carries a grey ball;
///   - with a ball track, a "ball" node at the scene root: a unit sphere scaled by the radius;
///   - one animation, a keyframe per frame at i / frame_rate s: LINEAR translation of the root
///     and rotation of every joint; for the ball a LINEAR translation and a STEP scale that is 0
///     while its radius is <= 0.
/// Precondition: take_problem(take) is empty.
std::string gltf_document(const Take& take);

}  // namespace sample_files
