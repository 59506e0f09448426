// SPDX-License-Identifier: MIT
// Observations (.fobs): per scenario, its index, the features, every masked candidate's damage
// and the label (the candidate with the lowest damage, the oracle), so that training and
// evaluation never re-simulate. Written sorted by scenario index: a sharded, resumed or threaded
// bake writes the same bytes as a straight one.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "runtime/core/result.h"
#include "runtime/selection/features.h"

namespace flinch::tools {

/// Format versions of .fobs: the ones load_observations() reads, and the one it writes.
inline constexpr std::array<uint32_t, 1> kObservationVersionsRead = {1};
inline constexpr uint32_t kObservationVersionWritten = 1;

struct CandidateDamage {
  int32_t candidate = -1;  ///< Clip index, or -1 for keep idling.
  float damage = 0.0f;
};

struct Observation {
  int64_t index = 0;
  std::array<double, kFeatureCount> features{};
  std::vector<CandidateDamage> candidates;
  int32_t label = -1;  ///< The candidate with the lowest damage (ties: the first).

  float damage_of(int32_t candidate) const;  ///< +inf when the candidate was not tried.
  float oracle_damage() const;
};

struct ObservationSet {
  uint64_t library_checksum = 0;
  uint64_t seed = 0;
  std::vector<Observation> observations;  ///< Sorted by index, no duplicates.
};

std::vector<std::byte> save_observations(const ObservationSet& set);
Result<ObservationSet> load_observations(std::span<const std::byte> bytes);

/// One observation as an append-only journal record (length, payload, checksum), for resuming
/// a killed bake; and the reader that takes every whole record and ignores a torn last one.
std::vector<std::byte> journal_record(const Observation& o);
std::vector<Observation> read_journal(std::span<const std::byte> bytes);

/// Merges shards: all observations, sorted; fails on a different library or seed, or a
/// scenario present twice.
Result<ObservationSet> merge_observations(std::span<const ObservationSet> shards);

}  // namespace flinch::tools
