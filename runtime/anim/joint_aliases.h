// SPDX-License-Identifier: MIT
// Joint-name aliases: which joint of a file's or a host's skeleton plays each canonical role.
//
// Built-in tables cover the naming conventions we meet: CMU Motionbuilder and 3ds Max BVH,
// Mixamo, Unreal, Daz/Poser, ProAnimationBank and the glTF sample rigs CesiumMan and
// RobotExpressive. Names match case-insensitively after namespace prefixes are stripped
// ("mixamorig:Hips", "Armature|Hips" and "Bip01 Hips" all read "hips"). Beside the tables, every
// role is also matched on its own from the words of the joints' names (role_matching.h: side
// markers, synonyms, the chain's order and the body's sides), which takes skeletons that follow
// no one convention. The map is the table's that maps the most roles (ties: the one that knows
// the most joint names), or the joint-by-joint one when that maps more. An explicit role ->
// joint list overrides single roles; roles the skeleton has no joint for are then derived where
// they can be (role_matching.h). Runtime code: the C ABI maps host skeletons with it too.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "runtime/anim/retarget.h"
#include "runtime/anim/role_matching.h"
#include "runtime/core/result.h"

namespace flinch {

/// Lower-case, without namespace prefixes: the text after the last ':' or '|', then without a
/// leading "bip01 " / "bip001 " / "bip01_" / "mixamorig_", and without the separators '_', ' ',
/// '-' and '.' (which engines' importers rewrite).
std::string normalize_joint_name(std::string_view name);

/// Ids of the built-in conventions, in table order: "cmu_motionbuilder", "cmu_3dsmax", "mixamo",
/// "unreal", "daz_poser", "proanimationbank", "cesiumman", "robotexpressive".
std::vector<std::string_view> naming_conventions();
/// Human-readable name of a convention id ("CMU Motionbuilder BVH"); the id itself if unknown.
std::string_view naming_convention_label(std::string_view id);

/// The roles one convention maps on `skeleton` (possibly incomplete; unknown id: nothing mapped).
/// Chains are resolved by position: spine = the lowest torso joint above the pelvis that does not
/// sit on it, chest = the last torso joint below the neck, neck = the first neck joint that does
/// not sit on the chest (joints within 1% of the skeleton's size are "on" each other).
RoleMap match_convention(const SourceSkeleton& skeleton, std::string_view convention_id);

/// The convention that maps the most roles; ties go to the one that recognises the most joint
/// names; the joint-by-joint match ("joint_names") when it maps more than any. Nothing derived.
/// Never fails; the result may be incomplete.
RoleMap detect_role_map(const SourceSkeleton& skeleton);

/// One explicit assignment: role name ("upper_arm_l") -> joint name (exact, else normalised).
struct RoleAssignment {
  std::string role;
  std::string joint;
};

/// `base` with the explicit assignments applied. Errors (prefixed by `label`, the file or
/// skeleton name): an unknown role name or a joint the skeleton does not have, each named.
Result<RoleMap> apply_role_assignments(const SourceSkeleton& skeleton, RoleMap base,
                                       std::span<const RoleAssignment> assignments,
                                       std::string_view label);

/// Success when every role is mapped; otherwise an error prefixed by `label` that lists every
/// missing role by name and the convention that came closest.
Status check_role_map_complete(const RoleMap& map, std::string_view label);

/// detect_role_map, then the assignments, then the derivation of the missing roles
/// (derive_missing_roles), then the completeness check. `added` null: a skeleton Flinch cannot
/// change (a host's), so only derivations onto its own joints; otherwise it receives the joints
/// to append to the skeleton for the roles placed by proportion (the map already points at
/// them, from index joint_count()).
Result<RoleMap> map_roles(const SourceSkeleton& skeleton,
                          std::span<const RoleAssignment> assignments, std::string_view label,
                          std::vector<AddedJoint>* added = nullptr);

}  // namespace flinch
