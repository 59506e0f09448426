// SPDX-License-Identifier: MIT
// glTF 2.0 and BVH writers. The glTF is built as JSON (nlohmann) over one binary buffer that is
// embedded as base64; the BVH is plain text. Both validate the whole motion before formatting
// anything, so a bad frame is reported and no file is written.
#include "editor_tools/lib/export/motion_export.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <string_view>
#include <utility>
#include <vector>

#include "editor_tools/lib/common/file_io.h"

namespace flinch::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Mat3d = Eigen::Matrix3d;
using Quatd = Eigen::Quaterniond;

constexpr float kMaxFrameRate = 1000.0f;
constexpr float kUnitTolerance = 1e-3f;  // as RawSkeleton / RawClip accept
constexpr double kPi = std::numbers::pi;

Error invalid(const std::string& what) { return make_error(ErrorCode::kInvalidArgument, what); }

std::string joint_label(const Skeleton& skeleton, int joint) {
  return "joint " + std::to_string(joint) + " '" + std::string(skeleton.name(joint)) + "'";
}

std::string ball_name(const ExportedMotion& motion, size_t track) {
  const std::string& given = motion.balls[track].name;
  if (!given.empty()) return given;
  return track == 0 ? "ball" : "ball_" + std::to_string(track + 1);
}

// --- validation -------------------------------------------------------------------------------

Status validate_pose(const Skeleton& skeleton, const Pose& pose, size_t frame) {
  const std::string where = "pose " + std::to_string(frame);
  if (pose.joint_count() != skeleton.joint_count()) {
    return invalid(where + " has " + std::to_string(pose.joint_count()) +
                   " joint rotations but the skeleton has " +
                   std::to_string(skeleton.joint_count()) + " joints");
  }
  if (!is_finite(pose.root_translation)) {
    return invalid(where + ": the root translation is not finite");
  }
  for (int j = 0; j < pose.joint_count(); ++j) {
    const Quat& q = pose.rotations[static_cast<size_t>(j)];
    const std::string at = where + ", " + joint_label(skeleton, j) + ": the rotation ";
    if (!is_finite(q)) return invalid(at + "is not finite");
    if (std::abs(q.norm() - 1.0f) > kUnitTolerance) {
      return invalid(at + "is not unit length (norm " + std::to_string(q.norm()) + ")");
    }
  }
  return Status::success();
}

Status validate_ball(const ExportedMotion& motion, size_t track, std::set<std::string>& names) {
  const std::string name = ball_name(motion, track);
  const std::string where = "ball track " + std::to_string(track) + " '" + name + "'";
  const std::span<const PoseMarker> frames = motion.balls[track].frames;
  if (frames.size() != motion.poses.size()) {
    return invalid(where + " has " + std::to_string(frames.size()) + " markers for " +
                   std::to_string(motion.poses.size()) + " poses");
  }
  if (!names.insert(name).second) {
    return invalid(where + ": the name is already a joint's or another ball's");
  }
  for (size_t f = 0; f < frames.size(); ++f) {
    if (!is_finite(frames[f].position) || !std::isfinite(frames[f].radius_m)) {
      return invalid(where + ", frame " + std::to_string(f) + ": position or radius not finite");
    }
  }
  return Status::success();
}

// --- small helpers ----------------------------------------------------------------------------

/// Lower-case extension check, so "walk.GLTF" is accepted.
Status check_extension(const fs::path& path, std::string_view wanted) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == wanted) return Status::success();
  return invalid(path.string() + ": expected a file name ending in '" + std::string(wanted) + "'");
}

std::string base64(std::span<const unsigned char> bytes) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t left = std::min<size_t>(3, bytes.size() - i);
    uint32_t chunk = static_cast<uint32_t>(bytes[i]) << 16;
    if (left > 1) chunk |= static_cast<uint32_t>(bytes[i + 1]) << 8;
    if (left > 2) chunk |= static_cast<uint32_t>(bytes[i + 2]);
    for (size_t k = 0; k < 4; ++k) {
      out += k <= left ? kDigits[(chunk >> (18 - 6 * k)) & 63u] : '=';
    }
  }
  return out;
}

