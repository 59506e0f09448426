// SPDX-License-Identifier: MIT
#include "editor_tools/lib/quality/transition_metrics.h"

#include <algorithm>

namespace flinch::tools {

float velocity_jump(const ModelFrames& frames, size_t f, float dt) {
  float worst = 0.0f;
  if (f < 1 || f + 1 >= frames.size()) return worst;
  for (size_t j = 0; j < frames[f].size(); ++j) {
    const Vec3 a = frames[f + 1][j].translation - frames[f][j].translation;
    const Vec3 b = frames[f][j].translation - frames[f - 1][j].translation;
    worst = std::max(worst, (a - b).norm() / dt);
  }
  return worst;
}

TransitionQuality measure_transition(const BodyModel& body, const SoleModel& sole,
                                     const ModelFrames& frames, float dt, int support_side,
                                     std::span<const int> boundaries) {
  TransitionQuality q;
  const auto contacts = contact_flags(frames, sole);
  const std::vector<FootPlant> plants = detect_plants(contacts);
  for (const FootPlant& p : plants) {
    const FootPlant one[] = {p};
    const float skate = planted_slide(frames, one).max_m;
    float& worst = p.side == support_side ? q.support_skate_m : q.other_skate_m;
    worst = std::max(worst, skate);
  }
  q.penetration_m = std::max(0.0f, -lowest_sole(frames, sole).lowest_m);
  const float double_margin = support_margin(body, frames, contacts, sole).min_margin_m;
  const float single_margin = support_margin(body, frames, contacts, sole, true).min_margin_m;
  q.com_outside_m = std::max({0.0f, -double_margin, -single_margin});
  for (size_t f = 1; f + 1 < frames.size(); ++f) {
    const float jump = velocity_jump(frames, f, dt);
    const bool boundary =
        std::find(boundaries.begin(), boundaries.end(), static_cast<int>(f)) != boundaries.end();
    if (boundary) {
      if (jump > q.worst_boundary_jump_m_s) {
        q.worst_boundary_jump_m_s = jump;
        q.worst_boundary_frame = static_cast<int>(f);
      }
    } else {
      q.interior_jump_m_s = std::max(q.interior_jump_m_s, jump);
    }
  }
  return q;
}

}  // namespace flinch::tools
