// SPDX-License-Identifier: MIT
#include "runtime/anim/skeleton.h"

#include <set>

#include "runtime/anim/humanoid.h"

namespace flinch {

Status check_joint_arrays(size_t names, size_t parents, size_t transforms, std::string_view what,
                          std::string_view kind) {
  if (names == 0) {
    return make_error(ErrorCode::kInvalidArgument, std::string(what) + " has no joints");
  }
  if (parents != names || transforms != names) {
    return make_error(ErrorCode::kInvalidArgument,
                      std::string(what) + " arrays disagree: " + std::to_string(names) +
                          " names, " + std::to_string(parents) + " parents, " +
                          std::to_string(transforms) + " " + std::string(kind) + " transforms");
  }
  return Status::success();
}

Status check_rest_transform(const Transform& t, const std::string& where, std::string_view kind) {
  if (!is_finite(t.translation) || !is_finite(t.rotation)) {
    return make_error(ErrorCode::kInvalidArgument,
                      where + ": " + std::string(kind) + " transform is not finite");
  }
  if (std::abs(t.rotation.norm() - 1.0f) > 1e-3f) {
    return make_error(ErrorCode::kInvalidArgument,
                      where + ": " + std::string(kind) + " rotation is not unit length");
  }
  return Status::success();
}

Status RawSkeleton::validate() const {
  const size_t n = names.size();
  if (Status arrays = check_joint_arrays(n, parents.size(), bind_local.size(), "skeleton", "bind");
      !arrays) {
    return arrays;
  }
  std::set<std::string> seen;
  for (size_t i = 0; i < n; ++i) {
    const std::string where = "joint " + std::to_string(i) + " '" + names[i] + "'";
    if (names[i].empty()) return make_error(ErrorCode::kInvalidArgument, where + ": empty name");
    if (names[i].size() > kMaxNameLength) {
      return make_error(ErrorCode::kInvalidArgument,
                        where + ": name longer than " + std::to_string(kMaxNameLength) + " bytes");
    }
    if (!seen.insert(names[i]).second) {
      return make_error(ErrorCode::kInvalidArgument, where + ": duplicate name");
    }
    if (i == 0 && parents[i] != -1) {
      return make_error(ErrorCode::kInvalidArgument, where + ": the first joint must be the root");
    }
    if (i > 0 && (parents[i] < 0 || parents[i] >= static_cast<int>(i))) {
      return make_error(
          ErrorCode::kInvalidArgument,
          where + ": parent " + std::to_string(parents[i]) + " must be an earlier joint");
    }
    if (Status rest = check_rest_transform(bind_local[i], where, "bind"); !rest) return rest;
  }
  return Status::success();
}

Result<Skeleton> Skeleton::build(const RawSkeleton& raw, std::pmr::memory_resource* memory) {
  if (Status s = raw.validate(); !s) return s.error();
  Skeleton skeleton(memory);
  skeleton.names_.reserve(raw.names.size());
  for (const std::string& name : raw.names) skeleton.names_.emplace_back(name);
  skeleton.parents_.assign(raw.parents.begin(), raw.parents.end());
  skeleton.bind_local_.reserve(raw.bind_local.size());
  for (const Transform& t : raw.bind_local) {
    skeleton.bind_local_.push_back({canonical_unit(t.rotation), t.translation});
  }
  return skeleton;
}

int Skeleton::find(std::string_view name) const {
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

bool Skeleton::is_canonical() const {
  if (joint_count() != kRoleCount) return false;
  for (int i = 0; i < kRoleCount; ++i) {
    const Role role = role_at(i);
    if (name(i) != role_name(role)) return false;
    const auto parent_role = role_parent(role);
    if (parent(i) != (parent_role ? index_of(*parent_role) : -1)) return false;
  }
  return true;
}

RawSkeleton Skeleton::to_raw() const {
  RawSkeleton raw;
  for (const String& n : names_) raw.names.emplace_back(n);
  raw.parents.assign(parents_.begin(), parents_.end());
  raw.bind_local.assign(bind_local_.begin(), bind_local_.end());
  return raw;
}

Result<Skeleton> make_canonical_skeleton(std::span<const Vec3> role_offsets,
                                         std::pmr::memory_resource* memory) {
  if (role_offsets.size() != static_cast<size_t>(kRoleCount)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "canonical skeleton needs " + std::to_string(kRoleCount) +
                          " role offsets, got " + std::to_string(role_offsets.size()));
  }
  RawSkeleton raw;
  for (Role role : all_roles()) {
    raw.names.emplace_back(role_name(role));
    const auto parent = role_parent(role);
    raw.parents.push_back(parent ? index_of(*parent) : -1);
    raw.bind_local.push_back({Quat::Identity(), role_offsets[static_cast<size_t>(index_of(role))]});
  }
  return Skeleton::build(raw, memory);
}

std::vector<Vec3> default_canonical_offsets(float height_m) {
  // Fractions of standing height H (Winter 2009, Fig. 4.1): hip height 0.530 H, knee 0.285 H,
  // ankle 0.039 H, shoulder 0.818 H, chin/neck 0.870 H, shoulder width 0.259 H, hip width 0.191 H,
  // upper arm 0.186 H, forearm 0.146 H, foot length 0.152 H.
  const float h = height_m;
  std::vector<Vec3> o(kRoleCount, Vec3::Zero());
  auto set = [&o](Role r, float x, float y, float z) {
    o[static_cast<size_t>(index_of(r))] = Vec3(x, y, z);
  };
  set(Role::kPelvis, 0.0f, 0.530f * h + 0.020f * h, 0.0f);
  set(Role::kSpine, 0.0f, 0.070f * h, -0.005f * h);
  set(Role::kChest, 0.0f, 0.110f * h, 0.0f);
  set(Role::kNeck, 0.0f, 0.118f * h, -0.010f * h);
  set(Role::kHead, 0.0f, 0.052f * h, 0.010f * h);
  const float half_hip = 0.5f * 0.191f * h * 0.5f;  // hip joint centres sit inside the hip width
  for (int side = 0; side < 2; ++side) {
    const float s = side == 0 ? 1.0f : -1.0f;  // left is +X
    const bool left = side == 0;
    set(left ? Role::kClavicleL : Role::kClavicleR, s * 0.020f * h, 0.100f * h, 0.0f);
    set(left ? Role::kUpperArmL : Role::kUpperArmR, s * (0.5f * 0.259f - 0.020f) * h, 0.0f, 0.0f);
    set(left ? Role::kForearmL : Role::kForearmR, s * 0.186f * h, 0.0f, 0.0f);
    set(left ? Role::kHandL : Role::kHandR, s * 0.146f * h, 0.0f, 0.0f);
    set(left ? Role::kThighL : Role::kThighR, s * half_hip, -0.020f * h, 0.0f);
    set(left ? Role::kShinL : Role::kShinR, 0.0f, -(0.530f - 0.285f) * h, 0.0f);
    set(left ? Role::kFootL : Role::kFootR, 0.0f, -(0.285f - 0.039f) * h, 0.0f);
    set(left ? Role::kToeL : Role::kToeR, 0.0f, -0.030f * h, 0.110f * h * 0.9f);
  }
  return o;
}

}  // namespace flinch
