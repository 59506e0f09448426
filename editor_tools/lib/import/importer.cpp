// SPDX-License-Identifier: MIT
#include "editor_tools/lib/import/importer.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "editor_tools/lib/import/source_scene.h"

namespace flinch::tools {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

struct NamedUnit {
  std::string_view name;
  double metres;
};

// CMU's ASF length unit is 1/0.45 inch (the ASF header's "length 0.45" scales inches to it).
constexpr std::array<NamedUnit, 5> kUnits = {
    {{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"inch", 0.0254}, {"cmu", 0.0254 / 0.45}}};

constexpr double kTypicalHeight = 1.7;  // [m] what "auto" aims the rest skeleton at

Error at_file(const fs::path& file, const Error& e) {
  const std::string prefix = file.string();
  if (e.message.starts_with(prefix)) return e;
  return make_error(e.code, prefix + ": " + e.message);
}

Error file_error(const fs::path& file, ErrorCode code, const std::string& what) {
  return make_error(code, file.string() + ": " + what);
}

std::string format_number(double v) {
  std::array<char, 32> buffer{};
  const auto r = std::to_chars(buffer.data(), buffer.data() + buffer.size(), v);
  return std::string(buffer.data(), r.ptr);
}

// --- axes -----------------------------------------------------------------------------------

/// The signed coordinate axis nearest to v.
Vec3 snap_to_axis(const Vec3& v) {
  Eigen::Index i = 0;
  v.cwiseAbs().maxCoeff(&i);
  Vec3 axis = Vec3::Zero();
  axis[i] = v[i] < 0.0f ? -1.0f : 1.0f;
  return axis;
}

std::string axis_name(const Vec3& axis) {
  Eigen::Index i = 0;
  axis.cwiseAbs().maxCoeff(&i);
  return std::string(axis[i] < 0.0f ? "-" : "+") + "xyz"[i];
}

std::optional<Vec3> parse_axis(const std::string& text) {
  if (text.size() != 2 || (text[0] != '+' && text[0] != '-')) return std::nullopt;
  const size_t i = std::string_view("xyz").find(static_cast<char>(std::tolower(text[1])));
  if (i == std::string_view::npos) return std::nullopt;
  Vec3 axis = Vec3::Zero();
  axis[static_cast<Eigen::Index>(i)] = text[0] == '-' ? -1.0f : 1.0f;
  return axis;
}

/// File-to-Flinch conversion: p' = scale · rotation · p, R' = rotation · R (world basis change).
struct Conversion {
  Quat rotation = Quat::Identity();
  float scale = 1.0f;
};

Transform convert_root(const Conversion& c, const Transform& t) {
  return {(c.rotation * t.rotation).normalized(), c.scale * (c.rotation * t.translation)};
}

/// Model-space transforms of every joint from local ones, converted on the way.
void to_model_space(const std::vector<SourceJoint>& joints, const Conversion& c,
                    std::span<const Transform> local, std::span<Transform> out) {
  for (size_t j = 0; j < joints.size(); ++j) {
    const int p = joints[j].parent;
    if (p < 0) {
      out[j] = convert_root(c, local[j]);
    } else {
      const Transform& parent = out[static_cast<size_t>(p)];
      out[j].rotation = (parent.rotation * local[j].rotation).normalized();
      out[j].translation = parent.rotation * (c.scale * local[j].translation) + parent.translation;
    }
  }
}

SourceSkeleton source_skeleton(const SourceScene& scene, const Conversion& c) {
  SourceSkeleton s;
  std::vector<Transform> local;
  for (const SourceJoint& j : scene.joints) {
    s.names.push_back(j.name);
    s.parents.push_back(j.parent);
    local.push_back(j.rest_local);
  }
  s.rest_global.resize(local.size());
  to_model_space(scene.joints, c, local, s.rest_global);
  return s;
}

Vec3 rest_position(const SourceSkeleton& s, const RoleMap& map, Role r) {
  return s.rest_global[static_cast<size_t>(map.joint(r))].translation;
}

/// Chooses the axis conversion (step 2): explicit options, else from the rest skeleton.
Result<Conversion> choose_axes(const SourceSkeleton& raw, const RoleMap& map,
                               const ImportOptions& options, FileReport& report) {
  const Vec3 feet =
      0.5f * (rest_position(raw, map, Role::kFootL) + rest_position(raw, map, Role::kFootR));
  Vec3 up = snap_to_axis(rest_position(raw, map, Role::kHead) - feet);
  if (options.up == UpAxis::kY) up = Vec3::UnitY();
  if (options.up == UpAxis::kZ) up = Vec3::UnitZ();
  Vec3 left;
  if (options.forward != "auto") {
    const auto forward = parse_axis(options.forward);
    if (!forward) {
      return make_error(
          ErrorCode::kInvalidArgument,
          "forward axis '" + options.forward + "' is not one of auto, +x, -x, +y, -y, +z, -z");
    }
    left = up.cross(*forward);  // Flinch: left = up × forward (X = Y × Z)
  } else {
    left = snap_to_axis(rest_position(raw, map, Role::kThighL) -
                        rest_position(raw, map, Role::kThighR));
  }
  if (left.norm() < 0.5f || std::abs(left.dot(up)) > 0.5f) {
    return make_error(ErrorCode::kInvalidArgument,
                      "cannot build the axes: up " + axis_name(up) + " and left " +
                          axis_name(left) + " are not perpendicular (pass --up and --forward)");
  }
  const Vec3 forward = left.cross(up);
  Eigen::Matrix3f m;
  m.row(0) = left;
  m.row(1) = up;
  m.row(2) = forward;
  report.up_axis = axis_name(up);
  report.forward_axis = axis_name(forward);
  report.axes_source = options.up == UpAxis::kAuto && options.forward == "auto" ? "auto" : "option";
  Conversion c;
  c.rotation = Quat(m).normalized();
  return c;
}

/// Step 2, units: explicit option, else the file's declared unit, else the named unit that makes
/// the rest skeleton closest to 1.7 m tall (compared as ratios: 4 m is nearer than 0.1 m).
Result<double> choose_unit(const SourceScene& scene, const SourceSkeleton& raw, const Vec3& up,
                           const ImportOptions& options, FileReport& report) {
  auto parsed = parse_unit(options.unit);
  if (!parsed.ok()) return parsed.error();
  if (parsed->has_value()) {
    report.unit = options.unit;
    report.unit_source = "option";
    return **parsed;
  }
  for (const NamedUnit& u : kUnits) {
    if (scene.declared_metres_per_unit > 0.0 &&
        std::abs(u.metres - scene.declared_metres_per_unit) <= 1e-9 * u.metres) {
      report.unit = std::string(u.name);
      report.unit_source = "declared";
      return u.metres;
    }
  }
  if (scene.declared_metres_per_unit > 0.0) {
    report.unit = format_number(scene.declared_metres_per_unit);
    report.unit_source = "declared";
    return scene.declared_metres_per_unit;
  }
  float lo = 1e30f, hi = -1e30f;
  for (const Transform& t : raw.rest_global) {
    lo = std::min(lo, t.translation.dot(up));
    hi = std::max(hi, t.translation.dot(up));
  }
  const double height = static_cast<double>(hi - lo);
  if (!(height > 0.0)) return make_error(ErrorCode::kInvalidArgument, "the rest skeleton is flat");
  const NamedUnit* best = &kUnits[0];
  for (const NamedUnit& u : kUnits) {
    auto miss = [&](const NamedUnit& x) {
      return std::abs(std::log(height * x.metres / kTypicalHeight));
    };
    if (miss(u) < miss(*best)) best = &u;
  }
  report.unit = std::string(best->name);
  report.unit_source = "auto";
  return best->metres;
}

// --- role map -------------------------------------------------------------------------------

Result<Json> read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return file_error(file, ErrorCode::kNotFound, "cannot open the file");
  try {
    return Json::parse(in);
  } catch (const Json::exception& e) {
    return file_error(file, ErrorCode::kCorruptData, std::string("not valid JSON: ") + e.what());
  }
}

