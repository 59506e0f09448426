// SPDX-License-Identifier: MIT
// The controller with the pushable body (RagdollDef::pushable): a response whose body steps ends
// where the step put it, even when its hold would have run out in mid-step.
#include <doctest/doctest.h>

#include <memory>

#include "runtime/control/scene.h"
#include "tests/support/default_character.h"
#include "tests/support/require_ok.h"

namespace flinch {

TEST_SUITE("control") {
  TEST_CASE("pushable body: a response in mid-step lands its step, and the character stays there") {
    const std::unique_ptr<testing::DefaultCharacter> c =
        testing::load_default_character(/*pushable=*/true);
    Scene scene{SceneDef{}};
    ControllerDef def;
    def.anticipate = false;
    def.response_hold_s = 0.05f;  // the hold would end 50 ms after the push: in mid-step
    auto id = scene.add_character(c->assets(), def, Transform::identity(), 0.0f);
    REQUIRE_OK(id);
    for (int f = 0; f < 20; ++f) REQUIRE_OK(scene.step(1.0f / 60.0f));
    // 80 N·s on the chest from the front: a step back (tests/response/stance_tests.cpp).
    REQUIRE_OK(scene.report_hit(*id, Role::kChest, Vec3(0.0f, 1.3f, 0.1f), Vec3(0, 0, -80.0f)));
    bool ended = false;
    for (int f = 0; f < 120 && !ended; ++f) {
      REQUIRE_OK(scene.step(1.0f / 60.0f));
      for (const SceneEvent& e : scene.events()) ended |= e.type == SceneEvent::Type::kContact;
      scene.clear_events();
    }
    REQUIRE(ended);
    // The placement moved back by half the step (the body between its feet), not left where the
    // push found it.
    const float moved = scene.character(*id)->placement().translation.z();
    CAPTURE(moved);
    CHECK(moved < -0.1f);
    CHECK(scene.character(*id)->placement().translation.y() == doctest::Approx(0.0f));
  }
}

}  // namespace flinch
