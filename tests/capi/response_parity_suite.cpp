// SPDX-License-Identifier: MIT
// What a host sees through the C ABI is the bake's physics: a throw played through libflinch.so
// gives the contact (segment, impulse, damage) that simulate() gives for the scenario and the
// choice the character made. The ABI hides the character's decision, so the same throw is also
// played through the runtime's Scene linked into this test, for the Decision record whose
// scenario the what-if runs; the ABI's choice and contact must then match both. The Scene against
// the what-if alone is tests/response/response_parity_tests.cpp.
#include <doctest/doctest.h>
#include <flinch/flinch.h>

#include <optional>
#include <vector>

#include "capi/capi_fixture.h"
#include "tests/support/default_character.h"

namespace flinch::capi_testing {
namespace {

constexpr float kHostStep = 1.0f / 60.0f;
constexpr int kHostSteps = 4 * 60;

struct AbiOutcome {
  int clip = Candidate::kKeepIdling - 1;  ///< From the recognition event; below -1: none.
  std::optional<EventRecord> contact;     ///< The first one.
  int contacts = 0;
};

// One character at the origin in Flinch's axes, no reaction delay, the ball spawned as it is, the
// classifier's choice played as it is (no verification: it may switch after the choice).
AbiOutcome play_through_abi(const ThreatDef& ball, float idle_phase) {
  StageOptions options;
  options.world_tweak = [](flinch_world_def& w) { w.verify_budget_us = 0.0f; };
  options.tweak = [&](flinch_character_def& def) {
    def.reaction_delay = 0.0f;
    def.idle_phase = idle_phase;
  };
  const std::unique_ptr<Stage> stage = make_stage(options);
  flinch_threat_def def = flinch_default_threat_def();
  for (int i = 0; i < 3; ++i) {
    def.position[i] = ball.position[i];
    def.velocity[i] = ball.velocity[i];
  }
  def.mass = ball.mass;
  def.radius = ball.radius;
  def.restitution = ball.restitution;
  flinch_threat threat{};
  REQUIRE_MESSAGE(flinch_threat_spawn(stage->world, &def, &threat) == FLINCH_OK, stage->error());
  AbiOutcome out;
  for (const EventRecord& e : step_for(*stage, kHostSteps * kHostStep, kHostStep)) {
    if (e.type == FLINCH_EVENT_THREAT_RECOGNISED && out.clip < Candidate::kKeepIdling) {
      out.clip = e.clip_index;
    }
    if (e.type != FLINCH_EVENT_CONTACT) continue;
    if (!out.contact) out.contact = e;
    ++out.contacts;
  }
  return out;
}

// The same character and throw in the runtime's own Scene: the choice it made, as a Decision.
std::optional<Decision> decision_in_scene(const ThreatDef& ball, float idle_phase) {
  const testing::DefaultCharacter& c = testing::shared_default_character();
  Scene scene;
  ControllerDef def;
  def.reaction_delay_s = 0.0f;
  auto id = scene.add_character(c.assets(), def, Transform::identity(), idle_phase);
  REQUIRE(id.ok());
  REQUIRE(scene.spawn_threat(ball).ok());
  for (int step = 0; step < kHostSteps; ++step) {
    REQUIRE(scene.step(kHostStep).ok());
    if (auto d = scene.character(*id)->last_decision()) return d;
  }
  return std::nullopt;
}

TEST_SUITE("response parity") {
  TEST_CASE("a throw played through the C ABI is the what-if of the choice, bit for bit") {
    const testing::DefaultCharacter& c = testing::shared_default_character();
    constexpr int kThrows = 24;
    int contacts = 0, came_back = 0;
    for (int k = 0; k < kThrows; ++k) {
      CAPTURE(k);
      const ThreatDef ball = testing::seeded_throw(static_cast<uint64_t>(k) + 1);
      const float phase = 0.1f * static_cast<float>(k % 10);
      const AbiOutcome abi = play_through_abi(ball, phase);
      const std::optional<Decision> decision = decision_in_scene(ball, phase);
      REQUIRE(decision.has_value());
      CHECK(abi.clip == decision->candidate.clip);
      auto what_if = simulate(c.what_if, decision->scenario, decision->candidate);
      REQUIRE(what_if.ok());
      REQUIRE(what_if->contact == abi.contact.has_value());
      if (!what_if->contact) continue;
      ++contacts;
      CHECK(abi.contact->segment_index == what_if->contact_segment);
      if (abi.contacts > 1) {
        ++came_back;  // a second response the what-if does not play (see the Scene's test)
        continue;
      }
      Vec3 impulse = Vec3::Zero();
      for (const Vec3& j : what_if->ledger.impulse) impulse += j;
      CHECK(abi.contact->damage == what_if->damage);
      CHECK(abi.contact->impulse.x() == impulse.x());
      CHECK(abi.contact->impulse.y() == impulse.y());
      CHECK(abi.contact->impulse.z() == impulse.z());
    }
    MESSAGE(contacts << " of " << kThrows << " throws touched; " << came_back
                     << " came back after the response let go");
    CHECK(contacts >= kThrows / 2);
    CHECK(came_back <= kThrows / 12);  // docs/decisions.md, "One response path"
  }
}

}  // namespace
}  // namespace flinch::capi_testing
