// SPDX-License-Identifier: MIT
// The bake's physics and the game's are one: a throw played through the Scene gives the same
// contact as simulate() of the scenario the character chose on, with the candidate it chose. If
// the two paths drift apart (a constant copied, a step counted differently, a ragdoll started one
// step late), the classifier would be trained on one physics and the game would play another;
// this test is what says so.
#include <doctest/doctest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "runtime/control/scene.h"
#include "runtime/response/what_if.h"
#include "tests/support/default_character.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

using testing::DefaultCharacter;
using testing::throw_at;

const DefaultCharacter& character_assets() { return testing::shared_default_character(); }

struct GameOutcome {
  std::optional<Decision> decision;
  std::optional<SceneEvent> contact;  ///< The first response's.
  int responses = 0;                  ///< Responses that ended with a contact.
  bool knocked_down = false;          ///< The hit felled the body; the host got it up.
};

// One character at the origin (the playback frame is the model frame), no reaction delay: the
// choice is made at the first host step, and the response plays out unless something intervenes.
// `verify_budget_us` 0: the classifier's choice plays as it is.
GameOutcome play(const ThreatDef& ball, float idle_phase, float verify_budget_us = 0.0f,
                 float reaction_delay = 0.0f) {
  const DefaultCharacter& c = character_assets();
  SceneDef scene_def;
  scene_def.verify_budget_us = verify_budget_us;
  Scene scene(scene_def);
  ControllerDef def;
  def.reaction_delay_s = reaction_delay;
  auto id = scene.add_character(c.assets(), def, Transform::identity(), idle_phase);
  REQUIRE_OK(id);
  REQUIRE_OK(scene.spawn_threat(ball));
  GameOutcome out;
  for (int frame = 0; frame < 4 * 60; ++frame) {
    REQUIRE_OK(scene.step(1.0f / 60.0f));
    for (const SceneEvent& e : scene.events()) {
      // A felled body reports its contact once the host gets it up, as a game would at once.
      if (e.type == SceneEvent::Type::kKnockedDown) out.knocked_down = true;
      if (e.type != SceneEvent::Type::kContact) continue;
      if (!out.contact) out.contact = e;
      ++out.responses;
    }
    scene.clear_events();
    if (out.knocked_down && !out.contact) REQUIRE_OK(scene.get_up(*id));
    // The first choice, as verification leaves it.
    const auto& d = scene.character(*id)->last_decision();
    if (d && (!out.decision || out.decision->step == d->step)) out.decision = d;
  }
  return out;
}

Vec3 total(const ImpulseLedger& ledger) {
  Vec3 sum = Vec3::Zero();
  for (const Vec3& j : ledger.impulse) sum += j;
  return sum;
}

TEST_SUITE("response parity") {
  TEST_CASE("a throw played through the scene is the what-if of the choice, bit for bit") {
    const DefaultCharacter& c = character_assets();
    const int throws = 36;
    int contacts = 0, anticipated = 0, came_back = 0;
    for (int k = 0; k < throws; ++k) {
      CAPTURE(k);
      const ThreatDef ball = testing::seeded_throw(static_cast<uint64_t>(k) + 1);
      const GameOutcome game = play(ball, 0.1f * static_cast<float>(k % 10));
      REQUIRE(game.decision.has_value());
      const Decision& d = *game.decision;
      auto what_if = simulate(c.what_if, d.scenario, d.candidate);
      REQUIRE_OK(what_if);
      anticipated += d.candidate.clip != Candidate::kKeepIdling ? 1 : 0;
      REQUIRE(what_if->contact == game.contact.has_value());
      if (!what_if->contact) continue;
      ++contacts;
      const SceneEvent& e = *game.contact;
      CHECK(e.segment == what_if->contact_segment);
      if (game.responses > 1) {
        // The ball came back after the game's response had let go: the game answers it with a
        // second response, the what-if (which holds on while the ball can reach the motion) with
        // the same one. The first touch agrees; the totals cannot.
        ++came_back;
        continue;
      }
      CHECK(e.damage == what_if->damage);
      const Vec3 impulse = total(what_if->ledger);
      CHECK(e.impulse.x() == impulse.x());
      CHECK(e.impulse.y() == impulse.y());
      CHECK(e.impulse.z() == impulse.z());
      // The contact time: the what-if's is from the choice, the game's is scene time.
      const float decided_at = static_cast<float>(static_cast<double>(d.step) / 240.0);
      CHECK(e.time - decided_at == doctest::Approx(what_if->contact_time).epsilon(1e-4));
    }
    MESSAGE(contacts << " of " << throws << " throws touched, " << anticipated
                     << " were anticipated with a clip, " << came_back
                     << " came back after the response let go");
    CHECK(came_back <= throws / 12);  // docs/decisions.md, "One response path": 1 of 36
    CHECK(contacts >= throws / 2);    // the comparison is not about misses alone
    CHECK(anticipated >= throws / 4);
  }

  TEST_CASE("a choice verified during the reaction delay is the what-if of what plays") {
    // Verification foresees the choice at recognition and simulates the shortlist while the
    // character waits out its reaction delay: what it picks plays from the choice on, so the
    // game is still the what-if of the choice, bit for bit, verified or not.
    const DefaultCharacter& c = character_assets();
    int verified = 0, replaced = 0, compared = 0;
    for (int k = 0; k < 48; ++k) {
      CAPTURE(k);
      const GameOutcome game =
          play(testing::seeded_throw(static_cast<uint64_t>(k) + 1),
               0.1f * static_cast<float>(k % 10), 1000.0f, ControllerDef{}.reaction_delay_s);
      REQUIRE(game.decision.has_value());
      const Decision& d = *game.decision;
      if (d.switched_step > d.step) continue;  // switched later: the motion changed mid-way
      verified += d.switched_step == d.step ? 1 : 0;
      replaced += d.candidate.clip != d.classifier_choice.clip ? 1 : 0;
      auto what_if = simulate(c.what_if, d.scenario, d.candidate);
      REQUIRE_OK(what_if);
      REQUIRE(what_if->contact == game.contact.has_value());
      if (!what_if->contact || game.responses > 1) continue;
      ++compared;
      CHECK(game.contact->damage == what_if->damage);
      CHECK(game.contact->segment == what_if->contact_segment);
    }
    MESSAGE(replaced << " of 48 choices were replaced at the choice by a verified candidate; "
                     << compared << " contacts compared");
    CHECK(replaced >= 2);
    CHECK(verified == replaced);
    CHECK(compared >= 8);
  }

  TEST_CASE("a what-if with another response model disagrees with the game: the test can fail") {
    // The same throws, judged by a what-if whose physics starts at the last moment instead of the
    // game's lead: some throw's damage must differ, else the parity above would pass on any
    // physics.
    const DefaultCharacter& c = character_assets();
    ResponseModel late = c.what_if.model;
    late.lead_time = 0.0f;
    auto other = make_what_if_context(c.library, c.body, late);
    REQUIRE_OK(other);
    int differ = 0;
    for (int k = 0; k < 12; ++k) {
      const GameOutcome game = play(testing::seeded_throw(static_cast<uint64_t>(k) + 1), 0.0f);
      if (!game.decision || !game.contact) continue;
      auto what_if = simulate(*other, game.decision->scenario, game.decision->candidate);
      REQUIRE_OK(what_if);
      differ += what_if->damage != game.contact->damage ? 1 : 0;
    }
    CHECK(differ > 0);
  }
}

}  // namespace
}  // namespace flinch
