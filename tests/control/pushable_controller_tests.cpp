// SPDX-License-Identifier: MIT
// The controller with the pushable body (RagdollDef::pushable): a response whose body steps ends
// where the step put it, even when its hold would have run out in mid-step.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "runtime/control/scene.h"
#include "tests/support/default_character.h"
#include "tests/support/default_library.h"
#include "tests/support/require_ok.h"

#if FLINCH_HAVE_TOOLS
#include <filesystem>

#include "editor_tools/lib/render/filmstrip.h"
#endif

namespace flinch {

TEST_SUITE("control") {
  TEST_CASE("pushable body: a response in mid-step lands its step, and the character stays there") {
    const std::unique_ptr<testing::DefaultCharacter> c = testing::load_default_character();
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

  TEST_CASE("pushable body: after a caught push the feet step back into the idle, not slide") {
    const std::unique_ptr<testing::DefaultCharacter> c = testing::load_default_character();
    const Skeleton& skeleton = c->library.skeleton();
    Scene scene{SceneDef{}};
    ControllerDef def;
    def.anticipate = false;
    auto id = scene.add_character(c->assets(), def, Transform::identity(), 0.0f);
    REQUIRE_OK(id);
    std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
    auto feet = [&] {
      local_to_model(skeleton, scene.character(*id)->pose(), model);
      const Transform& placement = scene.character(*id)->placement();
      return std::array<Vec3, 2>{
          placement.apply(model[static_cast<size_t>(index_of(Role::kFootL))].translation),
          placement.apply(model[static_cast<size_t>(index_of(Role::kFootR))].translation)};
    };
    for (int f = 0; f < 20; ++f) REQUIRE_OK(scene.step(1.0f / 60.0f));
    const float ground = std::min(feet()[0].y(), feet()[1].y());
    // 80 N·s on the chest from the front: a step back (tests/response/stance_tests.cpp).
    REQUIRE_OK(scene.report_hit(*id, Role::kChest, Vec3(0.0f, 1.3f, 0.1f), Vec3(0, 0, -80.0f)));
    bool ended = false, recovered = false;
    std::array<float, 2> slide{0.0f, 0.0f};
    std::array<Vec3, 2> last = feet();
    std::vector<Pose> strip;
    std::vector<float> strip_times;
    for (int f = 0; f < 240 && !recovered; ++f) {
      REQUIRE_OK(scene.step(1.0f / 60.0f));
      for (const SceneEvent& e : scene.events()) {
        ended |= e.type == SceneEvent::Type::kContact;
        recovered |= e.type == SceneEvent::Type::kRecovered;
      }
      scene.clear_events();
      const std::array<Vec3, 2> now = feet();
      for (size_t side = 0; side < 2; ++side) {
        // A foot on the floor (its ankle within 1 cm of its height at rest, neither rising nor
        // setting down: a step's lift-off and landing move it low too) that moves slides.
        const bool down = now[side].y() <= ground + 0.01f && last[side].y() <= ground + 0.01f &&
                          std::abs(now[side].y() - last[side].y()) < 0.001f;
        Vec3 moved = now[side] - last[side];
        moved.y() = 0.0f;
        if (ended && down) slide[side] += moved.norm();
      }
      last = now;
      // The shown pose in the scene, for the filmstrip.
      Pose shown = scene.character(*id)->pose();
      const Transform& placement = scene.character(*id)->placement();
      shown.root_translation = placement.apply(shown.root_translation);
      shown.rotations[0] = placement.rotation * shown.rotations[0];
      strip.push_back(shown);
      strip_times.push_back(static_cast<float>(f + 1) / 60.0f);
    }
#if FLINCH_HAVE_TOOLS
    const std::filesystem::path dir = std::filesystem::path(FLINCH_BINARY_DIR) / "stance";
    std::filesystem::create_directories(dir);
    tools::FilmstripStyle style;
    style.frame_count = 12;
    style.title = "pushable character: an 80 N s chest push from the front, caught by a step";
    style.subtitle =
        "the response ends where the step put the feet; the return steps into the idle";
    REQUIRE_OK(tools::render_pose_filmstrip(skeleton, strip, strip_times, style,
                                            dir / "push_back_80Ns_return.png"));
#endif
    REQUIRE(ended);
    CHECK(recovered);
    MESSAGE("after the response: feet slid " << 1000.0f * slide[0] << " and " << 1000.0f * slide[1]
                                             << " mm on the floor");
    CHECK(slide[0] <= 0.02f);
    CHECK(slide[1] <= 0.02f);
  }

  TEST_CASE("pushable body: a body lying down lets go of a ball that bounced off it") {
    const std::unique_ptr<testing::DefaultCharacter> c = testing::load_default_character();
    Scene scene{SceneDef{}};
    ControllerDef def;
    def.anticipate = false;
    auto id = scene.add_character(c->assets(), def, Transform::identity(), 0.0f);
    REQUIRE_OK(id);
    for (int f = 0; f < 20; ++f) REQUIRE_OK(scene.step(1.0f / 60.0f));
    // 250 N·s on the chest fells the body (tests/response/stance_tests.cpp).
    REQUIRE_OK(scene.report_hit(*id, Role::kChest, Vec3(0.0f, 1.3f, 0.1f), Vec3(0, 0, -250.0f)));
    for (int f = 0; f < 90; ++f) REQUIRE_OK(scene.step(1.0f / 60.0f));
    REQUIRE(scene.character(*id)->knocked_down());
    // A ball dropped onto the body lying on the floor behind where it stood.
    const Vec3 pelvis = scene.character(*id)->pelvis_in_scene();
    ThreatDef ball;
    ball.position = Vec3(pelvis.x(), 2.0f, pelvis.z());
    ball.velocity = Vec3(0.0f, -4.0f, 0.0f);
    REQUIRE_OK(scene.spawn_threat(ball));
    // The scene retires a free ball 10 s after its throw at the latest; a held one never.
    for (int f = 0; f < 12 * 60; ++f) REQUIRE_OK(scene.step(1.0f / 60.0f));
    CHECK(scene.character(*id)->knocked_down());  // the host never got it up
    CHECK(scene.threat_count() == 0);
  }

  TEST_CASE("pushable body: a push caught by a step plays its reaction and comes back to idle") {
    const std::unique_ptr<testing::DefaultCharacter> c = testing::load_default_character();
    const Library reactions = testing::load_reactions_library();
    Scene scene{SceneDef{}};
    ControllerDef def;
    def.anticipate = false;
    auto id = scene.add_character(c->assets(), def, Transform::identity(), 0.0f);
    REQUIRE_OK(id);
    REQUIRE_OK(scene.set_reactions(*id, &reactions));
    for (int f = 0; f < 20; ++f) REQUIRE_OK(scene.step(1.0f / 60.0f));
    REQUIRE_OK(scene.report_hit(*id, Role::kChest, Vec3(0.0f, 1.3f, 0.1f), Vec3(0, 0, -80.0f)));
    bool reacted = false, ended = false, recovered = false;
    for (int f = 0; f < 6 * 60 && !recovered; ++f) {
      REQUIRE_OK(scene.step(1.0f / 60.0f));
      for (const SceneEvent& e : scene.take_events()) {
        reacted |= e.type == SceneEvent::Type::kReaction;
        ended |= e.type == SceneEvent::Type::kContact;
        recovered |= e.type == SceneEvent::Type::kRecovered;
      }
    }
    CHECK(reacted);
    CHECK(ended);
    CHECK(recovered);
    CHECK(*scene.character_state(*id) == ControllerState::kIdle);
  }

  // The default character anticipates balls from four sides at the head and the chest, light and
  // heavy, with its reactions on: hit or not, stepping or not, it comes back to its idle.
  TEST_CASE("pushable body: anticipating characters hit with reactions on come back to idle") {
    const std::unique_ptr<testing::DefaultCharacter> c = testing::load_default_character();
    const Library reactions = testing::load_reactions_library();
    for (float azimuth : {0.0f, 90.0f, -90.0f, 180.0f}) {
      for (float height : {1.62f, 1.3f}) {
        for (float mass : {0.45f, 2.0f}) {
          CAPTURE(azimuth);
          CAPTURE(height);
          CAPTURE(mass);
          Scene scene{SceneDef{}};
          auto id = scene.add_character(c->assets(), ControllerDef{}, Transform::identity(), 0.0f);
          REQUIRE_OK(id);
          REQUIRE_OK(scene.set_reactions(*id, &reactions));
          ThreatDef ball = testing::throw_at(Vec3::Zero(), azimuth, 5.0f, height, 5.0f / 9.0f);
          ball.mass = mass;
          for (int f = 0; f < 10; ++f) REQUIRE_OK(scene.step(1.0f / 60.0f));
          REQUIRE_OK(scene.spawn_threat(ball));
          bool recovered = false;
          int contacts = 0;
          for (int f = 0; f < 6 * 60 && !recovered; ++f) {
            REQUIRE_OK(scene.step(1.0f / 60.0f));
            for (const SceneEvent& e : scene.take_events()) {
              contacts += e.type == SceneEvent::Type::kContact ? 1 : 0;
              recovered |= e.type == SceneEvent::Type::kRecovered;
              if (e.type == SceneEvent::Type::kKnockedDown) REQUIRE_OK(scene.get_up(*id));
            }
          }
          CHECK(contacts <= 1);
          CHECK(recovered);
        }
      }
    }
  }
}

}  // namespace flinch
