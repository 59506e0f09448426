// SPDX-License-Identifier: MIT
#include "runtime/anim/joint_aliases.h"

#include <algorithm>
#include <array>
#include <cctype>

namespace flinch {
namespace {

// One naming convention. Each role lists candidate names, comma-separated, best first. The
// spine entry lists the whole torso chain (spine and chest are picked from it by position) and
// the chest entry is unused; the neck entry lists the neck chain. `extras` are other joints of
// the convention ("name*" matches a prefix); they only break ties in detection.
struct AliasTable {
  std::string_view id;
  std::string_view label;
  std::array<std::string_view, kRoleCount> roles;  // in Role order
  std::string_view extras;
  std::string_view prefix;  // namespace prefix that identifies the convention, e.g. "mixamorig"
};

// clang-format off
constexpr std::array<AliasTable, 8> kTables = {{
    {"cmu_motionbuilder", "CMU Motionbuilder BVH",
     {"Hips", "LowerBack,Spine,Spine1", "", "Neck,Neck1", "Head",
      "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
      "RightShoulder", "RightArm", "RightForeArm", "RightHand",
      "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
      "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"},
     "LHipJoint,RHipJoint,LeftFingerBase,RightFingerBase,LeftHandIndex1,RightHandIndex1,LThumb,"
     "RThumb,LFingers,RFingers", ""},
    {"cmu_3dsmax", "CMU 3ds Max BVH",
     {"Hips", "lowerback,Chest,Chest2", "", "lowerneck,Neck", "Head",
      "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist",
      "RightCollar", "RightShoulder", "RightElbow", "RightWrist",
      "LeftHip", "LeftKnee", "LeftAnkle", "LeftToe",
      "RightHip", "RightKnee", "RightAnkle", "RightToe"},
     "LHipJoint,RHipJoint,lhand,rhand,LFingers,RFingers,LThumb,RThumb", ""},
    {"mixamo", "Mixamo",
     {"Hips", "Spine,Spine1,Spine2", "", "Neck", "Head",
      "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
      "RightShoulder", "RightArm", "RightForeArm", "RightHand",
      "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
      "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"},
     "HeadTop_End,LeftToe_End,RightToe_End,LeftHandThumb*,LeftHandIndex*,LeftHandMiddle*,"
     "LeftHandRing*,LeftHandPinky*,RightHandThumb*,RightHandIndex*,RightHandMiddle*,"
     "RightHandRing*,RightHandPinky*", "mixamorig"},
    {"unreal", "Unreal",
     {"pelvis", "spine_01,spine_02,spine_03,spine_04,spine_05", "", "neck_01,neck_02", "head",
      "clavicle_l", "upperarm_l", "lowerarm_l", "hand_l",
      "clavicle_r", "upperarm_r", "lowerarm_r", "hand_r",
      "thigh_l", "calf_l", "foot_l", "ball_l",
      "thigh_r", "calf_r", "foot_r", "ball_r"},
     "root,ik_foot_root,ik_foot_l,ik_foot_r,ik_hand_root,ik_hand_gun,ik_hand_l,ik_hand_r,"
     "upperarm_twist*,lowerarm_twist*,thigh_twist*,calf_twist*,thumb_0*,index_0*,middle_0*,"
     "ring_0*,pinky_0*", ""},
    {"daz_poser", "Daz/Poser",
     {"hip", "abdomen,abdomenLower,abdomenUpper,abdomen2,chest,chestLower,chestUpper,chest2", "",
      "neck,neckLower,neckUpper", "head",
      "lCollar", "lShldr,lShldrBend", "lForeArm,lForearmBend", "lHand",
      "rCollar", "rShldr,rShldrBend", "rForeArm,rForearmBend", "rHand",
      "lThigh,lThighBend", "lShin", "lFoot", "lToe",
      "rThigh,rThighBend", "rShin", "rFoot", "rToe"},
     "pelvis,lShldrTwist,rShldrTwist,lForearmTwist,rForearmTwist,lThighTwist,rThighTwist,"
     "lMetatarsals,rMetatarsals,lEye,rEye,lowerJaw,upperJaw,lThumb*,lIndex*,lMid*,lRing*,lPinky*,"
     "rThumb*,rIndex*,rMid*,rRing*,rPinky*", ""},
    {"proanimationbank", "ProAnimationBank",
     {"Pelvis,Hips", "Spine,Spine1,Spine2,Spine3", "", "Neck", "Head",
      "LeftShoulder", "LeftArm", "LeftForeArm", "Lefthand",
      "RightShoulder", "RightArm", "RightForeArm", "RightHand",
      "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftFootThumb1",
      "RightUpLeg", "RightLeg", "RightFoot", "RightFootThumb1"},
     "Hips,Footsteps,Bip01HeadNub,Bip01LFinger*,Bip01RFinger*,Bip01LToe0Nub,Bip01RToe0Nub,"
     "LeftHandThumb*,LeftHandIndex*,LeftHandMiddle*,LeftHandRing*,RightHandThumb*,"
     "RightHandIndex*,RightHandMiddle*,RightHandRing*,RightHandPinky*", ""},
    // CesiumMan has no clavicles: they share the chest joint (a rigid shoulder girdle), and its
    // A-pose arm chain is shoulder (__4_ / R), elbow (__3_ / R__2_), wrist (__2_ / R__3_), as the
    // joint positions and segment lengths show.
    {"cesiumman", "glTF CesiumMan",
     {"Skeleton_torso_joint_1", "Skeleton_torso_joint_2,torso_joint_3", "",
      "Skeleton_neck_joint_1", "Skeleton_neck_joint_2",
      "torso_joint_3", "Skeleton_arm_joint_L__4_", "Skeleton_arm_joint_L__3_",
      "Skeleton_arm_joint_L__2_",
      "torso_joint_3", "Skeleton_arm_joint_R", "Skeleton_arm_joint_R__2_",
      "Skeleton_arm_joint_R__3_",
      "leg_joint_L_1", "leg_joint_L_2", "leg_joint_L_3", "leg_joint_L_5",
      "leg_joint_R_1", "leg_joint_R_2", "leg_joint_R_3", "leg_joint_R_5"},
     "Armature", ""},
    // RobotExpressive (three.js): the feet are IK bones under the root "Bone", not children of
    // the shins; that is fine, retargeting uses global rotations. The hand is the middle palm.
    {"robotexpressive", "glTF RobotExpressive",
     {"Hips", "Abdomen,Torso", "", "Neck", "Head",
      "Shoulder.L", "UpperArm.L", "LowerArm.L", "Palm2.L",
      "Shoulder.R", "UpperArm.R", "LowerArm.R", "Palm2.R",
      "UpperLeg.L", "LowerLeg.L", "Foot.L", "Foot.L_end",
      "UpperLeg.R", "LowerLeg.R", "Foot.R", "Foot.R_end"},
     "Bone,Body,RobotArmature,PoleTarget*,Palm1*,Palm3*,Thumb*,Index*,Middle*,Ring*,Head_end,"
     "LowerLeg.L_end,LowerLeg.R_end", ""},
}};
// clang-format on

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::vector<std::string> split_names(std::string_view list) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t end = std::min(list.find(',', start), list.size());
    if (end > start) out.push_back(normalize_joint_name(list.substr(start, end - start)));
    start = end + 1;
  }
  return out;
}