json vec_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json quat_json(const Quat& q) { return json::array({q.x(), q.y(), q.z(), q.w()}); }  // xyzw

/// Rest (bind pose) model-space transforms: which side a bone is on, where leaves point.
std::vector<Transform> rest_model(const Skeleton& skeleton) {
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  local_to_model(skeleton, bind_pose(skeleton), model);
  return model;
}

std::vector<std::vector<int>> children_of(const Skeleton& skeleton) {
  std::vector<std::vector<int>> children(static_cast<size_t>(skeleton.joint_count()));
  for (int j = 1; j < skeleton.joint_count(); ++j) {
    children[static_cast<size_t>(skeleton.parent(j))].push_back(j);
  }
  return children;
}

/// Direction a leaf's End Site or head mesh extends, in the leaf's own frame: along the bone
/// that leads to it, so that at rest it continues the limb.
Vec3 leaf_direction(const Skeleton& skeleton, int leaf) {
  const Transform& bind = skeleton.bind_local(leaf);
  const float length = bind.translation.norm();
  if (leaf == 0 || length < 1e-6f) return kUp;
  return bind.rotation.conjugate() * (bind.translation / length);
}

// --- glTF buffer ------------------------------------------------------------------------------

constexpr int kFloat = 5126;          // componentType FLOAT
constexpr int kUnsignedShort = 5123;  // componentType UNSIGNED_SHORT
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

/// The one binary buffer with its bufferViews and accessors: each accessor gets its own view,
/// starting on a 4-byte boundary, so no accessor needs a byteOffset or a byteStride.
class GltfBuffer {
 public:
  /// `values` as an accessor of `type` ("SCALAR", "VEC3", "VEC4") with `components` floats
  /// each; min/max are written when asked (POSITION and animation inputs require them).
  int add_floats(std::span<const float> values, const char* type, int components, bool bounds,
                 std::optional<int> target = std::nullopt) {
    json accessor = {{"bufferView", add_view(values.data(), values.size_bytes(), target)},
                     {"componentType", kFloat},
                     {"count", values.size() / static_cast<size_t>(components)},
                     {"type", type}};
    if (bounds) add_bounds(accessor, values, components);
    accessors_.push_back(std::move(accessor));
    return static_cast<int>(accessors_.size()) - 1;
  }

  int add_indices(std::span<const uint16_t> indices) {
    accessors_.push_back(
        {{"bufferView", add_view(indices.data(), indices.size_bytes(), kElementArrayBuffer)},
         {"componentType", kUnsignedShort},
         {"count", indices.size()},
         {"type", "SCALAR"}});
    return static_cast<int>(accessors_.size()) - 1;
  }

  /// Fills the document's accessors, bufferViews and buffers.
  void store(json& doc) const {
    doc["accessors"] = accessors_;
    doc["bufferViews"] = views_;
    doc["buffers"] =
        json::array({{{"byteLength", bytes_.size()},
                      {"uri", "data:application/octet-stream;base64," + base64(bytes_)}}});
  }

 private:
  int add_view(const void* data, size_t size, std::optional<int> target) {
    bytes_.resize((bytes_.size() + 3) / 4 * 4, 0);  // glTF wants 4-byte aligned views
    const size_t offset = bytes_.size();
    bytes_.resize(offset + size);
    if (size > 0) std::memcpy(bytes_.data() + offset, data, size);
    json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
    if (target) view["target"] = *target;
    views_.push_back(std::move(view));
    return static_cast<int>(views_.size()) - 1;
  }

