// SPDX-License-Identifier: MIT
// import_file / import_manifest against every file in tests/data (CMU BVH in both naming
// conventions, ProAnimationBank FBX, the glTF CesiumMan and RobotExpressive rigs) and against
// broken files and manifests written on the fly. Expected frame counts and durations come from
// tests/data/*/SOURCES.md as the loader samples them (tests/import/source_scene_tests.cpp).
#include <doctest/doctest.h>

#if FLINCH_HAVE_TOOLS

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "editor_tools/lib/import/importer.h"
#include "editor_tools/lib/import/source_scene.h"
#include "runtime/anim/humanoid.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "tests/support/bvh_edits.h"
#include "tests/support/require_ok.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using flinch::kRoleCount;
using flinch::Pose;
using flinch::Quat;
using flinch::RawClip;
using flinch::Role;
using flinch::Transform;
using flinch::Vec3;
using flinch::tools::import_file;
using flinch::tools::import_manifest;
using flinch::tools::ImportedClips;
using flinch::tools::ImportOptions;

fs::path data_file(const std::string& relative) {
  return fs::path(FLINCH_TEST_DATA_DIR) / relative;
}

size_t at(Role r) { return static_cast<size_t>(flinch::index_of(r)); }

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every test folder is named after this suite.
struct TempDir : flinch::testing::TempDir {
  TempDir() : flinch::testing::TempDir("flinch_importer") {}
};

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (size_t at_ = text.find(from); at_ != std::string::npos;
       at_ = text.find(from, at_ + to.size())) {
    text.replace(at_, from.size(), to);
  }
  return text;
}

/// Model-space transforms of one clip frame on the imported canonical skeleton.
std::vector<Transform> frame_model(const ImportedClips& imported, const RawClip& clip, int frame) {
  auto skeleton = flinch::Skeleton::build(imported.skeleton);
  REQUIRE(skeleton.ok());
  Pose pose(kRoleCount);
  const size_t f = static_cast<size_t>(frame);
  std::copy_n(clip.rotations.begin() + static_cast<long>(f * kRoleCount), kRoleCount,
              pose.rotations.begin());
  pose.root_translation = clip.root_translations[f];
  std::vector<Transform> model(kRoleCount);
  flinch::local_to_model(*skeleton, pose, model);
  return model;
}

std::vector<Vec3> frame_positions(const ImportedClips& imported, const RawClip& clip, int frame) {
  std::vector<Vec3> p;
  for (const Transform& t : frame_model(imported, clip, frame)) p.push_back(t.translation);
  return p;
}

/// Standing height estimate: head joint to the lowest foot or toe joint, scaled by the stature
/// over the skull-base height (the head joint sits at about 87% of the stature, Winter 2009).
float standing_height(const std::vector<Vec3>& p) {
  const float ground = std::min({p[at(Role::kFootL)].y(), p[at(Role::kFootR)].y(),
                                 p[at(Role::kToeL)].y(), p[at(Role::kToeR)].y()});
  return (p[at(Role::kHead)].y() - ground) / 0.87f;
}

/// Upright, facing +Z, left at +X, feet below knees below hips. The toe is in front of the
/// ankle on the stance (lower) foot; a swinging foot may point back (CesiumMan's walk has no
/// frame with both feet down).
void check_standing(const std::vector<Transform>& model) {
  std::vector<Vec3> p;
  for (const Transform& t : model) p.push_back(t.translation);
  auto y = [&p](Role r) { return p[at(r)].y(); };
  CHECK(y(Role::kHead) > y(Role::kNeck));
  CHECK(y(Role::kNeck) > y(Role::kPelvis));
  for (bool left : {true, false}) {
    const std::string side = left ? "left leg" : "right leg";
    INFO(side);
    const Role thigh = left ? Role::kThighL : Role::kThighR;
    const Role shin = left ? Role::kShinL : Role::kShinR;
    const Role foot = left ? Role::kFootL : Role::kFootR;
    CHECK(y(Role::kPelvis) > y(foot));
    CHECK(y(thigh) > y(shin));
    CHECK(y(shin) > y(foot));
  }
  const bool left_stance = y(Role::kFootL) < y(Role::kFootR);
  const Role foot = left_stance ? Role::kFootL : Role::kFootR;
  const Role toe = left_stance ? Role::kToeL : Role::kToeR;
  CHECK(p[at(toe)].z() > p[at(foot)].z());  // the toe is in front: facing +Z
  const Vec3 pelvis_forward = model[at(Role::kPelvis)].rotation * Vec3::UnitZ();
  CHECK(pelvis_forward.z() > 0.8f);
  CHECK(p[at(Role::kThighL)].x() > p[at(Role::kPelvis)].x());
  CHECK(p[at(Role::kPelvis)].x() > p[at(Role::kThighR)].x());
  CHECK(p[at(Role::kUpperArmL)].x() > p[at(Role::kUpperArmR)].x());
}