Result<std::vector<RoleAssignment>> role_assignments(const ImportOptions& options) {
  std::vector<RoleAssignment> out;
  if (!options.role_map_file.empty()) {
    auto json = read_json(options.role_map_file);
    if (!json.ok()) return json.error();
    auto parsed = parse_role_map(*json, options.role_map_file.string());
    if (!parsed.ok()) return parsed.error();
    out = std::move(parsed).value();
  }
  out.insert(out.end(), options.role_map.begin(), options.role_map.end());
  return out;
}

// --- takes ----------------------------------------------------------------------------------

std::string clip_name(const fs::path& file, const SourceScene& scene, const SourceTake& take,
                      size_t index) {
  const std::string stem = file.stem().string();
  if (scene.takes.size() == 1) return stem;
  return stem + "/" + (take.name.empty() ? "take" + std::to_string(index) : take.name);
}

Result<RawClip> retarget_take(const SourceScene& scene, const SourceTake& take, const Conversion& c,
                              const Retargeter& retargeter) {
  const size_t n = scene.joints.size();
  RawClip clip;
  clip.frame_rate = static_cast<float>(take.frame_rate);
  clip.root_translations.reserve(static_cast<size_t>(take.frame_count));
  clip.rotations.reserve(static_cast<size_t>(take.frame_count) * kRoleCount);
  std::vector<Transform> model(n);
  Pose pose(kRoleCount);
  for (int f = 0; f < take.frame_count; ++f) {
    const std::span<const Transform> local(&take.at(f, 0, static_cast<int>(n)), n);
    to_model_space(scene.joints, c, local, model);
    retargeter.retarget(model, pose);
    const bool finite = is_finite(pose.root_translation) &&
                        std::all_of(pose.rotations.begin(), pose.rotations.end(),
                                    [](const Quat& q) { return is_finite(q); });
    if (!finite) {
      return make_error(ErrorCode::kCorruptData, "take '" + take.name + "' frame " +
                                                     std::to_string(f) +
                                                     ": NaN or Inf in the retargeted pose");
    }
    clip.root_translations.push_back(pose.root_translation);
    clip.rotations.insert(clip.rotations.end(), pose.rotations.begin(), pose.rotations.end());
  }
  return clip;
}

