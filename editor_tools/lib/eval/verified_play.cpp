// SPDX-License-Identifier: MIT
#include "editor_tools/lib/eval/verified_play.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "editor_tools/lib/bake/bake.h"
#include "editor_tools/lib/common/text_format.h"
#include "editor_tools/lib/eval/evaluation.h"
#include "runtime/control/scene.h"

namespace flinch::tools {
namespace {

// A throw is followed this long after it is thrown: every bake throw has landed or hit by then.
constexpr int kFrames = 150;  // at 60 Hz
constexpr float kFrame = 1.0f / 60.0f;

struct Played {
  float damage = 0.0f;
  bool switched = false;
  int64_t spent = 0;          // modelled ns
  int64_t largest_frame = 0;  // modelled ns
};

// The ball `steps` physics steps before `ball`, by the flight's integrator run backwards (its
// velocity-then-position step undone); nullopt when that flight would have come off the floor.
std::optional<ThreatDef> flown_back(const ThreatDef& ball, int steps, float step) {
  ThreatDef out = ball;
  for (int k = 0; k < steps; ++k) {
    out.position -= out.velocity * step;
    out.velocity.y() += out.gravity * step;
    if (out.position.y() < out.radius) return std::nullopt;
  }
  return out;
}

// One throw at one character standing at the origin in its idle. The first host step is one
// physics step, at whose end the throw is recognised; the choice comes a reaction delay later,
// at a step the throw is flown back by (and the idle's phase too), so that the choice sees the
// scenario the bake labelled. A throw too low to fly back is played with no delay.
Result<Played> play_one(const WhatIfContext& context, const Classifier& classifier,
                        const Scenario& scenario, float budget_us, int verify_candidates,
                        float reaction_delay) {
  const float step = context.model.step;
  int delay_steps = 0;
  if (reaction_delay > 0.0f) {
    const double decide_at = static_cast<double>(step) + reaction_delay;
    delay_steps = static_cast<int>(std::ceil(decide_at / step - 1e-4));
  }
  std::optional<ThreatDef> ball = flown_back(scenario.ball, delay_steps, step);
  if (!ball) {
    ball = scenario.ball;
    reaction_delay = 0.0f;
    delay_steps = 1;  // the choice at the first step, from the throw one step on
  }
  const float idle_length = context.library->clip(context.library->idle_index()).duration();
  float phase = scenario.start_phase - static_cast<float>(delay_steps) * step;
  while (phase < 0.0f) phase += idle_length;
  SceneDef scene_def;
  scene_def.physics_step = context.model.step;
  scene_def.verify_budget_us = budget_us;
  Scene scene(scene_def);
  const CharacterAssets assets{context.library, context.body, &classifier, &context, 0};
  ControllerDef def;
  def.reaction_delay_s = reaction_delay;
  def.verify_candidates = verify_candidates;
  auto id = scene.add_character(assets, def, Transform::identity(), phase);
  if (!id.ok()) return id.error();
  if (auto spawned = scene.spawn_threat(*ball); !spawned.ok()) return spawned.error();
  Played out;
  for (int frame = 0; frame <= kFrames; ++frame) {
    if (Status s = scene.step(frame == 0 ? step : kFrame); !s.ok()) {
      return s.error();
    }
    const int64_t spent = scene.last_verification().spent;
    out.spent += spent;
    out.largest_frame = std::max(out.largest_frame, spent);
    for (const SceneEvent& e : scene.events()) {
      if (e.type == SceneEvent::Type::kContact) out.damage += e.damage;
    }
    scene.clear_events();
  }
  const auto& decision = scene.character(*id)->last_decision();
  out.switched = decision && decision->switched_step >= 0;
  return out;
}

}  // namespace

Result<VerifiedPlay> play_verified(const WhatIfContext& context, const Classifier& classifier,
                                   const BakeConfig& config, const ObservationSet& heldout,
                                   const VerifiedPlayOptions& options) {
  if (heldout.seed != config.seed) {
    return Error{ErrorCode::kInvalidArgument,
                 "verified play: the held-out set was not baked from this config (seed " +
                     std::to_string(heldout.seed) + " against " + std::to_string(config.seed) +
                     ")"};
  }
  const auto& all = heldout.observations;
  const size_t n = options.scenarios > 0
                       ? std::min(all.size(), static_cast<size_t>(options.scenarios))
                       : all.size();
  VerifiedPlay out;
  out.scenarios = static_cast<int>(n);
  std::array<double, kEvalRegionCount> idle_region{};
  for (size_t i = 0; i < n; ++i) {
    out.oracle_damage += all[i].oracle_damage();
    const double idle = all[i].damage_of(Candidate::kKeepIdling);
    out.idle_damage += idle;
    idle_region[static_cast<size_t>(region_slot(all[i]))] += idle;
  }
  for (float budget : options.budgets_us) {
    std::vector<Played> played(n);
    std::vector<std::optional<Error>> errors(n);
    std::vector<std::thread> threads;
    const int count = std::max(1, options.threads);
    for (int t = 0; t < count; ++t) {
      threads.emplace_back([&, t] {
        for (size_t i = static_cast<size_t>(t); i < n; i += static_cast<size_t>(count)) {
          const Scenario s = bake_scenario(context, config, all[i].index);
          auto r = play_one(context, classifier, s, budget, options.verify_candidates,
                            options.reaction_delay_s);
          if (r.ok()) {
            played[i] = *r;
          } else {
            errors[i] = r.error();
          }
        }
      });
    }
    for (std::thread& t : threads) t.join();
    VerifiedPlayRow row;
    row.budget_us = budget;
    std::array<double, kEvalRegionCount> region_damage{};
    std::vector<double> cpu;
    for (size_t i = 0; i < n; ++i) {
      if (errors[i]) return *errors[i];
      row.mean_damage += played[i].damage;
      region_damage[static_cast<size_t>(region_slot(all[i]))] += played[i].damage;
      row.switched += played[i].switched ? 1 : 0;
      cpu.push_back(static_cast<double>(played[i].spent) * 1e-3);
      row.largest_frame_us =
          std::max(row.largest_frame_us, static_cast<double>(played[i].largest_frame) * 1e-3);
    }
    row.mean_damage /= static_cast<double>(n);
    const double oracle = out.oracle_damage / static_cast<double>(n);
    const double idle = out.idle_damage / static_cast<double>(n);
    row.regret_share = oracle > 0.0 ? (row.mean_damage - oracle) / oracle : 0.0;
    row.reduction_vs_idle = idle > 0.0 ? 1.0 - row.mean_damage / idle : 0.0;
    for (size_t r = 0; r < kEvalRegionCount; ++r) {
      row.region_reduction[r] =
          idle_region[r] > 0.0 ? 1.0 - region_damage[r] / idle_region[r] : 0.0;
    }
    row.cpu_per_threat_p50_us = percentile(cpu, 0.5);
    row.cpu_per_threat_p95_us = percentile(cpu, 0.95);
    out.rows.push_back(row);
  }
  out.oracle_damage /= static_cast<double>(n);
  out.idle_damage /= static_cast<double>(n);
  return out;
}

std::string verified_markdown(const VerifiedPlay& v, int candidates, const char* heading,
                              bool targets) {
  std::string md;
  const auto add = [&md](const char* format, auto... args) { append_format(md, format, args...); };
  add("\n%s\n\n"
      "The first %d held-out throws, each thrown at a character in a Scene (the game's "
      "controller, response and physics) with the game's reaction delay, the throw flown back by "
      "the steps the choice waits so that the choice sees the bake's scenario; once per "
      "verification budget (modelled CPU per 60 Hz frame of the world; 0 is the classifier "
      "alone), shortlists of %d. Damage is what the game's response reported; the oracle's "
      "(%.4f) and keeping idle's (%.4f) are the bake's on the same throws. *Switched*: throws on "
      "which verification changed the classifier's choice. CPU per threat is the modelled CPU "
      "the verification spent on the throw.\n\n",
      heading, v.scenarios, candidates, v.oracle_damage, v.idle_damage);
  add("| budget / frame | mean damage | regret / oracle | reduction vs idling | head | trunk | "
      "pelvis | legs | switched | CPU per threat p50 | p95 | largest frame |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const VerifiedPlayRow& r : v.rows) {
    add("| %.0f us | %.4f | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %d | "
        "%.0f us | %.0f us | %.0f us |\n",
        r.budget_us, r.mean_damage, 100.0 * r.regret_share, 100.0 * r.reduction_vs_idle,
        100.0 * r.region_reduction[0], 100.0 * r.region_reduction[1], 100.0 * r.region_reduction[2],
        100.0 * r.region_reduction[3], r.switched, r.cpu_per_threat_p50_us, r.cpu_per_threat_p95_us,
        r.largest_frame_us);
  }
  const float default_budget = SceneDef{}.verify_budget_us;
  for (const VerifiedPlayRow& r : v.rows) {
    if (!targets) break;
    const bool regions_above_zero = std::all_of(
        r.region_reduction.begin(), r.region_reduction.end(), [](double x) { return x > 0.0; });
    if (r.budget_us == default_budget) {
      add("\n- At the default budget (%.0f us): regret %.1f %% (limit 10 %%): %s; damage of idling "
          "cut by %.1f %% (at least 45 %%): %s; every region above 0: %s\n",
          r.budget_us, 100.0 * r.regret_share, r.regret_share <= 0.10 ? "met" : "NOT met",
          100.0 * r.reduction_vs_idle, r.reduction_vs_idle >= 0.45 ? "met" : "NOT met",
          regions_above_zero ? "met" : "NOT met");
    }
    if (r.budget_us == 0.0f) {
      add("\n- The classifier alone, played: regret %.1f %% (limit 35 %%): %s\n",
          100.0 * r.regret_share, r.regret_share <= 0.35 ? "met" : "NOT met");
    }
  }
  return md;
}

std::string verified_json(const VerifiedPlay& v) {
  nlohmann::ordered_json j;
  j["scenarios"] = v.scenarios;
  j["oracle_mean_damage"] = v.oracle_damage;
  j["keep_idling_mean_damage"] = v.idle_damage;
  for (const VerifiedPlayRow& r : v.rows) {
    j["rows"].push_back({{"budget_us", r.budget_us},
                         {"mean_damage", r.mean_damage},
                         {"regret_share_of_oracle", r.regret_share},
                         {"reduction_vs_keep_idling", r.reduction_vs_idle},
                         {"region_reduction", r.region_reduction},
                         {"switched", r.switched},
                         {"cpu_per_threat_p50_us", r.cpu_per_threat_p50_us},
                         {"cpu_per_threat_p95_us", r.cpu_per_threat_p95_us},
                         {"largest_frame_us", r.largest_frame_us}});
  }
  return j.dump(2);
}

}  // namespace flinch::tools
