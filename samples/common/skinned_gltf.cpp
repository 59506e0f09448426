// SPDX-License-Identifier: MIT
#include "common/skinned_gltf.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "common/flat_mesh.h"

namespace sample_files {
namespace {

constexpr int kFloat = 5126;          // componentType FLOAT
constexpr int kUnsignedShort = 5123;  // componentType UNSIGNED_SHORT
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

/// The top-level array `key` of the document, made when missing.
JsonValue& top_list(JsonValue& json, const char* key) {
  if (JsonValue* list = json.find(key); list != nullptr && list->is_array()) return *list;
  return json.set(key, JsonValue::array());
}

JsonValue float_array(std::initializer_list<float> values) {
  JsonValue out = JsonValue::array();
  for (float v : values) out.push_back(JsonValue::from_float(v));
  return out;
}

/// Appends data to the model's one buffer, each piece in a view of its own on a 4-byte boundary.
class BufferAppender {
 public:
  explicit BufferAppender(GltfModel& model) : model_(model) {}

  /// Writes the buffer's new length into the document, once everything is appended.
  void finish() { (*model_.json.find("buffers"))[0].set("byteLength", bytes().size()); }

  /// An accessor of `values`, `components` floats an element; with `bounds`, the min and max
  /// that POSITION attributes and animation inputs must carry.
  int floats(const std::vector<float>& values, const char* type, size_t components, bool bounds,
             int target = 0) {
    JsonValue accessor = accessor_of(view(values.data(), values.size() * sizeof(float), target),
                                     kFloat, values.size() / components, type);
    if (bounds) {
      std::vector<float> lo(components, std::numeric_limits<float>::infinity());
      std::vector<float> hi(components, -std::numeric_limits<float>::infinity());
      for (size_t i = 0; i < values.size(); ++i) {
        lo[i % components] = std::min(lo[i % components], values[i]);
        hi[i % components] = std::max(hi[i % components], values[i]);
      }
      JsonValue min = JsonValue::array(), max = JsonValue::array();
      for (size_t c = 0; c < components; ++c) {
        min.push_back(JsonValue::from_float(lo[c]));
        max.push_back(JsonValue::from_float(hi[c]));
      }
      accessor.set("min", std::move(min));
      accessor.set("max", std::move(max));
    }
    return add_accessor(std::move(accessor));
  }

  int indices(const std::vector<uint16_t>& values) {
    const int v = view(values.data(), values.size() * sizeof(uint16_t), kElementArrayBuffer);
    return add_accessor(accessor_of(v, kUnsignedShort, values.size(), "SCALAR"));
  }

 private:
  std::vector<unsigned char>& bytes() { return model_.buffers[0]; }

  int view(const void* data, size_t size, int target) {
    bytes().resize((bytes().size() + 3) / 4 * 4, 0);
    const size_t offset = bytes().size();
    bytes().resize(offset + size);
    if (size > 0) std::memcpy(bytes().data() + offset, data, size);
    JsonValue v = JsonValue::object();
    v.set("buffer", 0);
    v.set("byteOffset", offset);
    v.set("byteLength", size);
    if (target != 0) v.set("target", target);
    JsonValue& views = top_list(model_.json, "bufferViews");
    views.push_back(std::move(v));
    return static_cast<int>(views.size()) - 1;
  }

  static JsonValue accessor_of(int view, int component_type, size_t count, const char* type) {
    JsonValue a = JsonValue::object();
    a.set("bufferView", view);
    a.set("componentType", component_type);
    a.set("count", count);
    a.set("type", type);
    return a;
  }

  int add_accessor(JsonValue accessor) {
    JsonValue& accessors = top_list(model_.json, "accessors");
    accessors.push_back(std::move(accessor));
    return static_cast<int>(accessors.size()) - 1;
  }

