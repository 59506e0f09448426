// SPDX-License-Identifier: MIT
// Threats the host flies, through libflinch.so (API 0.3): flinch_threat_spawn_hosted,
// flinch_threat_update and flinch_character_report_threat_hit, and what they refuse. Their
// behaviour (the same events as a Flinch ball, deflections, host contacts) is tested at the scene
// (tests/control/host_flown_tests.cpp); here, what the ABI adds: handles, axes and errors.
#include <doctest/doctest.h>
#include <flinch/flinch.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "capi/capi_fixture.h"

namespace flinch::capi_testing {
namespace {

flinch_threat spawn_hosted(Stage& s, const ThrowSpec& t, flinch_threat_contact contact) {
  const flinch_threat_def def = throw_def(s, t);
  flinch_threat threat{};
  REQUIRE_MESSAGE(flinch_threat_spawn_hosted(s.world, &def, contact, &threat) == FLINCH_OK,
                  s.error());
  return threat;
}

// The host's loop: hand Flinch the body's state, step, read the state back. Here the host's
// "physics" is the state Flinch gives back, so the ball flies exactly as Flinch flies its own.
std::vector<EventRecord> fly_and_step(Stage& s, flinch_threat threat, int frames) {
  std::vector<EventRecord> events;
  flinch_threat_state state{};
  REQUIRE(flinch_threat_get_state(s.world, threat, &state) == FLINCH_OK);
  for (int f = 0; f < frames; ++f) {
    REQUIRE_MESSAGE(
        flinch_threat_update(s.world, threat, state.position, state.velocity) == FLINCH_OK,
        s.error());
    REQUIRE(flinch_world_step(s.world, 1.0f / 60.0f) == FLINCH_OK);
    REQUIRE(flinch_threat_get_state(s.world, threat, &state) == FLINCH_OK);
    for (EventRecord& e : poll_all(s.world)) events.push_back(std::move(e));
  }
  return events;
}

bool same_handle(const flinch_threat& a, const flinch_threat& b) {
  return a.index == b.index && a.generation == b.generation;
}

TEST_SUITE("capi host-flown threats") {
  TEST_CASE("a hosted ball updated with the state Flinch gives back plays as a Flinch ball") {
    ThrowSpec head;
    head.height = 1.62f;
    head.distance = 6.0f;
    head.flight_time = 0.9f;
    // Off the character's mirror plane: a throw straight from the front is as well met by a
    // clip as by its mirror, and an ulp may pick either.
    head.azimuth_deg = 25.0f;
    for (const flinch_axes axes : {FLINCH_AXES_FLINCH, FLINCH_AXES_UNREAL}) {
      CAPTURE(static_cast<int>(axes));
      StageOptions options;
      options.axes = axes;
      auto own = make_stage(options);
      auto hosted = make_stage(options);
      throw_ball(*own, head);
      const std::vector<EventRecord> expected = step_for(*own, 3.0f);
      const flinch_threat ball = spawn_hosted(*hosted, head, FLINCH_CONTACT_BY_FLINCH);
      const std::vector<EventRecord> got = fly_and_step(*hosted, ball, 180);
      REQUIRE(expected.size() == got.size());
      REQUIRE(expected.size() >= 3);  // recognised, anticipated, recovered at least
      // In Flinch's axes the state goes back and forth unchanged, so the events are equal to the
      // bit. In Unreal's, centimetres to metres and back moves it by an ulp (0.1 µm here), which
      // the events carry: equal to a micrometre, the same choices and segments. The ulp also
      // changes how many iterations the verification's what-if solvers take to converge, and the
      // verification is charged by iteration, so its switch to a better candidate may come a few
      // steps earlier or later (3 here): the same switch, within a tenth of a second.
      const bool exact = axes == FLINCH_AXES_FLINCH;
      const float tolerance = exact ? 0.0f : 1e-3f;  // host units
      for (size_t i = 0; i < expected.size(); ++i) {
        CAPTURE(i);
        CHECK(expected[i].type == got[i].type);
        CHECK(std::abs(expected[i].time - got[i].time) <= (exact ? 0.0f : 0.1f));
        CHECK(expected[i].clip_name == got[i].clip_name);
        CHECK(expected[i].segment_name == got[i].segment_name);
        CHECK((expected[i].point - got[i].point).norm() <= tolerance);
        CHECK((expected[i].impulse - got[i].impulse).norm() <= tolerance);
        CHECK(std::abs(expected[i].damage - got[i].damage) <= tolerance);
        if (got[i].threat.generation != 0) CHECK(same_handle(got[i].threat, ball));
      }
    }
  }

  TEST_CASE("a ball whose contacts the host reports: the report names it in both events") {
    auto game = make_stage();
    ThrowSpec chest;
    chest.height = 1.3f;
    chest.distance = 3.0f;
    chest.flight_time = 0.4f;
    const flinch_threat ball = spawn_hosted(*game, chest, FLINCH_CONTACT_BY_HOST);
    std::vector<EventRecord> events = fly_and_step(*game, ball, 20);
    flinch_character_state state = FLINCH_CHARACTER_IDLE;
    REQUIRE(flinch_character_get_state(game->world, game->character, &state) == FLINCH_OK);
    CHECK(state != FLINCH_CHARACTER_RESPONDING);  // Flinch's physics never took the ball
    uint32_t chest_joint = 0;
    while (game->skeleton.names[chest_joint] != "chest") ++chest_joint;
    const float point[3] = {0.0f, 1.3f, 0.12f};
    const float impulse[3] = {0.0f, 0.0f, -2.5f};
    REQUIRE_MESSAGE(flinch_character_report_threat_hit(game->world, game->character, ball,
                                                       chest_joint, point, impulse) == FLINCH_OK,
                    game->error());
    for (EventRecord& e : step_for(*game, 3.0f)) events.push_back(std::move(e));
    int host_hits = 0, contacts = 0;
    for (const EventRecord& e : events) {
      if (e.type == FLINCH_EVENT_HOST_HIT) {
        ++host_hits;
        CHECK(same_handle(e.threat, ball));
      } else if (e.type == FLINCH_EVENT_CONTACT) {
        ++contacts;
        CHECK(same_handle(e.threat, ball));
        CHECK(e.segment_name == "chest");
      }
    }
    CHECK(host_hits == 1);
    CHECK(contacts == 1);
  }

  TEST_CASE("bad updates and spawns are refused by name and change nothing") {
    auto game = make_stage();
    auto other = make_stage();
    ThrowSpec t;
    const flinch_threat own = throw_ball(*game, t);
    const flinch_threat hosted = spawn_hosted(*game, t, FLINCH_CONTACT_BY_FLINCH);
    const flinch_threat foreign = spawn_hosted(*other, t, FLINCH_CONTACT_BY_FLINCH);
    flinch_threat_state before{};
    REQUIRE(flinch_threat_get_state(game->world, hosted, &before) == FLINCH_OK);
    const float ok_position[3] = {1.0f, 1.5f, 4.0f};
    const float ok_velocity[3] = {0.0f, 1.0f, -8.0f};
    const float nan_velocity[3] = {0.0f, std::nanf(""), -8.0f};

    CHECK(flinch_threat_update(game->world, own, ok_position, ok_velocity) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(game->error(), "flown by Flinch"));
    CHECK(flinch_threat_update(game->world, hosted, ok_position, nan_velocity) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(game->error(), "velocity[1]"));
    CHECK(flinch_threat_update(game->world, hosted, nullptr, ok_velocity) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(flinch_threat_update(game->world, foreign, ok_position, ok_velocity) ==
          FLINCH_ERROR_INVALID_HANDLE);
    flinch_threat_state after{};
    REQUIRE(flinch_threat_get_state(game->world, hosted, &after) == FLINCH_OK);
    for (int i = 0; i < 3; ++i) {
      CHECK(after.position[i] == before.position[i]);
      CHECK(after.velocity[i] == before.velocity[i]);
    }
    // A good update lands, in the host's axes.
    REQUIRE(flinch_threat_update(game->world, hosted, ok_position, ok_velocity) == FLINCH_OK);
    REQUIRE(flinch_threat_get_state(game->world, hosted, &after) == FLINCH_OK);
    for (int i = 0; i < 3; ++i) CHECK(after.position[i] == doctest::Approx(ok_position[i]));

    // Destroyed: its handle is stale, for updates and for reported hits.
    REQUIRE(flinch_threat_destroy(game->world, hosted) == FLINCH_OK);
    CHECK(flinch_threat_update(game->world, hosted, ok_position, ok_velocity) ==
          FLINCH_ERROR_INVALID_HANDLE);
    const float point[3] = {0.0f, 1.3f, 0.1f};
    const float impulse[3] = {0.0f, 0.0f, -1.0f};
    CHECK(flinch_character_report_threat_hit(game->world, game->character, hosted, 0, point,
                                             impulse) == FLINCH_ERROR_INVALID_HANDLE);

    // A contact mode outside the enum.
    const flinch_threat_def def = throw_def(*game, t);
    flinch_threat out{1, 1};
    flinch_threat_contact unknown{};
    const uint32_t bits = 7;  // as a host's stray integer arrives
    std::memcpy(&unknown, &bits, sizeof bits);
    CHECK(flinch_threat_spawn_hosted(game->world, &def, unknown, &out) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(game->error(), "FLINCH_CONTACT_BY_HOST"));
    CHECK(out.generation == 0);
  }

  TEST_CASE("a threat's own gravity: Flinch flies it so, in the host's units") {
    StageOptions options;
    options.axes = FLINCH_AXES_UNREAL;  // centimetres, +Z up
    options.with_character = false;
    auto s = make_stage(options);
    flinch_threat_def def = flinch_default_threat_def();
    def.position[2] = 1000.0f;  // 10 m up
    def.radius = 11.0f;
    flinch_threat earth{}, moonish{};
    REQUIRE(flinch_threat_spawn(s->world, &def, &earth) == FLINCH_OK);
    REQUIRE(flinch_threat_spawn(s->world, &def, &moonish) == FLINCH_OK);
    REQUIRE_MESSAGE(flinch_threat_set_gravity(s->world, moonish, 200.0f) == FLINCH_OK, s->error());
    for (int f = 0; f < 30; ++f) REQUIRE(flinch_world_step(s->world, 1.0f / 60.0f) == FLINCH_OK);
    flinch_threat_state a{}, b{};
    REQUIRE(flinch_threat_get_state(s->world, earth, &a) == FLINCH_OK);
    REQUIRE(flinch_threat_get_state(s->world, moonish, &b) == FLINCH_OK);
    CHECK(a.velocity[2] == doctest::Approx(-981.0f * 0.5f).epsilon(0.01));
    CHECK(b.velocity[2] == doctest::Approx(-200.0f * 0.5f).epsilon(0.01));

    // Refused by name, in the host's units, changing nothing.
    CHECK(flinch_threat_set_gravity(s->world, moonish, std::nanf("")) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s->error(), "gravity is NaN"));
    CHECK(flinch_threat_set_gravity(s->world, moonish, -10.0f) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(flinch_threat_set_gravity(s->world, moonish, 6000.0f) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK_MESSAGE(contains(s->error(), "[0, 5000] host units/s²"), s->error());
    for (int f = 0; f < 30; ++f) REQUIRE(flinch_world_step(s->world, 1.0f / 60.0f) == FLINCH_OK);
    REQUIRE(flinch_threat_get_state(s->world, moonish, &b) == FLINCH_OK);
    CHECK(b.velocity[2] == doctest::Approx(-200.0f * 1.0f).epsilon(0.01));
    REQUIRE(flinch_threat_destroy(s->world, moonish) == FLINCH_OK);
    CHECK(flinch_threat_set_gravity(s->world, moonish, 200.0f) == FLINCH_ERROR_INVALID_HANDLE);
  }

  TEST_CASE(
      "a straight bolt of the host's, with its gravity told, is recognised once, at the head") {
    // The host flies a bolt with gravity off, straight at the head at 10 m/s. Told its gravity,
    // Flinch predicts the same flight: one recognition, a head threat, an anticipation. Untold,
    // each update is 0.16 m/s off the fall Flinch expects, a new path every frame.
    const auto run = [](bool tell) {
      auto s = make_stage();
      ThrowSpec t;
      t.height = 1.62f;
      t.distance = 5.0f;
      t.flight_time = 0.5f;
      flinch_threat_def def = throw_def(*s, t);
      def.velocity[1] = 0.0f;  // straight: no arc
      flinch_threat bolt{};
      REQUIRE(flinch_threat_spawn_hosted(s->world, &def, FLINCH_CONTACT_BY_FLINCH, &bolt) ==
              FLINCH_OK);
      if (tell) REQUIRE(flinch_threat_set_gravity(s->world, bolt, 0.0f) == FLINCH_OK);
      float p[3] = {def.position[0], def.position[1], def.position[2]};
      const float v[3] = {def.velocity[0], def.velocity[1], def.velocity[2]};
      std::vector<EventRecord> events;
      for (int f = 0; f < 40; ++f) {  // until just before it arrives
        REQUIRE(flinch_threat_update(s->world, bolt, p, v) == FLINCH_OK);
        REQUIRE(flinch_world_step(s->world, 1.0f / 60.0f) == FLINCH_OK);
        for (int k = 0; k < 3; ++k) p[k] += v[k] / 60.0f;
        for (EventRecord& e : poll_all(s->world)) events.push_back(std::move(e));
      }
      return events;
    };
    const auto recognitions = [](const std::vector<EventRecord>& events, std::string& segment) {
      int n = 0;
      for (const EventRecord& e : events) {
        if (e.type != FLINCH_EVENT_THREAT_RECOGNISED) continue;
        ++n;
        segment = e.segment_name;
      }
      return n;
    };
    std::string told_segment, untold_segment;
    const std::vector<EventRecord> told = run(true);
    const std::vector<EventRecord> untold = run(false);
    const int told_n = recognitions(told, told_segment);
    const int untold_n = recognitions(untold, untold_segment);
    MESSAGE("told: " << told_n << " recognition(s), " << told_segment << "; untold: " << untold_n
                     << ", " << untold_segment);
    CHECK(told_n == 1);
    CHECK(told_segment == "head");
    bool anticipated = false;
    for (const EventRecord& e : told) anticipated |= e.type == FLINCH_EVENT_ANTICIPATION_STARTED;
    CHECK(anticipated);
    CHECK_FALSE((untold_n == 1 && untold_segment == "head"));
  }
}

}  // namespace
}  // namespace flinch::capi_testing