// Name lookups and geometry of one skeleton, shared by every table.
class SkeletonIndex {
 public:
  explicit SkeletonIndex(const SourceSkeleton& s) : geometry_(s) {
    for (const std::string& n : s.names) normalized_.push_back(normalize_joint_name(n));
  }

  int count() const { return static_cast<int>(normalized_.size()); }
  const std::string& name(int j) const { return normalized_[static_cast<size_t>(j)]; }
  int parent(int j) const { return geometry_.parent(j); }
  bool descends_from(int j, int ancestor) const { return geometry_.descends_from(j, ancestor); }
  bool coincide(int a, int b) const { return geometry_.coincide(a, b); }

  // First candidate name that exists; among joints with that name, one below `preferred`
  // (glTF repeats a joint's name on its mesh node), else the first.
  int find(const std::vector<std::string>& candidates, int preferred) const {
    for (const std::string& c : candidates) {
      int first = -1;
      for (int j = 0; j < count(); ++j) {
        if (name(j) != c) continue;
        if (descends_from(j, preferred)) return j;
        if (first < 0) first = j;
      }
      if (first >= 0) return first;
    }
    return -1;
  }

 private:
  SkeletonGeometry geometry_;
  std::vector<std::string> normalized_;
};

bool contains(const std::vector<std::string>& names, const std::string& n) {
  return std::find(names.begin(), names.end(), n) != names.end();
}

