// SPDX-License-Identifier: MIT
// The little meshes the samples' glTF files draw with: bone glyphs, a head and a thrown ball.
#pragma once

#include <cstdint>
#include <vector>

#include "common/rigid_math.h"

namespace sample_files {

/// A convex triangle mesh with flat faces: each triangle has vertices of its own carrying the
/// face normal, wound counter-clockwise seen from outside.
struct FlatMesh {
  std::vector<float> positions, normals;
  std::vector<uint16_t> indices;

  /// Adds triangle a b c, turned to face away from `inside` (a point inside the convex shape).
  void triangle(Vec3 a, Vec3 b, Vec3 c, const Vec3& inside);
};

/// The bone glyph animation packages draw: a double pyramid from the joint (y = 0) to the child
/// (y = 1), widest (1 across) a fifth of the way along. Scaled by (width, length, width).
FlatMesh bone_glyph();

/// A ball of radius 1: an icosahedron with every face split in four and pushed onto the sphere
/// (80 faces), enough to read as round at the size of a head or a thrown ball.
FlatMesh unit_ball();

}  // namespace sample_files
