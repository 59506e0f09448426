// SPDX-License-Identifier: MIT
#include "common/gltf_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <utility>

#include "common/base64.h"

namespace sample_files {
namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr uint32_t kJsonChunk = 0x4E4F534A;  // "JSON"
constexpr uint32_t kBinChunk = 0x004E4942;   // "BIN\0"
constexpr size_t kGlbHeader = 12, kChunkHeader = 8;
constexpr int kFloat = 5126;
constexpr float kScaleTolerance = 1e-3f;

uint32_t read_u32(const unsigned char* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}

void append_u32(std::string& out, uint32_t v) {
  for (int shift = 0; shift < 32; shift += 8) out += static_cast<char>(v >> shift & 0xFFu);
}

std::string member_name(const std::string& where, std::string_view key) {
  return where + "." + std::string(key);
}

/// A member that is a whole number in [0, 2^53) into `out`; when missing, `fallback` if there is
/// one, else an error.
std::string count_member(const JsonValue& object, std::string_view key, const std::string& where,
                         size_t& out, std::optional<size_t> fallback = std::nullopt) {
  const JsonValue* v = object.find(key);
  if (v == nullptr) {
    if (fallback) return out = *fallback, std::string();
    return member_name(where, key) + " is missing";
  }
  const double n = v->is_number() ? v->number() : -1.0;
  if (!(n >= 0.0 && n < 9007199254740992.0 && n == std::floor(n))) {
    return member_name(where, key) + " is not a whole number >= 0";
  }
  out = static_cast<size_t>(n);
  return {};
}

/// The top-level array `key` (an empty one when missing), or an error if it is not an array.
const JsonValue* top_array(const GltfModel& model, std::string_view key, std::string& error) {
  static const JsonValue kEmpty = JsonValue::array();
  const JsonValue* v = model.json.find(key);
  if (v == nullptr) return &kEmpty;
  if (!v->is_array()) error = std::string(key) + " is not an array";
  return v->is_array() ? v : nullptr;
}

/// Element `index` of top-level array `key`, which must be an object.
const JsonValue* element(const GltfModel& model, std::string_view key, size_t index,
                         std::string& error) {
  const JsonValue* list = top_array(model, key, error);
  if (list == nullptr) return nullptr;
  const std::string where = std::string(key) + "[" + std::to_string(index) + "]";
  if (index >= list->size()) {
    error = where + " does not exist (" + std::to_string(list->size()) + " in the file)";
    return nullptr;
  }
  if (!(*list)[index].is_object()) {
    error = where + " is not an object";
    return nullptr;
  }
  return &(*list)[index];
}

/// `components` finite numbers of array member `key` into `out`, or `fallback` when missing.
std::string number_array(const JsonValue& object, std::string_view key, const std::string& where,
                         size_t components, const std::vector<float>& fallback,
                         std::vector<float>& out) {
  const JsonValue* v = object.find(key);
  if (v == nullptr) return out = fallback, std::string();
  if (!v->is_array() || v->size() != components) {
    return member_name(where, key) + " is not an array of " + std::to_string(components);
  }
  out.clear();
  for (const JsonValue& n : v->items()) {
    if (!n.is_number() || !std::isfinite(n.number())) {
      return member_name(where, key) + " holds something other than a finite number";
    }
    out.push_back(static_cast<float>(n.number()));
  }
  return {};
}

/// The rotation of an orthonormal, right-handed 3 × 3 matrix given as columns.
Quat quat_from_columns(const Vec3& x, const Vec3& y, const Vec3& z) {
  const float trace = x.x + y.y + z.z;
  Quat q;
  if (trace > 0.0f) {
    const float s = 2.0f * std::sqrt(1.0f + trace);
    q = {(y.z - z.y) / s, (z.x - x.z) / s, (x.y - y.x) / s, 0.25f * s};
  } else if (x.x > y.y && x.x > z.z) {
    const float s = 2.0f * std::sqrt(1.0f + x.x - y.y - z.z);
    q = {0.25f * s, (y.x + x.y) / s, (z.x + x.z) / s, (y.z - z.y) / s};
  } else if (y.y > z.z) {
    const float s = 2.0f * std::sqrt(1.0f + y.y - x.x - z.z);
    q = {(y.x + x.y) / s, 0.25f * s, (z.y + y.z) / s, (z.x - x.z) / s};
  } else {
    const float s = 2.0f * std::sqrt(1.0f + z.z - x.x - y.y);
    q = {(z.x + x.z) / s, (z.y + y.z) / s, 0.25f * s, (x.y - y.x) / s};
  }
  return normalized(q);
}

/// A node's "matrix" (column-major) as a rotation, translation and scale; only rotation with a
/// positive scale per axis (no shear, no mirror) is accepted.
std::string matrix_rest(const std::vector<float>& m, const std::string& where, Rigid& local,
                        Vec3& scale) {
  if (m[3] != 0.0f || m[7] != 0.0f || m[11] != 0.0f || m[15] != 1.0f) {
    return where + ".matrix is not an affine transform (last row not 0 0 0 1)";
  }
  Vec3 x{m[0], m[1], m[2]}, y{m[4], m[5], m[6]}, z{m[8], m[9], m[10]};
  scale = {length(x), length(y), length(z)};
  if (!(scale.x > 1e-6f && scale.y > 1e-6f && scale.z > 1e-6f)) {
    return where + ".matrix has a zero scale";
  }
  x = (1.0f / scale.x) * x, y = (1.0f / scale.y) * y, z = (1.0f / scale.z) * z;
  const float shear = std::abs(dot(x, y)) + std::abs(dot(y, z)) + std::abs(dot(z, x));
  if (shear > 1e-3f || dot(cross(x, y), z) < 0.0f) {
    return where + ".matrix shears or mirrors (only rotation, translation and scale are read)";
  }
  local = {quat_from_columns(x, y, z), {m[12], m[13], m[14]}};
  return {};
}

std::string trs_rest(const JsonValue& node, const std::string& where, Rigid& local, Vec3& scale) {
  std::vector<float> t, r, s;
  if (std::string e = number_array(node, "translation", where, 3, {0, 0, 0}, t); !e.empty()) {
    return e;
  }
  if (std::string e = number_array(node, "rotation", where, 4, {0, 0, 0, 1}, r); !e.empty()) {
    return e;
  }
  if (std::string e = number_array(node, "scale", where, 3, {1, 1, 1}, s); !e.empty()) return e;
  const float norm = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
  if (std::abs(norm - 1.0f) > 1e-3f) return where + ".rotation is not a unit quaternion";
  local = {normalized({r[0], r[1], r[2], r[3]}), {t[0], t[1], t[2]}};
  scale = {s[0], s[1], s[2]};
  return {};
}

std::string one_node_rest(const JsonValue& node, const std::string& where, Rigid& local,
                          Vec3& scale) {
  if (node.find("matrix") == nullptr) return trs_rest(node, where, local, scale);
  std::vector<float> m;
  if (std::string e = number_array(node, "matrix", where, 16, {}, m); !e.empty()) return e;
  return matrix_rest(m, where, local, scale);
}

/// Parents from the nodes' "children": in range, each node under one parent at most, no cycle.
std::string node_parents(const JsonValue& nodes, std::vector<int>& parent) {
  parent.assign(nodes.size(), -1);
  for (size_t n = 0; n < nodes.size(); ++n) {
    const JsonValue* children = nodes[n].find("children");
    if (children == nullptr) continue;
    const std::string where = "nodes[" + std::to_string(n) + "].children";
    if (!children->is_array()) return where + " is not an array";
    for (size_t k = 0; k < children->size(); ++k) {
      const double c = (*children)[k].is_number() ? (*children)[k].number() : -1.0;
      if (!(c >= 0.0 && c < static_cast<double>(nodes.size()) && c == std::floor(c))) {
        return where + "[" + std::to_string(k) + "] is not a node index";
      }
      const size_t child = static_cast<size_t>(c);
      if (parent[child] != -1 || child == n) {
        return "nodes[" + std::to_string(child) + "] has more than one parent";
      }
      parent[child] = static_cast<int>(n);
    }
  }
  // A chain of parents longer than the node count goes round a cycle.
  for (size_t n = 0; n < nodes.size(); ++n) {
    int up = parent[n];
    for (size_t steps = 0; up >= 0; ++steps, up = parent[static_cast<size_t>(up)]) {
      if (steps > nodes.size()) return "nodes[" + std::to_string(n) + "] is in a cycle of parents";
    }
  }
  return {};
}

std::string read_buffer_uri(const std::string& uri, const std::string& where,
                            const std::filesystem::path& base_dir,
                            std::vector<unsigned char>& out) {
  if (uri.rfind("data:", 0) == 0) {
    const size_t comma = uri.find(',');
    if (comma == std::string::npos || comma < 12 || uri.compare(comma - 7, 7, ";base64") != 0) {
      return where + ".uri is a data URI that is not base64";
    }
    if (std::string e = base64_decode(std::string_view(uri).substr(comma + 1), out); !e.empty()) {
      return where + ".uri: " + e;
    }
    return {};
  }
  if (base_dir.empty()) return where + ".uri names a file, and no folder was given to find it";
  std::ifstream in(base_dir / uri, std::ios::binary);
  if (!in) return where + ".uri: cannot read " + (base_dir / uri).string();
  out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return {};
}

/// Every entry of "buffers" loaded: the GLB's BIN chunk for a first buffer without a URI.
std::string load_buffers(GltfModel& model, std::vector<unsigned char>* bin,
                         const std::filesystem::path& base_dir) {
  std::string error;
  const JsonValue* buffers = top_array(model, "buffers", error);
  if (buffers == nullptr) return error;
  model.buffers.assign(buffers->size(), {});
  for (size_t b = 0; b < buffers->size(); ++b) {
    const std::string where = "buffers[" + std::to_string(b) + "]";
    const JsonValue& buffer = (*buffers)[b];
    if (!buffer.is_object()) return where + " is not an object";
    size_t length = 0;
    if (std::string e = count_member(buffer, "byteLength", where, length); !e.empty()) return e;
    const JsonValue* uri = buffer.find("uri");
    if (uri == nullptr) {
      if (b != 0 || bin == nullptr) return where + " has no uri and is not a GLB's BIN chunk";
      model.buffers[b] = std::move(*bin);
    } else if (!uri->is_string()) {
      return where + ".uri is not a string";
    } else if (std::string e = read_buffer_uri(uri->string(), where, base_dir, model.buffers[b]);
               !e.empty()) {
      return e;
    }
    if (model.buffers[b].size() < length) {
      return where + " holds " + std::to_string(model.buffers[b].size()) +
             " bytes, fewer than its byteLength " + std::to_string(length);
    }
    model.buffers[b].resize(length);  // a GLB's BIN chunk may carry up to 3 bytes of padding
  }
  return {};
}

/// The JSON and BIN chunks of a GLB, every length checked against the bytes there are.
std::string split_glb(const std::vector<unsigned char>& bytes, std::string_view& json,
                      std::vector<unsigned char>& bin, bool& has_bin) {
  if (bytes.size() < kGlbHeader + kChunkHeader) return "GLB: shorter than its headers";
  if (read_u32(&bytes[4]) != 2)
    return "GLB: version " + std::to_string(read_u32(&bytes[4])) + ", not 2";
  const size_t total = read_u32(&bytes[8]);
  if (total > bytes.size()) {
    return "GLB: the header says " + std::to_string(total) + " bytes, the file has " +
           std::to_string(bytes.size()) + " (truncated)";
  }
  size_t at = kGlbHeader;
  has_bin = false;
  for (int chunk = 0; at + kChunkHeader <= total; ++chunk) {
    const size_t length = read_u32(&bytes[at]);
    const uint32_t type = read_u32(&bytes[at + 4]);
    if (length > total - at - kChunkHeader) {
      return "GLB: chunk " + std::to_string(chunk) + " runs past the end of the file";
    }
    const unsigned char* data = bytes.data() + at + kChunkHeader;
    if (chunk == 0 && type != kJsonChunk) return "GLB: the first chunk is not JSON";
    if (chunk == 0) json = std::string_view(reinterpret_cast<const char*>(data), length);
    if (chunk == 1 && type == kBinChunk) bin.assign(data, data + length), has_bin = true;
    at += kChunkHeader + length;
  }
  if (json.data() == nullptr) return "GLB: no JSON chunk";
  return {};
}

/// A buffer view's place: which buffer, where in it, how long; checked to lie within it.
struct ViewRange {
  size_t buffer = 0, offset = 0, length = 0;
};
std::string view_range(const GltfModel& model, const JsonValue& view, const std::string& where,
                       ViewRange& out) {
  if (!view.is_object()) return where + " is not an object";
  if (std::string e = count_member(view, "buffer", where, out.buffer); !e.empty()) return e;
  if (std::string e = count_member(view, "byteOffset", where, out.offset, 0); !e.empty()) return e;
  if (std::string e = count_member(view, "byteLength", where, out.length); !e.empty()) return e;
  if (out.buffer >= model.buffers.size()) return where + ".buffer does not exist";
  const size_t size = model.buffers[out.buffer].size();
  if (out.offset > size || out.length > size - out.offset) {
    return where + " runs past the end of buffer " + std::to_string(out.buffer);
  }
  return {};
}

/// Every buffer view within its buffer, so that merge_buffers and the readers may trust them.
std::string check_views(const GltfModel& model) {
  std::string error;
  const JsonValue* views = top_array(model, "bufferViews", error);
  if (views == nullptr) return error;
  for (size_t v = 0; v < views->size(); ++v) {
    ViewRange range;
    const std::string where = "bufferViews[" + std::to_string(v) + "]";
    if (std::string e = view_range(model, (*views)[v], where, range); !e.empty()) return e;
  }
  return {};
}

}  // namespace

