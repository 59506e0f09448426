// SPDX-License-Identifier: MIT
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "editor_tools/lib/export/motion_export.h"
#include "editor_tools/lib/import/source_scene.h"
#include "runtime/anim/humanoid.h"
#include "support/default_library.h"
#include "tests/support/require_ok.h"
#include "tests/support/temp_dir.h"

namespace flinch::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr float kRate = 60.0f;
constexpr int kFrames = 181;                                   // 3 s at 60 frames/s
constexpr std::array<int, 4> kLockFrames = {90, 91, 92, 120};  // forearm_l at x = ±90°
constexpr double kDeg = std::numbers::pi / 180.0;

// Every test folder is named after this suite.
struct TempDir : flinch::testing::TempDir {
  TempDir() : flinch::testing::TempDir("flinch_export") {}
};

Skeleton canonical() { return make_canonical_skeleton(default_canonical_offsets()).value(); }

Quat about(const Vec3& axis, double degrees) {
  return Quat(Eigen::AngleAxisf(static_cast<float>(degrees * kDeg), axis.normalized()));
}

Quat zxy(double z, double x, double y) {
  return about(Vec3::UnitZ(), z) * about(Vec3::UnitX(), x) * about(Vec3::UnitY(), y);
}

/// A default-library clip stretched over 3 s, with a wobble added to every joint (so no joint
/// keeps its rest rotation), a drifting root, and forearm_l through gimbal lock (x = ±90°).
std::vector<Pose> test_motion(const Skeleton& skeleton) {
  const Library library = testing::load_default_library();
  const int clip_index = library.idle_index() == 0 ? 1 : 0;
  const Clip& clip = library.clip(clip_index);
  std::vector<Pose> poses;
  for (int f = 0; f < kFrames; ++f) {
    const float t = static_cast<float>(f) / kRate;
    Pose pose(skeleton.joint_count());
    clip.sample(clip.duration() * static_cast<float>(f) / (kFrames - 1), pose);
    for (int j = 0; j < skeleton.joint_count(); ++j) {
      const float phase = static_cast<float>(j);
      const Vec3 axis(std::sin(phase), std::cos(2.0f * phase), 0.5f);
      const double wobble = 25.0 * std::sin(2.0 * std::numbers::pi * 0.7 * t + phase);
      Quat& q = pose.rotations[static_cast<size_t>(j)];
      q = (q * about(axis, wobble)).normalized();
    }
    pose.root_translation += Vec3(0.2f * std::sin(t), 0.05f * std::sin(2.0f * t), 0.3f * t);
    poses.push_back(std::move(pose));
  }
  const auto forearm = static_cast<size_t>(index_of(Role::kForearmL));
  poses[90].rotations[forearm] = zxy(30, 90, 20);
  poses[91].rotations[forearm] = zxy(-50, 90, 0);
  poses[92].rotations[forearm] = zxy(0, -90, 45);
  poses[120].rotations[forearm] = zxy(170, 90, -170);
  return poses;
}

ExportedMotion motion_of(const Skeleton& skeleton, const std::vector<Pose>& poses) {
  ExportedMotion motion;
  motion.skeleton = &skeleton;
  motion.poses = poses;
  motion.frame_rate = kRate;
  motion.name = "export test";
  return motion;
}

std::vector<Vec3> original_positions(const Skeleton& skeleton, const Pose& pose) {
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  local_to_model(skeleton, pose, model);
  std::vector<Vec3> out;
  for (const Transform& t : model) out.push_back(t.translation);
  return out;
}

/// Forward kinematics of an imported take, by name.
std::map<std::string, Vec3> imported_positions(const SourceScene& scene, int frame) {
  const int n = static_cast<int>(scene.joints.size());
  std::vector<Transform> model(scene.joints.size());
  std::map<std::string, Vec3> out;
  for (int j = 0; j < n; ++j) {
    const Transform& local = scene.takes[0].at(frame, j, n);
    const int parent = scene.joints[static_cast<size_t>(j)].parent;
    model[static_cast<size_t>(j)] = parent < 0 ? local : model[static_cast<size_t>(parent)] * local;
    out[scene.joints[static_cast<size_t>(j)].name] = model[static_cast<size_t>(j)].translation;
  }
  return out;
}

