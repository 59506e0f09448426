// SPDX-License-Identifier: MIT
// Characters the host moves and animates, through libflinch.so as an engine calls it: every
// frame each walking character gets its placement and base pose (a CMU mocap walk cycle on its
// own 31-joint skeleton) and gives its pose back, then the world steps once.
//   BM_CapiPassThrough/N      N walking characters, nothing threatening: the pass-through.
//                             Target: <= 1 us per character per 60 Hz frame.
//   BM_CapiHostDrivenMixed    1,000 walking characters and 50 anticipating ones (Flinch's idle,
//                             a head-high ball each) in one world. Target: <= 2 ms per frame.
//   BM_CapiCreateCharacter/0|1 creating a character whose sized body is shared (0) or new (1).
// The counter us_per_character is the frame time divided by the characters.
#include <benchmark/benchmark.h>
#include <flinch/flinch.h>

#include <cmath>
#include <cstddef>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "common/walk_cycle.h"

namespace {

constexpr float kFrame = 1.0f / 60.0f;

std::vector<char> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

flinch_transform to_c(const sample_files::Rigid& r) {
  flinch_transform t{};
  sample_files::write_transform(r, t.translation, t.rotation);
  return t;
}

const sample_files::MocapClip& walk_take() {
  static const sample_files::MocapClip take = [] {
    sample_files::MocapClip clip;
    std::string error;
    sample_files::read_bvh_file(FLINCH_SOURCE_DIR
                                "/tests/data/mocap/cmu_131_01_start_walk_stop_3dsmax.bvh",
                                0.056444f, clip, error);
    return clip;
  }();
  return take;
}

// One walking character's host side: where it is in the walk and the buffer it reads into.
struct Walker {
  flinch_character character{};
  int frame = 0;
  float x = 0.0f;
  flinch_transform placement{};
  std::vector<flinch_transform> out;
};

// The walk cycle sampled at 60 Hz once, as a game's animation system would hand out its poses:
// the benchmark times Flinch's calls, not the host's sampling.
struct WalkFrames {
  std::vector<flinch_transform> placements;
  std::vector<std::vector<flinch_transform>> bases;
  float cycle_x = 0.0f, cycle_z = 0.0f;  // a whole cycle's root motion

  explicit WalkFrames(const sample_files::WalkCycle& walk) {
    const int n = static_cast<int>(std::lround(walk.period() / kFrame));
    std::vector<sample_files::Rigid> local;
    for (int f = 0; f <= n; ++f) {
      sample_files::Rigid p;
      walk.sample(static_cast<float>(f) * walk.period() / static_cast<float>(n), 0.0f, p, local);
      if (f == n) {
        cycle_x = p.translation.x;
        cycle_z = p.translation.z;
        break;
      }
      placements.push_back(to_c(p));
      std::vector<flinch_transform> base;
      for (const sample_files::Rigid& r : local) base.push_back(to_c(r));
      bases.push_back(std::move(base));
    }
  }
};

struct HostWorld {
  flinch_context ctx{};
  flinch_library lib{};
  flinch_classifier cls{};
  flinch_world world{};
  sample_files::WalkCycle walk;
  std::unique_ptr<WalkFrames> frames;
  std::vector<Walker> walkers;
  std::vector<flinch_character> anticipating;
  std::vector<flinch_transform> out;  // an anticipating character's pose
  bool ok = false;

