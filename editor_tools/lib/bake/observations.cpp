// SPDX-License-Identifier: MIT
#include "editor_tools/lib/bake/observations.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "runtime/io/archive.h"

namespace flinch::tools {
namespace {

constexpr FourCC kMagic("FOBS");
constexpr FourCC kHeadTag("HEAD");
constexpr FourCC kObservationTag("OBSV");

void write_observation(ArchiveWriter& w, const Observation& o) {
  w.put_u64(static_cast<uint64_t>(o.index));
  for (double f : o.features) w.put_f64(f);
  w.put_u32(static_cast<uint32_t>(o.candidates.size()));
  for (const CandidateDamage& c : o.candidates) {
    w.put_i32(c.candidate);
    w.put_f32(c.damage);
  }
  w.put_i32(o.label);
}

bool read_observation(ChunkCursor& c, Observation& o) {
  uint64_t index = 0;
  if (!c.get_u64(index, "scenario index")) return false;
  o.index = static_cast<int64_t>(index);
  for (double& f : o.features) {
    if (!c.get_f64(f, "feature")) return false;
  }
  uint32_t n = 0;
  if (!c.get_count(n, 8, "candidate count")) return false;
  o.candidates.resize(n);
  for (CandidateDamage& d : o.candidates) {
    if (!c.get_i32(d.candidate, "candidate") || !c.get_finite_f32(d.damage, "damage")) return false;
  }
  return c.get_i32(o.label, "label");
}

Error prefixed(const Error& e) {
  return Error{ErrorCode::kCorruptData, "observations: " + e.message};
}

}  // namespace

float Observation::damage_of(int32_t candidate) const {
  for (const CandidateDamage& c : candidates) {
    if (c.candidate == candidate) return c.damage;
  }
  return std::numeric_limits<float>::infinity();
}

float Observation::oracle_damage() const { return damage_of(label); }

std::vector<std::byte> save_observations(const ObservationSet& set) {
  ArchiveWriter w(kMagic, kObservationVersionWritten);
  w.begin_chunk(kHeadTag);
  w.put_u64(set.library_checksum);
  w.put_u64(set.seed);
  w.put_u32(static_cast<uint32_t>(kFeatureCount));
  w.end_chunk();
  for (const Observation& o : set.observations) {
    w.begin_chunk(kObservationTag);
    write_observation(w, o);
    w.end_chunk();
  }
  return w.finish();
}

Result<ObservationSet> load_observations(std::span<const std::byte> bytes) {
  auto reader = ArchiveReader::open(bytes, kMagic, kObservationVersionsRead);
  if (!reader.ok()) return prefixed(reader.error());
  const std::array<FourCC, 2> known = {kHeadTag, kObservationTag};
  if (Status s = reader->refuse_unknown_tags(known); !s.ok()) return prefixed(s.error());
  if (reader->count_chunks(kHeadTag) != 1)
    return prefixed(Error{ErrorCode::kCorruptData, "needs one HEAD chunk"});
  ObservationSet set;
  {
    ChunkCursor c(*reader->find_chunk(kHeadTag));
    uint32_t features = 0;
    if (!c.get_u64(set.library_checksum, "library checksum") || !c.get_u64(set.seed, "seed") ||
        !c.get_u32(features, "feature count") || !c.expect_end()) {
      return prefixed(c.error());
    }
    if (features != kFeatureCount) {
      return prefixed(Error{ErrorCode::kCorruptData, "feature count " + std::to_string(features) +
                                                         " is not this build's " +
                                                         std::to_string(kFeatureCount)});
    }
  }
  for (const ArchiveChunk& chunk : reader->chunks()) {
    if (!(chunk.tag == kObservationTag)) continue;
    ChunkCursor c(chunk);
    Observation o;
    if (!read_observation(c, o) || !c.expect_end()) return prefixed(c.error());
    if (!set.observations.empty() && o.index <= set.observations.back().index) {
      return prefixed(Error{ErrorCode::kCorruptData, "observations are not sorted by index"});
    }
    set.observations.push_back(std::move(o));
  }
  return set;
}

std::vector<std::byte> journal_record(const Observation& o) {
  // A tiny archive per record: its own header carries the length and the checksum.
  ArchiveWriter w(FourCC("FJRN"), 1);
  w.begin_chunk(kObservationTag);
  write_observation(w, o);
  w.end_chunk();
  return w.finish();
}

std::vector<Observation> read_journal(std::span<const std::byte> bytes) {
  std::vector<Observation> out;
  size_t pos = 0;
  const std::array<uint32_t, 1> versions = {1};
  while (pos + kArchiveHeaderSize <= bytes.size()) {
    uint64_t payload = 0;
    std::memcpy(&payload, bytes.data() + pos + kArchivePayloadSizeOffset, sizeof payload);
    if (payload > bytes.size() - pos - kArchiveHeaderSize) break;  // torn last record
    const auto record = bytes.subspan(pos, kArchiveHeaderSize + payload);
    auto reader = ArchiveReader::open(record, FourCC("FJRN"), versions);
    if (!reader.ok() || reader->chunks().size() != 1) break;
    ChunkCursor c(reader->chunks()[0]);
    Observation o;
    if (!read_observation(c, o) || !c.expect_end()) break;
    out.push_back(std::move(o));
    pos += record.size();
  }
  return out;
}

Result<ObservationSet> merge_observations(std::span<const ObservationSet> shards) {
  ObservationSet all;
  if (shards.empty()) return all;
  all.library_checksum = shards[0].library_checksum;
  all.seed = shards[0].seed;
  for (const ObservationSet& s : shards) {
    if (s.library_checksum != all.library_checksum || s.seed != all.seed) {
      return Error{ErrorCode::kInvalidArgument,
                   "merge: shards come from different libraries or seeds"};
    }
    all.observations.insert(all.observations.end(), s.observations.begin(), s.observations.end());
  }
  std::sort(all.observations.begin(), all.observations.end(),
            [](const Observation& a, const Observation& b) { return a.index < b.index; });
  for (size_t i = 1; i < all.observations.size(); ++i) {
    if (all.observations[i].index == all.observations[i - 1].index) {
      return Error{
          ErrorCode::kInvalidArgument,
          "merge: scenario " + std::to_string(all.observations[i].index) + " is in two shards"};
    }
  }
  return all;
}

}  // namespace flinch::tools
