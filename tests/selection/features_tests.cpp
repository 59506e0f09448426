// SPDX-License-Identifier: MIT
// Threat recognition and the selector's features (issue 6): time to impact and target body part
// predicted from the ball's flight against the body's capsules, and the mirror image of a threat
// that training uses to double its data.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "runtime/anim/humanoid.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/response/threat_sweep.h"
#include "runtime/selection/features.h"
#include "support/default_library.h"

namespace flinch {
namespace {

struct Standing {
  Library library = testing::load_default_library();
  BodyModel body = BodyModel::build(library.skeleton()).value();
  std::vector<Transform> model;
  Standing() {
    // The bind pose: left/right symmetric, so a threat and its mirror image meet the same body.
    const Pose pose = bind_pose(library.skeleton());
    model.resize(static_cast<size_t>(library.skeleton().joint_count()));
    local_to_model(library.skeleton(), pose, model);
  }
  Vec3 head() const { return model[static_cast<size_t>(index_of(Role::kHead))].translation; }
};

// A ball from `from` that reaches `target` after `t` seconds (gravity included).
ThreatDef thrown(const Vec3& from, const Vec3& target, float t) {
  ThreatDef b;
  b.position = from;
  b.velocity = (target - from) / t + Vec3(0.0f, 0.5f * kGravity * t, 0.0f);
  b.radius = 0.1f;
  b.mass = 0.45f;
  return b;
}

TEST_SUITE("selection") {
  TEST_CASE("recognition: a ball at the head from the front hits the head on time") {
    const Standing s;
    const Vec3 from = s.head() + Vec3(0.0f, 0.0f, 4.0f);
    const ThreatPrediction p = predict_threat(s.body, s.model, thrown(from, s.head(), 0.4f));
    CHECK(p.will_hit);
    CHECK(p.region == Region::kHead);
    // Contact comes when the ball's surface reaches the head's, a little before its centre would.
    CHECK(p.time < 0.4f);
    CHECK(p.time > 0.35f);
    CHECK(p.miss_distance == 0.0f);
    const auto f = threat_features(thrown(from, s.head(), 0.4f), p);
    CHECK(f[12] == 1.0);  // region_head
    CHECK(f[13] + f[14] + f[15] == 0.0);
    CHECK(f[7] == doctest::Approx(p.time));
  }

  TEST_CASE("recognition: a ball thrown wide is a miss with its closest approach") {
    const Standing s;
    // 2 m to the side of the head: clear of the bind pose's outstretched arms (about 0.9 m).
    const Vec3 target = s.head() + Vec3(2.0f, 0.0f, 0.0f);
    const ThreatPrediction p =
        predict_threat(s.body, s.model, thrown(target + Vec3(0.0f, 0.0f, 4.0f), target, 0.4f));
    CHECK(!p.will_hit);
    CHECK(p.miss_distance > 0.6f);
    CHECK(p.miss_distance < 1.9f);
  }

  TEST_CASE("mirror_features: the features of a threat's mirror image, and an involution") {
    const Standing s;
    for (float x : {-0.6f, -0.2f, 0.3f, 0.9f}) {
      const Vec3 target = s.head() + Vec3(0.1f, -0.5f, 0.0f) * x;
      const Vec3 from(2.5f * x, 1.4f, 3.0f);
      const ThreatDef ball = thrown(from, target, 0.5f);
      ThreatDef mirrored = ball;
      mirrored.position.x() = -ball.position.x();
      mirrored.velocity.x() = -ball.velocity.x();
      const auto f = threat_features(ball, predict_threat(s.body, s.model, ball));
      const auto m = threat_features(mirrored, predict_threat(s.body, s.model, mirrored));
      const auto expected = mirror_features(f);
      for (size_t i = 0; i < kFeatureCount; ++i) {
        CHECK_MESSAGE(m[i] == doctest::Approx(expected[i]).epsilon(1e-4).scale(1.0),
                      "feature " << feature_names()[i]);
      }
      CHECK(mirror_features(mirror_features(f)) == f);
    }
  }

  TEST_CASE("project_into_training: a throw the bake never saw is read as the nearest it did") {
    const Standing s;
    auto archive = load_classifier(testing::read_source_file("assets/default.fcls"));
    REQUIRE(archive.ok());
    const FeatureScaling& trained = archive->def.scaling;
    using namespace feature_at;
    // Within the bake's 2-6 m at 5-20 m/s: left exactly as it is.
    const ThreatDef near = thrown(Vec3(0.5f, 1.5f, 3.0f), s.head(), 0.5f);
    std::array<double, kFeatureCount> f =
        threat_features(near, predict_threat(s.body, s.model, near));
    const auto unchanged = f;
    CHECK(within_training(f, trained));
    CHECK_FALSE(project_into_training(f, trained));
    CHECK(f == unchanged);
    // The bake throws from one height, so the height is not read: another is still within.
    f[kBall + 1] = 2.7;
    CHECK(within_training(f, trained));
    // From 30 m at 60 m/s: outside; projected to a trained speed with the same contact, region,
    // direction and time, from where that flight would start.
    const ThreatDef far = thrown(Vec3(6.0f, 1.5f, 29.4f), s.head(), 0.5f);
    const ThreatPrediction p = predict_threat(s.body, s.model, far);
    REQUIRE(p.will_hit);
    f = threat_features(far, p);
    const auto original = f;
    CHECK_FALSE(within_training(f, trained));
    CHECK(project_into_training(f, trained));
    CHECK(within_training(f, trained));
    CHECK(f[kSpeed] < original[kSpeed] / 2.0);
    CHECK(f[kSpeed] >= trained.lo[kSpeed]);
    CHECK(f[kTimeToImpact] == original[kTimeToImpact]);
    for (size_t i : {kContact, kContact + 1, kContact + 2, kMissDistance, kRegionOneHot,
                     kRegionOneHot + 1, kRegionOneHot + 2, kRegionOneHot + 3}) {
      CHECK(f[i] == original[i]);
    }
    for (size_t a = 0; a < 3; ++a) {
      CHECK(f[kVelocity + a] / f[kSpeed] ==
            doctest::Approx(original[kVelocity + a] / original[kSpeed]));
    }
    for (size_t a : {size_t{0}, size_t{2}}) {
      CHECK(f[kBall + a] == doctest::Approx(f[kContact + a] - f[kVelocity + a] * f[kTimeToImpact]));
    }
  }
}

}  // namespace
}  // namespace flinch
