// SPDX-License-Identifier: MIT
// The verified selector, played: every held-out throw thrown at a character in a Scene (the
// game's own controller, response and physics, with its reaction delay), once per verification
// budget, and scored by the damage the game's response reports. Budget 0 is the classifier alone as
// the game plays it; a budget above 0 simulates the classifier's shortlist against the throw in
// slices of that much modelled CPU per 60 Hz frame and re-plans when a better candidate is found in
// time, so the figures include what a late switch costs.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "editor_tools/lib/bake/bake_config.h"
#include "editor_tools/lib/bake/observations.h"
#include "editor_tools/lib/eval/evaluation.h"
#include "runtime/control/controller.h"
#include "runtime/core/result.h"
#include "runtime/response/what_if.h"
#include "runtime/selection/classifier.h"

namespace flinch::tools {

struct VerifiedPlayOptions {
  std::vector<float> budgets_us = {0.0f, 250.0f, 500.0f, 1000.0f, 2000.0f, 4000.0f};
  int verify_candidates = 8;  ///< ControllerDef::verify_candidates.
  /// The character's reaction delay (ControllerDef::reaction_delay_s, the game's default). The
  /// throw is flown back by the steps the choice waits, so that the choice sees the bake's
  /// scenario.
  float reaction_delay_s = ControllerDef{}.reaction_delay_s;
  int scenarios = 0;  ///< The first this many held-out throws; 0: all.
  int threads = 1;
};

struct VerifiedPlayRow {
  float budget_us = 0.0f;
  double mean_damage = 0.0;
  double regret_share = 0.0;       ///< Over the oracle's mean damage on the same throws.
  double reduction_vs_idle = 0.0;  ///< Against keeping idling's damage on the same throws.
  std::array<double, kEvalRegionCount> region_reduction{};  ///< head, trunk, pelvis, legs
  int switched = 0;  ///< Throws on which verification changed the choice.
  /// Modelled CPU spent verifying per throw (WhatIfCost), median and 95th percentile.
  double cpu_per_threat_p50_us = 0.0, cpu_per_threat_p95_us = 0.0;
  double largest_frame_us = 0.0;  ///< The most one frame spent. [Units: µs, modelled]
};

struct VerifiedPlay {
  int scenarios = 0;
  double oracle_damage = 0.0;  ///< Of the .fobs, on the same throws.
  double idle_damage = 0.0;
  std::vector<VerifiedPlayRow> rows;
};

/// `context` is the held-out set's (its config's character, the classifier's physics);
/// `classifier` the one to play. Fails on a held-out set that is not the config's.
Result<VerifiedPlay> play_verified(const WhatIfContext& context, const Classifier& classifier,
                                   const BakeConfig& config, const ObservationSet& heldout,
                                   const VerifiedPlayOptions& options);

/// The played rows as a report section under `heading`, shortlists of `candidates`; with
/// `targets`, issue 18's targets checked below them (they are for throws within the training
/// ranges).
std::string verified_markdown(const VerifiedPlay& v, int candidates, const char* heading,
                              bool targets);
std::string verified_json(const VerifiedPlay& v);

}  // namespace flinch::tools
