// SPDX-License-Identifier: MIT
// idle_host: the main demo. A fixed-timestep game loop with one idle character and a launcher
// that throws a seeded sequence of balls at it from varied directions, heights and speeds. Flinch
// is reached through its C ABI only (flinch.h and libflinch.so); the files are written by the
// samples' file writers (samples/common, flinch_sample_files) from the plain numbers the ABI gives:
// joint names, parents, bind and per-frame local transforms, ball positions.
//
// A second world holds the same character with anticipation off and receives the same throws, so
// the summary can say what each throw would have done had the character kept idling.
//
// The character is a skinned model's, as a game's would be: its skin's joints are the host
// skeleton of flinch_character_def (CesiumMan by default), and the poses Flinch gives back on
// those joints animate the model's own mesh in demo.gltf.
//
// usage: idle_host [--headless] [--frames N] [--throws N] [--seed N] [--assets DIR] [--out DIR]
//                  [--model FILE.glb|FILE.gltf|none]
// --model: the skinned model (default tests/data/models/CesiumMan.glb, from the working
// directory, as --assets is; the repository root for ./flinch.sh demo and CTest); "none" puts the
// character on the library's own skeleton, with no mesh.
// Writes to --out (default out/demo): demo.gltf (the model ducking and blocking, and the balls,
// for Blender or any glTF viewer; with --model none the skeleton's mannequin), demo_skeleton.gltf
// (the mannequin of the same take: bones and balls, the diagnostic view), demo.bvh,
// throw_NN.png (a filmstrip per throw), hit_NN.png (the hits on the character keeping idle and
// its reactions to them), summary.md (the table, also printed).
#include <flinch/flinch.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/bvh_writer.h"
#include "common/file_output.h"
#include "common/filmstrip.h"
#include "common/gltf_writer.h"
#include "common/host_support.h"
#include "common/png_image.h"
#include "common/take.h"

