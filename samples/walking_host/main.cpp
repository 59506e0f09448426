// SPDX-License-Identifier: MIT
// walking_host: a game whose character Flinch does not animate on its own. The game walks the
// character round a circle with a CMU motion-capture walk cycle (its own animation system:
// samples/common/walk_cycle), flies the balls thrown at it with its own physics (not Flinch's),
// finds their contacts with the body and reports them. Flinch is reached through flinch.h and
// libflinch.so only:
//   flinch_character_set_placement / set_base_pose   the game's locomotion and animation in;
//   flinch_threat_spawn_hosted / flinch_threat_update  the game's balls, every frame;
//   flinch_threat_set_kind / add_classifier            every other throw is a rock, met with
//                                                      the rock's own classifier;
//   flinch_character_report_threat_hit                the game's contacts;
//   flinch_character_get_pose / get_placement          what to show, and where.
// While the character is not idle the game pauses its walk and keeps the character where Flinch
// says (root motion), then walks on from there.
//
// A second world holds the same walker with anticipation off and gets the same throws, so the
// summary can say what each throw would have done had the character walked on.
//
// usage: walking_host [--throws N] [--seed N] [--assets DIR] [--mocap FILE] [--out DIR]
// Writes to --out (default out/walking): walking.gltf, walking.bvh, throw_NN.png, summary.md.
#include <flinch/flinch.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "common/bvh_writer.h"
#include "common/file_output.h"
#include "common/filmstrip.h"
#include "common/gltf_writer.h"
#include "common/host_support.h"
#include "common/png_image.h"
#include "common/walk_cycle.h"

namespace {

namespace fs = std::filesystem;
using sample_files::Quat;
using sample_files::Rigid;
using sample_files::Vec3;

constexpr float kFrame = 1.0f / 60.0f;
constexpr float kFirstThrow = 1.5f;     // s of walking before the first ball
constexpr float kThrowInterval = 3.0f;  // s between throws
constexpr float kTurnRate = 0.3f;       // rad/s: the walk goes round a circle of about 4 m
constexpr float kPi = 3.14159265f;
constexpr float kCmuMetresPerUnit = 0.056444f;
// The game's own collision shapes for the character: a capsule round every bone, a sphere for
// the head. [Units: m]
constexpr float kBoneRadius = 0.07f;
constexpr float kHeadRadius = 0.11f;
constexpr float kBallRestitution = 0.5f;
// A rock (assets/bake/rock.json draws them alike): small, dense, and it hardly bounces.
constexpr float kRockRadius = 0.04f;
constexpr float kRockMass = 0.8f;
constexpr float kRockRestitution = 0.2f;

struct Options : sample_files::CommonOptions {
  fs::path mocap = "tests/data/mocap/cmu_131_01_start_walk_stop_3dsmax.bvh";
  Options() {
    out = "out/walking";
    throws = 6;
    seed = 11;
  }
};

using sample_files::check;
using sample_files::die;
using sample_files::fixed;
using sample_files::write_output;

Options parse(int argc, char** argv) {
  Options o;
  sample_files::parse_arguments(argc, argv, o, [&](const std::string& flag, auto value) {
    if (flag != "--mocap") return false;
    o.mocap = value();
    return true;
  });
  return o;
}

using sample_files::from_flinch;
using sample_files::inverse;
using sample_files::to_flinch;

// A ball as the game's physics flies it: gravity, a bouncing floor, and the body's shapes.
struct GameBall {
  Vec3 position, velocity;
  float radius = 0.11f, mass = 0.45f, restitution = kBallRestitution;
  bool alive = false;
  float ignore_body_until = -1.0f;  // s: no second contact right after a bounce off the body
  flinch_threat threat{};
};

// One world with the walking character in it, and the game's side of it.
struct Walker {
  flinch_world world{};
  flinch_character character{};
  float walk_time = 0.0f;
  Rigid placement;                     // where the game has the character
  std::vector<flinch_transform> base;  // the walk's pose, as last handed in
  GameBall ball;
};

struct Throw {
  float time = 0.0f;
  float azimuth_deg = 0.0f;  // 0: from ahead of the walk, 90: from its left
  float height = 0.0f;       // [m]
  float speed = 0.0f;        // [m/s]
  bool rock = false;         // a rock (kind "rock"), else a ball of the default kind
  std::string target = "-", clip = "walk on", contact = "none";
  float damage = 0.0f, idle_damage = 0.0f, contact_time = -1.0f;
};

struct Game {
  flinch_context ctx{};
  const sample_files::MocapClip* take = nullptr;
  sample_files::WalkCycle walk;
  std::vector<const char*> names;
  std::vector<flinch_transform> bind;

