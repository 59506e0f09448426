// SPDX-License-Identifier: MIT
// The bake's scenario sampler, driven by a JSON config, and the paper's candidate mask. Scenario
// k is a pure function of (config, k): drawn from SplitMix64::for_item(seed, k), so any shard on
// any machine reproduces the same scenarios.
//
//   { "seed": 1, "count": 8200,
//     "azimuth_deg": [0, 360], "distance_m": [2, 6], "height_m": [0.05, 1.95],
//     "speed_m_s": [5, 20], "mass_kg": [0.2, 0.6], "radius_m": [0.06, 0.12],
//     "restitution": [0.4, 0.7], "aim_offset_m": [0, 0.4], "miss_share": 0.15,
//     "brawn": 0.1, "vulnerability": { "threat_type": "ball", "head": 1.0 },
//     "character": { "scale": 0.6 } }
//
// Each range is [lo, hi] (lo <= hi); unknown keys and out-of-range values are errors. An angle's
// range may wrap through 0: "azimuth_deg": [-90, 90] or [270, 90] is the front half (0 is in
// front, 90 the character's left), at most a full turn. Instead of
// "height_m", "target": ["head", "legs", ...] aims at body regions (a region per throw, the aim
// height within its band on the idling character); instead of "speed_m_s",
// "time_to_impact_s": [lo, hi] sets the flight time (the speed follows from the distance).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "runtime/anim/library.h"
#include "runtime/body/body_model.h"
#include "runtime/core/result.h"
#include "runtime/response/what_if.h"
#include "runtime/selection/candidates.h"

namespace flinch::tools {

struct Range {
  double lo = 0.0, hi = 0.0;
};

struct BakeConfig {
  uint64_t seed = 1;
  int64_t count = 8200;
  Range azimuth_deg{0, 360};  ///< lo <= hi, at most 360 apart; may lie below 0 or above 360.
  Range distance_m{2.0, 6.0};
  Range height_m{0.05, 1.95};  ///< Aim height, from the toes to above the head.
  Range speed_m_s{5.0, 20.0};
  Range mass_kg{0.2, 0.6};
  Range radius_m{0.06, 0.12};
  Range restitution{0.4, 0.7};
  Range aim_offset_m{0.0, 0.4};  ///< Sideways error of the throw.
  double miss_share = 0.15;      ///< Share of throws aimed wide (aim_offset 0.4-1.2 m).
  /// "vulnerability": {"threat_type": "ball", "head": 1.0, "hand_l": 0.2, ...}: segments by their
  /// body-model names; the ones not named keep DESIGN.md's defaults.
  VulnerabilityTable vulnerability = VulnerabilityTable::default_ball();
  double brawn = 0.1;               ///< "brawn": h of the damage metric, [0, 1].
  std::vector<Region> target;       ///< "target": aim at these regions; empty: at height_m.
  bool use_time_to_impact = false;  ///< "time_to_impact_s" given: draw it instead of the speed.
  Range time_to_impact_s{0.2, 1.0};
  /// "character": {"scale": s} bakes for the library's skeleton scaled by s, {"skeleton":
  /// "model.glb"} for a model's own skeleton (imported, its proportions kept); absent, for the
  /// library's own. Heights and aim errors scale with the character (runtime/body/sized_body.h).
  double character_scale = 1.0;
  std::string character_skeleton;  ///< Relative paths are from the working directory.
};

/// The height band [lo, hi] of each region (head, trunk, pelvis, legs) on the idling character:
/// the lowest and highest point of its segments' capsules at the idle's first frame.
struct TargetBands {
  std::array<Range, 4> region;
};
TargetBands target_bands(const Library& library, const BodyModel& body);

Result<BakeConfig> parse_bake_config(const std::string& json_text, const std::string& where);
Result<BakeConfig> load_bake_config(const std::filesystem::path& file);

/// Scenario k of the config: a throw at the idling character (idle phase drawn too), aimed with
/// gravity at a point of the requested height. A config with a "target" needs `bands`; without
/// them it aims at height_m.
Scenario sample_scenario(const BakeConfig& config, int64_t index, float idle_duration,
                         const TargetBands* bands = nullptr, float size_scale = 1.0f);

// The paper's mask, masked_candidates(), is in runtime/selection/candidates.h: the game uses it
// too.

}  // namespace flinch::tools
