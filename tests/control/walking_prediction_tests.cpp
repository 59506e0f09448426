// SPDX-License-Identifier: MIT
// Prediction for a walking character: 200 seeded throws at a character the host walks with a CMU
// mocap walk cycle (1.24 m/s, sized and retargeted as the C ABI does), each
// aimed where the walk takes the character. The character recognises and predicts as always, but
// never anticipates (failure_rate 1), so it walks on into the ball and the real first contact can
// be set beside the prediction made at the choice: its time, and its region. (60 throws under the
// sanitizers.)
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "common/walk_cycle.h"
#include "runtime/anim/joint_aliases.h"
#include "runtime/anim/retarget.h"
#include "runtime/body/sized_body.h"
#include "runtime/control/host_motion.h"
#include "runtime/core/random.h"
#include "runtime/selection/features.h"
#include "tests/support/default_character.h"

namespace flinch {
namespace {

constexpr float kFrame = 1.0f / 60.0f;
constexpr float kWalkBefore = 2.0f;  // [s]

Transform transform(const sample_files::Rigid& r) {
  return {Quat(r.rotation.w, r.rotation.x, r.rotation.y, r.rotation.z).normalized(),
          Vec3(r.translation.x, r.translation.y, r.translation.z)};
}

// The host's animation, retargeted onto the character's canonical skeleton as
// flinch_character_set_base_pose does, and the character sized to the take's skeleton as
// flinch_character_create does: the walk's model-space pose, the retargeter, the root raised by
// the ground offset.
struct WalkingHost {
  sample_files::MocapClip take;
  sample_files::WalkCycle walk;
  std::optional<Retargeter> retargeter;
  std::optional<SizedBody> sized;
  WhatIfContext what_if;
  CharacterAssets assets;
  float ground_offset = 0.0f;
  std::vector<Transform> model;
  std::vector<sample_files::Rigid> local;

  explicit WalkingHost(const testing::DefaultCharacter& c) {
    std::string error;
    REQUIRE_MESSAGE(sample_files::read_bvh_file(FLINCH_TEST_DATA_DIR
                                                "/mocap/cmu_131_01_start_walk_stop_3dsmax.bvh",
                                                0.056444f, take, error),
                    error);
    REQUIRE(walk.cut(take, 4.3f, 6.2f));
    SourceSkeleton skeleton;
    skeleton.names = take.skeleton.names;
    skeleton.parents.assign(take.skeleton.parents.begin(), take.skeleton.parents.end());
    for (size_t j = 0; j < skeleton.names.size(); ++j) {
      const Transform l = transform(take.skeleton.bind_local[j]);
      const int p = skeleton.parents[j];
      skeleton.rest_global.push_back(p < 0 ? l : skeleton.rest_global[static_cast<size_t>(p)] * l);
    }
    auto built = Retargeter::build(skeleton, detect_role_map(skeleton));
    REQUIRE_MESSAGE(built.ok(), built.error().message);
    retargeter.emplace(std::move(built).value());
    auto body = size_body_for_host(c.library, retargeter->canonical_offsets(),
                                   offsets_through_retargeter(c.library.skeleton()));
    REQUIRE_MESSAGE(body.ok(), body.error().message);
    REQUIRE(body->has_value());  // CMU's proportions are not the library's
    sized.emplace(std::move(**body));
    auto context = make_what_if_context(sized->library, sized->body, c.what_if.model);
    REQUIRE(context.ok());
    what_if = std::move(context).value();
    what_if.size_scale = sized->size_scale;
    assets = {&sized->library, &sized->body, &c.classifier, &what_if};
    ground_offset = rest_ground_offset(sized->library.skeleton(), sized->body, *retargeter);
    model.resize(skeleton.names.size());
  }