  static void add_bounds(json& accessor, std::span<const float> values, int components) {
    const size_t n = static_cast<size_t>(components);
    std::vector<float> lo(n, std::numeric_limits<float>::infinity());
    std::vector<float> hi(n, -std::numeric_limits<float>::infinity());
    for (size_t i = 0; i < values.size(); ++i) {
      lo[i % n] = std::min(lo[i % n], values[i]);
      hi[i % n] = std::max(hi[i % n], values[i]);
    }
    accessor["min"] = lo;
    accessor["max"] = hi;
  }

  std::vector<unsigned char> bytes_;
  json views_ = json::array();
  json accessors_ = json::array();
};

// --- glTF meshes ------------------------------------------------------------------------------

struct MeshData {
  std::vector<float> positions;
  std::vector<float> normals;
  std::vector<uint16_t> indices;

  uint16_t add_vertex(const Vec3& p, const Vec3& n) {
    const auto index = static_cast<uint16_t>(positions.size() / 3);
    positions.insert(positions.end(), {p.x(), p.y(), p.z()});
    normals.insert(normals.end(), {n.x(), n.y(), n.z()});
    return index;
  }
};

/// A box from y = 0 to y = 1, 1 wide in x and z: scaled to (width, length, width) it spans a
/// bone from its joint along +Y. Flat normals (4 vertices a face), counter-clockwise outside.
MeshData unit_box() {
  MeshData mesh;
  const Vec3 centre(0.0f, 0.5f, 0.0f);
  const std::array<Vec3, 6> normals = {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                                       -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};
  for (const Vec3& n : normals) {
    const Vec3 u = n.unitOrthogonal();
    const Vec3 v = n.cross(u);  // u × v = n, so (-,-) (+,-) (+,+) (-,+) runs counter-clockwise
    const Vec3 face = centre + 0.5f * n;
    const uint16_t a = mesh.add_vertex(face - 0.5f * u - 0.5f * v, n);
    const uint16_t b = mesh.add_vertex(face + 0.5f * u - 0.5f * v, n);
    const uint16_t c = mesh.add_vertex(face + 0.5f * u + 0.5f * v, n);
    const uint16_t d = mesh.add_vertex(face - 0.5f * u + 0.5f * v, n);
    mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
  }
  return mesh;
}

/// A UV sphere of radius 1 about the origin, counter-clockwise outside, without the degenerate
/// triangles at the poles.
MeshData unit_sphere(int segments, int rings) {
  MeshData mesh;
  for (int r = 0; r <= rings; ++r) {
    const double theta = kPi * r / rings;
    for (int s = 0; s <= segments; ++s) {
      const double phi = 2.0 * kPi * s / segments;
      const Vec3 p(static_cast<float>(std::sin(theta) * std::cos(phi)),
                   static_cast<float>(std::cos(theta)),
                   static_cast<float>(std::sin(theta) * std::sin(phi)));
      mesh.add_vertex(p, p);
    }
  }
  const auto at = [segments](int r, int s) {
    return static_cast<uint16_t>(r * (segments + 1) + s);
  };
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const uint16_t a = at(r, s), b = at(r + 1, s), c = at(r + 1, s + 1), d = at(r, s + 1);
      if (r + 1 < rings) mesh.indices.insert(mesh.indices.end(), {a, c, b});
      if (r > 0) mesh.indices.insert(mesh.indices.end(), {a, d, c});
    }
  }
  return mesh;
}

/// Sides of the figure, in material order.
enum Side { kLeftSide, kRightSide, kCentre, kSideCount };

Side side_of(const Vec3& rest_position) {
  if (rest_position.x() > 1e-3f) return kLeftSide;  // the character's left is +X
  if (rest_position.x() < -1e-3f) return kRightSide;
  return kCentre;
}