  GltfModel& model_;
};

/// Empty when `a` can be written on `rig`: keys as a take_problem take (one pose a key, one
/// transform a joint, finite, unit rotations, a ball per key or none) at increasing finite times
/// from 0.
std::string animation_problem(const PosedAnimation& a, const SkinRig& rig) {
  const std::string where = "animation '" + a.name + "': ";
  if (a.times.size() != a.poses.size()) {
    return where + std::to_string(a.times.size()) + " key times for " +
           std::to_string(a.poses.size()) + " poses";
  }
  for (size_t k = 0; k < a.times.size(); ++k) {
    const bool increasing = k == 0 ? a.times[0] >= 0.0f : a.times[k] > a.times[k - 1];
    if (!std::isfinite(a.times[k]) || !increasing) {
      return where + "key " + std::to_string(k) + "'s time is not finite, >= 0 and increasing";
    }
  }
  Take take;
  take.skeleton = rig.skeleton;
  take.frames = a.poses;
  take.ball = a.ball;
  if (std::string p = take_problem(take); !p.empty()) return where + p;
  return {};
}

/// Appends `item` to the top-level array `list`; returns its index.
size_t append(GltfModel& model, const char* list, JsonValue item) {
  JsonValue& items = top_list(model.json, list);
  items.push_back(std::move(item));
  return items.size() - 1;
}

size_t add_ball_material(GltfModel& model) {
  JsonValue pbr = JsonValue::object();
  pbr.set("baseColorFactor", float_array({0.55f, 0.25f, 0.75f, 1.0f}));  // the filmstrip's
  pbr.set("metallicFactor", 0);
  pbr.set("roughnessFactor", 0.8);
  JsonValue material = JsonValue::object();
  material.set("name", "flinch_ball");
  material.set("pbrMetallicRoughness", std::move(pbr));
  return append(model, "materials", std::move(material));
}

/// A unit sphere of the ball's material.
size_t add_ball_mesh(GltfModel& model, BufferAppender& buffer) {
  const FlatMesh ball = unit_ball();
  JsonValue attributes = JsonValue::object();
  attributes.set("POSITION", buffer.floats(ball.positions, "VEC3", 3, true, kArrayBuffer));
  attributes.set("NORMAL", buffer.floats(ball.normals, "VEC3", 3, false, kArrayBuffer));
  JsonValue primitive = JsonValue::object();
  primitive.set("attributes", std::move(attributes));
  primitive.set("indices", buffer.indices(ball.indices));
  primitive.set("material", add_ball_material(model));
  JsonValue mesh = JsonValue::object();
  mesh.set("name", "ball");
  mesh.set("primitives", JsonValue::array()).push_back(std::move(primitive));
  return append(model, "meshes", std::move(mesh));
}

/// The ball's node, at the root of the scene the file shows.
int add_ball_node(GltfModel& model, BufferAppender& buffer) {
  JsonValue node = JsonValue::object();
  node.set("name", "ball");
  node.set("mesh", add_ball_mesh(model, buffer));
  node.set("scale", float_array({0.0f, 0.0f, 0.0f}));  // hidden until an animation shows it
  const int index = static_cast<int>(append(model, "nodes", std::move(node)));
  JsonValue& scenes = top_list(model.json, "scenes");
  if (scenes.size() == 0) scenes.push_back(JsonValue::object());
  const JsonValue* scene = model.json.find("scene");
  const bool named = scene != nullptr && scene->is_number() && scene->number() >= 0.0 &&
                     scene->number() < static_cast<double>(scenes.size());
  const size_t scene_index = named ? static_cast<size_t>(scene->number()) : 0;
  JsonValue* scene_nodes = scenes[scene_index].find("nodes");
  if (scene_nodes == nullptr) scene_nodes = &scenes[scene_index].set("nodes", JsonValue::array());
  scene_nodes->push_back(index);
  return index;
}

/// The samplers and channels of one animation, its keys put into the buffer.
class AnimationBuilder {
 public:
  AnimationBuilder(BufferAppender& buffer, const std::vector<float>& times)
      : buffer_(buffer), input_(buffer.floats(times, "SCALAR", 1, true)) {}

  void channel(int node, const char* path, const std::vector<float>& values, const char* type,
               size_t components, const char* interpolation = "LINEAR") {
    JsonValue sampler = JsonValue::object();
    sampler.set("input", input_);
    sampler.set("output", buffer_.floats(values, type, components, false));
    sampler.set("interpolation", interpolation);
    JsonValue target = JsonValue::object();
    target.set("node", node);
    target.set("path", path);
    JsonValue c = JsonValue::object();
    c.set("sampler", samplers_.size());
    c.set("target", std::move(target));
    samplers_.push_back(std::move(sampler));
    channels_.push_back(std::move(c));
  }

  JsonValue json(const std::string& name) {
    JsonValue a = JsonValue::object();
    a.set("name", name);
    a.set("samplers", std::move(samplers_));
    a.set("channels", std::move(channels_));
    return a;
  }