struct TakeSpec {
  std::string clip;
  int frames;
  double rate;
  double duration;
};

struct FileSpec {
  std::string file;
  std::string convention;
  std::string unit;
  std::vector<TakeSpec> takes;
  int standing_clip;   ///< which clip holds a standing frame
  int standing_frame;  ///< a frame where the character stands upright
  std::string unit_option = "auto";
  /// Joint names expected for a few roles (chains and side picks).
  std::vector<std::pair<Role, std::string>> joints;
};

// clang-format off
const std::vector<FileSpec>& data_files() {
  static const std::vector<FileSpec> files = {
      {"mocap/cmu_01_01_forward_jumps.bvh", "cmu_motionbuilder", "cmu",
       {{"cmu_01_01_forward_jumps", 2752, 120.0, 22.925}}, 0, 1, "auto",
       {{Role::kSpine, "Spine"}, {Role::kChest, "Spine1"}, {Role::kNeck, "Neck1"},
        {Role::kUpperArmL, "LeftArm"}, {Role::kToeR, "RightToeBase"}}},
      {"mocap/cmu_run_excerpt_75f.bvh", "cmu_motionbuilder", "cmu",
       {{"cmu_run_excerpt_75f", 75, 120.0, 74.0 / 120.0}}, 0, 0, "auto", {}},
      {"mocap/cmu_131_01_start_walk_stop_3dsmax.bvh", "cmu_3dsmax", "cmu",
       {{"cmu_131_01_start_walk_stop_3dsmax", 994, 120.0, 8.275}}, 0, 60, "auto",
       {{Role::kSpine, "Chest"}, {Role::kChest, "Chest2"}, {Role::kNeck, "Neck"},
        {Role::kClavicleL, "LeftCollar"}, {Role::kUpperArmL, "LeftShoulder"},
        {Role::kHandR, "RightWrist"}, {Role::kFootL, "LeftAnkle"}}},
      {"mocap/cmu_131_03_start_hop_stop_3dsmax.bvh", "cmu_3dsmax", "cmu",
       {{"cmu_131_03_start_hop_stop_3dsmax", 1102, 120.0, 9.175}}, 0, 60, "auto", {}},
      {"mocap/pab_idle_crossarms.fbx", "proanimationbank", "cm",
       {{"pab_idle_crossarms", 259, 30.0, 8.6}}, 0, 0, "auto",
       {{Role::kPelvis, "Pelvis"}, {Role::kSpine, "Spine"}, {Role::kChest, "Spine3"},
        {Role::kHandL, "Lefthand"}, {Role::kToeL, "LeftFootThumb1"}}},
      {"mocap/pab_idle_fidget.fbx", "proanimationbank", "cm",
       {{"pab_idle_fidget", 101, 30.0, 100.0 / 30.0}}, 0, 0, "auto", {}},
      {"mocap/pab_locomotions_walk_jog_run.fbx", "proanimationbank", "cm",
       {{"pab_locomotions_walk_jog_run/jog", 25, 30.0, 0.8},
        {"pab_locomotions_walk_jog_run/run", 21, 30.0, 20.0 / 30.0},
        {"pab_locomotions_walk_jog_run/walk", 41, 30.0, 40.0 / 30.0}}, 2, 0, "auto", {}},
      {"models/CesiumMan.glb", "cesiumman", "m", {{"CesiumMan", 61, 30.0, 2.0}}, 0, 0, "auto",
       {{Role::kClavicleL, "torso_joint_3"}, {Role::kUpperArmL, "Skeleton_arm_joint_L__4_"},
        {Role::kHandR, "Skeleton_arm_joint_R__3_"}, {Role::kToeL, "leg_joint_L_5"}}},
      // RobotExpressive is a 4 m robot in glTF metres; the standing check imports it at 0.45 m
      // per unit (a human-sized robot) — see test "RobotExpressive in declared units".
      {"models/RobotExpressive.glb", "robotexpressive", "0.45",
       {{"RobotExpressive/Dance", 101, 30.0, 100.0 / 30.0},
        {"RobotExpressive/Death", 30, 30.0, 29.0 / 30.0},
        {"RobotExpressive/Idle", 101, 30.0, 100.0 / 30.0},
        {"RobotExpressive/Jump", 22, 30.0, 0.7},
        {"RobotExpressive/No", 51, 30.0, 50.0 / 30.0},
        {"RobotExpressive/Punch", 26, 30.0, 25.0 / 30.0},
        {"RobotExpressive/Running", 30, 30.0, 29.0 / 30.0},
        {"RobotExpressive/Sitting", 13, 30.0, 0.4},
        {"RobotExpressive/Standing", 13, 30.0, 0.4},
        {"RobotExpressive/ThumbsUp", 49, 30.0, 1.6},
        {"RobotExpressive/Walking", 30, 30.0, 29.0 / 30.0},
        {"RobotExpressive/WalkJump", 26, 30.0, 25.0 / 30.0},
        {"RobotExpressive/Wave", 56, 30.0, 55.0 / 30.0},
        {"RobotExpressive/Yes", 51, 30.0, 50.0 / 30.0}}, 2, 0, "0.45",
       {{Role::kPelvis, "Hips"}, {Role::kSpine, "Abdomen"}, {Role::kChest, "Torso"},
        {Role::kHandL, "Palm2.L"}, {Role::kFootR, "Foot.R"}, {Role::kToeR, "Foot.R_end"}}},
  };
  return files;
}
// clang-format on