Status check_take_timing(const SourceTake& take) {
  if (!std::isfinite(take.frame_rate) || take.frame_rate <= 0.0) {
    return make_error(ErrorCode::kCorruptData, "take '" + take.name + "' has a zero frame rate");
  }
  if (take.frame_count < 2) {
    return make_error(ErrorCode::kCorruptData, "take '" + take.name + "' has " +
                                                   std::to_string(take.frame_count) +
                                                   " frame(s); a clip needs at least 2");
  }
  return Status::success();
}

/// The scene with the joints Flinch derived appended: each holds its rest transform on every
/// frame, so it moves rigidly with its parent.
SourceScene with_added_joints(const SourceScene& scene, std::span<const AddedJoint> added) {
  SourceScene out = scene;
  for (const AddedJoint& a : added) out.joints.push_back({a.name, a.parent, a.rest_local});
  const size_t before = scene.joints.size(), after = out.joints.size();
  for (SourceTake& take : out.takes) {
    std::vector<Transform> local;
    local.reserve(static_cast<size_t>(take.frame_count) * after);
    for (int f = 0; f < take.frame_count; ++f) {
      const auto frame = take.local.begin() + static_cast<std::ptrdiff_t>(f * before);
      local.insert(local.end(), frame, frame + static_cast<std::ptrdiff_t>(before));
      for (size_t j = before; j < after; ++j) local.push_back(out.joints[j].rest_local);
    }
    take.local = std::move(local);
  }
  return out;
}

