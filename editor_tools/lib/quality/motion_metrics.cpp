// SPDX-License-Identifier: MIT
#include "editor_tools/lib/quality/motion_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

namespace flinch::tools {
namespace {

size_t at(Role r) { return static_cast<size_t>(index_of(r)); }
Vec2 ground(const Vec3& p) { return Vec2(p.x(), p.z()); }
float cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

SoleModel sole_model_for(const Skeleton& skeleton) {
  const Vec3 toe = skeleton.bind_local(index_of(Role::kToeL)).translation;
  const float length = std::hypot(toe.x(), toe.z());
  SoleModel sole;
  sole.toe_height = 0.015f;
  sole.foot_height = sole.toe_height - toe.y();
  sole.heel_back = 0.29f * length;
  sole.toe_front = 0.26f * length;
  sole.width = 0.55f * length;
  return sole;
}

std::vector<Pose> clip_poses(const RawClip& clip, int joint_count) {
  std::vector<Pose> poses;
  const size_t n = static_cast<size_t>(joint_count);
  poses.reserve(static_cast<size_t>(clip.frame_count()));
  for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f) {
    Pose p(joint_count);
    p.root_translation = clip.root_translations[f];
    for (size_t j = 0; j < n; ++j) p.rotations[j] = clip.rotations[f * n + j];
    poses.push_back(std::move(p));
  }
  return poses;
}

ModelFrames model_frames(const Skeleton& skeleton, std::span<const Pose> poses) {
  ModelFrames frames(poses.size(),
                     std::vector<Transform>(static_cast<size_t>(skeleton.joint_count())));
  for (size_t i = 0; i < poses.size(); ++i) local_to_model(skeleton, poses[i], frames[i]);
  return frames;
}

Role foot_role(int side) { return side == kLeftFoot ? Role::kFootL : Role::kFootR; }
Role toe_role(int side) { return side == kLeftFoot ? Role::kToeL : Role::kToeR; }

std::vector<std::array<bool, 2>> contact_flags(const ModelFrames& frames, const SoleModel& sole,
                                               const ContactRule& rule) {
  std::vector<std::array<bool, 2>> flags(frames.size(), {false, false});
  for (size_t f = 0; f < frames.size(); ++f) {
    for (int side = 0; side < 2; ++side) {
      const float heel = frames[f][at(foot_role(side))].translation.y() - sole.foot_height;
      const float toe = frames[f][at(toe_role(side))].translation.y() - sole.toe_height;
      flags[f][static_cast<size_t>(side)] =
          heel <= rule.max_sole_height && toe <= rule.max_sole_height;
    }
  }
  // Drop touches shorter than min_frames: a swing that grazes the threshold is not a plant.
  for (size_t side = 0; side < 2; ++side) {
    size_t f = 0;
    while (f < flags.size()) {
      if (!flags[f][side]) {
        ++f;
        continue;
      }
      size_t end = f;
      while (end < flags.size() && flags[end][side]) ++end;
      if (static_cast<int>(end - f) < rule.min_frames) {
        for (size_t k = f; k < end; ++k) flags[k][side] = false;
      }
      f = end;
    }
  }
  return flags;
}

std::vector<FootPlant> detect_plants(const std::vector<std::array<bool, 2>>& flags) {
  std::vector<FootPlant> plants;
  for (int side = 0; side < 2; ++side) {
    const size_t s = static_cast<size_t>(side);
    for (size_t f = 0; f < flags.size();) {
      if (!flags[f][s]) {
        ++f;
        continue;
      }
      size_t end = f;
      while (end < flags.size() && flags[end][s]) ++end;
      plants.push_back({side, static_cast<int>(f), static_cast<int>(end - 1)});
      f = end;
    }
  }
  return plants;
}

SlideMeasure planted_slide(const ModelFrames& frames, std::span<const FootPlant> plants) {
  SlideMeasure worst;
  for (const FootPlant& p : plants) {
    for (Role r : {foot_role(p.side), toe_role(p.side)}) {
      const Vec2 start = ground(frames[static_cast<size_t>(p.first)][at(r)].translation);
      for (int f = p.first; f <= p.last; ++f) {
        const float d = (ground(frames[static_cast<size_t>(f)][at(r)].translation) - start).norm();
        if (d > worst.max_m) worst = {d, p.side, p.first, p.last};
      }
    }
  }
  return worst;
}

GroundMeasure lowest_sole(const ModelFrames& frames, const SoleModel& sole) {
  GroundMeasure lowest{std::numeric_limits<float>::infinity(), -1, -1};
  for (size_t f = 0; f < frames.size(); ++f) {
    for (int side = 0; side < 2; ++side) {
      const float heel = frames[f][at(foot_role(side))].translation.y() - sole.foot_height;
      const float toe = frames[f][at(toe_role(side))].translation.y() - sole.toe_height;
      const float h = std::min(heel, toe);
      if (h < lowest.lowest_m) lowest = {h, static_cast<int>(f), side};
    }
  }
  if (frames.empty()) lowest.lowest_m = 0.0f;
  return lowest;
}
std::array<Vec2, 4> footprint(std::span<const Transform> model, int side, const SoleModel& sole) {
  const Transform& foot = model[at(foot_role(side))];
  const Transform& toe = model[at(toe_role(side))];
  const Vec2 ankle = ground(foot.translation);
  const Vec2 ball = ground(toe.translation);
  Vec2 forward = ball - ankle;
  if (forward.norm() < 1e-4f) forward = ground(foot.rotation * kForward);
  if (forward.norm() < 1e-6f) forward = Vec2(0.0f, 1.0f);
  forward.normalize();
  const Vec2 across(forward.y(), -forward.x());
  const Vec2 heel = ankle - sole.heel_back * forward;
  const Vec2 tip = ball + sole.toe_front * forward;
  const float w = 0.5f * sole.width;
  return {heel - w * across, tip - w * across, tip + w * across, heel + w * across};
}

std::vector<Vec2> convex_hull(std::vector<Vec2> points) {
  std::sort(points.begin(), points.end(), [](const Vec2& a, const Vec2& b) {
    return std::tie(a.x(), a.y()) < std::tie(b.x(), b.y());
  });
  if (points.size() < 3) return points;
  std::vector<Vec2> hull(2 * points.size());
  size_t k = 0;
  // Andrew's monotone chain: lower hull left to right, then upper hull right to left.
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross2(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0.0f) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i > 0; --i) {
    while (k >= lower && cross2(hull[k - 1] - hull[k - 2], points[i - 1] - hull[k - 2]) <= 0.0f) {
      --k;
    }
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

float signed_distance_inside(std::span<const Vec2> hull, const Vec2& p) {
  if (hull.empty()) return -std::numeric_limits<float>::infinity();
  if (hull.size() == 1) return -(p - hull[0]).norm();
  bool inside = hull.size() >= 3;
  float nearest = std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vec2& a = hull[i];
    const Vec2& b = hull[(i + 1) % hull.size()];
    const Vec2 ab = b - a;
    if (cross2(ab, p - a) < 0.0f) inside = false;
    const float t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12f), 0.0f, 1.0f);
    nearest = std::min(nearest, (p - (a + t * ab)).norm());
  }
  return inside ? nearest : -nearest;
}