// The spine-to-neck chain of joints that may be spine, chest or neck: ancestors of the head
// (root first) below the pelvis, or every joint when the head is unknown.
std::vector<int> torso_path(const SkeletonIndex& index, int pelvis, int head) {
  std::vector<int> path;
  if (head >= 0) {
    for (int a = index.parent(head); a >= 0; a = index.parent(a)) path.push_back(a);
    std::reverse(path.begin(), path.end());
  } else {
    for (int j = 0; j < index.count(); ++j) path.push_back(j);
  }
  if (pelvis >= 0) {
    std::erase_if(path, [&](int j) { return j == pelvis || index.descends_from(pelvis, j); });
  }
  return path;
}

void match_torso(const SkeletonIndex& index, const AliasTable& table, RoleMap& map) {
  const auto torso_names = split_names(table.roles[static_cast<size_t>(index_of(Role::kSpine))]);
  const auto neck_names = split_names(table.roles[static_cast<size_t>(index_of(Role::kNeck))]);
  const int pelvis = map.joint(Role::kPelvis);
  pick_torso_chain(
      torso_path(index, pelvis, map.joint(Role::kHead)), pelvis,
      [&](int j) { return contains(torso_names, index.name(j)); },
      [&](int j) { return contains(neck_names, index.name(j)); },
      [&](int a, int b) { return index.coincide(a, b); }, map);
}

RoleMap match_table(const SkeletonIndex& index, const AliasTable& table) {
  RoleMap map;
  map.convention = std::string(table.id);
  auto names = [&table](Role r) {
    return split_names(table.roles[static_cast<size_t>(index_of(r))]);
  };
  map.joint(Role::kPelvis) = index.find(names(Role::kPelvis), -1);
  map.joint(Role::kHead) = index.find(names(Role::kHead), map.joint(Role::kPelvis));
  match_torso(index, table, map);
  for (Role r : all_roles()) {
    if (r == Role::kPelvis || r == Role::kSpine || r == Role::kChest || r == Role::kNeck ||
        r == Role::kHead) {
      continue;
    }
    // Role order puts each parent before its children, so the parent's joint is known here.
    map.joint(r) = index.find(names(r), map.joint(*role_parent(r)));
  }
  for (Role r : all_roles()) map.set(r, map.joint(r), RoleMatch::kName);
  return map;
}

// How many of the skeleton's joints the table knows by name: the tie-breaker in detection.
int known_names(const SkeletonIndex& index, const SourceSkeleton& skeleton,
                const AliasTable& table) {
  std::vector<std::string> exact, prefixes;
  for (std::string_view list : table.roles) {
    for (std::string& n : split_names(list)) exact.push_back(std::move(n));
  }
  for (std::string& n : split_names(table.extras)) {
    if (!n.empty() && n.back() == '*') {
      n.pop_back();
      prefixes.push_back(std::move(n));
    } else {
      exact.push_back(std::move(n));
    }
  }
  int known = 0;
  for (int j = 0; j < index.count(); ++j) {
    const std::string& n = index.name(j);
    if (contains(exact, n) ||
        std::any_of(prefixes.begin(), prefixes.end(),
                    [&n](const std::string& p) { return n.starts_with(p); })) {
      ++known;
    }
    if (!table.prefix.empty() &&
        lower(skeleton.names[static_cast<size_t>(j)]).starts_with(table.prefix)) {
      ++known;
    }
  }
  return known;
}

const AliasTable* find_table(std::string_view id) {
  for (const AliasTable& t : kTables) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

std::string role_list(const std::vector<Role>& roles) {
  std::string out;
  for (Role r : roles) {
    if (!out.empty()) out += ", ";
    out += role_name(r);
  }
  return out;
}

}  // namespace

std::string normalize_joint_name(std::string_view name) {
  const size_t sep = name.find_last_of(":|");
  if (sep != std::string_view::npos) name.remove_prefix(sep + 1);
  std::string n = lower(name);
  for (std::string_view p : {"bip01 ", "bip001 ", "bip01_", "mixamorig_"}) {
    if (n.starts_with(p) && n.size() > p.size()) {
      n.erase(0, p.size());
      break;
    }
  }
  // Separators go: an engine's importer rewrites them (Godot's glTF import turns
  // "Skeleton_arm_joint_L__4_" into "skeleton_arm_joint_l_4_" and "FootL" into "foot_l").
  std::erase_if(n, [](char c) { return c == '_' || c == ' ' || c == '-' || c == '.'; });
  return n.empty() ? lower(name) : n;
}

