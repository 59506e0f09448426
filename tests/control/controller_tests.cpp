// SPDX-License-Identifier: MIT
// The anticipation controller in a scene, on the committed default library and classifier: what a
// game sees, without the C ABI around it (tests/capi drives the same through libflinch.so).
#include <doctest/doctest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "runtime/control/controller.h"
#include "runtime/control/scene.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/physics/ragdoll.h"
#include "tests/support/default_character.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

using testing::DefaultCharacter;
using testing::throw_at;

const DefaultCharacter& character_assets() { return testing::shared_default_character(); }

struct Run {
  std::vector<SceneEvent> events;
  std::vector<ControllerState> states;  // one per frame
  float contact_damage = 0.0f;
  int contacts = 0;
  int anticipations = 0;
  int recovered = 0;
  std::string first_clip;
  float max_pelvis_drop = 0.0f;
  bool finite = true;
};

// One character at the origin facing +Z; the balls are thrown at the given frames. The scene
// plays the classifier's choices as they are (verification has tests of its own).
Run run_scene(const std::vector<std::pair<int, ThreatDef>>& throws, float seconds,
              const ControllerDef& def = {}, float idle_phase = 0.3f) {
  const DefaultCharacter& a = character_assets();
  SceneDef classifier_only;
  classifier_only.verify_budget_us = 0.0f;
  Scene scene(classifier_only);
  auto id = scene.add_character(a.assets(), def, Transform::identity(), idle_phase);
  REQUIRE_OK(id);
  Run run;
  const int frames = static_cast<int>(std::lround(seconds * 60.0f));
  const float rest_pelvis = (*scene.character_pose(*id))->root_translation.y();
  for (int f = 0; f < frames; ++f) {
    for (const auto& [frame, ball] : throws) {
      if (frame == f) REQUIRE(scene.spawn_threat(ball).ok());
    }
    REQUIRE(scene.step(1.0f / 60.0f).ok());
    for (const SceneEvent& e : scene.take_events()) {
      run.events.push_back(e);
      if (e.type == SceneEvent::Type::kContact) {
        ++run.contacts;
        run.contact_damage += e.damage;
      } else if (e.type == SceneEvent::Type::kAnticipationStarted) {
        if (run.anticipations++ == 0) run.first_clip = std::string(a.library.clip(e.clip).name());
      } else if (e.type == SceneEvent::Type::kRecovered) {
        ++run.recovered;
      }
    }
    run.states.push_back(*scene.character_state(*id));
    const Pose& pose = **scene.character_pose(*id);
    for (const Quat& q : pose.rotations) run.finite = run.finite && q.coeffs().allFinite();
    run.finite = run.finite && pose.root_translation.allFinite();
    run.max_pelvis_drop = std::max(run.max_pelvis_drop, rest_pelvis - pose.root_translation.y());
  }
  return run;
}

ControllerDef reacting_only() {
  ControllerDef d;
  d.anticipate = false;
  return d;
}

TEST_CASE("controller: a ball at the head from the front makes the head get out of the way") {
  // 3 m away, 0.5 s of flight, at the middle of the head.
  const ThreatDef ball = throw_at(Vec3::Zero(), 0.0f, 3.0f, 1.62f, 0.5f);
  const Run anticipating = run_scene({{10, ball}}, 4.0f);
  const Run idling = run_scene({{10, ball}}, 4.0f, reacting_only());
  INFO("clip: " << anticipating.first_clip << ", damage " << anticipating.contact_damage
                << " against idling's " << idling.contact_damage);
  REQUIRE(anticipating.anticipations == 1);
  const Library& lib = character_assets().library;
  // A head clip, or a lean of the trunk that takes the head out of the ball's path (what the
  // classifier baked on the pushable body chooses here: lean_trunk_left_mild_mirror, no contact).
  const Region region = lib.clip(lib.find(anticipating.first_clip)).tags().region;
  CHECK((region == Region::kHead || region == Region::kTrunk));
  REQUIRE(idling.contacts == 1);  // keeping idling, the ball hits the head
  CHECK(anticipating.contact_damage < 0.5f * idling.contact_damage);
  CHECK(anticipating.recovered == 1);
  CHECK(anticipating.states.back() == ControllerState::kIdle);
  CHECK(anticipating.finite);
}

