// SPDX-License-Identifier: MIT
// Skeleton: joint names, parents and bind pose. RawSkeleton is the editable form; Skeleton is the
// immutable runtime object built from it (ozz-animation's raw -> builder -> runtime split).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/anim/math.h"
#include "runtime/core/containers.h"
#include "runtime/core/result.h"

namespace flinch {

/// The per-joint arrays of a skeleton description: at least one joint, and as many parents and
/// transforms as names. The error names the skeleton (`what`: "skeleton", "source skeleton") and
/// its transforms (`kind`: "bind", "rest").
Status check_joint_arrays(size_t names, size_t parents, size_t transforms, std::string_view what,
                          std::string_view kind);

/// A joint's rest transform as a skeleton may hold it: finite, with a unit-length rotation
/// (within 1e-3). The error names `where` and what the transform is ("bind", "rest").
Status check_rest_transform(const Transform& t, const std::string& where, std::string_view kind);

struct RawSkeleton {
  std::vector<std::string> names;
  std::vector<int> parents;           ///< -1 for the root. Parents precede children.
  std::vector<Transform> bind_local;  ///< Bind (rest) transform of each joint in its parent.

  /// Rules: at least one joint; the three arrays have one entry per joint; exactly one root, at
  /// index 0; every parent index is smaller than its child's; names are non-empty and unique;
  /// bind transforms are finite with unit-length rotations (within 1e-3).
  Status validate() const;
};

class Skeleton {
 public:
  static Result<Skeleton> build(const RawSkeleton& raw,
                                std::pmr::memory_resource* memory = default_resource());

  Skeleton(Skeleton&&) noexcept = default;
  Skeleton& operator=(Skeleton&&) noexcept = default;
  Skeleton(const Skeleton&) = delete;
  Skeleton& operator=(const Skeleton&) = delete;

  int joint_count() const { return static_cast<int>(parents_.size()); }
  std::string_view name(int joint) const { return names_[static_cast<size_t>(joint)]; }
  int parent(int joint) const { return parents_[static_cast<size_t>(joint)]; }
  const Transform& bind_local(int joint) const { return bind_local_[static_cast<size_t>(joint)]; }
  std::span<const Transform> bind_local() const { return bind_local_; }
  /// Joint index by name, or -1.
  int find(std::string_view name) const;
  /// True when the joints are exactly the canonical humanoid roles, in Role order.
  bool is_canonical() const;

  RawSkeleton to_raw() const;

 private:
  explicit Skeleton(std::pmr::memory_resource* memory)
      : names_(memory), parents_(memory), bind_local_(memory) {}

  Vector<String> names_;
  Vector<int> parents_;
  Vector<Transform> bind_local_;
};

/// Builds the canonical skeleton from one bind offset per role (the joint's position in its
/// parent's frame at rest; rest rotations are identity, so rest frames are world-aligned and the
/// skeleton mirrors across the x = 0 plane). offsets[pelvis] is the pelvis position at rest.
Result<Skeleton> make_canonical_skeleton(std::span<const Vec3> role_offsets,
                                         std::pmr::memory_resource* memory = default_resource());

/// The role offsets of a 1.75 m adult with proportions after Winter (2009), "Biomechanics and
/// Motor Control of Human Movement", segment lengths as fractions of height H (Fig. 4.1).
std::vector<Vec3> default_canonical_offsets(float height_m = 1.75f);

}  // namespace flinch
