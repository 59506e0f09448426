// SPDX-License-Identifier: MIT
// load_source_scene() against every real file in tests/data (CMU BVH, ProAnimationBank FBX,
// Khronos / three.js glTF) and against small broken or hand-written files made on the fly. The
// expected numbers come from tests/data/*/SOURCES.md and were checked against the loader.
#include <doctest/doctest.h>

#if FLINCH_HAVE_TOOLS

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "editor_tools/lib/import/source_scene.h"
#include "tests/support/bvh_edits.h"

namespace {

namespace fs = std::filesystem;
using flinch::ErrorCode;
using flinch::Quat;
using flinch::Transform;
using flinch::Vec3;
using flinch::tools::load_source_scene;
using flinch::tools::SourceFormat;
using flinch::tools::SourceLoadOptions;
using flinch::tools::SourceScene;
using flinch::tools::SourceTake;

fs::path data_file(const std::string& relative) {
  return fs::path(FLINCH_TEST_DATA_DIR) / relative;
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A file with a unique name under the temp directory, removed when the object goes away.
class TempFile {
 public:
  TempFile(std::string_view extension, const std::string& contents) {
    static std::atomic<unsigned> counter{0};
    std::random_device random;
    path_ =
        fs::temp_directory_path() / ("flinch_source_scene_" + std::to_string(random()) + "_" +
                                     std::to_string(counter.fetch_add(1)) + std::string(extension));
    std::ofstream out(path_, std::ios::binary);
    out << contents;
  }
  ~TempFile() {
    std::error_code ignored;
    fs::remove(path_, ignored);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// The numbers of the BVH MOTION line for `frame` (0 = the first line after "Frame Time:").
std::vector<double> bvh_motion_line(const fs::path& file, int frame) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line) && line.rfind("Frame Time:", 0) != 0) {
  }
  for (int i = 0; i <= frame; ++i) std::getline(in, line);
  std::istringstream numbers(line);
  std::vector<double> values;
  for (double v = 0.0; numbers >> v;) values.push_back(v);
  return values;
}

/// Rz(z) · Ry(y) · Rx(x), degrees: the CMU root's "Zrotation Yrotation Xrotation".
Quat zyx_degrees(double z, double y, double x) {
  const auto rad = [](double degrees) {
    return static_cast<float>(degrees * std::numbers::pi / 180.0);
  };
  return Quat(Eigen::AngleAxisf(rad(z), Vec3::UnitZ()) * Eigen::AngleAxisf(rad(y), Vec3::UnitY()) *
              Eigen::AngleAxisf(rad(x), Vec3::UnitX()));
}

int joint_index(const SourceScene& scene, std::string_view name) {
  for (size_t j = 0; j < scene.joints.size(); ++j) {
    if (scene.joints[j].name == name) return static_cast<int>(j);
  }
  return -1;
}

/// World transforms of the rest pose (take < 0) or of one frame of a take.
std::vector<Transform> world_pose(const SourceScene& scene, int take, int frame) {
  const int count = static_cast<int>(scene.joints.size());
  std::vector<Transform> world(scene.joints.size());
  for (int j = 0; j < count; ++j) {
    const Transform& local = take < 0 ? scene.joints[static_cast<size_t>(j)].rest_local
                                      : scene.takes[static_cast<size_t>(take)].at(frame, j, count);
    const int parent = scene.joints[static_cast<size_t>(j)].parent;
    world[static_cast<size_t>(j)] = parent < 0 ? local : world[static_cast<size_t>(parent)] * local;
  }
  return world;
}

bool good_transform(const Transform& t) {
  return flinch::is_finite(t.translation) && flinch::is_finite(t.rotation) &&
         std::abs(t.rotation.norm() - 1.0f) < 1e-4f;
}

/// What every loaded scene must satisfy: one root first, parents before children, unique names,
/// nothing but joints, finite unit-rotation transforms everywhere.
void check_invariants(const SourceScene& scene) {
  REQUIRE(!scene.joints.empty());
  CHECK(scene.joints[0].parent == -1);
  std::set<std::string> names;
  for (size_t j = 0; j < scene.joints.size(); ++j) {
    const auto& joint = scene.joints[j];
    INFO("joint ", joint.name);
    if (j > 0) CHECK((joint.parent >= 0 && static_cast<size_t>(joint.parent) < j));
    CHECK(names.insert(joint.name).second);
    for (const char* leak : {"Camera", "Sky", "Footsteps", ".Target", "$AssimpFbx$"}) {
      CHECK(joint.name.find(leak) == std::string::npos);
    }
    CHECK(good_transform(joint.rest_local));
  }
  const size_t joint_count = scene.joints.size();
  for (const SourceTake& take : scene.takes) {
    INFO("take ", take.name);
    REQUIRE(take.local.size() == static_cast<size_t>(take.frame_count) * joint_count);
    size_t bad = 0;
    for (const Transform& t : take.local) bad += good_transform(t) ? 0 : 1;
    CHECK(bad == 0);
  }
}

struct TakeSpec {
  std::string name;
  int frames;
  double rate;
  double duration;
};

SourceScene load_ok(const fs::path& file, const SourceLoadOptions& options = {}) {
  auto result = load_source_scene(file, options);
  if (!result) FAIL_CHECK(result.error().message);
  REQUIRE(result.ok());
  check_invariants(*result);
  return std::move(result).value();
}

void check_takes(const SourceScene& scene, const std::vector<TakeSpec>& expected) {
  REQUIRE(scene.takes.size() == expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    const SourceTake& take = scene.takes[i];
    INFO("take ", expected[i].name);
    CHECK(take.name == expected[i].name);
    CHECK(take.frame_count == expected[i].frames);
    CHECK(take.frame_rate == doctest::Approx(expected[i].rate));
    CHECK(std::abs(take.duration() - expected[i].duration) < 1e-3);
  }
}

// --- BVH ---------------------------------------------------------------------------------------

/// Checks root position and rotation against the file's own numbers on frames 1 and the last,
/// and that every other joint keeps its OFFSET (BVH animates only the root's position).
void check_bvh_motion(const SourceScene& scene, const fs::path& file) {
  const SourceTake& take = scene.takes.at(0);
  const int count = static_cast<int>(scene.joints.size());
  for (const int frame : {1, take.frame_count - 1}) {
    INFO("frame ", frame);
    const std::vector<double> line = bvh_motion_line(file, frame);
    REQUIRE(line.size() == 96);  // 6 root channels + 30 joints × 3
    const Transform& root = take.at(frame, 0, count);
    for (int axis = 0; axis < 3; ++axis) {
      CHECK(root.translation[axis] ==
            doctest::Approx(line[static_cast<size_t>(axis)]).epsilon(1e-5));
    }
    const Quat expected = zyx_degrees(line[3], line[4], line[5]);
    CHECK(std::abs(root.rotation.dot(expected)) > 1.0f - 1e-5f);
  }
  float worst = 0.0f;
  for (int f = 0; f < take.frame_count; ++f) {
    for (int j = 1; j < count; ++j) {
      const Vec3 offset = scene.joints[static_cast<size_t>(j)].rest_local.translation;
      worst = std::max(worst, (take.at(f, j, count).translation - offset).norm());
    }
  }
  CHECK(worst < 1e-5f);
}

void check_bvh(const std::string& relative, int frames, double duration) {
  const fs::path file = data_file(relative);
  const SourceScene scene = load_ok(file);
  CHECK(scene.format == SourceFormat::kBvh);
  CHECK(scene.declared_metres_per_unit == 0.0);
  CHECK(scene.joints.size() == 38);  // 31 joints + 7 End Sites
  CHECK(scene.joints[0].name == "Hips");
  int end_sites = 0;
  for (const auto& joint : scene.joints) end_sites += joint.name.rfind("EndSite_", 0) == 0 ? 1 : 0;
  CHECK(end_sites == 7);
  check_takes(scene, {{"Motion", frames, 120.0, duration}});
  CHECK(scene.takes[0].frame_rate == 120.0);  // 1 / .0083333 = 120.0005, snapped
  check_bvh_motion(scene, file);
}

TEST_SUITE("source_scene") {
  TEST_CASE("BVH CMU 01_01 forward jumps: 2752 frames at 120 fps, 22.925 s") {
    check_bvh("mocap/cmu_01_01_forward_jumps.bvh", 2752, 22.925);
  }

  TEST_CASE("BVH CMU run excerpt: 75 frames, 0.617 s") {
    check_bvh("mocap/cmu_run_excerpt_75f.bvh", 75, 74.0 / 120.0);
  }

  TEST_CASE("BVH CMU 131_01 (3ds Max names, mixed rotation orders): 994 frames, 8.275 s") {
    check_bvh("mocap/cmu_131_01_start_walk_stop_3dsmax.bvh", 994, 8.275);
  }

  TEST_CASE("BVH CMU 131_03: 1102 frames, 9.175 s") {
    check_bvh("mocap/cmu_131_03_start_hop_stop_3dsmax.bvh", 1102, 9.175);
  }

  TEST_CASE("BVH resampled at 30 fps picks every 4th frame of 120") {
    const fs::path file = data_file("mocap/cmu_run_excerpt_75f.bvh");
    SourceLoadOptions options;
    options.resample_rate = 30.0;
    const SourceScene scene = load_ok(file, options);
    const SourceTake& take = scene.takes.at(0);
    CHECK(take.frame_rate == 30.0);
    CHECK(take.frame_count == 20);  // 74 / 120 s × 30 = 18.5 intervals, rounded to 19
    const int count = static_cast<int>(scene.joints.size());
    for (const int frame : {1, 10, 18}) {
      const std::vector<double> line = bvh_motion_line(file, 4 * frame);
      CHECK(take.at(frame, 0, count).translation.x() == doctest::Approx(line[0]).epsilon(1e-5));
    }
  }

  // --- FBX (ProAnimationBank through ozz-animation) --------------------------------------------

  /// 54 animated joints + 13 Biped nubs; "Bip01 Footsteps", cameras, targets and Sky01 dropped.
  void check_pab_skeleton(const SourceScene& scene) {
    CHECK(scene.format == SourceFormat::kFbx);
    CHECK(scene.declared_metres_per_unit == doctest::Approx(0.01));
    CHECK(scene.joints.size() == 67);
    CHECK(scene.joints[0].name == "Hips");
    int nubs = 0;
    for (const auto& joint : scene.joints) nubs += joint.name.find("Nub") != std::string::npos;
    CHECK(nubs == 13);
    for (const char* name : {"Pelvis", "Spine3", "Lefthand", "RightHand", "RightHandPinky3",
                             "LeftHandRingPinky3", "LeftFootThumb1", "Bip01HeadNub"}) {
      CHECK_MESSAGE(joint_index(scene, name) >= 0, name);
    }
    // Every take starts standing or stepping: head nub 1.6-1.9 m up, a toe on the ground.
    for (size_t t = 0; t < scene.takes.size(); ++t) {
      INFO("take ", scene.takes[t].name);
      const std::vector<Transform> pose = world_pose(scene, static_cast<int>(t), 0);
      const auto height = [&](const char* name) {
        return pose[static_cast<size_t>(joint_index(scene, name))].translation.y();
      };
      CHECK(height("Bip01HeadNub") > 160.0f);
      CHECK(height("Bip01HeadNub") < 190.0f);
      const float toe = std::min(height("Bip01LToe0Nub"), height("Bip01RToe0Nub"));
      CHECK(toe > -2.0f);
      CHECK(toe < 5.0f);
    }
  }

  TEST_CASE("FBX PAB crossarms idle: 259 samples at 30 fps span 8.6 s") {
    const SourceScene scene = load_ok(data_file("mocap/pab_idle_crossarms.fbx"));
    check_pab_skeleton(scene);
    check_takes(scene, {{"crossarms", 259, 30.0, 8.6}});
    // Hips' $AssimpFbx$ Translation / PreRotation / Rotation helpers are folded into it.
    const Vec3 hips = scene.joints[0].rest_local.translation;
    CHECK((hips - Vec3(0.0f, 103.8843f, -6.0f)).norm() < 1e-3f);
    const SourceTake& take = scene.takes[0];
    const int count = static_cast<int>(scene.joints.size());
    // Frame 0 of the channel equals the folded helper chain: the chain is not applied twice.
    CHECK((take.at(0, 0, count).translation - scene.joints[0].rest_local.translation).norm() <
          1e-3f);
    CHECK(std::abs(take.at(0, 0, count).rotation.dot(scene.joints[0].rest_local.rotation)) >
          1.0f - 1e-5f);
    // Hips has keys on every second frame only; frame 1 is interpolated halfway.
    const Vec3 midpoint = (take.at(0, 0, count).translation + take.at(2, 0, count).translation) / 2;
    CHECK((take.at(1, 0, count).translation - midpoint).norm() < 1e-3f);
    // Standing idle: the hips stay at 103-104 units.
    for (int f = 0; f < take.frame_count; f += 10) {
      CHECK(take.at(f, 0, count).translation.y() > 102.0f);
      CHECK(take.at(f, 0, count).translation.y() < 105.0f);
    }
  }

  TEST_CASE("FBX PAB fidget: take 'crackhead', 101 samples, 3.333 s") {
    const SourceScene scene = load_ok(data_file("mocap/pab_idle_fidget.fbx"));
    check_pab_skeleton(scene);
    check_takes(scene, {{"crackhead", 101, 30.0, 100.0 / 30.0}});
  }

  TEST_CASE("FBX PAB locomotions: jog 0.8 s, run 0.667 s, walk 1.333 s") {
    const SourceScene scene = load_ok(data_file("mocap/pab_locomotions_walk_jog_run.fbx"));
    check_pab_skeleton(scene);
    check_takes(
        scene,
        {{"jog", 25, 30.0, 0.8}, {"run", 21, 30.0, 20.0 / 30.0}, {"walk", 41, 30.0, 40.0 / 30.0}});
    // Each cycle moves forward along +z; walk animates the nubs with a constant mirror scale.
    const int count = static_cast<int>(scene.joints.size());
    for (const SourceTake& take : scene.takes) {
      INFO("take ", take.name);
      const float travel = take.at(take.frame_count - 1, 0, count).translation.z() -
                           take.at(0, 0, count).translation.z();
      CHECK(travel > 50.0f);
    }
  }

  // --- glTF ------------------------------------------------------------------------------------

  TEST_CASE("glTF CesiumMan: 19 joints, Z_UP and Armature baked, one 2.0 s take") {
    const SourceScene scene = load_ok(data_file("models/CesiumMan.glb"));
    CHECK(scene.format == SourceFormat::kGltf);
    CHECK(scene.declared_metres_per_unit == 1.0);
    CHECK(scene.joints.size() == 19);
    CHECK(scene.joints[0].name == "Skeleton_torso_joint_1");
    for (const char* dropped : {"Z_UP", "Armature", "Cesium_Man"}) {
      CHECK(joint_index(scene, dropped) < 0);
    }
    // Keys run from 41.667 ms to 2000 ms; the take starts at 0 (the first key holds until then).
    check_takes(scene, {{"", 61, 30.0, 2.0}});
    // Baking the Z-up ancestors makes +Y up: pelvis at 0.68 m, neck above it, feet near 0.
    const std::vector<Transform> rest = world_pose(scene, -1, 0);
    CHECK(rest[0].translation.y() == doctest::Approx(0.679).epsilon(1e-2));
    CHECK(rest[static_cast<size_t>(joint_index(scene, "Skeleton_neck_joint_2"))].translation.y() >
          1.1f);
    CHECK(std::abs(rest[static_cast<size_t>(joint_index(scene, "leg_joint_L_5"))].translation.y()) <
          0.05f);
  }

  TEST_CASE("CesiumMan.skeleton.txt is CesiumMan.glb's rest skeleton as the importer reads it") {
    // The C ABI's size tests read the model's skeleton from the text file (they run without the
    // tools); this keeps the file true to the model.
    const SourceScene scene = load_ok(data_file("models/CesiumMan.glb"));
    std::ifstream in(data_file("models/CesiumMan.skeleton.txt"));
    REQUIRE(in.good());
    std::string line;
    size_t j = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      REQUIRE(j < scene.joints.size());
      std::istringstream fields(line);
      std::string name;
      int parent = -2;
      float t[3], q[4];
      fields >> name >> parent >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3];
      REQUIRE_FALSE(fields.fail());
      const flinch::tools::SourceJoint& joint = scene.joints[j];
      CHECK(name == joint.name);
      CHECK(parent == joint.parent);
      CHECK((Vec3(t[0], t[1], t[2]) - joint.rest_local.translation).norm() < 1e-6f);
      const Quat r(q[3], q[0], q[1], q[2]);
      CHECK(std::abs(r.dot(joint.rest_local.rotation)) > 1.0f - 1e-6f);
      ++j;
    }
    CHECK(j == scene.joints.size());
  }

  TEST_CASE("glTF RobotExpressive: 43 skin joints + 15 ends, 100x armature scale baked") {
    const SourceScene scene = load_ok(data_file("models/RobotExpressive.glb"));
    CHECK(scene.joints.size() == 58);
    CHECK(scene.joints[0].name == "Bone");
    int ends = 0;
    for (const auto& joint : scene.joints)
      ends += joint.name.size() > 4 && joint.name.ends_with("_end");
    CHECK(ends == 15);
    // Mesh nodes, including those named like a joint ("Torso", "Head"), are not joints.
    for (const char* mesh : {"Arm.L", "Arm.R", "Leg.L", "Hand.R", "RobotArmature", "RootNode"}) {
      CHECK(joint_index(scene, mesh) < 0);
    }
    // Durations at 30 fps round to the nearest frame (the clips are 24 fps).
    check_takes(scene, {{"Dance", 101, 30.0, 3.3333},
                        {"Death", 30, 30.0, 0.9667},
                        {"Idle", 101, 30.0, 3.3333},
                        {"Jump", 22, 30.0, 0.7},
                        {"No", 51, 30.0, 1.6667},
                        {"Punch", 26, 30.0, 0.8333},
                        {"Running", 30, 30.0, 0.9667},
                        {"Sitting", 13, 30.0, 0.4},
                        {"Standing", 13, 30.0, 0.4},
                        {"ThumbsUp", 49, 30.0, 1.6},
                        {"Walking", 30, 30.0, 0.9667},
                        {"WalkJump", 26, 30.0, 0.8333},
                        {"Wave", 56, 30.0, 1.8333},
                        {"Yes", 51, 30.0, 1.6667}});
    const double file_durations[] = {3.3333, 0.9583, 3.3333, 0.7083, 1.6667, 0.8333, 0.9583,
                                     0.4167, 0.4167, 1.5833, 0.9583, 0.8333, 1.8333, 1.6667};
    for (size_t i = 0; i < scene.takes.size(); ++i) {
      CHECK(std::abs(scene.takes[i].duration() - file_durations[i]) <= 0.5 / 30.0 + 1e-3);
    }
    // The 100x scale of RobotArmature is in the translations: the head is about 3 m up, the
    // feet on the ground, and +Y is up.
    const std::vector<Transform> rest = world_pose(scene, -1, 0);
    const float head = rest[static_cast<size_t>(joint_index(scene, "Head"))].translation.y();
    CHECK(head == doctest::Approx(2.97).epsilon(1e-2));
    CHECK(std::abs(rest[static_cast<size_t>(joint_index(scene, "Foot.L"))].translation.y()) < 0.1f);
  }

  // --- COLLADA (no .dae in tests/data: small documents are written here) -----------------------

  /// Row-major 4×4 matrices as COLLADA writes them.
  constexpr std::string_view kIdentity = "1 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1";

  std::string translation(double x, double y, double z) {
    std::ostringstream out;
    out << "1 0 0 " << x << "  0 1 0 " << y << "  0 0 1 " << z << "  0 0 0 1";
    return out.str();
  }

  std::string node(std::string_view id, const std::string& matrix, const std::string& children) {
    return "<node id=\"" + std::string(id) + "\" name=\"" + std::string(id) +
           "\" type=\"NODE\"><matrix sid=\"matrix\">" + matrix + "</matrix>\n" + children +
           "</node>\n";
  }

  /// One LINEAR matrix animation of `target` with keys at 0, 0.5 and 1 s.
  std::string animation(std::string_view target, const std::array<std::string, 3>& keys) {
    const std::string out_keys = keys[0] + "\n" + keys[1] + "\n" + keys[2];
    return R"(<library_animations><animation id="take">
<source id="t_in"><float_array id="t_in_a" count="3">0 0.5 1</float_array>
<technique_common><accessor source="#t_in_a" count="3" stride="1">
<param name="TIME" type="float"/></accessor></technique_common></source>
<source id="t_out"><float_array id="t_out_a" count="48">)" +
           out_keys + R"(</float_array>