TEST_CASE("controller: head-high throws from the front, near and far, slow and fast") {
  // The classifier often prefers a sideways trunk lean, which takes the head out of the ball's
  // path entirely; what must hold over the grid is that anticipating hurts less than idling.
  int better = 0, total = 0;
  float damage = 0.0f, idle_damage = 0.0f;
  for (float distance : {3.0f, 5.0f, 7.0f}) {
    for (float flight : {0.35f, 0.5f, 0.7f, 0.9f}) {
      for (float height : {1.55f, 1.62f, 1.7f}) {
        const ThreatDef ball = throw_at(Vec3::Zero(), 0.0f, distance, height, flight);
        const Run a = run_scene({{10, ball}}, 3.0f);
        const Run i = run_scene({{10, ball}}, 3.0f, reacting_only());
        better += a.contact_damage < i.contact_damage ? 1 : 0;
        ++total;
        damage += a.contact_damage;
        idle_damage += i.contact_damage;
        CHECK(a.finite);
      }
    }
  }
  const float n = static_cast<float>(total);
  INFO(better << " of " << total << " throws hurt less; mean damage " << damage / n
              << " against idling's " << idle_damage / n);
  CHECK(better >= total * 3 / 4);
  CHECK(damage < 0.5f * idle_damage);
}

TEST_CASE("controller: a ball that will miss triggers nothing") {
  // Passing 1.2 m to the character's side at chest height.
  const ThreatDef ball = throw_at(Vec3::Zero(), 30.0f, 5.0f, 1.3f, 0.6f, 1.2f);
  const Run run = run_scene({{10, ball}}, 3.0f);
  CHECK(run.anticipations == 0);
  CHECK(run.contacts == 0);
  for (ControllerState s : run.states) CHECK(s == ControllerState::kIdle);
}

TEST_CASE("controller: two balls in quick succession are both handled") {
  const ThreatDef first = throw_at(Vec3::Zero(), 0.0f, 5.0f, 1.62f, 0.6f);
  const ThreatDef second = throw_at(Vec3::Zero(), 90.0f, 4.0f, 1.2f, 0.5f);
  const Run run = run_scene({{10, first}, {25, second}}, 5.0f);
  INFO("anticipations " << run.anticipations << ", contacts " << run.contacts);
  // Each ball is recognised and chosen for on its own (a clip, or keeping idle).
  std::set<uint32_t> recognised;
  for (const SceneEvent& e : run.events) {
    if (e.type == SceneEvent::Type::kThreatRecognised) recognised.insert(e.threat);
  }
  CHECK(recognised.size() == 2);
  CHECK(run.anticipations >= 1);
  CHECK(run.recovered >= 1);
  CHECK(run.states.back() == ControllerState::kIdle);
  CHECK(run.finite);
}

TEST_CASE("controller: a more urgent threat re-plans the anticipation") {
  // A slow ball at the neck from far away, then a fast one at the head from close by that
  // arrives first: the character turns to the second, then deals with the first if it can.
  // (The slow ball must be one the default classifier anticipates: for one at the face or the
  // crown, from 7 m over 1.3 s, it keeps idling, and nothing is re-planned.)
  const ThreatDef slow = throw_at(Vec3::Zero(), 0.0f, 7.0f, 1.45f, 1.3f);
  const ThreatDef fast = throw_at(Vec3::Zero(), 0.0f, 3.0f, 1.62f, 0.5f);  // a duck, from idle
  const Run run = run_scene({{10, slow}, {22, fast}}, 5.0f);
  std::vector<SceneEvent> started;
  for (const SceneEvent& e : run.events) {
    if (e.type == SceneEvent::Type::kAnticipationStarted) started.push_back(e);
  }
  REQUIRE(started.size() >= 2);
  // The first choice is for the slow ball, the second for the fast one, made before the slow
  // ball's impact (1.3 s after frame 10).
  CHECK(started[0].threat != started[1].threat);
  CHECK(started[1].time < 10.0f / 60.0f + 1.3f);
  // Once the fast one is over, the slow one is looked at again (a second choice for it).
  int slow_choices = 0;
  for (const SceneEvent& e : run.events) {
    slow_choices += e.type == SceneEvent::Type::kThreatRecognised && e.threat == started[0].threat;
  }
  CHECK(slow_choices == 2);
  CHECK(run.states.back() == ControllerState::kIdle);
  CHECK(run.finite);
}

