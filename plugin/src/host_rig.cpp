// SPDX-License-Identifier: MIT
#include "host_rig.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "runtime/anim/humanoid.h"
#include "runtime/anim/joint_aliases.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/retarget.h"

namespace flinch::capi {
namespace {

// Flinch's own skeleton (a library's, as flinch_library_skeleton gives it) names its joints by
// role; no alias table lists those names, so they are matched first, exactly.
std::optional<RoleMap> match_role_names(const SourceSkeleton& skeleton) {
  RoleMap map;
  for (Role role : all_roles()) {
    const auto it = std::find(skeleton.names.begin(), skeleton.names.end(), role_name(role));
    if (it == skeleton.names.end()) return std::nullopt;
    map.joint(role) = static_cast<int>(it - skeleton.names.begin());
  }
  map.convention = "flinch";
  return map;
}

// Reads the def's joints into `out` (Flinch's frame, model-space rest transforms).
flinch_result read_skeleton(Call& call, const flinch_character_def& def, const AxesConversion& axes,
                            SourceSkeleton& out) {
  const uint32_t n = def.joint_count;
  if (n == 0 || n > kMaxHostJoints) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, "def->joint_count is " + std::to_string(n) +
                                                        "; it must be within [1, " +
                                                        std::to_string(kMaxHostJoints) + "]");
  }
  if (def.joint_names == nullptr) {
    return call.fail(FLINCH_ERROR_NULL_POINTER, "def->joint_names is NULL");
  }
  if (def.joint_parents == nullptr) {
    return call.fail(FLINCH_ERROR_NULL_POINTER, "def->joint_parents is NULL");
  }
  if (def.bind_pose == nullptr)
    return call.fail(FLINCH_ERROR_NULL_POINTER, "def->bind_pose is NULL");
  out.names.reserve(n);
  out.parents.reserve(n);
  out.rest_global.reserve(n);
  for (uint32_t j = 0; j < n; ++j) {
    // Appended, not "[" + ...: GCC 12 warns falsely (-Wrestrict) on literal + string&&.
    std::string index("[");
    index.append(std::to_string(j)).append("]");
    const char* name = def.joint_names[j];
    if (name == nullptr) {
      return call.fail(FLINCH_ERROR_NULL_POINTER, "def->joint_names" + index + " is NULL");
    }
    const size_t length = strnlen(name, kMaxNameLength + 1);
    if (length > kMaxNameLength) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                       "def->joint_names" + index + " is longer than " +
                           std::to_string(kMaxNameLength) + " bytes (or not NUL-terminated)");
    }
    out.names.emplace_back(name, length);
    const int32_t parent = def.joint_parents[j];
    if (parent < -1 || parent >= static_cast<int32_t>(j)) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                       "def->joint_parents" + index + " (joint '" + out.names.back() + "') is " +
                           std::to_string(parent) +
                           "; it must be -1 (a root) or an earlier joint (parents come first)");
    }
    const flinch_transform& bind = def.bind_pose[j];
    const std::string field = "def->bind_pose" + index;
    if (auto bad = first_non_finite(bind.translation, 3, field + ".translation")) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad + " (joint '" + out.names.back() + "')");
    }
    if (auto bad = first_non_finite(bind.rotation, 4, field + ".rotation")) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad + " (joint '" + out.names.back() + "')");
    }
    const float norm =
        std::sqrt(bind.rotation[0] * bind.rotation[0] + bind.rotation[1] * bind.rotation[1] +
                  bind.rotation[2] * bind.rotation[2] + bind.rotation[3] * bind.rotation[3]);
    if (!(std::abs(norm - 1.0f) <= 1e-3f)) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                       field + ".rotation (joint '" + out.names.back() + "') has length " +
                           number_text(norm) +
                           "; it must be a unit quaternion (x, y, z, w) within 1e-3");
    }
    Transform local = axes.to_flinch(bind);
    local.rotation = canonical_unit(local.rotation);
    out.parents.push_back(parent);
    out.rest_global.push_back(parent < 0 ? local
                                         : out.rest_global[static_cast<size_t>(parent)] * local);
  }
  return FLINCH_OK;
}

