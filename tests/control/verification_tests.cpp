// SPDX-License-Identifier: MIT
// Verification at run time (issue 18): a character simulates the classifier's shortlist against
// the throw it faces, within the scene's budget, and plays the best; the budget is shared, kept,
// and its choices are the same every run; a stale verification is dropped.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "runtime/control/scene.h"
#include "runtime/response/what_if.h"
#include "runtime/selection/verification.h"
#include "tests/support/default_character.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

using testing::DefaultCharacter;

const DefaultCharacter& character_assets() { return testing::shared_default_character(); }

struct Played {
  std::optional<Decision> decision;
  std::vector<SceneEvent> events;
  std::vector<VerificationStats> frames;
};

// One character at the origin, no reaction delay, the throw `ball`, `frames` host frames at
// 60 Hz in a scene with `budget_us` of verification per frame.
Played play(const ThreatDef& ball, float idle_phase, float budget_us, int frames = 120,
            float reaction_delay_s = 0.0f) {
  SceneDef def;
  def.verify_budget_us = budget_us;
  Scene scene(def);
  ControllerDef controller;
  controller.reaction_delay_s = reaction_delay_s;
  auto id = scene.add_character(character_assets().assets(), controller, Transform::identity(),
                                idle_phase);
  REQUIRE_OK(id);
  REQUIRE_OK(scene.spawn_threat(ball));
  Played out;
  for (int f = 0; f < frames; ++f) {
    REQUIRE_OK(scene.step(1.0f / 60.0f));
    out.frames.push_back(scene.last_verification());
    for (const SceneEvent& e : scene.events()) out.events.push_back(e);
    scene.clear_events();
    // The first choice (a bounce may bring a second), as verification leaves it.
    const auto& d = scene.character(*id)->last_decision();
    if (d && (!out.decision || out.decision->step == d->step)) out.decision = d;
  }
  return out;
}

float damage_of(const Decision& d, const Candidate& c) {
  auto r = simulate(character_assets().what_if, d.scenario, c);
  REQUIRE_OK(r);
  return r->damage;
}

}  // namespace

