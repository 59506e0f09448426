// SPDX-License-Identifier: MIT
// Hit reactions at run time (issue 19): the clip chosen for a hit (region of the segment touched
// first, the side it came from, its size), and the character playing it after the contact, then
// returning to the idle.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "runtime/control/hit_reactions.h"
#include "runtime/control/scene.h"
#include "tests/support/default_character.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

const Library& reactions_library() {
  static const Library library = testing::load_reactions_library();
  return library;
}

// The joints a reaction of a region moves most (what an animator looks at).
std::vector<Role> joints_of(Region region) {
  switch (region) {
    case Region::kHead:
      return {Role::kNeck, Role::kHead};
    case Region::kTrunk:
      return {Role::kSpine, Role::kChest, Role::kClavicleL, Role::kClavicleR};
    case Region::kPelvis:
      return {Role::kPelvis, Role::kSpine, Role::kThighL, Role::kThighR};
    case Region::kLegs:
      return {Role::kThighL, Role::kShinL, Role::kThighR, Role::kShinR};
    default:
      return {};
  }
}

struct HitCase {
  Role role;
  Segment segment;
  Region region;
  Vec3 point;  // scene frame; the character stands at the origin facing +Z
};

const std::array<HitCase, 4> kHits{{
    {Role::kHead, Segment::kHead, Region::kHead, Vec3(0.0f, 1.62f, 0.08f)},
    {Role::kChest, Segment::kChest, Region::kTrunk, Vec3(0.0f, 1.3f, 0.1f)},
    {Role::kPelvis, Segment::kPelvis, Region::kPelvis, Vec3(0.0f, 0.95f, 0.1f)},
    {Role::kShinL, Segment::kShinL, Region::kLegs, Vec3(0.1f, 0.3f, 0.06f)},
}};

// What a hit looks like over the two seconds after it: the shown pose at every 60 Hz frame,
// and the events.
struct Played {
  std::vector<Pose> poses;
  std::vector<SceneEvent> events;
  ControllerState final_state = ControllerState::kIdle;
};

// `host_posed`: the character follows the host's own animation (the idle clip, sampled by the
// host each frame) instead of playing Flinch's idle.
Played play_hit(const testing::DefaultCharacter& c, const Library* reactions, Role role,
                const Vec3& point, const Vec3& impulse, bool host_posed = false) {
  Scene scene{SceneDef{}};
  ControllerDef def;
  def.anticipate = false;
  auto id = scene.add_character(c.assets(), def, Transform::identity(), 0.0f);
  REQUIRE_OK(id);
  REQUIRE_OK(scene.set_reactions(*id, reactions));
  const Clip& idle = c.library.clip(c.library.idle_index());
  Pose host(c.library.skeleton().joint_count());
  int frame = 0;
  auto step = [&] {
    if (host_posed) {
      idle.sample(static_cast<float>(frame) / 60.0f, host);
      REQUIRE_OK(scene.set_character_host_pose(*id, host));
      if (frame == 0) REQUIRE_OK(scene.set_character_follows_host(*id, true));
    }
    ++frame;
    REQUIRE_OK(scene.step(1.0f / 60.0f));
  };
  for (int f = 0; f < 30; ++f) step();
  scene.clear_events();
  REQUIRE_OK(scene.report_hit(*id, role, point, impulse));
  Played out;
  for (int f = 0; f < 180; ++f) {
    step();
    out.poses.push_back(scene.character(*id)->pose());
    for (const SceneEvent& e : scene.events()) out.events.push_back(e);
    scene.clear_events();
  }
  out.final_state = scene.character(*id)->state();
  return out;
}

// Largest angle between the two plays' local rotations of `joints` over the frames. [deg]
float largest_difference(const Played& a, const Played& b, const std::vector<Role>& joints) {
  float worst = 0.0f;
  for (size_t f = 0; f < std::min(a.poses.size(), b.poses.size()); ++f) {
    for (Role r : joints) {
      const size_t j = static_cast<size_t>(index_of(r));
      worst = std::max(worst, a.poses[f].rotations[j].angularDistance(b.poses[f].rotations[j]));
    }
  }
  return worst * 180.0f / 3.14159265f;
}

