// SPDX-License-Identifier: MIT
// Threats the host flies (issue 16): a ball whose state the host hands the scene every frame is
// recognised, anticipated and responded to as one of Flinch's own; a deflection re-plans; a ball
// whose contacts the host reports never joins Flinch's physics. tests/capi drives the same through
// libflinch.so.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "runtime/control/controller.h"
#include "tests/support/default_character.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

using testing::throw_at;

constexpr float kFrame = 1.0f / 60.0f;

enum class Flier { kFlinch, kHost };

// The host's side of a host-flown ball: its own flight, advanced by the physics steps the scene
// took, handed to the scene before every step. While Flinch's physics holds the ball (a contact)
// the host moves its body to the state Flinch reports, as an engine would.
struct HostBall {
  ThreatDef ball;
  void advance(int steps, float step) {
    BallFlight flight = BallFlight::of(ball);
    for (int k = 0; k < steps; ++k) flight.advance(step);
    ball = with_state(ball, flight);
  }
};

struct Played {
  std::vector<SceneEvent> events;
  std::vector<ControllerState> states;
};

// One character at the origin; `ball` thrown at frame 0, flown by `flier`. `deflect` (when set)
// replaces the host's ball velocity at frame `deflect_frame`.
Played play(const ThreatDef& ball, Flier flier, int frames, int deflect_frame = -1,
            const Vec3& deflected_velocity = Vec3::Zero(), ThreatFlight flight = {true, false}) {
  const testing::DefaultCharacter& a = testing::shared_default_character();
  Scene scene;
  auto character = scene.add_character(a.assets(), ControllerDef{}, Transform::identity(), 0.3f);
  REQUIRE_OK(character);
  auto threat =
      flier == Flier::kFlinch ? scene.spawn_threat(ball) : scene.spawn_threat(ball, flight);
  REQUIRE_OK(threat);
  HostBall host{ball};
  Played played;
  for (int f = 0; f < frames; ++f) {
    if (flier == Flier::kHost) {
      if (f == deflect_frame) host.ball.velocity = deflected_velocity;
      REQUIRE(scene.update_threat(*threat, host.ball.position, host.ball.velocity).ok());
    }
    const int64_t before = scene.step_count();
    REQUIRE(scene.step(kFrame).ok());
    if (flier == Flier::kHost) {
      host.advance(static_cast<int>(scene.step_count() - before), SceneDef{}.physics_step);
      const ThreatDef flinch_state = *scene.threat_state(*threat);
      if (flinch_state.position != host.ball.position ||
          flinch_state.velocity != host.ball.velocity) {
        host.ball = flinch_state;  // Flinch's contact physics moved the ball
      }
    }
    for (const SceneEvent& e : scene.take_events()) played.events.push_back(e);
    played.states.push_back(*scene.character_state(*character));
  }
  return played;
}

bool same_event(const SceneEvent& a, const SceneEvent& b) {
  return a.type == b.type && a.character == b.character && a.threat == b.threat &&
         a.time == b.time && a.clip == b.clip && a.segment == b.segment && a.point == b.point &&
         a.impulse == b.impulse && a.damage == b.damage;
}

int count(const Played& p, SceneEvent::Type type) {
  int n = 0;
  for (const SceneEvent& e : p.events) n += e.type == type ? 1 : 0;
  return n;
}

const SceneEvent* first(const Played& p, SceneEvent::Type type) {
  for (const SceneEvent& e : p.events) {
    if (e.type == type) return &e;
  }
  return nullptr;
}

