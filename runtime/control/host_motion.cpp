// SPDX-License-Identifier: MIT
#include "runtime/control/host_motion.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace flinch {
namespace {

// The stretch matched: the pose now and a tenth and a fifth of a second before. More than one
// pose, so that an arm passing the same place the other way does not match.
constexpr std::array<float, 3> kWindow = {0.0f, 0.1f, 0.2f};  // [s]
constexpr float kLagStep = 1.0f / 60.0f;                      // [s]
constexpr int kRefineSteps = 8;  // the best lag, refined to kLagStep / kRefineSteps
// A cycle is a return: the motion went at least this many times farther from the pose of the
// moment than it comes back to it.
constexpr float kReturnRatio = 4.0f;
// Below this the motion is standing still (a sum over joints): the pose now is the prediction.
constexpr float kStill = 1e-4f;
// Each centimetre of the root counts as much as about 2.3 degrees of one joint.
constexpr float kRootWeight = 4.0f;  // [1/m²]
// The longest cycle and the stretch matched, with a sample to spare at each end.
constexpr size_t kCapacity =
    static_cast<size_t>((HostMotionHistory::kLongestCycle + kWindow.back()) /
                        HostMotionHistory::kSampleInterval) +
    3;

void nlerp_poses(const Pose& a, const Pose& b, float t, Pose& out) {
  out.root_translation = a.root_translation + t * (b.root_translation - a.root_translation);
  out.rotations.resize(a.rotations.size());
  for (size_t j = 0; j < a.rotations.size(); ++j) {
    out.rotations[j] = nlerp_shortest(a.rotations[j], b.rotations[j], t);
  }
}

// How far apart two poses are: per joint 1 - |cos(half the angle)| (a quarter of the angle
// squared, for small ones), and the root's distance squared.
float pose_distance(const Pose& a, const Pose& b) {
  float d = kRootWeight * (a.root_translation - b.root_translation).squaredNorm();
  for (size_t j = 0; j < a.rotations.size(); ++j) {
    d += 1.0f - std::abs(a.rotations[j].dot(b.rotations[j]));
  }
  return d;
}

}  // namespace

void HostMotionHistory::reset() {
  count_ = 0;
  next_ = 0;
  cycle_ = 0.0f;
  searched_ = false;
}

bool HostMotionHistory::wants_sample(float time) const {
  return count_ == 0 || time - sample(count_ - 1).time >= kSampleInterval - 1e-4f;
}

