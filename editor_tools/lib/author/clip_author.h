// SPDX-License-Identifier: MIT
// Authoring: turns the JSON sources of assets/library (clip_source.h) into clips of the canonical
// skeleton. Every channel (joint angles, pelvis offset and angles, each foot's spot, height and
// yaw) is a smooth curve through its keys (curve.h); joint angles become rotations by the
// convention of joint_angles.h; each frame's legs are then solved with two-bone IK so that a
// planted foot stays exactly on its spot, level and yawed as planted, and a stepping foot follows
// its swing arc and lands where its key says.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "editor_tools/lib/author/clip_source.h"
#include "editor_tools/lib/author/motion_checks.h"
#include "runtime/anim/clip.h"
#include "runtime/anim/library.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "runtime/core/result.h"

namespace flinch::tools {

inline constexpr float kAuthorFrameRate = 60.0f;  ///< [Units: Hz]
inline constexpr float kAuthorHeight = 1.75f;     ///< Body height of the skeleton. [Units: m]

/// The canonical skeleton clips are authored on: make_canonical_skeleton(
/// default_canonical_offsets(kAuthorHeight)).
Skeleton authoring_skeleton();

/// The neutral stance on a skeleton: where every clip starts and the idle loops around.
struct Stance {
  Vec3 pelvis_position = Vec3::Zero();
  Quat pelvis_rotation = Quat::Identity();
  std::array<Quat, kRoleCount> local{};      ///< Rotation of each joint that is not IK-driven.
  std::array<Vec3, kFootCount> foot_spot{};  ///< Ankle's ground point (y = 0). [Units: m]
  std::array<float, kFootCount> foot_yaw{};  ///< Toe-out. [Units: degrees]
  SoleModel sole;
  Pose pose{kRoleCount};  ///< The whole stance, legs solved.
};

/// Solves the stance: the pelvis height is the one that bends the knees by knee_flex.
Result<Stance> resolve_stance(const StanceSource& source, const Skeleton& skeleton);

/// One clip (or the idle loop) at kAuthorFrameRate. Errors name the file and the time, e.g. a
/// foot that the legs cannot reach.
Result<RawClip> author_clip(const ClipSource& source, const Stance& stance,
                            const Skeleton& skeleton);

/// Every source of a library folder: stance.json, idle.json and <clips>/*.json (clips/ for the
/// anticipation library, reactions/ for the hit reactions), sorted by file name so that the
/// library's clip order does not depend on the file system.
struct LibrarySources {
  StanceSource stance;
  ClipSource idle;
  std::vector<ClipSource> clips;
};
Result<LibrarySources> load_library_sources(const std::filesystem::path& folder,
                                            const std::string& clips = "clips");

struct LibraryBuildOptions {
  bool mirror = true;  ///< Add mirror_clip() of every clip whose source does not say otherwise.
  std::string clips = "clips";  ///< The subfolder of the library folder the clips are read from.
};

/// An authored library and, per clip, the source file it came from (for messages).
struct AuthoredLibrary {
  RawLibrary library;
  std::vector<std::string> clip_files;  ///< One per library clip; "<file> (mirrored)" for mirrors.
  Stance stance;
};

/// The idle first, then each clip followed by its mirror. The result validates.
Result<AuthoredLibrary> build_library(const LibrarySources& sources,
                                      const LibraryBuildOptions& options = {});

/// load_library_sources + build_library.
Result<AuthoredLibrary> author_library(const std::filesystem::path& folder,
                                       const LibraryBuildOptions& options = {});

}  // namespace flinch::tools