int joint_named(const SourceScene& scene, std::string_view name) {
  for (size_t j = 0; j < scene.joints.size(); ++j) {
    if (scene.joints[j].name == name) return static_cast<int>(j);
  }
  return -1;
}

/// Names, hierarchy, frame count, and every joint within 1 mm of the original on several
/// frames, among them the gimbal-lock ones.
void check_round_trip(const Skeleton& skeleton, const std::vector<Pose>& poses,
                      const SourceScene& scene) {
  REQUIRE(scene.takes.size() == 1);
  CHECK(scene.takes[0].frame_count == static_cast<int>(poses.size()));
  CHECK(scene.takes[0].frame_rate == doctest::Approx(kRate));
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const int k = joint_named(scene, skeleton.name(j));
    REQUIRE_MESSAGE(k >= 0, std::string(skeleton.name(j)));
    const int parent = scene.joints[static_cast<size_t>(k)].parent;
    if (j == 0) {
      CHECK(parent == -1);
    } else {
      REQUIRE(parent >= 0);
      CHECK(scene.joints[static_cast<size_t>(parent)].name == skeleton.name(skeleton.parent(j)));
    }
  }
  const int last = static_cast<int>(poses.size()) - 1;
  std::vector<int> frames = {0, 1, 37, 64, 133, last};
  frames.insert(frames.end(), kLockFrames.begin(), kLockFrames.end());
  double worst = 0.0;
  for (int f : frames) {
    const std::vector<Vec3> want = original_positions(skeleton, poses[static_cast<size_t>(f)]);
    const std::map<std::string, Vec3> got = imported_positions(scene, f);
    for (int j = 0; j < skeleton.joint_count(); ++j) {
      const double error = (got.at(std::string(skeleton.name(j))) - want[j]).norm();
      worst = std::max(worst, error);
      CHECK_MESSAGE(error < 1e-3, "frame ", f, " joint ", skeleton.name(j), ": ", error, " m");
    }
  }
  MESSAGE("worst joint position error: ", worst * 1e3, " mm");
}

// --- glTF reading -----------------------------------------------------------------------------

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<unsigned char> base64_decode(const std::string& text) {
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> out;
  uint32_t bits = 0;
  int count = 0;
  bool valid = true;
  for (char c : text) {
    if (c == '=') break;
    const size_t v = digits.find(c);
    valid = valid && v != std::string::npos;
    bits = (bits << 6) | static_cast<uint32_t>(v);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<unsigned char>((bits >> count) & 0xFFu));
    }
  }
  CHECK(valid);
  return out;
}

struct Gltf {
  json doc;
  std::vector<unsigned char> bin;
};

Gltf read_gltf(const fs::path& file) {
  Gltf g;
  g.doc = json::parse(read_text(file));
  const std::string uri = g.doc.at("buffers").at(0).at("uri");
  const std::string prefix = "data:application/octet-stream;base64,";
  REQUIRE(uri.rfind(prefix, 0) == 0);
  g.bin = base64_decode(uri.substr(prefix.size()));
  return g;
}

size_t components_of(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  FAIL("unexpected accessor type ", type);
  return 0;
}

/// An accessor's values as doubles, after checking that its bytes lie where they should.
std::vector<double> accessor_values(const Gltf& g, int index) {
  const json& a = g.doc.at("accessors").at(index);
  const json& view = g.doc.at("bufferViews").at(a.at("bufferView").get<int>());
  const int type = a.at("componentType");
  REQUIRE((type == 5126 || type == 5123));
  const size_t size = type == 5126 ? 4 : 2;
  const size_t n = a.at("count").get<size_t>() * components_of(a.at("type"));
  const size_t offset = a.value("byteOffset", size_t{0});
  CHECK(offset % size == 0);
  CHECK(!view.contains("byteStride"));
  CHECK(offset + n * size <= view.at("byteLength").get<size_t>());
  const size_t start = view.value("byteOffset", size_t{0}) + offset;
  REQUIRE(start + n * size <= g.bin.size());
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    if (type == 5126) {
      float v = 0.0f;
      std::memcpy(&v, g.bin.data() + start + i * 4, 4);
      out[i] = v;
    } else {
      uint16_t v = 0;
      std::memcpy(&v, g.bin.data() + start + i * 2, 2);
      out[i] = v;
    }
  }
  return out;
}

