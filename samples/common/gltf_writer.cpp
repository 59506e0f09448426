// SPDX-License-Identifier: MIT
// The JSON is written by hand: the document is a fixed shape of arrays and numbers, and the
// samples must not need a JSON library (an engine building Flinch without its tools has none).
#include "common/gltf_writer.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <vector>

#include "common/base64.h"
#include "common/flat_mesh.h"

namespace sample_files {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr int kFloat = 5126;          // componentType FLOAT
constexpr int kUnsignedShort = 5123;  // componentType UNSIGNED_SHORT
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
const Vec3 kUp{0.0f, 1.0f, 0.0f};

std::string num(float v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", static_cast<double>(v));
  return buffer;
}

// A JSON array of numbers. Appended piece by piece: GCC 12 reports a false -Wrestrict at -O3 on
// a string literal followed by "+ std::string" (GCC bug 105329).
std::string array_json(std::initializer_list<float> values) {
  std::string out(1, '[');
  for (float v : values) {
    if (out.size() > 1) out += ',';
    out += num(v);
  }
  out += ']';
  return out;
}
std::string vec_json(const Vec3& v) { return array_json({v.x, v.y, v.z}); }
std::string quat_json(const Quat& q) { return array_json({q.x, q.y, q.z, q.w}); }

/// JSON string literal; joint names are checked to have no white space, but may hold quotes.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", static_cast<unsigned>(c));
      out += escape;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string join(const std::vector<std::string>& items) {
  std::string out = "[";
  for (size_t i = 0; i < items.size(); ++i) out += (i ? "," : "") + items[i];
  return out + "]";
}

/// One accessor over its own bufferView: the document lists them in the order they were added.
struct Accessor {
  size_t offset = 0, bytes = 0;  // of its view in the buffer
  int component_type = kFloat;
  size_t count = 0;
  const char* type = "SCALAR";
  int target = 0;               // bufferView target; 0: none (animation data)
  std::vector<float> min, max;  // written when not empty
};

/// The binary buffer and what lies in it. Views start on 4-byte boundaries, as glTF requires.
struct Buffer {
  std::vector<unsigned char> bytes;
  std::vector<Accessor> accessors;

  int add(const void* data, size_t size, Accessor a) {
    bytes.resize((bytes.size() + 3) / 4 * 4, 0);
    a.offset = bytes.size();
    a.bytes = size;
    bytes.resize(a.offset + size);
    if (size > 0) std::memcpy(bytes.data() + a.offset, data, size);
    accessors.push_back(std::move(a));
    return static_cast<int>(accessors.size()) - 1;
  }

  /// `values`, `components` floats an element; with `bounds`, the per-component min and max that
  /// POSITION attributes and animation inputs must carry.
  int floats(const std::vector<float>& values, const char* type, size_t components, bool bounds,
             int target = 0) {
    Accessor a;
    a.count = values.size() / components;
    a.type = type;
    a.target = target;
    if (bounds) {
      a.min.assign(components, std::numeric_limits<float>::infinity());
      a.max.assign(components, -std::numeric_limits<float>::infinity());
      for (size_t i = 0; i < values.size(); ++i) {
        a.min[i % components] = std::min(a.min[i % components], values[i]);
        a.max[i % components] = std::max(a.max[i % components], values[i]);
      }
    }
    return add(values.data(), values.size() * sizeof(float), std::move(a));
  }

  int indices(const std::vector<uint16_t>& values) {
    Accessor a;
    a.component_type = kUnsignedShort;
    a.count = values.size();
    a.target = kElementArrayBuffer;
    return add(values.data(), values.size() * sizeof(uint16_t), std::move(a));
  }

