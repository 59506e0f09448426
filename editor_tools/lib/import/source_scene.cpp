// SPDX-License-Identifier: MIT
// load_source_scene(): reads a file with Assimp 5.2.5 and keeps what the retargeter needs, the
// skeleton and its takes sampled at a fixed rate. The Assimp quirks handled here are described in
// shared/research/engineering-facts.md §3 and tests/data/*/SOURCES.md; each is noted where it is
// handled.

#include "editor_tools/lib/import/source_scene.h"

#include <assimp/config.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <exception>
#include <fstream>
#include <iterator>
#include <limits>
#include <new>
#include <optional>
#include <span>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>

#include "editor_tools/lib/import/fbx_screen.h"

namespace flinch::tools {
namespace {

namespace fs = std::filesystem;
using Mat4 = Eigen::Matrix4d;
using Mat3 = Eigen::Matrix3d;
using Vec3d = Eigen::Vector3d;
using Quatd = Eigen::Quaterniond;

/// Assimp's FBX importer names pivot-chain nodes "<joint>_$AssimpFbx$_<Part>".
constexpr std::string_view kHelperTag = "_$AssimpFbx$_";
/// Sampling rate when the file declares none (glTF, COLLADA, FBX "default" mode).
constexpr double kDefaultRate = 30.0;
/// Relative tolerance for "uniform" and "unchanged" scale: Assimp's matrices are float.
constexpr double kScaleTolerance = 1e-3;
/// Refuse takes that would need more than this many Transforms (about 1.6 GB).
constexpr double kMaxSamples = 50e6;
/// A guard against a corrupt (cyclic) node graph.
constexpr size_t kMaxNodes = 1'000'000;

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string in_quotes(std::string_view text) { return "'" + std::string(text) + "'"; }

std::string number(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::optional<double> parse_double(const std::string& text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

std::optional<SourceFormat> format_of(const fs::path& file) {
  const std::string ext = lower(file.extension().string());
  if (ext == ".bvh") return SourceFormat::kBvh;
  if (ext == ".fbx") return SourceFormat::kFbx;
  if (ext == ".gltf" || ext == ".glb") return SourceFormat::kGltf;
  if (ext == ".dae") return SourceFormat::kCollada;
  return std::nullopt;
}

/// Lower-case part of the "SourceAsset_Format" string each Assimp importer writes. Assimp picks
/// an importer by content when the extension's importer declines, so this catches a BVH saved
/// as .glb, which would otherwise load as "glTF".
std::string_view importer_tag(SourceFormat format) {
  switch (format) {
    case SourceFormat::kBvh:
      return "bvh";
    case SourceFormat::kFbx:
      return "fbx";
    case SourceFormat::kGltf:
      return "gltf";
    case SourceFormat::kCollada:
      return "collada";
  }
  return "";
}

std::string_view format_name(SourceFormat format) {
  switch (format) {
    case SourceFormat::kBvh:
      return "BVH";
    case SourceFormat::kFbx:
      return "FBX";
    case SourceFormat::kGltf:
      return "glTF";
    case SourceFormat::kCollada:
      return "COLLADA";
  }
  return "";
}

const aiMetadataEntry* metadata_entry(const aiScene& scene, std::string_view key) {
  const aiMetadata* meta = scene.mMetaData;
  if (meta == nullptr || meta->mKeys == nullptr || meta->mValues == nullptr) return nullptr;
  for (unsigned i = 0; i < meta->mNumProperties; ++i) {
    if (std::string_view(meta->mKeys[i].C_Str()) == key && meta->mValues[i].mData != nullptr) {
      return &meta->mValues[i];
    }
  }
  return nullptr;
}

std::optional<double> metadata_number(const aiScene& scene, std::string_view key) {
  const aiMetadataEntry* entry = metadata_entry(scene, key);
  if (entry == nullptr) return std::nullopt;
  switch (entry->mType) {
    case AI_BOOL:
      return *static_cast<const bool*>(entry->mData) ? 1.0 : 0.0;
    case AI_INT32:
      return static_cast<double>(*static_cast<const int32_t*>(entry->mData));
    case AI_UINT64:
      return static_cast<double>(*static_cast<const uint64_t*>(entry->mData));
    case AI_FLOAT:
      return static_cast<double>(*static_cast<const float*>(entry->mData));
    case AI_DOUBLE:
      return *static_cast<const double*>(entry->mData);
    default:
      return std::nullopt;
  }
}

std::optional<std::string> metadata_string(const aiScene& scene, std::string_view key) {
  const aiMetadataEntry* entry = metadata_entry(scene, key);
  if (entry == nullptr || entry->mType != AI_AISTRING) return std::nullopt;
  return std::string(static_cast<const aiString*>(entry->mData)->C_Str());
}

/// FBX stores its frame rate as an enum (FbxTime::EMode): 0 is "default", 14 is "custom".
double fbx_frame_rate(const aiScene& scene) {
  static constexpr std::array<double, 19> kRates = {0.0,
                                                    120.0,
                                                    100.0,
                                                    60.0,
                                                    50.0,
                                                    48.0,
                                                    30.0,
                                                    30.0,
                                                    30000.0 / 1001.0,
                                                    30000.0 / 1001.0,
                                                    25.0,
                                                    24.0,
                                                    1000.0,
                                                    24000.0 / 1001.0,
                                                    0.0,
                                                    96.0,
                                                    72.0,
                                                    60000.0 / 1001.0,
                                                    120000.0 / 1001.0};
  const std::optional<double> mode = metadata_number(scene, "FrameRate");
  double rate = 0.0;
  if (mode && *mode >= 0.0 && *mode < static_cast<double>(kRates.size())) {
    rate = kRates[static_cast<size_t>(*mode)];
  }
  if (mode && *mode == 14.0) rate = metadata_number(scene, "CustomFrameRate").value_or(0.0);
  return std::isfinite(rate) && rate > 0.0 ? rate : kDefaultRate;
}

/// BVH Frame Time is printed with a few digits (.0083333), so 1 / Frame Time is a hair off the
/// intended whole rate; snap it when it is within 0.01%.
double snap_rate(double raw) {
  const double whole = std::round(raw);
  return whole >= 1.0 && std::abs(raw - whole) <= 1e-4 * raw ? whole : raw;
}

// --- transforms -----------------------------------------------------------------------------

/// A transform as rotation, translation and one uniform scale (negative for a mirror).
struct Similarity {
  Quatd rotation = Quatd::Identity();
  Vec3d translation = Vec3d::Zero();
  double scale = 1.0;
};

Mat4 to_eigen(const aiMatrix4x4& m) {
  Mat4 out;
  for (unsigned r = 0; r < 4; ++r) {
    for (unsigned c = 0; c < 4; ++c) out(r, c) = static_cast<double>(m[r][c]);
  }
  return out;
}

Mat4 compose(const Vec3& translation, const Quat& rotation, const Vec3& scaling) {
  Mat4 out = Mat4::Identity();
  out.topLeftCorner<3, 3>() =
      rotation.cast<double>().toRotationMatrix() * scaling.cast<double>().asDiagonal();
  out.topRightCorner<3, 1>() = translation.cast<double>();
  return out;
}

/// Splits m into a Similarity, or says why it is not one. A uniform negative scale (Biped nubs
/// carry a mirror) is accepted: multiplying it into the child translations keeps every position
/// exact; only the handedness of that joint's own frame is lost.
Result<Similarity> to_similarity(const Mat4& m) {
  if (!m.allFinite()) {
    return make_error(ErrorCode::kCorruptData, "has a NaN or Inf in its transform");
  }
  const Mat3 linear = m.topLeftCorner<3, 3>();
  const double scale = std::cbrt(linear.determinant());
  if (!std::isfinite(scale) || std::abs(scale) < 1e-12) {
    return make_error(ErrorCode::kUnsupported, "has a zero scale");
  }
  const Mat3 rotation = linear / scale;
  if (!(rotation.transpose() * rotation).isIdentity(kScaleTolerance)) {
    return make_error(ErrorCode::kUnsupported,
                      "has a non-uniform or sheared scale, which a joint transform cannot hold");
  }
  Similarity out;
  out.rotation = Quatd(rotation).normalized();
  out.translation = m.topRightCorner<3, 1>();
  out.scale = scale;
  return out;
}

/// prefix ∘ local, with the scale dropped: it is carried in the translations instead.
Transform place(const Similarity& prefix, const Similarity& local) {
  Transform out;
  out.rotation = (prefix.rotation * local.rotation).normalized().cast<float>();
  out.translation =
      (prefix.translation + prefix.scale * (prefix.rotation * local.translation)).cast<float>();
  return out;
}

// --- channel sampling -------------------------------------------------------------------------

Vec3 to_vec(const aiVector3D& v) { return {v.x, v.y, v.z}; }
Quat to_quat(const aiQuaternion& q) { return Quat(q.w, q.x, q.y, q.z).normalized(); }  // w first

/// Index of the last key at or before tick (0 when tick is before every key).
template <typename Key>
size_t key_before(const Key* keys, unsigned count, double tick) {
  const Key* it = std::upper_bound(keys, keys + count, tick,
                                   [](double t, const Key& key) { return t < key.mTime; });
  return it == keys ? 0 : static_cast<size_t>(it - keys - 1);
}

/// Where tick lies between two keys, in [0, 1]; ticks outside the keys hold the end key.
float fraction(double t0, double t1, double tick) {
  return t1 > t0 ? static_cast<float>(std::clamp((tick - t0) / (t1 - t0), 0.0, 1.0)) : 0.0f;
}

Vec3 sample_vector(const aiVectorKey* keys, unsigned count, double tick, const aiVector3D& rest) {
  if (count == 0 || keys == nullptr) return to_vec(rest);
  const size_t i = key_before(keys, count, tick);
  if (i + 1 >= count) return to_vec(keys[i].mValue);
  const float f = fraction(keys[i].mTime, keys[i + 1].mTime, tick);
  return to_vec(keys[i].mValue) * (1.0f - f) + to_vec(keys[i + 1].mValue) * f;
}

Quat sample_rotation(const aiQuatKey* keys, unsigned count, double tick, const aiQuaternion& rest) {
  if (count == 0 || keys == nullptr) return to_quat(rest);
  const size_t i = key_before(keys, count, tick);
  if (i + 1 >= count) return to_quat(keys[i].mValue);
  const float f = fraction(keys[i].mTime, keys[i + 1].mTime, tick);
  return slerp_shortest(to_quat(keys[i].mValue), to_quat(keys[i + 1].mValue), f);
}

const char* vector_problem(const aiVector3D& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) ? nullptr : "NaN or Inf";
}

const char* rotation_problem(const aiQuaternion& q) {
  if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) {
    return "NaN or Inf";
  }
  return q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z > 1e-12f ? nullptr : "a zero quaternion";
}

/// Checks one key array: finite values and times, times never going back.
template <typename Key, typename Problem>
Status check_keys(const Key* keys, unsigned count, std::string_view kind, const std::string& where,
                  Problem problem) {
  if (count > 0 && keys == nullptr) {
    return make_error(ErrorCode::kCorruptData, std::string(kind) + " keys missing for " + where);
  }
  double last = -std::numeric_limits<double>::infinity();
  for (unsigned i = 0; i < count; ++i) {
    const char* bad = std::isfinite(keys[i].mTime) ? problem(keys[i].mValue) : "NaN or Inf time";
    const std::string key = std::string(kind) + " key " + std::to_string(i) + " of " + where;
    if (bad != nullptr) return make_error(ErrorCode::kCorruptData, bad + std::string(" in ") + key);
    if (keys[i].mTime < last) {
      return make_error(ErrorCode::kCorruptData, key + " goes back in time");
    }
    last = keys[i].mTime;
  }
  return Status::success();
}

Status check_channel(const aiNodeAnim& channel, const std::string& take) {
  const std::string where =
      "node " + in_quotes(channel.mNodeName.C_Str()) + " (take " + in_quotes(take) + ")";
  Status status = check_keys(channel.mPositionKeys, channel.mNumPositionKeys, "position", where,
                             vector_problem);
  if (status) {
    status = check_keys(channel.mRotationKeys, channel.mNumRotationKeys, "rotation", where,
                        rotation_problem);
  }
  if (status) {
    status =
        check_keys(channel.mScalingKeys, channel.mNumScalingKeys, "scaling", where, vector_problem);
  }
  return status;
}

/// First and last key time of a channel, over all three key arrays.
void widen_key_range(const aiNodeAnim& channel, double& first, double& last) {
  const auto widen = [&](const auto* keys, unsigned count) {
    if (count == 0 || keys == nullptr) return;
    first = std::min(first, keys[0].mTime);
    last = std::max(last, keys[count - 1].mTime);
  };
  widen(channel.mPositionKeys, channel.mNumPositionKeys);
  widen(channel.mRotationKeys, channel.mNumRotationKeys);
  widen(channel.mScalingKeys, channel.mNumScalingKeys);
}

// --- node graph -------------------------------------------------------------------------------

/// One aiNode, flattened in pre-order (parents first, each subtree contiguous). Channels and
/// bones name their node; when names repeat (RobotExpressive has mesh nodes "Torso" and "Head"
/// besides the joints of those names) the first node without a mesh is meant.
struct Node {
  const aiNode* ai = nullptr;
  int parent = -1;
  size_t subtree_end = 0;  ///< One past the last pre-order index of the node's subtree.
  std::vector<int> children;
  std::string name;
  std::string base;        ///< name without "_$AssimpFbx$_<Part>"
  bool helper = false;     ///< an $AssimpFbx$ pivot-chain node: folded into its joint
  bool animated = false;   ///< a channel targets it or one of its helpers
  bool bone = false;       ///< a skin names it
  bool object = false;     ///< mesh node, camera, light, target or Footsteps: never a joint
  bool evidence = false;   ///< animated or a bone, and not an object
  int evidence_below = 0;  ///< evidence nodes in the subtree, the node included
  int objects_below = 0;   ///< object nodes in the subtree, the node included
  Mat4 matrix = Mat4::Identity();
  /// Assimp's own split of the matrix, for the parts a channel has no keys for.
  aiVector3D rest_position;
  aiQuaternion rest_rotation;
  aiVector3D rest_scaling{1.0f, 1.0f, 1.0f};
};

/// A take with each channel bound to its node.
struct BoundTake {
  const aiAnimation* ai = nullptr;
  std::string name;
  std::vector<const aiNodeAnim*> channel_of;  ///< per node; nullptr when not animated
};

struct JointDef {
  int node = -1;
  int parent = -1;         ///< joint index
  std::vector<int> chain;  ///< helper nodes above the joint (outermost first), then the joint
};

/// How a joint's local similarity becomes its output Transform.
struct Placement {
  /// The baked ancestors for the root; for other joints the scale accumulated above them.
  Similarity prefix;
  double rest_scale = 1.0;  ///< the joint's own rest scale, which its channels must keep
};

Mat4 channel_matrix(const aiNodeAnim& channel, const Node& node, double tick) {
  return compose(
      sample_vector(channel.mPositionKeys, channel.mNumPositionKeys, tick, node.rest_position),
      sample_rotation(channel.mRotationKeys, channel.mNumRotationKeys, tick, node.rest_rotation),
      sample_vector(channel.mScalingKeys, channel.mNumScalingKeys, tick, node.rest_scaling));
}

/// Timing of one take: which ticks the samples fall on.
struct TakeClock {
  double ticks_per_second = 0.0;
  double start_tick = 0.0;
  double rate = 0.0;
  int frame_count = 0;
  double tick_of(int frame) const {
    return start_tick + static_cast<double>(frame) * ticks_per_second / rate;
  }
};

class Loader {
 public:
  Loader(const fs::path& file, const SourceLoadOptions& options) : file_(file), options_(options) {}
  Result<SourceScene> run();

