// SPDX-License-Identifier: MIT
// The host's recent animation, kept to foresee its next half second. A walk swings an arm across
// the ball's path, or carries a hip forward, between the choice and the contact: a prediction
// from the pose at the choice then names the wrong body part. Locomotion repeats itself, so the
// pose one cycle ago is the best guess of the pose a cycle ahead: the history finds the cycle by
// matching the last fifth of a second against every earlier stretch, and plays the cycle on from
// there. A motion that repeats nothing (an idle, a turn on the spot) finds no cycle, and the
// prediction keeps the pose of the moment, as before.
#pragma once

#include <cstddef>
#include <vector>

#include "runtime/anim/pose.h"

namespace flinch {

class HostMotionHistory {
 public:
  /// A pose is kept this often: enough to interpolate a walk's swing (a tenth of its cycle).
  static constexpr float kSampleInterval = 1.0f / 20.0f;  // [s]
  /// The cycles looked for: from a sprint's stride to a slow walk's. [Units: s]
  static constexpr float kShortestCycle = 0.4f;
  static constexpr float kLongestCycle = 1.5f;

  /// Forgets every pose (a teleport, a switch of animation source).
  void reset();
  /// Whether the host's pose at `time` should be kept: the last kept one is kSampleInterval old.
  bool wants_sample(float time) const;
  /// Keeps `pose` (the host's canonical pose at `time`, in the frame of `placement`, the
  /// character's placement in the scene then) when it is due; the first call sizes the ring,
  /// later ones allocate nothing.
  void record(float time, const Pose& pose, const Transform& placement);

  /// Looks for the cycle the motion ending in `now_pose` at `now` (placed at `now_placement`)
  /// repeats. True when one is found; predict() then plays it on. Allocates nothing after the
  /// first call. Asked again at the same `now` with no sample recorded since, it gives the last
  /// answer without searching (the pose and placement of that moment are the same).
  bool find_cycle(float now, const Pose& now_pose, const Transform& now_placement);
  float cycle() const { return cycle_; }
  /// The pose `ahead` seconds after the last find_cycle()'s `now`, as the cycle repeats, and
  /// where the character will stand then relative to where it stands now (`moved`, in its frame
  /// now). Without a cycle, the pose now, standing still.
  void predict(float ahead, Pose& out, Transform& moved) const;

 private:
  struct Sample {
    float time = 0.0f;
    Pose pose;
    Transform placement;
  };
  // The sample at position i from the oldest (0) to the newest (count_ - 1).
  const Sample& sample(size_t i) const;
  // The two samples around `time` (the newest is the moment of the last find_cycle()) and the
  // weight of the second.
  struct Bracket {
    const Sample* a;
    const Sample* b;
    float t;
  };
  Bracket bracket(float time) const;
  // The motion at `time`, between the kept samples and the moment of the last find_cycle().
  void pose_at(float time, Pose& out) const;
  Transform placement_at(float time) const;
  float oldest_time() const;
  // Whether `pose` and `placement` are the last search's moment's, exactly.
  bool same_moment(const Pose& pose, const Transform& placement) const;
  // How far the stretch ending at `now` is from the one `lag` seconds before it.
  float distance_at_lag(float now, float lag) const;

  std::vector<Sample> ring_;
  size_t next_ = 0;   ///< Where the next sample goes.
  size_t count_ = 0;  ///< Samples held.
  // The last find_cycle(): its moment, its pose, and the cycle found (0: none).
  Sample now_;
  float cycle_ = 0.0f;
  // Samples ever recorded, and that count at the last search: a search at the same moment with
  // no new sample gives the last answer.
  size_t recorded_ = 0;
  size_t searched_recorded_ = 0;
  bool searched_ = false;
  // Working poses of the match.
  std::vector<Pose> window_;
  mutable Pose earlier_;
};

}  // namespace flinch
