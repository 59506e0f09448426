// SPDX-License-Identifier: MIT
#include "runtime/anim/clip.h"

#include <cassert>
#include <cmath>

#include "runtime/anim/humanoid.h"

namespace flinch {

Status RawClip::validate(int joint_count) const {
  const std::string where = "clip '" + name + "'";
  if (name.empty()) return make_error(ErrorCode::kInvalidArgument, "clip has an empty name");
  if (!std::isfinite(frame_rate) || frame_rate <= 0.0f || frame_rate > 1000.0f) {
    return make_error(
        ErrorCode::kInvalidArgument,
        where + ": frame rate " + std::to_string(frame_rate) + " is not in (0, 1000] Hz");
  }
  if (frame_count() < 2) {
    return make_error(ErrorCode::kInvalidArgument, where + ": needs at least 2 frames");
  }
  const size_t expected = static_cast<size_t>(frame_count()) * static_cast<size_t>(joint_count);
  if (rotations.size() != expected) {
    return make_error(ErrorCode::kInvalidArgument,
                      where + ": has " + std::to_string(rotations.size()) +
                          " rotations, expected " + std::to_string(expected) +
                          " (frames × joints)");
  }
  for (size_t f = 0; f < root_translations.size(); ++f) {
    if (!is_finite(root_translations[f])) {
      return make_error(ErrorCode::kInvalidArgument, where + ": root translation of frame " +
                                                         std::to_string(f) +
                                                         " is not finite (NaN or Inf)");
    }
  }
  for (size_t i = 0; i < rotations.size(); ++i) {
    const Quat& q = rotations[i];
    const std::string at = where + ": frame " +
                           std::to_string(i / static_cast<size_t>(joint_count)) + " joint " +
                           std::to_string(i % static_cast<size_t>(joint_count));
    if (!is_finite(q)) return make_error(ErrorCode::kInvalidArgument, at + ": rotation is NaN/Inf");
    if (std::abs(q.norm() - 1.0f) > 1e-3f) {
      return make_error(ErrorCode::kInvalidArgument, at + ": rotation is not unit length");
    }
  }
  if (name.size() > kMaxNameLength || tags.action.size() > kMaxNameLength) {
    return make_error(ErrorCode::kInvalidArgument, where + ": name or action longer than " +
                                                       std::to_string(kMaxNameLength) + " bytes");
  }
  if (!std::isfinite(tags.apex_time)) {
    return make_error(ErrorCode::kInvalidArgument, where + ": apex time is NaN/Inf");
  }
  if (tags.apex_time >= 0.0f && tags.apex_time > duration() + 1e-4f) {
    return make_error(
        ErrorCode::kInvalidArgument,
        where + ": apex time " + std::to_string(tags.apex_time) + " s is past the clip's duration");
  }
  return Status::success();
}

Result<Clip> Clip::build(const RawClip& raw, int joint_count, std::pmr::memory_resource* memory) {
  if (Status s = raw.validate(joint_count); !s) return s.error();
  Clip clip(memory);
  clip.name_ = raw.name;
  clip.frame_rate_ = raw.frame_rate;
  clip.frame_count_ = raw.frame_count();
  clip.joint_count_ = joint_count;
  clip.looping_ = raw.looping;
  clip.tags_ = raw.tags;
  clip.root_translations_.assign(raw.root_translations.begin(), raw.root_translations.end());
  clip.rotations_.reserve(raw.rotations.size());
  for (const Quat& q : raw.rotations) clip.rotations_.push_back(canonical_unit(q));
  return clip;
}

void Clip::frame_pose(int frame, Pose& out) const {
  assert(out.joint_count() == joint_count_);
  const auto rotations = frame_rotations(frame);
  std::copy(rotations.begin(), rotations.end(), out.rotations.begin());
  out.root_translation = root_translation(frame);
}

void Clip::sample(float time, Pose& out) const {
  assert(out.joint_count() == joint_count_);
  const float d = duration();
  float t = std::isfinite(time) ? time : 0.0f;
  if (looping_) {
    t = std::fmod(t, d);
    if (t < 0.0f) t += d;
  } else {
    t = std::clamp(t, 0.0f, d);
  }
  const float x = t * frame_rate_;
  int f0 = static_cast<int>(std::floor(x));
  f0 = std::clamp(f0, 0, frame_count_ - 1);
  const int f1 = std::min(f0 + 1, frame_count_ - 1);
  const float alpha = std::clamp(x - static_cast<float>(f0), 0.0f, 1.0f);
  const auto a = frame_rotations(f0);
  const auto b = frame_rotations(f1);
  for (size_t j = 0; j < a.size(); ++j) out.rotations[j] = nlerp_shortest(a[j], b[j], alpha);
  out.root_translation =
      root_translation(f0) + alpha * (root_translation(f1) - root_translation(f0));
}

RawClip Clip::to_raw() const {
  RawClip raw;
  raw.name = std::string(name_);
  raw.frame_rate = frame_rate_;
  raw.looping = looping_;
  raw.tags = tags_;
  raw.root_translations.assign(root_translations_.begin(), root_translations_.end());
  raw.rotations.assign(rotations_.begin(), rotations_.end());
  return raw;
}

namespace {

constexpr std::string_view kMirrorSuffix = "_mirror";

// Reflection across x = 0 conjugates a rotation by diag(-1,1,1): the axis (x,y,z) becomes
// (x,-y,-z) (an axial vector) and the angle keeps its sign.
Quat mirror_rotation(const Quat& q) { return Quat(q.w(), q.x(), -q.y(), -q.z()); }

std::string mirror_name(const std::string& name) {
  if (name.size() > kMirrorSuffix.size() &&
      name.compare(name.size() - kMirrorSuffix.size(), kMirrorSuffix.size(), kMirrorSuffix) == 0) {
    return name.substr(0, name.size() - kMirrorSuffix.size());
  }
  return name + std::string(kMirrorSuffix);
}

}  // namespace

void mirror_pose(const Pose& in, Pose& out) {
  assert(in.joint_count() == kRoleCount && out.joint_count() == kRoleCount && &in != &out);
  for (Role role : all_roles()) {
    out.rotations[static_cast<size_t>(index_of(mirror_role(role)))] =
        mirror_rotation(in.rotations[static_cast<size_t>(index_of(role))]);
  }
  out.root_translation =
      Vec3(-in.root_translation.x(), in.root_translation.y(), in.root_translation.z());
}

RawClip mirror_clip(const RawClip& clip) {
  RawClip out = clip;
  out.name = mirror_name(clip.name);
  out.tags.direction = mirror_direction(clip.tags.direction);
  for (Vec3& p : out.root_translations) p.x() = -p.x();
  const size_t n = static_cast<size_t>(kRoleCount);
  for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f) {
    for (Role role : all_roles()) {
      out.rotations[f * n + static_cast<size_t>(index_of(mirror_role(role)))] =
          mirror_rotation(clip.rotations[f * n + static_cast<size_t>(index_of(role))]);
    }
  }
  return out;
}

}  // namespace flinch