std::string read_gltf(const std::vector<unsigned char>& bytes, GltfModel& out,
                      const std::filesystem::path& base_dir) {
  out = GltfModel();
  GltfModel model;  // handed out only when every check has passed
  std::string_view json_text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  std::vector<unsigned char> bin;
  bool has_bin = false;
  if (bytes.size() >= 4 && read_u32(bytes.data()) == kGlbMagic) {
    if (std::string e = split_glb(bytes, json_text, bin, has_bin); !e.empty()) return e;
  }
  // GLB pads its JSON chunk with spaces, which the JSON grammar allows around the value.
  if (std::string e = json_parse(json_text, model.json); !e.empty()) return "glTF JSON: " + e;
  if (!model.json.is_object()) return "glTF JSON: the document is not an object";
  const JsonValue* asset = model.json.find("asset");
  const JsonValue* version = asset && asset->is_object() ? asset->find("version") : nullptr;
  if (version == nullptr || !version->is_string() || version->string().rfind("2.", 0) != 0) {
    return "glTF: asset.version is not 2.x";
  }
  // The buffers, the views and the node tree are checked once here, so that callers may walk
  // them.
  NodeRest rest;
  std::string problem = load_buffers(model, has_bin ? &bin : nullptr, base_dir);
  if (problem.empty()) problem = check_views(model);
  if (problem.empty()) problem = node_rest(model, rest);
  if (!problem.empty()) return "glTF: " + problem;
  out = std::move(model);
  return {};
}