// Largest rotation of any joint from one frame to the next. [deg]
float largest_frame_turn(const Played& p) {
  float worst = 0.0f;
  for (size_t f = 1; f < p.poses.size(); ++f) {
    for (size_t j = 0; j < p.poses[f].rotations.size(); ++j) {
      worst = std::max(worst, p.poses[f].rotations[j].angularDistance(p.poses[f - 1].rotations[j]));
    }
  }
  return worst * 180.0f / 3.14159265f;
}

// Largest rotation of any joint of the clip itself from one 60 Hz frame to the next. [deg]
float largest_frame_turn(const Clip& clip, int joints) {
  Pose a(joints), b(joints);
  float worst = 0.0f;
  clip.sample(0.0f, a);
  for (float t = 1.0f / 60.0f; t <= clip.duration(); t += 1.0f / 60.0f) {
    clip.sample(t, b);
    for (size_t j = 0; j < b.rotations.size(); ++j) {
      worst = std::max(worst, a.rotations[j].angularDistance(b.rotations[j]));
    }
    std::swap(a, b);
  }
  return worst * 180.0f / 3.14159265f;
}

const SceneEvent* find_event(const Played& p, SceneEvent::Type type) {
  for (const SceneEvent& e : p.events) {
    if (e.type == type) return &e;
  }
  return nullptr;
}

}  // namespace

