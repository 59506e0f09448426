// SPDX-License-Identifier: MIT
// Physics costs (issue 5): a ragdoll step (passive, and tracking the idle), and what-if
// simulations per core-second with and without the fast path. Anchors: Bullet's own Ragdolls
// benchmark, about 28-33 us per passive 11-body ragdoll per step; the paper, about 0.22 CPU-s
// per what-if in 2007.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <numbers>
#include <vector>

#include "runtime/io/library_archive.h"
#include "runtime/response/what_if.h"
#include "support/default_library.h"

namespace flinch {
namespace {

struct Setup {
  Library library;
  BodyModel body;
  WhatIfContext context;
  std::vector<Scenario> scenarios;
  std::vector<Candidate> candidates;
};

const Setup& setup() {
  static const Setup* s = [] {
    Library lib = testing::load_default_library();
    BodyModel body = BodyModel::build(lib.skeleton()).value();
    auto* out = new Setup{std::move(lib), body, {}, {}, {}};
    out->context = make_what_if_context(out->library, out->body).value();
    // 64 throws around the character at every height, a quarter of them wide; each paired with
    // a clip (or the idle) in turn.
    for (int k = 0; k < 64; ++k) {
      const float azimuth = 2.0f * std::numbers::pi_v<float> * static_cast<float>(k) / 64.0f;
      const float height = 0.2f + 1.6f * static_cast<float>((k * 37) % 64) / 64.0f;
      const float distance = 2.0f + static_cast<float>(k % 5) * 0.6f;
      const float speed = 6.0f + static_cast<float>((k * 11) % 7) * 3.0f;
      const float offset = k % 4 == 0 ? 0.9f : 0.0f;
      Scenario sc;
      const Vec3 dir(std::sin(azimuth), 0.0f, std::cos(azimuth));
      const Vec3 target(0.0f, height, 0.0f);
      sc.ball.position = target + distance * dir;
      const float t = distance / speed;
      const Vec3 aim = target + offset * Vec3(dir.z(), 0.0f, -dir.x());
      sc.ball.velocity = (aim - sc.ball.position) / t + Vec3(0.0f, 0.5f * 9.81f * t, 0.0f);
      sc.impact_time = t;
      sc.duration = t + 0.5f;
      sc.start_phase = static_cast<float>(k) * 0.125f;
      out->scenarios.push_back(sc);
      Candidate c;
      c.clip = k % 3 == 0 ? Candidate::kKeepIdling : 1 + (k * 7) % (out->library.clip_count() - 1);
      out->candidates.push_back(c);
    }
    return out;
  }();
  return *s;
}

std::vector<Transform> idle_fk(const Setup& s, float t) {
  const Clip& idle = s.library.clip(s.library.idle_index());
  Pose pose(s.library.skeleton().joint_count());
  idle.sample(t, pose);
  std::vector<Transform> model(pose.rotations.size());
  local_to_model(s.library.skeleton(), pose, model);
  return model;
}

// A ragdoll built at rest in the idle's first frame, held in place: the bodies, joints and
// motors alone, as the step was measured since issue 5 (the pushable body's welds and stance
// come with a response: BM_FrameResponding against BM_FrameRespondingHeld).
std::unique_ptr<Ragdoll> idle_ragdoll(PhysicsWorld& world, const Setup& s) {
  const std::vector<Transform> pose = idle_fk(s, 0.0f);
  RagdollDef held;
  held.pushable = false;
  return Ragdoll::build(world, s.library.skeleton(), s.body, held, pose, pose).value();
}

void BM_RagdollStepPassive(benchmark::State& state) {
  const Setup& s = setup();
  PhysicsWorld world;
  const std::unique_ptr<Ragdoll> ragdoll = idle_ragdoll(world, s);
  for (auto _ : state) world.step();  // no tracking: the 16 bodies fall and pile up on the floor
}
BENCHMARK(BM_RagdollStepPassive)->Unit(benchmark::kMicrosecond);

void BM_RagdollStepTracking(benchmark::State& state) {
  const Setup& s = setup();
  PhysicsWorld world;
  if (state.range(0) > 0) world.set_solver_iterations(static_cast<int>(state.range(0)));
  const std::unique_ptr<Ragdoll> ragdoll = idle_ragdoll(world, s);
  const std::vector<Transform> target = idle_fk(s, 0.5f);
  for (auto _ : state) {
    ragdoll->track(target);
    world.step();
  }
}
// The argument: solver iterations (0: the world's kSolverIterations).
BENCHMARK(BM_RagdollStepTracking)->Arg(0)->Arg(6)->Arg(8)->Arg(10)->Unit(benchmark::kMicrosecond);

// The pushable body standing on both pinned feet, tracking the idle; the argument: 1 puts the
// pinned feet back after each step (Ragdoll::keep_planted_feet, what a response does), 0 leaves
// them to the welds alone. The pair is what keeping the feet costs per step.
void BM_RagdollStepPushable(benchmark::State& state) {
  const Setup& s = setup();
  PhysicsWorld world;
  const std::vector<Transform> pose = idle_fk(s, 0.0f);
  const std::unique_ptr<Ragdoll> ragdoll =
      Ragdoll::build(world, s.library.skeleton(), s.body, RagdollDef{}, pose, pose).value();
  for (int side : {0, 1}) ragdoll->pin_foot(side, true);
  const std::vector<Transform> target = idle_fk(s, 0.5f);
  const bool keep_feet = state.range(0) != 0;
  for (auto _ : state) {
    ragdoll->track(target);
    world.step();
    if (keep_feet) ragdoll->keep_planted_feet();
  }
}
BENCHMARK(BM_RagdollStepPushable)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void what_if(benchmark::State& state, bool fast) {
  const Setup& s = setup();
  size_t next = 0;
  double simulated = 0.0, runs = 0.0;
  for (auto _ : state) {
    auto r = simulate(s.context, s.scenarios[next], s.candidates[next], WhatIfOptions{fast});
    benchmark::DoNotOptimize(r);
    simulated += r->simulated ? 1.0 : 0.0;
    runs += 1.0;
    next = (next + 1) % s.scenarios.size();
  }
  state.SetItemsProcessed(state.iterations());  // items/s = what-ifs per core-second
  state.counters["physics_share"] = simulated / runs;
}

void BM_WhatIfFull(benchmark::State& state) { what_if(state, false); }
void BM_WhatIfFastPath(benchmark::State& state) { what_if(state, true); }
BENCHMARK(BM_WhatIfFull)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WhatIfFastPath)->Unit(benchmark::kMillisecond);

// The verification's cost model against the clock: every what-if of the set run in slices of
// state.range(0) modelled microseconds, each slice timed. Counters: the CPU a slice really took
// over what the model charged (median, 95th percentile, largest; above 1 the model is
// optimistic), the largest slice's real time, and the modelled cost of a whole what-if.
void BM_WhatIfSlices(benchmark::State& state) {
  const Setup& s = setup();
  const int64_t budget = state.range(0) * 1000;
  std::vector<double> ratio;
  double largest_us = 0.0, modelled_total = 0.0, real_total = 0.0, runs = 0.0;
  for (auto _ : state) {
    for (size_t i = 0; i < s.scenarios.size(); ++i) {
      auto run = WhatIfRun::start(s.context, s.scenarios[i], s.candidates[i]);
      while (!run->done()) {
        const auto t0 = std::chrono::steady_clock::now();
        const int64_t modelled = run->advance(budget);
        const double real =
            std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
        ratio.push_back(real / static_cast<double>(std::max<int64_t>(modelled, 1)));
        largest_us = std::max(largest_us, real * 1e-3);
        real_total += real;
      }
      modelled_total += static_cast<double>(run->spent());
      runs += 1.0;
    }
  }
  std::sort(ratio.begin(), ratio.end());
  state.counters["real_over_model_p50"] = ratio[ratio.size() / 2];
  state.counters["real_over_model_p95"] = ratio[ratio.size() * 95 / 100];
  state.counters["real_over_model_max"] = ratio.back();
  state.counters["real_over_model_all"] = real_total / modelled_total;
  state.counters["largest_slice_us"] = largest_us;
  state.counters["modelled_us_per_what_if"] = modelled_total / runs * 1e-3;
}
BENCHMARK(BM_WhatIfSlices)->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

// What WhatIfCost's physics constants are measured by: every what-if of the set advanced one
// unit of work at a time, each physics step timed with the solver iterations it ran. Counters: a
// least-squares fit of a step's real CPU (less its frames' and sweeps' modelled share) over its
// iterations, the step's fixed part and the price of an iteration; the iterations per step
// (median, 95th percentile, largest); and the real CPU of the units with no physics over their
// modelled cost (median), which says whether the synthesis' constants still hold.
void BM_WhatIfStepCost(benchmark::State& state) {
  const Setup& s = setup();
  std::vector<double> iterations, non_physics_ratio;
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, n = 0.0;
  for (auto _ : state) {
    for (size_t i = 0; i < s.scenarios.size(); ++i) {
      auto run = WhatIfRun::start(s.context, s.scenarios[i], s.candidates[i]);
      while (!run->done()) {
        const int64_t iterations_before = run->solver_iterations();
        const auto t0 = std::chrono::steady_clock::now();
        const int64_t modelled = run->advance(1);
        const double real =
            std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
        const auto x = static_cast<double>(run->solver_iterations() - iterations_before);
        if (x == 0.0) {
          if (modelled > 0) non_physics_ratio.push_back(real / static_cast<double>(modelled));
          continue;
        }
        const double y =
            real - static_cast<double>(modelled - WhatIfCost::kPhysicsStep -
                                       static_cast<int64_t>(x) * WhatIfCost::kSolverIteration);
        iterations.push_back(x);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        n += 1.0;
      }
    }
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  state.counters["fit_step_ns"] = (sy - slope * sx) / n;
  state.counters["fit_iteration_ns"] = slope;
  std::sort(iterations.begin(), iterations.end());
  state.counters["iterations_p50"] = iterations[iterations.size() / 2];
  state.counters["iterations_p95"] = iterations[iterations.size() * 95 / 100];
  state.counters["iterations_max"] = iterations.back();
  std::sort(non_physics_ratio.begin(), non_physics_ratio.end());
  state.counters["non_physics_real_over_model_p50"] =
      non_physics_ratio[non_physics_ratio.size() / 2];
}
BENCHMARK(BM_WhatIfStepCost)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace flinch