std::string read_gltf_file(const std::filesystem::path& path, GltfModel& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "cannot read " + path.string();
  const std::vector<unsigned char> bytes{std::istreambuf_iterator<char>(in),
                                         std::istreambuf_iterator<char>()};
  if (std::string e = read_gltf(bytes, out, path.parent_path()); !e.empty()) {
    return path.string() + ": " + e;
  }
  return {};
}

void merge_buffers(GltfModel& model) {
  std::vector<unsigned char> merged;
  std::vector<size_t> start(model.buffers.size());
  for (size_t b = 0; b < model.buffers.size(); ++b) {
    merged.resize((merged.size() + 3) / 4 * 4, 0);
    start[b] = merged.size();
    merged.insert(merged.end(), model.buffers[b].begin(), model.buffers[b].end());
  }
  if (JsonValue* views = model.json.find("bufferViews")) {
    for (JsonValue& view : views->items()) {
      const size_t b = static_cast<size_t>(view.find("buffer")->number());
      const JsonValue* offset = view.find("byteOffset");
      const double at = offset != nullptr ? offset->number() : 0.0;
      view.set("buffer", 0);
      view.set("byteOffset", at + static_cast<double>(start[b]));
    }
  }
  model.buffers.assign(1, std::move(merged));
  JsonValue buffer = JsonValue::object();
  buffer.set("byteLength", model.buffers[0].size());
  JsonValue list = JsonValue::array();
  list.push_back(std::move(buffer));
  model.json.set("buffers", std::move(list));
}

