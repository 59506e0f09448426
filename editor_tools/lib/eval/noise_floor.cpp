// SPDX-License-Identifier: MIT
#include "editor_tools/lib/eval/noise_floor.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <thread>

#include "editor_tools/lib/bake/bake.h"
#include "editor_tools/lib/common/text_format.h"
#include "editor_tools/lib/eval/evaluation.h"
#include "runtime/core/random.h"
#include "runtime/selection/features.h"

namespace flinch::tools {
namespace {

// A unit direction, uniform on the sphere (rejection from the cube), a pure function of its
// arguments: every radius shifts along the same rays, and threads do not change the result.
Vec3 shift_direction(uint64_t seed, int64_t scenario, int sample) {
  SplitMix64 rng = SplitMix64::for_item(
      seed, static_cast<uint64_t>(scenario) * 1024u + static_cast<uint64_t>(sample));
  for (;;) {
    const Vec3 v(static_cast<float>(rng.uniform(-1.0, 1.0)),
                 static_cast<float>(rng.uniform(-1.0, 1.0)),
                 static_cast<float>(rng.uniform(-1.0, 1.0)));
    const float n = v.norm();
    if (n > 1e-3f && n <= 1.0f) return v / n;
  }
}

size_t argmin(const std::vector<double>& v) {
  return static_cast<size_t>(std::min_element(v.begin(), v.end()) - v.begin());
}

// One shifted throw to simulate: which scenario (position in the studied list), radius, sample.
struct Job {
  size_t scenario = 0;
  size_t radius = 0;
  int sample = 0;  ///< kUnshifted: the held-out throw itself, to check it.
};
constexpr int kUnshifted = -1;

using feature_at::kContact, feature_at::kSpeed, feature_at::kVelocity;

Vec3 feature_vec3(const std::array<double, kFeatureCount>& f, size_t at) {
  return Vec3(static_cast<float>(f[at]), static_cast<float>(f[at + 1]),
              static_cast<float>(f[at + 2]));
}

Status check_options(const BakeConfig& config, const ObservationSet& heldout,
                     const NoiseFloorOptions& options) {
  if (options.scenarios < 1 || options.samples < 1 || options.threads < 1 ||
      options.radii_m.empty()) {
    return Error{ErrorCode::kInvalidArgument,
                 "noise floor: scenarios, samples and threads >= 1, and at least one radius"};
  }
  for (double r : options.radii_m) {
    if (!(r >= 0.0 && r <= 1.0)) {
      return Error{ErrorCode::kInvalidArgument,
                   "noise floor: radius " + std::to_string(r) + " m is outside 0..1 m"};
    }
  }
  if (heldout.seed != config.seed) {
    return Error{ErrorCode::kInvalidArgument,
                 "noise floor: the held-out set was baked with seed " +
                     std::to_string(heldout.seed) + ", the config has seed " +
                     std::to_string(config.seed) + ": not the same scenarios"};
  }
  if (heldout.observations.empty()) {
    return Error{ErrorCode::kInvalidArgument, "noise floor: the held-out set is empty"};
  }
  return Status::success();
}

// Every throw shifted by every radius `samples` times, laid out scenario by scenario, radius by
// radius, sample by sample; then every throw unshifted, to check it against the held-out set.
std::vector<Job> plan_jobs(size_t scenarios, size_t radii, int samples) {
  std::vector<Job> jobs;
  for (size_t i = 0; i < scenarios; ++i) {
    for (size_t r = 0; r < radii; ++r) {
      for (int k = 0; k < samples; ++k) jobs.push_back({i, r, k});
    }
  }
  for (size_t i = 0; i < scenarios; ++i) jobs.push_back({i, 0, kUnshifted});
  return jobs;
}

// Per job, every candidate's damage in the held-out observation's candidate order; the jobs
// are shared out over threads, each result lands in its job's slot.
Result<std::vector<std::vector<double>>> simulate_jobs(const WhatIfContext& c,
                                                       const BakeConfig& config,
                                                       const ObservationSet& heldout,
                                                       const std::vector<Job>& jobs,
                                                       const NoiseFloorOptions& options) {
  // Each studied throw and its candidates, drawn once for all its jobs.
  const size_t n = std::min(heldout.observations.size(), static_cast<size_t>(options.scenarios));
  std::vector<Scenario> throws(n);
  std::vector<std::vector<int>> candidates(n);
  for (size_t i = 0; i < n; ++i) {
    const Observation& o = heldout.observations[i];
    throws[i] = bake_scenario(c, config, o.index);
    for (const CandidateDamage& d : o.candidates) candidates[i].push_back(d.candidate);
  }
  std::vector<std::vector<double>> damages(jobs.size());
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  auto worker = [&] {
    for (size_t j = next++; j < jobs.size() && !failed; j = next++) {
      const Job& job = jobs[j];
      Scenario s = throws[job.scenario];
      if (job.sample != kUnshifted) {
        s.ball.position +=
            static_cast<float>(options.radii_m[job.radius]) *
            shift_direction(options.seed, heldout.observations[job.scenario].index, job.sample);
      }
      for (const CandidateDamage& d : observe_scenario(c, s, candidates[job.scenario]).candidates) {
        if (d.damage == std::numeric_limits<float>::max()) failed = true;
        damages[j].push_back(static_cast<double>(d.damage));
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < options.threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failed) {
    return Error{ErrorCode::kInternal,
                 "noise floor: a what-if simulation of a shifted throw failed"};
  }
  return damages;
}

std::vector<double> damages_of(const Observation& o) {
  std::vector<double> d;
  for (const CandidateDamage& c : o.candidates) d.push_back(static_cast<double>(c.damage));
  return d;
}

// The two regrets at one radius; `shifted(i, k)` is sample k of throw i's damages.
template <class Shifted>
NoiseFloorRow score_radius(double radius, const std::vector<std::vector<double>>& unshifted,
                           size_t samples, const Shifted& shifted) {
  double neighbour_regret = 0.0, neighbour_oracle = 0.0, same = 0.0;
  double local_regret = 0.0, oracle = 0.0;
  for (size_t i = 0; i < unshifted.size(); ++i) {
    const size_t oracle_choice = argmin(unshifted[i]);
    std::vector<double> mean(unshifted[i].size(), 0.0);
    for (size_t k = 0; k < samples; ++k) {
      const std::vector<double>& d = shifted(i, k);
      const size_t best = argmin(d);
      neighbour_regret += d[oracle_choice] - d[best];
      neighbour_oracle += d[best];
      same += best == oracle_choice ? 1.0 : 0.0;
      for (size_t m = 0; m < d.size(); ++m) mean[m] += d[m];
    }
    local_regret += unshifted[i][argmin(mean)] - unshifted[i][oracle_choice];
    oracle += unshifted[i][oracle_choice];
  }
  NoiseFloorRow row;
  row.radius_m = radius;
  row.neighbour_regret_share = neighbour_oracle > 0.0 ? neighbour_regret / neighbour_oracle : 0.0;
  row.neighbour_same_choice = same / static_cast<double>(unshifted.size() * samples);
  row.locally_best_regret_share = oracle > 0.0 ? local_regret / oracle : 0.0;
  return row;
}

}  // namespace

TrainingSpacing measure_training_spacing(const ObservationSet& training,
                                         const ObservationSet& heldout, int scenarios) {
  struct Known {
    Vec3 contact, direction;
    double speed;
  };
  std::vector<Known> known;
  for (const Observation& o : training.observations) {
    for (const auto& f : {o.features, mirror_features(o.features)}) {
      known.push_back(
          {feature_vec3(f, kContact), feature_vec3(f, kVelocity).normalized(), f[kSpeed]});
    }
  }
  const double min_cos = std::cos(10.0 * std::numbers::pi / 180.0);
  std::vector<double> any, comparable;
  const size_t n =
      std::min(heldout.observations.size(), static_cast<size_t>(std::max(scenarios, 0)));
  for (size_t i = 0; i < n; ++i) {
    const auto& f = heldout.observations[i].features;
    const Vec3 contact = feature_vec3(f, kContact);
    const Vec3 direction = feature_vec3(f, kVelocity).normalized();
    double nearest = std::numeric_limits<double>::infinity(), nearest_comparable = nearest;
    for (const auto& k : known) {
      const double d = static_cast<double>((k.contact - contact).norm());
      nearest = std::min(nearest, d);
      const bool same_way = static_cast<double>(k.direction.dot(direction)) >= min_cos &&
                            std::abs(k.speed - f[kSpeed]) <= 0.1 * f[kSpeed];
      if (same_way) nearest_comparable = std::min(nearest_comparable, d);
    }
    any.push_back(nearest);
    comparable.push_back(nearest_comparable);
  }
  TrainingSpacing spacing;
  spacing.any_median_m = percentile(any, 0.5);
  spacing.comparable_p10_m = percentile(comparable, 0.1);
  spacing.comparable_median_m = percentile(comparable, 0.5);
  spacing.comparable_p90_m = percentile(comparable, 0.9);
  return spacing;
}

Result<NoiseFloor> measure_noise_floor(const WhatIfContext& c, const BakeConfig& config,
                                       const ObservationSet& heldout,
                                       const NoiseFloorOptions& options) {
  if (Status s = check_options(config, heldout, options); !s.ok()) return s.error();
  const auto t0 = std::chrono::steady_clock::now();
  const size_t n = std::min(heldout.observations.size(), static_cast<size_t>(options.scenarios));
  const size_t radii = options.radii_m.size();
  const size_t samples = static_cast<size_t>(options.samples);
  const std::vector<Job> jobs = plan_jobs(n, radii, options.samples);
  auto damages = simulate_jobs(c, config, heldout, jobs, options);
  if (!damages.ok()) return damages.error();

  std::vector<std::vector<double>> unshifted(n);
  const size_t first_check = n * radii * samples;
  for (size_t i = 0; i < n; ++i) {
    const Observation& o = heldout.observations[i];
    unshifted[i] = damages_of(o);
    if ((*damages)[first_check + i] != unshifted[i]) {
      return Error{ErrorCode::kInvalidArgument,
                   "noise floor: held-out scenario " + std::to_string(o.index) +
                       " does not give the damages it was baked with: the held-out set was "
                       "baked from another config or library"};
    }
  }

  NoiseFloor floor;
  floor.scenarios = static_cast<int>(n);
  floor.samples = options.samples;
  for (const std::vector<double>& d : unshifted) floor.oracle_damage += d[argmin(d)];
  floor.oracle_damage /= static_cast<double>(n);
  for (size_t r = 0; r < radii; ++r) {
    floor.rows.push_back(score_radius(options.radii_m[r], unshifted, samples,
                                      [&](size_t i, size_t k) -> const std::vector<double>& {
                                        return (*damages)[(i * radii + r) * samples + k];
                                      }));
  }
  for (const auto& d : *damages) floor.what_ifs += static_cast<int64_t>(d.size());
  floor.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return floor;
}

std::string noise_floor_markdown(const NoiseFloor& f) {
  std::string md;
  const auto add = [&md](const char* format, auto... args) { append_format(md, format, args...); };
  add("\n## Noise floor: how close any selector can get to the oracle\n\n");
  add("The first %d held-out throws, each re-simulated %d times with the ball's start moved by "
      "the radius in a random direction (the same velocity), and once unshifted to check that it "
      "gives the held-out damages: %lld what-ifs in %.0f s. "
      "*Neighbour*: the exact oracle choice of a throw that far away, played on the shifted "
      "throws. *Locally best*: the candidate with the lowest mean damage over the shifted throws, "
      "played on the unshifted one, which is what a selector that knew the damage landscape at "
      "that resolution would choose. Regrets are shares of the oracle's mean damage (%.4f).\n\n",
      f.scenarios, f.samples, static_cast<long long>(f.what_ifs), f.wall_s, f.oracle_damage);
  add("| radius | neighbour regret / oracle | neighbour has the same choice | locally best regret "
      "/ oracle |\n|---|---|---|---|\n");
  for (const NoiseFloorRow& r : f.rows) {
    add("| %.0f mm | %.1f %% | %.1f %% | %.1f %% |\n", 1000.0 * r.radius_m,
        100.0 * r.neighbour_regret_share, 100.0 * r.neighbour_same_choice,
        100.0 * r.locally_best_regret_share);
  }
  if (f.spacing) {
    add("\nHow far apart the training throws are where it matters: the nearest training throw "
        "(mirror images included) meets the body %.1f cm (median) from where a studied throw "
        "does; among those that come within 10 degrees of its direction and 10 %% of its speed, "
        "%.1f cm (median; %.1f cm at the 10th percentile, %.1f cm at the 90th).\n",
        100.0 * f.spacing->any_median_m, 100.0 * f.spacing->comparable_median_m,
        100.0 * f.spacing->comparable_p10_m, 100.0 * f.spacing->comparable_p90_m);
  }
  if (f.selector_regret_share) {
    add("\nOn the same throws the trained selector's regret is %.1f %% of the oracle's mean "
        "damage.\n",
        100.0 * *f.selector_regret_share);
  }
  return md;
}

std::string noise_floor_json(const NoiseFloor& f) {
  nlohmann::ordered_json j;
  j["scenarios"] = f.scenarios;
  j["samples"] = f.samples;
  j["oracle_mean_damage"] = f.oracle_damage;
  j["what_ifs"] = f.what_ifs;
  j["wall_s"] = f.wall_s;
  for (const NoiseFloorRow& r : f.rows) {
    nlohmann::ordered_json jr;
    jr["radius_m"] = r.radius_m;
    jr["neighbour_regret_share_of_oracle"] = r.neighbour_regret_share;
    jr["neighbour_same_choice"] = r.neighbour_same_choice;
    jr["locally_best_regret_share_of_oracle"] = r.locally_best_regret_share;
    j["radii"].push_back(jr);
  }
  if (f.spacing) {
    j["training_spacing"]["nearest_any_median_m"] = f.spacing->any_median_m;
    j["training_spacing"]["nearest_comparable_p10_m"] = f.spacing->comparable_p10_m;
    j["training_spacing"]["nearest_comparable_median_m"] = f.spacing->comparable_median_m;
    j["training_spacing"]["nearest_comparable_p90_m"] = f.spacing->comparable_p90_m;
  }
  if (f.selector_regret_share) j["selector_regret_share_of_oracle"] = *f.selector_regret_share;
  return j.dump(2) + "\n";
}

}  // namespace flinch::tools
