// SPDX-License-Identifier: MIT
#include "runtime/anim/humanoid.h"

#include "runtime/core/enum_values.h"

namespace flinch {
namespace {

struct RoleInfo {
  std::string_view name;
  int parent;  // -1 for the root
  int mirror;
};

constexpr std::array<RoleInfo, kRoleCount> kRoles = {{
    {"pelvis", -1, 0}, {"spine", 0, 1},      {"chest", 1, 2},        {"neck", 2, 3},
    {"head", 3, 4},    {"clavicle_l", 2, 9}, {"upper_arm_l", 5, 10}, {"forearm_l", 6, 11},
    {"hand_l", 7, 12}, {"clavicle_r", 2, 5}, {"upper_arm_r", 9, 6},  {"forearm_r", 10, 7},
    {"hand_r", 11, 8}, {"thigh_l", 0, 17},   {"shin_l", 13, 18},     {"foot_l", 14, 19},
    {"toe_l", 15, 20}, {"thigh_r", 0, 13},   {"shin_r", 17, 14},     {"foot_r", 18, 15},
    {"toe_r", 19, 16},
}};

}  // namespace

std::string_view role_name(Role role) { return kRoles[static_cast<size_t>(role)].name; }

std::optional<Role> role_from_name(std::string_view name) {
  for (int i = 0; i < kRoleCount; ++i) {
    if (kRoles[static_cast<size_t>(i)].name == name) return role_at(i);
  }
  return std::nullopt;
}

std::optional<Role> role_parent(Role role) {
  const int p = kRoles[static_cast<size_t>(role)].parent;
  if (p < 0) return std::nullopt;
  return role_at(p);
}

Role mirror_role(Role role) { return role_at(kRoles[static_cast<size_t>(role)].mirror); }

const std::array<Role, kRoleCount>& all_roles() {
  static constexpr std::array<Role, kRoleCount> roles = enum_values<Role, kRoleCount>();
  return roles;
}

}  // namespace flinch
