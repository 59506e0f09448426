// SPDX-License-Identifier: MIT
// All memory through the host's hooks (issue 20): this test program replaces the C heap's entry
// points (malloc, free, calloc, realloc and the aligned ones, forwarding to glibc's own), so that
// every heap allocation made on a thread while it is "watched" is counted, whoever makes it —
// operator new, Bullet, libstdc++. A context with a counting host allocator then creates a world,
// and from there on every call (characters, balls, responses, hits, reactions, destruction) must
// take its memory from the host's hooks alone.
//
// The sanitizer build cannot replace malloc (ASan owns it), so there the suite only checks that
// the host's hooks carry the world's memory.
#include <dlfcn.h>
#include <doctest/doctest.h>
#include <execinfo.h>
#include <flinch/flinch.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "capi/capi_fixture.h"

#if !defined(FLINCH_SANITIZED_TESTS) && defined(__GLIBC__)
#define FLINCH_COUNT_HEAP 1
#else
#define FLINCH_COUNT_HEAP 0
#endif

namespace {

/// Heap allocations made on this thread while watched, with the call stack of each (up to a
/// limit).
struct HeapWatch {
  size_t allocations = 0;
  size_t bytes = 0;
  static constexpr int kKeptTraces = 8192;
  static constexpr int kFrames = 16;
  void* traces[kKeptTraces][kFrames] = {};
  int trace_sizes[kKeptTraces] = {};
};

thread_local HeapWatch* t_watch = nullptr;
thread_local bool t_in_hook = false;  // backtrace() may allocate: do not count our own calls

[[maybe_unused]] void note_allocation(size_t size) {
  if (t_watch == nullptr || t_in_hook) return;
  t_in_hook = true;
  HeapWatch& w = *t_watch;
  if (w.allocations < static_cast<size_t>(HeapWatch::kKeptTraces)) {
    const size_t i = w.allocations;
    w.trace_sizes[i] = backtrace(w.traces[i], HeapWatch::kFrames);
  }
  ++w.allocations;
  w.bytes += size;
  t_in_hook = false;
}

/// Whether an allocation's stack passes through Bullet (its libraries' code).
bool through_bullet(void* const* frames, int count) {
  for (int f = 0; f < count; ++f) {
    Dl_info info{};
    if (dladdr(frames[f], &info) == 0 || info.dli_fname == nullptr) continue;
    const std::string file = info.dli_fname;
    if (file.find("libBullet") != std::string::npos ||
        file.find("libLinearMath") != std::string::npos) {
      return true;
    }
  }
  return false;
}

size_t bullet_allocations(const HeapWatch& w) {
  size_t n = 0;
  const int kept = static_cast<int>(std::min<size_t>(w.allocations, HeapWatch::kKeptTraces));
  for (int i = 0; i < kept; ++i) n += through_bullet(w.traces[i], w.trace_sizes[i]) ? 1 : 0;
  return n;
}

/// Watches the calling thread's heap until the scope ends.
class WatchHeap {
 public:
  WatchHeap() { t_watch = &watch_; }
  ~WatchHeap() { t_watch = nullptr; }
  WatchHeap(const WatchHeap&) = delete;
  WatchHeap& operator=(const WatchHeap&) = delete;
  const HeapWatch& stop() {
    t_watch = nullptr;
    return watch_;
  }

 private:
  HeapWatch watch_;
};

/// The call stacks of the first `count` allocations, symbolised, for a message.
[[maybe_unused]] std::string where(const HeapWatch& w, int count) {
  std::string out;
  const int kept = static_cast<int>(std::min<size_t>(w.allocations, static_cast<size_t>(count)));
  for (int i = 0; i < kept; ++i) {
    char** names = backtrace_symbols(w.traces[i], w.trace_sizes[i]);
    out += "allocation " + std::to_string(i) + ":\n";
    for (int f = 1; names != nullptr && f < w.trace_sizes[i]; ++f) {
      out += "  " + std::string(names[f]) + "\n";
    }
    std::free(names);
  }
  return out;
}

}  // namespace

#if FLINCH_COUNT_HEAP
// glibc's own allocator, which these forward to (glibc documents replacing malloc this way).
extern "C" {
void* __libc_malloc(size_t);
void __libc_free(void*);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);

