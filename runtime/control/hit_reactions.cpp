// SPDX-License-Identifier: MIT
#include "runtime/control/hit_reactions.h"

#include <cmath>
#include <string>

#include "runtime/selection/features.h"

namespace flinch {
namespace {

constexpr float kBindTolerance = 1e-3f;                          // m
constexpr float kBindAngleTolerance = 0.1f * 3.14159265f / 180;  // rad

Status same_skeleton(const Skeleton& a, const Skeleton& b) {
  if (a.joint_count() != b.joint_count()) {
    return Error{ErrorCode::kInvalidArgument,
                 "the reactions' skeleton has " + std::to_string(a.joint_count()) +
                     " joints; the character's has " + std::to_string(b.joint_count())};
  }
  for (int j = 0; j < a.joint_count(); ++j) {
    const Transform& ta = a.bind_local(j);
    const Transform& tb = b.bind_local(j);
    const bool same = a.name(j) == b.name(j) && a.parent(j) == b.parent(j) &&
                      (ta.translation - tb.translation).norm() <= kBindTolerance &&
                      ta.rotation.angularDistance(tb.rotation) <= kBindAngleTolerance;
    if (!same) {
      return Error{ErrorCode::kInvalidArgument,
                   "the reactions' skeleton differs from the character's at joint " +
                       std::to_string(j) + " ('" + std::string(a.name(j)) + "')"};
    }
  }
  return {};
}

// The other sides of a cell, nearest first: the next ones round, then the opposite.
constexpr std::array<std::array<Direction, 4>, 4> kSidesByNearness{{
    {Direction::kFront, Direction::kLeft, Direction::kRight, Direction::kBack},
    {Direction::kLeft, Direction::kFront, Direction::kBack, Direction::kRight},
    {Direction::kBack, Direction::kLeft, Direction::kRight, Direction::kFront},
    {Direction::kRight, Direction::kFront, Direction::kBack, Direction::kLeft},
}};

}  // namespace

Result<HitReactions> HitReactions::create(const Library& reactions, const Skeleton& skeleton) {
  if (Status s = same_skeleton(reactions.skeleton(), skeleton); !s.ok()) return s.error();
  HitReactions out(reactions);
  bool any = false;
  for (int i = 0; i < reactions.clip_count(); ++i) {
    const ClipTags& tags = reactions.clip(i).tags();
    if (tags.is_idle || tags.region == Region::kNone) continue;
    const Intensity intensity =
        tags.intensity == Intensity::kExaggerated ? Intensity::kExaggerated : Intensity::kMild;
    int16_t& slot = out.cells_[cell(tags.region, tags.direction, intensity)];
    if (slot < 0) slot = static_cast<int16_t>(i);  // the first of a cell, in library order
    any = true;
  }
  if (!any) {
    return Error{ErrorCode::kInvalidArgument,
                 "the reactions library holds no reaction clip (a clip tagged with a region)"};
  }
  return out;
}

Direction HitReactions::side_of(const Vec3& impulse) {
  // Where the hit came from: against the push.
  const float from_x = -impulse.x(), from_z = -impulse.z();
  if (std::abs(from_x) < 1e-6f && std::abs(from_z) < 1e-6f) return Direction::kFront;
  if (std::abs(from_z) >= std::abs(from_x)) {
    return from_z > 0.0f ? Direction::kFront : Direction::kBack;
  }
  return from_x > 0.0f ? Direction::kLeft : Direction::kRight;
}

int HitReactions::choose(Segment first, const Vec3& impulse) const {
  const Region region = region_of(first);
  const Direction side = side_of(impulse);
  const Intensity strength =
      impulse.norm() >= kStrongImpulse ? Intensity::kExaggerated : Intensity::kMild;
  const Intensity other = strength == Intensity::kMild ? Intensity::kExaggerated : Intensity::kMild;
  for (const auto& sides : kSidesByNearness) {
    if (sides[0] != side) continue;
    for (Direction d : sides) {
      for (Intensity i : {strength, other}) {
        if (const int16_t clip = cells_[cell(region, d, i)]; clip >= 0) return clip;
      }
    }
  }
  return -1;
}

}  // namespace flinch