std::string glb_bytes(const GltfModel& model) {
  GltfModel copy = model;
  if (JsonValue* buffers = copy.json.find("buffers"); buffers && buffers->size() == 1) {
    (*buffers)[0].erase("uri");  // the BIN chunk is buffer 0
  }
  std::string json = json_serialize(copy.json);
  json.resize((json.size() + 3) / 4 * 4, ' ');
  std::vector<unsigned char> bin =
      model.buffers.empty() ? std::vector<unsigned char>() : model.buffers[0];
  bin.resize((bin.size() + 3) / 4 * 4, 0);
  std::string out;
  append_u32(out, kGlbMagic);
  append_u32(out, 2);
  append_u32(out, static_cast<uint32_t>(kGlbHeader + 2 * kChunkHeader + json.size() + bin.size()));
  append_u32(out, static_cast<uint32_t>(json.size()));
  append_u32(out, kJsonChunk);
  out += json;
  append_u32(out, static_cast<uint32_t>(bin.size()));
  append_u32(out, kBinChunk);
  out.append(reinterpret_cast<const char*>(bin.data()), bin.size());
  return out;
}

std::string gltf_text(const GltfModel& model) {
  GltfModel copy = model;
  if (JsonValue* buffers = copy.json.find("buffers"); buffers && buffers->size() == 1) {
    (*buffers)[0].set("uri",
                      "data:application/octet-stream;base64," + base64_encode(model.buffers[0]));
  }
  return json_serialize(copy.json) + "\n";
}