 private:
  Error fail(ErrorCode code, const std::string& what) const {
    return make_error(code, file_.string() + ": " + what);
  }
  Error fail(const Error& inner, const std::string& context) const {
    return fail(inner.code, context + inner.message);
  }
  Status check_input();
  Status read_bvh_timing();
  Status screen_fbx() const;
  Status read_scene();
  Status check_channels() const;
  Status flatten();
  void add_node(const aiNode* ai, int parent);
  void bind_takes();
  int owner_of(int node) const;
  void mark_nodes();
  bool is_object(const Node& node) const;
  void count_subtrees();
  int find_skeleton_root() const;
  Status build_skeleton();
  std::vector<int> helpers_above(int node) const;
  Mat4 bake_matrix(int first_chain_node) const;
  Status build_rest(SourceScene& out);
  Status build_takes(SourceScene& out) const;
  bool animates(const JointDef& joint, const BoundTake& take) const;
  Mat4 rest_chain(const JointDef& joint) const;
  Mat4 chain_at(const JointDef& joint, const BoundTake& take, double tick) const;
  Result<TakeClock> clock_of(const BoundTake& take) const;
  double file_rate() const;
  Status sample_joint(const JointDef& joint, size_t index, const BoundTake& take,
                      const TakeClock& clock, SourceTake& out) const;
  double metres_per_unit() const;

