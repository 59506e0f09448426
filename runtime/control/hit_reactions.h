// SPDX-License-Identifier: MIT
// Hit reactions (issue 19): once a contact is over, the character plays a reaction to it (the
// head recoiling, a hand to the hit spot, the trunk flinching, a limp step) instead of the motion
// it was hit in. The clips are a library of their own (assets/reactions.flib, authored from
// assets/library/reactions/), apart from the anticipation library whose clip indices are the
// classifier's labels. One is chosen by the region of the segment touched first, the side the
// hit came from and how hard it was.
#pragma once

#include <array>
#include <cstdint>

#include "runtime/anim/clip_tags.h"
#include "runtime/anim/library.h"
#include "runtime/anim/math.h"
#include "runtime/body/body_model.h"
#include "runtime/core/result.h"

namespace flinch {

class HitReactions {
 public:
  /// A hit whose impulse is at least this large plays the exaggerated clip of its cell, a
  /// lighter one the mild clip: about a 0.4 kg ball at 10 m/s, the middle of the default
  /// bake's throws (0.2..0.6 kg at 5..20 m/s give 1.5..20 N·s). [Units: N·s]
  static constexpr float kStrongImpulse = 6.0f;

  /// The reactions of `reactions` for a character of `skeleton`. Fails, naming what, when the
  /// library's skeleton is not the character's (the same joints, bind pose within 1 mm and
  /// 0.1 degree) or it holds no reaction clip (a non-idle clip tagged with a region).
  static Result<HitReactions> create(const Library& reactions, const Skeleton& skeleton);

  /// The clip of library() to play after a hit that first touched `first` with the total
  /// impulse `impulse` (the character's model frame: front +Z, left +X): its region's clip from
  /// that side and of that strength; failing that, the other strength, then the region's clip
  /// from the nearest side. -1 when the library has nothing for the region.
  int choose(Segment first, const Vec3& impulse) const;

  /// The side a hit with `impulse` came from (front, back, left or right: the ball pushes away
  /// from where it came). A vertical hit counts as from the front.
  static Direction side_of(const Vec3& impulse);

  const Library& library() const { return *library_; }

 private:
  explicit HitReactions(const Library& reactions) : library_(&reactions) { cells_.fill(-1); }
  static size_t cell(Region r, Direction d, Intensity i) {
    return (static_cast<size_t>(r) * kDirectionCount + static_cast<size_t>(d)) * kIntensityCount +
           static_cast<size_t>(i);
  }

  const Library* library_;
  std::array<int16_t, static_cast<size_t>(kRegionCount* kDirectionCount* kIntensityCount)> cells_;
};

}  // namespace flinch