  // The walk at `t`: the placement it moves the character to (straight on from the origin) and
  // the canonical pose in that placement's frame.
  void at(float t, Transform& placement, Pose& canonical) {
    sample_files::Rigid p;
    walk.sample(t, 0.0f, p, local);
    placement = transform(p);
    for (size_t j = 0; j < local.size(); ++j) {
      const int parent = take.skeleton.parents[j];
      const Transform l = transform(local[j]);
      model[j] = parent < 0 ? l : model[static_cast<size_t>(parent)] * l;
    }
    retargeter->retarget(model, canonical);
    canonical.root_translation.y() += ground_offset;
  }
};

struct Outcome {
  bool recognised = false, hit = false;
  float predicted_time = 0.0f, contact_time = 0.0f;
  Region predicted = Region::kNone, touched = Region::kNone;
  // The region a sweep against the walk as it really goes on touches (-1: none): what a
  // perfect foresight of the host's motion would predict.
  int hindsight_segment = -1;
  // How far the body's root was from the walk's at the step of the first contact. [Units: m]
  float root_off_walk = 0.0f;
};

// The segment a sweep of `ball` (thrown at walk time `t0`) against the walk as it goes on
// touches first, -1 for none.
int hindsight_contact(WalkingHost& host, const ThreatDef& ball, float t0) {
  const Skeleton& skeleton = host.sized->library.skeleton();
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  PlacedCapsules capsules;
  Transform placement;
  Pose pose(kRoleCount);
  constexpr float kStep = 1.0f / 240.0f;
  const ThreatPrediction p =
      predict_threat_moving(ball, 1.6f, kStep, [&](int k) -> const PlacedCapsules& {
        host.at(t0 + static_cast<float>(k) * kStep, placement, pose);
        local_to_model(skeleton, pose, model);
        for (Transform& m : model) m = placement * m;
        capsules = place_capsules(host.sized->body, model);
        return capsules;
      });
  return p.will_hit ? index_of(p.target) : -1;
}

// One throw at the walking character, kWalkBefore s after it set off `start` s into the walk, from
// `azimuth` round its heading at `height`, `speed` m/s, aimed where the walk takes it.
Outcome throw_at_walker(WalkingHost& host, float start, float azimuth_deg, float height,
                        float speed) {
  Scene scene;
  ControllerDef def;
  def.failure_rate = 1.0f;  // recognise and predict, never anticipate: it walks on
  Transform placement;
  Pose pose(kRoleCount);
  // The character has walked for a while when the ball comes, as in a game: long enough for
  // the history of its motion to hold a cycle.
  float t = start;
  host.at(t, placement, pose);
  const SlotId id = *scene.add_character(host.assets, def, placement, 0.0f);
  REQUIRE(scene.set_character_host_pose(id, pose).ok());
  REQUIRE(scene.set_character_follows_host(id, true).ok());
  while (t < start + kWalkBefore - 0.5f * kFrame) {
    REQUIRE(scene.step(kFrame).ok());
    t += kFrame;
    host.at(t, placement, pose);
    REQUIRE(scene.set_character_placement(id, placement).ok());
    REQUIRE(scene.set_character_host_pose(id, pose).ok());
  }
  const float flight = 5.0f / speed;
  const Vec3 forward = placement.rotation * Vec3::UnitZ();
  const Vec3 ahead = placement.translation + host.walk.speed() * flight * forward;
  const float a = azimuth_deg * 3.14159265f / 180.0f;
  const Vec3 from = placement.rotation * Vec3(std::sin(a), 0.0f, std::cos(a));
  ThreatDef ball;
  const Vec3 target = ahead + Vec3(0.0f, height, 0.0f);
  ball.position = target + 5.0f * from;
  ball.velocity = (target - ball.position) / flight;
  ball.velocity.y() += 0.5f * 9.81f * flight;
  REQUIRE(scene.spawn_threat(ball).ok());
  Outcome out;
  out.hindsight_segment = hindsight_contact(host, ball, t);
  // The root of what the character shows, beside the walk's, frame by frame (scene time, m).
  std::vector<std::pair<float, float>> root_off;
  for (int f = 0; f < 180; ++f) {
    // As a game's animation system does, the host walks on whatever Flinch does; the placement
    // is Flinch's while a response holds the body.
    t += kFrame;
    host.at(t, placement, pose);
    REQUIRE(scene.set_character_placement(id, placement).ok());
    REQUIRE(scene.set_character_host_pose(id, pose).ok());
    REQUIRE(scene.step(kFrame).ok());
    const Vec3 shown =
        (*scene.character_placement(id)).apply((*scene.character_pose(id))->root_translation);
    root_off.emplace_back(scene.time(), (shown - placement.apply(pose.root_translation)).norm());
    for (const SceneEvent& e : scene.take_events()) {
      if (e.type == SceneEvent::Type::kThreatRecognised && !out.recognised) {
        out.recognised = true;
        out.predicted_time = e.impact_time;
        out.predicted = region_of(segment_at(e.segment));
      }
      if (e.type == SceneEvent::Type::kContact && !out.hit) {
        out.hit = true;
        out.contact_time = e.time;
        out.touched = region_of(segment_at(e.segment));
      }
    }
    if (out.hit) break;
  }
  for (const auto& [time, off] : root_off) {
    if (time <= out.contact_time + 1e-4f) out.root_off_walk = off;
  }
  return out;
}

}  // namespace

TEST_SUITE("walking_prediction") {
  TEST_CASE("a walking character predicts when and where a ball aimed at its path hits it") {
    const testing::DefaultCharacter& c = testing::shared_default_character();
    WalkingHost host(c);
#ifdef FLINCH_SANITIZED_TESTS
    const int throws = 60;
#else
    const int throws = 200;
#endif
    SplitMix64 rng(1616);
    // hindsight_right: the perfect foresight's region is the one touched; foreseen: the
    // prediction's region is the perfect foresight's.
    int hits = 0, on_time = 0, right_region = 0, hindsight_right = 0, foreseen = 0;
    std::vector<float> errors, root_offs;
    for (int i = 0; i < throws; ++i) {
      const auto start = static_cast<float>(rng.uniform(0.5, 2.0));
      const auto azimuth = static_cast<float>(rng.uniform(-120.0, 120.0));
      // From the shins to the head of the full-size character, at this one's size.
      const auto height = static_cast<float>(rng.uniform(0.3, 1.7)) * host.sized->size_scale;
      const auto speed = static_cast<float>(rng.uniform(7.0, 12.0));
      const Outcome o = throw_at_walker(host, start, azimuth, height, speed);
      if (!o.hit || !o.recognised) continue;
      ++hits;
      const float error = std::abs(o.predicted_time - o.contact_time);
      errors.push_back(error);
      root_offs.push_back(o.root_off_walk);
      if (error <= 0.020f) ++on_time;
      if (o.predicted == o.touched) ++right_region;
      if (o.hindsight_segment >= 0) {
        const Region hindsight = region_of(segment_at(o.hindsight_segment));
        if (hindsight == o.touched) ++hindsight_right;
        if (hindsight == o.predicted) ++foreseen;
      }
    }
    std::sort(errors.begin(), errors.end());
    REQUIRE(hits > throws / 2);
    const float median = errors[errors.size() / 2];
    const float p90 = errors[errors.size() * 9 / 10];
    std::sort(root_offs.begin(), root_offs.end());
    const float root_off_median = root_offs[root_offs.size() / 2];
    MESSAGE(hits << " of " << throws << " throws hit; time within 20 ms in " << on_time
                 << ", median error " << 1000.0f * median << " ms, 90th percentile "
                 << 1000.0f * p90 << " ms; region right in " << right_region
                 << "; a perfect foresight of the walk would be right in " << hindsight_right
                 << ", and the prediction is the same as it in " << foreseen
                 << "; the body's root off the walk at contact, median " << 100.0f * root_off_median
                 << " cm");
    CHECK(median <= 0.020f);
    // Measured (docs/decisions.md, "Prediction for a walking character"): over the 200 throws
    // at the pushable body, the time within 20 ms in 93 % and the region right in 80 % (147 of
    // 184); a perfect foresight of the walk is right in 84 %, and the prediction names its
    // region in 93 %. The rest is the ragdoll's, which holds the body from the claim on, only as
    // its welded feet can push, and meets the ball a little apart from the walk (the body held in
    // place: 84 % of regions, its foresight 90 %).
    CHECK(10 * on_time >= 9 * hits);
    CHECK(100 * right_region >= 78 * hits);
    // The response walks the body on at the walk's speed from its first step: 1.9 cm (median)
    // from the walk at contact; a ragdoll begun at the frame's rest lagged 5.7 cm.
    CHECK(root_off_median <= 0.03f);
    CHECK(10 * foreseen >= 9 * hits);
  }
}

}  // namespace flinch