TEST_SUITE("control") {
  TEST_CASE("verification: a better candidate of the shortlist replaces the classifier's choice") {
    int switched = 0, decided = 0;
    for (int k = 0; k < 30; ++k) {
      CAPTURE(k);
      const ThreatDef ball = testing::seeded_throw(static_cast<uint64_t>(k) + 100);
      // A budget that finishes the shortlist in the frame after the choice.
      const Played p = play(ball, 0.1f * static_cast<float>(k % 10), 100000.0f);
      if (!p.decision) continue;
      ++decided;
      const Decision& d = *p.decision;
      if (d.switched_step < 0) continue;
      ++switched;
      // It switched to a candidate the what-if of the choice's throw finds strictly better.
      CHECK(d.candidate.clip != d.classifier_choice.clip);
      CHECK(damage_of(d, d.candidate) < damage_of(d, d.classifier_choice));
      CHECK(d.switched_step >= d.step);
      // Every anticipation it starts names the target the recognition predicted.
      int recognised = -1;
      for (const SceneEvent& e : p.events) {
        if (e.type == SceneEvent::Type::kThreatRecognised) recognised = e.segment;
        if (e.type == SceneEvent::Type::kAnticipationStarted) {
          CHECK(e.segment >= 0);
          CHECK(e.segment == recognised);
        }
      }
    }
    MESSAGE(switched << " of " << decided << " choices were replaced by a verified candidate");
    CHECK(decided >= 25);
    CHECK(switched >= 2);  // the test is about switches, not only about verified choices
  }

  TEST_CASE("verification: budget 0 is the classifier alone, and nothing is simulated") {
    const ThreatDef ball = testing::seeded_throw(101);
    const Played off = play(ball, 0.2f, 0.0f);
    REQUIRE(off.decision.has_value());
    CHECK(off.decision->switched_step == -1);
    CHECK(off.decision->candidate.clip == off.decision->classifier_choice.clip);
    for (const VerificationStats& s : off.frames) CHECK(s.spent == 0);
  }

  TEST_CASE("verification: what-ifs in one reused scratch measure what simulate() measures") {
    // The controller keeps one synthesis scratch for all its verifications' what-ifs; whatever
    // the scratch synthesised before, each candidate's damage must be simulate()'s to the bit.
    const WhatIfContext& what_if = character_assets().what_if;
    const Library& lib = character_assets().library;
    SynthesisScratch shared(lib.skeleton().joint_count());
    int compared = 0;
    for (uint64_t seed : {121u, 122u, 123u}) {
      CAPTURE(seed);
      const Played p = play(testing::seeded_throw(seed), 0.4f, 0.0f);
      if (!p.decision) continue;
      std::vector<int32_t> shortlist{Candidate::kKeepIdling};
      for (int c = 0; c < lib.clip_count() && shortlist.size() < 6; c += 17) {
        if (!lib.clip(c).tags().is_idle) shortlist.push_back(c);
      }
      auto reused = Verification::start(what_if, p.decision->scenario, shortlist, &shared);
      auto fresh = Verification::start(what_if, p.decision->scenario, shortlist);
      REQUIRE_OK(reused);
      REQUIRE_OK(fresh);
      while (!reused->done()) reused->advance(1'000'000'000);
      while (!fresh->done()) fresh->advance(1'000'000'000);
      for (size_t i = 0; i < shortlist.size(); ++i) {
        const VerifiedCandidate& a = reused->candidates()[i];
        const VerifiedCandidate& b = fresh->candidates()[i];
        CHECK(a.simulated == b.simulated);
        CHECK(a.pruned == b.pruned);
        CHECK(a.damage == b.damage);
        if (!a.simulated) continue;
        ++compared;
        CHECK(a.damage == damage_of(*p.decision, a.candidate));
      }
    }
    CHECK(compared >= 6);
  }

  TEST_CASE("verification: the same throw and budget give the same choices and events") {
    for (uint64_t seed : {103u, 107u, 111u}) {
      const ThreatDef ball = testing::seeded_throw(seed);
      const Played a = play(ball, 0.3f, 600.0f);
      const Played b = play(ball, 0.3f, 600.0f);
      REQUIRE(a.events.size() == b.events.size());
      for (size_t i = 0; i < a.events.size(); ++i) {
        CHECK(a.events[i].type == b.events[i].type);
        CHECK(a.events[i].clip == b.events[i].clip);
        CHECK(a.events[i].time == b.events[i].time);
        CHECK(a.events[i].damage == b.events[i].damage);
      }
      for (size_t f = 0; f < a.frames.size(); ++f) CHECK(a.frames[f].spent == b.frames[f].spent);
    }
  }

  TEST_CASE("verification: 50 characters facing throws share the budget, the rest play on") {
    const float budget_us = 1000.0f;
    SceneDef def;
    def.verify_budget_us = budget_us;
    Scene scene(def);
    ControllerDef controller;
    controller.reaction_delay_s = 0.0f;
    std::vector<SlotId> ids;
    for (int k = 0; k < 50; ++k) {
      // A row of characters 3 m apart, each with a ball of its own from in front.
      const Vec3 at(3.0f * static_cast<float>(k), 0.0f, 0.0f);
      Transform placement = Transform::identity();
      placement.translation = at;
      auto id = scene.add_character(character_assets().assets(), controller, placement,
                                    0.05f * static_cast<float>(k));
      REQUIRE_OK(id);
      ids.push_back(*id);
      REQUIRE_OK(scene.spawn_threat(testing::throw_at(at, 0.0f, 7.0f, 1.2f, 1.0f)));
    }
    int most_waiting = 0;
    int64_t most_spent = 0;
    const int64_t budget = static_cast<int64_t>(budget_us) * 1000;
    for (int f = 0; f < 90; ++f) {
      REQUIRE_OK(scene.step(1.0f / 60.0f));
      const VerificationStats& s = scene.last_verification();
      CAPTURE(f);
      // The step's budget is the world's less what the last step overran; a step overruns by
      // at most one unit of work, and the next pays it back.
      CHECK(s.budget <= budget);
      CHECK(s.spent <= s.budget + WhatIfCost::kMaxOverrun);
      CHECK(s.served <= budget / Scene::kMinVerifyShare);
      most_waiting = std::max(most_waiting, s.waiting);
      most_spent = std::max(most_spent, s.spent);
      scene.clear_events();
    }
    CHECK(most_waiting >= 40);  // most waited: the budget serves 4 at a time
    CHECK(most_spent > budget / 2);
    // Every character chose and anticipated, verified or not.
    for (SlotId id : ids) CHECK(scene.character(id)->last_decision().has_value());
  }

  TEST_CASE("verification: a throw that changes course drops its stale verification") {
    SceneDef def;
    def.verify_budget_us = 300.0f;  // slow enough to be caught in the middle
    Scene scene(def);
    ControllerDef controller;
    controller.reaction_delay_s = 0.0f;
    auto id =
        scene.add_character(character_assets().assets(), controller, Transform::identity(), 0.0f);
    REQUIRE_OK(id);
    ThreatDef ball = testing::throw_at(Vec3::Zero(), 30.0f, 8.0f, 1.0f, 1.2f);
    ThreatFlight flight;
    flight.host_flown = true;
    auto threat = scene.spawn_threat(ball, flight);
    REQUIRE_OK(threat);
    bool verified_before = false, dropped = false;
    for (int f = 0; f < 40 && !dropped; ++f) {
      REQUIRE_OK(scene.step(1.0f / 60.0f));
      const CharacterController* c = scene.character(*id);
      if (c->verifying()) verified_before = true;
      if (verified_before && f == 6) {
        // The host's ball is deflected: its old throw is not the one coming any more.
        const ThreatDef now = scene.threat_state(*threat).value();
        REQUIRE_OK(scene.update_threat(*threat, now.position, Vec3(4.0f, 2.0f, 0.0f)));
        REQUIRE_OK(scene.step(1.0f / 60.0f));
        const Verification* v = scene.character(*id)->verification();
        // Dropped, or a new one for the new path (its scenario is the new throw's).
        dropped = v == nullptr || v->scenario().ball.velocity.x() > 3.0f;
      }
    }
    CHECK(verified_before);
    CHECK(dropped);
  }

  // The throws of issue 18 that the bake never saw (from 30 m at 60 m/s; it throws from 2-6 m
  // at 5-20 m/s) or the classifier misjudges (from 4 m at 8 m/s), at the head from every side,
  // with the default reaction delay: what the character takes with the classifier alone and
  // with the default budget.
  struct HeadThrows {
    int outside = 0;
    float alone = 0.0f, verified = 0.0f, idle = 0.0f;  // total damage
    int alone_head_hits = 0, verified_head_hits = 0;
    int verified_worse = 0;  // throws verification made worse than the classifier alone
  };
  HeadThrows throw_at_head(float distance, float flight) {
    HeadThrows h;
    for (int k = 0; k < 12; ++k) {
      const ThreatDef ball =
          testing::throw_at(Vec3::Zero(), 30.0f * static_cast<float>(k), distance, 1.62f, flight);
      float damage[2] = {0.0f, 0.0f};
      for (int verify = 0; verify < 2; ++verify) {
        const Played p = play(ball, 0.3f, verify ? SceneDef{}.verify_budget_us : 0.0f, 90,
                              ControllerDef{}.reaction_delay_s);
        REQUIRE(p.decision);
        h.outside += verify ? 0 : p.decision->outside_training;
        if (!verify) h.idle += damage_of(*p.decision, Candidate{});
        bool head_hit = false;
        for (const SceneEvent& e : p.events) {
          if (e.type != SceneEvent::Type::kContact) continue;
          damage[verify] += e.damage;
          head_hit = head_hit || e.segment == index_of(Segment::kHead);
        }
        (verify ? h.verified_head_hits : h.alone_head_hits) += head_hit;
      }
      h.alone += damage[0];
      h.verified += damage[1];
      h.verified_worse += damage[1] > damage[0] + 1e-4f;
    }
    MESSAGE("from " << distance << " m in " << flight << " s: damage idle " << h.idle
                    << ", classifier alone " << h.alone << " (" << h.alone_head_hits
                    << " head hits), verified " << h.verified << " (" << h.verified_head_hits
                    << ")");
    return h;
  }

  TEST_CASE("verification: a throw outside the bake's ranges is read as a trained one, verified") {
    const HeadThrows h = throw_at_head(30.0f, 0.5f);
    CHECK(h.outside == 12);
    // The classifier alone does no worse than keeping idle (never an arbitrary class), and the
    // verification of the throw as it is takes most of the rest off.
    CHECK(h.alone <= h.idle);
    CHECK(h.verified < 0.6f * h.alone);
    CHECK(h.verified_worse == 0);
  }

  TEST_CASE("verification: a throw the classifier misjudges is met by a verified candidate") {
    const HeadThrows h = throw_at_head(4.0f, 0.5f);
    CHECK(h.outside == 0);
    CHECK(h.alone_head_hits >= 8);
    CHECK(h.verified_head_hits <= h.alone_head_hits / 2);
    CHECK(h.verified < 0.5f * h.alone);
    CHECK(h.verified_worse == 0);
  }

  TEST_CASE("verification: a budget that is negative, not a number or absurd is refused") {
    for (float bad : {-1.0f, std::numeric_limits<float>::quiet_NaN(), 1e9f}) {
      SceneDef def;
      def.verify_budget_us = bad;
      const Status s = def.validate();
      REQUIRE_FALSE(s.ok());
      CHECK(s.error().message.find("verify_budget_us") != std::string::npos);
    }
    SceneDef fine;
    fine.verify_budget_us = 1000.0f;
    CHECK(fine.validate().ok());
  }
}

}  // namespace flinch