std::vector<RoleReport> role_report(const SourceScene& scene, const RoleMap& map) {
  std::vector<RoleReport> out;
  for (Role r : all_roles()) {
    const int j = map.joint(r);
    out.push_back({r, j >= 0 ? scene.joints[static_cast<size_t>(j)].name : "", map.how(r)});
  }
  return out;
}

/// How far the translations of the joints below the root leave their rest offsets.
TranslationReport translation_report(const SourceScene& scene, double metres_per_unit) {
  constexpr double kMoved = 1e-4;  // [Units: m]
  TranslationReport out;
  const int n = static_cast<int>(scene.joints.size());
  for (int j = 0; j < n; ++j) {
    if (scene.joints[static_cast<size_t>(j)].parent < 0) continue;
    const Vec3& rest = scene.joints[static_cast<size_t>(j)].rest_local.translation;
    double worst = 0.0;
    for (const SourceTake& take : scene.takes) {
      for (int f = 0; f < take.frame_count; ++f) {
        const double d = static_cast<double>((take.at(f, j, n).translation - rest).norm());
        worst = std::max(worst, d * metres_per_unit);
      }
    }
    if (worst <= kMoved) continue;
    ++out.animated_joints;
    if (worst > out.worst_m) {
      out.worst_m = worst;
      out.worst_joint = scene.joints[static_cast<size_t>(j)].name;
    }
  }
  return out;
}

Result<ImportedClips> import_scene(const fs::path& file, const SourceScene& file_scene,
                                   const ImportOptions& options) {
  ImportedClips out;
  FileReport& report = out.report;
  report.file = file;
  auto assignments = role_assignments(options);
  if (!assignments.ok()) return assignments.error();
  std::vector<AddedJoint> added;
  auto map =
      map_roles(source_skeleton(file_scene, Conversion{}), *assignments, file.string(), &added);
  if (!map.ok()) return map.error();
  std::optional<SourceScene> with_added;
  const SourceScene& scene =
      added.empty() ? file_scene : with_added.emplace(with_added_joints(file_scene, added));
  const SourceSkeleton raw = source_skeleton(scene, Conversion{});
  report.convention = map->convention;
  report.roles = role_report(scene, *map);
  auto axes = choose_axes(raw, *map, options, report);
  if (!axes.ok()) return at_file(file, axes.error());
  Conversion c = *axes;
  auto unit = choose_unit(scene, raw, c.rotation.conjugate() * kUp, options, report);
  if (!unit.ok()) return at_file(file, unit.error());
  report.metres_per_unit = *unit;
  report.translations = translation_report(file_scene, *unit);
  c.scale = static_cast<float>(*unit);
  auto retargeter = Retargeter::build(source_skeleton(scene, c), *map);
  if (!retargeter.ok()) return at_file(file, retargeter.error());
  auto skeleton = make_canonical_skeleton(retargeter->canonical_offsets());
  if (!skeleton.ok()) return at_file(file, skeleton.error());
  out.skeleton = skeleton->to_raw();
  out.pelvis_rest_height = retargeter->pelvis_rest_height();
  report.pelvis_rest_height = out.pelvis_rest_height;
  for (size_t t = 0; t < scene.takes.size(); ++t) {
    const SourceTake& take = scene.takes[t];
    if (Status s = check_take_timing(take); !s) return at_file(file, s.error());
    auto clip = retarget_take(scene, take, c, *retargeter);
    if (!clip.ok()) return at_file(file, clip.error());
    clip->name = clip_name(file, scene, take, t);
    out.clips.push_back(std::move(clip).value());
    out.takes.push_back(take.name);
  }
  return out;
}

ImportedClipReport make_report(const RawClip& clip, const std::string& take, const FileReport& file,
                               bool mirrored) {
  return {clip.name, take, file, clip.frame_count(), clip.frame_rate, clip.duration(), mirrored};
}

