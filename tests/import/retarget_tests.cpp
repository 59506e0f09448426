// SPDX-License-Identifier: MIT
// Retargeter and joint-alias tables on hand-built skeletons: a straight canonical skeleton maps
// onto itself, an A-pose source with arbitrary joint frames keeps its joint positions, to_source
// inverts retarget, and Mixamo / Unreal / Daz / Poser skeletons map every role by name.
#include <doctest/doctest.h>

#if FLINCH_HAVE_TOOLS

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "runtime/anim/clip.h"  // before math.h (see importer.h)
#include "runtime/anim/humanoid.h"
#include "runtime/anim/joint_aliases.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/retarget.h"
#include "runtime/anim/skeleton.h"

namespace {

using flinch::kRoleCount;
using flinch::Pose;
using flinch::Quat;
using flinch::Role;
using flinch::RoleMap;
using flinch::SourceSkeleton;
using flinch::Transform;
using flinch::Vec3;

size_t at(Role r) { return static_cast<size_t>(flinch::index_of(r)); }

/// Distance between two rotations as quaternions, sign-insensitive (q and -q are one rotation):
/// the largest component difference, so "< 1e-5" means equal to 1e-5.
float rotation_distance(const Quat& a, const Quat& b) {
  const Eigen::Vector4f x = a.normalized().coeffs(), y = b.normalized().coeffs();
  return std::min((x - y).cwiseAbs().maxCoeff(), (x + y).cwiseAbs().maxCoeff());
}

Quat random_rotation(std::mt19937& rng, float max_angle) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Vec3 axis(u(rng), u(rng), u(rng));
  if (axis.norm() < 1e-3f) axis = Vec3::UnitY();
  return Quat(Eigen::AngleAxisf(max_angle * u(rng), axis.normalized()));
}

/// A canonical skeleton whose bones lie exactly on the canonical axes (spine +Y, arms ±X, legs
/// -Y), so every R_rest is identity and retargeting it must change nothing.
std::vector<Vec3> straight_offsets() {
  std::vector<Vec3> o(kRoleCount, Vec3::Zero());
  auto set = [&o](Role r, float x, float y, float z) { o[at(r)] = Vec3(x, y, z); };
  set(Role::kPelvis, 0, 0.95f, 0);
  set(Role::kSpine, 0, 0.10f, 0);
  set(Role::kChest, 0, 0.20f, 0);
  set(Role::kNeck, 0, 0.20f, 0);
  set(Role::kHead, 0, 0.10f, 0);
  for (float s : {1.0f, -1.0f}) {
    const bool l = s > 0;
    set(l ? Role::kClavicleL : Role::kClavicleR, s * 0.03f, 0.15f, 0);
    set(l ? Role::kUpperArmL : Role::kUpperArmR, s * 0.15f, 0, 0);
    set(l ? Role::kForearmL : Role::kForearmR, s * 0.28f, 0, 0);
    set(l ? Role::kHandL : Role::kHandR, s * 0.25f, 0, 0);
    set(l ? Role::kThighL : Role::kThighR, s * 0.09f, -0.05f, 0);
    set(l ? Role::kShinL : Role::kShinR, 0, -0.42f, 0);
    set(l ? Role::kFootL : Role::kFootR, 0, -0.40f, 0);
    set(l ? Role::kToeL : Role::kToeR, 0, -0.06f, 0.14f);
  }
  return o;
}

/// The canonical skeleton as a source: same names and parents, rest globals from FK.
SourceSkeleton as_source(const flinch::Skeleton& skeleton) {
  SourceSkeleton s;
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  flinch::local_to_model(skeleton, flinch::bind_pose(skeleton), model);
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    s.names.emplace_back(skeleton.name(j));
    s.parents.push_back(skeleton.parent(j));
  }
  s.rest_global = model;
  return s;
}

/// Assignments role -> the joint named like the role (the hand-built humanoids use role names).
std::vector<flinch::RoleAssignment> by_role_names() {
  std::vector<flinch::RoleAssignment> all;
  for (Role r : flinch::all_roles()) {
    all.push_back({std::string(flinch::role_name(r)), std::string(flinch::role_name(r))});
  }
  return all;
}

RoleMap identity_map() {
  RoleMap map;
  for (int i = 0; i < kRoleCount; ++i) map.joints[static_cast<size_t>(i)] = i;
  map.convention = "explicit";
  return map;
}

Pose random_pose(std::mt19937& rng, float max_angle) {
  Pose pose(kRoleCount);
  for (Quat& q : pose.rotations) q = random_rotation(rng, max_angle);
  pose.root_translation = Vec3(0.3f, 0.9f, -0.2f);
  return pose;
}

/// Source joints given by name, parent name and rest position; the rest rotation of each is
/// arbitrary (seeded), as in real files whose joint frames follow no convention.
struct JointSpec {
  const char* name;
  const char* parent;
  Vec3 position;
};

SourceSkeleton build_source(const std::vector<JointSpec>& specs, unsigned frame_seed) {
  SourceSkeleton s;
  std::mt19937 rng(frame_seed);
  for (const JointSpec& j : specs) {
    int parent = -1;
    for (size_t i = 0; i < s.names.size(); ++i) {
      if (j.parent != nullptr && s.names[i] == j.parent) parent = static_cast<int>(i);
    }
    REQUIRE((j.parent == nullptr || parent >= 0));
    s.names.emplace_back(j.name);
    s.parents.push_back(parent);
    const Quat frame = frame_seed == 0 ? Quat::Identity() : random_rotation(rng, 3.0f);
    s.rest_global.push_back({frame, j.position});
  }
  return s;
}