  const fs::path& file_;
  SourceLoadOptions options_;
  SourceFormat format_ = SourceFormat::kBvh;
  double bvh_rate_ = 0.0;
  double bvh_frames_ = 0.0;
  Assimp::Importer importer_;
  const aiScene* scene_ = nullptr;
  std::vector<Node> nodes_;
  std::unordered_map<std::string, int> by_name_;  ///< see Node
  std::vector<BoundTake> takes_;
  std::vector<JointDef> joints_;
  std::vector<Placement> placement_;
  std::vector<Transform> rest_;
  Mat4 bake_ = Mat4::Identity();
};

Status Loader::check_input() {
  std::error_code ec;
  if (!fs::exists(file_, ec)) return fail(ErrorCode::kNotFound, "file not found");
  if (!fs::is_regular_file(file_, ec)) {
    return fail(ErrorCode::kInvalidArgument, "not a regular file");
  }
  const std::optional<SourceFormat> format = format_of(file_);
  if (!format) {
    return fail(ErrorCode::kUnsupported, "unsupported extension " +
                                             in_quotes(file_.extension().string()) +
                                             " (expected .bvh, .fbx, .gltf, .glb or .dae)");
  }
  format_ = *format;
  const double rate = options_.resample_rate;
  if (!std::isfinite(rate) || rate < 0.0) {
    return fail(ErrorCode::kInvalidArgument,
                "resample rate " + number(rate) + " is a negative or non-finite frame rate");
  }
  return Status::success();
}

/// Assimp computes the BVH rate from a float (1 / .0083333 = 120.000477) and does not reject a
/// zero Frame Time (it reports an infinite rate), so the MOTION header is read here.
Status Loader::read_bvh_timing() {
  std::ifstream in(file_);
  if (!in) return fail(ErrorCode::kNotFound, "cannot open the file");
  std::string token;
  while (in >> token && token != "MOTION") {
  }
  std::string frames_tag, frames_text, frame_tag, time_tag, time_text;
  in >> frames_tag >> frames_text >> frame_tag >> time_tag >> time_text;
  if (!in || frames_tag != "Frames:" || frame_tag != "Frame" || time_tag != "Time:") {
    return fail(ErrorCode::kCorruptData, "BVH has no 'MOTION / Frames: / Frame Time:' header");
  }
  const std::optional<double> frames = parse_double(frames_text);
  const std::optional<double> frame_time = parse_double(time_text);
  if (!frame_time || !std::isfinite(*frame_time) || *frame_time <= 0.0) {
    return fail(ErrorCode::kCorruptData,
                "BVH Frame Time " + in_quotes(time_text) + " gives a zero or negative frame rate");
  }
  if (!frames || *frames < 1.0 || *frames != std::floor(*frames) || *frames > kMaxSamples) {
    return fail(ErrorCode::kCorruptData,
                "BVH Frames " + in_quotes(frames_text) + " is not a count");
  }
  bvh_frames_ = *frames;
  bvh_rate_ = snap_rate(1.0 / *frame_time);
  return Status::success();
}

/// Assimp's FBX converter allocates in proportion to the rotations its curves hold: a corrupt
/// value is refused before it runs (fbx_screen.h).
Status Loader::screen_fbx() const {
  std::ifstream in(file_, std::ios::binary);
  if (!in) return fail(ErrorCode::kNotFound, "cannot open the file");
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  const Status screened = screen_fbx_curves(std::as_bytes(std::span(bytes)));
  if (!screened) return fail(screened.error(), "");
  return Status::success();
}

Status Loader::read_scene() {
  // BVH: no made-up display mesh; its bones are not in the file.
  importer_.SetPropertyInteger(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, 1);
  // FBX: keep the pivot chain as $AssimpFbx$ helper nodes and fold them here. With the chain
  // collapsed, Assimp can leave channels aimed at helpers that no longer exist (#1068, #4005).
  importer_.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, true);
  // FBX: leave units alone; UnitScaleFactor is reported in declared_metres_per_unit instead.
  importer_.SetPropertyBool(AI_CONFIG_FBX_CONVERT_TO_M, false);
  // No post-processing: the mesh steps change the node graph or drop animations.
  scene_ = importer_.ReadFile(file_.string(), 0);
  if (scene_ == nullptr) {
    return fail(ErrorCode::kCorruptData,
                std::string("Assimp could not read it: ") + importer_.GetErrorString());
  }
  // Animation-only FBX files come back flagged AI_SCENE_FLAGS_INCOMPLETE with no mesh: fine.
  if (scene_->mRootNode == nullptr) {
    return fail(ErrorCode::kCorruptData, "the scene has no root node");
  }
  const std::optional<std::string> read_as = metadata_string(*scene_, "SourceAsset_Format");
  if (read_as && lower(*read_as).find(importer_tag(format_)) == std::string::npos) {
    return fail(ErrorCode::kCorruptData, "the extension says " + std::string(format_name(format_)) +
                                             " but the content was read as " + in_quotes(*read_as));
  }
  if (scene_->mNumAnimations == 0 || scene_->mAnimations == nullptr) {
    return fail(ErrorCode::kNotFound, "no animation in the file");
  }
  return Status::success();
}

/// Every key of every channel, skeleton or not: one NaN makes the file suspect.
Status Loader::check_channels() const {
  for (unsigned a = 0; a < scene_->mNumAnimations; ++a) {
    const aiAnimation* anim = scene_->mAnimations[a];
    if (anim == nullptr || (anim->mNumChannels > 0 && anim->mChannels == nullptr)) {
      return fail(ErrorCode::kCorruptData, "animation " + std::to_string(a) + " is empty");
    }
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
      if (anim->mChannels[c] == nullptr) continue;
      const Status status = check_channel(*anim->mChannels[c], anim->mName.C_Str());
      if (!status) return fail(status.error(), "");
    }
  }
  return Status::success();
}