/// The run excerpt, edited: the smallest real BVH to break in small ways.
std::string run_excerpt() { return read_text(data_file("mocap/cmu_run_excerpt_75f.bvh")); }

/// The largest angle between the two clips' role rotations over `frames` frames, the roles in
/// `skip` left out, `offset` frames into `original`. [Units: rad]
float largest_rotation_difference(const RawClip& edited, const RawClip& original, int offset,
                                  int frames, const std::vector<Role>& skip) {
  float worst = 0.0f;
  for (int f = 0; f < frames; ++f) {
    for (Role r : flinch::all_roles()) {
      if (std::find(skip.begin(), skip.end(), r) != skip.end()) continue;
      const size_t a = static_cast<size_t>(f) * kRoleCount + at(r);
      const size_t b = static_cast<size_t>(f + offset) * kRoleCount + at(r);
      worst = std::max(worst, edited.rotations[a].angularDistance(original.rotations[b]));
    }
  }
  return worst;
}

const flinch::tools::RoleReport& role_in(const ImportedClips& imported, Role r) {
  return imported.report.roles[at(r)];
}

/// The text of a BVH with `delta` added to one position channel of `joint` on every frame.
std::string with_moved_translation(const std::string& text, const std::string& joint, int axis,
                                   double delta) {
  // The column: the channels of every joint before it in the hierarchy, plus the axis.
  size_t column = 0;
  const size_t joint_at = text.find("JOINT " + joint + "\n");
  REQUIRE(joint_at != std::string::npos);
  for (size_t c = text.find("CHANNELS"); c < joint_at; c = text.find("CHANNELS", c + 1)) {
    column += static_cast<size_t>(std::stoi(text.substr(c + 9)));
  }
  column += static_cast<size_t>(axis);
  std::istringstream in(text);
  std::string out, line;
  bool motion = false;
  while (std::getline(in, line)) {
    if (motion && !line.empty()) {
      std::istringstream numbers(line);
      std::vector<std::string> values{std::istream_iterator<std::string>(numbers),
                                      std::istream_iterator<std::string>()};
      REQUIRE(column < values.size());
      values[column] = std::to_string(std::stod(values[column]) + delta);
      line.clear();
      for (const std::string& v : values) line += v + " ";
    }
    if (line.starts_with("Frame Time:")) motion = true;
    out += line + "\n";
  }
  return out;
}

void check_starts_with_path(const flinch::Error& e, const fs::path& file) {
  INFO("message: ", e.message);
  CHECK(e.message.starts_with(file.string()));
}

}  // namespace