SupportMeasure support_margin(const BodyModel& body, const ModelFrames& frames,
                              const std::vector<std::array<bool, 2>>& contacts,
                              const SoleModel& sole, bool single) {
  SupportMeasure m{std::numeric_limits<float>::infinity(), -1, 0};
  for (size_t f = 0; f < frames.size(); ++f) {
    const int down = static_cast<int>(contacts[f][0]) + static_cast<int>(contacts[f][1]);
    if (down != (single ? 1 : 2)) continue;
    std::vector<Vec2> corners;
    for (int side = 0; side < 2; ++side) {
      if (!contacts[f][static_cast<size_t>(side)]) continue;
      for (const Vec2& c : footprint(frames[f], side, sole)) corners.push_back(c);
    }
    const std::vector<Vec2> hull = convex_hull(corners);
    const float d = signed_distance_inside(hull, ground(center_of_mass(body, frames[f])));
    ++m.frames_checked;
    if (d < m.min_margin_m) {
      m.min_margin_m = d;
      m.frame = static_cast<int>(f);
    }
  }
  if (m.frames_checked == 0) m.min_margin_m = 0.0f;
  return m;
}

FlightMeasure flight(const std::vector<std::array<bool, 2>>& contacts, float dt) {
  FlightMeasure m;
  for (size_t f = 0; f < contacts.size();) {
    if (contacts[f][0] || contacts[f][1]) {
      ++f;
      continue;
    }
    size_t end = f;
    while (end < contacts.size() && !contacts[end][0] && !contacts[end][1]) ++end;
    const float length = static_cast<float>(end - f) * dt;
    m.total_s += length;
    if (length > m.longest_s) {
      m.longest_s = length;
      m.first = static_cast<int>(f);
      m.last = static_cast<int>(end - 1);
    }
    f = end;
  }
  return m;
}
float max_joint_distance(std::span<const Transform> a, std::span<const Transform> b) {
  float d = 0.0f;
  for (size_t j = 0; j < std::min(a.size(), b.size()); ++j) {
    d = std::max(d, (a[j].translation - b[j].translation).norm());
  }
  return d;
}

float mean_joint_distance(const ModelFrames& a, const ModelFrames& b, int samples) {
  if (a.empty() || b.empty() || samples < 2) return 0.0f;
  auto position = [](const ModelFrames& m, float u, size_t joint) {
    const float x = u * static_cast<float>(m.size() - 1);
    const size_t f0 = std::min(static_cast<size_t>(x), m.size() - 1);
    const size_t f1 = std::min(f0 + 1, m.size() - 1);
    const float w = x - static_cast<float>(f0);
    return Vec3((1.0f - w) * m[f0][joint].translation + w * m[f1][joint].translation);
  };
  const size_t joints = std::min(a[0].size(), b[0].size());
  double sum = 0.0;
  for (int s = 0; s < samples; ++s) {
    const float u = static_cast<float>(s) / static_cast<float>(samples - 1);
    for (size_t j = 0; j < joints; ++j) sum += (position(a, u, j) - position(b, u, j)).norm();
  }
  return static_cast<float>(sum / (static_cast<double>(samples) * static_cast<double>(joints)));
}

LoopSeam loop_seam(const ModelFrames& frames, float dt) {
  LoopSeam seam;
  const size_t n = frames.size();
  if (n < 3) return seam;
  const size_t joints = frames[0].size();
  auto p = [&](size_t f, size_t j) { return frames[f][j].translation; };
  for (size_t j = 0; j < joints; ++j) {
    seam.position_gap_m = std::max(seam.position_gap_m, (p(n - 1, j) - p(0, j)).norm());
    const Vec3 v_end = (p(n - 1, j) - p(n - 2, j)) / dt;
    const Vec3 v_start = (p(1, j) - p(0, j)) / dt;
    seam.velocity_jump_m_s = std::max(seam.velocity_jump_m_s, (v_start - v_end).norm());
    for (size_t f = 1; f + 1 < n; ++f) {
      const Vec3 jump = (p(f + 1, j) - 2.0f * p(f, j) + p(f - 1, j)) / dt;
      seam.max_interior_jump_m_s = std::max(seam.max_interior_jump_m_s, jump.norm());
    }
  }
  return seam;
}
}  // namespace flinch::tools