namespace flinch {
TEST_SUITE("walking_prediction") {
  TEST_CASE("the history of a walk foresees its pose and where it takes the character") {
    const testing::DefaultCharacter& c = testing::shared_default_character();
    WalkingHost host(c);
    HostMotionHistory history;
    Transform placement;
    Pose pose(kRoleCount);
    float t = 0.3f;
    for (; t < 2.5f; t += kFrame) {
      host.at(t, placement, pose);
      history.record(t, pose, placement);
    }
    host.at(t, placement, pose);
    REQUIRE(history.find_cycle(t, pose, placement));
    CHECK(std::abs(history.cycle() - host.walk.period()) < 0.01f);
    // Ahead as far as a ball flies from recognition to contact. Measured: the placement within
    // 2.3 mm, every joint within 0.11 rad (a foot turning 4 rad/s, interpolated between poses
    // kept 50 ms apart), the root within 1.1 mm.
    for (const float ahead : {0.1f, 0.3f, 0.5f, 0.7f}) {
      CAPTURE(ahead);
      Transform truth_placement, moved;
      Pose truth(kRoleCount), foreseen(kRoleCount);
      host.at(t + ahead, truth_placement, truth);
      history.predict(ahead, foreseen, moved);
      float worst = 0.0f;
      for (size_t j = 0; j < truth.rotations.size(); ++j) {
        worst = std::max(worst, truth.rotations[j].angularDistance(foreseen.rotations[j]));
      }
      CHECK(((placement * moved).translation - truth_placement.translation).norm() < 0.005f);
      CHECK(worst < 0.15f);
      CHECK((truth.root_translation - foreseen.root_translation).norm() < 0.003f);
    }
  }
}

}  // namespace flinch
