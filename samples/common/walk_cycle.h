// SPDX-License-Identifier: MIT
// A host's locomotion, as small as a game's animation system gets: one gait cycle cut from a
// mocap take, looped, its root motion moving the character along (and turning it, when asked).
// Each frame gives the character's placement and its pose with the root relative to that
// placement: what flinch_character_set_placement and flinch_character_set_base_pose take.
#pragma once

#include <vector>

#include "common/bvh_reader.h"

namespace sample_files {

class WalkCycle {
 public:
  /// Cuts the cycle out of `take` between `from_s` and `to_s` seconds: the pair of frames, 0.8 to
  /// 1.6 s apart, whose poses (every joint but the root's heading and position) differ least.
  /// False when the range holds no such pair.
  bool cut(const MocapClip& take, float from_s, float to_s);

  float period() const { return period_; }  ///< [Units: s]
  /// Mean speed of the root motion over a cycle. [Units: m/s]
  float speed() const;
  /// The character `t` seconds into the walk, looping: `placement` (ground point and heading,
  /// turned by `turn_rate` rad/s on top of the take's own heading) and the pose's local
  /// transforms (the root relative to the placement). `local` is resized to the joint count.
  void sample(float t, float turn_rate, Rigid& placement, std::vector<Rigid>& local) const;

 private:
  // Frame `f` of the cycle (0 .. frame_count-1) blended toward f+1 by `w`.
  void frame_at(int f, float w, std::vector<Rigid>& local) const;

  std::vector<std::vector<Rigid>> frames_;  ///< Root relative to its ground placement.
  std::vector<Rigid> placements_;           ///< Each frame's placement, relative to frame 0's.
  Rigid cycle_motion_;                      ///< Frame 0's placement to the cycle end's.
  float frame_rate_ = 120.0f;
  float period_ = 0.0f;
};

}  // namespace sample_files
