// SPDX-License-Identifier: MIT
// The response model a character plays with comes from its classifier (the .fcls's RESP chunk),
// not from code defaults: a classifier baked with another vulnerability table and brawn makes the
// same hit report the damage of that table, a classifier baked for another physics step refuses a
// world of the default step (naming both), and the what-if context of a (library, classifier)
// pair is built for each pair and outlives its characters.
#include <doctest/doctest.h>
#include <flinch/flinch.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "capi/capi_fixture.h"
#include "runtime/body/damage.h"
#include "runtime/io/classifier_archive.h"

namespace flinch::capi_testing {
namespace {

constexpr float kVulnerabilityScale = 5.0f;  // the default head's 1 becomes 5

// The default classifier with its response model changed by `change`.
std::vector<std::byte> default_fcls_with(const std::function<void(ResponseModel&)>& change) {
  auto archive = load_classifier(default_fcls());
  REQUIRE_MESSAGE(archive.ok(), archive.error().message);
  change(archive->response_model);
  REQUIRE(archive->response_model.validate().ok());
  return save_classifier(*archive);
}

// Every default vulnerability times 5 (the head's becomes 5) and brawn 0: the hit of a
// character that keeps idling (no effort term) then costs 5 / (1 - 0.1) times the default's,
// whichever segments it touches.
std::vector<std::byte> tougher_scoring_fcls() {
  return default_fcls_with([](ResponseModel& m) {
    for (float& v : m.vulnerability.value) v *= kVulnerabilityScale;
    m.damage.brawn = 0.0f;
  });
}

flinch_classifier load_classifier_bytes(Stage& s, const std::vector<std::byte>& bytes) {
  flinch_classifier cls{};
  REQUIRE_MESSAGE(flinch_classifier_load(s.ctx, bytes.data(), bytes.size(), &cls) == FLINCH_OK,
                  s.error());
  return cls;
}

// A stage whose one character keeps idling (so it takes the hit) and uses classifier `cls`.
void add_idler(Stage& s, flinch_classifier cls) {
  flinch_character_def def = s.character_def();
  def.classifier = cls;
  def.anticipate = 0;
  REQUIRE_MESSAGE(flinch_character_create(s.world, &def, &s.character) == FLINCH_OK, s.error());
}

std::vector<EventRecord> contacts(const std::vector<EventRecord>& events) {
  std::vector<EventRecord> out;
  for (const EventRecord& e : events) {
    if (e.type == FLINCH_EVENT_CONTACT) out.push_back(e);
  }
  return out;
}

std::vector<EventRecord> head_throw(Stage& s) {
  ThrowSpec t;
  t.height = 1.62f;
  t.distance = 3.0f;
  t.flight_time = 0.5f;
  throw_ball(s, t);
  return contacts(step_for(s, 4.0f));
}

StageOptions without_character() {
  StageOptions o;
  o.with_character = false;
  return o;
}

TEST_SUITE("capi response model") {
  TEST_CASE("the contact damage is scored with the classifier's vulnerability table and brawn") {
    auto baseline = make_stage(without_character());
    add_idler(*baseline, baseline->cls);
    const std::vector<EventRecord> expected = head_throw(*baseline);

    auto tougher = make_stage(without_character());
    add_idler(*tougher, load_classifier_bytes(*tougher, tougher_scoring_fcls()));
    const std::vector<EventRecord> got = head_throw(*tougher);

    REQUIRE(!expected.empty());
    REQUIRE(got.size() == expected.size());
    const float factor = kVulnerabilityScale / (1.0f - flinch::DamageSettings{}.brawn);  // 5 / 0.9
    for (size_t i = 0; i < got.size(); ++i) {
      INFO("contact " << i << " on " << got[i].segment_name << ": damage " << got[i].damage
                      << " against " << expected[i].damage << " with the default model");
      // Scoring does not touch the physics: the same hit, bit for bit.
      CHECK(got[i].segment_name == expected[i].segment_name);
      CHECK(got[i].time == expected[i].time);
      CHECK(got[i].impulse == expected[i].impulse);
      CHECK(expected[i].damage > 0.1f);
      CHECK(got[i].damage == doctest::Approx(factor * expected[i].damage).epsilon(1e-4));
    }
    CHECK(expected[0].segment_name == "head");
  }

  TEST_CASE("a world whose physics step is not the classifier's refuses the character") {
    auto s = make_stage(without_character());
    const std::vector<std::byte> bytes =
        default_fcls_with([](ResponseModel& m) { m.step = 1.0f / 120.0f; });
    const flinch_classifier coarse = load_classifier_bytes(*s, bytes);
    flinch_character_def def = s->character_def();
    def.classifier = coarse;
    flinch_character character{};
    // The stage's world has the default step, 1/240 s.
    CHECK(flinch_character_create(s->world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    const std::string message = s->error();
    INFO(message);
    CHECK(contains(message.c_str(), "the world's physics step is 0.004167 s"));
    CHECK(contains(message.c_str(), "baked with a physics step of 0.008333 s"));
    CHECK(character.generation == 0);
    // A world created with the classifier's step takes it; the default classifier it refuses.
    flinch_world_def wdef = flinch_default_world_def();
    wdef.physics_step = 1.0f / 120.0f;
    flinch_world world{};
    REQUIRE(flinch_world_create(s->ctx, &wdef, &world) == FLINCH_OK);
    CHECK_MESSAGE(flinch_character_create(world, &def, &character) == FLINCH_OK, s->error());
    CHECK(flinch_world_step(world, 1.0f / 60.0f) == FLINCH_OK);
    def.classifier = s->cls;
    flinch_character other{};
    CHECK(flinch_character_create(world, &def, &other) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s->error(), "the world's physics step is 0.008333 s"));
    CHECK(contains(s->error(), "baked with a physics step of 0.004167 s"));
    CHECK(flinch_world_destroy(world) == FLINCH_OK);
    CHECK(flinch_classifier_destroy(s->ctx, coarse) == FLINCH_OK);
  }

  TEST_CASE("one what-if context per (library, classifier) pair, kept while characters use it") {
    auto s = make_stage(without_character());
    // The same library bytes loaded twice are two libraries: each pairs with the classifier.
    flinch_library twin{};
    const std::vector<std::byte>& flib = default_flib();
    REQUIRE(flinch_library_load(s->ctx, flib.data(), flib.size(), &twin) == FLINCH_OK);
    const flinch_classifier tougher = load_classifier_bytes(*s, tougher_scoring_fcls());
    flinch_character_def def = s->character_def();
    def.classifier = tougher;
    def.anticipate = 0;
    flinch_character on_default{}, on_twin{}, second{};
    REQUIRE(flinch_character_create(s->world, &def, &on_default) == FLINCH_OK);
    def.library = twin;
    def.position[0] = 2.0f;
    REQUIRE_MESSAGE(flinch_character_create(s->world, &def, &on_twin) == FLINCH_OK, s->error());
    // The twin goes away with its character; the classifier's other pair keeps working.
    CHECK(flinch_character_destroy(s->world, on_twin) == FLINCH_OK);
    CHECK(flinch_library_destroy(s->ctx, twin) == FLINCH_OK);
    def.library = s->lib;
    def.position[0] = -2.0f;
    REQUIRE_MESSAGE(flinch_character_create(s->world, &def, &second) == FLINCH_OK, s->error());
    CHECK(flinch_classifier_destroy(s->ctx, tougher) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s->error(), "the classifier is used by 2 character(s)"));
    // Both remaining characters take the hit with the classifier's scoring.
    s->character = on_default;
    const std::vector<EventRecord> hit = head_throw(*s);
    REQUIRE(!hit.empty());
    CHECK(flinch_character_destroy(s->world, on_default) == FLINCH_OK);
    CHECK(flinch_character_destroy(s->world, second) == FLINCH_OK);
    CHECK(flinch_classifier_destroy(s->ctx, tougher) == FLINCH_OK);
  }

  TEST_CASE(
      "a pushable body knocked down lies until the host gets it up, then stands where it fell") {
    auto stage = make_stage(without_character());
    Stage& s = *stage;
    const flinch_classifier cls = load_classifier_bytes(
        s, default_fcls_with([](ResponseModel& m) { m.ragdoll.pushable = true; }));
    add_idler(s, cls);
    step_for(s, 0.3f);
    CHECK(flinch_character_get_up(s.world, s.character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "is not knocked down"));
    uint32_t chest = 0;
    while (s.skeleton.names[chest] != "chest") ++chest;
    const std::vector<flinch_transform> model = pose_of(s, FLINCH_POSE_MODEL);
    const float point[3] = {model[chest].translation[0], model[chest].translation[1],
                            model[chest].translation[2] + 0.12f};
    const float impulse[3] = {0.0f, 0.0f, -250.0f};  // no step catches 250 N s
    REQUIRE_MESSAGE(
        flinch_character_report_hit(s.world, s.character, chest, point, impulse) == FLINCH_OK,
        s.error());
    std::vector<EventRecord> events =
        step_for(s, 1.0f, 1.0f / 60.0f, until(FLINCH_EVENT_KNOCKED_DOWN));
    REQUIRE(until(FLINCH_EVENT_KNOCKED_DOWN)(events));
    const auto down = std::find_if(events.begin(), events.end(), [](const EventRecord& e) {
      return e.type == FLINCH_EVENT_KNOCKED_DOWN;
    });
    CHECK(down->segment_name == "chest");
    flinch_character_state state{};
    REQUIRE(flinch_character_get_state(s.world, s.character, &state) == FLINCH_OK);
    CHECK(state == FLINCH_CHARACTER_KNOCKED_DOWN);
    // It stays down: no contact report, no recovery, however long the host waits.
    events = step_for(s, 5.0f);
    for (const EventRecord& e : events) {
      CHECK(e.type != FLINCH_EVENT_CONTACT);
      CHECK(e.type != FLINCH_EVENT_RECOVERED);
    }
    REQUIRE(flinch_character_get_state(s.world, s.character, &state) == FLINCH_OK);
    CHECK(state == FLINCH_CHARACTER_KNOCKED_DOWN);
    const std::vector<flinch_transform> lying = pose_of(s, FLINCH_POSE_MODEL);
    CHECK(lying[0].translation[1] < 0.4f);  // the pelvis on the floor, in the character's frame
    flinch_transform before{};
    REQUIRE(flinch_character_get_placement(s.world, s.character, &before) == FLINCH_OK);
    REQUIRE_MESSAGE(flinch_character_get_up(s.world, s.character) == FLINCH_OK, s.error());
    events = step_for(s, 3.0f, 1.0f / 60.0f, until(FLINCH_EVENT_RECOVERED));
    CHECK(until(FLINCH_EVENT_RECOVERED)(events));
    // The response's contact came with the get-up; the character stands where it fell (pushed
    // back, -z), facing as before.
    flinch_transform after{};
    REQUIRE(flinch_character_get_placement(s.world, s.character, &after) == FLINCH_OK);
    CHECK(after.translation[2] < before.translation[2] - 0.3f);
    CHECK(after.rotation[3] == doctest::Approx(before.rotation[3]).epsilon(1e-4));
    REQUIRE(flinch_character_get_state(s.world, s.character, &state) == FLINCH_OK);
    CHECK(state == FLINCH_CHARACTER_IDLE);
    CHECK(pose_of(s, FLINCH_POSE_MODEL)[0].translation[1] > 0.8f);
  }
}

}  // namespace
}  // namespace flinch::capi_testing