namespace {

namespace fs = std::filesystem;

constexpr float kFrame = 1.0f / 60.0f;
constexpr float kFirstThrow = 1.0f;     // s of idling before the first ball
constexpr float kThrowInterval = 3.0f;  // s between throws: time to respond and recover
constexpr float kPi = 3.14159265f;
constexpr const char* kCesiumManCredit =
    "Cesium Man: CC BY 4.0, (c) 2017 Cesium (Khronos glTF sample models); motion by Flinch";

struct Options : sample_files::CommonOptions {
  int frames = -1;                                     // -1: until the last throw has played out
  fs::path model = "tests/data/models/CesiumMan.glb";  // empty: the library's skeleton
  std::string model_credit = kCesiumManCredit;         // asset.copyright of demo.gltf
  Options() {
    out = "out/demo";
    throws = 8;
    seed = 7;
  }
};

using sample_files::check;
using sample_files::die;
using sample_files::fixed;
using sample_files::write_output;

Options parse(int argc, char** argv) {
  Options o;
  sample_files::parse_arguments(argc, argv, o, [&](const std::string& flag, auto value) {
    if (flag == "--frames") {
      o.frames = std::stoi(value());
    } else if (flag == "--model") {
      const std::string path = value();
      o.model = path == "none" ? fs::path() : fs::path(path);
      o.model_credit.clear();  // another model carries its own credit, if any
    } else {
      return false;
    }
    return true;
  });
  return o;
}

struct Throw {
  float time = 0.0f;
  float azimuth_deg = 0.0f;  // 0: from the front, 90: from the character's left
  float height = 0.0f;       // aimed at this height above the ground [m]
  float speed = 0.0f;        // [m/s]
  bool wide = false;         // aimed to miss by a metre
  flinch_threat_def def{};
  // What happened, from the events.
  std::string target = "-", clip = "keep idling", contact = "none", reaction = "none";
  float damage = 0.0f, idle_damage = 0.0f;
  float contact_time = -1.0f;
  // The same throw at the character keeping idle: where it hit and how the body reacted.
  std::string idle_contact = "none", idle_reaction = "none";
  float idle_contact_time = -1.0f;
  flinch_threat threat{}, idle_threat{};
};

std::string direction_name(float azimuth_deg) {
  static const char* names[] = {"front", "front-left", "left",  "back-left",
                                "back",  "back-right", "right", "front-right"};
  const int sector = static_cast<int>(std::lround(azimuth_deg / 45.0f)) % 8;
  return names[sector];
}

// `size`: the character's height over the library skeleton's, by which the aimed heights scale,
// so that a throw at a child's head is at its head and not over it.
std::vector<Throw> plan_throws(const Options& o, float size) {
  sample_files::SplitMix rng{o.seed};
  std::vector<Throw> throws;
  for (int i = 0; i < o.throws; ++i) {
    Throw t;
    t.time = kFirstThrow + kThrowInterval * static_cast<float>(i);
    t.azimuth_deg = static_cast<float>(rng.uniform(0.0, 360.0));
    t.height = size * static_cast<float>(rng.uniform(0.3, 1.75));
    t.speed = static_cast<float>(rng.uniform(6.0, 14.0));
    t.wide = i % 4 == 3;  // every fourth throw misses
    const float distance = static_cast<float>(rng.uniform(3.5, 6.0));
    const float a = t.azimuth_deg * kPi / 180.0f;
    const float dir[3] = {std::sin(a), 0.0f, std::cos(a)};
    const float side[3] = {dir[2], 0.0f, -dir[0]};
    const float offset = t.wide ? 1.0f : 0.0f;
    const float from[3] = {distance * dir[0], 1.5f, distance * dir[2]};
    const float to[3] = {offset * side[0], t.height, offset * side[2]};
    const float flight = distance / t.speed;
    t.def = flinch_default_threat_def();
    for (int k = 0; k < 3; ++k) {
      t.def.position[k] = from[k];
      t.def.velocity[k] = (to[k] - from[k]) / flight;
    }
    t.def.velocity[1] += 0.5f * 9.81f * flight;
    throws.push_back(t);
  }
  return throws;
}

// One world with one character on the library's own skeleton.
struct HostWorld {
  flinch_world world{};
  flinch_character character{};
};

using sample_files::HostSkeleton;

HostSkeleton library_rig(flinch_context ctx, flinch_library lib) {
  HostSkeleton rig;
  uint32_t count = 0;
  check(ctx, flinch_library_skeleton(ctx, lib, FLINCH_AXES_FLINCH, nullptr, nullptr, 0, &count),
        "skeleton");
  rig.parents.resize(count);
  rig.bind_pose.resize(count);
  check(ctx,
        flinch_library_skeleton(ctx, lib, FLINCH_AXES_FLINCH, rig.parents.data(),
                                rig.bind_pose.data(), count, &count),
        "skeleton");
  for (uint32_t j = 0; j < count; ++j) {
    size_t length = 0;
    check(ctx, flinch_library_joint_name(ctx, lib, j, nullptr, 0, &length), "joint name");
    std::string name(length + 1, '\0');
    check(ctx, flinch_library_joint_name(ctx, lib, j, name.data(), name.size(), nullptr),
          "joint name");
    name.resize(length);
    rig.names.push_back(name);
  }
  return rig;
}

HostWorld make_world(const sample_files::LoadedAssets& assets, const HostSkeleton& rig,
                     bool anticipate) {
  HostWorld w;
  flinch_world_def world_def = flinch_default_world_def();
  check(assets.ctx, flinch_world_create(assets.ctx, &world_def, &w.world), "world");
  const std::vector<const char*> names = rig.name_pointers();
  flinch_character_def def = sample_files::character_def(assets, rig, names);
  def.idle_phase = 0.4f;
  def.anticipate = anticipate ? 1 : 0;
  check(assets.ctx, flinch_character_create(w.world, &def, &w.character), "character");
  check(assets.ctx, flinch_character_set_reactions(w.world, w.character, assets.reactions),
        "reactions");
  return w;
}

// The throw an event belongs to: the latest one thrown at or before it.
Throw* throw_at_time(std::vector<Throw>& throws, float time) {
  Throw* current = nullptr;
  for (Throw& t : throws) {
    if (t.time <= time + 1e-4f) current = &t;
  }
  return current;
}

sample_files::Vec3 vec(const float v[3]) { return {v[0], v[1], v[2]}; }

// Where a thrown ball is now, for a take's frame; none once it has left the world.
sample_files::BallFrame ball_frame(flinch_world world, flinch_threat threat, float radius) {
  sample_files::BallFrame ball;
  flinch_threat_state state;
  if (flinch_threat_get_state(world, threat, &state) == FLINCH_OK && state.in_flight) {
    ball.position = vec(state.position);
    ball.radius_m = radius;
  }
  return ball;
}

// The take's skeleton: the host's (the model's skin, or the library's own).
sample_files::TakeSkeleton take_skeleton(const HostSkeleton& rig) {
  sample_files::TakeSkeleton s;
  s.names = rig.names;
  s.parents = rig.parents;
  for (const flinch_transform& b : rig.bind_pose) {
    s.bind_local.push_back(sample_files::from_flinch(b));
  }
  return s;
}

// The height of the skeleton's highest joint in its bind pose (its head's). The library's
// skeleton and a skinned model's bind pose both stand on the ground, so the ratio of two is
// their ratio of heights.
float top_height(const HostSkeleton& rig) {
  float top = 0.0f;
  for (const sample_files::Rigid& r : sample_files::rest_transforms(take_skeleton(rig))) {
    top = std::max(top, r.translation.y);
  }
  return top;
}

void handle_events(flinch_context ctx, flinch_world world, std::vector<Throw>& throws,
                   bool idle_world) {
  flinch_event e;
  int32_t has = 0;
  for (;;) {
    check(ctx, flinch_world_poll_event(world, &e, &has), "events");
    if (!has) break;
    Throw* t = throw_at_time(throws, e.time);
    if (t == nullptr) continue;
    if (idle_world) {
      if (e.type == FLINCH_EVENT_CONTACT) {
        t->idle_damage += e.damage;
        t->idle_contact = e.segment_name;
        if (t->idle_contact_time < 0.0f) t->idle_contact_time = e.time;
      }
      if (e.type == FLINCH_EVENT_REACTION) t->idle_reaction = e.clip_name;
      continue;
    }
    switch (e.type) {
      case FLINCH_EVENT_THREAT_RECOGNISED:
        t->target = e.segment_name;
        break;
      case FLINCH_EVENT_ANTICIPATION_STARTED:
        t->clip = e.clip_name;
        break;
      case FLINCH_EVENT_REACTION:
        t->reaction = e.clip_name;
        break;
      case FLINCH_EVENT_CONTACT:
        t->contact = e.segment_name;
        t->damage += e.damage;
        if (t->contact_time < 0.0f) t->contact_time = e.time;
        break;
      default:
        break;
    }
  }
}

std::string summary_table(const std::vector<Throw>& throws) {
  std::ostringstream s;
  s << "| throw | from | aimed at | speed | recognised target | chosen clip | contact | reaction | "
       "damage | damage keeping idle | hit keeping idle "
       "|\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  float total = 0.0f, total_idle = 0.0f;
  for (size_t i = 0; i < throws.size(); ++i) {
    const Throw& t = throws[i];
    s << "| " << i + 1 << " | " << direction_name(t.azimuth_deg) << " (" << fixed(t.azimuth_deg, 0)
      << "°) | " << fixed(t.height, 2) << " m" << (t.wide ? ", 1 m wide" : "") << " | "
      << fixed(t.speed, 1) << " m/s | " << t.target << " | " << t.clip << " | " << t.contact
      << " | " << t.reaction << " | " << fixed(t.damage, 2) << " | " << fixed(t.idle_damage, 2)
      << " | " << t.idle_contact << " -> " << t.idle_reaction << " |\n";
    total += t.damage;
    total_idle += t.idle_damage;
  }
  s << "| all | | | | | | | | " << fixed(total, 2) << " | " << fixed(total_idle, 2) << " | |\n";
  return s.str();
}

// hit_NN.png: the throws that hit the character keeping idle, from the contact to 1.6 s later:
// the hit and the reaction to it (head, trunk, pelvis and legs each react their own way).
void write_hit_filmstrips(const Options& o, const sample_files::Take& take,
                          const std::vector<float>& times, const std::vector<Throw>& throws) {
  for (size_t i = 0; i < throws.size(); ++i) {
    const Throw& t = throws[i];
    if (t.idle_contact_time < 0.0f) continue;
    const auto [first, last] =
        sample_files::frames_after(times, t.idle_contact_time - 0.1f, 1.6f, kFrame);
    if (last <= first) continue;
    sample_files::FilmstripStyle style;
    style.frame_count = 10;
    style.title = "throw " + std::to_string(i + 1) + " keeping idle: hit on the " + t.idle_contact +
                  " from the " + direction_name(t.azimuth_deg);
    style.subtitle = "reaction " + t.idle_reaction + ", damage " + fixed(t.idle_damage, 2);
    style.highlight_frame = std::lround(t.idle_contact_time / kFrame) - 1;
    style.highlight_label = "contact";
    sample_files::write_throw_filmstrip(o.out, i + 1, take, first, last, style, "hit");
  }
}

void write_filmstrips(const Options& o, const sample_files::Take& take,
                      const std::vector<float>& times, const std::vector<Throw>& throws) {
  for (size_t i = 0; i < throws.size(); ++i) {
    const Throw& t = throws[i];
    // From the throw to 2.4 s later: the flight, the anticipation, the hit, the way back.
    const auto [first, last] = sample_files::frames_after(times, t.time, 2.4f, kFrame);
    if (last <= first) continue;
    sample_files::FilmstripStyle style;
    style.frame_count = 10;
    style.title = "throw " + std::to_string(i + 1) + ": from the " + direction_name(t.azimuth_deg) +
                  ", at " + fixed(t.height, 2) + " m, " + fixed(t.speed, 1) + " m/s" +
                  (t.wide ? " (wide)" : "");
    style.subtitle = "target " + t.target + " -> " + t.clip + "; contact " + t.contact +
                     ", damage " + fixed(t.damage, 2) + " (keeping idle " +
                     fixed(t.idle_damage, 2) + ")";
    if (t.contact_time >= 0.0f) {
      // The recorded frame nearest the first contact (frame f holds the pose at times[f]).
      style.highlight_frame = std::lround(t.contact_time / kFrame) - 1;
    }
    style.highlight_label = "contact";
    sample_files::write_throw_filmstrip(o.out, i + 1, take, first, last, style);
  }
}

// demo.gltf: the model with the take as its one animation, its own animations dropped.
void write_skinned_demo(const Options& o, const sample_files::SkinnedModel& model,
                        const sample_files::Take& take) {
  sample_files::PosedAnimation animation;
  animation.name = take.name;
  for (size_t f = 0; f < take.frames.size(); ++f) {
    animation.times.push_back(static_cast<float>(f) / take.frame_rate);
  }
  animation.poses = take.frames;
  animation.ball = take.ball;
  sample_files::SkinnedExport options;
  options.copyright = o.model_credit;
  sample_files::write_skinned_model(o.out / "demo.gltf", model, {animation}, options);
}

}  // namespace

