// SPDX-License-Identifier: MIT
#include "editor_tools/lib/bake/bake.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/import/importer.h"

namespace flinch::tools {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void draw_progress(int64_t done, int64_t total, double elapsed) {
  const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0.0 ? static_cast<double>(total - done) / rate : 0.0;
  const int width = 30;
  const int filled = total > 0 ? static_cast<int>(width * done / total) : width;
  std::fprintf(stderr, "\r[%.*s%*s] %lld/%lld  %.1f obs/s  ETA %.0f s ", filled,
               "##############################", width - filled, "", static_cast<long long>(done),
               static_cast<long long>(total), rate, eta);
  std::fflush(stderr);
}

}  // namespace

Status write_progress_file(const std::filesystem::path& file, int64_t done, int64_t total,
                           const char* stage) {
  return write_file_text(
      file, std::to_string(done) + " " + std::to_string(total) + " " + std::string(stage) + "\n");
}

BakeStageTimes& BakeStageTimes::operator+=(const BakeStageTimes& o) {
  sampling_s += o.sampling_s;
  synthesis_s += o.synthesis_s;
  sweep_s += o.sweep_s;
  physics_s += o.physics_s;
  labelling_s += o.labelling_s;
  simulated += o.simulated;
  physics_steps += o.physics_steps;
  return *this;
}

Result<std::unique_ptr<BakeCharacter>> make_bake_character(const Library& library,
                                                           const BodyModel& body,
                                                           const BakeConfig& config) {
  auto character = std::make_unique<BakeCharacter>();
  character->library = &library;
  character->body = &body;
  std::vector<Vec3> offsets = offsets_through_retargeter(library.skeleton());
  if (!config.character_skeleton.empty()) {
    auto imported = import_file(config.character_skeleton);
    if (!imported.ok()) return imported.error();
    offsets.clear();
    for (const Transform& t : imported->skeleton.bind_local) offsets.push_back(t.translation);
  } else {
    for (Vec3& offset : offsets) offset *= static_cast<float>(config.character_scale);
  }
  std::string refused;
  auto sized = size_body_for_host(library, offsets, offsets_through_retargeter(library.skeleton()),
                                  &refused);
  if (!sized.ok()) return sized.error();
  if (!refused.empty()) {
    return Error{ErrorCode::kInvalidArgument,
                 config.character_skeleton + ": its proportions make no body: " + refused};
  }
  if (sized->has_value()) {
    character->sized = std::move(*sized);
    character->library = &character->sized->library;
    character->body = &character->sized->body;
    character->size_scale = character->sized->size_scale;
  }
  return character;
}

Result<WhatIfContext> make_bake_context(const BakeCharacter& character, const BakeConfig& config) {
  auto context = make_what_if_context(*character.library, *character.body);
  if (!context.ok()) return context.error();
  context->model.vulnerability = config.vulnerability;
  context->model.damage.brawn = static_cast<float>(config.brawn);
  context->size_scale = character.size_scale;
  return context;
}

Scenario bake_scenario(const WhatIfContext& c, const BakeConfig& config, int64_t index) {
  const Library& lib = *c.library;
  std::optional<TargetBands> bands;
  if (!config.target.empty()) bands = target_bands(lib, *c.body);
  return sample_scenario(config, index, lib.clip(lib.idle_index()).duration(),
                         bands ? &*bands : nullptr, c.size_scale);
}

Observation observe_scenario(const WhatIfContext& c, const Scenario& s,
                             std::span<const int> candidates, BakeStageTimes* times) {
  const auto t0 = Clock::now();
  const Library& lib = *c.library;
  Pose pose(lib.skeleton().joint_count());
  lib.clip(lib.idle_index()).sample(s.start_phase, pose);
  std::vector<Transform> model(static_cast<size_t>(lib.skeleton().joint_count()));
  local_to_model(lib.skeleton(), pose, model);
  const ThreatPrediction prediction = predict_threat(*c.body, model, s.ball, s.duration);
  Observation o;
  o.features = threat_features(s.ball, prediction, c.size_scale);
  Scenario timed = s;
  timed.impact_time = prediction.time;
  std::vector<int> mask;
  if (candidates.empty()) {
    mask = masked_candidates(lib, prediction.region);
    candidates = mask;
  }
  BakeStageTimes spent;
  spent.sampling_s = seconds_since(t0);
  float best = std::numeric_limits<float>::infinity();
  for (int candidate : candidates) {
    auto r = simulate(c, timed, Candidate{candidate});
    // A scenario the sampler made is valid by construction; a failure is a bug, scored +inf.
    const float damage = r.ok() ? r->damage : std::numeric_limits<float>::max();
    if (r.ok()) {
      spent.synthesis_s += r->times.synthesis_s;
      spent.sweep_s += r->times.sweep_s;
      spent.physics_s += r->times.physics_s;
      spent.simulated += r->simulated ? 1 : 0;
      spent.physics_steps += r->physics_steps;
    }
    o.candidates.push_back({candidate, damage});
    if (damage < best) {
      best = damage;
      o.label = candidate;
    }
  }
  if (times != nullptr) {
    // What simulate() did not account for is the labelling around it.
    spent.labelling_s = std::max(0.0, seconds_since(t0) - spent.sampling_s - spent.synthesis_s -
                                          spent.sweep_s - spent.physics_s);
    *times += spent;
  }
  return o;
}