json materials_json() {
  // The filmstrip colours (render/filmstrip.h), so a bone reads the same in both.
  const std::array<std::pair<const char*, std::array<float, 3>>, 4> colours = {{
      {"left", {0.16f, 0.38f, 0.85f}},
      {"right", {0.85f, 0.20f, 0.18f}},
      {"centre", {0.25f, 0.25f, 0.27f}},
      {"ball", {0.55f, 0.25f, 0.75f}},
  }};
  json materials = json::array();
  for (const auto& [name, rgb] : colours) {
    materials.push_back({{"name", name},
                         {"pbrMetallicRoughness",
                          {{"baseColorFactor", {rgb[0], rgb[1], rgb[2], 1.0f}},
                           {"metallicFactor", 0.0f},
                           {"roughnessFactor", 0.8f}}}});
  }
  return materials;
}

/// Mesh indices in the document: a box per side, a sphere per side, then the ball.
int box_mesh(Side side) { return side; }
int sphere_mesh(Side side) { return kSideCount + side; }
constexpr int kBallMesh = 2 * kSideCount;

json meshes_json(GltfBuffer& buffer) {
  static constexpr std::array<const char*, kSideCount + 1> kMaterialNames = {"left", "right",
                                                                             "centre", "ball"};
  json meshes = json::array();
  // One mesh per shape and material, all of a shape sharing its accessors.
  const auto add_shape = [&](const MeshData& data, const std::string& shape, int materials) {
    const int position = buffer.add_floats(data.positions, "VEC3", 3, true, kArrayBuffer);
    const int normal = buffer.add_floats(data.normals, "VEC3", 3, false, kArrayBuffer);
    const int indices = buffer.add_indices(data.indices);
    for (int m = 0; m < materials; ++m) {
      json primitive = {{"attributes", {{"POSITION", position}, {"NORMAL", normal}}},
                        {"indices", indices},
                        {"material", m}};
      meshes.push_back({{"name", shape + "_" + kMaterialNames[static_cast<size_t>(m)]},
                        {"primitives", json::array({primitive})}});
    }
  };
  add_shape(unit_box(), "box", kSideCount);
  add_shape(unit_sphere(16, 10), "sphere", kSideCount + 1);  // the last is kBallMesh
  return meshes;
}

// --- glTF nodes -------------------------------------------------------------------------------

/// A bone's box is this share of its length wide, within limits: thin bones stay visible and
/// long ones do not become slabs.
float bone_width(float length) { return std::clamp(0.18f * length, 0.03f, 0.07f); }

/// The nodes of the document: joints first (node index = joint index), then their meshes, then
/// the balls.
class GltfNodes {
 public:
  explicit GltfNodes(const ExportedMotion& motion)
      : motion_(motion),
        skeleton_(*motion.skeleton),
        rest_(rest_model(skeleton_)),
        children_(children_of(skeleton_)),
        nodes_(json::array()) {}

  /// All nodes; `roots` receives the scene's root nodes: the root joint, then one per ball.
  json build(std::vector<int>& roots) {
    for (int j = 0; j < skeleton_.joint_count(); ++j) add_joint(j);
    for (int j = 0; j < skeleton_.joint_count(); ++j) add_joint_meshes(j);
    roots.push_back(0);
    for (size_t b = 0; b < motion_.balls.size(); ++b) roots.push_back(add_ball(b));
    return std::move(nodes_);
  }

 private:
  void add_joint(int j) {
    const Transform& bind = skeleton_.bind_local(j);
    json node = {{"name", std::string(skeleton_.name(j))},
                 {"translation", vec_json(bind.translation)},
                 {"rotation", quat_json(bind.rotation.normalized())}};
    for (int child : children_[static_cast<size_t>(j)]) node["children"].push_back(child);
    nodes_.push_back(std::move(node));
  }

  int add_child(int parent, json node) {
    nodes_.push_back(std::move(node));
    const int index = static_cast<int>(nodes_.size()) - 1;
    nodes_[static_cast<size_t>(parent)]["children"].push_back(index);
    return index;
  }

