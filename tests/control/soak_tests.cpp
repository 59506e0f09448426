// SPDX-License-Identifier: MIT
// Soak: 10 minutes of simulated time at 60 Hz, 20 characters, random throws at 15 of them (the
// other 5 stand far away and are never aimed at). Nothing may turn NaN, the feet of idling
// characters may not slide, those never thrown at may not move at all, and the heap may not grow.
// The sanitizer build runs the first minute only (FLINCH_SANITIZED_TESTS; it is ~20x slower); the
// release build runs all ten.
#include <doctest/doctest.h>
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "runtime/control/controller.h"
#include "tests/support/default_character.h"

namespace flinch {
namespace {

#if FLINCH_SANITIZED_TESTS
constexpr int kSoakSeconds = 60;
#else
constexpr int kSoakSeconds = 600;
#endif
constexpr int kCharacters = 20;
constexpr int kSpared = 5;  // characters 0..4 are never aimed at
constexpr float kFrame = 1.0f / 60.0f;

// The thrown-at characters stand 10 m apart; the spared ones 200 m away, out of reach of any stray
// ball (a stray ball hitting a spared character would make it step, rightly).
Vec3 home(int i) {
  const float spared = i < kSpared ? 200.0f : 0.0f;
  return Vec3(10.0f * static_cast<float>(i % 5), 0.0f, spared + 10.0f * static_cast<float>(i / 5));
}

struct Feet {
  Vec3 left = Vec3::Zero(), right = Vec3::Zero();
};

Feet feet_of(const Scene& scene, uint32_t id, const Skeleton& skeleton) {
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  local_to_model(skeleton, **scene.character_pose(id), model);
  const Transform placement = *scene.character_placement(id);
  return {placement.apply(model[index_of(Role::kFootL)].translation),
          placement.apply(model[index_of(Role::kFootR)].translation)};
}

ThreatDef random_throw(SplitMix64& rng, const Vec3& at) {
  const float azimuth = static_cast<float>(rng.uniform(0.0, 360.0));
  const float distance = static_cast<float>(rng.uniform(2.0, 6.0));
  const float height = static_cast<float>(rng.uniform(0.05, 1.95));
  const float speed = static_cast<float>(rng.uniform(5.0, 20.0));
  const float offset = rng.uniform(0.0, 1.0) < 0.15 ? static_cast<float>(rng.uniform(0.5, 1.2))
                                                    : static_cast<float>(rng.uniform(-0.3, 0.3));
  ThreatDef ball = testing::throw_at(at, azimuth, distance, height, distance / speed, offset);
  ball.mass = static_cast<float>(rng.uniform(0.2, 0.6));
  ball.radius = static_cast<float>(rng.uniform(0.06, 0.12));
  return ball;
}

TEST_CASE("soak: 20 characters, random throws: no NaN, feet stay put, memory flat") {
  static const std::unique_ptr<testing::DefaultCharacter> a = testing::load_default_character();
  const Skeleton& skeleton = a->library.skeleton();
  Scene scene;
  std::vector<uint32_t> ids;
  SplitMix64 rng(2026);
  for (int i = 0; i < kCharacters; ++i) {
    Transform placement = Transform::identity();
    placement.translation = home(i);
    placement.rotation =
        Quat(Eigen::AngleAxisf(static_cast<float>(rng.uniform(0.0, 6.28)), Vec3::UnitY()));
    ControllerDef def;
    def.seed = static_cast<uint64_t>(i + 1);
    def.selection_noise = 0.1f;
    def.failure_rate = 0.05f;
    ids.push_back(*scene.add_character(a->assets(), def, placement, 0.1f * static_cast<float>(i)));
  }
  std::vector<Feet> start;
  for (uint32_t id : ids) start.push_back(feet_of(scene, id, skeleton));
  std::vector<float> next_throw(kCharacters, 1.0f);

  const int frames = kSoakSeconds * 60;
  // The heap in use, sampled ten times. It moves by a Bullet world (~160 KB) whenever a character
  // starts or ends a response, so "flat" compares the highest sample of each half of the run.
  const int sample_every = frames / 10;
  std::vector<size_t> heap;
  bool finite = true;
  float spared_foot_wander = 0.0f;  // spared characters: furthest a foot got from its start
  float idle_foot_slide = 0.0f;     // every character, idling: fastest planted-foot motion
  float thrown_stance_wander = 0.0f;
  int contacts = 0, anticipations = 0, recoveries = 0;
  std::vector<Feet> previous = start;
  std::vector<ControllerState> previous_state(kCharacters, ControllerState::kIdle);
  for (int f = 0; f < frames; ++f) {
    const float now = static_cast<float>(f) * kFrame;
    for (int i = kSpared; i < kCharacters; ++i) {
      if (now < next_throw[static_cast<size_t>(i)]) continue;
      const Transform placement = *scene.character_placement(ids[static_cast<size_t>(i)]);
      const Vec3 at =
          placement.apply((**scene.character_pose(ids[static_cast<size_t>(i)])).root_translation);
      REQUIRE(scene.spawn_threat(random_throw(rng, Vec3(at.x(), 0.0f, at.z()))).ok());
      next_throw[static_cast<size_t>(i)] = now + static_cast<float>(rng.uniform(1.5, 3.5));
    }
    REQUIRE(scene.step(kFrame).ok());
    for (const SceneEvent& e : scene.take_events()) {
      contacts += e.type == SceneEvent::Type::kContact ? 1 : 0;
      anticipations += e.type == SceneEvent::Type::kAnticipationStarted ? 1 : 0;
      recoveries += e.type == SceneEvent::Type::kRecovered ? 1 : 0;
      finite = finite && std::isfinite(e.damage) && e.impulse.allFinite();
    }
    for (int i = 0; i < kCharacters; ++i) {
      const uint32_t id = ids[static_cast<size_t>(i)];
      const Pose& pose = **scene.character_pose(id);
      finite = finite && pose.root_translation.allFinite();
      for (const Quat& q : pose.rotations) finite = finite && q.coeffs().allFinite();
      const Feet feet = feet_of(scene, id, skeleton);
      const ControllerState state = *scene.character_state(id);
      const Feet& before = previous[static_cast<size_t>(i)];
      if (state == ControllerState::kIdle &&
          previous_state[static_cast<size_t>(i)] == ControllerState::kIdle) {
        const float slide =
            std::max((feet.left - before.left).norm(), (feet.right - before.right).norm()) / kFrame;
        idle_foot_slide = std::max(idle_foot_slide, slide);
      }
      if (i < kSpared) {
        const Feet& s = start[static_cast<size_t>(i)];
        spared_foot_wander = std::max(
            {spared_foot_wander, (feet.left - s.left).norm(), (feet.right - s.right).norm()});
      } else if (state == ControllerState::kIdle) {
        const Vec3 stance = 0.5f * (feet.left + feet.right);
        const Vec3 stance0 =
            0.5f * (start[static_cast<size_t>(i)].left + start[static_cast<size_t>(i)].right);
        thrown_stance_wander = std::max(thrown_stance_wander, (stance - stance0).norm());
      }
      previous[static_cast<size_t>(i)] = feet;
      previous_state[static_cast<size_t>(i)] = state;
    }
    if (f % sample_every == sample_every - 1) heap.push_back(mallinfo2().uordblks);
  }
  const size_t first_half = *std::max_element(heap.begin() + 1, heap.begin() + 5);
  const size_t second_half = *std::max_element(heap.begin() + 5, heap.end());
  MESSAGE(kSoakSeconds << " s: " << anticipations << " anticipations, " << contacts << " contacts, "
                       << recoveries << " recoveries; spared feet moved "
                       << spared_foot_wander * 1000.0f << " mm; fastest idle foot "
                       << idle_foot_slide * 1000.0f << " mm/s; thrown-at stances moved up to "
                       << thrown_stance_wander << " m; heap peak " << first_half
                       << " B in the first half, " << second_half << " B in the second; "
                       << scene.threat_count() << " threats in flight");
  CHECK(finite);
  CHECK(anticipations > kSoakSeconds);  // the throws were really acted on
  CHECK(contacts > 0);
  CHECK(spared_foot_wander < 0.005f);
  CHECK(idle_foot_slide < 0.05f);  // a planted idle foot: under 5 cm/s, frame to frame
  // Characters that were thrown at step while they dodge (a side step, a back step) and idle
  // where the step left them: their stance moves, within a few steps of home over the run.
  CHECK(thrown_stance_wander < 3.0f);
  // Memory flat: the second half of the run peaks no higher than the first, within 64 KB, while
  // thousands of throws come and go.
  CHECK(static_cast<double>(second_half) < static_cast<double>(first_half) + 64.0 * 1024.0);
  // Balls leave 10 s after the throw: about 6 throws a second are in the air at once.
  CHECK(scene.threat_count() < 100);
}

}  // namespace
}  // namespace flinch