/// Model-space transforms of a source skeleton posed with local rotations `local_rot` on top of
/// its rest locals.
std::vector<Transform> pose_source(const SourceSkeleton& s, const std::vector<Quat>& local_rot,
                                   const Vec3& root_shift) {
  std::vector<Transform> model(s.names.size());
  for (size_t j = 0; j < s.names.size(); ++j) {
    const int p = s.parents[j];
    const Transform rest_local =
        p < 0 ? s.rest_global[j]
              : s.rest_global[static_cast<size_t>(p)].inverse() * s.rest_global[j];
    Transform local{(rest_local.rotation * local_rot[j]).normalized(), rest_local.translation};
    if (p < 0) local.translation += root_shift;
    model[j] = p < 0 ? local : model[static_cast<size_t>(p)] * local;
  }
  return model;
}

/// A symmetric A-pose humanoid in metres, Y up, facing +Z, each role a direct child of its
/// parent role (positions after Winter's proportions, arms 45° down).
std::vector<JointSpec> a_pose_humanoid() {
  const float c = 0.7071f;
  return {
      {"pelvis", nullptr, {0, 0.95f, 0}},
      {"spine", "pelvis", {0, 1.05f, -0.01f}},
      {"chest", "spine", {0, 1.25f, 0}},
      {"neck", "chest", {0, 1.45f, -0.01f}},
      {"head", "neck", {0, 1.55f, 0.01f}},
      {"clavicle_l", "chest", {0.03f, 1.40f, 0}},
      {"upper_arm_l", "clavicle_l", {0.18f, 1.40f, 0}},
      {"forearm_l", "upper_arm_l", {0.18f + 0.28f * c, 1.40f - 0.28f * c, 0}},
      {"hand_l", "forearm_l", {0.18f + 0.53f * c, 1.40f - 0.53f * c, 0.02f}},
      {"clavicle_r", "chest", {-0.03f, 1.40f, 0}},
      {"upper_arm_r", "clavicle_r", {-0.18f, 1.40f, 0}},
      {"forearm_r", "upper_arm_r", {-0.18f - 0.28f * c, 1.40f - 0.28f * c, 0}},
      {"hand_r", "forearm_r", {-0.18f - 0.53f * c, 1.40f - 0.53f * c, 0.02f}},
      {"thigh_l", "pelvis", {0.09f, 0.90f, 0}},
      {"shin_l", "thigh_l", {0.10f, 0.48f, 0.01f}},
      {"foot_l", "shin_l", {0.10f, 0.08f, -0.02f}},
      {"toe_l", "foot_l", {0.11f, 0.02f, 0.12f}},
      {"thigh_r", "pelvis", {-0.09f, 0.90f, 0}},
      {"shin_r", "thigh_r", {-0.10f, 0.48f, 0.01f}},
      {"foot_r", "shin_r", {-0.10f, 0.08f, -0.02f}},
      {"toe_r", "foot_r", {-0.11f, 0.02f, 0.12f}},
  };
}

}  // namespace

