// SPDX-License-Identifier: MIT
// The C ABI through libflinch.so: resolving a threat handle as the world fills with balls. A
// handle is the scene slot id with the world's bits, so flinch_threat_get_state costs the same
// with 1 ball in the world as with 5,000 (the per-item time should stay flat across the range).
#include <benchmark/benchmark.h>
#include <flinch/flinch.h>

#include <cstdint>
#include <vector>

namespace {

// A world of its own context, holding `count` balls far above the ground (none retires while
// the benchmark runs: the world is never stepped).
struct ThreatWorld {
  flinch_context ctx{};
  flinch_world world{};
  std::vector<flinch_threat> threats;

  explicit ThreatWorld(int count) {
    const flinch_context_def cdef = flinch_default_context_def();
    const flinch_world_def wdef = flinch_default_world_def();
    if (flinch_context_create(&cdef, &ctx) != FLINCH_OK) return;
    if (flinch_world_create(ctx, &wdef, &world) != FLINCH_OK) return;
    for (int i = 0; i < count; ++i) {
      flinch_threat_def def = flinch_default_threat_def();
      def.position[0] = static_cast<float>(i % 64);
      def.position[1] = 100.0f;
      def.position[2] = static_cast<float>(i / 64);
      flinch_threat t{};
      if (flinch_threat_spawn(world, &def, &t) != FLINCH_OK) return;
      threats.push_back(t);
    }
  }
  ~ThreatWorld() {
    if (ctx.generation != 0) flinch_context_destroy(ctx);
  }
  ThreatWorld(const ThreatWorld&) = delete;
  ThreatWorld& operator=(const ThreatWorld&) = delete;
};

void BM_CapiThreatGetState(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  ThreatWorld w(count);
  if (static_cast<int>(w.threats.size()) != count) {
    state.SkipWithError("could not spawn the threats");
    return;
  }
  size_t next = 0;
  flinch_threat_state out{};
  for (auto _ : state) {
    // Strided through the handles, so that consecutive lookups do not share a cache line.
    next = (next + 97) % w.threats.size();
    benchmark::DoNotOptimize(flinch_threat_get_state(w.world, w.threats[next], &out));
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CapiThreatGetState)->Arg(1)->Arg(50)->Arg(5000);

}  // namespace
