// SPDX-License-Identifier: MIT
// What the C ABI adds to the character's behaviour, on the committed default library and
// classifier: events that name threats by handle and segments and clips by name, the state and
// pose queries, and hits the host reports on its own joints. The behaviour itself is tested once,
// at the controller (tests/control/controller_tests.cpp); the axes round trips are in
// world_suite.cpp, the parity with the bake's what-if in response_parity_suite.cpp.
#include <doctest/doctest.h>
#include <flinch/flinch.h>

#include <cmath>
#include <string>
#include <vector>

#include "capi/capi_fixture.h"

namespace flinch::capi_testing {
namespace {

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
  // The behaviour itself (which clip, how much damage, misses, re-plans) is the controller's and
  // is tested there (tests/control/controller_tests.cpp); here, what the ABI adds to it: events
  // that name their threat by the host's handle and their segment and clip by name, the states
  // and poses the host queries, and a hit the host reports on one of its own joints.
  TEST_CASE("two balls: each event names its threat by handle, its segment and clip by name") {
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
    auto is = [](const flinch_threat& x, const flinch_threat& y) {
      return x.index == y.index && x.generation == y.generation;
    };
    const EventRecord* recognised_a = nullptr;
    const EventRecord* recognised_b = nullptr;
    for (const EventRecord& e : events) {
      if (e.type != FLINCH_EVENT_THREAT_RECOGNISED) continue;
      if (is(e.threat, a) && recognised_a == nullptr) recognised_a = &e;
      if (is(e.threat, b) && recognised_b == nullptr) recognised_b = &e;
    }
    REQUIRE(recognised_a != nullptr);
    REQUIRE(recognised_b != nullptr);
    CHECK(recognised_a->segment_name == "head");
    CHECK(recognised_a->time < recognised_b->time);
    const EventRecord* started = first(events, FLINCH_EVENT_ANTICIPATION_STARTED);
    REQUIRE(started != nullptr);
    CHECK(is(started->threat, a));
    CHECK(started->clip_index == recognised_a->clip_index);
    // The event's name is the library's name of its clip index.
    char name[128] = {};
    REQUIRE(flinch_library_clip_name(game->ctx, game->lib,
                                     static_cast<uint32_t>(started->clip_index), name, sizeof name,
                                     nullptr) == FLINCH_OK);
    CHECK(started->clip_name == name);
    CHECK_FALSE(started->clip_name.empty());
    CHECK(count(events, FLINCH_EVENT_RECOVERED) >= 1);
    CHECK(state_of(*game) == FLINCH_CHARACTER_IDLE);
    CHECK(pose_finite(*game));
  }

  TEST_CASE("a hit reported on a host joint is a contact on its segment, with the host's impulse") {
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
    for (EventRecord& e : step_for(*game, 3.5f)) events.push_back(e);
    CHECK(count(events, FLINCH_EVENT_HOST_HIT) == 1);
    const EventRecord* contact = first(events, FLINCH_EVENT_CONTACT);
    REQUIRE(contact != nullptr);
    CHECK(contact->segment_name == "chest");
    CHECK(contact->impulse.norm() == doctest::Approx(30.0f).epsilon(0.01));
    CHECK(contact->impulse.z() < 0.0f);  // in the host's axes, as reported
    CHECK(contact->damage > 0.0f);
    CHECK(count(events, FLINCH_EVENT_RECOVERED) == 1);
    CHECK(state_of(*game) == FLINCH_CHARACTER_IDLE);
    CHECK(pose_finite(*game));
  }
}

}  // namespace
}  // namespace flinch::capi_testing