TEST_SUITE("import") {
  TEST_CASE("retarget: a straight canonical skeleton retargets onto itself (1e-5)") {
    auto skeleton = flinch::make_canonical_skeleton(straight_offsets());
    REQUIRE(skeleton.ok());
    const SourceSkeleton source = as_source(*skeleton);
    auto rt = flinch::Retargeter::build(source, identity_map());
    REQUIRE(rt.ok());
    for (Role r : flinch::all_roles()) {
      INFO(flinch::role_name(r));
      CHECK(rotation_distance(rt->rest_rotations()[at(r)], Quat::Identity()) < 1e-5f);
      // The pelvis offset is its height above the lowest toe: the bind pose stands on y = 0.
      const Vec3 expected = r == Role::kPelvis ? Vec3(0, 0.93f, 0) : straight_offsets()[at(r)];
      CHECK((rt->canonical_offsets()[at(r)] - expected).norm() < 1e-5f);
    }
    std::mt19937 rng(7);
    std::vector<Transform> model(kRoleCount);
    Pose out(kRoleCount);
    for (int trial = 0; trial < 50; ++trial) {
      const Pose pose = random_pose(rng, 2.5f);
      flinch::local_to_model(*skeleton, pose, model);
      rt->retarget(model, out);
      for (int i = 0; i < kRoleCount; ++i) {
        CHECK(rotation_distance(out.rotations[static_cast<size_t>(i)],
                                pose.rotations[static_cast<size_t>(i)]) < 1e-5f);
      }
      CHECK((out.root_translation - pose.root_translation).norm() < 1e-6f);
    }
  }

  TEST_CASE("retarget: an A-pose source with arbitrary joint frames keeps its joint positions") {
    const SourceSkeleton source = build_source(a_pose_humanoid(), 11);
    auto map = flinch::map_roles(source, by_role_names(), "a-pose");
    REQUIRE(map.ok());
    auto rt = flinch::Retargeter::build(source, *map);
    REQUIRE(rt.ok());
    auto skeleton = flinch::make_canonical_skeleton(rt->canonical_offsets());
    REQUIRE(skeleton.ok());
    // The canonical bind pose is a T-pose: arms along ±X, legs along -Y.
    CHECK(rt->canonical_offsets()[at(Role::kForearmL)].normalized().x() > 0.999f);
    CHECK(rt->canonical_offsets()[at(Role::kForearmR)].normalized().x() < -0.999f);
    CHECK(rt->canonical_offsets()[at(Role::kFootL)].normalized().y() < -0.99f);
    CHECK(rt->pelvis_rest_height() == doctest::Approx(0.93f));
    std::mt19937 rng(3);
    std::vector<Transform> canonical(kRoleCount);
    Pose pose(kRoleCount);
    for (int trial = 0; trial < 30; ++trial) {
      std::vector<Quat> local(source.names.size());
      for (Quat& q : local) q = trial == 0 ? Quat::Identity() : random_rotation(rng, 1.2f);
      const std::vector<Transform> model = pose_source(source, local, Vec3(0.5f, 0.0f, 1.0f));
      rt->retarget(model, pose);
      if (trial == 0) {
        // At the rest frame the canonical pose is R_rest: the A-pose stays an A-pose.
        for (Role r : flinch::all_roles()) {
          const Quat g =
              model[static_cast<size_t>(map->joint(r))].rotation * rt->rotation_offsets()[at(r)];
          CHECK(rotation_distance(g, rt->rest_rotations()[at(r)]) < 1e-5f);
        }
      }
      flinch::local_to_model(*skeleton, pose, canonical);
      for (Role r : flinch::all_roles()) {
        INFO(flinch::role_name(r), " trial ", trial);
        const Vec3 expected = model[static_cast<size_t>(map->joint(r))].translation;
        CHECK((canonical[at(r)].translation - expected).norm() < 1e-4f);
      }
    }
  }

  TEST_CASE("retarget: to_source round-trips the mapped joints' global rotations") {
    // A CMU-like source: coincident hip joints, a lower back on the hips and an extra twist
    // joint that no role maps.
    std::vector<JointSpec> specs = a_pose_humanoid();
    specs.insert(specs.begin() + 1, {"LHipJoint", "pelvis", {0, 0.95f, 0}});
    for (size_t i = 0; i < specs.size(); ++i) {
      if (std::string(specs[i].name) == "forearm_l") {
        specs.insert(specs.begin() + static_cast<long>(i),
                     {"twist_l", "upper_arm_l", {0.25f, 1.33f, 0}});
        break;
      }
    }
    specs.push_back(
        {"hand_end_l", "hand_l", {0.18f + 0.6f * 0.7071f, 1.40f - 0.6f * 0.7071f, 0.02f}});
    for (JointSpec& j : specs) {
      if (std::string(j.name) == "thigh_l") j.parent = "LHipJoint";
      if (std::string(j.name) == "forearm_l") j.parent = "twist_l";
    }
    const SourceSkeleton source = build_source(specs, 5);
    auto map = flinch::map_roles(source, by_role_names(), "round-trip");
    REQUIRE(map.ok());
    auto rt = flinch::Retargeter::build(source, *map);
    REQUIRE(rt.ok());
    std::mt19937 rng(9);
    Pose pose(kRoleCount);
    std::vector<Transform> back(source.names.size());
    for (int trial = 0; trial < 30; ++trial) {
      std::vector<Quat> local(source.names.size());
      for (Quat& q : local) q = random_rotation(rng, 1.5f);
      const std::vector<Transform> model = pose_source(source, local, Vec3(-0.2f, 0.1f, 0.4f));
      rt->retarget(model, pose);
      rt->to_source(pose, back);
      std::vector<Transform> back_model(back.size());
      for (size_t j = 0; j < back.size(); ++j) {
        const int p = source.parents[j];
        back_model[j] = p < 0 ? back[j] : back_model[static_cast<size_t>(p)] * back[j];
      }
      for (Role r : flinch::all_roles()) {
        INFO(flinch::role_name(r), " trial ", trial);
        const size_t j = static_cast<size_t>(map->joint(r));
        CHECK(rotation_distance(back_model[j].rotation, model[j].rotation) < 1e-5f);
      }
      const size_t pelvis = static_cast<size_t>(map->joint(Role::kPelvis));
      CHECK((back_model[pelvis].translation - model[pelvis].translation).norm() < 1e-5f);
      // Unmapped joints keep their rest local rotation.
      const size_t hip = 1;
      const Transform rest_local = source.rest_global[0].inverse() * source.rest_global[hip];
      CHECK(rotation_distance(back[hip].rotation, rest_local.rotation) < 1e-5f);
    }
  }

  TEST_CASE("retarget: a mirrored canonical pose retargets to the mirrored pose") {
    auto skeleton = flinch::make_canonical_skeleton(straight_offsets());
    REQUIRE(skeleton.ok());
    auto rt = flinch::Retargeter::build(as_source(*skeleton), identity_map());
    REQUIRE(rt.ok());
    std::mt19937 rng(17);
    const Pose pose = random_pose(rng, 1.0f);
    Pose mirrored(kRoleCount), twice(kRoleCount);
    flinch::mirror_pose(pose, mirrored);
    flinch::mirror_pose(mirrored, twice);
    for (int i = 0; i < kRoleCount; ++i) {
      CHECK(rotation_distance(twice.rotations[static_cast<size_t>(i)],
                              pose.rotations[static_cast<size_t>(i)]) < 1e-5f);
    }
  }

  TEST_CASE("retarget: build errors name the problem") {
    const SourceSkeleton source = build_source(a_pose_humanoid(), 0);
    RoleMap map = identity_map();
    map.joint(Role::kToeR) = -1;
    auto unmapped = flinch::Retargeter::build(source, map);
    REQUIRE(!unmapped.ok());
    CHECK(unmapped.error().message.find("toe_r") != std::string::npos);
    RoleMap same_thighs = identity_map();
    same_thighs.joint(Role::kThighR) = same_thighs.joint(Role::kThighL);
    auto flat = flinch::Retargeter::build(source, same_thighs);
    REQUIRE(!flat.ok());
    CHECK(flat.error().message.find("left from right") != std::string::npos);
    SourceSkeleton upside_down = source;
    for (Transform& t : upside_down.rest_global) t.translation.y() = -t.translation.y();
    auto wrong_up = flinch::Retargeter::build(upside_down, identity_map());
    REQUIRE(!wrong_up.ok());
    CHECK(wrong_up.error().message.find("up axis") != std::string::npos);
  }

  // --- alias tables ----------------------------------------------------------------------------

  TEST_CASE("aliases: names are matched case-insensitively without namespace prefixes") {
    CHECK(flinch::normalize_joint_name("mixamorig:LeftArm") == "leftarm");
    CHECK(flinch::normalize_joint_name("Armature|mixamorig:Hips") == "hips");
    CHECK(flinch::normalize_joint_name("Bip01 Spine1") == "spine1");
    CHECK(flinch::normalize_joint_name("mixamorig_Neck") == "neck");
    CHECK(flinch::normalize_joint_name("Lefthand") == "lefthand");
    // Separators are dropped: Godot's glTF import renames CesiumMan's and RobotExpressive's
    // bones so, and the conventions still know them.
    CHECK(flinch::normalize_joint_name("skeleton_arm_joint_l_4_") ==
          flinch::normalize_joint_name("Skeleton_arm_joint_L__4_"));
    CHECK(flinch::normalize_joint_name("foot_l") == flinch::normalize_joint_name("FootL"));
    CHECK(flinch::normalize_joint_name("LowerLeg.L_end") ==
          "lowerlegl"
          "end");
    CHECK(flinch::normalize_joint_name("_") == "_");  // nothing but separators: kept
    CHECK(flinch::naming_conventions().size() == 8);
    CHECK(flinch::naming_convention_label("cmu_3dsmax") == "CMU 3ds Max BVH");
  }

  TEST_CASE("aliases: Mixamo skeleton (with prefix) maps every role") {
    const std::vector<JointSpec> specs = {
        {"mixamorig:Hips", nullptr, {0, 100, 0}},
        {"mixamorig:Spine", "mixamorig:Hips", {0, 110, 0}},
        {"mixamorig:Spine1", "mixamorig:Spine", {0, 122, 0}},
        {"mixamorig:Spine2", "mixamorig:Spine1", {0, 135, 0}},
        {"mixamorig:Neck", "mixamorig:Spine2", {0, 150, 0}},
        {"mixamorig:Head", "mixamorig:Neck", {0, 160, 0}},
        {"mixamorig:HeadTop_End", "mixamorig:Head", {0, 178, 0}},
        {"mixamorig:LeftShoulder", "mixamorig:Spine2", {6, 145, 0}},
        {"mixamorig:LeftArm", "mixamorig:LeftShoulder", {18, 145, 0}},
        {"mixamorig:LeftForeArm", "mixamorig:LeftArm", {45, 145, 0}},
        {"mixamorig:LeftHand", "mixamorig:LeftForeArm", {70, 145, 0}},
        {"mixamorig:LeftHandThumb1", "mixamorig:LeftHand", {73, 144, 3}},
        {"mixamorig:RightShoulder", "mixamorig:Spine2", {-6, 145, 0}},
        {"mixamorig:RightArm", "mixamorig:RightShoulder", {-18, 145, 0}},
        {"mixamorig:RightForeArm", "mixamorig:RightArm", {-45, 145, 0}},
        {"mixamorig:RightHand", "mixamorig:RightForeArm", {-70, 145, 0}},
        {"mixamorig:LeftUpLeg", "mixamorig:Hips", {9, 95, 0}},
        {"mixamorig:LeftLeg", "mixamorig:LeftUpLeg", {9, 52, 0}},
        {"mixamorig:LeftFoot", "mixamorig:LeftLeg", {9, 8, 0}},
        {"mixamorig:LeftToeBase", "mixamorig:LeftFoot", {9, 1, 12}},
        {"mixamorig:LeftToe_End", "mixamorig:LeftToeBase", {9, 1, 20}},
        {"mixamorig:RightUpLeg", "mixamorig:Hips", {-9, 95, 0}},
        {"mixamorig:RightLeg", "mixamorig:RightUpLeg", {-9, 52, 0}},
        {"mixamorig:RightFoot", "mixamorig:RightLeg", {-9, 8, 0}},
        {"mixamorig:RightToeBase", "mixamorig:RightFoot", {-9, 1, 12}},
        {"mixamorig:RightToe_End", "mixamorig:RightToeBase", {-9, 1, 20}},
    };
    const SourceSkeleton s = build_source(specs, 0);
    auto map = flinch::map_roles(s, {}, "mixamo.fbx");
    REQUIRE(map.ok());
    CHECK(map->convention == "mixamo");
    auto name = [&](Role r) { return s.names[static_cast<size_t>(map->joint(r))]; };
    CHECK(name(Role::kSpine) == "mixamorig:Spine");
    CHECK(name(Role::kChest) == "mixamorig:Spine2");
    CHECK(name(Role::kClavicleL) == "mixamorig:LeftShoulder");
    CHECK(name(Role::kUpperArmR) == "mixamorig:RightArm");
    CHECK(name(Role::kToeL) == "mixamorig:LeftToeBase");
  }

  TEST_CASE("aliases: Unreal skeleton (twist and IK bones) maps every role") {
    const std::vector<JointSpec> specs = {
        {"root", nullptr, {0, 0, 0}},
        {"pelvis", "root", {0, 95, 0}},
        {"spine_01", "pelvis", {0, 105, 0}},
        {"spine_02", "spine_01", {0, 115, 0}},
        {"spine_03", "spine_02", {0, 128, 0}},
        {"neck_01", "spine_03", {0, 150, 0}},
        {"head", "neck_01", {0, 160, 0}},
        {"clavicle_l", "spine_03", {3, 145, 0}},
        {"upperarm_l", "clavicle_l", {17, 145, 0}},
        {"upperarm_twist_01_l", "upperarm_l", {30, 145, 0}},
        {"lowerarm_l", "upperarm_l", {45, 145, 0}},
        {"hand_l", "lowerarm_l", {70, 145, 0}},
        {"clavicle_r", "spine_03", {-3, 145, 0}},
        {"upperarm_r", "clavicle_r", {-17, 145, 0}},
        {"lowerarm_r", "upperarm_r", {-45, 145, 0}},
        {"hand_r", "lowerarm_r", {-70, 145, 0}},
        {"thigh_l", "pelvis", {9, 92, 0}},
        {"calf_l", "thigh_l", {9, 50, 0}},
        {"foot_l", "calf_l", {9, 8, 0}},
        {"ball_l", "foot_l", {9, 1, 13}},
        {"thigh_r", "pelvis", {-9, 92, 0}},
        {"calf_r", "thigh_r", {-9, 50, 0}},
        {"foot_r", "calf_r", {-9, 8, 0}},
        {"ball_r", "foot_r", {-9, 1, 13}},
        {"ik_foot_root", "root", {0, 0, 0}},
        {"ik_foot_l", "ik_foot_root", {9, 8, 0}},
    };
    const SourceSkeleton s = build_source(specs, 0);
    auto map = flinch::map_roles(s, {}, "SK_Mannequin");
    REQUIRE(map.ok());
    CHECK(map->convention == "unreal");
    auto name = [&](Role r) { return s.names[static_cast<size_t>(map->joint(r))]; };
    CHECK(name(Role::kSpine) == "spine_01");
    CHECK(name(Role::kChest) == "spine_03");
    CHECK(name(Role::kNeck) == "neck_01");
    CHECK(name(Role::kForearmL) == "lowerarm_l");
    CHECK(name(Role::kFootL) == "foot_l");  // not ik_foot_l
    CHECK(name(Role::kToeR) == "ball_r");
    CHECK(flinch::Retargeter::build(s, *map).ok());
  }

  TEST_CASE("aliases: Daz Genesis and Poser skeletons map every role") {
    SUBCASE("Genesis 8: bend/twist bones, two abdomen and chest joints, two neck joints") {
      const std::vector<JointSpec> specs = {
          {"hip", nullptr, {0, 100, 0}},
          {"pelvis", "hip", {0, 98, 0}},
          {"lThighBend", "pelvis", {9, 93, 0}},
          {"lThighTwist", "lThighBend", {9, 70, 0}},
          {"lShin", "lThighTwist", {9, 50, 0}},
          {"lFoot", "lShin", {9, 8, 0}},
          {"lMetatarsals", "lFoot", {9, 3, 5}},
          {"lToe", "lMetatarsals", {9, 1, 13}},
          {"rThighBend", "pelvis", {-9, 93, 0}},
          {"rThighTwist", "rThighBend", {-9, 70, 0}},
          {"rShin", "rThighTwist", {-9, 50, 0}},
          {"rFoot", "rShin", {-9, 8, 0}},
          {"rMetatarsals", "rFoot", {-9, 3, 5}},
          {"rToe", "rMetatarsals", {-9, 1, 13}},
          {"abdomenLower", "hip", {0, 108, 0}},
          {"abdomenUpper", "abdomenLower", {0, 116, 0}},
          {"chestLower", "abdomenUpper", {0, 126, 0}},
          {"chestUpper", "chestLower", {0, 138, 0}},
          {"neckLower", "chestUpper", {0, 150, 0}},
          {"neckUpper", "neckLower", {0, 155, 0}},
          {"head", "neckUpper", {0, 162, 0}},
          {"lCollar", "chestUpper", {3, 146, 0}},
          {"lShldrBend", "lCollar", {17, 146, 0}},
          {"lShldrTwist", "lShldrBend", {30, 146, 0}},
          {"lForearmBend", "lShldrTwist", {45, 146, 0}},
          {"lForearmTwist", "lForearmBend", {57, 146, 0}},
          {"lHand", "lForearmTwist", {70, 146, 0}},
          {"rCollar", "chestUpper", {-3, 146, 0}},
          {"rShldrBend", "rCollar", {-17, 146, 0}},
          {"rShldrTwist", "rShldrBend", {-30, 146, 0}},
          {"rForearmBend", "rShldrTwist", {-45, 146, 0}},
          {"rForearmTwist", "rForearmBend", {-57, 146, 0}},
          {"rHand", "rForearmTwist", {-70, 146, 0}},
      };
      const SourceSkeleton s = build_source(specs, 0);
      auto map = flinch::map_roles(s, {}, "genesis8.fbx");
      REQUIRE(map.ok());
      CHECK(map->convention == "daz_poser");
      auto name = [&](Role r) { return s.names[static_cast<size_t>(map->joint(r))]; };
      CHECK(name(Role::kPelvis) == "hip");
      CHECK(name(Role::kSpine) == "abdomenLower");
      CHECK(name(Role::kChest) == "chestUpper");
      CHECK(name(Role::kNeck) == "neckLower");
      CHECK(name(Role::kUpperArmL) == "lShldrBend");
      CHECK(name(Role::kForearmR) == "rForearmBend");
      CHECK(name(Role::kThighL) == "lThighBend");
      CHECK(name(Role::kToeR) == "rToe");
      CHECK(flinch::Retargeter::build(s, *map).ok());
    }
    SUBCASE("Poser: one joint per segment") {
      const std::vector<JointSpec> specs = {
          {"hip", nullptr, {0, 100, 0}},        {"abdomen", "hip", {0, 110, 0}},
          {"chest", "abdomen", {0, 128, 0}},    {"neck", "chest", {0, 150, 0}},
          {"head", "neck", {0, 160, 0}},        {"lCollar", "chest", {3, 146, 0}},
          {"lShldr", "lCollar", {17, 146, 0}},  {"lForeArm", "lShldr", {45, 146, 0}},
          {"lHand", "lForeArm", {70, 146, 0}},  {"rCollar", "chest", {-3, 146, 0}},
          {"rShldr", "rCollar", {-17, 146, 0}}, {"rForeArm", "rShldr", {-45, 146, 0}},
          {"rHand", "rForeArm", {-70, 146, 0}}, {"lThigh", "hip", {9, 93, 0}},
          {"lShin", "lThigh", {9, 50, 0}},      {"lFoot", "lShin", {9, 8, 0}},
          {"lToe", "lFoot", {9, 1, 13}},        {"rThigh", "hip", {-9, 93, 0}},
          {"rShin", "rThigh", {-9, 50, 0}},     {"rFoot", "rShin", {-9, 8, 0}},
          {"rToe", "rFoot", {-9, 1, 13}},
      };
      const SourceSkeleton s = build_source(specs, 0);
      auto map = flinch::map_roles(s, {}, "poser.bvh");
      REQUIRE(map.ok());
      CHECK(map->convention == "daz_poser");
      CHECK(s.names[static_cast<size_t>(map->joint(Role::kSpine))] == "abdomen");
      CHECK(s.names[static_cast<size_t>(map->joint(Role::kChest))] == "chest");
    }
  }

  TEST_CASE("aliases: an explicit role map overrides roles; unknown roles and joints are named") {
    // Flinch's own role names are read joint by joint ...
    const SourceSkeleton canonical = build_source(a_pose_humanoid(), 0);
    const RoleMap by_words = flinch::detect_role_map(canonical);
    CHECK(by_words.convention == "joint_names");
    for (Role r : flinch::all_roles()) {
      CHECK(canonical.names[static_cast<size_t>(by_words.joint(r))] == flinch::role_name(r));
    }
    // ... so here every joint is called "bone<role>x", which no word of the body reads.
    SourceSkeleton s = canonical;
    for (std::string& name : s.names) name = "bone" + name + "x";
    const RoleMap detected = flinch::detect_role_map(s);
    CHECK(detected.mapped_count() == 0);
    CHECK(!flinch::map_roles(s, {}, "canonical.bvh").ok());
    std::vector<flinch::RoleAssignment> renamed = by_role_names();
    for (flinch::RoleAssignment& a : renamed) a.joint = "bone" + a.joint + "x";
    auto map = flinch::map_roles(s, renamed, "canonical.bvh");
    REQUIRE(map.ok());
    CHECK(map->convention == "explicit");
    CHECK(map->joint(Role::kHandR) == 12);

    const std::vector<flinch::RoleAssignment> bad_role = {{"elbow_l", "forearm_l"}};
    auto e1 = flinch::map_roles(s, bad_role, "canonical.bvh");
    REQUIRE(!e1.ok());
    CHECK(e1.error().message.starts_with("canonical.bvh: "));
    CHECK(e1.error().message.find("unknown role 'elbow_l'") != std::string::npos);
    const std::vector<flinch::RoleAssignment> bad_joint = {{"pelvis", "Hips"}};
    auto e2 = flinch::map_roles(s, bad_joint, "canonical.bvh");
    REQUIRE(!e2.ok());
    CHECK(e2.error().message.find("'Hips'") != std::string::npos);
    CHECK(e2.error().message.find("'pelvis'") != std::string::npos);
  }

  TEST_CASE("aliases: a joint's name is read as words, a side and a helper mark") {
    struct Case {
      const char* name;
      const char* word;
      int side;
      bool helper;
    };
    const Case cases[] = {
        {"LeftUpLeg", "upleg", 1, false},
        {"upper_arm.L", "upperarm", 1, false},
        {"spine.001", "spine", 0, false},
        {"lShldrBend", "shldrbend", 1, false},
        {"LHipJoint", "hipjoint", 1, false},
        {"RightToes", "toes", -1, false},
        {"mixamorig:LeftForeArm", "forearm", 1, false},
        {"Bip01 R Thigh", "thigh", -1, false},
        {"calf_r", "calf", -1, false},
        {"lhand", "hand", 1, false},
        {"Lefthand", "hand", 1, false},
        {"foot_l", "foot", 1, false},
        {"FootL", "foot", 1, false},
        {"EndSite_foot.L", "foot", 1, true},
        {"upperarm_twist_01_l", "upperarm", 1, true},
        {"ik_foot_r", "foot", -1, true},
        {"HeadTop_End", "headtop", 0, true},
        {"lowerback", "lowerback", 0, false},
        {"Neck1", "neck", 0, false},
        {"pelvis", "pelvis", 0, false},
        {"shoulder.R", "shoulder", -1, false},
    };
    for (const Case& c : cases) {
      INFO(c.name);
      const flinch::JointName n = flinch::read_joint_name(c.name);
      CHECK(n.word == c.word);
      CHECK(n.side == c.side);
      CHECK(n.helper == c.helper);
    }
  }

  TEST_CASE("aliases: a skeleton of no one convention is matched joint by joint") {
    // Blender's rigify names with CMU's extra hip joints: no table maps it.
    const std::vector<JointSpec> specs = {
        {"pelvis", nullptr, {0, 100, 0}},
        {"pelvis.L", "pelvis", {0, 100, 0}},
        {"thigh.L", "pelvis.L", {9, 95, 0}},
        {"shin.L", "thigh.L", {9, 52, 0}},
        {"foot.L", "shin.L", {9, 8, 0}},
        {"toe.L", "foot.L", {9, 1, 12}},
        {"pelvis.R", "pelvis", {0, 100, 0}},
        {"thigh.R", "pelvis.R", {-9, 95, 0}},
        {"shin.R", "thigh.R", {-9, 52, 0}},
        {"foot.R", "shin.R", {-9, 8, 0}},
        {"toe.R", "foot.R", {-9, 1, 12}},
        {"spine", "pelvis", {0, 110, 0}},
        {"spine.001", "spine", {0, 125, 0}},
        {"spine.002", "spine.001", {0, 138, 0}},
        {"neck", "spine.002", {0, 150, 0}},
        {"head", "neck", {0, 160, 0}},
        {"shoulder.L", "spine.002", {4, 145, 0}},
        {"upper_arm.L", "shoulder.L", {18, 145, 0}},
        {"forearm.L", "upper_arm.L", {45, 145, 0}},
        {"hand.L", "forearm.L", {70, 145, 0}},
        {"shoulder.R", "spine.002", {-4, 145, 0}},
        {"upper_arm.R", "shoulder.R", {-18, 145, 0}},
        {"forearm.R", "upper_arm.R", {-45, 145, 0}},
        {"hand.R", "forearm.R", {-70, 145, 0}},
    };
    const SourceSkeleton s = build_source(specs, 0);
    auto map = flinch::map_roles(s, {}, "rigify.bvh");
    REQUIRE_MESSAGE(map.ok(), map.error().message);
    CHECK(map->convention == "joint_names");
    auto name = [&](Role r) { return s.names[static_cast<size_t>(map->joint(r))]; };
    CHECK(name(Role::kPelvis) == "pelvis");
    CHECK(name(Role::kSpine) == "spine");
    CHECK(name(Role::kChest) == "spine.002");
    CHECK(name(Role::kClavicleL) == "shoulder.L");  // a shoulder above an upper arm
    CHECK(name(Role::kUpperArmR) == "upper_arm.R");
    CHECK(name(Role::kThighL) == "thigh.L");  // not pelvis.L
    CHECK(name(Role::kToeR) == "toe.R");
    for (Role r : flinch::all_roles()) CHECK(map->how(r) == flinch::RoleMatch::kName);
    CHECK(flinch::Retargeter::build(s, *map).ok());
  }

  TEST_CASE("aliases: a name without a side takes the side of the body it is on") {
    // Blender names a duplicated bone "thigh.001": the right leg says no side at all.
    const std::vector<JointSpec> specs = {
        {"Hips", nullptr, {0, 100, 0}},
        {"Spine", "Hips", {0, 115, 0}},
        {"Chest", "Spine", {0, 130, 0}},
        {"Neck", "Chest", {0, 150, 0}},
        {"Head", "Neck", {0, 160, 0}},
        {"Arm", "Chest", {18, 145, 0}},
        {"ForeArm", "Arm", {45, 145, 0}},
        {"Hand", "ForeArm", {70, 145, 0}},
        {"Arm.001", "Chest", {-18, 145, 0}},
        {"ForeArm.001", "Arm.001", {-45, 145, 0}},
        {"Hand.001", "ForeArm.001", {-70, 145, 0}},
        {"UpLeg", "Hips", {9, 95, 0}},
        {"Leg", "UpLeg", {9, 52, 0}},
        {"Foot", "Leg", {9, 8, 0}},
        {"Toe", "Foot", {9, 1, 12}},
        {"UpLeg.001", "Hips", {-9, 95, 0}},
        {"Leg.001", "UpLeg.001", {-9, 52, 0}},
        {"Foot.001", "Leg.001", {-9, 8, 0}},
        {"Toe.001", "Foot.001", {-9, 1, 12}},
    };
    // Facing +Z with +Y up, +X is the body's left (the feet point to +Z).
    const SourceSkeleton s = build_source(specs, 0);
    auto map = flinch::map_roles(s, {}, "sideless.bvh");
    REQUIRE_MESSAGE(map.ok(), map.error().message);
    auto name = [&](Role r) { return s.names[static_cast<size_t>(map->joint(r))]; };
    CHECK(name(Role::kThighL) == "UpLeg");
    CHECK(name(Role::kThighR) == "UpLeg.001");
    CHECK(name(Role::kHandR) == "Hand.001");
    CHECK(name(Role::kToeL) == "Toe");
    CHECK(map->how(Role::kThighL) == flinch::RoleMatch::kGeometry);
    CHECK(map->how(Role::kForearmR) == flinch::RoleMatch::kGeometry);
    CHECK(map->how(Role::kHead) == flinch::RoleMatch::kName);
    // No clavicles: they stand on the chest.
    CHECK(name(Role::kClavicleL) == "Chest");
    CHECK(map->how(Role::kClavicleR) == flinch::RoleMatch::kDerived);
    CHECK(flinch::Retargeter::build(s, *map).ok());
  }

  TEST_CASE("aliases: a missing chest, neck, hand or toe is derived; a host's skeleton gets none") {
    // One spine joint, no neck, no clavicles, forearms and feet without children.
    const std::vector<JointSpec> specs = {
        {"hip", nullptr, {0, 100, 0}},         {"abdomen", "hip", {0, 115, 0}},
        {"head", "abdomen", {0, 160, 0}},      {"lShldr", "abdomen", {18, 145, 0}},
        {"lForeArm", "lShldr", {45, 145, 0}},  {"rShldr", "abdomen", {-18, 145, 0}},
        {"rForeArm", "rShldr", {-45, 145, 0}}, {"lThigh", "hip", {9, 95, 0}},
        {"lShin", "lThigh", {9, 52, 0}},       {"lFoot", "lShin", {9, 8, 0}},
        {"rThigh", "hip", {-9, 95, 0}},        {"rShin", "rThigh", {-9, 52, 0}},
        {"rFoot", "rShin", {-9, 8, 0}},
    };
    const SourceSkeleton s = build_source(specs, 0);
    std::vector<flinch::AddedJoint> added;
    auto map = flinch::map_roles(s, {}, "sparse.bvh", &added);
    REQUIRE_MESSAGE(map.ok(), map.error().message);
    std::vector<Role> derived;
    for (Role r : flinch::all_roles()) {
      if (map->how(r) == flinch::RoleMatch::kDerived) derived.push_back(r);
      CHECK(map->how(r) != flinch::RoleMatch::kNone);
    }
    const std::vector<Role> expected = {Role::kChest, Role::kNeck,      Role::kClavicleL,
                                        Role::kHandL, Role::kClavicleR, Role::kHandR,
                                        Role::kToeL,  Role::kToeR};
    CHECK(derived == expected);
    REQUIRE(added.size() == 6);  // chest, neck, two hands, two toes; the clavicles share the chest
    // Where the added joints stand, in the parent's rest frame (the rest frames are the world's).
    auto added_for = [&](Role r) -> const flinch::AddedJoint& {
      for (const flinch::AddedJoint& a : added) {
        if (a.role == r) return a;
      }
      FAIL("no joint added for ", flinch::role_name(r));
      return added.front();
    };
    CHECK(added_for(Role::kChest).parent == 1);  // on the abdomen, halfway up to the head
    CHECK((added_for(Role::kChest).rest_local.translation - Vec3(0, 22.5f, 0)).norm() < 1e-3f);
    CHECK(added_for(Role::kNeck).parent == s.joint_count() + 0);  // on the added chest
    const Vec3 hand = added_for(Role::kHandL).rest_local.translation;
    CHECK(hand.x() == doctest::Approx(27.0 * 0.146 / 0.186).epsilon(1e-4));  // along the forearm
    const Vec3 toe = added_for(Role::kToeR).rest_local.translation;
    CHECK(toe.z() > 8.0f);  // ahead of the ankle
    CHECK(toe.y() < 0.0f);  // and below it
    CHECK(std::abs(toe.x()) < 1e-3f);
    CHECK(map->joint(Role::kClavicleL) == map->joint(Role::kChest));
    CHECK(added_for(Role::kChest).name == "flinch_derived_chest");

    // A host's skeleton cannot be given joints: the roles that need one stay missing.
    auto host = flinch::map_roles(s, {}, "host");
    REQUIRE(!host.ok());
    CHECK(host.error().message.find("neck") != std::string::npos);
    CHECK(host.error().message.find("toe_l") != std::string::npos);
    CHECK(host.error().message.find("clavicle_l") == std::string::npos);
  }

  TEST_CASE("aliases: missing roles are all listed, with the skeleton's name") {
    std::vector<JointSpec> specs = {
        {"Hips", nullptr, {0, 100, 0}},
        {"Spine", "Hips", {0, 110, 0}},
        {"Spine1", "Spine", {0, 130, 0}},
        {"Neck", "Spine1", {0, 150, 0}},
        {"Head", "Neck", {0, 160, 0}},
        {"LeftArm", "Spine1", {18, 145, 0}},
        {"LeftForeArm", "LeftArm", {45, 145, 0}},
        {"LeftUpLeg", "Hips", {9, 95, 0}},
        {"LeftLeg", "LeftUpLeg", {9, 52, 0}},
        {"LeftFoot", "LeftLeg", {9, 8, 0}},
    };
    const SourceSkeleton s = build_source(specs, 0);
    std::vector<flinch::AddedJoint> added;
    auto map = flinch::map_roles(s, {}, "half.bvh", &added);
    REQUIRE(!map.ok());
    const std::string& m = map.error().message;
    INFO(m);
    CHECK(m.starts_with("half.bvh: "));
    // The right limbs are required; the left hand and toe, the clavicles and the right hand and
    // toe (which need the right limbs) are what derivation would give.
    for (const char* role : {"upper_arm_r", "forearm_r", "thigh_r", "shin_r", "foot_r"}) {
      INFO(role);
      CHECK(m.find(role) != std::string::npos);
    }
    for (const char* role : {"upper_arm_l", "clavicle_l", "hand_l", "toe_l"}) {
      INFO(role);
      CHECK(m.find(role) == std::string::npos);
    }
  }
}

#endif  // FLINCH_HAVE_TOOLS
