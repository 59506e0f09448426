// SPDX-License-Identifier: MIT
// Kinds of threat through the C ABI: the committed rock classifier (assets/rock.fcls, baked from
// assets/bake/rock.json on the default library) beside the ball's. A character meets each kind
// with its own classifier and scores its hits with that kind's vulnerability; a kind it has no
// classifier for is not anticipated, says so, and still hits.
#include <cstring>
#include <string>
#include <vector>

#include "capi_fixture.h"
#include "runtime/io/classifier_archive.h"

using namespace flinch::capi_testing;

namespace {

constexpr float kDt = 1.0f / 60.0f;

const std::vector<std::byte>& rock_fcls() {
  static const std::vector<std::byte> bytes = flinch::testing::read_source_file("assets/rock.fcls");
  REQUIRE_MESSAGE(!bytes.empty(), "assets/rock.fcls is missing");
  return bytes;
}

flinch_classifier load_classifier_bytes(Stage& stage, const std::vector<std::byte>& bytes) {
  flinch_classifier cls{};
  REQUIRE_MESSAGE(flinch_classifier_load(stage.ctx, bytes.data(), bytes.size(), &cls) == FLINCH_OK,
                  stage.error());
  return cls;
}

// A rock as assets/bake/rock.json draws them: small, dense, dull.
ThrowSpec rock_throw(float height, float azimuth_deg) {
  ThrowSpec t;
  t.height = height;
  t.azimuth_deg = azimuth_deg;
  t.distance = 4.0f;
  t.flight_time = 0.45f;
  t.mass = 0.8f;
  t.radius = 0.04f;
  t.restitution = 0.2f;
  return t;
}

flinch_threat throw_of_kind(Stage& stage, const ThrowSpec& t, const char* kind) {
  const flinch_threat threat = throw_ball(stage, t);
  if (kind != nullptr) {
    REQUIRE_MESSAGE(flinch_threat_set_kind(stage.world, threat, kind) == FLINCH_OK, stage.error());
  }
  return threat;
}

const EventRecord* first_of(const std::vector<EventRecord>& events, flinch_event_type type) {
  for (const EventRecord& e : events) {
    if (e.type == type) return &e;
  }
  return nullptr;
}

// The events of one throw, until the character is back in its idle (or 3 s).
std::vector<EventRecord> events_of_throw(Stage& stage, const ThrowSpec& t, const char* kind) {
  throw_of_kind(stage, t, kind);
  return step_for(stage, 3.0f, kDt, until(FLINCH_EVENT_RECOVERED));
}

StageOptions without_character() {
  StageOptions o;
  o.with_character = false;
  return o;
}

StageOptions never_anticipating() {
  StageOptions o;
  o.tweak = [](flinch_character_def& d) { d.anticipate = 0; };
  return o;
}

}  // namespace

