// SPDX-License-Identifier: MIT
// The noise floor of selection: how far the physics lets any selector get from the oracle.
//
// The oracle knows every candidate's damage for the exact throw. A selector only sees features,
// and learns from throws that are centimetres or more apart. This study re-simulates held-out
// throws with the ball's start moved by a small distance (the same velocity, so the whole path
// is shifted) and reports two regrets against the oracle of the unshifted throw:
//   - neighbour: the exact oracle choice of a throw `radius` away, played on this one;
//   - locally best: the candidate with the lowest mean damage over the shifted throws, played on
//     the unshifted one (a selector that knows the damage landscape at that resolution).
// Neither can be beaten by a smooth function of the features learned at that data density, so
// they bound from below what the bake's quality target can ask.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "editor_tools/lib/bake/bake_config.h"
#include "editor_tools/lib/bake/observations.h"
#include "runtime/response/what_if.h"

namespace flinch::tools {

struct NoiseFloorOptions {
  int scenarios = 200;  ///< The first this many held-out observations.
  int samples = 8;      ///< Shifted throws per scenario and radius.
  std::vector<double> radii_m = {0.003, 0.01,
                                 0.03};  ///< How far the ball's start is moved. [Units: m]
  int threads = 1;
  uint64_t seed = 1;  ///< For the shift directions; a pure function of (seed, scenario, sample).
};

struct NoiseFloorRow {
  double radius_m = 0.0;
  /// Mean regret of the unshifted throw's oracle choice played on the shifted throws, over the
  /// shifted throws' oracle mean damage.
  double neighbour_regret_share = 0.0;
  /// Share of shifted throws whose oracle choice is the unshifted throw's.
  double neighbour_same_choice = 0.0;
  /// Regret of the lowest mean damage over the shifted throws, on the unshifted throw, over the
  /// oracle's mean damage.
  double locally_best_regret_share = 0.0;
};

/// How far apart the training throws are, where it matters: for each studied held-out throw, the
/// distance from where it meets the body (or passes closest) to where the nearest training throw
/// (mirror images included, as the selector trains on them) does. Percentiles over the throws.
struct TrainingSpacing {
  double any_median_m = 0.0;  ///< Nearest training throw from any direction. [Units: m]
  /// Nearest among the training throws that come within 10 degrees of the same direction and
  /// 10 % of the same speed. [Units: m]
  double comparable_p10_m = 0.0, comparable_median_m = 0.0, comparable_p90_m = 0.0;
};

struct NoiseFloor {
  int scenarios = 0;
  int samples = 0;
  double oracle_damage = 0.0;  ///< Mean over the studied held-out scenarios.
  int64_t what_ifs = 0;
  double wall_s = 0.0;
  std::vector<NoiseFloorRow> rows;  ///< One per radius, in the order given.
  /// Filled by the caller when it has them: the trained selector's regret on the same throws,
  /// and the training set's spacing around them (measure_training_spacing).
  std::optional<double> selector_regret_share;
  std::optional<TrainingSpacing> spacing;
};

/// `heldout` must have been baked from `config` (the same seed; checked) by the same library as
/// `context`'s. Each shifted throw is simulated with the unshifted throw's candidates.
Result<NoiseFloor> measure_noise_floor(const WhatIfContext& context, const BakeConfig& config,
                                       const ObservationSet& heldout,
                                       const NoiseFloorOptions& options);

/// The spacing of `training` around the first `scenarios` observations of `heldout`.
TrainingSpacing measure_training_spacing(const ObservationSet& training,
                                         const ObservationSet& heldout, int scenarios);

/// A Markdown section for evaluation.md, and the same as a JSON object.
std::string noise_floor_markdown(const NoiseFloor& floor);
std::string noise_floor_json(const NoiseFloor& floor);

}  // namespace flinch::tools