void Loader::add_node(const aiNode* ai, int parent) {
  Node node;
  node.ai = ai;
  node.parent = parent;
  node.name = ai->mName.C_Str();
  const size_t tag = node.name.find(kHelperTag);
  node.helper = tag != std::string::npos;
  node.base = node.helper ? node.name.substr(0, tag) : node.name;
  node.matrix = to_eigen(ai->mTransformation);
  ai->mTransformation.Decompose(node.rest_scaling, node.rest_rotation, node.rest_position);
  const int index = static_cast<int>(nodes_.size());
  if (parent >= 0) nodes_[static_cast<size_t>(parent)].children.push_back(index);
  // Exporters such as FBX2glTF name a rigid mesh node after the joint it rides on; a channel or
  // a skin means the joint, so the first node without a mesh wins.
  const auto [it, inserted] = by_name_.emplace(node.name, index);
  if (!inserted && nodes_[static_cast<size_t>(it->second)].ai->mNumMeshes > 0 &&
      ai->mNumMeshes == 0) {
    it->second = index;
  }
  nodes_.push_back(std::move(node));
}

/// Pre-order, iteratively: a deep or corrupt graph must not overflow the stack.
Status Loader::flatten() {
  std::vector<std::pair<const aiNode*, int>> stack{{scene_->mRootNode, -1}};
  while (!stack.empty()) {
    const auto [ai, parent] = stack.back();
    stack.pop_back();
    if (nodes_.size() >= kMaxNodes) {
      return fail(ErrorCode::kCorruptData, "too many nodes (a cycle?)");
    }
    add_node(ai, parent);
    const int index = static_cast<int>(nodes_.size()) - 1;
    for (unsigned c = ai->mNumChildren; c-- > 0;) {
      if (ai->mChildren != nullptr && ai->mChildren[c] != nullptr) {
        stack.emplace_back(ai->mChildren[c], index);
      }
    }
  }
  for (size_t i = nodes_.size(); i-- > 0;) {
    const Node& node = nodes_[i];
    nodes_[i].subtree_end = node.children.empty()
                                ? i + 1
                                : nodes_[static_cast<size_t>(node.children.back())].subtree_end;
  }
  return Status::success();
}

