// SPDX-License-Identifier: MIT
// Quality of a synthesised transition, measured on its output frames: how far each foot skates
// while planted (the support foot and the other one apart), how deep a sole goes into the floor,
// how far the centre of mass leaves the support polygon, and how much the joint velocities jump
// at the transition's boundaries compared with how much they change anywhere else. The synthesis
// tests, its benchmark report and the bake's diagnostics all use this one definition.
#pragma once

#include <span>
#include <vector>

#include "editor_tools/lib/quality/motion_metrics.h"

namespace flinch::tools {

struct TransitionQuality {
  float support_skate_m = 0.0f;  ///< Support foot's largest drift within one plant. [Units: m]
  float other_skate_m = 0.0f;    ///< The other foot's, while planted. [Units: m]
  float penetration_m = 0.0f;    ///< Deepest sole below the floor (0: none). [Units: m]
  float com_outside_m = 0.0f;    ///< Largest COM distance outside the support polygon while
                                 ///< a foot is planted (0: always inside). [Units: m]
  float worst_boundary_jump_m_s = 0.0f;  ///< Largest joint velocity jump at a boundary frame.
  int worst_boundary_frame = -1;
  float interior_jump_m_s = 0.0f;  ///< Largest jump at any other frame. [Units: m/s]
};

/// Velocity jump of joint positions at frame f (1 <= f < size-1): max over joints of
/// |(p[f+1] - p[f]) - (p[f] - p[f-1])| / dt. [Units: m/s]
float velocity_jump(const ModelFrames& frames, size_t f, float dt);

/// Measures `frames` (model-space FK at a fixed step dt) of a transition. `support_side` is the
/// support foot (kLeftFoot / kRightFoot); `boundaries` the frames where the motion switches
/// (transition start, blend end); their jumps are reported apart from the interior ones.
TransitionQuality measure_transition(const BodyModel& body, const SoleModel& sole,
                                     const ModelFrames& frames, float dt, int support_side,
                                     std::span<const int> boundaries);

}  // namespace flinch::tools