 private:
  BufferAppender& buffer_;
  int input_;
  JsonValue samplers_ = JsonValue::array(), channels_ = JsonValue::array();
};

void push(std::vector<float>& out, const Vec3& v) { out.insert(out.end(), {v.x, v.y, v.z}); }
void push(std::vector<float>& out, const Quat& q) { out.insert(out.end(), {q.x, q.y, q.z, q.w}); }

/// Joint j's node transform on every key: the pose's, the root's moved out of the scene into
/// the frame of the nodes above it.
void key_joint(const PosedAnimation& a, const SkinRig& rig, size_t j, AnimationBuilder& out) {
  const Rigid scene_to_root_parent = inverse(rig.root_parent_world);
  std::vector<float> translation, rotation, scale;
  Quat previous =
      j == 0 ? compose(scene_to_root_parent, a.poses[0][0]).rotation : a.poses[0][j].rotation;
  for (const std::vector<Rigid>& pose : a.poses) {
    const Rigid local = j == 0 ? compose(scene_to_root_parent, pose[0]) : pose[j];
    const Quat q = same_hemisphere(normalized(local.rotation), previous);
    previous = q;
    push(translation, local.translation);
    push(rotation, q);
    push(scale, rig.scale[j]);
  }
  const int node = rig.nodes[j];
  out.channel(node, "translation", translation, "VEC3", 3);
  out.channel(node, "rotation", rotation, "VEC4", 4);
  out.channel(node, "scale", scale, "VEC3", 3);
}

void key_ball(const PosedAnimation& a, int ball_node, AnimationBuilder& out) {
  std::vector<float> position, scale;
  for (size_t k = 0; k < a.times.size(); ++k) {
    const BallFrame hidden;
    const BallFrame& b = a.ball.empty() ? hidden : a.ball[k];
    const float r = b.radius_m > 0.0f ? b.radius_m : 0.0f;
    push(position, b.position);
    push(scale, Vec3{r, r, r});
  }
  out.channel(ball_node, "translation", position, "VEC3", 3);
  out.channel(ball_node, "scale", scale, "VEC3", 3, "STEP");
}

void set_asset(GltfModel& model, const SkinnedExport& options) {
  JsonValue& asset = *model.json.find("asset");
  const JsonValue* generator = asset.find("generator");
  std::string text = "Flinch sample_files (skinned_gltf)";
  if (generator != nullptr && generator->is_string()) text += ", from " + generator->string();
  asset.set("generator", text);
  if (!options.copyright.empty()) asset.set("copyright", options.copyright);
}

void name_unnamed_animations(GltfModel& model, const std::string& name) {
  JsonValue* animations = model.json.find("animations");
  if (name.empty() || animations == nullptr || !animations->is_array()) return;
  for (JsonValue& a : animations->items()) {
    const JsonValue* current = a.is_object() ? a.find("name") : nullptr;
    if (a.is_object() &&
        (current == nullptr || !current->is_string() || current->string().empty())) {
      a.set("name", name);
    }
  }
}

}  // namespace

std::string write_skinned_gltf(const GltfModel& model, const SkinRig& rig,
                               const std::vector<PosedAnimation>& animations,
                               const SkinnedExport& options, bool glb, std::string& out) {
  out.clear();
  for (const PosedAnimation& a : animations) {
    if (std::string p = animation_problem(a, rig); !p.empty()) return p;
  }
  GltfModel result = model;
  merge_buffers(result);
  if (!options.keep_model_animations) result.json.erase("animations");
  name_unnamed_animations(result, options.unnamed_model_animation);
  set_asset(result, options);
  BufferAppender buffer(result);
  const bool any_ball = std::any_of(animations.begin(), animations.end(),
                                    [](const PosedAnimation& a) { return !a.ball.empty(); });
  const int ball_node = any_ball ? add_ball_node(result, buffer) : -1;
  // Built apart and appended at the end: adding accessors may add members to the document,
  // which would move an array of it held meanwhile.
  std::vector<JsonValue> added;
  for (const PosedAnimation& a : animations) {
    AnimationBuilder builder(buffer, a.times);
    for (size_t j = 0; j < rig.nodes.size(); ++j) key_joint(a, rig, j, builder);
    if (ball_node >= 0) key_ball(a, ball_node, builder);
    added.push_back(builder.json(a.name));
  }
  buffer.finish();
  for (JsonValue& a : added) append(result, "animations", std::move(a));
  out = glb ? glb_bytes(result) : gltf_text(result);
  return {};
}

}  // namespace sample_files
