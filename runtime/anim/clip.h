// SPDX-License-Identifier: MIT
// A clip: poses of one skeleton sampled at a fixed rate. RawClip is editable; Clip is immutable.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/anim/clip_tags.h"
#include "runtime/anim/math.h"
#include "runtime/anim/pose.h"
#include "runtime/core/containers.h"
#include "runtime/core/result.h"

namespace flinch {

class Skeleton;

struct RawClip {
  std::string name;
  float frame_rate = 30.0f;  ///< Samples per second. [Units: Hz] [Limit: > 0, <= 1000]
  bool looping = false;      ///< A loop's last frame equals its first.
  ClipTags tags;
  std::vector<Vec3> root_translations;  ///< One per frame. [Units: m]
  std::vector<Quat> rotations;          ///< frame_count × joint_count, frame-major.

  int frame_count() const { return static_cast<int>(root_translations.size()); }
  float duration() const {
    return frame_count() > 1 ? static_cast<float>(frame_count() - 1) / frame_rate : 0.0f;
  }

  /// Rules: non-empty name; frame rate finite, > 0 and <= 1000; at least 2 frames; rotations
  /// hold frame_count × joint_count entries; every value finite and every rotation unit length
  /// (within 1e-3); apex time, if set, within [0, duration].
  Status validate(int joint_count) const;
};

class Clip {
 public:
  static Result<Clip> build(const RawClip& raw, int joint_count,
                            std::pmr::memory_resource* memory = default_resource());

  Clip(Clip&&) noexcept = default;
  Clip& operator=(Clip&&) noexcept = default;
  Clip(const Clip&) = delete;
  Clip& operator=(const Clip&) = delete;

  std::string_view name() const { return name_; }
  float frame_rate() const { return frame_rate_; }
  int frame_count() const { return frame_count_; }
  int joint_count() const { return joint_count_; }
  float duration() const { return static_cast<float>(frame_count_ - 1) / frame_rate_; }
  bool looping() const { return looping_; }
  const ClipTags& tags() const { return tags_; }

  const Vec3& root_translation(int frame) const {
    return root_translations_[static_cast<size_t>(frame)];
  }
  std::span<const Quat> frame_rotations(int frame) const {
    return std::span<const Quat>(rotations_)
        .subspan(static_cast<size_t>(frame) * static_cast<size_t>(joint_count_),
                 static_cast<size_t>(joint_count_));
  }
  /// The pose at `frame` into `out` (sized to joint_count()).
  void frame_pose(int frame, Pose& out) const;

  /// The pose at `time` seconds: the two nearest frames interpolated (nlerp_shortest). Non-looping
  /// clips clamp to [0, duration]; looping clips wrap. `out` must hold joint_count() rotations;
  /// allocates nothing.
  void sample(float time, Pose& out) const;

  RawClip to_raw() const;

 private:
  explicit Clip(std::pmr::memory_resource* memory)
      : name_(memory), root_translations_(memory), rotations_(memory) {}

  String name_;
  float frame_rate_ = 30.0f;
  int frame_count_ = 0;
  int joint_count_ = 0;
  bool looping_ = false;
  ClipTags tags_;
  Vector<Vec3> root_translations_;
  Vector<Quat> rotations_;
};

/// Left/right mirror of a clip of the canonical skeleton across the x = 0 plane: left and right
/// joints swap, rotations (w,x,y,z) become (w,x,-y,-z), root x negates, the direction tag mirrors
/// and the name gains (or loses) the suffix "_mirror". mirror_clip(mirror_clip(c)) == c.
RawClip mirror_clip(const RawClip& clip);
/// Mirror of one canonical pose (same rules).
void mirror_pose(const Pose& in, Pose& out);

}  // namespace flinch
