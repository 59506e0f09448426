// SPDX-License-Identifier: MIT
// Retargeting between a source skeleton (a file's or a host's own) and the canonical humanoid.
//
// Canonical rest frames are world-aligned (every canonical bind rotation is identity: left = +X,
// up = +Y, facing +Z), and a canonical pose stores each role's rotation relative to that rest. A
// source skeleton differs from it in joint count, joint frames and rest pose (T-pose or A-pose),
// so the mapping goes through model-space (global) rotations:
//   R_rest(role)  the canonical joint's world rotation in the source rest pose, built from joint
//                 positions (pelvis/chest: left-right and up axes; limbs: the minimal rotation of
//                 the canonical bone axis onto the source bone);
//   O(role)       = G_src_rest(joint)^-1 · R_rest(role), a constant per role;
//   per frame     G_can(role) = G_src(joint) · O(role), canonical local = G_can(parent)^-1 · G_can.
// Source joints that no role maps (CMU's LHipJoint, a Daz twist bone) are skipped: only global
// rotations of mapped joints matter. Rest-pose differences between sources are absorbed by R_rest.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "runtime/anim/humanoid.h"
#include "runtime/anim/math.h"
#include "runtime/anim/pose.h"
#include "runtime/core/result.h"

namespace flinch {

/// A source skeleton as the retargeter sees it: already in Flinch units and axes (metres, +Y up,
/// facing +Z) for Retargeter; alias matching (joint_aliases.h) accepts any units and axes.
struct SourceSkeleton {
  std::vector<std::string> names;      ///< Joint names; duplicates are allowed (glTF mesh nodes).
  std::vector<int> parents;            ///< -1 for a root (several roots allowed). Parents first.
  std::vector<Transform> rest_global;  ///< Model-space rest transform of each joint.

  int joint_count() const { return static_cast<int>(names.size()); }

  /// Rules: at least one joint; the three arrays have one entry per joint; every parent index is
  /// -1 or smaller than its child's; rest transforms are finite with unit rotations (1e-3).
  Status validate() const;
};

/// Which source joint plays each canonical role. Several roles may share a joint (a rig without
/// clavicles maps them onto its chest joint); a joint of -1 means the role is unmapped.
/// How a role found its joint, for import reports.
enum class RoleMatch : uint8_t {
  kNone,      ///< Unmapped.
  kName,      ///< The joint's name says the role (a convention's table or its own words).
  kGeometry,  ///< The name says the limb but not the side, or not which joint of the chain:
              ///< the side of the body or the chain's order decided.
  kDerived,   ///< The skeleton has no such joint: another joint stands in (the chest for a
              ///< clavicle, the foot's End Site for the toe) or Flinch added one.
  kExplicit,  ///< An explicit role map named it.
};

struct RoleMap {
  std::array<int, kRoleCount> joints;
  std::array<RoleMatch, kRoleCount> matched_by;
  /// Naming convention the map came from ("cmu_motionbuilder", ..., "joint_names", "explicit"),
  /// for reports.
  std::string convention;

  RoleMap() {
    joints.fill(-1);
    matched_by.fill(RoleMatch::kNone);
  }
  int joint(Role role) const { return joints[static_cast<size_t>(index_of(role))]; }
  int& joint(Role role) { return joints[static_cast<size_t>(index_of(role))]; }
  RoleMatch how(Role role) const { return matched_by[static_cast<size_t>(index_of(role))]; }
  /// Maps `role` to `joint`, recording how.
  void set(Role role, int joint_index, RoleMatch how_found) {
    joint(role) = joint_index;
    matched_by[static_cast<size_t>(index_of(role))] =
        joint_index >= 0 ? how_found : RoleMatch::kNone;
  }
  int mapped_count() const;
  /// Unmapped roles, in role order.
  std::vector<Role> missing() const;
};

class Retargeter {
 public:
  /// Rules: the skeleton validates; every role is mapped to a joint of the skeleton; the pelvis
  /// and chest side-to-side axes (thigh_l - thigh_r, upper_arm_l - upper_arm_r) are not zero.
  static Result<Retargeter> build(const SourceSkeleton& skeleton, const RoleMap& map);

  int source_joint_count() const { return static_cast<int>(parents_.size()); }
  const RoleMap& role_map() const { return map_; }

  /// Canonical bind offsets (step 4): each role's position in its parent's rest frame, left and
  /// right symmetrised so mirroring is exact, centre roles at x = 0. The pelvis entry is
  /// (0, pelvis_rest_height(), 0): the rest feet stand on y = 0. Feed to make_canonical_skeleton.
  std::span<const Vec3> canonical_offsets() const { return offsets_; }
  /// R_rest per role: the canonical joint's world rotation in the source rest pose.
  std::span<const Quat> rest_rotations() const { return rest_rotations_; }
  /// O per role: G_src_rest(joint)^-1 · R_rest(role).
  std::span<const Quat> rotation_offsets() const { return rotation_offsets_; }
  /// Height of the pelvis above the lowest foot or toe joint in the rest pose. [Units: m]
  float pelvis_rest_height() const { return pelvis_height_; }
  /// Height of the lowest foot or toe joint in the source's rest pose (its model frame), which
  /// the canonical offsets measure the pelvis from. [Units: m]
  float rest_floor_height() const { return floor_height_; }

  /// The source's rest pose: the model-space transform of every source joint into `out`, which
  /// must hold source_joint_count() transforms. Allocates nothing.
  void rest_model(std::span<Transform> out) const;

  /// One source frame (model-space transform of every source joint, Flinch units and axes) to a
  /// canonical pose: local rotations per role and the pelvis joint's position as root
  /// translation. `out_canonical` must hold kRoleCount rotations. Allocates nothing.
  void retarget(std::span<const Transform> source_model_space_frame, Pose& out_canonical) const;

  /// The inverse: a canonical pose to local transforms of every source joint. Mapped joints get
  /// the global rotation G_can(role) · O(role)^-1 (for a joint shared by several roles, the first
  /// role in role order); unmapped joints keep their rest local rotation; translations are the
  /// rest ones, except that the root above the pelvis moves so the pelvis lands on the pose's
  /// root translation. `out_source_local` must hold source_joint_count() transforms. Allocates
  /// nothing.
  /// `unmapped_local`, when not empty (one per source joint): the local transforms that unmapped
  /// joints take their rotation from instead of the rest's (the host's own animation of a finger
  /// or a twist bone, which the canonical pose does not carry).
  void to_source(const Pose& canonical, std::span<Transform> out_source_local,
                 std::span<const Transform> unmapped_local = {}) const;

 private:
  Retargeter() = default;
  Status compute_rest_rotations(const std::vector<Vec3>& p);
  void compute_offsets(const std::vector<Vec3>& p);

  RoleMap map_;
  std::vector<int> parents_;
  std::vector<Transform> rest_local_;
  std::vector<int> joint_role_;  ///< Primary role of each source joint, or -1.
  int pelvis_root_ = 0;          ///< The root of the pelvis joint's tree.
  std::array<Quat, kRoleCount> rest_rotations_;
  std::array<Quat, kRoleCount> rotation_offsets_;
  std::array<Vec3, kRoleCount> offsets_;
  float pelvis_height_ = 0.0f;
  float floor_height_ = 0.0f;
};

}  // namespace flinch