TEST_CASE("controller: a hit reported by the host plays a physical response, then recovers") {
  const DefaultCharacter& a = character_assets();
  Scene scene;
  auto id = scene.add_character(a.assets(), {}, Transform::identity(), 0.0f);
  REQUIRE(id.ok());
  for (int f = 0; f < 30; ++f) REQUIRE(scene.step(1.0f / 60.0f).ok());
  const Vec3 chest = (*scene.character_pose(*id))->root_translation + Vec3(0.0f, 0.45f, 0.1f);
  REQUIRE(scene.report_hit(*id, Role::kChest, chest, Vec3(0.0f, 0.0f, -25.0f)).ok());
  REQUIRE(scene.step(1.0f / 60.0f).ok());
  CHECK(*scene.character_state(*id) == ControllerState::kRespond);
  bool contact = false, recovered = false, host_hit = false;
  for (int f = 0; f < 240; ++f) {
    for (const SceneEvent& e : scene.take_events()) {
      host_hit |= e.type == SceneEvent::Type::kHostHit;
      if (e.type == SceneEvent::Type::kContact) {
        contact = true;
        CHECK(e.segment == index_of(Segment::kChest));
        CHECK(e.impulse.norm() == doctest::Approx(25.0f).epsilon(0.01));
        CHECK(e.damage > 0.0f);
      }
      recovered |= e.type == SceneEvent::Type::kRecovered;
    }
    REQUIRE(scene.step(1.0f / 60.0f).ok());
  }
  CHECK(host_hit);
  CHECK(contact);
  CHECK(recovered);
  CHECK(*scene.character_state(*id) == ControllerState::kIdle);
  // A joint the body model does not carry goes to its nearest carried ancestor.
  CHECK(scene.report_hit(*id, Role::kToeL, chest, Vec3(1.0f, 0.0f, 0.0f)).ok());
  CHECK_FALSE(scene.report_hit(*id, Role::kChest, chest, Vec3(NAN, 0.0f, 0.0f)).ok());
}

TEST_CASE("controller: the remedies for super-human characters: failure and selection noise") {
  const ThreatDef ball = throw_at(Vec3::Zero(), 0.0f, 3.0f, 1.62f, 0.5f);
  ControllerDef always_fails;
  always_fails.failure_rate = 1.0f;
  const Run failed = run_scene({{10, ball}}, 3.0f, always_fails);
  CHECK(failed.anticipations == 0);
  CHECK(failed.contacts == 1);  // it still takes the hit physically
  // With full selection noise, the choices over many seeds are not all the classifier's.
  std::set<std::string> clips;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    ControllerDef noisy;
    noisy.selection_noise = 1.0f;
    noisy.seed = seed;
    const std::string clip = run_scene({{10, ball}}, 1.0f, noisy).first_clip;
    if (!clip.empty()) clips.insert(clip);  // keeping idle starts no clip
  }
  CHECK(clips.size() >= 3);
  // A longer reaction delay starts the anticipation later.
  ControllerDef slow;
  slow.reaction_delay_s = 0.25f;
  const Run quick = run_scene({{10, ball}}, 1.0f);
  const Run late = run_scene({{10, ball}}, 1.0f, slow);
  auto start_of = [](const Run& r) {
    for (const SceneEvent& e : r.events) {
      if (e.type == SceneEvent::Type::kThreatRecognised) return e.time;
    }
    return -1.0f;
  };
  CHECK(start_of(late) - start_of(quick) == doctest::Approx(0.25f - 0.08f).epsilon(0.1));
}

