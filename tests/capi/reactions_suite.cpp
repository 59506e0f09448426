// SPDX-License-Identifier: MIT
// Hit reactions through the C ABI (API 0.7): a character given the reactions library
// (assets/reactions.flib) with flinch_character_set_reactions plays one of its clips once a hit
// is over, names it in a FLINCH_EVENT_REACTION, and holds the library while it uses it.
#include <doctest/doctest.h>
#include <flinch/flinch.h>

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "capi/capi_fixture.h"
#include "support/default_library.h"

namespace flinch::capi_testing {
namespace {

const std::vector<std::byte>& reactions_flib() {
  static const std::vector<std::byte> bytes =
      flinch::testing::read_source_file("assets/reactions.flib");
  REQUIRE_MESSAGE(!bytes.empty(), "assets/reactions.flib is missing");
  return bytes;
}

TEST_SUITE("capi hit reactions") {
  TEST_CASE(
      "the C ABI plays a hit reaction from the reactions library, names it, and holds the "
      "library while used") {
    StageOptions options;
    options.tweak = [](flinch_character_def& def) { def.anticipate = 0; };  // it takes the hit
    auto stage = make_stage(options);
    Stage& s = *stage;
    flinch_library reactions{};
    const std::vector<std::byte>& bytes = reactions_flib();
    REQUIRE_MESSAGE(flinch_library_load(s.ctx, bytes.data(), bytes.size(), &reactions) == FLINCH_OK,
                    s.error());
    REQUIRE_MESSAGE(flinch_character_set_reactions(s.world, s.character, reactions) == FLINCH_OK,
                    s.error());
    // In use: the library cannot go.
    CHECK(flinch_library_destroy(s.ctx, reactions) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "flinch_library_destroy: the library is used by 1 character(s)"));

    step_for(s, 0.3f);
    uint32_t head = 0;
    while (head < s.skeleton.joint_count() && s.skeleton.names[head] != "head") ++head;
    REQUIRE(head < s.skeleton.joint_count());
    const std::vector<flinch_transform> model = pose_of(s, FLINCH_POSE_MODEL);
    // 3 N·s from the front (the character faces +Z): the ball pushes it back, -Z.
    const float point[3] = {model[head].translation[0], model[head].translation[1],
                            model[head].translation[2] + 0.1f};
    const float impulse[3] = {0.0f, 0.0f, -3.0f};
    REQUIRE_MESSAGE(
        flinch_character_report_hit(s.world, s.character, head, point, impulse) == FLINCH_OK,
        s.error());
    const std::vector<EventRecord> events =
        step_for(s, 1.0f, 1.0f / 60.0f, until(FLINCH_EVENT_REACTION));
    const auto reaction = std::find_if(events.begin(), events.end(), [](const EventRecord& e) {
      return e.type == FLINCH_EVENT_REACTION;
    });
    REQUIRE_MESSAGE(reaction != events.end(), "no FLINCH_EVENT_REACTION within 1 s of the hit");
    CHECK(reaction->character.index == s.character.index);
    CHECK(reaction->character.generation == s.character.generation);
    CHECK(reaction->threat.generation == 0);  // a reported hit names no threat
    CHECK(reaction->clip_name.rfind("recoil_head", 0) == 0);
    CHECK(reaction->segment_name == "head");
    // The clip is the reactions library's, by index and name.
    uint32_t clip_count = 0;
    REQUIRE(flinch_library_clip_count(s.ctx, reactions, &clip_count) == FLINCH_OK);
    REQUIRE(reaction->clip_index >= 0);
    REQUIRE(static_cast<uint32_t>(reaction->clip_index) < clip_count);
    char name[128];
    size_t length = 0;
    REQUIRE(flinch_library_clip_name(s.ctx, reactions, static_cast<uint32_t>(reaction->clip_index),
                                     name, sizeof name, &length) == FLINCH_OK);
    CHECK(reaction->clip_name == std::string(name, length));
    MESSAGE("a hit on the head from the front played ", reaction->clip_name);

    // A stale handle is refused; the null handle removes the reactions.
    const flinch_library stale{reactions.index, reactions.generation + 1};
    CHECK(flinch_character_set_reactions(s.world, s.character, stale) ==
          FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "reactions"));
    CHECK(flinch_character_set_reactions(s.world, s.character, flinch_library{}) == FLINCH_OK);
    REQUIRE(flinch_character_set_reactions(s.world, s.character, reactions) == FLINCH_OK);
    // Once its character is gone, the library can be destroyed.
    CHECK(flinch_library_destroy(s.ctx, reactions) == FLINCH_ERROR_INVALID_ARGUMENT);
    REQUIRE(flinch_character_destroy(s.world, s.character) == FLINCH_OK);
    CHECK(flinch_library_destroy(s.ctx, reactions) == FLINCH_OK);
    CHECK(flinch_character_set_reactions(s.world, s.character, flinch_library{}) ==
          FLINCH_ERROR_INVALID_HANDLE);
  }
}

}  // namespace
}  // namespace flinch::capi_testing
