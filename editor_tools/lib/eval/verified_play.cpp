// SPDX-License-Identifier: MIT
#include "editor_tools/lib/eval/verified_play.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <thread>

#include "editor_tools/lib/bake/bake.h"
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

int region_of(const Observation& o) {
  for (int r = 0; r < 4; ++r) {
    if (o.features[feature_at::kRegionOneHot + static_cast<size_t>(r)] > 0.5) return r;
  }
  return 1;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1))];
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
  std::array<double, 4> idle_region{};
  for (size_t i = 0; i < n; ++i) {
    out.oracle_damage += all[i].oracle_damage();
    const double idle = all[i].damage_of(Candidate::kKeepIdling);
    out.idle_damage += idle;
    idle_region[static_cast<size_t>(region_of(all[i]))] += idle;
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
    std::array<double, 4> region_damage{};
    std::vector<double> cpu;
    for (size_t i = 0; i < n; ++i) {
      if (errors[i]) return *errors[i];
      row.mean_damage += played[i].damage;
      region_damage[static_cast<size_t>(region_of(all[i]))] += played[i].damage;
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
    for (size_t r = 0; r < 4; ++r) {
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

}  // namespace flinch::tools