void add_mirrors(std::vector<RawClip>& clips, std::vector<ImportedClipReport>* reports) {
  const size_t n = clips.size();
  for (size_t i = 0; i < n; ++i) {
    if (clips[i].tags.is_idle) continue;
    clips.push_back(mirror_clip(clips[i]));
    if (reports != nullptr) {
      ImportedClipReport r = (*reports)[i];
      r.clip = clips.back().name;
      r.mirrored = true;
      reports->push_back(std::move(r));
    }
  }
}

// --- manifest -------------------------------------------------------------------------------

/// Reads the manifest's JSON with errors that name the manifest, the clip index and the key.
class ManifestReader {
 public:
  explicit ManifestReader(fs::path path) : path_(std::move(path)) {}

  Error fail(const std::string& where, const std::string& what) const {
    return file_error(path_, ErrorCode::kInvalidArgument, where + what);
  }

  Status check_keys(const Json& object, std::span<const std::string_view> allowed,
                    const std::string& where) const {
    if (!object.is_object()) return fail(where, "must be a JSON object");
    for (const auto& item : object.items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
        return fail(where, "unknown key '" + item.key() + "'");
      }
    }
    return Status::success();
  }

  template <typename T>
  Result<std::optional<T>> get(const Json& object, const char* key,
                               const std::string& where) const {
    const auto it = object.find(key);
    if (it == object.end()) return std::optional<T>();
    try {
      return std::optional<T>(it->get<T>());
    } catch (const Json::exception&) {
      return fail(where, "key '" + std::string(key) + "' has the wrong type (" +
                             std::string(it->type_name()) + ")");
    }
  }

  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

Result<ImportOptions> manifest_options(const ManifestReader& reader, const Json& root) {
  static constexpr std::array<std::string_view, 8> kKeys = {
      "unit", "up", "forward", "fps", "role_map", "role_map_file", "mirror", "clips"};
  if (Status s = reader.check_keys(root, kKeys, "manifest: "); !s) return s.error();
  ImportOptions o;
  const std::string where = "manifest: ";
  auto unit = reader.get<std::string>(root, "unit", where);
  auto up = reader.get<std::string>(root, "up", where);
  auto forward = reader.get<std::string>(root, "forward", where);
  auto fps = reader.get<double>(root, "fps", where);
  auto mirror = reader.get<bool>(root, "mirror", where);
  auto map_file = reader.get<std::string>(root, "role_map_file", where);
  for (const auto* r : {&unit, &up, &forward, &map_file}) {
    if (!r->ok()) return r->error();
  }
  if (!fps.ok()) return fps.error();
  if (!mirror.ok()) return mirror.error();
  if (*unit) o.unit = **unit;
  if (auto u = parse_unit(o.unit); !u.ok())
    return reader.fail(where, "key 'unit': " + u.error().message);
  if (*up) {
    if (**up == "auto")
      o.up = UpAxis::kAuto;
    else if (**up == "y")
      o.up = UpAxis::kY;
    else if (**up == "z")
      o.up = UpAxis::kZ;
    else
      return reader.fail(where, "key 'up' is '" + **up + "', not one of auto, y, z");
  }
  if (*forward) {
    if (**forward != "auto" && !parse_axis(**forward)) {
      return reader.fail(where, "key 'forward' is '" + **forward + "', not auto or +x..-z");
    }
    o.forward = **forward;
  }
  if (*fps) {
    if (!std::isfinite(**fps) || **fps < 0.0 || **fps > 1000.0) {
      return reader.fail(where, "key 'fps' is " + format_number(**fps) + ", not in [0, 1000]");
    }
    o.fps = **fps;
  }
  o.mirror = mirror->value_or(false);
  if (*map_file) o.role_map_file = reader.path().parent_path() / **map_file;
  if (const auto it = root.find("role_map"); it != root.end()) {
    auto parsed = parse_role_map(*it, reader.path().string() + ": manifest: key 'role_map'");
    if (!parsed.ok()) return parsed.error();
    o.role_map = std::move(parsed).value();
  }
  return o;
}

