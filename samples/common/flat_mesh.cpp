// SPDX-License-Identifier: MIT
#include "common/flat_mesh.h"

#include <cmath>
#include <initializer_list>
#include <utility>

namespace sample_files {

void FlatMesh::triangle(Vec3 a, Vec3 b, Vec3 c, const Vec3& inside) {
  Vec3 n = cross(b - a, c - a);
  if (dot(n, (1.0f / 3.0f) * (a + b + c) - inside) < 0.0f) std::swap(b, c), n = -1.0f * n;
  n = (1.0f / length(n)) * n;
  for (const Vec3& p : {a, b, c}) {
    indices.push_back(static_cast<uint16_t>(positions.size() / 3));
    positions.insert(positions.end(), {p.x, p.y, p.z});
    normals.insert(normals.end(), {n.x, n.y, n.z});
  }
}

FlatMesh bone_glyph() {
  const Vec3 joint{0.0f, 0.0f, 0.0f}, child{0.0f, 1.0f, 0.0f}, inside{0.0f, 0.3f, 0.0f};
  const Vec3 ring[4] = {
      {0.5f, 0.2f, 0.0f}, {0.0f, 0.2f, 0.5f}, {-0.5f, 0.2f, 0.0f}, {0.0f, 0.2f, -0.5f}};
  FlatMesh mesh;
  for (int i = 0; i < 4; ++i) {
    mesh.triangle(joint, ring[i], ring[(i + 1) % 4], inside);
    mesh.triangle(child, ring[i], ring[(i + 1) % 4], inside);
  }
  return mesh;
}

FlatMesh unit_ball() {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  const Vec3 corners[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                            {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                            {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  static constexpr int kFaces[20][3] = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  const auto on_sphere = [](const Vec3& p) { return (1.0f / length(p)) * p; };
  FlatMesh mesh;
  for (const auto& f : kFaces) {
    const Vec3 a = on_sphere(corners[f[0]]), b = on_sphere(corners[f[1]]),
               c = on_sphere(corners[f[2]]);
    const Vec3 ab = on_sphere(0.5f * (a + b)), bc = on_sphere(0.5f * (b + c)),
               ca = on_sphere(0.5f * (c + a));
    const Vec3 centre{};
    mesh.triangle(a, ab, ca, centre);
    mesh.triangle(ab, b, bc, centre);
    mesh.triangle(ca, bc, c, centre);
    mesh.triangle(ab, bc, ca, centre);
  }
  return mesh;
}

}  // namespace sample_files