std::string read_floats(const GltfModel& model, size_t accessor_index, size_t components,
                        std::vector<float>& out) {
  out.clear();
  std::string error;
  const std::string where = "accessors[" + std::to_string(accessor_index) + "]";
  const JsonValue* accessor = element(model, "accessors", accessor_index, error);
  if (accessor == nullptr) return error;
  if (accessor->find("sparse") != nullptr) return where + " is sparse, which is not read";
  size_t type = 0, count = 0, view_index = 0, offset = 0;
  if (std::string e = count_member(*accessor, "componentType", where, type); !e.empty()) return e;
  if (type != kFloat) return where + " is not of FLOAT components";
  if (std::string e = count_member(*accessor, "count", where, count); !e.empty()) return e;
  if (std::string e = count_member(*accessor, "bufferView", where, view_index); !e.empty()) {
    return e;
  }
  if (std::string e = count_member(*accessor, "byteOffset", where, offset, 0); !e.empty()) {
    return e;
  }
  const JsonValue* view = element(model, "bufferViews", view_index, error);
  if (view == nullptr) return where + ": " + error;
  const std::string view_where = "bufferViews[" + std::to_string(view_index) + "]";
  ViewRange range;
  if (std::string e = view_range(model, *view, view_where, range); !e.empty()) return e;
  const size_t element_bytes = components * sizeof(float);
  size_t stride = 0;
  if (std::string e = count_member(*view, "byteStride", view_where, stride, element_bytes);
      !e.empty()) {
    return e;
  }
  const size_t view_offset = range.offset, view_length = range.length;
  const std::vector<unsigned char>& bytes = model.buffers[range.buffer];
  if (stride < element_bytes) return view_where + ".byteStride is smaller than an element";
  // Sizes below 2^53 each; the products are checked by division so they cannot wrap.
  if (count > 0 && (offset > view_length || (count - 1) > (view_length - offset) / stride ||
                    (count - 1) * stride + element_bytes > view_length - offset)) {
    return where + " runs past the end of " + view_where;
  }
  out.resize(count * components);
  for (size_t i = 0; i < count; ++i) {
    std::memcpy(&out[i * components], bytes.data() + view_offset + offset + i * stride,
                element_bytes);
  }
  return {};
}

