// SPDX-License-Identifier: MIT
// The skinned glTF writer (samples/common/skinned_gltf.h) against libflinch.so: a character on
// CesiumMan's skeleton, created through the C ABI from the model's skin as a game would, takes
// a ball at its head; its poses are written onto the model, read back with the samples' reader,
// and put through the file's node hierarchy. Every joint must land where Flinch's model-space
// pose and placement put it, and the model's mesh, skin, material and texture must be kept.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/host_support.h"

using namespace sample_files;

namespace {

constexpr float kDt = 1.0f / 60.0f;
const std::string kModels = FLINCH_SOURCE_DIR "/tests/data/models/";
const std::string kHead = "Skeleton_neck_joint_2";  // CesiumMan's last neck joint: its head

size_t joint_index(const SkinRig& rig, const std::string& name) {
  const auto& names = rig.skeleton.names;
  const size_t j = static_cast<size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  REQUIRE(j < names.size());
  return j;
}

/// A character on the model's skin, a ball thrown at its head, the take recorded: the poses as
/// the writer takes them, and every joint's place in the scene as Flinch's model-space pose and
/// placement give it (the reference, computed without the local transforms).
struct Recorded {
  PosedAnimation animation;
  std::vector<std::vector<Rigid>> joint_in_scene;  // per key, per joint
  bool anticipated = false;
};

Recorded record_throw(const LoadedAssets& assets, const SkinnedModel& model, int frames) {
  const flinch_context ctx = assets.ctx;
  flinch_world world{};
  flinch_world_def world_def = flinch_default_world_def();
  REQUIRE(flinch_world_create(ctx, &world_def, &world) == FLINCH_OK);
  const HostSkeleton skeleton = host_skeleton(model.rig.skeleton);
  const std::vector<const char*> names = skeleton.name_pointers();
  flinch_character_def def = character_def(assets, skeleton, names);
  // Off the origin and turned, so that a placement left out of the file would show.
  def.position[0] = 0.7f;
  def.position[2] = -0.4f;
  def.yaw = 0.6f;
  flinch_character character{};
  REQUIRE_MESSAGE(flinch_character_create(world, &def, &character) == FLINCH_OK,
                  flinch_context_last_error(ctx));
  // From 5 m in front of it (it faces +Z turned by the yaw), at its head, 10 m/s.
  const Vec3 front{std::sin(def.yaw), 0.0f, std::cos(def.yaw)};
  const Vec3 head = rest_transforms(model.rig.skeleton)[joint_index(model.rig, kHead)].translation;
  const Vec3 target{def.position[0], 0.0f, def.position[2]};
  const Vec3 aim = target + Vec3{0.0f, head.y, 0.0f};
  const Vec3 from = aim + 5.0f * front;
  flinch_threat_def ball = flinch_default_threat_def();
  const float flight = 0.5f;
  for (int k = 0; k < 3; ++k) {
    const float f[3] = {from.x, from.y, from.z}, a[3] = {aim.x, aim.y, aim.z};
    ball.position[k] = f[k];
    ball.velocity[k] = (a[k] - f[k]) / flight;
  }
  ball.velocity[1] += 0.5f * 9.81f * flight;
  flinch_threat threat{};
  REQUIRE(flinch_threat_spawn(world, &ball, &threat) == FLINCH_OK);

  Recorded out;
  out.animation.name = "throw";
  for (int f = 0; f < frames; ++f) {
    REQUIRE(flinch_world_step(world, kDt) == FLINCH_OK);
    flinch_character_state state;
    REQUIRE(flinch_character_get_state(world, character, &state) == FLINCH_OK);
    out.anticipated |= state == FLINCH_CHARACTER_ANTICIPATING;
    out.animation.times.push_back(static_cast<float>(f) * kDt);
    out.animation.poses.push_back(scene_pose(ctx, world, character, names.size()));
    std::vector<flinch_transform> model_pose(names.size());
    REQUIRE(flinch_character_get_pose(world, character, FLINCH_POSE_MODEL, model_pose.data(),
                                      static_cast<uint32_t>(names.size()), nullptr) == FLINCH_OK);
    flinch_transform placement;
    REQUIRE(flinch_character_get_placement(world, character, &placement) == FLINCH_OK);
    std::vector<Rigid> in_scene;
    for (const flinch_transform& t : model_pose) {
      in_scene.push_back(compose(from_flinch(placement), from_flinch(t)));
    }
    out.joint_in_scene.push_back(in_scene);
    BallFrame b;
    flinch_threat_state s;
    if (flinch_threat_get_state(world, threat, &s) == FLINCH_OK && s.in_flight) {
      b.position = {s.position[0], s.position[1], s.position[2]};
      b.radius_m = ball.radius;
    }
    out.animation.ball.push_back(b);
  }
  REQUIRE(flinch_world_destroy(world) == FLINCH_OK);
  return out;
}

GltfModel written(const SkinnedModel& model, const SkinRig& rig, const PosedAnimation& animation,
                  bool keep, bool glb) {
  std::string bytes;
  SkinnedExport options;
  options.keep_model_animations = keep;
  REQUIRE(write_skinned_gltf(model.model, rig, {animation}, options, glb, bytes) == "");
  GltfModel back;
  REQUIRE(read_gltf(std::vector<unsigned char>(bytes.begin(), bytes.end()), back) == "");
  return back;
}

size_t index_of(const JsonValue& v) { return static_cast<size_t>(v.number()); }

/// Every node in the scene at key `key` of animation `animation`: the rest transforms, with
/// the animated translations and rotations of that key.
std::vector<Rigid> scene_at_key(const GltfModel& file, size_t animation, size_t key) {
  NodeRest rest;
  REQUIRE(node_rest(file, rest) == "");
  const JsonValue& a = (*file.json.find("animations"))[animation];
  for (const JsonValue& channel : a.find("channels")->items()) {
    const JsonValue& target = *channel.find("target");
    const std::string path = target.find("path")->string();
    const JsonValue& sampler = (*a.find("samplers"))[index_of(*channel.find("sampler"))];
    const size_t node = index_of(*target.find("node"));
    std::vector<float> v;
    if (path == "translation") {
      REQUIRE(read_floats(file, index_of(*sampler.find("output")), 3, v) == "");
      rest.local[node].translation = {v[3 * key], v[3 * key + 1], v[3 * key + 2]};
    } else if (path == "rotation") {
      REQUIRE(read_floats(file, index_of(*sampler.find("output")), 4, v) == "");
      rest.local[node].rotation = {v[4 * key], v[4 * key + 1], v[4 * key + 2], v[4 * key + 3]};
    }
  }
  return node_world(rest);
}

/// The largest differences, over every key and joint, between where the file puts a joint and
/// where Flinch put it, and between their rotations (which turn the mesh; a leaf's is seen in
/// no other joint's place).
struct JointError {
  float distance_m = 0.0f, angle_rad = 0.0f;
};
JointError largest_joint_error(const GltfModel& file, const SkinRig& rig, const Recorded& r) {
  JointError worst;
  for (size_t key = 0; key < r.joint_in_scene.size(); ++key) {
    const std::vector<Rigid> scene = scene_at_key(file, 0, key);
    for (size_t j = 0; j < rig.nodes.size(); ++j) {
      const Rigid& written = scene[static_cast<size_t>(rig.nodes[j])];
      const Rigid& flinch = r.joint_in_scene[key][j];
      worst.distance_m =
          std::max(worst.distance_m, length(written.translation - flinch.translation));
      const Quat d = conjugate(flinch.rotation) * written.rotation;
      const float angle = 2.0f * std::atan2(length(Vec3{d.x, d.y, d.z}), std::abs(d.w));
      worst.angle_rad = std::max(worst.angle_rad, angle);
    }
  }
  return worst;
}

const JsonValue& member(const GltfModel& file, const char* list, size_t i) {
  return (*file.json.find(list))[i];
}

std::vector<float> accessor_floats(const GltfModel& file, size_t accessor, size_t components) {
  std::vector<float> v;
  REQUIRE(read_floats(file, accessor, components, v) == "");
  return v;
}

}  // namespace