void check_bounds(const Gltf& g, int index, bool required) {
  const json& a = g.doc.at("accessors").at(index);
  if (!a.contains("min") && !required) return;
  REQUIRE(a.contains("min"));
  REQUIRE(a.contains("max"));
  const size_t c = components_of(a.at("type"));
  REQUIRE(a.at("min").size() == c);
  REQUIRE(a.at("max").size() == c);
  const std::vector<double> v = accessor_values(g, index);
  for (size_t k = 0; k < c; ++k) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (size_t i = k; i < v.size(); i += c) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
    CHECK(a.at("min")[k].get<double>() == lo);
    CHECK(a.at("max")[k].get<double>() == hi);
  }
}

Vec3 vertex(const std::vector<double>& v, size_t i) {
  return {static_cast<float>(v[3 * i]), static_cast<float>(v[3 * i + 1]),
          static_cast<float>(v[3 * i + 2])};
}

/// Triangles wound counter-clockwise seen from outside (their normal agrees with the vertex
/// normals), indices in range, POSITION bounded, normals unit length.
void check_mesh(const Gltf& g, const json& primitive) {
  const int position = primitive.at("attributes").at("POSITION");
  const int normal = primitive.at("attributes").at("NORMAL");
  check_bounds(g, position, true);
  const std::vector<double> p = accessor_values(g, position);
  const std::vector<double> n = accessor_values(g, normal);
  const std::vector<double> idx = accessor_values(g, primitive.at("indices"));
  REQUIRE(p.size() == n.size());
  REQUIRE(idx.size() % 3 == 0);
  for (size_t i = 0; i < n.size() / 3; ++i) CHECK(vertex(n, i).norm() == doctest::Approx(1.0));
  for (size_t t = 0; t < idx.size(); t += 3) {
    const size_t a = static_cast<size_t>(idx[t]), b = static_cast<size_t>(idx[t + 1]),
                 c = static_cast<size_t>(idx[t + 2]);
    REQUIRE(std::max({a, b, c}) < p.size() / 3);
    const Vec3 face = (vertex(p, b) - vertex(p, a)).cross(vertex(p, c) - vertex(p, a));
    CHECK(face.norm() > 1e-6f);
    CHECK(face.dot(vertex(n, a) + vertex(n, b) + vertex(n, c)) > 0.0f);
  }
}

/// Every node reached from the scene's roots exactly once, through valid children.
void check_node_tree(const json& doc) {
  const size_t n = doc.at("nodes").size();
  std::vector<int> parents(n, 0);
  for (const json& node : doc.at("nodes")) {
    if (!node.contains("children")) continue;
    CHECK(!node.at("children").empty());
    for (const json& c : node.at("children")) {
      REQUIRE(c.get<size_t>() < n);
      ++parents[c.get<size_t>()];
    }
  }
  std::vector<int> reached(n, 0);
  std::vector<size_t> stack;
  for (const json& r : doc.at("scenes").at(doc.at("scene").get<int>()).at("nodes")) {
    CHECK(parents[r.get<size_t>()] == 0);
    stack.push_back(r.get<size_t>());
  }
  while (!stack.empty()) {
    const size_t i = stack.back();
    stack.pop_back();
    REQUIRE(++reached[i] == 1);
    for (const json& c : doc.at("nodes")[i].value("children", json::array())) {
      stack.push_back(c.get<size_t>());
    }
  }
  for (size_t i = 0; i < n; ++i) CHECK_MESSAGE(reached[i] == 1, "node ", i);
}