  void add_joint_meshes(int j) {
    const std::string name(skeleton_.name(j));
    for (int child : children_[static_cast<size_t>(j)]) {
      // The child's offset is in j's frame, the frame a child node of j lives in.
      const Vec3 offset = skeleton_.bind_local(child).translation;
      const float length = offset.norm();
      if (length < 1e-4f) continue;  // coincident joints: nothing to draw
      const Side side = side_of(rest_[static_cast<size_t>(child)].translation);
      add_child(j, {{"name", name + "_bone_" + std::string(skeleton_.name(child))},
                    {"mesh", box_mesh(side)},
                    {"rotation", quat_json(rotation_between(kUp, offset / length))},
                    {"scale", {bone_width(length), length, bone_width(length)}}});
    }
    if (!children_[static_cast<size_t>(j)].empty()) return;
    // A leaf gets a knob; one that points up at rest is a head and gets a head-sized one, so the
    // figure reads at a glance.
    const Vec3 along = leaf_direction(skeleton_, j);
    const Vec3 along_model = rest_[static_cast<size_t>(j)].rotation * along;
    const bool head = along_model.dot(kUp) > std::cos(static_cast<float>(kPi) / 4.0f);
    const float radius = head ? 0.1f : 0.035f;
    const Side side = side_of(rest_[static_cast<size_t>(j)].translation);
    add_child(j, {{"name", name + "_end"},
                  {"mesh", sphere_mesh(side)},
                  {"translation", vec_json(head ? Vec3(0.8f * radius * along) : Vec3::Zero())},
                  {"scale", {radius, radius, radius}}});
  }

  int add_ball(size_t track) {
    const PoseMarker& first = motion_.balls[track].frames[0];
    const float scale = first.radius_m > 0.0f ? first.radius_m : 0.0f;
    nodes_.push_back({{"name", ball_name(motion_, track)},
                      {"mesh", kBallMesh},
                      {"translation", vec_json(first.position)},
                      {"scale", {scale, scale, scale}}});
    return static_cast<int>(nodes_.size()) - 1;
  }

  const ExportedMotion& motion_;
  const Skeleton& skeleton_;
  std::vector<Transform> rest_;
  std::vector<std::vector<int>> children_;
  json nodes_;
};

// --- glTF animation ---------------------------------------------------------------------------

class GltfAnimation {
 public:
  GltfAnimation(GltfBuffer& buffer, int input) : buffer_(buffer), input_(input) {}

  void add(int node, const char* path, std::span<const float> values, int components,
           const char* interpolation = "LINEAR") {
    const char* type = components == 4 ? "VEC4" : "VEC3";
    const int output = buffer_.add_floats(values, type, components, false);
    samplers_.push_back({{"input", input_}, {"output", output}, {"interpolation", interpolation}});
    channels_.push_back({{"sampler", static_cast<int>(samplers_.size()) - 1},
                         {"target", {{"node", node}, {"path", path}}}});
  }

  json to_json(const std::string& name) const {
    return {{"name", name}, {"samplers", samplers_}, {"channels", channels_}};
  }

 private:
  GltfBuffer& buffer_;
  int input_;
  json samplers_ = json::array();
  json channels_ = json::array();
};

void add_joint_channels(const ExportedMotion& motion, GltfAnimation& animation) {
  std::vector<float> root;
  for (const Pose& pose : motion.poses) {
    root.insert(root.end(),
                {pose.root_translation.x(), pose.root_translation.y(), pose.root_translation.z()});
  }
  animation.add(0, "translation", root, 3);
  for (int j = 0; j < motion.skeleton->joint_count(); ++j) {
    std::vector<float> rotations;
    Quat previous = Quat::Identity();
    // As in BVH, the pose rotation is the whole local rotation: it replaces the node's rest
    // (bind) rotation, exactly as local_to_model() does.
    for (const Pose& pose : motion.poses) {
      // Same hemisphere as the previous key: viewers that slerp without taking the short way
      // would otherwise spin the joint the long way round between two frames.
      const Quat q = same_hemisphere(pose.rotations[static_cast<size_t>(j)].normalized(), previous);
      rotations.insert(rotations.end(), {q.x(), q.y(), q.z(), q.w()});
      previous = q;
    }
    animation.add(j, "rotation", rotations, 4);
  }
}