TEST_SUITE("sample skinned gltf") {
  TEST_CASE("CesiumMan taking a ball: every joint of the written file where Flinch put it") {
    const LoadedAssets assets = load_assets(FLINCH_SOURCE_DIR "/assets");
    const SkinnedModel model = load_skinned_model(kModels + "CesiumMan.glb");
    const Recorded r = record_throw(assets, model, 75);
    REQUIRE(r.anticipated);
    // The head moved away from where it idled: the keys are not a still pose.
    const size_t head = joint_index(model.rig, kHead);
    float moved = 0.0f;
    for (const std::vector<Rigid>& key : r.joint_in_scene) {
      moved = std::max(moved,
                       length(key[head].translation - r.joint_in_scene.front()[head].translation));
    }
    CHECK(moved > 0.05f);

    for (const bool glb : {false, true}) {
      CAPTURE(glb);
      const GltfModel file = written(model, model.rig, r.animation, false, glb);
      // Within 1 mm and 0.05°: float rounding through two parent nodes and a dozen joints.
      const JointError error = largest_joint_error(file, model.rig, r);
      CHECK(error.distance_m < 1e-3f);
      CHECK(error.angle_rad < 1e-3f);
    }
    // The same check fails on a file whose root ignores the nodes above the skeleton.
    SkinRig careless = model.rig;
    careless.root_parent_world = Rigid();
    CHECK(largest_joint_error(written(model, careless, r.animation, false, false), model.rig, r)
              .distance_m > 0.1f);
    flinch_context_destroy(assets.ctx);
  }

  TEST_CASE("the model's mesh, skin, material and texture are kept; its walk dropped or kept") {
    const LoadedAssets assets = load_assets(FLINCH_SOURCE_DIR "/assets");
    const SkinnedModel model = load_skinned_model(kModels + "CesiumMan.glb");
    const Recorded r = record_throw(assets, model, 30);
    const GltfModel& source = model.model;
    const GltfModel file = written(model, model.rig, r.animation, false, false);

    // Mesh: the same vertices, skinned by the same skin with the same inverse binds.
    const JsonValue& attributes =
        *member(file, "meshes", 0).find("primitives")->items()[0].find("attributes");
    const JsonValue& source_attributes =
        *member(source, "meshes", 0).find("primitives")->items()[0].find("attributes");
    CHECK(accessor_floats(file, index_of(*attributes.find("POSITION")), 3) ==
          accessor_floats(source, index_of(*source_attributes.find("POSITION")), 3));
    CHECK(json_serialize(*member(file, "skins", 0).find("joints")) ==
          json_serialize(*member(source, "skins", 0).find("joints")));
    CHECK(accessor_floats(file, index_of(*member(file, "skins", 0).find("inverseBindMatrices")),
                          16) ==
          accessor_floats(source, index_of(*member(source, "skins", 0).find("inverseBindMatrices")),
                          16));
    CHECK(json_serialize(member(file, "materials", 0)) ==
          json_serialize(member(source, "materials", 0)));
    CHECK(json_serialize(*file.json.find("textures")) ==
          json_serialize(*source.json.find("textures")));
    // The texture's PNG bytes, through its view.
    const auto image_bytes = [](const GltfModel& m) {
      const JsonValue& view =
          member(m, "bufferViews", index_of(*member(m, "images", 0).find("bufferView")));
      const size_t offset = view.find("byteOffset") ? index_of(*view.find("byteOffset")) : 0;
      const size_t bytes = index_of(*view.find("byteLength"));
      const auto begin = m.buffers[0].begin() + static_cast<std::ptrdiff_t>(offset);
      return std::vector<unsigned char>(begin, begin + static_cast<std::ptrdiff_t>(bytes));
    };
    CHECK(image_bytes(file) == image_bytes(source));
    CHECK(image_bytes(file).size() == 384526);

    // One animation: a translation, rotation and scale channel on every joint node, finite keys,
    // one per recorded frame; and the ball.
    REQUIRE(file.json.find("animations")->size() == 1);
    const JsonValue& animation = member(file, "animations", 0);
    CHECK(animation.find("name")->string() == "throw");
    for (size_t j = 0; j < model.rig.nodes.size(); ++j) {
      CAPTURE(model.rig.skeleton.names[j]);
      for (const char* path : {"translation", "rotation", "scale"}) {
        int found = 0;
        for (const JsonValue& channel : animation.find("channels")->items()) {
          const JsonValue& target = *channel.find("target");
          if (index_of(*target.find("node")) != static_cast<size_t>(model.rig.nodes[j]) ||
              target.find("path")->string() != path) {
            continue;
          }
          ++found;
          const JsonValue& sampler =
              (*animation.find("samplers"))[index_of(*channel.find("sampler"))];
          const size_t components = std::string(path) == "rotation" ? 4 : 3;
          const std::vector<float> keys =
              accessor_floats(file, index_of(*sampler.find("output")), components);
          CHECK(keys.size() == components * r.animation.times.size());
          CHECK(std::all_of(keys.begin(), keys.end(), [](float v) { return std::isfinite(v); }));
          CHECK(accessor_floats(file, index_of(*sampler.find("input")), 1) == r.animation.times);
        }
        CHECK(found == 1);
      }
    }
    const JsonValue& nodes = *file.json.find("nodes");
    const JsonValue& last_node = nodes[nodes.size() - 1];
    CHECK(last_node.find("name")->string() == "ball");
    const std::vector<Rigid> scene = scene_at_key(file, 0, 20);
    CHECK(length(scene[nodes.size() - 1].translation - r.animation.ball[20].position) < 1e-5f);
    CHECK(r.animation.ball[20].radius_m > 0.0f);

    // Kept, the model's walk comes first, untouched.
    const GltfModel with_walk = written(model, model.rig, r.animation, true, true);
    REQUIRE(with_walk.json.find("animations")->size() == 2);
    CHECK(json_serialize(member(with_walk, "animations", 0)) ==
          json_serialize(member(source, "animations", 0)));
    flinch_context_destroy(assets.ctx);
  }

  TEST_CASE("a pose that does not fit the rig is refused, naming the key and joint") {
    const SkinnedModel model = load_skinned_model(kModels + "CesiumMan.glb");
    PosedAnimation a;
    a.name = "bad";
    a.times = {0.0f, 0.1f};
    a.poses.assign(2, model.rig.skeleton.bind_local);
    a.poses[1][3].rotation = {0.0f, 0.0f, 0.0f, 2.0f};
    std::string bytes;
    const std::string error = write_skinned_gltf(model.model, model.rig, {a}, {}, false, bytes);
    CHECK(error.find("animation 'bad': frame 1, joint 'Skeleton_neck_joint_1'") == 0);
    CHECK(bytes.empty());
    a.poses[1] = a.poses[0];
    a.times[1] = 0.0f;
    CHECK(write_skinned_gltf(model.model, model.rig, {a}, {}, false, bytes).find("increasing") !=
          std::string::npos);
  }
}
