// SPDX-License-Identifier: MIT
// Per-frame animation costs (sampling + FK, whole-body COM) and the once-per-clip work term.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <vector>

#include "bench/must.h"
#include "runtime/anim/clip.h"
#include "runtime/anim/humanoid.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "runtime/body/body_model.h"

namespace flinch {
namespace {

using bench::must;

Skeleton bench_skeleton() {
  return must(make_canonical_skeleton(default_canonical_offsets(1.75f)));
}

// A 1 s clip in which every joint swings about its own axis with its own phase and the root bobs,
// so that no two frames (and no two joints) are alike.
Clip bench_clip(const Skeleton& skeleton, float frame_rate) {
  RawClip raw;
  raw.name = "bench";
  raw.frame_rate = frame_rate;
  const int frames = static_cast<int>(std::lround(frame_rate)) + 1;
  for (int f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f) / frame_rate;
    raw.root_translations.push_back(skeleton.bind_local(0).translation +
                                    Vec3(0.05f * std::sin(6.0f * t), -0.03f * t, 0.1f * t));
    for (int j = 0; j < kRoleCount; ++j) {
      const float phase = 0.37f * static_cast<float>(j);
      const Vec3 axis = Vec3(std::cos(phase), 0.5f, std::sin(phase)).normalized();
      raw.rotations.push_back(Quat(Eigen::AngleAxisf(0.4f * std::sin(5.0f * t + phase), axis)));
    }
  }
  return must(Clip::build(raw, kRoleCount));
}

// One item = one character: sample its clip at its own time, then forward kinematics.
void BM_SampleAndFK(benchmark::State& state) {
  const Skeleton skeleton = bench_skeleton();
  const Clip clip = bench_clip(skeleton, 30.0f);
  const int characters = static_cast<int>(state.range(0));
  Pose pose(kRoleCount);
  std::array<Transform, kRoleCount> joints;
  float time = 0.0f;
  for (auto _ : state) {
    for (int c = 0; c < characters; ++c) {
      time += 0.0137f;  // an awkward step, so samples land between frames
      if (time > clip.duration()) time -= clip.duration();
      clip.sample(time, pose);
      local_to_model(skeleton, pose, joints);
      benchmark::DoNotOptimize(joints.data());
      benchmark::ClobberMemory();
    }
  }
  state.SetItemsProcessed(state.iterations() * characters);
}
BENCHMARK(BM_SampleAndFK)->Arg(1)->Arg(64);

void BM_CenterOfMass(benchmark::State& state) {
  const Skeleton skeleton = bench_skeleton();
  const BodyModel model = must(BodyModel::build(skeleton));
  const Clip clip = bench_clip(skeleton, 30.0f);
  Pose pose(kRoleCount);
  clip.sample(0.42f, pose);
  std::array<Transform, kRoleCount> joints;
  local_to_model(skeleton, pose, joints);
  for (auto _ : state) {
    benchmark::DoNotOptimize(joints.data());
    Vec3 com = center_of_mass(model, joints);
    benchmark::DoNotOptimize(com);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CenterOfMass);

// One item = one 1 s clip; the argument is its frame rate.
void BM_ClipWork(benchmark::State& state) {
  const Skeleton skeleton = bench_skeleton();
  const BodyModel model = must(BodyModel::build(skeleton));
  const Clip clip = bench_clip(skeleton, static_cast<float>(state.range(0)));
  for (auto _ : state) {
    auto work = clip_work(model, skeleton, clip);
    benchmark::DoNotOptimize(work);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ClipWork)->Arg(30)->Arg(120);

}  // namespace
}  // namespace flinch