/// One clips[] entry applied to the imported file.
Result<RawClip> manifest_clip(const ManifestReader& reader, const Json& entry, size_t index,
                              const ImportedClips& imported, const fs::path& file,
                              std::string& take_name) {
  const std::string where = "clips[" + std::to_string(index) + "]: ";
  auto take = reader.get<std::string>(entry, "take", where);
  if (!take.ok()) return take.error();
  size_t t = 0;
  if (*take) {
    const auto it = std::find(imported.takes.begin(), imported.takes.end(), **take);
    if (it == imported.takes.end()) {
      std::string all;
      for (const auto& n : imported.takes) all += (all.empty() ? "'" : ", '") + n + "'";
      return reader.fail(where, "key 'take': '" + **take + "' is not a take of " + file.string() +
                                    " (takes: " + all + ")");
    }
    t = static_cast<size_t>(it - imported.takes.begin());
  } else if (imported.takes.size() > 1) {
    return reader.fail(where, file.string() + " has " + std::to_string(imported.takes.size()) +
                                  " takes: name one with key 'take'");
  }
  take_name = imported.takes[t];
  RawClip clip = imported.clips[t];
  if (const auto it = entry.find("frames"); it != entry.end()) {
    const int count = clip.frame_count();
    if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number_integer() ||
        !(*it)[1].is_number_integer()) {
      return reader.fail(where, "key 'frames' must be [first, last], two integers");
    }
    const int64_t first = (*it)[0].get<int64_t>(), last = (*it)[1].get<int64_t>();
    if (first < 0 || last >= count || last <= first) {
      return reader.fail(where, "key 'frames' [" + std::to_string(first) + ", " +
                                    std::to_string(last) + "] is outside take '" + take_name +
                                    "' (" + std::to_string(count) + " frames: 0.." +
                                    std::to_string(count - 1) + ") or has fewer than 2 frames");
    }
    const size_t f0 = static_cast<size_t>(first), f1 = static_cast<size_t>(last) + 1;
    clip.root_translations.assign(
        imported.clips[t].root_translations.begin() + static_cast<long>(f0),
        imported.clips[t].root_translations.begin() + static_cast<long>(f1));
    clip.rotations.assign(imported.clips[t].rotations.begin() + static_cast<long>(f0 * kRoleCount),
                          imported.clips[t].rotations.begin() + static_cast<long>(f1 * kRoleCount));
  }
  return clip;
}

/// The tag keys of a clips[] entry.
Status manifest_tags(const ManifestReader& reader, const Json& entry, size_t index, RawClip& clip) {
  const std::string where = "clips[" + std::to_string(index) + "]: ";
  auto name = reader.get<std::string>(entry, "name", where);
  auto region = reader.get<std::string>(entry, "region", where);
  auto direction = reader.get<std::string>(entry, "direction", where);
  auto intensity = reader.get<std::string>(entry, "intensity", where);
  auto action = reader.get<std::string>(entry, "action", where);
  auto apex = reader.get<double>(entry, "apex", where);
  auto stance = reader.get<bool>(entry, "ends_at_stance", where);
  auto idle = reader.get<bool>(entry, "idle", where);
  auto loop = reader.get<bool>(entry, "loop", where);
  for (const auto* r : {&name, &region, &direction, &intensity, &action}) {
    if (!r->ok()) return r->error();
  }
  for (const auto* r : {&stance, &idle, &loop}) {
    if (!r->ok()) return r->error();
  }
  if (!apex.ok()) return apex.error();
  if (*name) {
    if ((*name)->empty()) return reader.fail(where, "key 'name' is empty");
    clip.name = **name;
  }
  auto bad_enum = [&](const char* key, const std::string& value, const char* allowed) {
    return reader.fail(where,
                       "key '" + std::string(key) + "' is '" + value + "', not one of " + allowed);
  };
  if (*region) {
    const auto r = region_from_string(**region);
    if (!r) return bad_enum("region", **region, "head, trunk, pelvis, legs");
    clip.tags.region = *r;
  }
  if (*direction) {
    const auto d = direction_from_string(**direction);
    if (!d) {
      return bad_enum("direction", **direction,
                      "front, front_left, left, back_left, back, back_right, right, front_right");
    }
    clip.tags.direction = *d;
  }
  if (*intensity) {
    const auto i = intensity_from_string(**intensity);
    if (!i) return bad_enum("intensity", **intensity, "mild, exaggerated");
    clip.tags.intensity = *i;
  }
  if (*action) clip.tags.action = **action;
  if (*apex) {
    if (!std::isfinite(**apex) || **apex < 0.0 ||
        **apex > static_cast<double>(clip.duration()) + 1e-4) {
      return reader.fail(where, "key 'apex' is " + format_number(**apex) +
                                    " s, outside the clip (0.." +
                                    format_number(static_cast<double>(clip.duration())) + " s)");
    }
    clip.tags.apex_time = static_cast<float>(**apex);
  }
  if (*stance) clip.tags.ends_at_stance = **stance;
  clip.tags.is_idle = idle->value_or(false);
  clip.looping = loop->value_or(clip.tags.is_idle);
  return Status::success();
}

