// SPDX-License-Identifier: MIT
// Frame cost of the anticipation scene (issue 7): one 60 Hz Scene::step for 1, 100 and 1,000
// characters, all idle, all anticipating, all responding (BM_FrameResponding: every frame of the
// response; BM_FrameImpact: only the frames around the contact, before the response settles),
// and 1,000 idle + 50 anticipating, on the committed default library and classifier. Targets per
// character and 60 Hz frame: idle
// <= 2 us, anticipating <= 30 us, responding <= 300 us; the mixed scene within 2 ms. The counter
// us_per_character is the frame time divided by the characters in the measured state.
//
// Anticipating and responding are states that last a fraction of a second, so each benchmark
// prepares a scene in that state (timing paused), measures frames while every character is still
// in it, and prepares a new one when the window closes. The choice itself (recognition, the
// classifier and the transition plan, once per threat) is measured on its own: BM_Choice.
//
// These scenes play the classifier's choices as they are (verification off, as when the targets
// were set). BM_FrameVerifying measures a world with the default verification budget while its
// characters verify: the frame's time against the budget (1 ms), for 1 and 50 characters.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <vector>

#include "runtime/control/controller.h"
#include "tests/support/default_character.h"

namespace flinch {
namespace {

constexpr float kFrame = 1.0f / 60.0f;
constexpr float kSpacing = 3.0f;  // characters stand in a line along +X, balls come from +Z

const testing::DefaultCharacter& assets() {
  static const std::unique_ptr<testing::DefaultCharacter> c = testing::load_default_character();
  return *c;
}

// The same character on the body held in place (RagdollDef::pushable off: no welds, no stance),
// to measure what the pushable body costs.
const testing::DefaultCharacter& held_assets() {
  static const std::unique_ptr<testing::DefaultCharacter> c =
      testing::load_default_character(testing::TestBody::kHeld);
  return *c;
}

// The hit reactions (assets/reactions.flib).
const Library& reactions() {
  static const Library library = testing::load_reactions_library();
  return library;
}

Vec3 spot(int i) { return Vec3(kSpacing * static_cast<float>(i), 0.0f, 0.0f); }

struct Prepared {
  std::unique_ptr<Scene> scene;
  std::vector<uint32_t> ids;
};

// kImpact: responding, and not yet settling (the frames around the contact, which run the bake's
// full solver; ControllerDef::settle_solver_iterations covers the rest of a response).
enum class Mode { kIdle, kAnticipating, kResponding, kImpact };

bool all_in(const Prepared& p, int n, Mode mode) {
  for (int i = 0; i < n; ++i) {
    const CharacterController& c = *p.scene->character(p.ids[static_cast<size_t>(i)]);
    const bool in = mode == Mode::kIdle           ? c.state() == ControllerState::kIdle
                    : mode == Mode::kAnticipating ? c.state() == ControllerState::kAnticipate
                    : mode == Mode::kResponding   ? c.state() == ControllerState::kRespond
                                                  : c.responding() && !c.settling();
    if (!in) return false;
  }
  return true;
}

// A scene of `n` characters in `mode` (and `idle_extra` idle ones beside them).
Prepared prepare(int n, Mode mode, int idle_extra = 0, bool held = false, bool reacting = false) {
  Prepared p;
  SceneDef classifier_only;
  classifier_only.verify_budget_us = 0.0f;
  p.scene = std::make_unique<Scene>(classifier_only);
  ControllerDef def;
  def.anticipate = mode == Mode::kIdle || mode == Mode::kAnticipating;
  for (int i = 0; i < n + idle_extra; ++i) {
    Transform at = Transform::identity();
    at.translation = spot(i);
    const float phase = 0.37f * static_cast<float>(i);
    const CharacterAssets character = (held ? held_assets() : assets()).assets();
    p.ids.push_back(*p.scene->add_character(character, def, at, phase));
    if (reacting) (void)p.scene->set_reactions(p.ids.back(), &reactions());
  }
  if (mode == Mode::kIdle) return p;
  // Anticipating: a head-high ball from 7 m with a long flight (a long anticipation). Responding:
  // a chest-high ball from 3 m that arrives at once.
  for (int i = 0; i < n; ++i) {
    const ThreatDef ball = mode == Mode::kAnticipating
                               ? testing::throw_at(spot(i), 0.0f, 7.0f, 1.62f, 1.1f)
                               : testing::throw_at(spot(i), 0.0f, 3.0f, 1.3f, 0.3f);
    (void)p.scene->spawn_threat(ball);
  }
  for (int frame = 0; frame < 120 && !all_in(p, n, mode); ++frame) (void)p.scene->step(kFrame);
  p.scene->clear_events();
  return p;
}

void run_frames(benchmark::State& state, Mode mode, int idle_extra = 0, bool held = false,
                bool reacting = false) {
  const int n = static_cast<int>(state.range(0));
  Prepared p = prepare(n, mode, idle_extra, held, reacting);
  int64_t frames = 0, windows = 1;
  for (auto _ : state) {
    if (!all_in(p, n, mode)) {
      state.PauseTiming();
      p = prepare(n, mode, idle_extra, held, reacting);
      ++windows;
      if (!all_in(p, n, mode)) {
        state.SkipWithError("could not prepare every character in the wanted state");
        break;
      }
      state.ResumeTiming();
    }
    (void)p.scene->step(kFrame);
    p.scene->clear_events();
    ++frames;
  }
  state.counters["characters"] = static_cast<double>(n);
  // How many frames one prepared state lasts: the frame that leaves it (a response beginning,
  // for anticipating characters) weighs more in a shorter window.
  state.counters["frames_per_window"] = static_cast<double>(frames) / static_cast<double>(windows);
  state.counters["us_per_character"] =
      benchmark::Counter(static_cast<double>(frames) * n * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_FrameIdle(benchmark::State& state) { run_frames(state, Mode::kIdle); }
void BM_FrameAnticipating(benchmark::State& state) { run_frames(state, Mode::kAnticipating); }
void BM_FrameResponding(benchmark::State& state) { run_frames(state, Mode::kResponding); }
void BM_FrameImpact(benchmark::State& state) { run_frames(state, Mode::kImpact); }
// The body held in place, beside the default pushable one: what the feet's welds and the
// stance's capture point cost every step.
void BM_FrameRespondingHeld(benchmark::State& state) {
  run_frames(state, Mode::kResponding, 0, /*held=*/true);
}
void BM_FrameImpactHeld(benchmark::State& state) {
  run_frames(state, Mode::kImpact, 0, /*held=*/true);
}
// A hit as it looks with everything on: the body playing its hit reaction.
void BM_FrameRespondingReacting(benchmark::State& state) {
  run_frames(state, Mode::kResponding, 0, /*held=*/false, /*reacting=*/true);
}
// 50 anticipating characters beside 1,000 idle ones: the target is 2 ms per frame.
void BM_FrameMixed1000Idle50Anticipating(benchmark::State& state) {
  run_frames(state, Mode::kAnticipating, 1000);
}

// `n` characters, each with a head-high ball from 7 m arriving in 1.1 s, in a world with the
// default verification budget: the frames from the one after recognition for as long as any
// character verifies. Counters: the world's budget, the most modelled CPU a frame spent (it may
// pass the budget by one unit of work, paid back the next frame), how many characters verified
// on average, and frames per prepared scene.
void BM_FrameVerifying(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto make = [&] {
    Prepared p;
    p.scene = std::make_unique<Scene>();
    for (int i = 0; i < n; ++i) {
      Transform at = Transform::identity();
      at.translation = spot(i);
      p.ids.push_back(
          *p.scene->add_character(assets().assets(), {}, at, 0.37f * static_cast<float>(i)));
      (void)p.scene->spawn_threat(testing::throw_at(spot(i), 0.0f, 7.0f, 1.62f, 1.1f));
    }
    (void)p.scene->step(kFrame);  // recognition: verifications begin
    p.scene->clear_events();
    return p;
  };
  const auto verifying = [&](const Prepared& p) {
    int v = 0;
    for (uint32_t id : p.ids) v += p.scene->character(id)->verifying() ? 1 : 0;
    return v;
  };
  Prepared p = make();
  int64_t frames = 0, windows = 1, most_spent = 0;
  double verifying_sum = 0.0;
  for (auto _ : state) {
    if (verifying(p) == 0) {
      state.PauseTiming();
      p = make();
      ++windows;
      state.ResumeTiming();
    }
    (void)p.scene->step(kFrame);
    state.PauseTiming();
    most_spent = std::max(most_spent, p.scene->last_verification().spent);
    verifying_sum += verifying(p);
    p.scene->clear_events();
    state.ResumeTiming();
    ++frames;
  }
  state.counters["characters"] = static_cast<double>(n);
  state.counters["world_budget_us"] = SceneDef{}.verify_budget_us;
  state.counters["most_modelled_us"] = static_cast<double>(most_spent) * 1e-3;
  state.counters["verifying"] = verifying_sum / static_cast<double>(frames);
  state.counters["frames_per_window"] = static_cast<double>(frames) / static_cast<double>(windows);
}

BENCHMARK(BM_FrameVerifying)->Arg(1)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrameIdle)->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrameAnticipating)->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrameResponding)->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrameImpact)->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrameRespondingHeld)->Arg(1)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrameImpactHeld)->Arg(1)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrameRespondingReacting)->Arg(1)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrameMixed1000Idle50Anticipating)->Arg(50)->Unit(benchmark::kMicrosecond);