void Loader::bind_takes() {
  for (unsigned a = 0; a < scene_->mNumAnimations; ++a) {
    const aiAnimation* anim = scene_->mAnimations[a];
    BoundTake take;
    take.ai = anim;
    take.name = anim->mName.C_Str();
    take.channel_of.assign(nodes_.size(), nullptr);
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
      const aiNodeAnim* channel = anim->mChannels[c];
      if (channel == nullptr) continue;
      const auto it = by_name_.find(channel->mNodeName.C_Str());
      if (it == by_name_.end()) continue;  // aimed at nothing: ignored
      const aiNodeAnim*& slot = take.channel_of[static_cast<size_t>(it->second)];
      if (slot == nullptr) slot = channel;
    }
    takes_.push_back(std::move(take));
  }
}

/// The joint a node stands for: itself, or for a helper the node below it with its base name.
int Loader::owner_of(int index) const {
  const Node& node = nodes_[static_cast<size_t>(index)];
  if (!node.helper) return index;
  for (size_t i = static_cast<size_t>(index) + 1; i < node.subtree_end; ++i) {
    if (!nodes_[i].helper && nodes_[i].name == node.base) return static_cast<int>(i);
  }
  return -1;
}

/// Cameras and lights that Assimp recognised, camera/light targets ("Camera01.Target"), 3ds Max
/// Biped's "Bip01 Footsteps" (an animated ground marker parented under the pelvis), and nodes
/// that only carry a mesh. Animated or skinned mesh nodes stay joints.
bool Loader::is_object(const Node& node) const {
  if (node.helper) return false;
  const std::string_view name = node.name;
  for (unsigned i = 0; i < scene_->mNumCameras; ++i) {
    if (scene_->mCameras[i] != nullptr && name == scene_->mCameras[i]->mName.C_Str()) return true;
  }
  for (unsigned i = 0; i < scene_->mNumLights; ++i) {
    if (scene_->mLights[i] != nullptr && name == scene_->mLights[i]->mName.C_Str()) return true;
  }
  const std::string_view target = ".Target";
  if (name.size() >= target.size() && name.substr(name.size() - target.size()) == target) {
    return true;
  }
  if (name.find("Footsteps") != std::string_view::npos) return true;
  return node.ai->mNumMeshes > 0 && !node.animated && !node.bone;
}