void HostMotionHistory::record(float time, const Pose& pose, const Transform& placement) {
  if (!wants_sample(time)) return;
  if (ring_.empty()) ring_.resize(kCapacity);
  Sample& s = ring_[next_];
  s.time = time;
  s.pose.root_translation = pose.root_translation;
  s.pose.rotations.assign(pose.rotations.begin(), pose.rotations.end());
  s.placement = placement;
  next_ = (next_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
  ++recorded_;
}

const HostMotionHistory::Sample& HostMotionHistory::sample(size_t i) const {
  const size_t oldest = (next_ + ring_.size() - count_) % ring_.size();
  return ring_[(oldest + i) % ring_.size()];
}

float HostMotionHistory::oldest_time() const { return sample(0).time; }

HostMotionHistory::Bracket HostMotionHistory::bracket(float time) const {
  const Sample& newest = sample(count_ - 1);
  if (time >= newest.time) {
    const float span = now_.time - newest.time;
    return {&newest, &now_, span > 0.0f ? std::min((time - newest.time) / span, 1.0f) : 1.0f};
  }
  if (time <= oldest_time()) return {&sample(0), &sample(0), 0.0f};
  size_t i = count_ - 1;
  while (i > 0 && sample(i - 1).time > time) --i;
  const Sample& a = sample(i - 1);
  const Sample& b = sample(i);
  return {&a, &b, (time - a.time) / (b.time - a.time)};
}

void HostMotionHistory::pose_at(float time, Pose& out) const {
  const Bracket k = bracket(time);
  nlerp_poses(k.a->pose, k.b->pose, k.t, out);
}

Transform HostMotionHistory::placement_at(float time) const {
  const Bracket k = bracket(time);
  return {
      nlerp_shortest(k.a->placement.rotation, k.b->placement.rotation, k.t),
      k.a->placement.translation + k.t * (k.b->placement.translation - k.a->placement.translation)};
}

bool HostMotionHistory::same_moment(const Pose& pose, const Transform& placement) const {
  if (pose.root_translation != now_.pose.root_translation ||
      placement.translation != now_.placement.translation ||
      placement.rotation.coeffs() != now_.placement.rotation.coeffs() ||
      pose.rotations.size() != now_.pose.rotations.size()) {
    return false;
  }
  for (size_t j = 0; j < pose.rotations.size(); ++j) {
    if (pose.rotations[j].coeffs() != now_.pose.rotations[j].coeffs()) return false;
  }
  return true;
}

float HostMotionHistory::distance_at_lag(float now, float lag) const {
  float d = 0.0f;
  for (size_t w = 0; w < kWindow.size(); ++w) {
    pose_at(now - kWindow[w] - lag, earlier_);
    d += pose_distance(window_[w], earlier_);
  }
  return d;
}

bool HostMotionHistory::find_cycle(float now, const Pose& now_pose,
                                   const Transform& now_placement) {
  // Every threat recognised at one host pose asks again: the answer is the same.
  if (searched_ && now == now_.time && recorded_ == searched_recorded_ &&
      same_moment(now_pose, now_placement)) {
    return cycle_ > 0.0f;
  }
  searched_ = true;
  searched_recorded_ = recorded_;
  cycle_ = 0.0f;
  now_.time = now;
  now_.pose.root_translation = now_pose.root_translation;
  now_.pose.rotations.assign(now_pose.rotations.begin(), now_pose.rotations.end());
  now_.placement = now_placement;
  if (count_ < 2) return false;
  const float longest = std::min(kLongestCycle, now - kWindow.back() - oldest_time());
  if (longest < kShortestCycle) return false;
  window_.resize(kWindow.size());
  for (size_t w = 0; w < kWindow.size(); ++w) pose_at(now - kWindow[w], window_[w]);
  // The lag that brings the stretch back closest, and how far it went before coming back.
  float best = 0.0f, best_distance = 0.0f, farthest_before_best = 0.0f, farthest = 0.0f;
  for (float lag = kLagStep; lag <= longest; lag += kLagStep) {
    const float d = distance_at_lag(now, lag);
    if (lag >= kShortestCycle && (best == 0.0f || d < best_distance)) {
      best = lag;
      best_distance = d;
      farthest_before_best = farthest;
    }
    farthest = std::max(farthest, d);
  }
  if (best == 0.0f || farthest < kStill) return false;
  if (farthest_before_best < kReturnRatio * best_distance) return false;
  // A frame of phase is a tenth of a radian at a walking foot: the lag to an eighth of a step.
  const float coarse = best;
  for (int k = -kRefineSteps; k <= kRefineSteps; ++k) {
    const float lag = coarse + static_cast<float>(k) * (kLagStep / kRefineSteps);
    if (k == 0 || lag < kShortestCycle || lag > longest) continue;
    const float d = distance_at_lag(now, lag);
    if (d < best_distance) {
      best = lag;
      best_distance = d;
    }
  }
  cycle_ = best;
  return true;
}

void HostMotionHistory::predict(float ahead, Pose& out, Transform& moved) const {
  if (cycle_ <= 0.0f || ahead <= 0.0f) {
    nlerp_poses(now_.pose, now_.pose, 0.0f, out);
    moved = Transform::identity();
    return;
  }
  // Whole cycles, each moving the character as the last one did, then the rest of one from the
  // same phase a cycle ago.
  const float cycle_start = now_.time - cycle_;
  const Transform start_inverse = placement_at(cycle_start).inverse();
  const Transform whole_cycle = start_inverse * now_.placement;
  const auto whole = static_cast<int>(std::floor(ahead / cycle_));
  const float rest = ahead - static_cast<float>(whole) * cycle_;
  moved = Transform::identity();
  for (int i = 0; i < whole; ++i) moved = moved * whole_cycle;
  moved = moved * (start_inverse * placement_at(cycle_start + rest));
  pose_at(cycle_start + rest, out);
}

}  // namespace flinch