TEST_SUITE("host_flown_threats") {
  // The pin of issue 16: flown the same way, the host's ball is Flinch's, to the bit: the same
  // choice, the same contact, the same damage, on throws at the head, the chest and the legs, from
  // the front and the side.
  TEST_CASE("a host-flown ball flown as Flinch flies it gives the same events, bit for bit") {
    const ThreatDef throws[] = {
        throw_at(Vec3::Zero(), 0.0f, 7.0f, 1.62f, 1.1f),   // head, from the front
        throw_at(Vec3::Zero(), 0.0f, 3.0f, 1.3f, 0.3f),    // chest, arriving at once
        throw_at(Vec3::Zero(), 60.0f, 6.0f, 0.5f, 0.8f),   // legs, from the left
        throw_at(Vec3::Zero(), -45.0f, 6.0f, 1.1f, 0.7f),  // belly, from the right
    };
    int contacts = 0, anticipations = 0;
    for (const ThreatDef& ball : throws) {
      const Played flinch = play(ball, Flier::kFlinch, 180);
      const Played host = play(ball, Flier::kHost, 180);
      REQUIRE(flinch.events.size() == host.events.size());
      for (size_t i = 0; i < flinch.events.size(); ++i) {
        CAPTURE(i);
        CHECK(same_event(flinch.events[i], host.events[i]));
      }
      CHECK(flinch.states == host.states);
      contacts += count(flinch, SceneEvent::Type::kContact);
      anticipations += count(flinch, SceneEvent::Type::kAnticipationStarted);
    }
    // The comparison covers choices and contacts, not only quiet throws.
    CHECK(anticipations >= 2);
    CHECK(contacts >= 2);
  }

  // A head ball the character is already ducking from is knocked aside before it arrives: the
  // character recognises it again on its new path (a miss), lets the anticipation go, and
  // nothing touches it.
  TEST_CASE("a deflected ball is recognised again, and a ball deflected away touches nothing") {
    const ThreatDef ball = throw_at(Vec3::Zero(), 0.0f, 7.0f, 1.62f, 1.1f);
    const Played straight = play(ball, Flier::kHost, 150);
    REQUIRE(first(straight, SceneEvent::Type::kAnticipationStarted) != nullptr);
    // At frame 45 (0.75 s, 0.35 s before the impact) the ball turns sideways, 2 m wide at the body.
    const int deflect_frame = 45;
    HostBall host{ball};
    host.advance(deflect_frame * 4, SceneDef{}.physics_step);
    const Vec3 away(6.0f, host.ball.velocity.y(), host.ball.velocity.z());
    const Played deflected = play(ball, Flier::kHost, 150, deflect_frame, away);
    const SceneEvent* started = first(deflected, SceneEvent::Type::kAnticipationStarted);
    REQUIRE(started != nullptr);
    CHECK(started->time < static_cast<float>(deflect_frame) * kFrame);  // it did react first
    CHECK(count(deflected, SceneEvent::Type::kContact) == 0);
    CHECK(count(deflected, SceneEvent::Type::kAnticipationStarted) == 1);
    // It goes back to the idle earlier than after the straight ball's anticipation.
    const SceneEvent* recovered_straight = first(straight, SceneEvent::Type::kRecovered);
    const SceneEvent* recovered = first(deflected, SceneEvent::Type::kRecovered);
    REQUIRE(recovered != nullptr);
    if (recovered_straight != nullptr) CHECK(recovered->time <= recovered_straight->time);
  }

  // A ball flying past the character, deflected at it: the character recognises it on its new
  // path and anticipates it.
  TEST_CASE("a ball deflected at the character is anticipated from its new path") {
    // 1.5 m to the character's left, head-high: a miss by far.
    const ThreatDef ball = throw_at(Vec3::Zero(), 0.0f, 8.0f, 1.62f, 1.3f, 1.5f);
    const Played missing = play(ball, Flier::kHost, 150);
    CHECK(first(missing, SceneEvent::Type::kAnticipationStarted) == nullptr);
    // At frame 30 the ball is turned toward the head, to arrive 0.7 s later.
    HostBall host{ball};
    host.advance(30 * 4, SceneDef{}.physics_step);
    const Vec3 target(0.0f, 1.62f, 0.0f);
    const float flight = 0.7f;
    Vec3 v = (target - host.ball.position) / flight;
    v.y() += 0.5f * 9.81f * flight;
    const Played deflected = play(ball, Flier::kHost, 150, 30, v);
    const SceneEvent* started = first(deflected, SceneEvent::Type::kAnticipationStarted);
    REQUIRE(started != nullptr);
    CHECK(started->time > 30.0f * kFrame);
  }

  // A ball whose contacts the host reports flies through the body as far as Flinch's physics is
  // concerned: the character anticipates it, but only the host's report makes it respond, and
  // the events then name the ball.
  TEST_CASE("a ball whose contacts the host reports joins no physics; the report names it") {
    const testing::DefaultCharacter& a = testing::shared_default_character();
    Scene scene;
    auto character = scene.add_character(a.assets(), ControllerDef{}, Transform::identity(), 0.3f);
    REQUIRE_OK(character);
    const ThreatDef ball = throw_at(Vec3::Zero(), 0.0f, 3.0f, 1.3f, 0.3f);
    auto threat = scene.spawn_threat(ball, ThreatFlight{true, true});
    REQUIRE_OK(threat);
    HostBall host{ball};
    std::vector<SceneEvent> events;
    bool responded_unasked = false;
    for (int f = 0; f < 30; ++f) {
      REQUIRE(scene.update_threat(*threat, host.ball.position, host.ball.velocity).ok());
      const int64_t before = scene.step_count();
      REQUIRE(scene.step(kFrame).ok());
      host.advance(static_cast<int>(scene.step_count() - before), SceneDef{}.physics_step);
      responded_unasked |= *scene.character_state(*character) == ControllerState::kRespond;
      CHECK(scene.character(*character)->ragdoll() == nullptr);
      for (const SceneEvent& e : scene.take_events()) events.push_back(e);
    }
    CHECK_FALSE(responded_unasked);
    // The host's physics says the ball hit the chest.
    const Vec3 impulse(0.0f, 0.0f, -2.0f);
    REQUIRE(
        scene.report_hit(*character, Role::kChest, Vec3(0.0f, 1.3f, 0.1f), impulse, *threat).ok());
    for (int f = 0; f < 90; ++f) {
      REQUIRE(scene.step(kFrame).ok());
      for (const SceneEvent& e : scene.take_events()) events.push_back(e);
    }
    int host_hits = 0, contacts = 0;
    for (const SceneEvent& e : events) {
      if (e.type == SceneEvent::Type::kHostHit) {
        ++host_hits;
        CHECK(e.threat == *threat);
      }
      if (e.type == SceneEvent::Type::kContact) {
        ++contacts;
        CHECK(e.threat == *threat);
        CHECK(e.damage > 0.0f);
      }
    }
    CHECK(host_hits == 1);
    CHECK(contacts == 1);
  }

  TEST_CASE("updates are refused for Flinch's own balls, unknown ids and non-finite states") {
    Scene scene;
    const ThreatDef ball = throw_at(Vec3::Zero(), 0.0f, 7.0f, 1.62f, 1.1f);
    auto own = scene.spawn_threat(ball);
    REQUIRE_OK(own);
    const Status refused = scene.update_threat(*own, ball.position, ball.velocity);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().message.find("flown by Flinch") != std::string::npos);
    auto hosted = scene.spawn_threat(ball, ThreatFlight{true, false});
    REQUIRE_OK(hosted);
    const Vec3 nan_position(0.0f, std::nanf(""), 0.0f);
    const Status nan = scene.update_threat(*hosted, nan_position, ball.velocity);
    REQUIRE_FALSE(nan.ok());
    CHECK(nan.error().message.find("finite") != std::string::npos);
    CHECK(scene.threat_state(*hosted)->position == ball.position);  // nothing changed
    REQUIRE(scene.remove_threat(*hosted).ok());
    const Status gone = scene.update_threat(*hosted, ball.position, ball.velocity);
    REQUIRE_FALSE(gone.ok());
    CHECK(gone.error().code == ErrorCode::kNotFound);
    // Contacts the host reports, on a ball Flinch flies: refused.
    CHECK_FALSE(scene.spawn_threat(ball, ThreatFlight{false, true}).ok());
  }

  TEST_CASE("a host-flown ball stays in the scene until the host removes it") {
    Scene scene;
    ThreatDef resting;
    resting.position = Vec3(20.0f, resting.radius, 0.0f);  // on the floor, still
    auto hosted = scene.spawn_threat(resting, ThreatFlight{true, false});
    auto own = scene.spawn_threat(resting);
    REQUIRE_OK(hosted);
    REQUIRE_OK(own);
    REQUIRE(scene.step(kFrame).ok());
    CHECK(scene.has_threat(*hosted));
    CHECK_FALSE(scene.has_threat(*own));  // Flinch retires its own ball at rest
  }
}

}  // namespace
}  // namespace flinch