void* malloc(size_t size) {
  note_allocation(size);
  return __libc_malloc(size);
}
void free(void* p) { __libc_free(p); }
void* calloc(size_t n, size_t size) {
  note_allocation(n * size);
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  note_allocation(size);
  return __libc_realloc(p, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  note_allocation(size);
  return __libc_memalign(alignment, size);
}
void* memalign(size_t alignment, size_t size) {
  note_allocation(size);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  note_allocation(size);
  *out = __libc_memalign(alignment, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
}
#endif

namespace flinch::capi_testing {
namespace {

/// The counting host allocator, whose own bookkeeping (and the memory it hands out, which a real
/// host would take from its budget) is not what the watch is looking for.
struct HostHooks {
  CountingAllocator counter;
  static void* alloc(void* user_data, size_t size, size_t alignment) {
    const bool was = t_in_hook;
    t_in_hook = true;
    void* p =
        CountingAllocator::alloc(&static_cast<HostHooks*>(user_data)->counter, size, alignment);
    t_in_hook = was;
    return p;
  }
  static void free(void* user_data, void* ptr, size_t size, size_t alignment) {
    CountingAllocator::free(&static_cast<HostHooks*>(user_data)->counter, ptr, size, alignment);
  }
  void install(flinch_context_def& def) {
    def.alloc = &HostHooks::alloc;
    def.free = &HostHooks::free;
    def.user_data = this;
  }
};

// The phases of a world's life whose heap use is counted apart.
enum Phase { kCreateWorld, kCreateCharacters, kSpawnBalls, kStep, kRemoveBalls, kDestroy, kPhases };
constexpr const char* kPhaseNames[kPhases] = {
    "world creation", "character creation", "ball spawns", "steps", "ball removal", "destruction"};

struct PhaseWatch {
  HeapWatch phases[kPhases];
  void begin(Phase p) { t_watch = &phases[p]; }
  void end() { t_watch = nullptr; }
};

// A world on a counting host allocator, played through what a game does to it: characters
// created, balls thrown at the head, the trunk and the legs (anticipation, contact, the physical
// response, the hit reaction, the return to the idle), balls removed, the world destroyed.
void play_a_scene(flinch_context ctx, Stage& stage, flinch_library reactions, PhaseWatch& watch) {
  flinch_world_def wdef = flinch_default_world_def();
  flinch_world world{};
  watch.begin(kCreateWorld);
  REQUIRE(flinch_world_create(ctx, &wdef, &world) == FLINCH_OK);
  watch.end();
  std::vector<flinch_character> characters(3);
  std::vector<flinch_character_def> defs;
  for (size_t i = 0; i < characters.size(); ++i) {
    stage.position_flinch = Vec3f(3.0f * static_cast<float>(i), 0.0f, 0.0f);
    defs.push_back(stage.character_def());
  }
  for (size_t i = 0; i < characters.size(); ++i) {
    watch.begin(kCreateCharacters);
    const flinch_result made = flinch_character_create(world, &defs[i], &characters[i]);
    const flinch_result given = flinch_character_set_reactions(world, characters[i], reactions);
    watch.end();
    REQUIRE_MESSAGE(made == FLINCH_OK, stage.error());
    REQUIRE(given == FLINCH_OK);
  }
  int events = 0;
  std::vector<flinch_threat_def> throws;
  for (const float height : {1.6f, 1.1f, 0.4f}) {
    for (size_t i = 0; i < characters.size(); ++i) {
      stage.position_flinch = Vec3f(3.0f * static_cast<float>(i), 0.0f, 0.0f);
      ThrowSpec t;
      t.height = height;
      t.mass = 2.0f;  // heavy enough to be felt: a response, then a reaction
      t.azimuth_deg = 30.0f * static_cast<float>(i);
      throws.push_back(throw_def(stage, t));
    }
  }
  std::vector<flinch_threat> balls(characters.size());
  for (size_t round = 0; round < 3; ++round) {
    watch.begin(kSpawnBalls);
    for (size_t i = 0; i < balls.size(); ++i) {
      flinch_threat_spawn(world, &throws[round * balls.size() + i], &balls[i]);
    }
    watch.end();
    for (int frame = 0; frame < 150; ++frame) {
      watch.begin(kStep);
      const flinch_result stepped = flinch_world_step(world, 1.0f / 60.0f);
      flinch_event e{};
      int32_t has = 1;
      while (has == 1 && flinch_world_poll_event(world, &e, &has) == FLINCH_OK) events += has;
      watch.end();
      REQUIRE(stepped == FLINCH_OK);
    }
    watch.begin(kRemoveBalls);
    for (flinch_threat b : balls) flinch_threat_destroy(world, b);
    watch.end();
  }
  CHECK(events > 20);
  watch.begin(kDestroy);
  CHECK(flinch_character_destroy(world, characters.back()) == FLINCH_OK);
  CHECK(flinch_world_destroy(world) == FLINCH_OK);
  watch.end();
}

}  // namespace

TEST_SUITE("capi") {
  TEST_CASE("from a world's creation on, Bullet's memory comes from the host's hooks alone") {
    HostHooks hooks;
    CountingAllocator& host = hooks.counter;
    StageOptions options;
    options.with_character = false;
    options.context_tweak = [&](flinch_context_def& d) { hooks.install(d); };
    auto stage = make_stage(options);
    const std::vector<std::byte> reactions_bytes =
        flinch::testing::read_source_file("assets/reactions.flib");
    flinch_library reactions{};
    REQUIRE(flinch_library_load(stage->ctx, reactions_bytes.data(), reactions_bytes.size(),
                                &reactions) == FLINCH_OK);
    const size_t before = host.allocations;
    auto watch = std::make_unique<PhaseWatch>();  // 6 MB of call stacks: not on the stack
    play_a_scene(stage->ctx, *stage, reactions, *watch);
    MESSAGE("host allocations for the world's life: " << host.allocations - before << " ("
                                                      << host.live_bytes() << " bytes live)");
    for (int p = 0; p < kPhases; ++p) {
      const HeapWatch& seen = watch->phases[p];
      const size_t bullet = bullet_allocations(seen);
      MESSAGE(std::string(kPhaseNames[p])
              << ": " << seen.allocations << " C heap allocations (" << seen.bytes << " bytes), "
              << bullet << " of them Bullet's");
#if FLINCH_COUNT_HEAP
      // Every Bullet object of every physics world (the responses, the what-ifs of verification)
      // lives in the world's arena, whose chunks are the host's.
      CHECK_MESSAGE(bullet == 0, kPhaseNames[p] << "\n" << where(seen, 4));
#endif
    }
    CHECK(host.allocations > before);
    CHECK(host.mismatched_frees == 0);
  }

  TEST_CASE("an idle world's frames, and a world's once it is idle again, take no heap memory") {
    // What a frame allocates is what a game feels: the remaining C heap use (flinch.h) is at the
    // starts of events (a verification, a physical response, a plan), never in the frames between.
    HostHooks hooks;
    StageOptions options;
    options.context_tweak = [&](flinch_context_def& d) { hooks.install(d); };
    auto stage = make_stage(options);
    auto allocating_frames = [&](int frames) {
      int allocating = 0;
      for (int f = 0; f < frames; ++f) {
        WatchHeap watch;
        const flinch_result stepped = flinch_world_step(stage->world, 1.0f / 60.0f);
        flinch_event e{};
        int32_t has = 1;
        while (has == 1 && flinch_world_poll_event(stage->world, &e, &has) == FLINCH_OK) {
        }
        const HeapWatch& seen = watch.stop();
        REQUIRE(stepped == FLINCH_OK);
        allocating += seen.allocations > 0 ? 1 : 0;
      }
      return allocating;
    };
    allocating_frames(2);  // the first frames size the event queue and the broadphase
    const int idle = allocating_frames(240);
    ThrowSpec t;
    t.mass = 2.0f;  // anticipation, contact, response, reaction, return
    t.height = 1.1f;
    const flinch_threat ball = throw_ball(*stage, t);
    const int busy = allocating_frames(300);
    REQUIRE(flinch_threat_destroy(stage->world, ball) == FLINCH_OK);
    allocating_frames(2);
    const int idle_again = allocating_frames(240);
    MESSAGE("frames that took heap memory: " << idle << " of 240 idle, " << busy
                                             << " of 300 from the throw to the idle, " << idle_again
                                             << " of 240 idle again");
#if FLINCH_COUNT_HEAP
    CHECK(idle == 0);
    CHECK(idle_again == 0);
    CHECK(busy > 0);  // the throw's events do allocate: the watch sees them
#endif
  }

  TEST_CASE("two contexts with two allocators step side by side, each on its own hooks") {
    HostHooks first_hooks, second_hooks;
    auto make = [](HostHooks& hooks) {
      StageOptions options;
      options.context_tweak = [&](flinch_context_def& d) { hooks.install(d); };
      return make_stage(options);
    };
    auto first = make(first_hooks);
    auto second = make(second_hooks);
    // A heavy ball at each character: each response's physics world is built, stepped and torn
    // down in its own context; the steps of one world take nothing from the other's allocator.
    ThrowSpec t;
    t.mass = 2.0f;
    t.height = 1.1f;
    throw_ball(*first, t);
    throw_ball(*second, t);
    size_t first_during_second = 0, second_during_first = 0;
    for (int frame = 0; frame < 90; ++frame) {
      size_t second_before = second_hooks.counter.allocations;
      REQUIRE(flinch_world_step(first->world, 1.0f / 60.0f) == FLINCH_OK);
      second_during_first += second_hooks.counter.allocations - second_before;
      const size_t first_before = first_hooks.counter.allocations;
      REQUIRE(flinch_world_step(second->world, 1.0f / 60.0f) == FLINCH_OK);
      first_during_second += first_hooks.counter.allocations - first_before;
    }
    MESSAGE("allocations: first context " << first_hooks.counter.allocations << ", second "
                                          << second_hooks.counter.allocations);
    CHECK(first_during_second == 0);
    CHECK(second_during_first == 0);
    first.reset();
    second.reset();
    // Everything each context took went back to its own allocator, sized as it was taken.
    CHECK(first_hooks.counter.live.empty());
    CHECK(second_hooks.counter.live.empty());
    CHECK(first_hooks.counter.mismatched_frees == 0);
    CHECK(second_hooks.counter.mismatched_frees == 0);
  }
}

}  // namespace flinch::capi_testing