std::string node_rest(const GltfModel& model, NodeRest& out) {
  out = NodeRest();
  std::string error;
  const JsonValue* nodes = top_array(model, "nodes", error);
  if (nodes == nullptr) return error;
  for (size_t n = 0; n < nodes->size(); ++n) {
    const std::string where = "nodes[" + std::to_string(n) + "]";
    if (!(*nodes)[n].is_object()) return where + " is not an object";
    Rigid local;
    Vec3 scale;
    if (std::string e = one_node_rest((*nodes)[n], where, local, scale); !e.empty()) return e;
    out.local.push_back(local);
    out.scale.push_back(scale);
  }
  return node_parents(*nodes, out.parent);
}

std::vector<Rigid> node_world(const NodeRest& rest) {
  std::vector<Rigid> world(rest.local.size());
  std::vector<bool> done(rest.local.size(), false);
  // Parents are not listed first in glTF: resolve each node's chain up to a resolved node.
  for (size_t n = 0; n < world.size(); ++n) {
    std::vector<size_t> chain;
    for (int at = static_cast<int>(n); at >= 0 && !done[static_cast<size_t>(at)];
         at = rest.parent[static_cast<size_t>(at)]) {
      chain.push_back(static_cast<size_t>(at));
    }
    for (size_t k = chain.size(); k-- > 0;) {
      const size_t node = chain[k];
      const int parent = rest.parent[node];
      world[node] = parent < 0 ? rest.local[node]
                               : compose(world[static_cast<size_t>(parent)], rest.local[node]);
      done[node] = true;
    }
  }
  return world;
}

