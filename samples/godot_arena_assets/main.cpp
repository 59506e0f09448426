// SPDX-License-Identifier: MIT
// godot_arena_assets: the files the Godot arena project imports. Today one: cesium_man_idle.glb,
// CesiumMan with its own walk kept and an animation "idle" added: Flinch's default idle (the
// library's clip named "idle") as a character on CesiumMan's skeleton plays it with nothing
// thrown at it, one whole loop recorded through the C ABI (flinch_character_get_pose). Godot
// imports both into the model's AnimationPlayer.
//
// usage: godot_arena_assets [--headless] [--assets DIR] [--model FILE.glb]
//                           [--out FILE.glb|FILE.gltf] [--rate KEYS_PER_S]
// Defaults: assets, tests/data/models/CesiumMan.glb, out/godot_arena/cesium_man_idle.glb, 30.
//
// The loop's length is the idle clip's duration (flinch_library_clip_duration; 8 s for the
// default library). Keys fall on the world's steps, and the last key, at the full duration, is
// the first pose again: the idle clip is a loop whose last frame is its first, so the animation
// loops without a seam when Godot plays it on repeat.
#include <flinch/flinch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "common/host_support.h"

namespace {

namespace fs = std::filesystem;
using sample_files::check;
using sample_files::die;

struct Options : sample_files::CommonOptions {
  fs::path model = "tests/data/models/CesiumMan.glb";
  float keys_per_second = 30.0f;
  Options() { out = "out/godot_arena/cesium_man_idle.glb"; }
};

Options parse(int argc, char** argv) {
  Options o;
  sample_files::parse_arguments(argc, argv, o, [&](const std::string& flag, auto value) {
    if (flag == "--model") {
      o.model = value();
    } else if (flag == "--rate") {
      o.keys_per_second = std::stof(value());
    } else {
      return false;
    }
    return true;
  });
  if (!(o.keys_per_second >= 1.0f && o.keys_per_second <= 240.0f)) {
    die("--rate must be within 1..240 keys a second");
  }
  return o;
}

/// The duration of the library's clip named "idle", the one a character plays when idle.
float idle_duration(flinch_context ctx, flinch_library lib) {
  uint32_t count = 0;
  check(ctx, flinch_library_clip_count(ctx, lib, &count), "clip count");
  for (uint32_t c = 0; c < count; ++c) {
    char name[256];
    if (flinch_library_clip_name(ctx, lib, c, name, sizeof name, nullptr) != FLINCH_OK) continue;
    if (std::string(name) != "idle") continue;
    float seconds = 0.0f;
    check(ctx, flinch_library_clip_duration(ctx, lib, c, &seconds), "idle duration");
    return seconds;
  }
  die("the library has no clip named idle");
}

/// The largest difference of a translation or rotation component between two poses.
float largest_difference(const std::vector<sample_files::Rigid>& a,
                         const std::vector<sample_files::Rigid>& b) {
  float worst = 0.0f;
  for (size_t j = 0; j < a.size(); ++j) {
    const sample_files::Quat q = sample_files::same_hemisphere(b[j].rotation, a[j].rotation);
    const float rotation[4] = {a[j].rotation.x - q.x, a[j].rotation.y - q.y, a[j].rotation.z - q.z,
                               a[j].rotation.w - q.w};
    for (float d : rotation) worst = std::max(worst, std::abs(d));
    worst = std::max(worst, sample_files::length(a[j].translation - b[j].translation));
  }
  return worst;
}

/// One idle loop on the model's skeleton: a key every world step of 1/rate s from phase 0, and
/// the first pose again at the loop's end.
sample_files::PosedAnimation record_idle(const sample_files::LoadedAssets& assets,
                                         const sample_files::SkinnedModel& model,
                                         float keys_per_second) {
  const flinch_context ctx = assets.ctx;
  const float loop = idle_duration(ctx, assets.lib);
  flinch_world world{};
  flinch_world_def world_def = flinch_default_world_def();
  check(ctx, flinch_world_create(ctx, &world_def, &world), "world");
  const sample_files::HostSkeleton skeleton = sample_files::host_skeleton(model.rig.skeleton);
  const std::vector<const char*> names = skeleton.name_pointers();
  flinch_character_def def = sample_files::character_def(assets, skeleton, names);
  def.idle_phase = 0.0f;
  flinch_character character{};
  check(ctx, flinch_character_create(world, &def, &character),
        "character on " + model.rig.skeleton.names[0]);

  sample_files::PosedAnimation idle;
  idle.name = "idle";
  const float step = 1.0f / keys_per_second;
  const int keys = static_cast<int>(std::ceil(loop / step - 1e-3f));
  for (int k = 0; k < keys; ++k) {
    float now = 0.0f;
    check(ctx, flinch_world_get_time(world, &now), "time");
    idle.times.push_back(now);
    idle.poses.push_back(sample_files::scene_pose(ctx, world, character, names.size()));
    check(ctx, flinch_world_step(world, step), "step");
  }
  // The world now stands at the loop's end: its pose there must be the first one again (the
  // idle is a loop), which the last key repeats exactly so that Godot's loop has no seam.
  const float seam = largest_difference(
      idle.poses.front(), sample_files::scene_pose(ctx, world, character, names.size()));
  if (seam > 1e-3f) {
    die("the idle does not come back to its first pose after " + std::to_string(loop) +
        " s (off by " + std::to_string(seam) + ")");
  }
  idle.times.push_back(loop);
  idle.poses.push_back(idle.poses.front());
  check(ctx, flinch_world_destroy(world), "world");
  return idle;
}

}  // namespace

int main(int argc, char** argv) {
  sample_files::program_name() = "godot_arena_assets";
  const Options o = parse(argc, argv);
  const sample_files::LoadedAssets assets = sample_files::load_assets(o.assets);
  const sample_files::SkinnedModel model = sample_files::load_skinned_model(o.model);
  const sample_files::PosedAnimation idle = record_idle(assets, model, o.keys_per_second);

  sample_files::SkinnedExport options;
  options.keep_model_animations = true;      // CesiumMan's walk stays beside the idle
  options.unnamed_model_animation = "walk";  // CesiumMan's has no name; Godot lists it by this
  std::error_code ec;
  if (!o.out.parent_path().empty()) fs::create_directories(o.out.parent_path(), ec);
  if (ec) die("cannot create " + o.out.parent_path().string() + ": " + ec.message());
  sample_files::write_skinned_model(o.out, model, {idle}, options);
  std::printf("wrote %s: the model's own animations and \"idle\" (%zu keys over %.3f s)\n",
              o.out.string().c_str(), idle.times.size(), static_cast<double>(idle.times.back()));
  flinch_context_destroy(assets.ctx);
  return 0;
}