/// Library assembly (step 5): the first source's skeleton, later clips' roots scaled by the
/// ratio of pelvis rest heights so they move by the library character's leg length.
class LibraryBuilder {
 public:
  void add(RawClip clip, const ImportedClips& source) {
    if (library_.skeleton.names.empty()) {
      library_.skeleton = source.skeleton;
      height_ = source.pelvis_rest_height;
    }
    const float ratio = height_ / source.pelvis_rest_height;
    if (ratio != 1.0f) {
      for (Vec3& p : clip.root_translations) p *= ratio;
    }
    library_.clips.push_back(std::move(clip));
  }
  RawLibrary& library() { return library_; }

 private:
  RawLibrary library_;
  float height_ = 1.0f;
};

}  // namespace

Result<std::optional<double>> parse_unit(const std::string& unit) {
  if (unit == "auto") return std::optional<double>();
  for (const NamedUnit& u : kUnits) {
    if (unit == u.name) return std::optional<double>(u.metres);
  }
  double value = 0.0;
  const auto r = std::from_chars(unit.data(), unit.data() + unit.size(), value);
  if (r.ec != std::errc() || r.ptr != unit.data() + unit.size() || !std::isfinite(value) ||
      value <= 0.0) {
    return make_error(
        ErrorCode::kInvalidArgument,
        "unit '" + unit + "' is not auto, m, cm, mm, inch, cmu or a positive number of metres");
  }
  return std::optional<double>(value);
}

Result<std::vector<RoleAssignment>> parse_role_map(const Json& object, const std::string& where) {
  if (!object.is_object()) {
    return make_error(ErrorCode::kInvalidArgument,
                      where + ": the role map must be a JSON object {\"role\": \"joint\"}");
  }
  std::vector<RoleAssignment> out;
  for (const auto& item : object.items()) {
    if (!role_from_name(item.key())) {
      return make_error(ErrorCode::kNotFound, where + ": unknown role '" + item.key() + "'");
    }
    if (!item.value().is_string()) {
      return make_error(ErrorCode::kInvalidArgument,
                        where + ": role '" + item.key() + "' must name a joint (a string)");
    }
    out.push_back({item.key(), item.value().get<std::string>()});
  }
  return out;
}

Result<ImportedClips> import_file(const fs::path& file, const ImportOptions& options) {
  if (!std::isfinite(options.fps) || options.fps < 0.0) {
    return file_error(file, ErrorCode::kInvalidArgument,
                      "fps " + format_number(options.fps) + " is negative or not finite");
  }
  SourceLoadOptions load;
  load.resample_rate = options.fps;
  auto scene = load_source_scene(file, load);
  if (!scene.ok()) return at_file(file, scene.error());
  auto imported = import_scene(file, *scene, options);
  if (!imported.ok()) return imported.error();
  ImportedClips& out = *imported;
  for (size_t i = 0; i < out.clips.size(); ++i) {
    out.reports.push_back(make_report(out.clips[i], out.takes[i], out.report, false));
  }
  if (options.mirror) add_mirrors(out.clips, &out.reports);
  return imported;
}

