// SPDX-License-Identifier: MIT
// The default library's acceptance (issue 3): measure_clip() gathers every quality measure of a
// library clip (lib/quality) into a report, acceptance_failures() turns a report into the
// verdict flinch-author and the tests apply, near_duplicates() compares clips of one cell.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "editor_tools/lib/quality/motion_metrics.h"
#include "runtime/anim/clip.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/range_of_motion.h"
#include "runtime/anim/skeleton.h"

namespace flinch::tools {

// ---- acceptance ------------------------------------------------------------------------------

/// The library's acceptance limits (issue 3). Justifications in the .cpp.
struct AcceptanceLimits {
  float max_slide_m = 0.005f;
  float max_penetration_m = 0.01f;
  float support_growth_m = 0.03f;
  float min_duration_s = 0.5f;
  float max_duration_s = 1.5f;
  float max_start_distance_m = 0.01f;
  float max_end_distance_m = 0.01f;
  float max_flight_s = 0.3f;
  float max_seam_gap_m = 0.001f;
  float seam_jump_factor = 1.5f;
  float min_duplicate_distance_m = 0.03f;
  float rom_tolerance_deg = 0.01f;
};

struct ClipReport {
  std::string name;
  int frame_count = 0;
  float dt = 0.0f;
  std::vector<FootPlant> plants;
  SlideMeasure slide;
  GroundMeasure ground;
  SupportMeasure double_support;
  SupportMeasure single_support;  ///< Information only: protective steps are dynamic.
  FlightMeasure flight;
  RomMeasure rom;
  SpeedMeasure speed;
  float start_distance_m = 0.0f;  ///< First frame against the stance (largest joint distance).
  float end_distance_m = 0.0f;    ///< Last frame against the stance.
  LoopSeam seam;                  ///< Looping clips only.
};

/// Every measure of one clip; `stance` is the neutral stance the clip should start from.
ClipReport measure_clip(const Skeleton& skeleton, const RawClip& clip, const Pose& stance);

/// Human-readable violations of `limits` ("left foot slides 7.2 mm ..."); empty when the clip
/// passes. Pure duration and tag rules apply to non-idle clips; the seam rule to loops.
std::vector<std::string> acceptance_failures(const ClipReport& report, const RawClip& clip,
                                             const AcceptanceLimits& limits = {});

/// Pairs of non-idle clips in the same (region, direction, intensity) cell whose
/// mean_joint_distance is below limits.min_duplicate_distance_m, as messages.
std::vector<std::string> near_duplicates(const Skeleton& skeleton, std::span<const RawClip> clips,
                                         const AcceptanceLimits& limits = {});

}  // namespace flinch::tools