void Loader::mark_nodes() {
  for (const BoundTake& take : takes_) {
    for (size_t i = 0; i < nodes_.size(); ++i) {
      if (take.channel_of[i] == nullptr) continue;
      nodes_[i].animated = true;
      const int owner = owner_of(static_cast<int>(i));
      if (owner >= 0) nodes_[static_cast<size_t>(owner)].animated = true;
    }
  }
  for (unsigned m = 0; m < scene_->mNumMeshes; ++m) {
    const aiMesh* mesh = scene_->mMeshes[m];
    if (mesh == nullptr || mesh->mBones == nullptr) continue;
    for (unsigned b = 0; b < mesh->mNumBones; ++b) {
      if (mesh->mBones[b] == nullptr) continue;
      const auto it = by_name_.find(mesh->mBones[b]->mName.C_Str());
      const int owner = it == by_name_.end() ? -1 : owner_of(it->second);
      if (owner >= 0) nodes_[static_cast<size_t>(owner)].bone = true;
    }
  }
  for (Node& node : nodes_) {
    node.object = is_object(node);
    node.evidence = !node.object && !node.helper && (node.animated || node.bone);
  }
  count_subtrees();
}

void Loader::count_subtrees() {
  for (size_t i = nodes_.size(); i-- > 0;) {
    Node& node = nodes_[i];
    node.evidence_below += node.evidence ? 1 : 0;
    node.objects_below += node.object ? 1 : 0;
    if (node.parent >= 0) {
      nodes_[static_cast<size_t>(node.parent)].evidence_below += node.evidence_below;
      nodes_[static_cast<size_t>(node.parent)].objects_below += node.objects_below;
    }
  }
}

/// Walks down from the scene root to the first animated / skinned node. At the scene root, where
/// separate objects hang side by side (PAB: Hips next to Camera01..03 and Sky01), it follows the
/// subtree with the most evidence; below it, a fork means a joint with several limbs, which is
/// the skeleton's root even when it has no channel (RobotExpressive's "Bone").
int Loader::find_skeleton_root() const {
  size_t index = 0;
  for (;;) {
    const Node& node = nodes_[index];
    if (node.evidence) return static_cast<int>(index);
    int best = -1;
    int branches = 0;
    for (const int child : node.children) {
      const int count = nodes_[static_cast<size_t>(child)].evidence_below;
      if (count == 0) continue;
      ++branches;
      if (best < 0 || count > nodes_[static_cast<size_t>(best)].evidence_below) best = child;
    }
    if (best < 0) return -1;
    if (branches > 1 && index != 0 && !node.helper) return static_cast<int>(index);
    index = static_cast<size_t>(best);
  }
}

/// The helper nodes directly above a node, outermost first.
std::vector<int> Loader::helpers_above(int index) const {
  std::vector<int> helpers;
  for (int p = nodes_[static_cast<size_t>(index)].parent;
       p >= 0 && nodes_[static_cast<size_t>(p)].helper; p = nodes_[static_cast<size_t>(p)].parent) {
    helpers.push_back(p);
  }
  std::reverse(helpers.begin(), helpers.end());
  return helpers;
}

/// World transform of everything above the root's chain (glTF Z_UP and Armature, COLLADA's unit
/// and up-axis root, RobotExpressive's 100× RobotArmature).
Mat4 Loader::bake_matrix(int first_chain_node) const {
  Mat4 world = Mat4::Identity();
  for (int p = nodes_[static_cast<size_t>(first_chain_node)].parent; p >= 0;
       p = nodes_[static_cast<size_t>(p)].parent) {
    world = nodes_[static_cast<size_t>(p)].matrix * world;
  }
  return world;
}