<technique_common><accessor source="#t_out_a" count="3" stride="16">
<param name="TRANSFORM" type="float4x4"/></accessor></technique_common></source>
<source id="t_interp"><Name_array id="t_interp_a" count="3">LINEAR LINEAR LINEAR</Name_array>
<technique_common><accessor source="#t_interp_a" count="3" stride="1">
<param name="INTERPOLATION" type="name"/></accessor></technique_common></source>
<sampler id="t_samp"><input semantic="INPUT" source="#t_in"/>
<input semantic="OUTPUT" source="#t_out"/><input semantic="INTERPOLATION" source="#t_interp"/>
</sampler><channel source="#t_samp" target=")" +
           std::string(target) + R"(/matrix"/></animation></library_animations>
)";
  }

  /// A document in centimetres: `skeleton` under an "Armature" node next to a "Camera01" node.
  std::string collada(std::string_view up_axis, const std::string& animations,
                      const std::string& skeleton) {
    return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit name="centimeter" meter="0.01"/><up_axis>)" +
           std::string(up_axis) + "</up_axis></asset>\n" + animations +
           R"(<library_visual_scenes><visual_scene id="Scene" name="Scene">
)" + node("Armature", std::string(kIdentity), skeleton) +
           node("Camera01", std::string(kIdentity), "") +
           R"(</visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#Scene"/></scene></COLLADA>
)";
  }

  /// pelvis at 90 cm with a spine 20 cm further along its +Z, pelvis sliding 20 cm along x.
  std::string z_up_document() {
    return collada("Z_UP",
                   animation("pelvis", {translation(0, 0, 90), translation(10, 0, 90),
                                        translation(20, 0, 90)}),
                   node("pelvis", translation(0, 0, 90), node("spine", translation(0, 0, 20), "")));
  }

  TEST_CASE("COLLADA: Assimp's unit (cm) and Z_UP root is baked, so joints are in metres, Y up") {
    const TempFile dae(".dae", z_up_document());
    const SourceScene scene = load_ok(dae.path());
    CHECK(scene.format == SourceFormat::kCollada);
    CHECK(scene.declared_metres_per_unit == 1.0);
    REQUIRE(scene.joints.size() == 2);  // Armature and Camera01 are not joints
    CHECK(scene.joints[0].name == "pelvis");
    CHECK(scene.joints[1].name == "spine");
    // pelvis at z = 90 cm in a Z-up file: 0.9 m up in Y.
    CHECK((scene.joints[0].rest_local.translation - Vec3(0.0f, 0.9f, 0.0f)).norm() < 1e-5f);
    CHECK((scene.joints[1].rest_local.translation - Vec3(0.0f, 0.0f, 0.2f)).norm() < 1e-5f);
    REQUIRE(scene.takes.size() == 1);
    const SourceTake& take = scene.takes[0];
    CHECK(take.frame_count == 31);
    CHECK(take.frame_rate == 30.0);
    CHECK(take.duration() == doctest::Approx(1.0));
    // Halfway the pelvis has moved 10 cm along x; the spine holds its rest.
    CHECK((take.at(15, 0, 2).translation - Vec3(0.1f, 0.9f, 0.0f)).norm() < 1e-5f);
    CHECK((take.at(15, 1, 2).translation - Vec3(0.0f, 0.0f, 0.2f)).norm() < 1e-5f);
    const std::vector<Transform> mid = world_pose(scene, 0, 15);
    CHECK((mid[1].translation - Vec3(0.1f, 1.1f, 0.0f)).norm() < 1e-5f);
  }

  /// Y-up: pelvis_$AssimpFbx$_Translation (90 cm up) → _PreRotation (+90° about z) → pelvis →
  /// spine (20 cm along the pelvis' +Y, which the pre-rotation turns to world -X).
  std::string helper_chain_document(std::string_view animated) {
    const std::string rz90 = "0 -1 0 0  1 0 0 0  0 0 1 0  0 0 0 1";
    const std::string spine = node("spine", translation(0, 20, 0), "");
    const std::string pelvis = node("pelvis", std::string(kIdentity), spine);
    const std::string chain = node("pelvis_$AssimpFbx$_Translation", translation(0, 90, 0),
                                   node("pelvis_$AssimpFbx$_PreRotation", rz90, pelvis));
    return collada("Y_UP",
                   animation(animated, {translation(0, 90, 0), translation(10, 90, 0),
                                        translation(20, 90, 0)}),
                   chain);
  }

  TEST_CASE("$AssimpFbx$ helpers fold into their joint; a channel on a helper is composed") {
    const TempFile dae(".dae", helper_chain_document("pelvis_$AssimpFbx$_Translation"));
    const SourceScene scene = load_ok(dae.path());
    REQUIRE(scene.joints.size() == 2);
    CHECK(scene.joints[0].name == "pelvis");
    const std::vector<Transform> rest = world_pose(scene, -1, 0);
    CHECK((rest[0].translation - Vec3(0.0f, 0.9f, 0.0f)).norm() < 1e-5f);
    CHECK((rest[1].translation - Vec3(-0.2f, 0.9f, 0.0f)).norm() < 1e-5f);
    // The animated helper moves the pelvis 10 cm; its static pre-rotation still applies.
    const std::vector<Transform> mid = world_pose(scene, 0, 15);
    CHECK((mid[0].translation - Vec3(0.1f, 0.9f, 0.0f)).norm() < 1e-5f);
    CHECK((mid[1].translation - Vec3(-0.1f, 0.9f, 0.0f)).norm() < 1e-5f);
  }

  TEST_CASE("a channel on the joint itself already holds its whole helper chain") {
    // What Assimp's FBX converter emits when only T/R/S are animated: the static helpers stay in
    // the graph, the joint's channel carries the full local transform (here: no pre-rotation).
    const TempFile dae(".dae", helper_chain_document("pelvis"));
    const SourceScene scene = load_ok(dae.path());
    REQUIRE(scene.joints.size() == 2);
    const std::vector<Transform> mid = world_pose(scene, 0, 15);
    CHECK((mid[0].translation - Vec3(0.1f, 0.9f, 0.0f)).norm() < 1e-5f);
    CHECK((mid[1].translation - Vec3(0.1f, 1.1f, 0.0f)).norm() < 1e-5f);
  }

  TEST_CASE("error: a non-uniform rest scale names the node") {
    const std::string squashed = "1 0 0 0  0 2 0 90  0 0 1 0  0 0 0 1";
    const TempFile dae(".dae", collada("Y_UP", animation("pelvis", {squashed, squashed, squashed}),
                                       node("pelvis", squashed, "")));
    auto result = load_source_scene(dae.path());
    REQUIRE_FALSE(result.ok());
    CHECK(result.error().code == ErrorCode::kUnsupported);
    CHECK(result.error().message.find("'pelvis'") != std::string::npos);
    CHECK(result.error().message.find("non-uniform") != std::string::npos);
  }

  TEST_CASE("error: an animated scale names the node") {
    const std::string grown = "2 0 0 0  0 2 0 90  0 0 2 0  0 0 0 1";
    const TempFile dae(
        ".dae",
        collada("Y_UP", animation("pelvis", {translation(0, 90, 0), grown, grown}),
                node("pelvis", translation(0, 90, 0), node("spine", translation(0, 20, 0), ""))));
    auto result = load_source_scene(dae.path());
    REQUIRE_FALSE(result.ok());
    CHECK(result.error().code == ErrorCode::kUnsupported);
    CHECK(result.error().message.find("'pelvis'") != std::string::npos);
    CHECK(result.error().message.find("animated scale") != std::string::npos);
  }

  // --- errors ----------------------------------------------------------------------------------

  /// Loads a file that must fail; the message must start with the path.
  flinch::Error load_error(const fs::path& file, const SourceLoadOptions& options = {}) {
    auto result = load_source_scene(file, options);
    REQUIRE_FALSE(result.ok());
    const flinch::Error& error = result.error();
    INFO(error.message);
    CHECK(error.message.rfind(file.string() + ": ", 0) == 0);
    return error;
  }

  std::string run_excerpt() { return read_bytes(data_file("mocap/cmu_run_excerpt_75f.bvh")); }

  /// The run excerpt with `from` replaced by `to` once.
  std::string edited_excerpt(std::string_view from, std::string_view to) {
    std::string text = run_excerpt();
    const size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    return text.replace(at, from.size(), to);
  }

  TEST_CASE("error: missing file") {
    const fs::path missing = fs::temp_directory_path() / "flinch_source_scene_does_not_exist.bvh";
    const flinch::Error error = load_error(missing);
    CHECK(error.code == ErrorCode::kNotFound);
    CHECK(error.message.find("file not found") != std::string::npos);
  }

  TEST_CASE("error: unsupported extension is named") {
    const TempFile file(".xyz", "not a scene\n");
    const flinch::Error error = load_error(file.path());
    CHECK(error.code == ErrorCode::kUnsupported);
    CHECK(error.message.find(".xyz") != std::string::npos);
  }

  TEST_CASE("error: a truncated BVH gives an error or a valid scene, never a crash") {
    const std::string text = run_excerpt();
    const TempFile file(".bvh", text.substr(0, text.size() / 2));
    auto result = load_source_scene(file.path());
    if (result) {
      check_invariants(*result);
    } else {
      CHECK(result.error().message.rfind(file.path().string() + ": ", 0) == 0);
    }
    const TempFile header_only(".bvh", text.substr(0, 2000));
    CHECK_FALSE(load_source_scene(header_only.path()).ok());
    const TempFile empty(".bvh", "");
    CHECK_FALSE(load_source_scene(empty.path()).ok());
  }

  TEST_CASE("error: BVH Frame Time 0 or negative is a zero frame rate") {
    for (const char* bad : {"Frame Time: 0\n", "Frame Time: -0.0083333\n"}) {
      const TempFile file(".bvh", edited_excerpt("Frame Time: .0083333\n", bad));
      const flinch::Error error = load_error(file.path());
      CHECK(error.message.find("frame rate") != std::string::npos);
    }
  }

  TEST_CASE("error: NaN in BVH motion data names the node and key") {
    const TempFile file(".bvh", flinch::testing::run_excerpt_with_nan(run_excerpt()));
    const flinch::Error error = load_error(file.path());
    CHECK(error.code == ErrorCode::kCorruptData);
    CHECK(error.message.find("NaN") != std::string::npos);
    CHECK(error.message.find("'Hips'") != std::string::npos);
    CHECK(error.message.find("rotation key 2") != std::string::npos);
  }

  TEST_CASE("error: content that is not what the extension says") {
    SUBCASE("text named .fbx: Assimp's message") {
      const TempFile file(".fbx", "hello, I am not an FBX file\n");
      CHECK(load_error(file.path()).message.find("Assimp") != std::string::npos);
    }
    SUBCASE("a BVH named .glb: Assimp reads it by content, the loader refuses") {
      const TempFile file(".glb", run_excerpt());
      const flinch::Error error = load_error(file.path());
      CHECK(error.message.find("BVH") != std::string::npos);
    }
    SUBCASE("a glTF binary named .bvh") {
      const TempFile file(".bvh", read_bytes(data_file("models/CesiumMan.glb")));
      load_error(file.path());
    }
    SUBCASE("half a glb") {
      const std::string glb = read_bytes(data_file("models/CesiumMan.glb"));
      const TempFile file(".glb", glb.substr(0, glb.size() / 2));
      load_error(file.path());
    }
  }

  TEST_CASE("error: a file without animation") {
    const TempFile dae(".dae", collada("Y_UP", "", node("pelvis", std::string(kIdentity), "")));
    const flinch::Error error = load_error(dae.path());
    CHECK(error.code == ErrorCode::kNotFound);
    CHECK(error.message.find("no animation") != std::string::npos);
  }

  TEST_CASE("error: negative resample rate") {
    SourceLoadOptions options;
    options.resample_rate = -30.0;
    const flinch::Error error = load_error(data_file("mocap/cmu_run_excerpt_75f.bvh"), options);
    CHECK(error.code == ErrorCode::kInvalidArgument);
    CHECK(error.message.find("frame rate") != std::string::npos);
  }
}

}  // namespace

#endif  // FLINCH_HAVE_TOOLS