TEST_CASE("controller: the same throws give the same events") {
  const ThreatDef a = throw_at(Vec3::Zero(), 200.0f, 4.0f, 1.0f, 0.5f);
  const ThreatDef b = throw_at(Vec3::Zero(), 320.0f, 5.0f, 0.4f, 0.7f);
  ControllerDef def;
  def.selection_noise = 0.3f;
  def.failure_rate = 0.2f;
  const Run one = run_scene({{5, a}, {70, b}}, 4.0f, def);
  const Run two = run_scene({{5, a}, {70, b}}, 4.0f, def);
  REQUIRE(one.events.size() == two.events.size());
  for (size_t i = 0; i < one.events.size(); ++i) {
    CHECK(one.events[i].type == two.events[i].type);
    CHECK(one.events[i].time == two.events[i].time);
    CHECK(one.events[i].clip == two.events[i].clip);
    CHECK(one.events[i].damage == two.events[i].damage);
  }
}

TEST_CASE("controller: a ball rolled along the floor into the feet: a short response, then idle") {
  // Rolled along the floor at the left foot at 1.5 m/s.
  ThreatDef ball;
  ball.radius = 0.1f;
  ball.position = Vec3(0.1f, 0.1f, 1.5f);
  ball.velocity = Vec3(0.0f, 0.0f, -1.5f);
  const Run run = run_scene({{10, ball}}, 8.0f);
  CHECK(run.states.back() == ControllerState::kIdle);
  int responding = 0;
  for (ControllerState s : run.states) responding += s == ControllerState::kRespond ? 1 : 0;
  CHECK(responding < 120);  // at most a couple of seconds, never the whole run
  CHECK(run.finite);
}

// What a response looks like frame by frame: joint positions in the scene, whether it settles,
// and the widest joint gap of the ragdoll while settling.
struct ResponseTrace {
  std::vector<std::vector<Vec3>> joints;
  std::vector<bool> responding, settling;
  std::vector<SceneEvent> contacts;
  float settling_gap = 0.0f;
};

ResponseTrace trace_response(const ThreatDef& ball, const ControllerDef& def) {
  const DefaultCharacter& a = character_assets();
  Scene scene;
  const uint32_t id = *scene.add_character(a.assets(), def, Transform::identity(), 0.3f);
  std::vector<Transform> model(static_cast<size_t>(a.library.skeleton().joint_count()));
  ResponseTrace tr;
  for (int f = 0; f < 150; ++f) {
    if (f == 5) REQUIRE(scene.spawn_threat(ball).ok());
    REQUIRE(scene.step(1.0f / 60.0f).ok());
    for (const SceneEvent& e : scene.take_events()) {
      if (e.type == SceneEvent::Type::kContact) tr.contacts.push_back(e);
    }
    const CharacterController& c = *scene.character(id);
    local_to_model(a.library.skeleton(), c.pose(), model);
    std::vector<Vec3> at;
    for (const Transform& m : model) at.push_back(c.placement().apply(m.translation));
    tr.joints.push_back(std::move(at));
    tr.responding.push_back(c.responding());
    tr.settling.push_back(c.settling());
    if (c.settling()) {
      for (Segment s : all_segments())
        tr.settling_gap = std::max(tr.settling_gap, c.ragdoll()->joint_gap(s));
    }
  }
  return tr;
}