/// Joints are the root's subtree minus objects, minus subtrees that hold objects but no
/// evidence; End Sites and nubs (no objects, no channel) stay. Helpers are folded into the chain
/// of the joint below them.
Status Loader::build_skeleton() {
  const int root = find_skeleton_root();
  if (root < 0) {
    return fail(ErrorCode::kNotFound, "no skeleton: no animation channel targets a joint");
  }
  const size_t begin = static_cast<size_t>(root);
  std::vector<char> included(nodes_.size(), 0);
  std::vector<int> joint_of(nodes_.size(), -1);
  for (size_t i = begin; i < nodes_[begin].subtree_end; ++i) {
    const Node& node = nodes_[i];
    included[i] = i == begin || (included[static_cast<size_t>(node.parent)] != 0 && !node.object &&
                                 (node.evidence_below > 0 || node.objects_below == 0));
    if (included[i] == 0 || node.helper) continue;
    JointDef joint;
    joint.node = static_cast<int>(i);
    joint.chain = helpers_above(joint.node);
    const int above =
        joint.chain.empty() ? node.parent : nodes_[static_cast<size_t>(joint.chain.front())].parent;
    joint.parent = i == begin ? -1 : joint_of[static_cast<size_t>(above)];
    joint.chain.push_back(joint.node);
    joint_of[i] = static_cast<int>(joints_.size());
    joints_.push_back(std::move(joint));
  }
  bake_ = bake_matrix(joints_.front().chain.front());
  return Status::success();
}

Mat4 Loader::rest_chain(const JointDef& joint) const {
  Mat4 local = Mat4::Identity();
  for (const int k : joint.chain) local = local * nodes_[static_cast<size_t>(k)].matrix;
  return local;
}

Status Loader::build_rest(SourceScene& out) {
  Result<Similarity> bake = to_similarity(bake_);
  if (!bake) return fail(bake.error(), "the transform above the skeleton root ");
  for (const JointDef& joint : joints_) {
    const Node& node = nodes_[static_cast<size_t>(joint.node)];
    Result<Similarity> local = to_similarity(rest_chain(joint));
    if (!local) return fail(local.error(), "node " + in_quotes(node.name) + " ");
    Placement placement;
    if (joint.parent < 0) {
      placement.prefix = *bake;
    } else {
      const Placement& up = placement_[static_cast<size_t>(joint.parent)];
      placement.prefix.scale = up.prefix.scale * up.rest_scale;
    }
    placement.rest_scale = local->scale;
    placement_.push_back(placement);
    rest_.push_back(place(placement.prefix, *local));
    if (!is_finite(rest_.back().translation) || !is_finite(rest_.back().rotation)) {
      return fail(ErrorCode::kCorruptData,
                  "node " + in_quotes(node.name) + " has a non-finite rest");
    }
    out.joints.push_back({node.name, joint.parent, rest_.back()});
  }
  return Status::success();
}

bool Loader::animates(const JointDef& joint, const BoundTake& take) const {
  return std::any_of(joint.chain.begin(), joint.chain.end(),
                     [&](int k) { return take.channel_of[static_cast<size_t>(k)] != nullptr; });
}

/// The joint's local matrix at a tick: the chain's nodes, each from its channel or its rest.
Mat4 Loader::chain_at(const JointDef& joint, const BoundTake& take, double tick) const {
  const Node& self = nodes_[static_cast<size_t>(joint.node)];
  const auto own_helper = [&](int k) {
    const Node& node = nodes_[static_cast<size_t>(k)];
    return node.helper && node.base == self.name;
  };
  const bool own_helper_animated = std::any_of(joint.chain.begin(), joint.chain.end(), [&](int k) {
    return own_helper(k) && take.channel_of[static_cast<size_t>(k)] != nullptr;
  });
  // When no part of a joint's pivot chain is animated on its own, Assimp's FBX converter bakes
  // the whole chain (translation, pre-rotation, rotation) into one channel on the joint, yet
  // still emits the static helper nodes: using both would apply the chain twice.
  const bool channel_has_chain =
      take.channel_of[static_cast<size_t>(joint.node)] != nullptr && !own_helper_animated;
  Mat4 local = Mat4::Identity();
  for (const int k : joint.chain) {
    if (channel_has_chain && own_helper(k)) continue;
    const Node& node = nodes_[static_cast<size_t>(k)];
    const aiNodeAnim* channel = take.channel_of[static_cast<size_t>(k)];
    local = local * (channel != nullptr ? channel_matrix(*channel, node, tick) : node.matrix);
  }
  return local;
}

double Loader::file_rate() const {
  switch (format_) {
    case SourceFormat::kBvh:
      return bvh_rate_;
    case SourceFormat::kFbx:
      return fbx_frame_rate(*scene_);
    default:
      return kDefaultRate;
  }
}

/// A take spans [min(0, first key), max(mDuration, last key)] ticks: glTF's clock starts at 0
/// even when the first key is later (CesiumMan's is at 41.667 ms; the pose holds until then).
/// frame_count = round(seconds × rate) + 1, so the samples span the take to within half a frame
/// (exactly for BVH, PAB FBX and rates that divide the take).
Result<TakeClock> Loader::clock_of(const BoundTake& take) const {
  TakeClock clock;
  // BVH keys sit on frame indices, so one tick is one frame at the file's (snapped) rate.
  clock.ticks_per_second = format_ == SourceFormat::kBvh ? bvh_rate_ : take.ai->mTicksPerSecond;
  if (!std::isfinite(clock.ticks_per_second) || clock.ticks_per_second <= 0.0) {
    return fail(ErrorCode::kCorruptData,
                "take " + in_quotes(take.name) +
                    " has a zero or negative frame rate (ticks per second " +
                    number(clock.ticks_per_second) + ")");
  }
  clock.rate = options_.resample_rate > 0.0 ? options_.resample_rate : file_rate();
  double first = 0.0;
  double last = std::isfinite(take.ai->mDuration) ? std::max(take.ai->mDuration, 0.0) : 0.0;
  for (unsigned c = 0; c < take.ai->mNumChannels; ++c) {
    if (take.ai->mChannels[c] != nullptr) widen_key_range(*take.ai->mChannels[c], first, last);
  }
  clock.start_tick = first;
  const double intervals = std::round((last - first) / clock.ticks_per_second * clock.rate);
  const double samples = (intervals + 1.0) * static_cast<double>(joints_.size());
  if (!std::isfinite(intervals) || samples > kMaxSamples) {
    return fail(ErrorCode::kCorruptData, "take " + in_quotes(take.name) +
                                             " is too long to sample (" + number(intervals) +
                                             " frames)");
  }
  clock.frame_count = static_cast<int>(intervals) + 1;
  return clock;
}

