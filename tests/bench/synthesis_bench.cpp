// SPDX-License-Identifier: MIT
// Synthesis costs over the default library (issue 4): planning a transition (support foot,
// L-BFGS balance solve, alignment, retiming) and synthesising one frame of it. Each benchmark
// cycles through every clip of the library; besides Google Benchmark's mean it reports the
// median and the maximum over the clips (counters median_us, max_us), measured per clip.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "runtime/io/library_archive.h"
#include "runtime/synthesis/transition.h"
#include "support/default_library.h"

namespace flinch {
namespace {

struct Setup {
  Library library;
  BodyModel body;
  std::vector<int> examples;  // every non-idle clip
  SynthesisRig rig() const { return {&library.skeleton(), &body}; }
  ClipPlayback idle_at(float phase) const {
    const Clip& idle = library.clip(library.idle_index());
    return {&idle, phase * idle.duration(), 1.0f, Transform::identity()};
  }
};

const Setup& setup() {
  static const Setup s = [] {
    Library lib = testing::load_default_library();
    BodyModel body = BodyModel::build(lib.skeleton()).value();
    Setup out{std::move(lib), body, {}};
    for (int i = 0; i < out.library.clip_count(); ++i) {
      if (!out.library.clip(i).tags().is_idle) out.examples.push_back(i);
    }
    return out;
  }();
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Per-clip cost of `work(clip)`, the best of 5 passes per clip, then median and max over clips.
template <typename Work>
void per_clip_counters(benchmark::State& state, const Setup& s, Work work) {
  std::vector<double> per_clip;
  for (int clip : s.examples) {
    double best = 1e30;
    for (int pass = 0; pass < 5; ++pass) {
      const auto t0 = std::chrono::steady_clock::now();
      work(clip);
      const auto t1 = std::chrono::steady_clock::now();
      best = std::min(best, std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    per_clip.push_back(best);
  }
  state.counters["median_us"] = median(per_clip);
  state.counters["max_us"] = *std::max_element(per_clip.begin(), per_clip.end());
}

void BM_TransitionPlan(benchmark::State& state) {
  const Setup& s = setup();
  SynthesisScratch scratch(s.library.skeleton().joint_count());
  TransitionTiming timing;
  timing.apex_at = 0.45f;
  size_t next = 0;
  double iterations = 0.0, solved = 0.0, plans = 0.0;
  for (auto _ : state) {
    const Clip& example = s.library.clip(s.examples[next]);
    next = (next + 1) % s.examples.size();
    auto tr = Transition::plan(s.rig(), s.idle_at(0.3f), example, 0.0f, timing, scratch);
    iterations += tr->balance().solver_iterations;
    solved += tr->balance().solver_iterations > 0 ? 1.0 : 0.0;
    plans += 1.0;
    benchmark::DoNotOptimize(tr);
  }
  // How often the L-BFGS pelvis solve ran (a goal already met needs none) and how long it took.
  state.counters["solved_share"] = solved / plans;
  state.counters["lbfgs_iters"] = solved > 0.0 ? iterations / solved : 0.0;
  per_clip_counters(state, s, [&](int clip) {
    auto tr =
        Transition::plan(s.rig(), s.idle_at(0.3f), s.library.clip(clip), 0.0f, timing, scratch);
    benchmark::DoNotOptimize(tr);
  });
}
BENCHMARK(BM_TransitionPlan)->Unit(benchmark::kMicrosecond);

// One synthesised frame inside the blend (both motions sampled, blended, both legs solved): the
// most expensive phase of a transition.
void BM_TransitionFrame(benchmark::State& state) {
  const Setup& s = setup();
  SynthesisScratch scratch(s.library.skeleton().joint_count());
  std::vector<Transition> transitions;
  for (int clip : s.examples) {
    transitions.push_back(
        Transition::plan(s.rig(), s.idle_at(0.6f), s.library.clip(clip), 0.0f, {}, scratch)
            .value());
  }
  Pose out(s.library.skeleton().joint_count());
  size_t next = 0;
  int step = 0;
  for (auto _ : state) {
    const Transition& tr = transitions[next];
    const float u = static_cast<float>(step % 16) / 16.0f;
    tr.evaluate(tr.blend_start() + u * (tr.blend_end() - tr.blend_start()), scratch, out);
    benchmark::DoNotOptimize(out.rotations.data());
    next = (next + 1) % transitions.size();
    ++step;
  }
  per_clip_counters(state, s, [&](int clip) {
    const auto it = std::find(s.examples.begin(), s.examples.end(), clip);
    const Transition& tr = transitions[static_cast<size_t>(it - s.examples.begin())];
    tr.evaluate(0.5f * (tr.blend_start() + tr.blend_end()), scratch, out);
    benchmark::DoNotOptimize(out.rotations.data());
  });
}
BENCHMARK(BM_TransitionFrame)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace flinch