Observation observe(const WhatIfContext& c, const BakeConfig& config, int64_t index,
                    BakeStageTimes* times) {
  const auto t0 = Clock::now();
  const Scenario s = bake_scenario(c, config, index);
  if (times != nullptr) times->sampling_s += seconds_since(t0);
  Observation o = observe_scenario(c, s, {}, times);
  o.index = index;
  return o;
}

Result<ObservationSet> run_bake(const WhatIfContext& c, uint64_t library_checksum,
                                const BakeConfig& config, const BakeOptions& options,
                                BakeTimings* timings) {
  if (options.threads < 1 || options.shard_count < 1 || options.shard < 0 ||
      options.shard >= options.shard_count) {
    return Error{ErrorCode::kInvalidArgument, "bake: threads >= 1 and shard i/n with 0 <= i < n"};
  }
  const auto t0 = Clock::now();
  ObservationSet set;
  set.library_checksum = library_checksum;
  set.seed = config.seed;
  // This shard's scenarios: k % shard_count == shard.
  std::vector<int64_t> assigned;
  for (int64_t k = options.shard; k < config.count; k += options.shard_count) assigned.push_back(k);

  // Resume: whatever the journal already holds is done.
  std::set<int64_t> done;
  std::vector<Observation> results;
  if (!options.journal.empty() && std::filesystem::exists(options.journal)) {
    auto bytes = read_file_bytes(options.journal);
    if (!bytes.ok()) return bytes.error();
    for (Observation& o : read_journal(*bytes)) {
      if (done.insert(o.index).second) results.push_back(std::move(o));
    }
    // Drop a torn tail so that new records follow whole ones.
    std::vector<std::byte> whole;
    for (const Observation& o : results) {
      const auto r = journal_record(o);
      whole.insert(whole.end(), r.begin(), r.end());
    }
    if (Status s = write_file_bytes(options.journal, whole); !s.ok()) return s.error();
  }
  const int64_t resumed = static_cast<int64_t>(results.size());
  std::vector<int64_t> remaining;
  for (int64_t k : assigned) {
    if (!done.count(k)) remaining.push_back(k);
  }

  std::FILE* journal = nullptr;
  if (!options.journal.empty()) {
    journal = std::fopen(options.journal.string().c_str(), "ab");
    if (journal == nullptr) {
      return Error{ErrorCode::kNotFound, options.journal.string() + ": cannot open the journal"};
    }
  }
  if (!options.progress_file.empty()) {
    if (Status s = write_progress_file(options.progress_file, resumed,
                                       static_cast<int64_t>(assigned.size()), "baking");
        !s.ok()) {
      if (journal != nullptr) std::fclose(journal);
      return s.error();
    }
  }
  std::mutex mutex;
  std::atomic<size_t> next{0};
  std::atomic<int64_t> finished{resumed};
  std::atomic<int64_t> what_ifs{0};
  const int64_t total = static_cast<int64_t>(assigned.size());
  BakeStageTimes stages;
  auto worker = [&] {
    for (size_t i = next++; i < remaining.size(); i = next++) {
      BakeStageTimes spent;
      Observation o = observe(c, config, remaining[i], &spent);
      what_ifs += static_cast<int64_t>(o.candidates.size());
      const auto t_lock = Clock::now();
      const std::lock_guard<std::mutex> lock(mutex);
      stages += spent;
      if (journal != nullptr) {
        const auto record = journal_record(o);
        std::fwrite(record.data(), 1, record.size(), journal);
        std::fflush(journal);  // in the kernel now: a SIGKILL cannot lose it
      }
      results.push_back(std::move(o));
      ++finished;
      if (options.progress) draw_progress(finished, total, seconds_since(t0));
      // A failed rewrite only costs the host a stale figure: the bake goes on.
      if (!options.progress_file.empty())
        (void)write_progress_file(options.progress_file, finished, total, "baking");
      stages.labelling_s += seconds_since(t_lock);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < options.threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (journal != nullptr) std::fclose(journal);
  if (options.progress) std::fprintf(stderr, "\n");

  std::sort(results.begin(), results.end(),
            [](const Observation& a, const Observation& b) { return a.index < b.index; });
  set.observations = std::move(results);
  if (timings != nullptr) {
    timings->stages = stages;
    timings->wall_s = seconds_since(t0);
    timings->observations = static_cast<int64_t>(set.observations.size());
    timings->what_ifs = what_ifs;
    timings->resumed = resumed;
  }
  return set;
}

}  // namespace flinch::tools