int main(int argc, char** argv) {
  sample_files::program_name() = "idle_host";
  const Options o = parse(argc, argv);
  const sample_files::LoadedAssets loaded = sample_files::load_assets(o.assets);
  const flinch_context ctx = loaded.ctx;
  const flinch_library lib = loaded.lib;
  std::optional<sample_files::SkinnedModel> model;
  if (!o.model.empty()) model = sample_files::load_skinned_model(o.model);
  const HostSkeleton library = library_rig(ctx, lib);
  const HostSkeleton rig = model ? sample_files::host_skeleton(model->rig.skeleton) : library;
  std::vector<Throw> throws = plan_throws(o, top_height(rig) / top_height(library));
  const HostWorld game = make_world(loaded, rig, true);
  const HostWorld idling = make_world(loaded, rig, false);

  // The fixed-timestep loop.
  const float end = throws.back().time + kThrowInterval;
  const int frames = o.frames >= 0 ? o.frames : static_cast<int>(std::ceil(end / kFrame));
  sample_files::Take take;
  take.name = "idle_host";
  take.skeleton = take_skeleton(rig);
  take.frame_rate = 1.0f / kFrame;
  sample_files::Take idle_take = take;  // the character keeping idle, for hit_NN.png
  idle_take.name = "idle_host_keeping_idle";
  std::vector<float> times;
  size_t next = 0;
  for (int f = 0; f < frames; ++f) {
    const float now = static_cast<float>(f) * kFrame;
    while (next < throws.size() && throws[next].time <= now + 1e-4f) {
      Throw& t = throws[next++];
      check(ctx, flinch_threat_spawn(game.world, &t.def, &t.threat), "throw");
      check(ctx, flinch_threat_spawn(idling.world, &t.def, &t.idle_threat), "throw");
    }
    check(ctx, flinch_world_step(game.world, kFrame), "step");
    check(ctx, flinch_world_step(idling.world, kFrame), "step");
    handle_events(ctx, game.world, throws, false);
    handle_events(ctx, idling.world, throws, true);
    take.frames.push_back(
        sample_files::scene_pose(ctx, game.world, game.character, rig.names.size()));
    idle_take.frames.push_back(
        sample_files::scene_pose(ctx, idling.world, idling.character, rig.names.size()));
    times.push_back(now + kFrame);
    take.ball.push_back(
        next > 0 ? ball_frame(game.world, throws[next - 1].threat, throws[next - 1].def.radius)
                 : sample_files::BallFrame{});
    idle_take.ball.push_back(next > 0 ? ball_frame(idling.world, throws[next - 1].idle_threat,
                                                   throws[next - 1].def.radius)
                                      : sample_files::BallFrame{});
  }

  // Files.
  sample_files::write_take(o.out, take, "demo", model ? "demo_skeleton" : "demo");
  if (model) write_skinned_demo(o, *model, take);
  write_filmstrips(o, take, times, throws);
  write_hit_filmstrips(o, idle_take, times, throws);
  const std::string table = summary_table(throws);
  const std::string character =
      model ? o.model.filename().string() + "'s skeleton" : "the library's skeleton";
  const std::string report = "# idle_host: " + std::to_string(throws.size()) + " throws, seed " +
                             std::to_string(o.seed) + ", a character on " + character + "\n\n" +
                             table;
  write_output(o.out / "summary.md", report);
  std::printf("%s\nwrote %s: demo.gltf%s, demo.bvh, throw_NN.png, hit_NN.png, summary.md\n",
              table.c_str(), o.out.string().c_str(), model ? ", demo_skeleton.gltf" : "");
  flinch_context_destroy(ctx);
  return 0;
}
