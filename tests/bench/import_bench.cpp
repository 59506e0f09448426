// SPDX-License-Identifier: MIT
// Import throughput on the 2 MB CMU BVH (2752 frames, 31 joints): Assimp loading and resampling
// alone (load_source_scene), the full import (load + units/axes + role map + retarget), and the
// retarget step on its own per frame. Bytes per second are of the BVH file, so 1 / (MB/s) is the
// time per MB of mocap.
#include <benchmark/benchmark.h>

#if FLINCH_HAVE_TOOLS

#include <filesystem>

#include "bench/must.h"
#include "editor_tools/lib/import/importer.h"
#include "editor_tools/lib/import/source_scene.h"

namespace flinch::tools {
namespace {

std::filesystem::path bench_bvh() {
  return std::filesystem::path(FLINCH_TEST_DATA_DIR) / "mocap/cmu_01_01_forward_jumps.bvh";
}

using bench::must;

void BM_ImportBvh_LoadSourceScene(benchmark::State& state) {
  const auto file = bench_bvh();
  const auto bytes = static_cast<int64_t>(std::filesystem::file_size(file));
  for (auto _ : state) {
    SourceScene scene = must(load_source_scene(file));
    benchmark::DoNotOptimize(scene.takes.data());
  }
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_ImportBvh_LoadSourceScene)->Unit(benchmark::kMillisecond);

void BM_ImportBvh_FullImport(benchmark::State& state) {
  const auto file = bench_bvh();
  const auto bytes = static_cast<int64_t>(std::filesystem::file_size(file));
  int64_t frames = 0;
  for (auto _ : state) {
    ImportedClips clips = must(import_file(file));
    frames += clips.clips.front().frame_count();
    benchmark::DoNotOptimize(clips.clips.data());
  }
  state.SetBytesProcessed(state.iterations() * bytes);
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ImportBvh_FullImport)->Unit(benchmark::kMillisecond);

// The per-frame retarget alone, on the file's own converted rest pose (the runtime cost a host
// skeleton pays per frame; allocation-free).
void BM_RetargetFrame(benchmark::State& state) {
  const SourceScene scene = must(load_source_scene(bench_bvh()));
  SourceSkeleton skeleton;
  const float cmu = 0.0254f / 0.45f;
  for (const SourceJoint& j : scene.joints) {
    skeleton.names.push_back(j.name);
    skeleton.parents.push_back(j.parent);
    Transform local = j.rest_local;
    local.translation *= cmu;
    skeleton.rest_global.push_back(
        j.parent < 0 ? local : skeleton.rest_global[static_cast<size_t>(j.parent)] * local);
  }
  const RoleMap map = must(map_roles(skeleton, {}, "bench"));
  const Retargeter retargeter = must(Retargeter::build(skeleton, map));
  Pose pose(kRoleCount);
  for (auto _ : state) {
    retargeter.retarget(skeleton.rest_global, pose);
    benchmark::DoNotOptimize(pose.rotations.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RetargetFrame);

}  // namespace
}  // namespace flinch::tools

#endif  // FLINCH_HAVE_TOOLS