// One choice: the frame on which a character recognises a threat after its reaction delay and
// picks and plans its anticipation (the sweep, the classifier, the transition's balance solve).
void BM_Choice(benchmark::State& state) {
  ControllerDef def;
  def.reaction_delay_s = 0.0f;
  std::optional<Scene> scene;  // built and torn down while the timer is paused
  for (auto _ : state) {
    state.PauseTiming();
    scene.reset();
    scene.emplace();
    const uint32_t id = *scene->add_character(assets().assets(), def, Transform::identity(), 0.2f);
    (void)scene->step(kFrame);
    (void)scene->spawn_threat(testing::throw_at(Vec3::Zero(), 0.0f, 7.0f, 1.62f, 1.1f));
    state.ResumeTiming();
    (void)scene->step(kFrame);  // recognises, chooses and plans in this frame
    state.PauseTiming();
    if (*scene->character_state(id) != ControllerState::kAnticipate) {
      state.SkipWithError("the character did not anticipate");
    }
    state.ResumeTiming();
  }
}
BENCHMARK(BM_Choice)->Unit(benchmark::kMicrosecond);

// Heap bytes per character, measured by the allocator (mallinfo2): idle, and responding (its own
// Bullet world and ragdoll).
void BM_MemoryPerCharacter(benchmark::State& state) {
  constexpr int kCount = 100;
  (void)assets();  // loaded once per process, not per character
  double idle_bytes = 0.0, responding_bytes = 0.0;
  for (auto _ : state) {
    const size_t before = mallinfo2().uordblks;
    Prepared idle = prepare(kCount, Mode::kIdle);
    const size_t with_idle = mallinfo2().uordblks;
    idle_bytes = static_cast<double>(with_idle - before) / kCount;
    idle = Prepared{};
    const size_t before_responding = mallinfo2().uordblks;
    Prepared responding = prepare(kCount, Mode::kResponding);
    const size_t with_responding = mallinfo2().uordblks;
    responding_bytes = static_cast<double>(with_responding - before_responding) / kCount;
  }
  state.counters["idle_bytes_per_character"] = idle_bytes;
  state.counters["responding_bytes_per_character"] = responding_bytes;
}
BENCHMARK(BM_MemoryPerCharacter)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace flinch
