// SPDX-License-Identifier: MIT
#include "common/walk_cycle.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sample_files {
namespace {

float angle_between(const Quat& a, const Quat& b) {
  const float d = std::abs(a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w);
  return 2.0f * std::acos(std::min(d, 1.0f));
}

Quat nlerp(const Quat& a, const Quat& b, float w) {
  const float sign = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w < 0.0f ? -1.0f : 1.0f;
  return normalized(Quat{a.x + w * (sign * b.x - a.x), a.y + w * (sign * b.y - a.y),
                         a.z + w * (sign * b.z - a.z), a.w + w * (sign * b.w - a.w)});
}

Quat yaw(float angle) { return Quat{0.0f, std::sin(0.5f * angle), 0.0f, std::cos(0.5f * angle)}; }

}  // namespace

bool WalkCycle::cut(const MocapClip& take, float from_s, float to_s) {
  const float rate = take.frame_rate;
  const int first = std::max(0, static_cast<int>(from_s * rate));
  const int last =
      std::min(static_cast<int>(take.frames.size()) - 1, static_cast<int>(to_s * rate));
  const int min_gap = static_cast<int>(0.8f * rate);
  const int max_gap = static_cast<int>(1.6f * rate);
  // Poses compared with the root seen from its own placement.
  auto local_root = [&](int f) {
    return relative_to(ground_placement(take.frames[f][0]), take.frames[f][0]);
  };
  float best = std::numeric_limits<float>::infinity();
  int best_a = -1;
  int best_b = -1;
  for (int a = first; a <= last; ++a) {
    for (int b = a + min_gap; b <= std::min(last, a + max_gap); ++b) {
      float d = angle_between(local_root(a).rotation, local_root(b).rotation);
      for (size_t j = 1; j < take.frames[a].size(); ++j) {
        d += angle_between(take.frames[a][j].rotation, take.frames[b][j].rotation);
      }
      if (d < best) {
        best = d;
        best_a = a;
        best_b = b;
      }
    }
  }
  if (best_a < 0) return false;
  frame_rate_ = rate;
  period_ = static_cast<float>(best_b - best_a) / rate;
  const Rigid origin_inverse = inverse(ground_placement(take.frames[best_a][0]));
  frames_.clear();
  placements_.clear();
  for (int f = best_a; f <= best_b; ++f) {
    const Rigid placement = ground_placement(take.frames[f][0]);
    std::vector<Rigid> local = take.frames[f];
    local[0] = relative_to(placement, take.frames[f][0]);
    frames_.push_back(std::move(local));
    placements_.push_back(compose(origin_inverse, placement));
  }
  // Motion capture rarely has its floor at y = 0: the lowest any joint goes over the cycle is
  // the floor the feet walk on, and the root comes down by as much.
  float floor = std::numeric_limits<float>::infinity();
  std::vector<Rigid> model;
  for (const std::vector<Rigid>& local : frames_) {
    model.resize(local.size());
    for (size_t j = 0; j < local.size(); ++j) {
      const int parent = take.skeleton.parents[j];
      model[j] = parent < 0 ? local[j] : compose(model[static_cast<size_t>(parent)], local[j]);
      floor = std::min(floor, model[j].translation.y);
    }
  }
  for (std::vector<Rigid>& local : frames_) local[0].translation.y -= floor;
  cycle_motion_ = placements_.back();
  // The cycle's last frame is its first again: drop it, so that sampling loops without a repeat.
  frames_.pop_back();
  placements_.pop_back();
  return true;
}

float WalkCycle::speed() const {
  return period_ > 0.0f ? length(cycle_motion_.translation) / period_ : 0.0f;
}

void WalkCycle::frame_at(int f, float w, std::vector<Rigid>& local) const {
  const int n = static_cast<int>(frames_.size());
  const std::vector<Rigid>& a = frames_[static_cast<size_t>(f)];
  const std::vector<Rigid>& b = frames_[static_cast<size_t>((f + 1) % n)];
  local.resize(a.size());
  for (size_t j = 0; j < a.size(); ++j) {
    local[j].rotation = nlerp(a[j].rotation, b[j].rotation, w);
    local[j].translation = a[j].translation + w * (b[j].translation - a[j].translation);
  }
}

void WalkCycle::sample(float t, float turn_rate, Rigid& placement,
                       std::vector<Rigid>& local) const {
  const int n = static_cast<int>(frames_.size());
  const float frames = std::max(t, 0.0f) * frame_rate_;
  const int whole = static_cast<int>(std::floor(frames));
  const float w = frames - static_cast<float>(whole);
  const int cycles = whole / n;
  const int f = whole % n;
  frame_at(f, w, local);
  // Whole cycles of root motion, then this frame's share of the next.
  Rigid at = Rigid{};
  for (int c = 0; c < cycles; ++c) at = compose(at, cycle_motion_);
  const Rigid& pa = placements_[static_cast<size_t>(f)];
  const Rigid& pb = f + 1 < n ? placements_[static_cast<size_t>(f + 1)] : cycle_motion_;
  const Rigid within{nlerp(pa.rotation, pb.rotation, w),
                     pa.translation + w * (pb.translation - pa.translation)};
  at = compose(at, within);
  // The turn bends the path: the heading turns at turn_rate, and the walk follows it. For a
  // smooth circle, the position integrates the turned forward motion.
  if (turn_rate != 0.0f) {
    const float speed_now = speed();
    const float angle = turn_rate * t;
    const float radius = speed_now / turn_rate;
    at.translation = Vec3{radius * (1.0f - std::cos(angle)), 0.0f, radius * std::sin(angle)};
    at.rotation =
        normalized(yaw(angle) * yaw(2.0f * std::atan2(within.rotation.y, within.rotation.w)));
  }
  placement = at;
}

}  // namespace sample_files