TEST_SUITE("control") {
  TEST_CASE("reactions: a hit is met by its region's clip from its side, mild or strong") {
    const Library& library = reactions_library();
    auto made = HitReactions::create(library, library.skeleton());
    REQUIRE_OK(made);
    struct Side {
      Vec3 push;  // the impulse's direction: away from where the hit came
      Direction from;
    };
    const std::array<Side, 4> sides{{{Vec3(0, 0, -1), Direction::kFront},
                                     {Vec3(0, 0, 1), Direction::kBack},
                                     {Vec3(-1, 0, 0), Direction::kLeft},
                                     {Vec3(1, 0, 0), Direction::kRight}}};
    for (const HitCase& hit : kHits) {
      for (const Side& side : sides) {
        for (float size : {2.0f, HitReactions::kStrongImpulse + 1.0f}) {
          // A hit from a little above, and a little off the side's axis, is still from that side.
          const Vec3 impulse =
              size *
              (side.push + Vec3(0.3f * side.push.z(), -0.4f, 0.3f * side.push.x())).normalized();
          const int clip = made->choose(hit.segment, impulse);
          REQUIRE(clip >= 0);
          const ClipTags& tags = library.clip(clip).tags();
          CAPTURE(std::string(library.clip(clip).name()));
          CHECK(tags.region == hit.region);
          CHECK(tags.direction == side.from);
          CHECK(tags.intensity == (size >= HitReactions::kStrongImpulse ? Intensity::kExaggerated
                                                                        : Intensity::kMild));
        }
      }
    }
    // The arms belong to the trunk; a hit straight down counts as from the front.
    const int arm = made->choose(Segment::kForearmR, Vec3(0, -3, 0));
    REQUIRE(arm >= 0);
    CHECK(library.clip(arm).tags().region == Region::kTrunk);
    CHECK(library.clip(arm).tags().direction == Direction::kFront);
  }

  TEST_CASE("reactions: a character on the host's animation reacts and returns to it") {
    const testing::DefaultCharacter& c = testing::shared_default_character();
    const HitCase& head = kHits[0];
    const Vec3 impulse(0.0f, 0.0f, -10.0f);
    const Played reacting =
        play_hit(c, &reactions_library(), head.role, head.point, impulse, /*host_posed=*/true);
    const Played plain = play_hit(c, nullptr, head.role, head.point, impulse, /*host_posed=*/true);
    const SceneEvent* reaction = find_event(reacting, SceneEvent::Type::kReaction);
    REQUIRE(reaction != nullptr);
    CHECK(reactions_library().clip(reaction->clip).tags().region == Region::kHead);
    const float region_turn = largest_difference(reacting, plain, joints_of(Region::kHead));
    const Clip& clip = reactions_library().clip(reaction->clip);
    const float authored = largest_frame_turn(clip, reactions_library().skeleton().joint_count());
    MESSAGE("host-posed head hit: region joints " << region_turn << " deg from the plain "
                                                  << "response; largest frame-to-frame turn "
                                                  << largest_frame_turn(reacting) << " deg");
    CHECK(region_turn >= 8.0f);
    // It starts from the host's pose now, not from a stance captured before: no jump.
    CHECK(largest_frame_turn(reacting) <= 1.25f * authored + largest_frame_turn(plain));
    CHECK(find_event(reacting, SceneEvent::Type::kRecovered) != nullptr);
    CHECK(reacting.final_state == ControllerState::kIdle);
  }

  TEST_CASE("reactions: a library of another skeleton is refused, naming the joint") {
    RawLibrary raw = reactions_library().to_raw();
    raw.skeleton.bind_local[static_cast<size_t>(index_of(Role::kShinL))].translation.y() -= 0.02f;
    auto other = Library::build(raw);
    REQUIRE_OK(other);
    auto refused = HitReactions::create(*other, reactions_library().skeleton());
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().message.find("'shin_l'") != std::string::npos);
    // The character keeps the reactions it had.
    const std::unique_ptr<testing::DefaultCharacter> c = testing::load_default_character();
    Scene scene{SceneDef{}};
    auto id = scene.add_character(c->assets(), ControllerDef{}, Transform::identity(), 0.0f);
    REQUIRE_OK(id);
    REQUIRE_OK(scene.set_reactions(*id, &reactions_library()));
    CHECK_FALSE(scene.set_reactions(*id, &*other).ok());
    CHECK_FALSE(scene.set_reactions(*id + 77, &reactions_library()).ok());
  }

  TEST_CASE("reactions: each region hit reacts with its own clip, visibly, then the idle") {
    const testing::DefaultCharacter& c = testing::shared_default_character();
    for (const HitCase& hit : kHits) {
      for (float size : {3.0f, 10.0f}) {
        CAPTURE(to_string(hit.region));
        CAPTURE(size);
        const Vec3 impulse(0.0f, 0.0f, -size);  // from the front
        const Played reacting = play_hit(c, &reactions_library(), hit.role, hit.point, impulse);
        const Played plain = play_hit(c, nullptr, hit.role, hit.point, impulse);
        const SceneEvent* reaction = find_event(reacting, SceneEvent::Type::kReaction);
        REQUIRE(reaction != nullptr);
        CHECK(find_event(plain, SceneEvent::Type::kReaction) == nullptr);
        const ClipTags& tags = reactions_library().clip(reaction->clip).tags();
        CHECK(tags.region == hit.region);
        CHECK(tags.direction == Direction::kFront);
        CHECK(tags.intensity ==
              (size >= HitReactions::kStrongImpulse ? Intensity::kExaggerated : Intensity::kMild));
        CHECK(reaction->segment == index_of(hit.segment));
        // Visible where it was hit: the region's joints move away from what the body does
        // without a reaction by more than a glance misses.
        const float region_turn = largest_difference(reacting, plain, joints_of(hit.region));
        const Clip& clip = reactions_library().clip(reaction->clip);
        const float authored =
            largest_frame_turn(clip, reactions_library().skeleton().joint_count());
        MESSAGE(to_string(hit.region), " ", size, " N·s: region joints ", region_turn,
                " deg from the plain response; largest frame-to-frame turn ",
                largest_frame_turn(reacting), " deg (plain ", largest_frame_turn(plain),
                ", the clip's own ", authored, ")");
        CHECK(region_turn >= 8.0f);
        // Never a pop: no joint turns faster from one frame to the next than the clip itself
        // turns it, beside what the hit does to the plain response.
        CHECK(largest_frame_turn(reacting) <= 1.25f * authored + largest_frame_turn(plain));
        // Back in the idle within the three seconds, having said so.
        CHECK(find_event(reacting, SceneEvent::Type::kRecovered) != nullptr);
        CHECK(reacting.final_state == ControllerState::kIdle);
      }
    }
  }
}

}  // namespace flinch