Status Loader::sample_joint(const JointDef& joint, size_t index, const BoundTake& take,
                            const TakeClock& clock, SourceTake& out) const {
  const size_t joint_count = joints_.size();
  const Placement& placement = placement_[index];
  const Node& node = nodes_[static_cast<size_t>(joint.node)];
  const bool animated = animates(joint, take);
  for (int f = 0; f < clock.frame_count; ++f) {
    Transform& slot = out.local[static_cast<size_t>(f) * joint_count + index];
    if (!animated) {
      slot = rest_[index];
      continue;
    }
    Result<Similarity> local = to_similarity(chain_at(joint, take, clock.tick_of(f)));
    const std::string where = "node " + in_quotes(node.name) + " in take " + in_quotes(take.name) +
                              " at frame " + std::to_string(f) + " ";
    if (!local) return fail(local.error(), where);
    // Scale keys are accepted only when they keep the rest scale: (1,1,1) nearly always, the
    // constant (-1,-1,-1) mirror on Biped nubs. Transform has no room for animated scale.
    if (std::abs(local->scale - placement.rest_scale) >
        kScaleTolerance * std::abs(placement.rest_scale)) {
      return fail(ErrorCode::kUnsupported, where + "has an animated scale (" +
                                               number(local->scale) + ", rest " +
                                               number(placement.rest_scale) + ")");
    }
    slot = place(placement.prefix, *local);
    if (!is_finite(slot.translation) || !is_finite(slot.rotation)) {
      return fail(ErrorCode::kCorruptData, where + "has a non-finite transform");
    }
  }
  return Status::success();
}

Status Loader::build_takes(SourceScene& out) const {
  for (const BoundTake& take : takes_) {
    const bool used = std::any_of(joints_.begin(), joints_.end(),
                                  [&](const JointDef& joint) { return animates(joint, take); });
    if (!used) continue;  // cameras only, or morph targets only
    Result<TakeClock> clock = clock_of(take);
    if (!clock) return clock.error();
    if (format_ == SourceFormat::kBvh && clock->rate == bvh_rate_ &&
        static_cast<double>(clock->frame_count) != bvh_frames_) {
      return fail(ErrorCode::kCorruptData, "BVH declares " + number(bvh_frames_) +
                                               " frames but holds " +
                                               std::to_string(clock->frame_count));
    }
    SourceTake sampled;
    sampled.name = take.name;
    sampled.frame_rate = clock->rate;
    sampled.frame_count = clock->frame_count;
    sampled.local.resize(static_cast<size_t>(clock->frame_count) * joints_.size());
    for (size_t j = 0; j < joints_.size(); ++j) {
      const Status status = sample_joint(joints_[j], j, take, *clock, sampled);
      if (!status) return status;
    }
    out.takes.push_back(std::move(sampled));
  }
  if (out.takes.empty()) return fail(ErrorCode::kNotFound, "no animation of the skeleton");
  return Status::success();
}

double Loader::metres_per_unit() const {
  switch (format_) {
    case SourceFormat::kBvh:
      return 0.0;  // BVH has no unit; CMU files are about 0.056 m/unit
    case SourceFormat::kFbx: {
      const double factor = metadata_number(*scene_, "UnitScaleFactor").value_or(0.0);
      return std::isfinite(factor) && factor > 0.0 ? 0.01 * factor : 0.0;
    }
    case SourceFormat::kGltf:
      return 1.0;
    case SourceFormat::kCollada:
      return 1.0;  // Assimp applied <unit meter> to the baked root
  }
  return 0.0;
}

Result<SourceScene> Loader::run() {
  Status status = check_input();
  if (status && format_ == SourceFormat::kBvh) status = read_bvh_timing();
  if (status && format_ == SourceFormat::kFbx) status = screen_fbx();
  if (status) status = read_scene();
  if (status) status = check_channels();
  if (status) status = flatten();
  if (!status) return status.error();
  bind_takes();
  mark_nodes();
  SourceScene out;
  out.file = file_;
  out.format = format_;
  out.declared_metres_per_unit = metres_per_unit();
  status = build_skeleton();
  if (status) status = build_rest(out);
  if (status) status = build_takes(out);
  if (!status) return status.error();
  return out;
}

}  // namespace

Result<SourceScene> load_source_scene(const std::filesystem::path& file,
                                      const SourceLoadOptions& options) {
  try {
    Loader loader(file, options);
    return loader.run();
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::kOutOfMemory, file.string() + ": out of memory");
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kInternal, file.string() + ": " + e.what());
  } catch (...) {
    return make_error(ErrorCode::kInternal, file.string() + ": unknown exception");
  }
}

}  // namespace flinch::tools
