// SPDX-License-Identifier: MIT
// The clip format's errors: each names the file, the key index and the field.
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>

#include <string>

#include "editor_tools/lib/author/clip_source.h"
#include "tests/support/require_ok.h"

namespace flinch::tools {
namespace {

const char* const kFile = "clips/test_clip.json";

// A valid clip; `keys` replaces its key list and `extra` is spliced into the top-level object.
std::string clip_json(const std::string& keys, const std::string& extra = "") {
  return R"({
    "name": "test_clip",
    "tags": { "region": "head", "direction": "front", "intensity": "mild", "action": "duck" },
    "duration": 1.0, "apex_time": 0.4, "ends_at_stance": true, )" +
         extra + R"( "keys": [)" + keys + "]}";
}

const std::string kGoodKeys = R"(
    { "time": 0.2, "joints": { "spine": { "flex": 10 } } },
    { "time": 0.4, "pelvis": { "offset": [0, -0.1, null], "twist": 5 },
      "feet": { "left": "planted", "right": { "step_to": [-0.2, 0.0], "yaw": 5 } } },
    { "time": 0.6, "feet": { "left": { "lift": 0.2 } } })";

std::string error_of(const std::string& json) {
  auto r = parse_clip_source(json, kFile);
  REQUIRE_MESSAGE(!r.ok(), "expected an error for: " << json);
  return r.error().message;
}

void check_names(const std::string& message, const std::string& key, const std::string& field) {
  CAPTURE(message);
  CHECK(message.find(kFile) == 0);
  CHECK(message.find(key) != std::string::npos);
  CHECK(message.find(field) != std::string::npos);
}

}  // namespace

