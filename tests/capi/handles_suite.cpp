// SPDX-License-Identifier: MIT
// Character and threat handles are the scene's slot ids with the world's bits: a handle whose
// scene slot went to another object is refused, a ball the scene retired keeps its slot (and its
// last state) until the host destroys it, and every event names the very handles that creation
// returned, for many characters and thousands of threats.
#include <doctest/doctest.h>
#include <flinch/flinch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "capi/capi_fixture.h"

namespace flinch::capi_testing {
namespace {

// The scene slot a handle is built on: the low 16 bits of its index (the top 8 are the world's).
constexpr uint32_t kSceneSlotMask = 0xFFFFu;

template <typename Handle>
bool same(const Handle& a, const Handle& b) {
  return a.index == b.index && a.generation == b.generation;
}

flinch_threat spawn_at(Stage& s, float x, float y, float z, float vx, float vy, float vz) {
  flinch_threat_def def = flinch_default_threat_def();
  const float p[3] = {x, y, z}, v[3] = {vx, vy, vz};
  for (int i = 0; i < 3; ++i) {
    def.position[i] = p[i];
    def.velocity[i] = v[i];
  }
  flinch_threat threat{};
  REQUIRE_MESSAGE(flinch_threat_spawn(s.world, &def, &threat) == FLINCH_OK, std::string(s.error()));
  return threat;
}

// A ball high above the far corner of the world: it is still falling, far from any character,
// for the length of these tests.
flinch_threat spawn_far(Stage& s, int i) {
  return spawn_at(s, 200.0f + static_cast<float>(i % 64), 300.0f,
                  200.0f + static_cast<float>(i / 64), 0.0f, 0.0f, 0.0f);
}

// A ball at the head of a character standing at (x, 0, 0) facing +Z, from 3 m in front, arriving
// after 0.5 s (Flinch's axes).
flinch_threat throw_at_head(Stage& s, float x) {
  const float flight = 0.5f;
  return spawn_at(s, x, 1.62f, 3.0f, 0.0f, 0.5f * 9.81f * flight, -3.0f / flight);
}

flinch_character add_character_at(Stage& s, float x) {
  flinch_character_def def = s.character_def();
  def.position[0] = x;
  flinch_character c{};
  REQUIRE_MESSAGE(flinch_character_create(s.world, &def, &c) == FLINCH_OK, std::string(s.error()));
  return c;
}

flinch_threat_state state_of(Stage& s, const flinch_threat& t) {
  flinch_threat_state state{};
  REQUIRE_MESSAGE(flinch_threat_get_state(s.world, t, &state) == FLINCH_OK, std::string(s.error()));
  return state;
}

std::unique_ptr<Stage> stage_without_character() {
  StageOptions o;
  o.with_character = false;
  return make_stage(o);
}

}  // namespace

TEST_SUITE("c_abi_handles") {
  TEST_CASE("a destroyed threat's handle is refused once its scene slot holds another ball") {
    auto s = stage_without_character();
    std::vector<flinch_threat> destroyed;
    flinch_threat live = spawn_far(*s, 0);
    for (int round = 0; round < 100; ++round) {
      REQUIRE(flinch_threat_destroy(s->world, live) == FLINCH_OK);
      destroyed.push_back(live);
      live = spawn_far(*s, round);
      // The scene reuses the freed slot at once, under a new generation.
      REQUIRE(live.index == destroyed.front().index);
      REQUIRE(live.generation != destroyed.back().generation);
    }
    flinch_threat_state state{};
    for (const flinch_threat& old : destroyed) {
      CAPTURE(old.generation);
      CHECK(flinch_threat_get_state(s->world, old, &state) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(contains(s->error(), "stale (the threat was destroyed)"));
      CHECK(flinch_threat_destroy(s->world, old) == FLINCH_ERROR_INVALID_HANDLE);
    }
    CHECK(state_of(*s, live).in_flight == 1);
  }

  TEST_CASE(
      "a ball the scene retired answers with its last state until destroyed; its slot waits") {
    auto s = stage_without_character();
    // At rest on the floor: the scene retires it on the first step.
    const flinch_threat resting = spawn_at(*s, 1.0f, 0.11f, 2.0f, 0.0f, 0.0f, 0.0f);
    REQUIRE(flinch_world_step(s->world, 1.0f / 60.0f) == FLINCH_OK);
    flinch_threat_state state = state_of(*s, resting);
    CHECK(state.in_flight == 0);
    CHECK(state.position[0] == doctest::Approx(1.0f));
    CHECK(state.position[1] == doctest::Approx(0.11f));
    CHECK(state.position[2] == doctest::Approx(2.0f));

    // While the host holds the retired ball's handle, no other ball takes its scene slot.
    const flinch_threat next = spawn_far(*s, 0);
    CHECK((next.index & kSceneSlotMask) != (resting.index & kSceneSlotMask));
    REQUIRE(flinch_world_step(s->world, 1.0f / 60.0f) == FLINCH_OK);
    CHECK(state_of(*s, resting).in_flight == 0);
    CHECK(state_of(*s, next).in_flight == 1);

    REQUIRE(flinch_threat_destroy(s->world, resting) == FLINCH_OK);
    const flinch_threat reuse = spawn_far(*s, 1);
    CHECK(reuse.index == resting.index);
    CHECK(reuse.generation != resting.generation);
    CHECK(flinch_threat_get_state(s->world, resting, &state) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s->error(), "stale"));
    CHECK(state_of(*s, reuse).in_flight == 1);
  }

  TEST_CASE("every event names the character and threat handles that creation returned") {
    auto s = stage_without_character();
    // Churn first, so that slots and generations are not the first ones.
    for (int i = 0; i < 40; ++i) {
      const flinch_threat t = spawn_far(*s, i);
      if (i % 3 != 0) REQUIRE(flinch_threat_destroy(s->world, t) == FLINCH_OK);
    }
    const flinch_character gone = add_character_at(*s, -10.0f);
    REQUIRE(flinch_character_destroy(s->world, gone) == FLINCH_OK);

    constexpr int kCharacters = 5;
    std::vector<flinch_character> characters;
    std::vector<flinch_threat> balls;
    for (int k = 0; k < kCharacters; ++k) {
      characters.push_back(add_character_at(*s, 5.0f * static_cast<float>(k)));
    }
    for (int k = 0; k < kCharacters; ++k) {
      balls.push_back(throw_at_head(*s, 5.0f * static_cast<float>(k)));
    }
    const std::vector<EventRecord> events = step_for(*s, 3.0f);
    std::vector<int> recognised(kCharacters, 0);
    int with_threat = 0;
    for (const EventRecord& e : events) {
      CAPTURE(e.type);
      int k = 0;
      while (k < kCharacters && !same(e.character, characters[static_cast<size_t>(k)])) ++k;
      REQUIRE(k < kCharacters);
      if (e.threat.generation == 0) continue;  // Recovered: no threat.
      ++with_threat;
      CHECK(same(e.threat, balls[static_cast<size_t>(k)]));
      if (e.type == FLINCH_EVENT_THREAT_RECOGNISED) ++recognised[static_cast<size_t>(k)];
    }
    CHECK(with_threat >= kCharacters);
    for (int k = 0; k < kCharacters; ++k) {
      CAPTURE(k);
      CHECK(recognised[static_cast<size_t>(k)] >= 1);
    }
  }

  TEST_CASE("5,000 threats: each handle is its scene slot, and a thrown ball's events carry it") {
    auto s = make_stage();
    constexpr int kFar = 4999;
    std::vector<flinch_threat> far;
    for (int i = 0; i < kFar; ++i) {
      far.push_back(spawn_far(*s, i));
      // Slots are taken lowest first: the handle is the slot, not a table position of its own.
      REQUIRE((far.back().index & kSceneSlotMask) == static_cast<uint32_t>(i));
    }
    const flinch_threat thrown = throw_at_head(*s, 0.0f);
    CHECK((thrown.index & kSceneSlotMask) == static_cast<uint32_t>(kFar));
    const std::vector<EventRecord> events = step_for(*s, 1.5f);
    int with_threat = 0;
    for (const EventRecord& e : events) {
      CHECK(same(e.character, s->character));
      if (e.threat.generation == 0) continue;
      ++with_threat;
      CHECK(same(e.threat, thrown));
    }
    CHECK(with_threat >= 1);
    int in_flight = 0;
    for (const flinch_threat& t : far) in_flight += state_of(*s, t).in_flight;
    CHECK(in_flight == kFar);
  }
}

}  // namespace flinch::capi_testing