  HostWorld(int walking, int anticipating_count) {
    const flinch_context_def cdef = flinch_default_context_def();
    if (flinch_context_create(&cdef, &ctx) != FLINCH_OK) return;
    const std::vector<char> flib = read_file(FLINCH_SOURCE_DIR "/assets/default.flib");
    const std::vector<char> fcls = read_file(FLINCH_SOURCE_DIR "/assets/default.fcls");
    if (flinch_library_load(ctx, flib.data(), flib.size(), &lib) != FLINCH_OK) return;
    if (flinch_classifier_load(ctx, fcls.data(), fcls.size(), &cls) != FLINCH_OK) return;
    const flinch_world_def wdef = flinch_default_world_def();
    if (flinch_world_create(ctx, &wdef, &world) != FLINCH_OK) return;
    const sample_files::MocapClip& take = walk_take();
    if (take.frames.empty() || !walk.cut(take, 4.3f, 6.2f)) return;
    frames = std::make_unique<WalkFrames>(walk);
    std::vector<const char*> names;
    for (const std::string& n : take.skeleton.names) names.push_back(n.c_str());
    std::vector<flinch_transform> bind;
    for (const sample_files::Rigid& r : take.skeleton.bind_local) bind.push_back(to_c(r));
    flinch_character_def def = flinch_default_character_def();
    def.library = lib;
    def.classifier = cls;
    def.joint_count = static_cast<uint32_t>(names.size());
    def.joint_names = names.data();
    def.joint_parents = take.skeleton.parents.data();
    def.bind_pose = bind.data();
    for (int i = 0; i < walking; ++i) {
      Walker w;
      w.x = 3.0f * static_cast<float>(i);
      def.position[0] = w.x;
      if (flinch_character_create(world, &def, &w.character) != FLINCH_OK) return;
      w.frame = 7 * i;
      w.out.resize(names.size());
      walkers.push_back(std::move(w));
      if (!feed(walkers.back())) return;
      if (flinch_character_set_animation_source(world, walkers.back().character,
                                                FLINCH_ANIMATION_HOST_POSE) != FLINCH_OK) {
        return;
      }
    }
    // The anticipating ones stand 100 m away from the walkers, in a line of their own.
    for (int i = 0; i < anticipating_count; ++i) {
      def.position[0] = 3.0f * static_cast<float>(i);
      def.position[2] = -100.0f;
      def.idle_phase = 0.37f * static_cast<float>(i);
      flinch_character c{};
      if (flinch_character_create(world, &def, &c) != FLINCH_OK) return;
      anticipating.push_back(c);
    }
    out.resize(names.size());
    ok = true;
  }
  ~HostWorld() {
    if (ctx.generation != 0) flinch_context_destroy(ctx);
  }
  HostWorld(const HostWorld&) = delete;
  HostWorld& operator=(const HostWorld&) = delete;

  bool feed(Walker& w) {
    const int n = static_cast<int>(frames->placements.size());
    const int in_cycle = w.frame % n;
    const auto cycles = static_cast<float>(w.frame / n);
    w.placement = frames->placements[static_cast<size_t>(in_cycle)];
    w.placement.translation[0] += w.x + cycles * frames->cycle_x;
    w.placement.translation[2] += cycles * frames->cycle_z;
    const std::vector<flinch_transform>& base = frames->bases[static_cast<size_t>(in_cycle)];
    return flinch_character_set_placement(world, w.character, &w.placement) == FLINCH_OK &&
           flinch_character_set_base_pose(world, w.character, base.data(),
                                          static_cast<uint32_t>(base.size())) == FLINCH_OK;
  }

  // A head-high ball at each anticipating character from 7 m with a long flight (CMU's
  // skeleton, to which the character is sized, stands 1.45 m), and steps until every one
  // anticipates.
  bool throw_at_anticipating() {
    for (int i = 0; i < static_cast<int>(anticipating.size()); ++i) {
      const float flight = 1.1f;
      flinch_threat_def def = flinch_default_threat_def();
      def.position[0] = 3.0f * static_cast<float>(i);
      def.position[1] = 1.36f;
      def.position[2] = -100.0f + 7.0f;
      def.velocity[2] = -7.0f / flight;
      def.velocity[1] = 0.5f * 9.81f * flight;
      flinch_threat t{};
      if (flinch_threat_spawn(world, &def, &t) != FLINCH_OK) return false;
    }
    for (int f = 0; f < 120 && !all_anticipating(); ++f) frame();
    return all_anticipating();
  }

  bool all_anticipating() const {
    for (const flinch_character c : anticipating) {
      flinch_character_state s{};
      if (flinch_character_get_state(world, c, &s) != FLINCH_OK ||
          s != FLINCH_CHARACTER_ANTICIPATING) {
        return false;
      }
    }
    return true;
  }