TEST_CASE("controller: a response settles on fewer solver iterations once no ball can reach") {
  // Settling changes nothing the bake saw (contacts, damage, when the response ends) and moves
  // the body by at most a few centimetres against the full solve, without opening its joints.
  struct Case {
    ThreatDef ball;
    bool anticipate;
  };
  std::vector<Case> cases;
  for (float azimuth : {0.0f, 120.0f, 240.0f}) {
    cases.push_back({throw_at(Vec3::Zero(), azimuth, 4.2f, 1.3f, 0.3f), false});
    cases.push_back({throw_at(Vec3::Zero(), azimuth, 5.4f, 1.62f, 0.6f), true});
  }
  int settling_frames = 0, responding_frames = 0;
  float worst_of_all = 0.0f;
  for (const Case& c : cases) {
    CAPTURE(c.ball.velocity);
    ControllerDef full;
    full.anticipate = c.anticipate;
    full.settle_solver_iterations = kSolverIterations;
    ControllerDef settled = full;
    settled.settle_solver_iterations = ControllerDef{}.settle_solver_iterations;
    REQUIRE(settled.settle_solver_iterations < kSolverIterations);
    const ResponseTrace a = trace_response(c.ball, full), b = trace_response(c.ball, settled);
    REQUIRE(a.contacts.size() == b.contacts.size());
    for (size_t i = 0; i < a.contacts.size(); ++i) {
      CHECK(a.contacts[i].time == b.contacts[i].time);
      CHECK(a.contacts[i].segment == b.contacts[i].segment);
      CHECK(a.contacts[i].damage == b.contacts[i].damage);
    }
    CHECK(a.responding == b.responding);  // the same frames respond: the same release
    float worst = 0.0f;
    for (size_t f = 0; f < a.joints.size(); ++f) {
      for (size_t j = 0; j < a.joints[f].size(); ++j) {
        worst = std::max(worst, (a.joints[f][j] - b.joints[f][j]).norm());
      }
      settling_frames += b.settling[f] ? 1 : 0;
      responding_frames += b.responding[f] ? 1 : 0;
    }
    CHECK(worst < 0.04f);
    worst_of_all = std::max(worst_of_all, worst);
    CHECK(b.settling_gap < std::max(a.settling_gap, 0.005f) + 0.005f);
  }
  // Most of a response is settling: that is where the saving is.
  CHECK(settling_frames > responding_frames / 2);
  // ...and settling really ran another solver: the bodies did not move bit for bit alike.
  CHECK(worst_of_all > 1e-4f);
  ControllerDef bad;
  bad.settle_solver_iterations = 0;
  const Status refused = bad.validate();
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("settle_solver_iterations") != std::string::npos);
}

TEST_CASE("scene: a held ball removed by the host leaves once the character lets go of it") {
  const DefaultCharacter& a = character_assets();
  Scene scene;
  const uint32_t id =
      *scene.add_character(a.assets(), reacting_only(), Transform::identity(), 0.3f);
  const auto ball = scene.spawn_threat(throw_at(Vec3::Zero(), 0.0f, 3.0f, 1.3f, 0.3f));
  REQUIRE_OK(ball);
  for (int f = 0; f < 60 && !scene.character(id)->responding(); ++f)
    REQUIRE(scene.step(1.0f / 60.0f).ok());
  REQUIRE(scene.character(id)->responding());
  CHECK_FALSE(scene.remove_threat(*ball).ok());  // held by the character's physics world
  REQUIRE(scene.remove_threat_when_free(*ball).ok());
  CHECK(scene.has_threat(*ball));
  for (int f = 0; f < 300 && scene.character(id)->responding(); ++f)
    REQUIRE(scene.step(1.0f / 60.0f).ok());
  REQUIRE_FALSE(scene.character(id)->responding());
  REQUIRE(scene.step(1.0f / 60.0f).ok());
  CHECK_FALSE(scene.has_threat(*ball));
}

