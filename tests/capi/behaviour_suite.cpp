// SPDX-License-Identifier: MIT
// What a game sees through the C ABI alone, on the committed default library and classifier: a
// ball at the head makes a head clip play and hurts less than idling would have; a ball that
// misses triggers nothing; two balls in quick succession are both dealt with; a hit the host
// reports plays a physical response. (The axes round trips are in world_suite.cpp.)
#include <doctest/doctest.h>
#include <flinch/flinch.h>

#include <cmath>
#include <string>
#include <vector>

#include "capi/capi_fixture.h"

namespace flinch::capi_testing {
namespace {

std::unique_ptr<Stage> idling_stage() {
  StageOptions o;
  o.tweak = [](flinch_character_def& def) { def.anticipate = 0; };
  return make_stage(o);
}

float total_damage(const std::vector<EventRecord>& events) {
  float d = 0.0f;
  for (const EventRecord& e : events) d += e.type == FLINCH_EVENT_CONTACT ? e.damage : 0.0f;
  return d;
}

int count(const std::vector<EventRecord>& events, flinch_event_type type) {
  int n = 0;
  for (const EventRecord& e : events) n += e.type == type ? 1 : 0;
  return n;
}

const EventRecord* first(const std::vector<EventRecord>& events, flinch_event_type type) {
  for (const EventRecord& e : events) {
    if (e.type == type) return &e;
  }
  return nullptr;
}

flinch_character_state state_of(Stage& s) {
  flinch_character_state state = FLINCH_CHARACTER_IDLE;
  REQUIRE(flinch_character_get_state(s.world, s.character, &state) == FLINCH_OK);
  return state;
}

bool pose_finite(Stage& s) {
  for (const flinch_transform& t : pose_of(s, FLINCH_POSE_MODEL)) {
    for (float v : t.translation) {
      if (!std::isfinite(v)) return false;
    }
    for (float v : t.rotation) {
      if (!std::isfinite(v)) return false;
    }
  }
  return true;
}

TEST_SUITE("capi behaviour") {
  TEST_CASE("a ball at the head from the front: a head clip plays and the damage is lower") {
    // 3 m in front, at the middle of the head, arriving after 0.5 s.
    ThrowSpec t;
    t.height = 1.62f;
    t.distance = 3.0f;
    t.flight_time = 0.5f;
    auto game = make_stage();
    throw_ball(*game, t);
    const std::vector<EventRecord> events = step_for(*game, 4.0f);
    auto idle = idling_stage();
    throw_ball(*idle, t);
    const std::vector<EventRecord> idle_events = step_for(*idle, 4.0f);

    const EventRecord* recognised = first(events, FLINCH_EVENT_THREAT_RECOGNISED);
    const EventRecord* started = first(events, FLINCH_EVENT_ANTICIPATION_STARTED);
    REQUIRE(recognised != nullptr);
    CHECK(recognised->segment_name == "head");
    REQUIRE(started != nullptr);
    INFO("clip " << started->clip_name << ", damage " << total_damage(events) << " against "
                 << total_damage(idle_events) << " idling");
    CHECK(started->clip_name.find("_head_") != std::string::npos);  // a head-region clip
    CHECK(count(idle_events, FLINCH_EVENT_CONTACT) == 1);  // idling, the ball hits the head
    CHECK(total_damage(events) < 0.5f * total_damage(idle_events));
    CHECK(count(events, FLINCH_EVENT_RECOVERED) == 1);
    CHECK(state_of(*game) == FLINCH_CHARACTER_IDLE);
    CHECK(pose_finite(*game));
  }

  TEST_CASE("a ball that will miss triggers no protective action and no contact") {
    auto game = make_stage();
    // Chest high, passing 1.2 m to the character's left.
    flinch_threat_def def = flinch_default_threat_def();
    const float flight = 0.5f;
    def.position[0] = 1.2f;
    def.position[1] = 1.3f;
    def.position[2] = 5.0f;
    def.velocity[0] = 0.0f;
    def.velocity[1] = 0.5f * 9.81f * flight;
    def.velocity[2] = -5.0f / flight;
    flinch_threat threat{};
    REQUIRE(flinch_threat_spawn(game->world, &def, &threat) == FLINCH_OK);
    bool always_idle = true;
    std::vector<EventRecord> events;
    for (int f = 0; f < 150; ++f) {
      REQUIRE(flinch_world_step(game->world, 1.0f / 60.0f) == FLINCH_OK);
      for (EventRecord& e : poll_all(game->world)) events.push_back(e);
      always_idle = always_idle && state_of(*game) == FLINCH_CHARACTER_IDLE;
    }
    CHECK(count(events, FLINCH_EVENT_ANTICIPATION_STARTED) == 0);
    CHECK(count(events, FLINCH_EVENT_CONTACT) == 0);
    CHECK(always_idle);
  }

  TEST_CASE("two balls in quick succession are both recognised and dealt with") {
    auto game = make_stage();
    ThrowSpec head;
    head.height = 1.62f;
    head.distance = 4.0f;
    head.flight_time = 0.6f;
    ThrowSpec chest;
    chest.height = 1.25f;
    chest.azimuth_deg = 90.0f;
    chest.distance = 5.0f;
    chest.flight_time = 0.8f;  // thrown 0.2 s after the first, arriving 0.4 s after it
    const flinch_threat a = throw_ball(*game, head);
    std::vector<EventRecord> events = step_for(*game, 0.2f);
    const flinch_threat b = throw_ball(*game, chest);
    for (EventRecord& e : step_for(*game, 4.0f)) events.push_back(e);
    bool saw_a = false, saw_b = false;
    for (const EventRecord& e : events) {
      if (e.type != FLINCH_EVENT_THREAT_RECOGNISED) continue;
      saw_a |= e.threat.index == a.index && e.threat.generation == a.generation;
      saw_b |= e.threat.index == b.index && e.threat.generation == b.generation;
    }
    CHECK(saw_a);
    CHECK(saw_b);
    CHECK(count(events, FLINCH_EVENT_ANTICIPATION_STARTED) >= 1);
    CHECK(count(events, FLINCH_EVENT_RECOVERED) >= 1);
    CHECK(state_of(*game) == FLINCH_CHARACTER_IDLE);
    CHECK(pose_finite(*game));
  }

  TEST_CASE("a hit reported by the host plays a physical response, then the idle") {
    auto game = make_stage();
    step_for(*game, 0.5f);
    uint32_t chest = 0;
    while (game->skeleton.names[chest] != "chest") ++chest;
    const std::vector<flinch_transform> model = pose_of(*game, FLINCH_POSE_MODEL);
    const float point[3] = {model[chest].translation[0], model[chest].translation[1],
                            model[chest].translation[2] + 0.12f};
    const float impulse[3] = {0.0f, 0.0f, -30.0f};  // a shove from the front, 30 N s
    REQUIRE_MESSAGE(flinch_character_report_hit(game->world, game->character, chest, point,
                                                impulse) == FLINCH_OK,
                    game->error());
    std::vector<EventRecord> events = step_for(*game, 1.0f / 60.0f);
    CHECK(state_of(*game) == FLINCH_CHARACTER_RESPONDING);
    // The body gives: the pelvis moves back from where the animation holds it.
    float pushed = 0.0f;
    const float rest_z = pose_of(*game, FLINCH_POSE_MODEL)[0].translation[2];
    for (int f = 0; f < 30; ++f) {
      for (EventRecord& e : step_for(*game, 1.0f / 60.0f)) events.push_back(e);
      pushed = std::max(pushed, rest_z - pose_of(*game, FLINCH_POSE_MODEL)[0].translation[2]);
    }
    for (EventRecord& e : step_for(*game, 3.0f)) events.push_back(e);
    CHECK(count(events, FLINCH_EVENT_HOST_HIT) == 1);
    const EventRecord* contact = first(events, FLINCH_EVENT_CONTACT);
    REQUIRE(contact != nullptr);
    CHECK(contact->segment_name == "chest");
    CHECK(contact->impulse.norm() == doctest::Approx(30.0f).epsilon(0.01));
    CHECK(contact->damage > 0.0f);
    CHECK(pushed > 0.005f);
    CHECK(count(events, FLINCH_EVENT_RECOVERED) == 1);
    CHECK(state_of(*game) == FLINCH_CHARACTER_IDLE);
    CHECK(pose_finite(*game));
  }
}

}  // namespace
}  // namespace flinch::capi_testing