  /// The "accessors", "bufferViews" and "buffers" members.
  std::string json() const {
    std::vector<std::string> views, list;
    for (size_t i = 0; i < accessors.size(); ++i) {
      const Accessor& a = accessors[i];
      std::string view = "{\"buffer\":0,\"byteOffset\":" + std::to_string(a.offset) +
                         ",\"byteLength\":" + std::to_string(a.bytes);
      if (a.target != 0) view += ",\"target\":" + std::to_string(a.target);
      views.push_back(view + "}");
      std::string accessor = "{\"bufferView\":" + std::to_string(i) +
                             ",\"componentType\":" + std::to_string(a.component_type) +
                             ",\"count\":" + std::to_string(a.count) + ",\"type\":\"" + a.type +
                             "\"";
      if (!a.min.empty()) {
        std::vector<std::string> lo, hi;
        for (float v : a.min) lo.push_back(num(v));
        for (float v : a.max) hi.push_back(num(v));
        accessor += ",\"min\":" + join(lo) + ",\"max\":" + join(hi);
      }
      list.push_back(accessor + "}");
    }
    return "\"accessors\":" + join(list) + ",\"bufferViews\":" + join(views) +
           ",\"buffers\":[{\"byteLength\":" + std::to_string(bytes.size()) +
           ",\"uri\":\"data:application/octet-stream;base64," + base64_encode(bytes) + "\"}]";
  }
};

/// Materials, in order.
enum Material { kLeftMaterial, kRightMaterial, kCentreMaterial, kBallMaterial };
/// Meshes, in order: the bone glyph in the three side colours, the head, the ball.
constexpr int kHeadMesh = 3, kBallMesh = 4;

Material side_of(const Vec3& rest_position) {
  if (rest_position.x > 1e-3f) return kLeftMaterial;  // the character's left is +X
  if (rest_position.x < -1e-3f) return kRightMaterial;
  return kCentreMaterial;
}

std::string materials_json() {
  struct Colour {
    const char* name;
    float r, g, b;
  };
  // The filmstrip's colours, so a bone reads the same in both.
  const Colour colours[] = {{"left", 0.16f, 0.38f, 0.85f},
                            {"right", 0.85f, 0.20f, 0.18f},
                            {"centre", 0.25f, 0.25f, 0.27f},
                            {"ball", 0.55f, 0.25f, 0.75f}};
  std::vector<std::string> out;
  for (const Colour& c : colours) {
    out.push_back(
        std::string("{\"name\":\"") + c.name + "\",\"pbrMetallicRoughness\":{\"baseColorFactor\":" +
        array_json({c.r, c.g, c.b, 1.0f}) + ",\"metallicFactor\":0,\"roughnessFactor\":0.8}}");
  }
  return join(out);
}

std::string meshes_json(Buffer& buffer) {
  struct Shape {
    int position, normal, indices;
  };
  const auto store = [&buffer](const FlatMesh& m) {
    return Shape{buffer.floats(m.positions, "VEC3", 3, true, kArrayBuffer),
                 buffer.floats(m.normals, "VEC3", 3, false, kArrayBuffer),
                 buffer.indices(m.indices)};
  };
  const Shape bone = store(bone_glyph()), ball = store(unit_ball());
  const auto mesh = [](const char* name, const Shape& s, Material material) {
    return std::string("{\"name\":\"") + name +
           "\",\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(s.position) +
           ",\"NORMAL\":" + std::to_string(s.normal) +
           "},\"indices\":" + std::to_string(s.indices) +
           ",\"material\":" + std::to_string(material) + "}]}";
  };
  return join({mesh("bone_left", bone, kLeftMaterial), mesh("bone_right", bone, kRightMaterial),
               mesh("bone_centre", bone, kCentreMaterial), mesh("head", ball, kCentreMaterial),
               mesh("ball", ball, kBallMaterial)});
}

/// A bone glyph is this share of its length wide, within limits, so that short bones stay
/// visible and long ones do not become slabs.
float bone_width(float length) { return std::clamp(0.2f * length, 0.03f, 0.08f); }

struct Node {
  std::string fields;  // everything but "children"
  std::vector<int> children;
};

std::string nodes_json(const std::vector<Node>& nodes) {
  std::vector<std::string> out;
  for (const Node& n : nodes) {
    std::string s = "{" + n.fields;
    if (!n.children.empty()) {
      std::vector<std::string> c;
      for (int child : n.children) c.push_back(std::to_string(child));
      s += ",\"children\":" + join(c);
    }
    out.push_back(s + "}");
  }
  return join(out);
}

/// Joints first (node index = joint index), then the bone glyphs and the head, then the ball.
std::vector<Node> scene_nodes(const Take& take, int& ball_node) {
  const TakeSkeleton& s = take.skeleton;
  const size_t joints = s.names.size();
  const std::vector<std::vector<int>> children = joint_children(s);
  // Rest positions in the model: which side a bone is on, whether a leaf points up (the head).
  const std::vector<Rigid> rest = rest_transforms(s);
  std::vector<Node> nodes;
  for (size_t j = 0; j < joints; ++j) {
    nodes.push_back({"\"name\":" + quoted(s.names[j]) +
                         ",\"translation\":" + vec_json(s.bind_local[j].translation) +
                         ",\"rotation\":" + quat_json(normalized(s.bind_local[j].rotation)),
                     children[j]});
  }
  const auto attach = [&nodes](size_t joint, std::string fields) {
    nodes.push_back({std::move(fields), {}});
    nodes[joint].children.push_back(static_cast<int>(nodes.size()) - 1);
  };
  for (size_t j = 1; j < joints; ++j) {
    // The glyph hangs under the parent, whose frame the joint's offset is given in.
    const size_t parent = static_cast<size_t>(s.parents[j]);
    const Vec3 offset = s.bind_local[j].translation;
    const float bone = length(offset);
    if (bone < 1e-4f) continue;  // coincident joints: nothing to draw
    const float width = bone_width(bone);
    attach(parent, "\"name\":" + quoted(s.names[parent] + "_to_" + s.names[j]) +
                       ",\"mesh\":" + std::to_string(side_of(rest[j].translation)) +
                       ",\"rotation\":" + quat_json(rotation_between(kUp, (1.0f / bone) * offset)) +
                       ",\"scale\":" + array_json({width, bone, width}));
    // A leaf that points up at rest is the head: a ball above it.
    const Vec3 along = rotate(conjugate(s.bind_local[j].rotation), (1.0f / bone) * offset);
    if (children[j].empty() && dot(rotate(rest[j].rotation, along), kUp) > std::cos(kPi / 4.0f)) {
      const float radius = 0.1f;
      attach(j, "\"name\":" + quoted(s.names[j] + "_head") +
                    ",\"mesh\":" + std::to_string(kHeadMesh) +
                    ",\"translation\":" + vec_json(0.8f * radius * along) +
                    ",\"scale\":" + array_json({radius, radius, radius}));
    }
  }
  ball_node = -1;
  if (!take.ball.empty()) {
    nodes.push_back({"\"name\":\"ball\",\"mesh\":" + std::to_string(kBallMesh), {}});
    ball_node = static_cast<int>(nodes.size()) - 1;
  }
  return nodes;
}

std::string channel(int sampler, int node, const char* path) {
  return "{\"sampler\":" + std::to_string(sampler) +
         ",\"target\":{\"node\":" + std::to_string(node) + ",\"path\":\"" + path + "\"}}";
}
std::string sampler(int input, int output, const char* interpolation) {
  return "{\"input\":" + std::to_string(input) + ",\"output\":" + std::to_string(output) +
         ",\"interpolation\":\"" + interpolation + "\"}";
}

std::string animation_json(const Take& take, int ball_node, Buffer& buffer) {
  const size_t frames = take.frames.size();
  const size_t joints = take.skeleton.names.size();
  std::vector<float> times(frames);
  for (size_t f = 0; f < frames; ++f) times[f] = static_cast<float>(f) / take.frame_rate;
  const int input = buffer.floats(times, "SCALAR", 1, true);
  std::vector<std::string> samplers, channels;
  const auto animate = [&](const std::vector<float>& values, const char* type, size_t components,
                           int node, const char* path, const char* interpolation) {
    const int output = buffer.floats(values, type, components, false);
    samplers.push_back(sampler(input, output, interpolation));
    channels.push_back(channel(static_cast<int>(samplers.size()) - 1, node, path));
  };
  std::vector<float> root(3 * frames);
  for (size_t f = 0; f < frames; ++f) {
    const Vec3& t = take.frames[f][0].translation;
    root[3 * f] = t.x, root[3 * f + 1] = t.y, root[3 * f + 2] = t.z;
  }
  animate(root, "VEC3", 3, 0, "translation", "LINEAR");
  for (size_t j = 0; j < joints; ++j) {
    std::vector<float> rotations(4 * frames);
    Quat previous = take.frames[0][j].rotation;
    for (size_t f = 0; f < frames; ++f) {
      const Quat q = same_hemisphere(normalized(take.frames[f][j].rotation), previous);
      previous = q;
      rotations[4 * f] = q.x, rotations[4 * f + 1] = q.y;
      rotations[4 * f + 2] = q.z, rotations[4 * f + 3] = q.w;
    }
    animate(rotations, "VEC4", 4, static_cast<int>(j), "rotation", "LINEAR");
  }
  if (ball_node >= 0) {
    std::vector<float> position(3 * frames), scale(3 * frames);
    for (size_t f = 0; f < frames; ++f) {
      const BallFrame& b = take.ball[f];
      position[3 * f] = b.position.x, position[3 * f + 1] = b.position.y;
      position[3 * f + 2] = b.position.z;
      const float r = b.radius_m > 0.0f ? b.radius_m : 0.0f;
      scale[3 * f] = scale[3 * f + 1] = scale[3 * f + 2] = r;
    }
    animate(position, "VEC3", 3, ball_node, "translation", "LINEAR");
    animate(scale, "VEC3", 3, ball_node, "scale", "STEP");
  }
  return "[{\"name\":" + quoted(take.name) + ",\"samplers\":" + join(samplers) +
         ",\"channels\":" + join(channels) + "}]";
}

}  // namespace

std::string gltf_document(const Take& take) {
  Buffer buffer;
  int ball_node = -1;
  const std::vector<Node> nodes = scene_nodes(take, ball_node);
  const std::string meshes = meshes_json(buffer);
  const std::string animations = animation_json(take, ball_node, buffer);
  std::string roots = "[0";
  if (ball_node >= 0) roots += "," + std::to_string(ball_node);
  roots += "]";
  std::ostringstream doc;
  doc << "{\"asset\":{\"version\":\"2.0\",\"generator\":\"Flinch sample_files\"},\"scene\":0,"
      << "\"scenes\":[{\"name\":" << quoted(take.name) << ",\"nodes\":" << roots << "}],"
      << "\"nodes\":" << nodes_json(nodes) << ",\"meshes\":" << meshes
      << ",\"materials\":" << materials_json() << ",\"animations\":" << animations << ","
      << buffer.json() << "}\n";
  return doc.str();
}

}  // namespace sample_files