TEST_CASE("scene: a classifier's working memory goes with the last character that uses it") {
  // Scratches are found by the classifier's address, which a destroyed classifier hands on.
  const DefaultCharacter& a = character_assets();
  Scene scene;
  const uint32_t first = *scene.add_character(a.assets(), {}, Transform::identity(), 0.0f);
  const uint32_t second = *scene.add_character(a.assets(), {}, Transform::identity(), 0.5f);
  CHECK(scene.classifier_scratch_count() == 1);  // made with the first character
  REQUIRE(scene.step(1.0f / 60.0f).ok());
  CHECK(scene.classifier_scratch_count() == 1);
  REQUIRE(scene.remove_character(first).ok());
  CHECK(scene.classifier_scratch_count() == 1);  // the second still uses it
  REQUIRE(scene.remove_character(second).ok());
  CHECK(scene.classifier_scratch_count() == 0);
}

TEST_CASE("scene: a character takes kinds of threat with their classifiers, and refuses misfits") {
  const DefaultCharacter& a = character_assets();
  auto rock_archive = load_classifier(testing::read_source_file("assets/rock.fcls"));
  REQUIRE_OK(rock_archive);
  const ResponseModel rock_model = rock_archive->response_model;
  auto rock = Classifier::build(rock_archive->def);
  REQUIRE_OK(rock);
  Scene scene;
  const uint32_t id = *scene.add_character(a.assets(), {}, Transform::identity(), 0.0f);
  constexpr uint32_t kRock = 2;
  CHECK_FALSE(scene.add_threat_kind(id, {0, &*rock, &rock_model}).ok());  // the default kind
  CHECK_FALSE(scene.add_threat_kind(id, {kRock, &*rock, nullptr}).ok());
  ResponseModel other_physics = rock_model;
  other_physics.timing.blend_time *= 2.0f;
  const Status refused = scene.add_threat_kind(id, {kRock, &*rock, &other_physics});
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("another timing") != std::string::npos);
  CHECK(scene.classifier_scratch_count() == 1);  // nothing changed
  REQUIRE_OK(scene.add_threat_kind(id, {kRock, &*rock, &rock_model}));
  CHECK_FALSE(scene.add_threat_kind(id, {kRock, &*rock, &rock_model}).ok());  // known already
  CHECK(scene.classifier_scratch_count() == 2);
  CHECK(scene.character(id)->uses(&*rock));
  REQUIRE_OK(scene.remove_character(id));
  CHECK(scene.classifier_scratch_count() == 0);
}

TEST_CASE("scene: stale ids, bad steps and bad threats are refused, naming them") {
  const DefaultCharacter& a = character_assets();
  Scene scene;
  auto id = scene.add_character(a.assets(), {}, Transform::identity());
  REQUIRE(id.ok());
  ThreatDef nan_ball;
  nan_ball.velocity = Vec3(NAN, 0.0f, 0.0f);
  CHECK_FALSE(scene.spawn_threat(nan_ball).ok());
  auto ball = scene.spawn_threat(throw_at(Vec3::Zero(), 0.0f, 20.0f, 1.0f, 2.0f));
  REQUIRE(ball.ok());
  REQUIRE(scene.remove_threat(*ball).ok());
  const Status stale = scene.remove_threat(*ball);
  REQUIRE_FALSE(stale.ok());
  CHECK(stale.error().message.find("no threat") != std::string::npos);
  // The slot is reused with a new generation: the old id still does not reach it.
  auto again = scene.spawn_threat(throw_at(Vec3::Zero(), 0.0f, 20.0f, 1.0f, 2.0f));
  REQUIRE(again.ok());
  CHECK(*again != *ball);
  CHECK_FALSE(scene.threat_state(*ball).ok());
  CHECK(scene.threat_state(*again).ok());
  CHECK_FALSE(scene.step(NAN).ok());
  CHECK_FALSE(scene.step(-1.0f).ok());
  CHECK_FALSE(scene.step(1.0f).ok());
  REQUIRE(scene.remove_character(*id).ok());
  CHECK_FALSE(scene.remove_character(*id).ok());
  CHECK_FALSE(scene.character_pose(*id).ok());
  ControllerDef bad;
  bad.reaction_delay_s = NAN;
  auto refused = scene.add_character(a.assets(), bad, Transform::identity());
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("reaction_delay_s") != std::string::npos);
}

}  // namespace
}  // namespace flinch
