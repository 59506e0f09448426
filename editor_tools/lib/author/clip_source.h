// SPDX-License-Identifier: MIT
// The animator-facing sources of the default library, as parsed from JSON
// (assets/library/README.md is the format's reference): the neutral stance, the idle loop and one
// file per anticipation clip. Parsing checks the format only (field names, types, ranges, key
// order); every error names the file, the key index and the field, e.g.
// "clips/duck.json: keys[2].joints.spine.flex: 200 is outside [-180, 180]".
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/anim/clip_tags.h"
#include "runtime/anim/humanoid.h"
#include "runtime/anim/joint_angles.h"
#include "runtime/core/result.h"

namespace flinch::tools {

/// The channels one key sets, by AngleChannel; a channel a key leaves out passes through it.
using KeyedAngles = std::array<std::optional<float>, kAngleChannelCount>;

enum class FootKeyKind : uint8_t {
  kPlanted,  ///< "planted": on the ground, where it already is, at the key's time.
  kStep,     ///< {"step_to": [x, z], "lift", "yaw"}: lands on a new spot at the key's time.
  kRaise,    ///< {"lift": h}: held in the air h above its spot at the key's time.
};

struct FootKey {
  FootKeyKind kind = FootKeyKind::kPlanted;
  float step_x = 0.0f;  ///< Landing spot, offset from the stance spot. [Units: m]
  float step_z = 0.0f;  ///< [Units: m]
  float yaw = 0.0f;     ///< Toe-out at landing, relative to the stance. [Units: degrees]
  float lift = 0.0f;    ///< Step: clearance of the swing arc; raise: height. [Units: m]
};

inline constexpr int kFootCount = 2;  ///< 0 = left, 1 = right.

struct SourceKey {
  float time = 0.0f;  ///< [Units: s]
  std::map<Role, KeyedAngles> joints;
  std::array<std::optional<float>, 3> pelvis_offset;  ///< x, y, z. [Units: m]
  KeyedAngles pelvis;
  std::array<std::optional<FootKey>, kFootCount> feet;
};

struct ClipSource {
  std::string file;  ///< As given to the parser; starts every error message.
  std::string name;
  ClipTags tags;
  float duration = 0.0f;  ///< [Units: s]
  bool loop = false;      ///< The idle loop.
  bool mirror = true;     ///< Whether the library also gets mirror_clip() of this clip.
  std::vector<SourceKey> keys;
};

struct StanceSource {
  std::string file;
  float knee_flex = 6.0f;     ///< Knee bend that sets the pelvis height. [Units: degrees]
  float pelvis_flex = 0.0f;   ///< Forward tilt of the pelvis. [Units: degrees]
  float foot_width = 0.19f;   ///< Distance between the two ankle centres. [Units: m]
  float foot_forward = 0.0f;  ///< Ankles' z relative to the pelvis (the COM sits forward of
                              ///< the ankles when this is negative). [Units: m]
  float toe_out = 7.0f;       ///< Each foot's yaw, toes out. [Units: degrees]
  /// Rotation of every joint relative to the T-pose rest; left and right mirror each other.
  std::array<JointAngles, kRoleCount> joints{};
};

/// `idle` selects the idle file's rules: "loop": true, no tags, apex or end flag, only planted
/// feet. `file` is used in messages; when it has a stem, the clip's name must equal it.
Result<ClipSource> parse_clip_source(std::string_view json_text, const std::string& file,
                                     bool idle = false);
Result<StanceSource> parse_stance_source(std::string_view json_text, const std::string& file);

/// Reads and parses a file; `label` (e.g. "clips/duck.json") names it in messages.
Result<ClipSource> load_clip_source(const std::filesystem::path& path, const std::string& label,
                                    bool idle = false);
Result<StanceSource> load_stance_source(const std::filesystem::path& path,
                                        const std::string& label);

}  // namespace flinch::tools