  // Both walkers hold the rock's classifier: the one that anticipates chooses with it, and both
  // score a rock's hit with the rock's table.
  Walker make_walker(flinch_library lib, flinch_classifier cls, flinch_classifier rock_cls,
                     bool anticipate) {
    Walker w;
    flinch_world_def world_def = flinch_default_world_def();
    check(ctx, flinch_world_create(ctx, &world_def, &w.world), "world");
    flinch_character_def def = flinch_default_character_def();
    def.library = lib;
    def.classifier = cls;
    def.joint_count = static_cast<uint32_t>(names.size());
    def.joint_names = names.data();
    def.joint_parents = take->skeleton.parents.data();
    def.bind_pose = bind.data();
    def.anticipate = anticipate ? 1 : 0;
    check(ctx, flinch_character_create(w.world, &def, &w.character), "character");
    check(ctx, flinch_character_add_classifier(w.world, w.character, rock_cls), "rock classifier");
    hand_walk(w);
    check(ctx,
          flinch_character_set_animation_source(w.world, w.character, FLINCH_ANIMATION_HOST_POSE),
          "animation source");
    return w;
  }

  // The walk's pose at the walker's time, and its placement moved by the walk since `before`.
  void hand_walk(Walker& w, float before = -1.0f) {
    Rigid at, was;
    std::vector<Rigid> local;
    walk.sample(w.walk_time, kTurnRate, at, local);
    if (before >= 0.0f) {
      std::vector<Rigid> ignored;
      walk.sample(before, kTurnRate, was, ignored);
      // Root motion, as a delta: the walk goes on from wherever the character is now.
      w.placement = sample_files::compose(w.placement, sample_files::compose(inverse(was), at));
    } else {
      w.placement = at;
    }
    w.base.clear();
    for (const Rigid& r : local) w.base.push_back(to_flinch(r));
    const flinch_transform p = to_flinch(w.placement);
    check(ctx, flinch_character_set_placement(w.world, w.character, &p), "placement");
    check(ctx,
          flinch_character_set_base_pose(w.world, w.character, w.base.data(),
                                         static_cast<uint32_t>(w.base.size())),
          "base pose");
  }

  flinch_character_state state(const Walker& w) {
    flinch_character_state s{};
    check(ctx, flinch_character_get_state(w.world, w.character, &s), "state");
    return s;
  }

  // The game's frame for one walker: walk on while idle; while Flinch plays, stand where it says.
  void move(Walker& w) {
    if (state(w) == FLINCH_CHARACTER_IDLE) {
      const float before = w.walk_time;
      w.walk_time += kFrame;
      hand_walk(w, before);
      return;
    }
    flinch_transform p{};
    check(ctx, flinch_character_get_placement(w.world, w.character, &p), "placement");
    w.placement = from_flinch(p);
    check(ctx, flinch_character_set_placement(w.world, w.character, &p), "placement");
    check(ctx,
          flinch_character_set_base_pose(w.world, w.character, w.base.data(),
                                         static_cast<uint32_t>(w.base.size())),
          "base pose");
  }

  // The character's pose as Flinch gives it, in `space`, and its placement.
  std::vector<Rigid> read_pose(const Walker& w, flinch_pose_space space, Rigid& placement) {
    std::vector<flinch_transform> joints(names.size());
    check(ctx,
          flinch_character_get_pose(w.world, w.character, space, joints.data(),
                                    static_cast<uint32_t>(joints.size()), nullptr),
          "pose");
    flinch_transform p{};
    check(ctx, flinch_character_get_placement(w.world, w.character, &p), "placement");
    placement = from_flinch(p);
    std::vector<Rigid> out;
    for (const flinch_transform& j : joints) out.push_back(from_flinch(j));
    return out;
  }

  // The character's joints in the world, as the game's collision shapes follow them.
  std::vector<Rigid> world_joints(const Walker& w) {
    Rigid placement;
    std::vector<Rigid> out = read_pose(w, FLINCH_POSE_MODEL, placement);
    for (Rigid& joint : out) joint = sample_files::compose(placement, joint);
    return out;
  }