  // One host frame: every walker fed and read back, the anticipating ones read, a world step.
  void frame() {
    for (Walker& w : walkers) {
      ++w.frame;
      feed(w);
    }
    flinch_world_step(world, kFrame);
    for (Walker& w : walkers) {
      flinch_character_get_pose(world, w.character, FLINCH_POSE_LOCAL, w.out.data(),
                                static_cast<uint32_t>(w.out.size()), nullptr);
    }
    for (const flinch_character c : anticipating) {
      flinch_character_get_pose(world, c, FLINCH_POSE_LOCAL, out.data(),
                                static_cast<uint32_t>(out.size()), nullptr);
    }
    flinch_event e{};
    int32_t has = 1;
    while (has == 1 && flinch_world_poll_event(world, &e, &has) == FLINCH_OK) {
    }
  }
};

// Creating a character on CMU's skeleton: arg 0, one whose body the world already has (the
// skeleton of the walkers); arg 1, one of a size no character had (the skeleton scaled by a
// little more each time), whose sized body, clips and what-if context are built then.
void BM_CapiCreateCharacter(benchmark::State& state) {
  const bool new_size = state.range(0) == 1;
  HostWorld host(1, 0);
  if (!host.ok) {
    state.SkipWithError("cannot set the world up");
    return;
  }
  const sample_files::MocapClip& take = walk_take();
  std::vector<const char*> names;
  for (const std::string& n : take.skeleton.names) names.push_back(n.c_str());
  std::vector<flinch_transform> bind;
  for (const sample_files::Rigid& r : take.skeleton.bind_local) bind.push_back(to_c(r));
  flinch_character_def def = flinch_default_character_def();
  def.library = host.lib;
  def.classifier = host.cls;
  def.joint_count = static_cast<uint32_t>(names.size());
  def.joint_names = names.data();
  def.joint_parents = take.skeleton.parents.data();
  def.bind_pose = bind.data();
  int made = 0;
  for (auto _ : state) {
    if (new_size) {
      state.PauseTiming();
      for (size_t j = 0; j < bind.size(); ++j) {
        for (int k = 0; k < 3; ++k) {
          bind[j].translation[k] = to_c(take.skeleton.bind_local[j]).translation[k] *
                                   (1.0f + 1e-3f * static_cast<float>(made + 1));
        }
      }
      state.ResumeTiming();
    }
    flinch_character c{};
    if (flinch_character_create(host.world, &def, &c) != FLINCH_OK) {
      state.SkipWithError("flinch_character_create failed");
      return;
    }
    ++made;
    state.PauseTiming();
    flinch_character_destroy(host.world, c);
    state.ResumeTiming();
  }
}
BENCHMARK(BM_CapiCreateCharacter)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void per_character(benchmark::State& state, int64_t frames, int characters) {
  state.counters["characters"] = static_cast<double>(characters);
  state.counters["us_per_character"] =
      benchmark::Counter(static_cast<double>(frames) * characters * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_CapiPassThrough(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  HostWorld w(n, 0);
  if (!w.ok) {
    state.SkipWithError("could not build the walking characters");
    return;
  }
  int64_t frames = 0;
  for (auto _ : state) {
    w.frame();
    ++frames;
  }
  per_character(state, frames, n);
}
BENCHMARK(BM_CapiPassThrough)->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_CapiHostDrivenMixed(benchmark::State& state) {
  auto w = std::make_unique<HostWorld>(1000, 50);
  if (!w->ok || !w->throw_at_anticipating()) {
    state.SkipWithError("could not prepare 50 anticipating characters");
    return;
  }
  int64_t frames = 0;
  for (auto _ : state) {
    if (!w->all_anticipating()) {
      state.PauseTiming();
      w = std::make_unique<HostWorld>(1000, 50);
      if (!w->ok || !w->throw_at_anticipating()) {
        state.SkipWithError("could not prepare 50 anticipating characters");
        break;
      }
      state.ResumeTiming();
    }
    w->frame();
    ++frames;
  }
  per_character(state, frames, 1050);
}
BENCHMARK(BM_CapiHostDrivenMixed)->Unit(benchmark::kMicrosecond);

}  // namespace