void add_ball_channels(const ExportedMotion& motion, int node, size_t track,
                       GltfAnimation& animation) {
  std::vector<float> positions, scales;
  for (const PoseMarker& marker : motion.balls[track].frames) {
    positions.insert(positions.end(),
                     {marker.position.x(), marker.position.y(), marker.position.z()});
    const float s = marker.radius_m > 0.0f ? marker.radius_m : 0.0f;
    scales.insert(scales.end(), {s, s, s});
  }
  animation.add(node, "translation", positions, 3);
  // STEP: the ball appears and vanishes on a frame, it does not grow in over one.
  animation.add(node, "scale", scales, 3, "STEP");
}

std::vector<float> key_times(const ExportedMotion& motion) {
  std::vector<float> times(motion.poses.size());
  for (size_t i = 0; i < times.size(); ++i) {
    times[i] = static_cast<float>(static_cast<double>(i) / static_cast<double>(motion.frame_rate));
  }
  return times;
}

// --- BVH --------------------------------------------------------------------------------------

/// Fixed-point text with 6 decimals (1 µm, 1e-6°), independent of the C locale.
std::string fixed(double value) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value,
                                    std::chars_format::fixed, 6);
  return std::string(buffer.data(), result.ptr);
}

std::string offset_line(const Vec3& offset, size_t depth) {
  return std::string(depth, '\t') + "OFFSET " + fixed(offset.x()) + " " + fixed(offset.y()) + " " +
         fixed(offset.z()) + "\n";
}

/// End Site length: a share of the bone that leads to the leaf, so Blender draws a bone there.
Vec3 end_site(const Skeleton& skeleton, int leaf) {
  const float bone = leaf == 0 ? 0.1f : skeleton.bind_local(leaf).translation.norm();
  return std::clamp(0.5f * bone, 0.03f, 0.15f) * leaf_direction(skeleton, leaf);
}