std::vector<std::string_view> naming_conventions() {
  std::vector<std::string_view> ids;
  for (const AliasTable& t : kTables) ids.push_back(t.id);
  return ids;
}

std::string_view naming_convention_label(std::string_view id) {
  if (id == "joint_names") return "joint by joint (no one naming convention)";
  const AliasTable* t = find_table(id);
  return t ? t->label : id;
}

RoleMap match_convention(const SourceSkeleton& skeleton, std::string_view convention_id) {
  const AliasTable* table = find_table(convention_id);
  if (table == nullptr) {
    RoleMap none;
    none.convention = std::string(convention_id);
    return none;
  }
  return match_table(SkeletonIndex(skeleton), *table);
}

RoleMap detect_role_map(const SourceSkeleton& skeleton) {
  const SkeletonIndex index(skeleton);
  RoleMap best;
  int best_known = -1;
  for (const AliasTable& table : kTables) {
    RoleMap map = match_table(index, table);
    const int known = known_names(index, skeleton, table);
    if (map.mapped_count() > best.mapped_count() ||
        (map.mapped_count() == best.mapped_count() && known > best_known)) {
      best = std::move(map);
      best_known = known;
    }
  }
  // A skeleton that follows no one table: each role found on its own.
  RoleMap by_words = match_joint_words(skeleton);
  if (by_words.mapped_count() > best.mapped_count()) return by_words;
  return best;
}

Result<RoleMap> apply_role_assignments(const SourceSkeleton& skeleton, RoleMap base,
                                       std::span<const RoleAssignment> assignments,
                                       std::string_view label) {
  const std::string where = std::string(label) + ": role map: ";
  for (const RoleAssignment& a : assignments) {
    const auto role = role_from_name(a.role);
    if (!role) {
      std::string all;
      for (Role r : all_roles()) all += (all.empty() ? "" : ", ") + std::string(role_name(r));
      return make_error(ErrorCode::kNotFound,
                        where + "unknown role '" + a.role + "' (the roles are " + all + ")");
    }
    int joint = -1;
    for (int j = 0; j < skeleton.joint_count() && joint < 0; ++j) {
      if (skeleton.names[static_cast<size_t>(j)] == a.joint) joint = j;
    }
    const std::string wanted = normalize_joint_name(a.joint);
    for (int j = 0; j < skeleton.joint_count() && joint < 0; ++j) {
      if (normalize_joint_name(skeleton.names[static_cast<size_t>(j)]) == wanted) joint = j;
    }
    if (joint < 0) {
      return make_error(ErrorCode::kNotFound, where + "role '" + a.role + "' names joint '" +
                                                  a.joint + "', which the skeleton does not have");
    }
    base.set(*role, joint, RoleMatch::kExplicit);
  }
  if (!assignments.empty()) {
    base.convention =
        assignments.size() >= static_cast<size_t>(kRoleCount) || base.convention.empty()
            ? "explicit"
            : base.convention + "+explicit";
  }
  return base;
}

Status check_role_map_complete(const RoleMap& map, std::string_view label) {
  const std::vector<Role> missing = map.missing();
  if (missing.empty()) return Status::success();
  std::string msg = std::string(label) + ": the skeleton lacks " + std::to_string(missing.size()) +
                    " required role(s): " + role_list(missing);
  if (!map.convention.empty()) {
    msg += " (closest naming convention: " + std::string(naming_convention_label(map.convention)) +
           ", " + std::to_string(map.mapped_count()) + " of " + std::to_string(kRoleCount) +
           " roles; pass an explicit role map to name the others)";
  }
  return make_error(ErrorCode::kNotFound, msg);
}

Result<RoleMap> map_roles(const SourceSkeleton& skeleton,
                          std::span<const RoleAssignment> assignments, std::string_view label,
                          std::vector<AddedJoint>* added) {
  auto map = apply_role_assignments(skeleton, detect_role_map(skeleton), assignments, label);
  if (!map.ok()) return map.error();
  std::vector<AddedJoint> derived = derive_missing_roles(skeleton, *map, added != nullptr);
  if (Status s = check_role_map_complete(*map, label); !s) return s.error();
  if (added != nullptr) *added = std::move(derived);
  return map;
}

}  // namespace flinch