TEST_SUITE("author") {
  TEST_CASE("a valid clip parses with sparse channels and foot keys") {
    auto r = parse_clip_source(clip_json(kGoodKeys), kFile);
    REQUIRE_OK(r);
    const ClipSource& c = *r;
    CHECK(c.name == "test_clip");
    CHECK(c.tags.region == Region::kHead);
    CHECK(c.tags.apex_time == doctest::Approx(0.4f));
    REQUIRE(c.keys.size() == 3);
    const KeyedAngles& spine = c.keys[0].joints.at(Role::kSpine);
    CHECK(spine[static_cast<size_t>(AngleChannel::kFlex)] == doctest::Approx(10.0f));
    CHECK(!spine[static_cast<size_t>(AngleChannel::kTwist)].has_value());
    CHECK(c.keys[1].pelvis_offset[1] == doctest::Approx(-0.1f));
    CHECK(!c.keys[1].pelvis_offset[2].has_value());
    REQUIRE(c.keys[1].feet[1].has_value());
    CHECK(c.keys[1].feet[1]->kind == FootKeyKind::kStep);
    CHECK(c.keys[1].feet[1]->step_x == doctest::Approx(-0.2f));
    CHECK(c.keys[2].feet[0]->kind == FootKeyKind::kRaise);
    CHECK(c.mirror);
  }

  TEST_CASE("an unknown field names the key and the field") {
    check_names(error_of(clip_json(R"({ "time": 0.2 }, { "time": 0.5, "jionts": {} })")), "keys[1]",
                "jionts");
    check_names(error_of(clip_json(R"({ "time": 0.2 })", R"("tempo": 2,)")), "", "tempo");
    check_names(error_of(clip_json(R"({ "time": 0.2, "joints": { "spine": { "bend": 5 } } })")),
                "keys[0].joints.spine", "bend");
  }

  TEST_CASE("an unknown joint names the key and the joint") {
    const std::string m =
        error_of(clip_json(R"({ "time": 0.2 }, { "time": 0.3, "joints": { "elbow_l": {} } })"));
    check_names(m, "keys[1].joints", "elbow_l");
    CHECK(m.find("forearm_l") != std::string::npos);  // lists the real names
  }

  TEST_CASE("leg joints are refused: IK drives them") {
    check_names(error_of(clip_json(R"({ "time": 0.2, "joints": { "thigh_r": { "flex": 5 } } })")),
                "keys[0].joints.thigh_r", "IK");
  }

  TEST_CASE("key times must increase") {
    check_names(error_of(clip_json(R"({ "time": 0.3 }, { "time": 0.5 }, { "time": 0.5 })")),
                "keys[2].time", "increase");
    check_names(error_of(clip_json(R"({ "time": 0.3 }, { "time": 1.5 })")), "keys[1].time",
                "duration");
  }

  TEST_CASE("out-of-range values name the field and the range") {
    const std::string m =
        error_of(clip_json(R"({ "time": 0.2, "joints": { "head": { "twist": 200 } } })"));
    check_names(m, "keys[0].joints.head.twist", "[-180, 180]");
    check_names(error_of(clip_json(R"({ "time": 0.2, "pelvis": { "offset": [0, 3, 0] } })")),
                "keys[0].pelvis.offset[1]", "outside");
    check_names(error_of(clip_json(R"({ "time": 0.2, "feet": { "left": { "step_to": [0.1] } } })")),
                "keys[0].feet.left.step_to", "[x, z]");
    check_names(error_of(clip_json(R"({ "time": 0.2, "feet": { "left": "lifted" } })")),
                "keys[0].feet.left", "planted");
  }

  TEST_CASE("tags and the clip's header are checked") {
    std::string bad = clip_json(R"({ "time": 0.2 })");
    bad.replace(bad.find("\"head\""), 6, "\"hed\"");
    check_names(error_of(bad), "tags.region", "hed");
    std::string wrong_name = clip_json(R"({ "time": 0.2 })");
    wrong_name.replace(wrong_name.find("test_clip"), 9, "other");
    check_names(error_of(wrong_name), "name", "file name");
    std::string no_apex = clip_json(R"({ "time": 0.2 })");
    no_apex.replace(no_apex.find("\"apex_time\": 0.4,"), 17, "");
    check_names(error_of(no_apex), "", "apex_time");
  }

  TEST_CASE("broken JSON is reported with the file") {
    const std::string m = error_of("{ \"name\": ");
    CHECK(m.find(kFile) == 0);
    CHECK(m.find("JSON") != std::string::npos);
  }

  TEST_CASE("the idle keeps its feet planted and must loop") {
    const std::string idle =
        R"({ "name": "idle", "duration": 4, "loop": true, "keys": [ { "time": 1,
             "feet": { "left": { "lift": 0.1 } } } ] })";
    auto r = parse_clip_source(idle, "idle.json", true);
    REQUIRE(!r.ok());
    CHECK(r.error().message.find("keys[0].feet.left") != std::string::npos);
    auto ok = parse_clip_source(R"({ "name": "idle", "duration": 4, "loop": true,
                                     "keys": [ { "time": 1 } ] })",
                                "idle.json", true);
    REQUIRE_OK(ok);
    CHECK(ok->tags.is_idle);
    CHECK(!ok->mirror);
  }

  TEST_CASE("the stance is symmetric by construction") {
    auto s = parse_stance_source(R"({ "pelvis": { "knee_flex": 8 },
        "feet": { "width": 0.2, "forward": -0.02, "toe_out": 6 },
        "joints": { "upper_arm": { "side": -80 }, "neck": { "flex": 3 } } })",
                                 "stance.json");
    REQUIRE_OK(s);
    CHECK(s->joints[static_cast<size_t>(index_of(Role::kUpperArmL))].side == -80.0f);
    CHECK(s->joints[static_cast<size_t>(index_of(Role::kUpperArmR))].side == -80.0f);
    auto bad = parse_stance_source(R"({ "pelvis": { "knee_flex": 8 },
        "feet": { "width": 0.2, "forward": 0, "toe_out": 6 },
        "joints": { "upper_arm_l": { "side": -80 } } })",
                                   "stance.json");
    REQUIRE(!bad.ok());
    CHECK(bad.error().message.find("joints") != std::string::npos);
    CHECK(bad.error().message.find("upper_arm_l") != std::string::npos);
  }
}

}  // namespace flinch::tools
#endif
