// SPDX-License-Identifier: MIT
// The bake: for every scenario of a config (or of one shard of it), recognise the threat, run
// every masked candidate through the what-if simulation, and keep the damages and the oracle's
// label. Threads pull scenarios from a shared counter; every finished observation is appended to
// a journal first, so a bake killed at any moment and restarted loses only what was in flight,
// and its result is the same bytes as an uninterrupted bake.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>

#include "editor_tools/lib/bake/bake_config.h"
#include "editor_tools/lib/bake/observations.h"
#include "runtime/body/sized_body.h"
#include "runtime/response/what_if.h"

namespace flinch::tools {

struct BakeOptions {
  int threads = 1;
  int shard = 0;  ///< This process bakes scenarios k with k % shard_count == shard.
  int shard_count = 1;
  std::filesystem::path journal;  ///< Empty: no journal (no resume).
  bool progress = false;          ///< A progress bar with rate and ETA on stderr.
  /// Non-empty: rewritten (atomically) as each observation finishes with "<done> <total>
  /// baking\n", for a host that shows the bake's progress, such as an editor's dialog.
  std::filesystem::path progress_file;
};

/// Writes "<done> <total> <stage>\n" to `file` atomically: a reader sees one whole line.
Status write_progress_file(const std::filesystem::path& file, int64_t done, int64_t total,
                           const char* stage);

/// CPU seconds per stage, summed over threads.
struct BakeStageTimes {
  double sampling_s = 0.0;   ///< Drawing the scenario, the idle pose, threat recognition, features.
  double synthesis_s = 0.0;  ///< Transition plans and evaluated frames of every candidate.
  double sweep_s = 0.0;      ///< The what-if fast path's capsule tests.
  double physics_s = 0.0;    ///< Bullet worlds, ragdolls and steps.
  double labelling_s = 0.0;  ///< The oracle's choice, the journal, collecting results.
  int64_t simulated = 0;     ///< What-ifs that needed Bullet (the fast path skipped the rest).
  int64_t physics_steps = 0;

  BakeStageTimes& operator+=(const BakeStageTimes& o);
};

struct BakeTimings {
  BakeStageTimes stages;
  double wall_s = 0.0;
  int64_t observations = 0;
  int64_t what_ifs = 0;
  int64_t resumed = 0;  ///< Observations taken from the journal.
};

/// The character a config bakes for ("character"): the library's own skeleton and body, or a
/// SizedBody (size_body_for_host, as the C ABI sizes a host's character). Does not move, so
/// the contexts made from it can point into it.
struct BakeCharacter {
  std::optional<SizedBody> sized;
  const Library* library = nullptr;
  const BodyModel* body = nullptr;
  float size_scale = 1.0f;
};
/// A "character" skeleton file is imported (the importer's role detection and retargeter).
Result<std::unique_ptr<BakeCharacter>> make_bake_character(const Library& library,
                                                           const BodyModel& body,
                                                           const BakeConfig& config);

/// The what-if context of a bake: the character's, with the config's vulnerability and brawn.
Result<WhatIfContext> make_bake_context(const BakeCharacter& character, const BakeConfig& config);

/// Scenario `index` of a config, exactly as the bake draws it.
Scenario bake_scenario(const WhatIfContext& context, const BakeConfig& config, int64_t index);

/// One observation of a given scenario: recognise the threat from the idle pose at the
/// scenario's phase, then simulate every candidate of `candidates` (empty: the paper's mask for
/// the recognised region) and label the cheapest. The bake and the noise-floor study share it.
/// `times`, when given, gets this observation's stage times added (sampling: the recognition).
Observation observe_scenario(const WhatIfContext& context, const Scenario& scenario,
                             std::span<const int> candidates = {}, BakeStageTimes* times = nullptr);

/// One observation of the bake: a pure function of (context, config, index).
Observation observe(const WhatIfContext& context, const BakeConfig& config, int64_t index,
                    BakeStageTimes* times = nullptr);

Result<ObservationSet> run_bake(const WhatIfContext& context, uint64_t library_checksum,
                                const BakeConfig& config, const BakeOptions& options,
                                BakeTimings* timings = nullptr);

}  // namespace flinch::tools