TEST_SUITE("import") {
  TEST_CASE("import: every data file imports with every role mapped and standing frames upright") {
    for (const FileSpec& spec : data_files()) {
      INFO("file ", spec.file);
      ImportOptions options;
      options.unit = spec.unit_option;
      auto imported = import_file(data_file(spec.file), options);
      REQUIRE_OK(imported);
      CHECK(imported->report.convention == spec.convention);
      CHECK(imported->report.unit == spec.unit);
      CHECK(imported->report.up_axis == "+y");
      CHECK(imported->report.forward_axis == "+z");
      REQUIRE(imported->clips.size() == spec.takes.size());
      for (size_t t = 0; t < spec.takes.size(); ++t) {
        const RawClip& clip = imported->clips[t];
        INFO("clip ", clip.name);
        CHECK(clip.name == spec.takes[t].clip);
        CHECK(clip.frame_count() == spec.takes[t].frames);
        CHECK(static_cast<double>(clip.frame_rate) ==
              doctest::Approx(spec.takes[t].rate).epsilon(1e-6));
        CHECK(std::abs(static_cast<double>(clip.duration()) - spec.takes[t].duration) < 1e-3);
        CHECK(clip.validate(kRoleCount).ok());
      }
      const flinch::RawLibrary library{imported->skeleton, imported->clips};
      CHECK(library.validate().ok());
      const RawClip& standing = imported->clips[static_cast<size_t>(spec.standing_clip)];
      const std::vector<Transform> model = frame_model(*imported, standing, spec.standing_frame);
      check_standing(model);
      const std::vector<Vec3> p = frame_positions(*imported, standing, spec.standing_frame);
      const float height = standing_height(p);
      MESSAGE(spec.file, ": ", spec.convention, ", unit ", imported->report.unit, " (",
              imported->report.unit_source, "), up ", imported->report.up_axis, " forward ",
              imported->report.forward_axis, ", standing height ", height, " m at frame ",
              spec.standing_frame, " of ", standing.name, ", pelvis rest height ",
              imported->pelvis_rest_height, " m");
      CHECK(height > 1.0f);
      CHECK(height < 2.2f);
    }
  }

  TEST_CASE("import: the role chains pick the right joints of each convention") {
    for (const FileSpec& spec : data_files()) {
      if (spec.joints.empty()) continue;
      INFO("file ", spec.file);
      ImportOptions options;
      options.unit = spec.unit_option;
      // The role map is internal to import_file; rebuild it from the file's rest skeleton.
      auto scene = flinch::tools::load_source_scene(data_file(spec.file));
      REQUIRE(scene.ok());
      flinch::SourceSkeleton s;
      for (const auto& j : scene->joints) {
        s.names.push_back(j.name);
        s.parents.push_back(j.parent);
        const Transform parent =
            j.parent < 0 ? Transform::identity() : s.rest_global[static_cast<size_t>(j.parent)];
        s.rest_global.push_back(parent * j.rest_local);
      }
      auto map = flinch::map_roles(s, {}, spec.file);
      REQUIRE(map.ok());
      CHECK(map->convention == spec.convention);
      for (const auto& [role, name] : spec.joints) {
        INFO("role ", flinch::role_name(role));
        CHECK(s.names[static_cast<size_t>(map->joint(role))] == name);
      }
    }
  }

  TEST_CASE("import: untidy real mocap imports without a role map and keeps its motion") {
    struct Untidy {
      const char* file;
      const char* original;  // the unedited file the edit was made from
      int original_frame;    // its frame that is the edit's frame 0
      const char* convention;
      std::vector<Role> derived;  // the roles the edit left without a joint
    };
    const Untidy files[] = {
        // A boxing-style take whose toes are "LeftToes": no table knows that toe name.
        {"mocap/cmu_131_03_stand_lefttoes.bvh",
         "mocap/cmu_131_03_start_hop_stop_3dsmax.bvh",
         0,
         "joint_names",
         {}},
        // Daz/Poser names whose feet end in End Sites: the toes are derived from them.
        {"mocap/cmu_131_01_stand_daz_endsites.bvh",
         "mocap/cmu_131_01_start_walk_stop_3dsmax.bvh",
         840,
         "daz_poser",
         {Role::kToeL, Role::kToeR}},
        // Blender's .L/.R names and translation channels, no hands and no toes.
        {"mocap/cmu_131_01_stand_blender.bvh",
         "mocap/cmu_131_01_start_walk_stop_3dsmax.bvh",
         870,
         "joint_names",
         {Role::kHandL, Role::kHandR, Role::kToeL, Role::kToeR}},
    };
    for (const Untidy& u : files) {
      INFO(u.file);
      auto edited = import_file(data_file(u.file));
      REQUIRE_OK(edited);
      auto original = import_file(data_file(u.original));
      REQUIRE_OK(original);
      CHECK(edited->report.convention == u.convention);
      std::vector<Role> derived;
      for (Role r : flinch::all_roles()) {
        const flinch::tools::RoleReport& report = role_in(*edited, r);
        CHECK(report.role == r);
        CHECK(report.matched_by != flinch::RoleMatch::kNone);
        if (report.matched_by == flinch::RoleMatch::kDerived) derived.push_back(r);
      }
      CHECK(derived == u.derived);
      // The same body: the canonical skeleton is the original's (a derived hand or toe stands on
      // the End Site where the removed joint was).
      REQUIRE(edited->skeleton.bind_local.size() == original->skeleton.bind_local.size());
      for (size_t j = 0; j < edited->skeleton.bind_local.size(); ++j) {
        INFO("role ", flinch::role_name(flinch::role_at(static_cast<int>(j))));
        CHECK((edited->skeleton.bind_local[j].translation -
               original->skeleton.bind_local[j].translation)
                  .norm() < 1e-5f);
      }
      // The same motion on every role that kept its joint; a derived hand or toe moves rigidly
      // with the forearm or the foot.
      const RawClip& e = edited->clips.front();
      REQUIRE(e.frame_count() == 120);
      CHECK(largest_rotation_difference(e, original->clips.front(), u.original_frame, 120,
                                        u.derived) < 1e-4f);
      for (int f = 1; f < 120; ++f) {
        const Vec3 moved = e.root_translations[static_cast<size_t>(f)] - e.root_translations[0];
        const auto& o = original->clips.front().root_translations;
        const Vec3 original_moved =
            o[static_cast<size_t>(f + u.original_frame)] - o[static_cast<size_t>(u.original_frame)];
        CHECK((moved - original_moved).norm() < 1e-5f);
      }
      CHECK(edited->report.translations.animated_joints == 0);
    }

    // What the report names, file by file.
    auto toes = import_file(data_file(files[0].file));
    REQUIRE_OK(toes);
    CHECK(role_in(*toes, Role::kToeL).joint == "LeftToes");
    CHECK(role_in(*toes, Role::kClavicleR).joint == "RightShoulder");
    CHECK(role_in(*toes, Role::kUpperArmR).joint == "RightArm");
    CHECK(role_in(*toes, Role::kThighL).joint == "LeftUpLeg");  // not LHipJoint
    auto daz = import_file(data_file(files[1].file));
    REQUIRE_OK(daz);
    CHECK(role_in(*daz, Role::kToeL).joint == "EndSite_lFoot");
    CHECK(role_in(*daz, Role::kThighR).joint == "rThigh");  // not rButtock
    auto blender = import_file(data_file(files[2].file));
    REQUIRE_OK(blender);
    CHECK(role_in(*blender, Role::kPelvis).joint == "pelvis");
    CHECK(role_in(*blender, Role::kThighL).joint == "thigh.L");  // not pelvis.L
    CHECK(role_in(*blender, Role::kClavicleL).joint == "shoulder.L");
    CHECK(role_in(*blender, Role::kUpperArmL).joint == "upper_arm.L");
    CHECK(role_in(*blender, Role::kChest).joint == "spine.002");
    CHECK(role_in(*blender, Role::kHandR).joint == "EndSite_forearm.R");
    CHECK(role_in(*blender, Role::kToeR).joint == "EndSite_foot.R");
  }

  TEST_CASE("import: a translation channel that moves a joint off its bone is reported") {
    const TempDir dir;
    const std::string blender = read_text(data_file("mocap/cmu_131_01_stand_blender.bvh"));
    // 2 CMU units (11.3 cm) along the shin's Y on every frame: a stretched thigh.
    const fs::path file =
        dir.write("stretched.bvh", with_moved_translation(blender, "shin.L", 1, 2.0));
    auto imported = import_file(file);
    REQUIRE_OK(imported);
    const flinch::tools::TranslationReport& t = imported->report.translations;
    CHECK(t.animated_joints == 1);
    CHECK(t.worst_joint == "shin.L");
    CHECK(t.worst_m == doctest::Approx(2.0 * 0.0254 / 0.45).epsilon(1e-3));
    // The clip keeps Flinch's bone lengths: the same rotations as the unstretched file.
    auto plain = import_file(data_file("mocap/cmu_131_01_stand_blender.bvh"));
    REQUIRE_OK(plain);
    CHECK(largest_rotation_difference(imported->clips.front(), plain->clips.front(), 0, 120, {}) <
          1e-4f);
  }

  TEST_CASE("import: RobotExpressive in declared units is a 4 m robot; the unit option rescales") {
    auto declared = import_file(data_file("models/RobotExpressive.glb"));
    REQUIRE(declared.ok());
    CHECK(declared->report.unit == "m");
    CHECK(declared->report.unit_source == "declared");
    const auto big = frame_positions(*declared, declared->clips[2], 0);
    MESSAGE("RobotExpressive in glTF metres: standing height ", standing_height(big), " m");
    CHECK(standing_height(big) > 3.0f);
    CHECK(standing_height(big) < 4.5f);
    ImportOptions options;
    options.unit = "0.45";
    auto scaled = import_file(data_file("models/RobotExpressive.glb"), options);
    REQUIRE(scaled.ok());
    CHECK(scaled->report.unit_source == "option");
    CHECK(scaled->pelvis_rest_height ==
          doctest::Approx(0.45f * declared->pelvis_rest_height).epsilon(1e-4));
  }

  TEST_CASE("import: the rest frame of a T-pose file is the canonical T-pose") {
    // CMU Motionbuilder frame 0 is a T-pose; the BVH rest (OFFSETs) is one too, so the
    // canonical pose at frame 0 is near identity for arms and legs.
    auto imported = import_file(data_file("mocap/cmu_run_excerpt_75f.bvh"));
    REQUIRE(imported.ok());
    const auto p = frame_positions(*imported, imported->clips[0], 0);
    const Vec3 arm = (p[at(Role::kHandL)] - p[at(Role::kUpperArmL)]).normalized();
    CHECK(arm.x() > 0.95f);  // arm out to the left, +X
    const Vec3 leg = (p[at(Role::kFootR)] - p[at(Role::kThighR)]).normalized();
    CHECK(leg.y() < -0.95f);
  }

  TEST_CASE("import: mirror(mirror(clip)) is the clip on every imported clip (1e-5)") {
    for (const FileSpec& spec : data_files()) {
      INFO("file ", spec.file);
      auto imported = import_file(data_file(spec.file));
      REQUIRE(imported.ok());
      for (const RawClip& clip : imported->clips) {
        INFO("clip ", clip.name);
        const RawClip twice = flinch::mirror_clip(flinch::mirror_clip(clip));
        CHECK(twice.name == clip.name);
        float worst = 0.0f;
        for (size_t i = 0; i < clip.rotations.size(); ++i) {
          worst = std::max(
              worst,
              (twice.rotations[i].coeffs() - clip.rotations[i].coeffs()).cwiseAbs().maxCoeff());
        }
        for (size_t f = 0; f < clip.root_translations.size(); ++f) {
          worst = std::max(
              worst,
              (twice.root_translations[f] - clip.root_translations[f]).cwiseAbs().maxCoeff());
        }
        CHECK(worst <= 1e-5f);
      }
    }
  }

  TEST_CASE("import: --mirror adds a mirrored copy whose bind skeleton is symmetric") {
    ImportOptions options;
    options.mirror = true;
    auto imported = import_file(data_file("mocap/cmu_run_excerpt_75f.bvh"), options);
    REQUIRE(imported.ok());
    REQUIRE(imported->clips.size() == 2);
    CHECK(imported->clips[1].name == "cmu_run_excerpt_75f_mirror");
    CHECK(imported->reports[1].mirrored);
    const auto& o = imported->skeleton.bind_local;
    for (Role r : flinch::all_roles()) {
      INFO(flinch::role_name(r));
      const Vec3 a = o[at(r)].translation, b = o[at(flinch::mirror_role(r))].translation;
      CHECK((a - Vec3(-b.x(), b.y(), b.z())).norm() < 1e-6f);
    }
    // The mirrored first frame is the original's mirror image: the left hand goes right.
    const auto p = frame_positions(*imported, imported->clips[0], 10);
    const auto m = frame_positions(*imported, imported->clips[1], 10);
    const Vec3 l = p[at(Role::kHandL)], r = m[at(Role::kHandR)];
    CHECK((l - Vec3(-r.x(), r.y(), r.z())).norm() < 1e-4f);
  }

  TEST_CASE("import: several files into one library scale later roots by pelvis height") {
    const std::vector<fs::path> files = {data_file("mocap/pab_idle_fidget.fbx"),
                                         data_file("mocap/cmu_run_excerpt_75f.bvh")};
    std::vector<flinch::tools::ImportedClipReport> reports;
    auto library = flinch::tools::import_files(files, {}, &reports);
    REQUIRE_OK(library);
    REQUIRE(library->clips.size() == 2);
    REQUIRE(reports.size() == 2);
    auto pab = import_file(files[0]);
    auto cmu = import_file(files[1]);
    REQUIRE((pab.ok() && cmu.ok()));
    CHECK(library->skeleton.bind_local[5].translation == pab->skeleton.bind_local[5].translation);
    const float ratio = pab->pelvis_rest_height / cmu->pelvis_rest_height;
    const Vec3 expected = ratio * cmu->clips[0].root_translations[40];
    CHECK((library->clips[1].root_translations[40] - expected).norm() < 1e-5f);
    CHECK(library->clips[1].rotations[77].coeffs() == cmu->clips[0].rotations[77].coeffs());
    CHECK(reports[1].file.convention == "cmu_motionbuilder");
  }

  TEST_CASE("import: a manifest builds a tagged library") {
    const TempDir dir;
    const std::string run =
        fs::relative(data_file("mocap/cmu_run_excerpt_75f.bvh"), dir.path()).generic_string();
    const std::string idle =
        fs::relative(data_file("mocap/pab_idle_crossarms.fbx"), dir.path()).generic_string();
    const std::string loco =
        fs::relative(data_file("mocap/pab_locomotions_walk_jog_run.fbx"), dir.path())
            .generic_string();
    const fs::path manifest = dir.write("m.json", R"({
      "mirror": true,
      "clips": [
        {"file": ")" + idle + R"(", "name": "idle", "idle": true},
        {"file": ")" + run + R"(", "name": "duck", "frames": [1, 60], "region": "head",
         "direction": "front_left", "intensity": "exaggerated", "action": "duck", "apex": 0.25,
         "ends_at_stance": false},
        {"file": ")" + loco + R"(", "take": "walk", "region": "legs", "direction": "back"}
      ]})");
    std::vector<flinch::tools::ImportedClipReport> reports;
    auto library = import_manifest(manifest, &reports);
    REQUIRE_OK(library);
    REQUIRE(library->clips.size() == 5);  // 3 + mirrors of the 2 non-idle clips
    const auto& c = library->clips;
    CHECK(c[0].name == "idle");
    CHECK(c[0].tags.is_idle);
    CHECK(c[0].looping);
    CHECK(c[1].name == "duck");
    CHECK(c[1].frame_count() == 60);
    CHECK(c[1].tags.region == flinch::Region::kHead);
    CHECK(c[1].tags.direction == flinch::Direction::kFrontLeft);
    CHECK(c[1].tags.intensity == flinch::Intensity::kExaggerated);
    CHECK(c[1].tags.action == "duck");
    CHECK(c[1].tags.apex_time == doctest::Approx(0.25f));
    CHECK(!c[1].tags.ends_at_stance);
    CHECK(!c[1].looping);
    CHECK(c[2].name == "pab_locomotions_walk_jog_run/walk");
    CHECK(c[2].frame_count() == 41);
    CHECK(c[3].name == "duck_mirror");
    CHECK(c[3].tags.direction == flinch::Direction::kFrontRight);
    CHECK(c[4].name == "pab_locomotions_walk_jog_run/walk_mirror");
    CHECK(library->validate().ok());
    CHECK(reports.size() == 5);
    CHECK(reports[2].take == "walk");
    // Frame 1 of the duck clip is frame 1 of the file (root scaled to the PAB skeleton).
    auto cmu = import_file(data_file("mocap/cmu_run_excerpt_75f.bvh"));
    REQUIRE(cmu.ok());
    CHECK(c[1].rotations[kRoleCount * 3].coeffs() ==
          cmu->clips[0].rotations[kRoleCount * 4].coeffs());
  }

  // --- errors: each names the file and the problem -------------------------------------------

  TEST_CASE("import error: missing file") {
    const fs::path missing = data_file("mocap/no_such_file.bvh");
    auto r = import_file(missing);
    REQUIRE(!r.ok());
    check_starts_with_path(r.error(), missing);
    CHECK(r.error().message.find("not found") != std::string::npos);
  }

  TEST_CASE("import error: unsupported format (.txt)") {
    const TempDir dir;
    const fs::path file = dir.write("notes.txt", run_excerpt());
    auto r = import_file(file);
    REQUIRE(!r.ok());
    check_starts_with_path(r.error(), file);
    CHECK(r.error().message.find("unsupported") != std::string::npos);
    CHECK(r.error().message.find(".txt") != std::string::npos);
  }

  TEST_CASE("import error: a skeleton missing required roles lists them") {
    const TempDir dir;
    std::string text = replace_all(run_excerpt(), "JOINT LeftArm", "JOINT LeftUpperArmX");
    text = replace_all(text, "JOINT RightToeBase", "JOINT RToeX");
    text = replace_all(text, "JOINT Head", "JOINT Skull");
    const fs::path file = dir.write("renamed.bvh", text);
    auto r = import_file(file);
    REQUIRE(!r.ok());
    const std::string& m = r.error().message;
    INFO(m);
    check_starts_with_path(r.error(), file);
    for (const char* role : {"upper_arm_l", "head"}) CHECK(m.find(role) != std::string::npos);
    CHECK(m.find("upper_arm_r") == std::string::npos);
    CHECK(m.find("toe_r") == std::string::npos);  // derived: the right foot's only child
  }

  TEST_CASE("import error: an explicit role map fixes renamed joints; bad entries are named") {
    const TempDir dir;
    const std::string text = replace_all(run_excerpt(), "JOINT LeftArm", "JOINT LeftUpperArmX");
    const fs::path file = dir.write("renamed.bvh", text);
    ImportOptions options;
    options.role_map = {{"upper_arm_l", "LeftUpperArmX"}};
    auto fixed = import_file(file, options);
    REQUIRE_OK(fixed);
    CHECK(fixed->report.convention == "cmu_motionbuilder+explicit");
    options.role_map_file =
        dir.write("map.json", R"({"upper_arm_l": "LeftUpperArmX", "elbow": "X"})");
    auto bad = import_file(file, options);
    REQUIRE(!bad.ok());
    check_starts_with_path(bad.error(), options.role_map_file);
    CHECK(bad.error().message.find("unknown role 'elbow'") != std::string::npos);
    options.role_map_file.clear();
    options.role_map = {{"upper_arm_l", "NoSuchJoint"}};
    auto missing = import_file(file, options);
    REQUIRE(!missing.ok());
    check_starts_with_path(missing.error(), file);
    CHECK(missing.error().message.find("'NoSuchJoint'") != std::string::npos);
  }

  TEST_CASE("import error: NaN in the motion data") {
    const TempDir dir;
    const fs::path file =
        dir.write("nan.bvh", flinch::testing::run_excerpt_with_nan(run_excerpt()));
    auto r = import_file(file);
    REQUIRE(!r.ok());
    check_starts_with_path(r.error(), file);
    CHECK(r.error().message.find("NaN") != std::string::npos);
  }

  TEST_CASE("import error: zero frame rate") {
    const TempDir dir;
    const fs::path file = dir.write(
        "zero_rate.bvh", replace_all(run_excerpt(), "Frame Time: .0083333", "Frame Time: 0"));
    auto r = import_file(file);
    REQUIRE(!r.ok());
    check_starts_with_path(r.error(), file);
    CHECK(r.error().message.find("frame rate") != std::string::npos);
  }

  TEST_CASE("import error: bad unit, axis and fps options") {
    ImportOptions options;
    options.unit = "furlong";
    auto unit = import_file(data_file("mocap/cmu_run_excerpt_75f.bvh"), options);
    REQUIRE(!unit.ok());
    CHECK(unit.error().message.find("'furlong'") != std::string::npos);
    options = {};
    options.up = flinch::tools::UpAxis::kZ;  // the BVH is Y-up; its thighs lie along X: fine
    options.forward = "+x";                  // ...but forward along left is not
    auto axes = import_file(data_file("mocap/cmu_run_excerpt_75f.bvh"), options);
    REQUIRE(!axes.ok());
    check_starts_with_path(axes.error(), data_file("mocap/cmu_run_excerpt_75f.bvh"));
    options = {};
    options.fps = -1.0;
    CHECK(!import_file(data_file("mocap/cmu_run_excerpt_75f.bvh"), options).ok());
  }

  TEST_CASE("import error: a Z-up reading of a Y-up file is refused, not silently upside down") {
    ImportOptions options;
    options.up = flinch::tools::UpAxis::kZ;
    options.forward = "-y";
    auto r = import_file(data_file("mocap/cmu_run_excerpt_75f.bvh"), options);
    REQUIRE(!r.ok());
    CHECK(r.error().message.find("up axis") != std::string::npos);
  }

  TEST_CASE("import error: manifest with an unknown key") {
    const TempDir dir;
    const std::string run =
        fs::relative(data_file("mocap/cmu_run_excerpt_75f.bvh"), dir.path()).generic_string();
    SUBCASE("in a clip") {
      const fs::path m = dir.write("m.json", R"({"clips": [{"file": ")" + run + R"("},
                                               {"file": ")" +
                                                 run + R"(", "name": "b", "colour": "red"}]})");
      auto r = import_manifest(m);
      REQUIRE(!r.ok());
      check_starts_with_path(r.error(), m);
      CHECK(r.error().message.find("clips[1]") != std::string::npos);
      CHECK(r.error().message.find("'colour'") != std::string::npos);
    }
    SUBCASE("at the top") {
      const fs::path m =
          dir.write("m.json", R"({"scale": 2, "clips": [{"file": ")" + run + R"("}]})");
      auto r = import_manifest(m);
      REQUIRE(!r.ok());
      check_starts_with_path(r.error(), m);
      CHECK(r.error().message.find("'scale'") != std::string::npos);
    }
    SUBCASE("a bad enum string") {
      const fs::path m =
          dir.write("m.json", R"({"clips": [{"file": ")" + run + R"(", "direction": "up"}]})");
      auto r = import_manifest(m);
      REQUIRE(!r.ok());
      check_starts_with_path(r.error(), m);
      CHECK(r.error().message.find("clips[0]") != std::string::npos);
      CHECK(r.error().message.find("'direction'") != std::string::npos);
    }
    SUBCASE("a missing clip file names the manifest, the clip and the file") {
      const fs::path m = dir.write("m.json", R"({"clips": [{"file": "gone.bvh"}]})");
      auto r = import_manifest(m);
      REQUIRE(!r.ok());
      check_starts_with_path(r.error(), m);
      CHECK(r.error().message.find("clips[0]") != std::string::npos);
      CHECK(r.error().message.find("gone.bvh") != std::string::npos);
    }
  }

  TEST_CASE("import error: manifest with frames out of range") {
    const TempDir dir;
    const std::string run =
        fs::relative(data_file("mocap/cmu_run_excerpt_75f.bvh"), dir.path()).generic_string();
    for (const char* frames : {"[0, 75]", "[-1, 10]", "[10, 10]"}) {
      INFO(frames);
      const fs::path m = dir.write(
          "m.json", R"({"clips": [{"file": ")" + run + R"(", "frames": )" + frames + "}]}");
      auto r = import_manifest(m);
      REQUIRE(!r.ok());
      check_starts_with_path(r.error(), m);
      CHECK(r.error().message.find("clips[0]") != std::string::npos);
      CHECK(r.error().message.find("'frames'") != std::string::npos);
    }
    const fs::path apex = dir.write(
        "a.json", R"({"clips": [{"file": ")" + run + R"(", "frames": [0, 12], "apex": 0.5}]})");
    auto r = import_manifest(apex);
    REQUIRE(!r.ok());
    CHECK(r.error().message.find("'apex'") != std::string::npos);
  }
}

#endif  // FLINCH_HAVE_TOOLS