Result<RawLibrary> import_files(std::span<const fs::path> files, const ImportOptions& options,
                                std::vector<ImportedClipReport>* reports) {
  if (files.empty()) return make_error(ErrorCode::kInvalidArgument, "no input files");
  LibraryBuilder builder;
  for (const fs::path& file : files) {
    auto imported = import_file(file, options);
    if (!imported.ok()) return imported.error();
    for (RawClip& clip : imported->clips) builder.add(std::move(clip), *imported);
    if (reports != nullptr) {
      reports->insert(reports->end(), imported->reports.begin(), imported->reports.end());
    }
  }
  if (Status s = builder.library().validate(); !s) return at_file(files.front(), s.error());
  return std::move(builder.library());
}

Result<RawLibrary> import_manifest(const fs::path& manifest,
                                   std::vector<ImportedClipReport>* reports, bool mirror_override) {
  auto root = read_json(manifest);
  if (!root.ok()) return root.error();
  const ManifestReader reader(manifest);
  auto options = manifest_options(reader, *root);
  if (!options.ok()) return options.error();
  const auto clips = root->find("clips");
  if (clips == root->end() || !clips->is_array() || clips->empty()) {
    return reader.fail("manifest: ", "key 'clips' must be a non-empty array");
  }
  static constexpr std::array<std::string_view, 13> kClipKeys = {
      "file",   "take", "name",           "frames", "region", "direction", "intensity",
      "action", "apex", "ends_at_stance", "idle",   "loop",   "comment"};
  std::map<fs::path, ImportedClips> cache;  // a file named by several clips is imported once
  LibraryBuilder builder;
  std::vector<ImportedClipReport> local_reports;
  std::set<std::string> names;
  for (size_t i = 0; i < clips->size(); ++i) {
    const Json& entry = (*clips)[i];
    const std::string where = "clips[" + std::to_string(i) + "]: ";
    if (Status s = reader.check_keys(entry, kClipKeys, where); !s) return s.error();
    auto file_key = reader.get<std::string>(entry, "file", where);
    if (!file_key.ok()) return file_key.error();
    if (!*file_key) return reader.fail(where, "key 'file' is required");
    const fs::path file = manifest.parent_path() / **file_key;
    auto cached = cache.find(file);
    if (cached == cache.end()) {
      ImportOptions per_file = *options;
      per_file.mirror = false;
      auto imported = import_file(file, per_file);
      if (!imported.ok()) {
        return make_error(imported.error().code,
                          manifest.string() + ": " + where + imported.error().message);
      }
      cached = cache.emplace(file, std::move(imported).value()).first;
    }
    std::string take;
    auto clip = manifest_clip(reader, entry, i, cached->second, file, take);
    if (!clip.ok()) return clip.error();
    if (Status s = manifest_tags(reader, entry, i, *clip); !s) return s.error();
    if (!names.insert(clip->name).second) {
      return reader.fail(where, "clip name '" + clip->name +
                                    "' is already used by an earlier clip (set key 'name')");
    }
    local_reports.push_back(make_report(*clip, take, cached->second.report, false));
    builder.add(std::move(clip).value(), cached->second);
  }
  if (options->mirror || mirror_override) add_mirrors(builder.library().clips, &local_reports);
  if (Status s = builder.library().validate(); !s) return at_file(manifest, s.error());
  if (reports != nullptr)
    reports->insert(reports->end(), local_reports.begin(), local_reports.end());
  return std::move(builder.library());
}

std::string_view role_match_label(RoleMatch how) {
  switch (how) {
    case RoleMatch::kName:
      return "by name";
    case RoleMatch::kGeometry:
      return "by geometry";
    case RoleMatch::kDerived:
      return "derived";
    case RoleMatch::kExplicit:
      return "explicit";
    case RoleMatch::kNone:
      break;
  }
  return "unmapped";
}

}  // namespace flinch::tools