flinch_result map_roles(Call& call, const flinch_character_def& def, const SourceSkeleton& skeleton,
                        RoleMap& out) {
  const int n = skeleton.joint_count();
  bool all_explicit = def.role_map != nullptr;
  bool any_explicit = false;
  if (def.role_map != nullptr) {
    for (Role role : all_roles()) {
      const int32_t j = def.role_map[index_of(role)];
      if (j < -1 || j >= n) {
        return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                         "def->role_map[" + std::to_string(index_of(role)) + "] (role '" +
                             std::string(role_name(role)) + "') is " + std::to_string(j) +
                             "; it must be -1 (match by name) or a joint index below joint_count " +
                             std::to_string(n));
      }
      all_explicit = all_explicit && j >= 0;
      any_explicit = any_explicit || j >= 0;
    }
  }
  if (!all_explicit) {
    std::optional<RoleMap> own = match_role_names(skeleton);
    out = own ? *own : detect_role_map(skeleton);
  }
  if (any_explicit) {
    for (Role role : all_roles()) {
      const int32_t j = def.role_map[index_of(role)];
      if (j >= 0) out.set(role, j, RoleMatch::kExplicit);
    }
    out.convention = all_explicit ? "explicit" : out.convention + " + explicit";
  }
  // A rig without clavicles, toes or hands stands them on its chest, its feet's and forearms'
  // only children; joints Flinch would add to a file's skeleton cannot be added to a host's.
  derive_missing_roles(skeleton, out, /*may_add_joints=*/false);
  if (const Status complete = check_role_map_complete(out, "def's skeleton"); !complete.ok()) {
    return call.fail(FLINCH_ERROR_NOT_FOUND, complete.error().message);
  }
  return FLINCH_OK;
}

}  // namespace

float library_pelvis_height(const Library& library) {
  const Skeleton& skeleton = library.skeleton();
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  local_to_model(skeleton, bind_pose(skeleton), model);
  auto y = [&model](Role r) { return model[static_cast<size_t>(index_of(r))].translation.y(); };
  return y(Role::kPelvis) -
         std::min({y(Role::kFootL), y(Role::kFootR), y(Role::kToeL), y(Role::kToeR)});
}

flinch_result build_host_rig(Call& call, const flinch_character_def& def,
                             const AxesConversion& axes, const Library& library,
                             std::optional<CharacterRig>& out) {
  SourceSkeleton skeleton;
  if (const flinch_result r = read_skeleton(call, def, axes, skeleton); r != FLINCH_OK) return r;
  RoleMap map;
  if (const flinch_result r = map_roles(call, def, skeleton, map); r != FLINCH_OK) return r;
  Result<Retargeter> retargeter = Retargeter::build(skeleton, map);
  if (!retargeter.ok()) {
    return call.fail(to_flinch_result(retargeter.error().code),
                     "cannot retarget onto def's skeleton (roles from the " + map.convention +
                         " naming): " + retargeter.error().message);
  }
  const float library_height = library_pelvis_height(library);
  if (!(library_height > 1e-3f)) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "the library's rest pelvis is not above its feet (pelvis height " +
                         number_text(library_height) + " m)");
  }

  std::pmr::memory_resource* memory = call.context().memory();
  const size_t n = skeleton.names.size();
  Vector<String> names(memory);
  names.reserve(n);
  for (const std::string& name : skeleton.names) names.emplace_back(name);
  Vector<int> parents(skeleton.parents.begin(), skeleton.parents.end(), memory);
  // Each joint's own role (the first in role order, as the retargeter does), else its nearest
  // mapped ancestor's: a hit on a finger or a twist bone lands on the hand or the arm.
  Vector<int> roles(n, -1, memory);
  for (Role role : all_roles()) {
    int& owner = roles[static_cast<size_t>(map.joint(role))];
    if (owner < 0) owner = index_of(role);
  }
  for (size_t j = 0; j < n; ++j) {
    if (roles[j] < 0 && parents[j] >= 0) roles[j] = roles[static_cast<size_t>(parents[j])];
  }
  const float scale = retargeter->pelvis_rest_height() / library_height;
  out.emplace(CharacterRig{std::move(retargeter).value(), std::move(names), std::move(parents),
                           std::move(roles)});
  const std::string message = std::string(call.function()) + ": " + std::to_string(n) +
                              "-joint skeleton, roles from the " + map.convention +
                              " naming, pelvis " + number_text(scale) + " of the library's";
  call.context().log(FLINCH_LOG_DEBUG, message.c_str());
  return FLINCH_OK;
}

}  // namespace flinch::capi
