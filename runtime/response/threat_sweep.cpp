// SPDX-License-Identifier: MIT
#include "runtime/response/threat_sweep.h"

namespace flinch {

float horizontal_entry_time(const ThreatDef& ball, const Vec3& centre, float reach, float horizon) {
  const float dx = ball.position.x() - centre.x(), dz = ball.position.z() - centre.z();
  const float vx = ball.velocity.x(), vz = ball.velocity.z();
  const float c = dx * dx + dz * dz - reach * reach;
  if (c <= 0.0f) return 0.0f;
  const float a = vx * vx + vz * vz;
  const float b = 2.0f * (dx * vx + dz * vz);
  const float disc = b * b - 4.0f * a * c;
  if (a < 1e-12f || b >= 0.0f || disc < 0.0f) return std::numeric_limits<float>::infinity();
  const float t = (-b - std::sqrt(disc)) / (2.0f * a);
  return t <= horizon ? t : std::numeric_limits<float>::infinity();
}

}  // namespace flinch