void check_animation(const Gltf& g, size_t frames) {
  const json& animation = g.doc.at("animations").at(0);
  std::set<std::pair<int, std::string>> targets;
  for (const json& channel : animation.at("channels")) {
    const json& sampler = animation.at("samplers").at(channel.at("sampler").get<int>());
    const int input = sampler.at("input");
    const int output = sampler.at("output");
    const std::string path = channel.at("target").at("path");
    const int node = channel.at("target").at("node");
    CHECK(node < static_cast<int>(g.doc.at("nodes").size()));
    CHECK(targets.emplace(node, path).second);
    check_bounds(g, input, true);
    const std::vector<double> times = accessor_values(g, input);
    CHECK(times.size() == frames);
    for (size_t i = 1; i < times.size(); ++i) CHECK(times[i] > times[i - 1]);
    const json& out = g.doc.at("accessors").at(output);
    CHECK(out.at("count").get<size_t>() == frames);
    CHECK(out.at("type") == (path == "rotation" ? "VEC4" : "VEC3"));
    if (path != "rotation") continue;
    const std::vector<double> q = accessor_values(g, output);
    for (size_t i = 0; i < q.size(); i += 4) {
      const double norm =
          std::sqrt(q[i] * q[i] + q[i + 1] * q[i + 1] + q[i + 2] * q[i + 2] + q[i + 3] * q[i + 3]);
      CHECK(norm == doctest::Approx(1.0).epsilon(1e-5));
    }
  }
}

void check_gltf_structure(const Gltf& g, const Skeleton& skeleton, size_t frames) {
  const json& doc = g.doc;
  CHECK(doc.at("asset").at("version") == "2.0");
  REQUIRE(doc.at("buffers").size() == 1);
  const size_t buffer_length = doc.at("buffers")[0].at("byteLength");
  CHECK(buffer_length == g.bin.size());
  for (const json& view : doc.at("bufferViews")) {
    CHECK(view.at("buffer") == 0);
    CHECK(view.at("byteOffset").get<size_t>() % 4 == 0);
    CHECK(view.at("byteOffset").get<size_t>() + view.at("byteLength").get<size_t>() <=
          buffer_length);
  }
  for (size_t a = 0; a < doc.at("accessors").size(); ++a) {
    (void)accessor_values(g, static_cast<int>(a));
    check_bounds(g, static_cast<int>(a), false);
  }
  for (const json& mesh : doc.at("meshes")) {
    for (const json& primitive : mesh.at("primitives")) check_mesh(g, primitive);
  }
  check_node_tree(doc);
  check_animation(g, frames);
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const json& node = doc.at("nodes")[static_cast<size_t>(j)];
    CHECK(node.at("name") == std::string(skeleton.name(j)));
    const Vec3 t = skeleton.bind_local(j).translation;
    CHECK(node.at("translation")[1].get<double>() == doctest::Approx(t.y()));
    if (j > 0) {
      const auto& siblings =
          doc.at("nodes")[static_cast<size_t>(skeleton.parent(j))].at("children");
      CHECK(std::find(siblings.begin(), siblings.end(), j) != siblings.end());
    }
  }
}

/// Channel output of `path` on the node called `name`.
std::vector<double> channel_output(const Gltf& g, const std::string& name, const std::string& path,
                                   std::string* interpolation = nullptr) {
  const json& nodes = g.doc.at("nodes");
  int node = -1;
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].value("name", "") == name) node = static_cast<int>(i);
  }
  REQUIRE_MESSAGE(node >= 0, name);
  const json& animation = g.doc.at("animations").at(0);
  for (const json& channel : animation.at("channels")) {
    if (channel.at("target").at("node") != node || channel.at("target").at("path") != path) {
      continue;
    }
    const json& sampler = animation.at("samplers").at(channel.at("sampler").get<int>());
    if (interpolation) *interpolation = sampler.value("interpolation", "LINEAR");
    return accessor_values(g, sampler.at("output"));
  }
  FAIL("no ", path, " channel on ", name);
  return {};
}

