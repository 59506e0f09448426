// SPDX-License-Identifier: MIT
// The import pipeline behind flinch-import: a mocap or model file (or a manifest of them) to
// canonical clips and a clip library.
//   load_source_scene -> units and axes -> role map -> Retargeter -> one RawClip per take.
// Every error message starts with the path of the file (or manifest) it is about.
#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "runtime/anim/clip.h"
#include "runtime/anim/joint_aliases.h"
#include "runtime/anim/library.h"
#include "runtime/anim/retarget.h"
#include "runtime/core/result.h"

namespace flinch::tools {

/// Up axis of a source file.
enum class UpAxis { kAuto, kY, kZ };

struct ImportOptions {
  /// Length unit: "auto", a name ("m", "cm", "mm", "inch", "cmu" = 0.0254 / 0.45 m, the CMU
  /// ASF/BVH unit) or a number of metres per unit. "auto" takes the file's declared unit (FBX,
  /// glTF) and otherwise the named unit that makes the rest skeleton closest to 1.7 m tall.
  /// [Default: "auto"]
  std::string unit = "auto";
  /// Up axis. kAuto: the mean-foot -> head direction of the rest skeleton, snapped to an axis.
  UpAxis up = UpAxis::kAuto;
  /// Forward axis ("+z", "-y", ...) or "auto": from the rest hips (left = thigh_r -> thigh_l).
  std::string forward = "auto";
  /// Explicit role map, {"pelvis": "Hips", ...}; overrides single roles of the detected map.
  std::vector<RoleAssignment> role_map;
  /// A JSON file holding such a map (read before `role_map`, which wins). Empty: none.
  std::filesystem::path role_map_file;
  /// Resample rate. [Units: Hz] [Default: 0 = the file's own rate, else 30]
  double fps = 0.0;
  /// Add a mirrored copy ("<name>_mirror") of every non-idle clip.
  bool mirror = false;
};

/// Which joint plays one role and how it was found, for the import report.
struct RoleReport {
  Role role = Role::kPelvis;
  std::string joint;  ///< The file's joint, or "flinch_derived_<role>" for a joint Flinch added.
  RoleMatch matched_by = RoleMatch::kNone;
};

/// Translation channels on joints below the root. Flinch's skeleton keeps its bone lengths, so a
/// translation that moves away from the joint's rest offset is not carried into the clip; a
/// constant one (Blender writes one on every joint) is the rest offset and loses nothing.
struct TranslationReport {
  int animated_joints = 0;  ///< Joints whose translation leaves their rest offset by > 0.1 mm.
  std::string worst_joint;  ///< The one that leaves it most.
  double worst_m = 0.0;     ///< By how much. [Units: m]
};

/// What was decided for one file, for the import report.
struct FileReport {
  std::filesystem::path file;
  std::string convention;   ///< Naming convention id of the role map ("cmu_3dsmax").
  std::string unit;         ///< Unit name ("cmu", "cm", "m", or the number given).
  std::string unit_source;  ///< "option", "declared" (by the file) or "auto".
  double metres_per_unit = 1.0;
  std::string up_axis;              ///< The file's axis that became +Y ("+y", "+z", ...).
  std::string forward_axis;         ///< The file's axis that became +Z.
  std::string axes_source;          ///< "option" or "auto".
  float pelvis_rest_height = 0.0f;  ///< After conversion. [Units: m]
  std::vector<RoleReport> roles;    ///< One per role, in role order.
  TranslationReport translations;
};

/// "by name", "by geometry", "derived", "explicit" or "unmapped".
std::string_view role_match_label(RoleMatch how);

struct ImportedClipReport {
  std::string clip;  ///< Clip name in the library.
  std::string take;  ///< Take name in the file.
  FileReport file;
  int frames = 0;
  float frame_rate = 0.0f;
  float duration = 0.0f;  ///< [Units: s]
  bool mirrored = false;
};

/// One imported file: its canonical skeleton and one clip per take.
struct ImportedClips {
  RawSkeleton skeleton;  ///< Canonical; built from the file's rest pose (DESIGN §3 retargeting).
  float pelvis_rest_height = 0.0f;  ///< [Units: m]
  std::vector<RawClip> clips;       ///< "<file stem>", or "<file stem>/<take>" for several takes
  std::vector<std::string> takes;   ///< The take each clip came from.
  std::vector<ImportedClipReport> reports;  ///< One per clip.
  FileReport report;
};

/// Imports every take of one file (see the pipeline above). options.mirror adds mirrored copies.
Result<ImportedClips> import_file(const std::filesystem::path& file,
                                  const ImportOptions& options = {});

/// Several files into one library: the first file's canonical skeleton is the library's; later
/// clips keep their canonical rotations and scale their root translation by the ratio of pelvis
/// rest heights. Clips get no tags.
Result<RawLibrary> import_files(std::span<const std::filesystem::path> files,
                                const ImportOptions& options = {},
                                std::vector<ImportedClipReport>* reports = nullptr);

/// A library from a manifest (JSON):
///   { "unit": "auto", "up": "auto|y|z", "forward": "auto|+z|...", "fps": 0,
///     "role_map": {...} | "role_map_file": "map.json", "mirror": false,
///     "clips": [ { "file": "relative/to/manifest.bvh", "take": "optional", "name": "...",
///                  "frames": [first, last], "region": "head|trunk|pelvis|legs",
///                  "direction":
///                  "front|front_left|left|back_left|back|back_right|right|front_right",
///                  "intensity": "mild|exaggerated", "action": "...", "apex": 0.4,
///                  "ends_at_stance": true, "idle": false, "loop": false } ] }
/// Only "file" is required in a clip. frames are inclusive indices into the take; apex is in
/// seconds from the clip's start; "loop" defaults to "idle". Unknown keys, wrong types and out of
/// range values are errors naming the key and the clip index. `mirror_override` ORs the
/// manifest's "mirror".
Result<RawLibrary> import_manifest(const std::filesystem::path& manifest,
                                   std::vector<ImportedClipReport>* reports = nullptr,
                                   bool mirror_override = false);

/// Parses a JSON role map object ({"role": "joint", ...}). Errors start with `where`.
Result<std::vector<RoleAssignment>> parse_role_map(const nlohmann::json& object,
                                                   const std::string& where);

/// Metres per unit for a unit option ("cm", "0.01"); nullopt for "auto" (no error) — errors for
/// anything else that is not a positive finite number or a known name.
Result<std::optional<double>> parse_unit(const std::string& unit);

}  // namespace flinch::tools