void open_bvh_joint(const Skeleton& skeleton, int j, size_t depth, std::string& out) {
  const std::string tabs(depth, '\t');
  out += tabs + (j == 0 ? "ROOT " : "JOINT ") + std::string(skeleton.name(j)) + "\n" + tabs + "{\n";
  // The root's OFFSET is zero: see bvh_document() in the header.
  out += offset_line(j == 0 ? Vec3::Zero() : skeleton.bind_local(j).translation, depth + 1);
  out += tabs + '\t' +
         (j == 0 ? "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                 : "CHANNELS 3 Zrotation Xrotation Yrotation\n");
}

/// HIERARCHY, depth first, without recursion (a long chain must not overflow the stack).
/// Returns the joints in file order, the order of the MOTION values.
std::vector<int> write_hierarchy(const Skeleton& skeleton, std::string& out) {
  const std::vector<std::vector<int>> children = children_of(skeleton);
  std::vector<int> order{0};
  std::vector<std::pair<int, size_t>> stack{{0, 0}};  // joint, next child
  out += "HIERARCHY\n";
  open_bvh_joint(skeleton, 0, 0, out);
  while (!stack.empty()) {
    auto& [joint, next] = stack.back();
    const std::vector<int>& kids = children[static_cast<size_t>(joint)];
    const size_t depth = stack.size();
    if (next < kids.size()) {
      const int child = kids[next++];
      open_bvh_joint(skeleton, child, depth, out);
      order.push_back(child);
      stack.emplace_back(child, 0);
      continue;
    }
    const std::string tabs(depth, '\t');
    if (kids.empty()) {
      out += tabs + "End Site\n" + tabs + "{\n" +
             offset_line(end_site(skeleton, joint), depth + 1) + tabs + "}\n";
    }
    out += std::string(depth - 1, '\t') + "}\n";
    stack.pop_back();
  }
  return order;
}

void write_motion(const ExportedMotion& motion, std::span<const int> order, std::string& out) {
  const double frame_time = 1.0 / static_cast<double>(motion.frame_rate);
  std::array<char, 64> buffer{};
  const auto printed = std::to_chars(buffer.data(), buffer.data() + buffer.size(), frame_time,
                                     std::chars_format::fixed, 9);
  // Appended piece by piece: GCC 12 raises a false -Wrestrict on "literal" + std::string&& here.
  out += "MOTION\nFrames: ";
  out += std::to_string(motion.poses.size());
  out += "\nFrame Time: ";
  out.append(buffer.data(), printed.ptr);
  out += '\n';
  std::vector<EulerZxy> previous(order.size());
  for (size_t f = 0; f < motion.poses.size(); ++f) {
    const Pose& pose = motion.poses[f];
    out += fixed(pose.root_translation.x());
    for (const float v : {pose.root_translation.y(), pose.root_translation.z()}) {
      out += ' ';
      out += fixed(v);
    }
    // The pose's rotations are whole local rotations (local_to_model() uses them in place of
    // the bind rotation, which bind_pose() copies in), so they go out as they are: a BVH channel
    // rotates the OFFSET frame, which has no rest rotation to take out.
    for (const int j : order) {
      EulerZxy& e = previous[static_cast<size_t>(j)];
      e = euler_zxy_degrees(pose.rotations[static_cast<size_t>(j)], f > 0 ? &e : nullptr);
      for (const double v : {e.z_deg, e.x_deg, e.y_deg}) {
        out += ' ';
        out += fixed(v);
      }
    }
    out += '\n';
  }
}

// --- Euler angles -----------------------------------------------------------------------------

Mat3d about(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

struct Radians {
  double z = 0.0, x = 0.0, y = 0.0;
};

/// R = Rz(z) Rx(x) Ry(y) gives R(2,1) = sin x, R(0,1) = -sin z cos x, R(1,1) = cos z cos x.
/// x comes from atan2 (not asin, which loses precision next to ±1); y is solved from the
/// rotation left once z and x are taken out, so whatever z is chosen, the three reproduce R.
Radians decompose_zxy(const Mat3d& r, double z_hint) {
  const double cos_x = std::hypot(r(0, 1), r(1, 1));
  Radians a;
  a.x = std::atan2(r(2, 1), cos_x);
  // Below this (x within 6e-5° of ±90°) z is lost in the float input's rounding: only z ± y is
  // defined. Taking the hint there costs at most |z - z_hint| · cos_x <= π · 1e-6 rad (2e-4°).
  a.z = cos_x > 1e-6 ? std::atan2(-r(0, 1), r(1, 1)) : z_hint;
  const Mat3d rest =
      (about(Eigen::Vector3d::UnitZ(), a.z) * about(Eigen::Vector3d::UnitX(), a.x)).transpose() * r;
  a.y = std::atan2(rest(0, 2), rest(0, 0));
  return a;
}

/// angle + k · 2π nearest to reference.
double nearest_turn(double angle, double reference) {
  return angle + 2.0 * kPi * std::round((reference - angle) / (2.0 * kPi));
}

/// Of the two solution branches, (z, x, y) and (z + π, π - x, y + π), each unwrapped by whole
/// turns, the one nearest to `previous`.
Radians continue_from(const Radians& a, const Radians& previous) {
  const std::array<Radians, 2> branches = {a, Radians{a.z + kPi, kPi - a.x, a.y + kPi}};
  Radians best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const Radians& b : branches) {
    const Radians u{nearest_turn(b.z, previous.z), nearest_turn(b.x, previous.x),
                    nearest_turn(b.y, previous.y)};
    const double cost = std::pow(u.z - previous.z, 2) + std::pow(u.x - previous.x, 2) +
                        std::pow(u.y - previous.y, 2);
    if (cost < best_cost) {
      best = u;
      best_cost = cost;
    }
  }
  return best;
}

}  // namespace

