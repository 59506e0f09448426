// SPDX-License-Identifier: MIT
// The bake: for every scenario of a config (or of one shard of it), recognise the threat, run
// every masked candidate through the what-if simulation, and keep the damages and the oracle's
// label. Threads pull scenarios from a shared counter; every finished observation is appended to
// a journal first, so a bake killed at any moment and restarted loses only what was in flight,
// and its result is the same bytes as an uninterrupted bake.
#pragma once

#include <cstdint>
#include <filesystem>

#include "editor_tools/lib/bake/bake_config.h"
#include "editor_tools/lib/bake/observations.h"
#include "runtime/physics/what_if.h"

namespace flinch::tools {

struct BakeOptions {
  int threads = 1;
  int shard = 0;  ///< This process bakes scenarios k with k % shard_count == shard.
  int shard_count = 1;
  std::filesystem::path journal;  ///< Empty: no journal (no resume).
  bool progress = false;          ///< A progress bar with rate and ETA on stderr.
};

struct BakeTimings {
  double recognition_s = 0.0;  ///< Sampling and threat prediction (CPU seconds over threads).
  double simulation_s = 0.0;   ///< Synthesis and physics of every candidate.
  double wall_s = 0.0;
  int64_t observations = 0;
  int64_t what_ifs = 0;
  int64_t resumed = 0;  ///< Observations taken from the journal.
};

/// One observation: a pure function of (context, config, index).
Observation observe(const WhatIfContext& context, const BakeConfig& config, int64_t index);

Result<ObservationSet> run_bake(const WhatIfContext& context, uint64_t library_checksum,
                                const BakeConfig& config, const BakeOptions& options,
                                BakeTimings* timings = nullptr);

}  // namespace flinch::tools