/// A throw from 5 m in front, in flight on frames [30, 120), hidden before and after.
std::vector<PoseMarker> ball_flight() {
  std::vector<PoseMarker> ball(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    const float t = static_cast<float>(f) / kRate;
    ball[static_cast<size_t>(f)].position =
        Vec3(0.1f, 1.2f + 2.0f * t - 4.9f * t * t, 5.0f - 3.0f * t);
    ball[static_cast<size_t>(f)].radius_m =
        f >= 30 && f < 120 ? 0.11f : (f % 2 == 0 ? 0.0f : -1.0f);
  }
  return ball;
}

TEST_SUITE("export") {
  TEST_CASE("export: BVH round-trips through Assimp to the original joint positions") {
    const Skeleton skeleton = canonical();
    const std::vector<Pose> poses = test_motion(skeleton);
    const TempDir dir;
    const fs::path file = dir / "motion.bvh";
    REQUIRE(write_bvh(motion_of(skeleton, poses), file));
    const std::string text = read_text(file);
    CHECK(text.find("ROOT pelvis\n{\n\tOFFSET 0.000000 0.000000 0.000000\n\tCHANNELS 6 Xposition "
                    "Yposition Zposition Zrotation Xrotation Yrotation\n") != std::string::npos);
    CHECK(text.find("Frames: 181\nFrame Time: 0.016666667\n") != std::string::npos);
    Result<SourceScene> scene = load_source_scene(file);
    REQUIRE_OK(scene);
    // The 21 joints plus an End Site on each of the 5 leaves (head, hands, toes).
    CHECK(scene->joints.size() == 26);
    for (const char* leaf : {"head", "hand_l", "hand_r", "toe_l", "toe_r"}) {
      CHECK(joint_named(*scene, std::string("EndSite_") + leaf) >= 0);
    }
    check_round_trip(skeleton, poses, *scene);
  }

  TEST_CASE("export: glTF round-trips through Assimp to the original joint positions") {
    const Skeleton skeleton = canonical();
    const std::vector<Pose> poses = test_motion(skeleton);
    const std::vector<PoseMarker> flight = ball_flight();
    const std::vector<BallTrack> balls = {{"", flight}};
    ExportedMotion motion = motion_of(skeleton, poses);
    motion.balls = balls;
    const TempDir dir;
    const fs::path file = dir / "motion.gltf";
    REQUIRE(write_gltf(motion, file));
    SourceLoadOptions options;
    options.resample_rate = kRate;
    Result<SourceScene> scene = load_source_scene(file, options);
    REQUIRE_OK(scene);
    // Exactly the joints: the bone meshes and the ball are not part of the skeleton.
    CHECK(scene->joints.size() == static_cast<size_t>(skeleton.joint_count()));
    check_round_trip(skeleton, poses, *scene);
  }

  TEST_CASE("export: bind rotations that are not identity survive both formats") {
    RawSkeleton raw;
    raw.names = {"root", "upper", "lower", "tip"};
    raw.parents = {-1, 0, 1, 2};
    raw.bind_local = {{zxy(10, 0, 0), Vec3(0.0f, 1.0f, 0.0f)},
                      {zxy(0, 40, 0), Vec3(0.0f, 0.3f, 0.1f)},
                      {zxy(0, 0, -70), Vec3(0.2f, 0.4f, 0.0f)},
                      {zxy(25, 15, 5), Vec3(0.0f, 0.25f, -0.1f)}};
    const Skeleton skeleton = Skeleton::build(raw).value();
    std::vector<Pose> poses;
    for (int f = 0; f < kFrames; ++f) {
      Pose pose = bind_pose(skeleton);
      for (size_t j = 0; j < 4; ++j) {
        pose.rotations[j] =
            pose.rotations[j] *
            zxy(f * 0.7, 30 * std::sin(f * 0.05 + static_cast<double>(j)), f * -0.3);
      }
      pose.root_translation += Vec3(0.01f * static_cast<float>(f), 0.0f, 0.0f);
      poses.push_back(std::move(pose));
    }
    const TempDir dir;
    const ExportedMotion motion = motion_of(skeleton, poses);
    REQUIRE(write_bvh(motion, dir / "bind.bvh"));
    REQUIRE(write_gltf(motion, dir / "bind.gltf"));
    SourceLoadOptions options;
    options.resample_rate = kRate;
    for (const std::string name : {"bind.bvh", "bind.gltf"}) {
      CAPTURE(name);
      Result<SourceScene> scene = load_source_scene(dir / name, options);
      REQUIRE_OK(scene);
      check_round_trip(skeleton, poses, *scene);
    }
  }

  TEST_CASE("export: the glTF is structurally valid glTF 2.0") {
    const Skeleton skeleton = canonical();
    const std::vector<Pose> poses = test_motion(skeleton);
    const std::vector<PoseMarker> flight = ball_flight();
    const std::vector<BallTrack> balls = {{"", flight}, {"", flight}};
    ExportedMotion motion = motion_of(skeleton, poses);
    motion.balls = balls;
    const TempDir dir;
    const fs::path file = dir / "motion.gltf";
    REQUIRE(write_gltf(motion, file));
    const Gltf g = read_gltf(file);
    check_gltf_structure(g, skeleton, poses.size());
    // Every joint's rotation and the root's translation are animated; a mesh on every bone.
    const size_t joints = static_cast<size_t>(skeleton.joint_count());
    CHECK(g.doc.at("animations")[0].at("channels").size() == joints + 1 + 2 * balls.size());
    CHECK(g.doc.at("nodes").size() == joints + (joints - 1) + 5 + balls.size());
    CHECK(g.doc.at("animations")[0].at("name") == "export test");
  }

  TEST_CASE("export: the glTF ball follows its track and has scale 0 while not in flight") {
    const Skeleton skeleton = canonical();
    const std::vector<Pose> poses = test_motion(skeleton);
    const std::vector<PoseMarker> flight = ball_flight();
    const std::vector<BallTrack> balls = {{"", flight}, {"second", flight}};
    ExportedMotion motion = motion_of(skeleton, poses);
    motion.balls = balls;
    const TempDir dir;
    REQUIRE(write_gltf(motion, dir / "ball.gltf"));
    const Gltf g = read_gltf(dir / "ball.gltf");
    for (const std::string name : {"ball", "second"}) {
      CAPTURE(name);
      std::string translation_mode, scale_mode;
      const std::vector<double> at = channel_output(g, name, "translation", &translation_mode);
      const std::vector<double> scale = channel_output(g, name, "scale", &scale_mode);
      CHECK(translation_mode == "LINEAR");
      CHECK(scale_mode == "STEP");
      REQUIRE(at.size() == 3 * flight.size());
      REQUIRE(scale.size() == 3 * flight.size());
      for (size_t f = 0; f < flight.size(); ++f) {
        for (int k = 0; k < 3; ++k) CHECK(at[3 * f + k] == flight[f].position[k]);
        const double want = flight[f].radius_m > 0.0f ? flight[f].radius_m : 0.0;
        for (int k = 0; k < 3; ++k) CHECK(scale[3 * f + k] == doctest::Approx(want));
      }
      CHECK(scale[3 * 29] == 0.0);
      CHECK(scale[3 * 30] > 0.1);
    }
    // The ball is a scene root with a mesh, hidden at rest because frame 0 is before the throw.
    const json& ball = g.doc.at("nodes").at(g.doc.at("scenes")[0].at("nodes")[1].get<size_t>());
    CHECK(ball.at("name") == "ball");
    CHECK(ball.contains("mesh"));
    CHECK(ball.at("scale")[0] == 0.0);
  }

  TEST_CASE("export: Euler ZXY angles reproduce the rotation, at gimbal lock too") {
    const auto recompose = [](const EulerZxy& e) { return zxy(e.z_deg, e.x_deg, e.y_deg); };
    const auto error_deg = [](const Quat& a, const Quat& b) { return a.angularDistance(b) / kDeg; };
    std::mt19937 random(7);
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    for (int i = 0; i < 2000; ++i) {
      const Quat q =
          Quat(uniform(random), uniform(random), uniform(random), uniform(random)).normalized();
      const EulerZxy e = euler_zxy_degrees(q);
      CHECK(std::abs(e.x_deg) <= 90.0);
      CHECK(error_deg(recompose(e), q) < 1e-3);
    }
    for (const double x : {90.0, -90.0, 89.9999, -89.99999, 90.00001}) {
      for (const double z : {-170.0, 0.0, 35.0}) {
        const Quat q = zxy(z, x, 20.0);
        CHECK_MESSAGE(error_deg(recompose(euler_zxy_degrees(q)), q) < 1e-3, x, " ", z);
        const EulerZxy before{z, x, 20.0};
        const EulerZxy e = euler_zxy_degrees(q, &before);
        CHECK(error_deg(recompose(e), q) < 1e-3);
      }
    }
    // Through the lock and out the other side: continued angles never jump.
    EulerZxy previous = euler_zxy_degrees(zxy(30, 80, 20));
    for (double x = 80.5; x <= 100.0; x += 0.5) {
      const Quat q = zxy(30, x, 20);
      const EulerZxy e = euler_zxy_degrees(q, &previous);
      CHECK(error_deg(recompose(e), q) < 1e-3);
      CHECK_MESSAGE(std::abs(e.z_deg - previous.z_deg) < 1.0, x);
      CHECK_MESSAGE(std::abs(e.x_deg - previous.x_deg) < 1.0, x);
      CHECK_MESSAGE(std::abs(e.y_deg - previous.y_deg) < 1.0, x);
      previous = e;
    }
    CHECK(previous.x_deg == doctest::Approx(100.0).epsilon(1e-4));
    // A spin about Z past 180°: continued, not wrapped.
    previous = euler_zxy_degrees(zxy(170, 10, 0));
    const EulerZxy spun = euler_zxy_degrees(zxy(-170, 10, 0), &previous);
    CHECK(spun.z_deg == doctest::Approx(190.0).epsilon(1e-4));
  }

  TEST_CASE("export: bad motions and unwritable paths fail with a message and write nothing") {
    const Skeleton skeleton = canonical();
    const std::vector<Pose> good = test_motion(skeleton);
    const std::vector<PoseMarker> flight = ball_flight();
    const TempDir dir;
    const fs::path gltf = dir / "out.gltf";
    const fs::path bvh = dir / "out.bvh";
    const auto expect_error = [&](const ExportedMotion& motion, const std::string& words) {
      CAPTURE(words);
      const Status a = write_gltf(motion, gltf);
      const Status b = write_bvh(motion, bvh);
      REQUIRE(!a.ok());
      REQUIRE(!b.ok());
      CHECK(a.error().code == ErrorCode::kInvalidArgument);
      CHECK_MESSAGE(a.error().message.find(words) != std::string::npos, a.error().message);
      CHECK_MESSAGE(b.error().message.find(words) != std::string::npos, b.error().message);
      CHECK(!fs::exists(gltf));
      CHECK(!fs::exists(bvh));
    };
    SUBCASE("no poses") { expect_error(motion_of(skeleton, {}), "no poses"); }
    SUBCASE("no skeleton") {
      ExportedMotion motion = motion_of(skeleton, good);
      motion.skeleton = nullptr;
      expect_error(motion, "no skeleton");
    }
    SUBCASE("frame rate") {
      ExportedMotion motion = motion_of(skeleton, good);
      motion.frame_rate = 0.0f;
      expect_error(motion, "frame rate");
      motion.frame_rate = std::numeric_limits<float>::quiet_NaN();
      expect_error(motion, "frame rate");
    }
    SUBCASE("wrong joint count") {
      std::vector<Pose> poses = test_motion(skeleton);
      poses[3] = Pose(20);
      expect_error(motion_of(skeleton, poses),
                   "pose 3 has 20 joint rotations but the skeleton has 21");
    }
    SUBCASE("NaN root translation") {
      std::vector<Pose> poses = test_motion(skeleton);
      poses[5].root_translation.y() = std::numeric_limits<float>::quiet_NaN();
      expect_error(motion_of(skeleton, poses), "pose 5: the root translation is not finite");
    }
    SUBCASE("infinite rotation") {
      std::vector<Pose> poses = test_motion(skeleton);
      poses[2].rotations[7].x() = std::numeric_limits<float>::infinity();
      expect_error(motion_of(skeleton, poses),
                   "pose 2, joint 7 'forearm_l': the rotation is not finite");
    }
    SUBCASE("non-unit rotation") {
      std::vector<Pose> poses = test_motion(skeleton);
      poses[9].rotations[0].coeffs() *= 2.0f;
      expect_error(motion_of(skeleton, poses),
                   "pose 9, joint 0 'pelvis': the rotation is not unit");
    }
    SUBCASE("ball") {
      ExportedMotion motion = motion_of(skeleton, good);
      const std::vector<BallTrack> short_track = {{"", std::span(flight).first(10)}};
      motion.balls = short_track;
      const Status s = write_gltf(motion, gltf);
      REQUIRE(!s.ok());
      CHECK(s.error().message == "ball track 0 'ball' has 10 markers for 181 poses");
      std::vector<PoseMarker> bad = flight;
      bad[44].radius_m = std::numeric_limits<float>::quiet_NaN();
      const std::vector<BallTrack> nan_track = {{"", bad}};
      motion.balls = nan_track;
      CHECK(write_gltf(motion, gltf).error().message.find("frame 44") != std::string::npos);
      const std::vector<BallTrack> clash = {{"pelvis", flight}};
      motion.balls = clash;
      CHECK(write_gltf(motion, gltf).error().message.find("'pelvis': the name is already") !=
            std::string::npos);
      CHECK(!fs::exists(gltf));
    }
    SUBCASE("unwritable paths and wrong extensions") {
      const ExportedMotion motion = motion_of(skeleton, good);
      std::ofstream(dir / "plain_file") << "not a folder";
      const fs::path under_file = dir / "plain_file" / "motion.gltf";
      const Status a = write_gltf(motion, under_file);
      REQUIRE(!a.ok());
      CHECK_MESSAGE(a.error().message.find(under_file.string()) != std::string::npos,
                    a.error().message);
      const Status b = write_bvh(motion, dir / "plain_file" / "motion.bvh");
      REQUIRE(!b.ok());
      CHECK(b.error().message.find("plain_file") != std::string::npos);
      const Status c = write_gltf(motion, dir / "motion.glb");
      REQUIRE(!c.ok());
      CHECK(c.error().message.find("'.gltf'") != std::string::npos);
      CHECK(!write_bvh(motion, dir / "motion.txt").ok());
      CHECK(!fs::exists(dir / "motion.glb"));
      CHECK(!fs::exists(dir / "motion.txt"));
    }
    SUBCASE("white space in a BVH joint name") {
      RawSkeleton raw;
      raw.names = {"root", "left arm"};
      raw.parents = {-1, 0};
      raw.bind_local = {Transform{}, Transform{Quat::Identity(), Vec3(0.1f, 0.0f, 0.0f)}};
      const Skeleton spaced = Skeleton::build(raw).value();
      const std::vector<Pose> poses(3, Pose(2));
      const Status s = write_bvh(motion_of(spaced, poses), bvh);
      REQUIRE(!s.ok());
      CHECK(s.error().message.find("'left arm'") != std::string::npos);
      CHECK(!fs::exists(bvh));
      CHECK(write_gltf(motion_of(spaced, poses), gltf).ok());  // glTF names may hold spaces
    }
  }
}

}  // namespace
}  // namespace flinch::tools
#endif  // FLINCH_HAVE_TOOLS