EulerZxy euler_zxy_degrees(const Quat& q, const EulerZxy* previous) {
  constexpr double kDeg = 180.0 / kPi;
  const Mat3d r = q.cast<double>().normalized().toRotationMatrix();
  Radians a;
  if (previous == nullptr) {
    a = decompose_zxy(r, 0.0);
  } else {
    const Radians before{previous->z_deg / kDeg, previous->x_deg / kDeg, previous->y_deg / kDeg};
    a = continue_from(decompose_zxy(r, before.z), before);
  }
  return {a.z * kDeg, a.x * kDeg, a.y * kDeg};
}

Status ExportedMotion::validate() const {
  if (skeleton == nullptr) return invalid("the motion has no skeleton");
  if (!std::isfinite(frame_rate) || frame_rate <= 0.0f || frame_rate > kMaxFrameRate) {
    return invalid("frame rate " + std::to_string(frame_rate) + " is not in (0, 1000] frames/s");
  }
  if (poses.empty()) return invalid("the motion has no poses");
  for (size_t f = 0; f < poses.size(); ++f) {
    if (Status s = validate_pose(*skeleton, poses[f], f); !s) return s;
  }
  std::set<std::string> names;
  for (int j = 0; j < skeleton->joint_count(); ++j) names.emplace(skeleton->name(j));
  for (size_t b = 0; b < balls.size(); ++b) {
    if (Status s = validate_ball(*this, b, names); !s) return s;
  }
  return Status::success();
}

Result<std::string> gltf_document(const ExportedMotion& motion) {
  if (Status s = motion.validate(); !s) return s.error();
  const std::string name = motion.name.empty() ? "motion" : motion.name;
  GltfBuffer buffer;
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "Flinch motion_export"}}}, {"scene", 0}};
  doc["materials"] = materials_json();
  doc["meshes"] = meshes_json(buffer);
  std::vector<int> roots;
  doc["nodes"] = GltfNodes(motion).build(roots);
  doc["scenes"] = json::array({{{"name", name}, {"nodes", roots}}});

  const std::vector<float> times = key_times(motion);
  GltfAnimation animation(buffer, buffer.add_floats(times, "SCALAR", 1, true));
  add_joint_channels(motion, animation);
  for (size_t b = 0; b < motion.balls.size(); ++b) {
    add_ball_channels(motion, roots[b + 1], b, animation);
  }
  doc["animations"] = json::array({animation.to_json(name)});
  buffer.store(doc);
  return doc.dump(1, '\t');
}

Status write_gltf(const ExportedMotion& motion, const std::filesystem::path& gltf) {
  if (Status s = check_extension(gltf, ".gltf"); !s) return s;
  Result<std::string> text = gltf_document(motion);
  if (!text) return text.error();
  return write_file_text(gltf, *text);
}

Result<std::string> bvh_document(const ExportedMotion& motion) {
  if (Status s = motion.validate(); !s) return s.error();
  const Skeleton& skeleton = *motion.skeleton;
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const std::string_view name = skeleton.name(j);
    if (std::any_of(name.begin(), name.end(),
                    [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; })) {
      return invalid(joint_label(skeleton, j) + ": a BVH joint name cannot hold white space");
    }
  }
  std::string out;
  const std::vector<int> order = write_hierarchy(skeleton, out);
  write_motion(motion, order, out);
  return out;
}

Status write_bvh(const ExportedMotion& motion, const std::filesystem::path& bvh) {
  if (Status s = check_extension(bvh, ".bvh"); !s) return s;
  Result<std::string> text = bvh_document(motion);
  if (!text) return text.error();
  return write_file_text(bvh, *text);
}

}  // namespace flinch::tools