TEST_SUITE("threat kinds") {
  TEST_CASE("a classifier names the kind of threat it was baked for") {
    auto stage = make_stage(without_character());
    const flinch_classifier rock = load_classifier_bytes(*stage, rock_fcls());
    const char* kind = nullptr;
    REQUIRE(flinch_classifier_get_kind(stage->ctx, stage->cls, &kind) == FLINCH_OK);
    CHECK(std::string(kind) == "ball");
    REQUIRE(flinch_classifier_get_kind(stage->ctx, rock, &kind) == FLINCH_OK);
    CHECK(std::string(kind) == "rock");
    CHECK(flinch_classifier_get_kind(stage->ctx, rock, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(flinch_classifier_check_library(stage->ctx, rock, stage->lib) == FLINCH_OK);
    REQUIRE(flinch_classifier_destroy(stage->ctx, rock) == FLINCH_OK);
    CHECK(flinch_classifier_get_kind(stage->ctx, rock, &kind) == FLINCH_ERROR_INVALID_HANDLE);
  }

  TEST_CASE("a threat's kind is set, read back and checked") {
    auto stage = make_stage(without_character());
    const flinch_threat threat = throw_ball(*stage, rock_throw(1.6f, 0.0f));
    const char* kind = nullptr;
    REQUIRE(flinch_threat_get_kind(stage->world, threat, &kind) == FLINCH_OK);
    CHECK(std::string(kind).empty());  // the default kind
    REQUIRE(flinch_threat_set_kind(stage->world, threat, "rock") == FLINCH_OK);
    REQUIRE(flinch_threat_get_kind(stage->world, threat, &kind) == FLINCH_OK);
    CHECK(std::string(kind) == "rock");

    CHECK(flinch_threat_set_kind(stage->world, threat, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(flinch_threat_set_kind(stage->world, threat, "") == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(stage->error(), "empty"));
    CHECK(flinch_threat_set_kind(stage->world, threat, "ro ck") == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK_MESSAGE(contains(stage->error(), "byte 32 at 2"), stage->error());
    const std::string too_long(64, 'a');
    CHECK(flinch_threat_set_kind(stage->world, threat, too_long.c_str()) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(stage->error(), "longer than 63 bytes"));
    CHECK(flinch_threat_set_kind(stage->world, threat, std::string(63, 'a').c_str()) == FLINCH_OK);
    // A refused name changed nothing: the last good one stays.
    REQUIRE(flinch_threat_get_kind(stage->world, threat, &kind) == FLINCH_OK);
    CHECK(std::string(kind) == std::string(63, 'a'));
    CHECK(flinch_threat_get_kind(stage->world, threat, nullptr) == FLINCH_ERROR_NULL_POINTER);

    REQUIRE(flinch_threat_destroy(stage->world, threat) == FLINCH_OK);
    CHECK(flinch_threat_set_kind(stage->world, threat, "rock") == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_threat_get_kind(stage->world, threat, &kind) == FLINCH_ERROR_INVALID_HANDLE);
  }

  TEST_CASE("a world tells 64 kinds apart and refuses a 65th") {
    auto stage = make_stage(without_character());
    const flinch_threat threat = throw_ball(*stage, rock_throw(1.6f, 0.0f));
    for (int k = 0; k < 64; ++k) {
      const std::string name = "kind_" + std::to_string(k);
      REQUIRE_MESSAGE(flinch_threat_set_kind(stage->world, threat, name.c_str()) == FLINCH_OK,
                      stage->error());
    }
    CHECK(flinch_threat_set_kind(stage->world, threat, "kind_64") == FLINCH_ERROR_OUT_OF_MEMORY);
    CHECK(contains(stage->error(), "64 kinds"));
    CHECK(flinch_threat_set_kind(stage->world, threat, "kind_7") == FLINCH_OK);  // known names
  }

  TEST_CASE("a kind without a classifier is not anticipated, says so, and still hits") {
    auto stage = make_stage();
    const std::vector<EventRecord> events = events_of_throw(*stage, rock_throw(1.6f, 0.0f), "rock");
    const EventRecord* unknown = first_of(events, FLINCH_EVENT_THREAT_KIND_UNKNOWN);
    REQUIRE(unknown != nullptr);
    CHECK(unknown->clip_index == -1);
    CHECK(unknown->segment_name == "head");
    CHECK(first_of(events, FLINCH_EVENT_THREAT_RECOGNISED) == nullptr);
    CHECK(first_of(events, FLINCH_EVENT_ANTICIPATION_STARTED) == nullptr);
    const EventRecord* contact = first_of(events, FLINCH_EVENT_CONTACT);
    REQUIRE(contact != nullptr);
    CHECK(contact->segment_name == "head");
    CHECK(contact->damage > 0.0f);

    // The same throw of the default kind is the def classifier's: recognised and anticipated.
    auto other = make_stage();
    const std::vector<EventRecord> as_default =
        events_of_throw(*other, rock_throw(1.6f, 0.0f), nullptr);
    CHECK(first_of(as_default, FLINCH_EVENT_THREAT_KIND_UNKNOWN) == nullptr);
    REQUIRE(first_of(as_default, FLINCH_EVENT_THREAT_RECOGNISED) != nullptr);
    CHECK(first_of(as_default, FLINCH_EVENT_ANTICIPATION_STARTED) != nullptr);
  }

  TEST_CASE("the def classifier's own kind, named, is met as the default kind") {
    auto named = make_stage();
    auto unnamed = make_stage();
    for (const float azimuth : {0.0f, 60.0f, -90.0f}) {
      const ThrowSpec t = rock_throw(1.5f, azimuth);
      const std::vector<EventRecord> a = events_of_throw(*named, t, "ball");
      const std::vector<EventRecord> b = events_of_throw(*unnamed, t, nullptr);
      const EventRecord* ra = first_of(a, FLINCH_EVENT_THREAT_RECOGNISED);
      const EventRecord* rb = first_of(b, FLINCH_EVENT_THREAT_RECOGNISED);
      REQUIRE(ra != nullptr);
      REQUIRE(rb != nullptr);
      CHECK(ra->clip_index == rb->clip_index);
    }
  }

  TEST_CASE("each kind is met with its own classifier, whichever the def names") {
    // Character A: the ball's classifier in its def, the rock's added. Character B: the other
    // way round. Both meet rocks with the rock's and balls with the ball's, so their choices
    // agree throw by throw; and on some throws the two kinds' choices differ.
    auto a = make_stage();
    const flinch_classifier a_rock = load_classifier_bytes(*a, rock_fcls());
    REQUIRE_MESSAGE(flinch_character_add_classifier(a->world, a->character, a_rock) == FLINCH_OK,
                    a->error());
    auto b_stage = make_stage(without_character());
    Stage& b = *b_stage;
    const flinch_classifier b_rock = load_classifier_bytes(b, rock_fcls());
    flinch_character_def def = b.character_def();
    def.classifier = b_rock;
    REQUIRE_MESSAGE(flinch_character_create(b.world, &def, &b.character) == FLINCH_OK, b.error());
    REQUIRE_MESSAGE(flinch_character_add_classifier(b.world, b.character, b.cls) == FLINCH_OK,
                    b.error());

    int differ = 0, throws = 0;
    for (const float height : {0.3f, 1.0f, 1.6f}) {
      for (const float azimuth : {0.0f, 45.0f, 90.0f, 180.0f, -60.0f}) {
        const ThrowSpec t = rock_throw(height, azimuth);
        int rock_clip = -2, ball_clip = -2;
        for (const char* kind : {"rock", "ball"}) {
          const std::vector<EventRecord> ea = events_of_throw(*a, t, kind);
          const std::vector<EventRecord> eb = events_of_throw(b, t, kind);
          const EventRecord* ra = first_of(ea, FLINCH_EVENT_THREAT_RECOGNISED);
          const EventRecord* rb = first_of(eb, FLINCH_EVENT_THREAT_RECOGNISED);
          REQUIRE_MESSAGE(ra != nullptr, kind << " at " << height << " m from " << azimuth);
          REQUIRE(rb != nullptr);
          CHECK_MESSAGE(ra->clip_index == rb->clip_index, kind << " at " << height << " m from "
                                                               << azimuth << ": " << ra->clip_name
                                                               << " against " << rb->clip_name);
          (std::strcmp(kind, "rock") == 0 ? rock_clip : ball_clip) = ra->clip_index;
        }
        ++throws;
        differ += rock_clip != ball_clip ? 1 : 0;
      }
    }
    MESSAGE("the rock's and the ball's choices differ on " << differ << " of " << throws
                                                           << " throws");
    CHECK(differ >= 3);
  }

  TEST_CASE("a hit scores its damage with the vulnerability of its kind") {
    // Characters that never anticipate take the same rock on the head: the physics is the same,
    // and the rock's table weighs the head 3.0 where the ball's weighs it 1.0.
    auto known = make_stage(never_anticipating());
    const flinch_classifier rock = load_classifier_bytes(*known, rock_fcls());
    REQUIRE(flinch_character_add_classifier(known->world, known->character, rock) == FLINCH_OK);
    auto unknown = make_stage(never_anticipating());
    const ThrowSpec t = rock_throw(1.62f, 0.0f);
    const std::vector<EventRecord> rock_events = events_of_throw(*known, t, "rock");
    const std::vector<EventRecord> unknown_events = events_of_throw(*unknown, t, "rock");
    const EventRecord* as_rock = first_of(rock_events, FLINCH_EVENT_CONTACT);
    const EventRecord* as_unknown = first_of(unknown_events, FLINCH_EVENT_CONTACT);
    REQUIRE(as_rock != nullptr);
    REQUIRE(as_unknown != nullptr);
    CHECK(as_rock->segment_name == "head");
    CHECK(as_rock->impulse.isApprox(as_unknown->impulse, 1e-5f));
    const float ratio = as_rock->damage / as_unknown->damage;
    MESSAGE("damage as a rock " << as_rock->damage << ", by the ball's table "
                                << as_unknown->damage);
    CHECK(ratio > 2.0f);
    CHECK(ratio < 3.5f);
  }

  TEST_CASE("adding a classifier refuses what does not fit and changes nothing") {
    auto stage = make_stage();
    const flinch_classifier rock = load_classifier_bytes(*stage, rock_fcls());
    // The def's own kind.
    CHECK(flinch_character_add_classifier(stage->world, stage->character, stage->cls) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK_MESSAGE(contains(stage->error(), "of kind 'ball'"), stage->error());
    CHECK(contains(stage->error(), "for this kind already"));
    REQUIRE(flinch_character_add_classifier(stage->world, stage->character, rock) == FLINCH_OK);
    CHECK(flinch_character_add_classifier(stage->world, stage->character, rock) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(stage->error(), "of kind 'rock'"));
    CHECK(contains(stage->error(), "for this kind already"));
    CHECK(flinch_character_add_classifier(stage->world, stage->character, flinch_classifier{}) ==
          FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_character_add_classifier(stage->world, flinch_character{}, rock) ==
          FLINCH_ERROR_INVALID_HANDLE);

    // Another physics: the rock's archive with a stronger root hold, renamed.
    auto archive = flinch::load_classifier(rock_fcls());
    REQUIRE_OK(archive);
    archive->response_model.ragdoll.root_force *= 2.0f;
    archive->response_model.vulnerability.threat_type = "bottle";
    const std::vector<std::byte> bottle_bytes = flinch::save_classifier(*archive);
    const flinch_classifier bottle = load_classifier_bytes(*stage, bottle_bytes);
    CHECK(flinch_character_add_classifier(stage->world, stage->character, bottle) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK_MESSAGE(contains(stage->error(), "another ragdoll"), stage->error());
    // Still a bottle-less character: a bottle is a kind it does not know.
    const std::vector<EventRecord> events =
        events_of_throw(*stage, rock_throw(1.6f, 0.0f), "bottle");
    CHECK(first_of(events, FLINCH_EVENT_THREAT_KIND_UNKNOWN) != nullptr);

    // A classifier a character uses for a kind is held alive by it.
    CHECK(flinch_classifier_destroy(stage->ctx, rock) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(stage->error(), "used by 1 character"));
    REQUIRE(flinch_character_destroy(stage->world, stage->character) == FLINCH_OK);
    CHECK(flinch_classifier_destroy(stage->ctx, rock) == FLINCH_OK);
    CHECK(flinch_classifier_destroy(stage->ctx, bottle) == FLINCH_OK);
  }

  TEST_CASE("a refused classifier leaves the world's kinds as they were") {
    auto stage = make_stage();  // its character knows 'ball'
    auto archive = flinch::load_classifier(rock_fcls());
    REQUIRE_OK(archive);
    archive->response_model.ragdoll.root_force *= 2.0f;
    archive->response_model.vulnerability.threat_type = "bottle";
    const flinch_classifier bottle =
        load_classifier_bytes(*stage, flinch::save_classifier(*archive));
    REQUIRE(flinch_character_add_classifier(stage->world, stage->character, bottle) ==
            FLINCH_ERROR_INVALID_ARGUMENT);
    // 'ball' and 63 more fill the world: the refused 'bottle' took no place among them.
    const flinch_threat threat = throw_ball(*stage, rock_throw(1.6f, 0.0f));
    for (int k = 0; k < 63; ++k) {
      const std::string name = "kind_" + std::to_string(k);
      REQUIRE_MESSAGE(flinch_threat_set_kind(stage->world, threat, name.c_str()) == FLINCH_OK,
                      stage->error());
    }
    CHECK(flinch_threat_set_kind(stage->world, threat, "bottle") == FLINCH_ERROR_OUT_OF_MEMORY);
    CHECK(flinch_threat_set_kind(stage->world, threat, "ball") == FLINCH_OK);
  }
}