  // Throws a ball from `t.azimuth_deg` round the walk, at `t.height`, aimed where the walk takes
  // the character by the time it arrives.
  void launch(Walker& w, const Throw& t) {
    const float flight = 5.0f / t.speed;
    const Vec3 forward = sample_files::rotate(w.placement.rotation, Vec3{0.0f, 0.0f, 1.0f});
    const Vec3 ahead = w.placement.translation + (walk.speed() * flight) * forward;
    const float a = t.azimuth_deg * kPi / 180.0f;
    const Vec3 from_dir =
        sample_files::rotate(w.placement.rotation, Vec3{std::sin(a), 0.0f, std::cos(a)});
    const Vec3 target = ahead + Vec3{0.0f, t.height, 0.0f};
    GameBall& b = w.ball;
    b.position = target + 5.0f * from_dir;
    b.velocity = (1.0f / flight) * (target - b.position);
    b.velocity.y += 0.5f * 9.81f * flight;
    b.alive = true;
    b.ignore_body_until = -1.0f;
    b.radius = t.rock ? kRockRadius : 0.11f;
    b.mass = t.rock ? kRockMass : 0.45f;
    b.restitution = t.rock ? kRockRestitution : kBallRestitution;
    flinch_threat_def def = flinch_default_threat_def();
    def.position[0] = b.position.x;
    def.position[1] = b.position.y;
    def.position[2] = b.position.z;
    def.velocity[0] = b.velocity.x;
    def.velocity[1] = b.velocity.y;
    def.velocity[2] = b.velocity.z;
    def.radius = b.radius;
    def.mass = b.mass;
    check(ctx, flinch_threat_spawn_hosted(w.world, &def, FLINCH_CONTACT_BY_HOST, &b.threat),
          "throw");
    if (t.rock) check(ctx, flinch_threat_set_kind(w.world, b.threat, "rock"), "rock");
  }

  // The game's physics step for the ball: flight, floor, body. A contact with the body bounces
  // the ball and is reported to Flinch on the joint it touched.
  void fly(Walker& w, float now) {
    GameBall& b = w.ball;
    if (!b.alive) return;
    b.velocity.y -= 9.81f * kFrame;
    b.position = b.position + kFrame * b.velocity;
    if (b.position.y < b.radius && b.velocity.y < 0.0f) {
      b.position.y = b.radius;
      const float bounce = 1.2f * b.restitution;  // the floor's restitution times the ball's
      b.velocity = Vec3{0.8f * b.velocity.x, -bounce * b.velocity.y, 0.8f * b.velocity.z};
    }
    if (now >= b.ignore_body_until) collide(w, now);
    const float update_p[3] = {b.position.x, b.position.y, b.position.z};
    const float update_v[3] = {b.velocity.x, b.velocity.y, b.velocity.z};
    check(ctx, flinch_threat_update(w.world, b.threat, update_p, update_v), "threat update");
  }

  void collide(Walker& w, float now) {
    GameBall& b = w.ball;
    const std::vector<Rigid> joints = world_joints(w);
    float best = 1e9f;
    int best_joint = -1;
    Vec3 best_point;
    for (size_t j = 1; j < joints.size(); ++j) {
      const int parent = take->skeleton.parents[j];
      const Vec3 a = joints[static_cast<size_t>(parent)].translation;
      const Vec3 c = joints[j].translation;
      const Vec3 ab = c - a;
      const float len2 = sample_files::dot(ab, ab);
      const float s = len2 > 1e-8f
                          ? std::clamp(sample_files::dot(b.position - a, ab) / len2, 0.0f, 1.0f)
                          : 0.0f;
      const Vec3 nearest = a + s * ab;
      const bool head = take->skeleton.names[j] == "Head";
      const float gap = sample_files::length(b.position - nearest) - b.radius -
                        (head ? kHeadRadius : kBoneRadius);
      if (gap < best) {
        best = gap;
        best_joint = static_cast<int>(j);
        best_point = nearest;
      }
    }
    if (best > 0.0f || best_joint < 0) return;
    Vec3 normal = b.position - best_point;
    const float n = sample_files::length(normal);
    normal = n > 1e-6f ? (1.0f / n) * normal : Vec3{0.0f, 1.0f, 0.0f};
    const float closing = sample_files::dot(b.velocity, normal);
    if (closing >= 0.0f) return;
    const Vec3 dv = (-(1.0f + b.restitution) * closing) * normal;
    b.velocity = b.velocity + dv;
    b.ignore_body_until = now + 0.2f;
    const Vec3 on_body = (-b.mass) * dv;
    const float point[3] = {best_point.x, best_point.y, best_point.z};
    const float impulse[3] = {on_body.x, on_body.y, on_body.z};
    check(ctx,
          flinch_character_report_threat_hit(w.world, w.character, b.threat,
                                             static_cast<uint32_t>(best_joint), point, impulse),
          "report hit");
  }