namespace {

bool unit_scale(const Vec3& s) {
  return std::abs(s.x - 1.0f) <= kScaleTolerance && std::abs(s.y - 1.0f) <= kScaleTolerance &&
         std::abs(s.z - 1.0f) <= kScaleTolerance;
}

/// The skin's joint node indices, each a node of the file and listed once.
std::string skin_joints(const GltfModel& model, size_t skin, std::vector<int>& joints) {
  std::string error;
  const JsonValue* s = element(model, "skins", skin, error);
  const JsonValue* nodes = top_array(model, "nodes", error);
  if (s == nullptr || nodes == nullptr) return error;
  const std::string where = "skins[" + std::to_string(skin) + "].joints";
  const JsonValue* list = s->find("joints");
  if (list == nullptr || !list->is_array() || list->size() == 0) return where + " is empty";
  joints.clear();
  for (size_t k = 0; k < list->size(); ++k) {
    const double n = (*list)[k].is_number() ? (*list)[k].number() : -1.0;
    if (!(n >= 0.0 && n < static_cast<double>(nodes->size()) && n == std::floor(n))) {
      return where + "[" + std::to_string(k) + "] is not a node index";
    }
    if (std::find(joints.begin(), joints.end(), static_cast<int>(n)) != joints.end()) {
      return where + " lists node " + std::to_string(static_cast<int>(n)) + " twice";
    }
    joints.push_back(static_cast<int>(n));
  }
  return {};
}

std::string node_name(const GltfModel& model, size_t node) {
  const JsonValue* name = (*model.json.find("nodes"))[node].find("name");
  return name != nullptr && name->is_string() && !name->string().empty()
             ? name->string()
             : "node_" + std::to_string(node);
}

int depth_of(const NodeRest& rest, int node) {
  int depth = 0;
  for (int up = rest.parent[static_cast<size_t>(node)]; up >= 0;
       up = rest.parent[static_cast<size_t>(up)]) {
    ++depth;
  }
  return depth;
}

/// The joints under `root` in depth-first order of the node tree, children in the file's order:
/// parents first, and the order Flinch's importer gives the same skeleton.
std::vector<int> joints_depth_first(const GltfModel& model, int root,
                                    const std::vector<bool>& is_joint) {
  std::vector<int> order, stack{root};
  const JsonValue& nodes = *model.json.find("nodes");
  while (!stack.empty()) {
    const int node = stack.back();
    stack.pop_back();
    if (!is_joint[static_cast<size_t>(node)]) continue;  // a joint under it is not in the tree
    order.push_back(node);
    const JsonValue* children = nodes[static_cast<size_t>(node)].find("children");
    if (children == nullptr) continue;
    for (size_t k = children->size(); k-- > 0;) {
      stack.push_back(static_cast<int>((*children)[k].number()));  // checked by node_rest
    }
  }
  return order;
}

/// Every node above `node` unscaled, or the problem.
std::string unscaled_above(const GltfModel& model, const NodeRest& rest, int node) {
  for (int up = rest.parent[static_cast<size_t>(node)]; up >= 0;
       up = rest.parent[static_cast<size_t>(up)]) {
    if (!unit_scale(rest.scale[static_cast<size_t>(up)])) {
      return "node " + node_name(model, static_cast<size_t>(up)) + " above the skeleton is scaled";
    }
  }
  return {};
}

}  // namespace

std::string skin_rig(const GltfModel& model, size_t skin, SkinRig& out) {
  out = SkinRig();
  std::vector<int> joints;
  if (std::string e = skin_joints(model, skin, joints); !e.empty()) return e;
  NodeRest rest;
  if (std::string e = node_rest(model, rest); !e.empty()) return e;
  std::vector<bool> is_joint(rest.local.size(), false);
  for (int j : joints) is_joint[static_cast<size_t>(j)] = true;
  // The root: the shallowest joint (the first in the skin's list of those as deep).
  int root = joints[0];
  for (int j : joints) {
    if (depth_of(rest, j) < depth_of(rest, root)) root = j;
  }
  if (std::string e = unscaled_above(model, rest, root); !e.empty()) return e;
  const std::vector<int> order = joints_depth_first(model, root, is_joint);
  for (int j : joints) {
    if (std::find(order.begin(), order.end(), j) == order.end()) {
      return "joint " + node_name(model, static_cast<size_t>(j)) + " is not under the skeleton's " +
             "root " + node_name(model, static_cast<size_t>(root)) +
             " through joints of the skin alone";
    }
  }
  out.node_rest_world = node_world(rest);
  const int root_parent = rest.parent[static_cast<size_t>(root)];
  out.root_parent_world =
      root_parent >= 0 ? out.node_rest_world[static_cast<size_t>(root_parent)] : Rigid();
  TakeSkeleton& s = out.skeleton;
  for (const int node : order) {
    const size_t n = static_cast<size_t>(node);
    const std::string name = node_name(model, n);
    if (!unit_scale(rest.scale[n]))
      return "joint " + name + " is scaled (Flinch's poses are rigid)";
    const bool is_root = node == root;
    const auto parent = std::find(out.nodes.begin(), out.nodes.end(), rest.parent[n]);
    s.parents.push_back(is_root ? -1 : static_cast<int32_t>(parent - out.nodes.begin()));
    s.bind_local.push_back(is_root ? out.node_rest_world[n] : rest.local[n]);
    s.names.push_back(name);
    out.nodes.push_back(node);
    out.scale.push_back(rest.scale[n]);
  }
  return {};
}

}  // namespace sample_files
