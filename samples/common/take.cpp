// SPDX-License-Identifier: MIT
#include "common/take.h"

#include <cctype>
#include <cmath>
#include <set>

namespace sample_files {
namespace {

constexpr float kMaxFrameRate = 1000.0f;
constexpr float kUnitTolerance = 1e-3f;

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string rigid_problem(const Rigid& r) {
  const Quat& q = r.rotation;
  if (!finite(r.translation)) return "the translation is not finite";
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) {
    return "the rotation is not finite";
  }
  const float norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (std::abs(norm - 1.0f) > kUnitTolerance) {
    return "the rotation is not unit length (norm " + std::to_string(norm) + ")";
  }
  return {};
}

std::string skeleton_problem(const TakeSkeleton& s) {
  const size_t n = s.names.size();
  if (n == 0) return "the skeleton has no joints";
  if (s.parents.size() != n || s.bind_local.size() != n) {
    return "the skeleton has " + std::to_string(n) + " names, " + std::to_string(s.parents.size()) +
           " parents and " + std::to_string(s.bind_local.size()) + " bind transforms";
  }
  std::set<std::string> seen;
  for (size_t j = 0; j < n; ++j) {
    const std::string joint = "joint " + std::to_string(j) + " '" + s.names[j] + "'";
    if (s.names[j].empty()) return "joint " + std::to_string(j) + " has no name";
    for (char c : s.names[j]) {
      if (std::isspace(static_cast<unsigned char>(c))) return joint + ": white space in the name";
    }
    if (!seen.insert(s.names[j]).second) return joint + ": the name is used twice";
    const int32_t parent = s.parents[j];
    if (j == 0 && parent != -1) return joint + ": joint 0 must be the root (parent -1)";
    if (j > 0 && (parent < 0 || static_cast<size_t>(parent) >= j)) {
      return joint + ": the parent " + std::to_string(parent) + " is not an earlier joint";
    }
    if (std::string p = rigid_problem(s.bind_local[j]); !p.empty()) return joint + " bind: " + p;
  }
  return {};
}

}  // namespace

std::string take_problem(const Take& take) {
  if (std::string p = skeleton_problem(take.skeleton); !p.empty()) return p;
  if (!(take.frame_rate > 0.0f && take.frame_rate <= kMaxFrameRate)) {
    return "the frame rate " + std::to_string(take.frame_rate) + " is not in (0, 1000]";
  }
  if (take.frames.empty()) return "the take has no frames";
  if (!take.ball.empty() && take.ball.size() != take.frames.size()) {
    return "the ball track has " + std::to_string(take.ball.size()) + " frames for " +
           std::to_string(take.frames.size()) + " poses";
  }
  const size_t joints = take.skeleton.names.size();
  for (size_t f = 0; f < take.frames.size(); ++f) {
    const std::string frame = "frame " + std::to_string(f);
    if (take.frames[f].size() != joints) {
      return frame + " has " + std::to_string(take.frames[f].size()) + " transforms for " +
             std::to_string(joints) + " joints";
    }
    for (size_t j = 0; j < joints; ++j) {
      if (std::string p = rigid_problem(take.frames[f][j]); !p.empty()) {
        return frame + ", joint '" + take.skeleton.names[j] + "': " + p;
      }
    }
    if (!take.ball.empty() &&
        (!finite(take.ball[f].position) || !std::isfinite(take.ball[f].radius_m))) {
      return frame + ": the ball's position or radius is not finite";
    }
  }
  return {};
}

std::vector<Rigid> scene_transforms(const Take& take, size_t frame) {
  const TakeSkeleton& s = take.skeleton;
  const std::vector<Rigid>& local = take.frames[frame];
  std::vector<Rigid> scene(local.size());
  scene[0] = local[0];
  for (size_t j = 1; j < local.size(); ++j) {
    const Rigid joint{local[j].rotation, s.bind_local[j].translation};
    scene[j] = compose(scene[static_cast<size_t>(s.parents[j])], joint);
  }
  return scene;
}

std::vector<Rigid> rest_transforms(const TakeSkeleton& skeleton) {
  std::vector<Rigid> rest(skeleton.bind_local.size());
  rest[0] = skeleton.bind_local[0];
  for (size_t j = 1; j < rest.size(); ++j) {
    rest[j] = compose(rest[static_cast<size_t>(skeleton.parents[j])], skeleton.bind_local[j]);
  }
  return rest;
}

std::vector<std::vector<int>> joint_children(const TakeSkeleton& skeleton) {
  std::vector<std::vector<int>> children(skeleton.names.size());
  for (size_t j = 1; j < skeleton.parents.size(); ++j) {
    children[static_cast<size_t>(skeleton.parents[j])].push_back(static_cast<int>(j));
  }
  return children;
}

}  // namespace sample_files