  void retire(Walker& w) {
    if (!w.ball.alive) return;
    check(ctx, flinch_threat_destroy(w.world, w.ball.threat), "destroy");
    w.ball.alive = false;
  }
};

void handle_events(flinch_context ctx, flinch_world world, Throw* t, bool idle_world) {
  flinch_event e;
  int32_t has = 0;
  for (;;) {
    check(ctx, flinch_world_poll_event(world, &e, &has), "events");
    if (!has) break;
    if (t == nullptr) continue;
    if (idle_world) {
      if (e.type == FLINCH_EVENT_CONTACT) t->idle_damage += e.damage;
      continue;
    }
    if (e.type == FLINCH_EVENT_THREAT_RECOGNISED) t->target = e.segment_name;
    if (e.type == FLINCH_EVENT_ANTICIPATION_STARTED) t->clip = e.clip_name;
    if (e.type == FLINCH_EVENT_HOST_HIT && t->contact_time < 0.0f) t->contact_time = e.time;
    if (e.type == FLINCH_EVENT_CONTACT) {
      t->contact = e.segment_name;
      t->damage += e.damage;
    }
  }
}

std::string direction_name(float azimuth_deg) {
  static const char* names[] = {"ahead",  "ahead-left",   "left",  "behind-left",
                                "behind", "behind-right", "right", "ahead-right"};
  return names[static_cast<int>(std::lround(azimuth_deg / 45.0f)) % 8];
}

std::string summary_table(const std::vector<Throw>& throws) {
  std::ostringstream s;
  s << "| throw | kind | from | aimed at | speed | recognised target | chosen clip | contact | "
       "damage | damage walking on |\n|---|---|---|---|---|---|---|---|---|---|\n";
  float total = 0.0f, total_idle = 0.0f;
  float rock_total = 0.0f, rock_idle = 0.0f;
  for (size_t i = 0; i < throws.size(); ++i) {
    const Throw& t = throws[i];
    s << "| " << i + 1 << " | " << (t.rock ? "rock" : "ball") << " | "
      << direction_name(t.azimuth_deg) << " | " << fixed(t.height, 2) << " m | "
      << fixed(t.speed, 1) << " m/s | " << t.target << " | " << t.clip << " | " << t.contact
      << " | " << fixed(t.damage, 2) << " | " << fixed(t.idle_damage, 2) << " |\n";
    total += t.damage;
    total_idle += t.idle_damage;
    if (t.rock) {
      rock_total += t.damage;
      rock_idle += t.idle_damage;
    }
  }
  s << "| balls | | | | | | | | " << fixed(total - rock_total, 2) << " | "
    << fixed(total_idle - rock_idle, 2) << " |\n";
  s << "| rocks | | | | | | | | " << fixed(rock_total, 2) << " | " << fixed(rock_idle, 2) << " |\n";
  s << "| all | | | | | | | | " << fixed(total, 2) << " | " << fixed(total_idle, 2) << " |\n";
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  sample_files::program_name() = "walking_host";
  const Options o = parse(argc, argv);
  Game game;
  sample_files::MocapClip take;
  std::string error;
  if (!sample_files::read_bvh_file(o.mocap.string(), kCmuMetresPerUnit, take, error)) die(error);
  // The take's straight walk, 4.3 s to 6.2 s in: the cycle the game loops.
  if (!game.walk.cut(take, 4.3f, 6.2f)) die(o.mocap.string() + ": no walk cycle in 4.3..6.2 s");
  game.take = &take;
  for (const std::string& n : take.skeleton.names) game.names.push_back(n.c_str());
  for (const Rigid& r : take.skeleton.bind_local) game.bind.push_back(to_flinch(r));

  const sample_files::LoadedAssets loaded = sample_files::load_assets(o.assets);
  game.ctx = loaded.ctx;
  const flinch_context ctx = loaded.ctx;
  const flinch_library lib = loaded.lib;
  const flinch_classifier cls = loaded.cls;
  const fs::path rock_path = o.assets / "rock.fcls";
  const std::vector<char> rock_bytes = sample_files::read_bytes(rock_path);
  flinch_classifier rock_cls{};
  check(ctx, flinch_classifier_load(ctx, rock_bytes.data(), rock_bytes.size(), &rock_cls),
        rock_path.string());
  Walker walker = game.make_walker(lib, cls, rock_cls, true);
  Walker baseline = game.make_walker(lib, cls, rock_cls, false);

  sample_files::SplitMix dice{o.seed};
  std::vector<Throw> throws;
  for (int i = 0; i < o.throws; ++i) {
    Throw t;
    t.time = kFirstThrow + kThrowInterval * static_cast<float>(i);
    t.azimuth_deg = static_cast<float>(dice.uniform(-100.0, 100.0));
    if (t.azimuth_deg < 0.0f) t.azimuth_deg += 360.0f;
    t.height = static_cast<float>(dice.uniform(0.5, 1.6));
    t.speed = static_cast<float>(dice.uniform(7.0, 12.0));
    t.rock = i % 2 == 1;
    throws.push_back(t);
  }

  sample_files::Take film;
  film.name = "walking_host";
  film.skeleton = take.skeleton;
  film.frame_rate = 1.0f / kFrame;
  std::vector<float> times;
  const int frames = static_cast<int>(std::ceil((throws.back().time + kThrowInterval) / kFrame));
  size_t next = 0;
  Throw* current = nullptr;
  for (int f = 0; f < frames; ++f) {
    const float now = static_cast<float>(f) * kFrame;
    if (next < throws.size() && throws[next].time <= now + 1e-4f) {
      game.retire(walker);
      game.retire(baseline);
      current = &throws[next++];
      game.launch(walker, *current);
      game.launch(baseline, *current);
    }
    for (Walker* w : {&walker, &baseline}) {
      game.move(*w);
      game.fly(*w, now);
      check(ctx, flinch_world_step(w->world, kFrame), "step");
    }
    handle_events(ctx, walker.world, current, false);
    handle_events(ctx, baseline.world, current, true);
    // The root placed in the world, as the take's files want it.
    Rigid placement;
    std::vector<Rigid> pose = game.read_pose(walker, FLINCH_POSE_LOCAL, placement);
    pose[0] = sample_files::compose(placement, pose[0]);
    film.frames.push_back(pose);
    times.push_back(now + kFrame);
    sample_files::BallFrame ball;
    if (walker.ball.alive) {
      ball.position = walker.ball.position;
      ball.radius_m = walker.ball.radius;
    }
    film.ball.push_back(ball);
  }

  sample_files::write_take(o.out, film, "walking");
  for (size_t i = 0; i < throws.size(); ++i) {
    const Throw& t = throws[i];
    const auto [first, last] = sample_files::frames_after(times, t.time, 2.4f, kFrame);
    if (last <= first) continue;
    sample_files::FilmstripStyle style;
    style.frame_count = 10;
    style.title = std::string(t.rock ? "rock " : "ball ") + std::to_string(i + 1) + ": from " +
                  direction_name(t.azimuth_deg) + ", at " + fixed(t.height, 2) + " m, " +
                  fixed(t.speed, 1) + " m/s";
    style.subtitle = "target " + t.target + " -> " + t.clip + "; contact " + t.contact +
                     ", damage " + fixed(t.damage, 2) + " (walking on " + fixed(t.idle_damage, 2) +
                     ")";
    if (t.contact_time >= 0.0f) style.highlight_frame = std::lround(t.contact_time / kFrame) - 1;
    style.highlight_label = "contact";
    sample_files::write_throw_filmstrip(o.out, i + 1, film, first, last, style);
  }
  const std::string table = summary_table(throws);
  write_output(o.out / "summary.md", "# walking_host: " + std::to_string(throws.size()) +
                                         " throws at a walking character, seed " +
                                         std::to_string(o.seed) + "\n\n" + table);
  std::printf("%s\nwrote %s: walking.gltf, walking.bvh, throw_NN.png, summary.md\n", table.c_str(),
              o.out.string().c_str());
  flinch_context_destroy(ctx);
  return 0;
}
