// SPDX-License-Identifier: MIT
// Roles found joint by joint, and roles derived where a skeleton has no joint for them: the parts
// of joint-name matching (joint_aliases.h) that do not depend on one whole naming convention.
//
// Each joint's name is read as words ("LeftUpLeg" -> left + "upleg", "upper_arm.L" -> left +
// "upperarm", "spine.001" -> "spine", "lShldrBend" -> left + "shldrbend"), each word names a part
// of the body (hip/pelvis, spine/abdomen/chest, upper arm/shoulder/shldr, forearm/elbow/lowerarm,
// toe/toes/toebase, ...), and each role takes its joint from the chain its parent role starts:
// the forearm below the chest, the upper arm the last upper-arm joint above the forearm, the
// clavicle the last clavicle joint above that, and so on. A name without a side marker gets its
// side from where the joint is (left of the body's mid-plane or right of it).
#pragma once

#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/anim/retarget.h"

namespace flinch {

/// What a joint's name says about its place in the body.
struct JointName {
  std::string word;     ///< Lower-case words without side markers, digits or separators ("upleg").
  int side = 0;         ///< +1 left, -1 right, 0 no side marker.
  bool helper = false;  ///< A twist, IK, end, nub or pole joint: never a role by name.
};

/// Reads a joint name (namespace prefixes as in normalize_joint_name are dropped first).
JointName read_joint_name(std::string_view name);

/// The rest-pose geometry both joint matchers read (the convention tables and the words): a
/// skeleton's hierarchy and joint positions, and what "on each other" means for its size.
class SkeletonGeometry {
 public:
  explicit SkeletonGeometry(const SourceSkeleton& skeleton);

  int count() const { return skeleton_.joint_count(); }
  int parent(int j) const { return skeleton_.parents[static_cast<size_t>(j)]; }
  Vec3 position(int j) const { return skeleton_.rest_global[static_cast<size_t>(j)].translation; }
  /// 1% of the largest side of the rest pose's bounding box: two joints this close are "on"
  /// each other, and a joint this close to the mid-plane has no side.
  float near() const { return near_; }

  /// True when `ancestor` is above `j` (a strict ancestor); every joint descends from -1.
  bool descends_from(int j, int ancestor) const;
  /// True when the two joints are "on" each other at rest.
  bool coincide(int a, int b) const { return (position(a) - position(b)).norm() <= near(); }

 private:
  const SourceSkeleton& skeleton_;
  float near_ = 0.0f;
};

/// Sets the spine, chest and neck from `path`, the joints from the pelvis to the head (both
/// excluded, root first). Neck joints are those `is_neck` accepts; torso joints those `is_torso`
/// accepts below the first neck joint. The spine is the first torso joint off the pelvis (a
/// zero-length first bone, CMU's LowerBack on the hips, would give the canonical pelvis no
/// length), the chest the last, the neck the first neck joint off the chest; `coincide(a, b)`
/// says two joints are "on" each other. Shared by the convention tables and the word matcher.
void pick_torso_chain(std::span<const int> path, int pelvis,
                      const std::function<bool(int)>& is_torso,
                      const std::function<bool(int)>& is_neck,
                      const std::function<bool(int, int)>& coincide, RoleMap& map);

/// Every role found joint by joint (convention "joint_names"); the result may be incomplete.
RoleMap match_joint_words(const SourceSkeleton& skeleton);

/// The roles a skeleton must have joints for; the others can be derived.
bool role_is_required(Role role);

/// A joint Flinch adds to a skeleton to carry a derived role: a point fixed in `parent`'s frame.
struct AddedJoint {
  Role role;
  int parent = -1;
  Transform rest_local;  ///< In `parent`'s rest frame, in the skeleton's units; no rotation.
  std::string name;      ///< "flinch_derived_<role>".
};

/// Fills the roles `map` leaves empty that can be derived, marking them RoleMatch::kDerived:
///   clavicle -> the chest's joint (a rigid shoulder girdle);
///   hand / toe -> the forearm's / foot's only child (its End Site), else a point placed along
///     the forearm / ahead of the ankle by the body's proportions;
///   chest -> a point halfway up the single spine joint's segment, when the spine and the chest
///     are one joint or the chest is missing;
///   neck -> a point 60% of the way from the chest to the head.
/// Points are returned as joints to append to the skeleton (the first gets index
/// joint_count()); with `may_add_joints` false (a host's skeleton, which Flinch cannot change)
/// only derivations onto existing joints are made and nothing is returned.
std::vector<AddedJoint> derive_missing_roles(const SourceSkeleton& skeleton, RoleMap& map,
                                             bool may_add_joints);

}  // namespace flinch
