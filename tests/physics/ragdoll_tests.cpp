// SPDX-License-Identifier: MIT
// The Bullet ragdoll and its tracking controller (issue 5): tracking error over every library
// clip, stability under random impacts, joint separation, determinism.
#include <btBulletDynamicsCommon.h>
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <vector>

#include "runtime/core/random.h"
#include "runtime/io/library_archive.h"
#include "runtime/physics/ragdoll.h"
#include "runtime/response/threat_sweep.h"
#include "support/default_library.h"
#include "tests/support/library_body.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

constexpr float kStep = 1.0f / 240.0f;

using Fixture = testing::LibraryBody;
using testing::clip_model_at;
const Fixture& fixture() { return testing::shared_library_body(); }

// The ragdoll on its own is the body held in place: the pushable body, the default, needs the
// stance that a PhysicalResponse runs with it (its tests: tests/response/stance_tests.cpp).
RagdollDef held_body() {
  RagdollDef def;
  def.pushable = false;
  return def;
}

struct TrackResult {
  double rms_deg = 0.0;
  double worst_deg = 0.0;
  double worst_gap_m = 0.0;
};

TrackResult track_clip(const Fixture& fx, const Clip& clip) {
  const Skeleton& skeleton = fx.library.skeleton();
  PhysicsWorld world(kStep);
  auto ragdoll =
      Ragdoll::build(world, skeleton, fx.body, held_body(), clip_model_at(skeleton, clip, 0.0f),
                     clip_model_at(skeleton, clip, -kStep));
  REQUIRE_OK(ragdoll);
  TrackResult r;
  double sum = 0.0;
  long count = 0;
  const int steps = static_cast<int>(std::ceil(clip.duration() / kStep));
  for (int i = 1; i <= steps; ++i) {
    (*ragdoll)->track(clip_model_at(skeleton, clip, static_cast<float>(i) * kStep));
    world.step();
    for (Segment s : all_segments()) {
      const double e = (*ragdoll)->joint_error(s) * 180.0 / std::numbers::pi;
      sum += e * e;
      ++count;
      r.worst_deg = std::max(r.worst_deg, e);
      r.worst_gap_m = std::max(r.worst_gap_m, static_cast<double>((*ragdoll)->joint_gap(s)));
    }
  }
  r.rms_deg = std::sqrt(sum / static_cast<double>(count));
  return r;
}

}  // namespace

TEST_SUITE("physics") {
  TEST_CASE("tracking: with no threat, RMS joint-angle error <= 3 degrees on every clip") {
    const Fixture& fx = fixture();
    double worst_rms = 0.0, worst = 0.0, gap = 0.0;
#if defined(FLINCH_SANITIZED_TESTS)
    const int stride = 6;  // a sample under the ~20x slower sanitizer build; release: every clip
#else
    const int stride = 1;
#endif
    for (int i = 0; i < fx.library.clip_count(); i += stride) {
      const Clip& clip = fx.library.clip(i);
      CAPTURE(std::string(clip.name()));
      const TrackResult r = track_clip(fx, clip);
      CHECK(r.rms_deg <= 3.0);
      worst_rms = std::max(worst_rms, r.rms_deg);
      worst = std::max(worst, r.worst_deg);
      gap = std::max(gap, r.worst_gap_m);
    }
    MESSAGE("tracking over " << fx.library.clip_count() << " clips: worst clip RMS " << worst_rms
                             << " deg, worst single joint " << worst << " deg, joint gap "
                             << 1000.0 * gap << " mm");
  }
}

}  // namespace flinch

namespace flinch {
namespace {

// A ragdoll standing in the idle at `phase`, tracking it, with one ball; returns the ledger and
// whether the run stayed sane (finite, bounded speeds, joints together).
struct ImpactRun {
  ImpulseLedger ledger;
  bool finite = true;
  float max_angular_speed = 0.0f;
  float max_linear_speed = 0.0f;
  float max_gap = 0.0f;
  int gap_segment = -1;
  float gap_time = 0.0f;
};

ImpactRun run_impact(const Fixture& fx, const Clip& clip, float start, const ThreatDef& ball,
                     float duration) {
  const Skeleton& skeleton = fx.library.skeleton();
  PhysicsWorld world(kStep);
  auto ragdoll =
      Ragdoll::build(world, skeleton, fx.body, held_body(), clip_model_at(skeleton, clip, start),
                     clip_model_at(skeleton, clip, start - kStep));
  REQUIRE(ragdoll.ok());
  REQUIRE(world.add_threat(ball).ok());
  ImpactRun r;
  const int steps = static_cast<int>(std::lround(duration / kStep));
  for (int i = 1; i <= steps; ++i) {
    (*ragdoll)->track(clip_model_at(skeleton, clip, start + static_cast<float>(i) * kStep));
    world.step();
    r.finite = r.finite && (*ragdoll)->finite();
    r.max_angular_speed = std::max(r.max_angular_speed, (*ragdoll)->max_angular_speed());
    r.max_linear_speed = std::max(r.max_linear_speed, (*ragdoll)->max_linear_speed());
    for (Segment s : all_segments()) {
      const float gap = (*ragdoll)->joint_gap(s);
      if (gap > r.max_gap) {
        r.max_gap = gap;
        r.gap_segment = index_of(s);
        r.gap_time = static_cast<float>(i) * kStep;
      }
    }
  }
  r.ledger = world.ledger();
  return r;
}

}  // namespace

TEST_SUITE("physics") {
  TEST_CASE("sanity: a ball against a fixed body gets m v (1 + e)") {
    for (float e : {0.0f, 0.5f, 0.9f}) {
      for (float speed : {6.0f, 12.0f, 25.0f}) {
        PhysicsWorld world(kStep);
        btBoxShape wall(btVector3(0.05f, 1.0f, 1.0f));
        btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, &wall);
        info.m_startWorldTransform.setIdentity();
        info.m_startWorldTransform.setOrigin(btVector3(0, 1.2f, 0));
        info.m_restitution = 1.0f;
        btRigidBody body(info);
        world.register_segment_body(&body, index_of(Segment::kChest));
        world.bullet().addRigidBody(&body, kGroupCharacter, kGroupThreat);
        ThreatDef ball;
        ball.mass = 0.45f;
        ball.radius = 0.11f;
        ball.restitution = e;
        ball.position = Vec3(-0.6f, 1.2f, 0.0f);
        ball.velocity = Vec3(speed, 0.0f, 0.0f);
        ball.gravity = 0.0f;  // the ball flies straight at the wall
        REQUIRE(world.add_threat(ball).ok());
        for (int i = 0; i < 240; ++i) world.step();
        world.bullet().removeRigidBody(&body);
        const float expected = ball.mass * speed * (1.0f + e);
        CAPTURE(e);
        CAPTURE(speed);
        CHECK(world.ledger().contact);
        CHECK(world.ledger().first_contact_segment == index_of(Segment::kChest));
        CHECK(world.ledger().total_magnitude() == doctest::Approx(expected).epsilon(0.05));
      }
    }
  }

  TEST_CASE("a ball's own gravity: Bullet flies it as BallFlight does") {
    // Every prediction and sweep flies BallFlight; the response's world flies the Bullet body.
    // They must agree at a host's gravity as at the Earth's.
    for (const float gravity : {9.81f, 2.0f, 0.0f, 25.0f}) {
      CAPTURE(gravity);
      PhysicsWorld world(kStep);
      ThreatDef ball;
      ball.position = Vec3(0.0f, 1.5f, 0.0f);
      ball.velocity = Vec3(3.0f, 2.0f, -1.0f);
      ball.gravity = gravity;
      REQUIRE(world.add_threat(ball).ok());
      BallFlight flight = BallFlight::of(ball);
      float worst = 0.0f;
      for (int i = 0; i < 72; ++i) {  // 0.3 s, before any bounce
        world.step();
        flight.advance(kStep);
        worst = std::max(worst, (world.threat_position(0) - flight.position).norm());
      }
      CHECK(worst < 1e-4f);
      CHECK(world.threat_velocity(0).y() ==
            doctest::Approx(2.0f - gravity * 72.0f * kStep).epsilon(1e-4));
    }
    ThreatDef bad;
    bad.gravity = 60.0f;
    CHECK_FALSE(bad.validate().ok());
    bad.gravity = -1.0f;
    CHECK_FALSE(bad.validate().ok());
  }

  TEST_CASE("sanity: a ball that misses and a character with no threat give zero") {
    const Fixture& fx = fixture();
    const Clip& idle = fx.library.clip(fx.library.idle_index());
    ThreatDef miss;
    miss.position = Vec3(2.0f, 1.0f, 2.0f);
    miss.velocity = Vec3(0.0f, 0.0f, -8.0f);  // passes 2 m to the character's left
    const ImpactRun r = run_impact(fx, idle, 0.0f, miss, 1.0f);
    CHECK(!r.ledger.contact);
    CHECK(r.ledger.total_magnitude() == 0.0f);
    // Standing with no threat at all (the ball is far away and still, on the floor).
    ThreatDef resting;
    resting.position = Vec3(20.0f, 0.11f, 20.0f);
    const ImpactRun still = run_impact(fx, idle, 2.0f, resting, 1.0f);
    CHECK(!still.ledger.contact);
    CHECK(still.ledger.total_magnitude() == 0.0f);
  }

  TEST_CASE("tracking: gains drop on the first threat contact and ramp back") {
    const Fixture& fx = fixture();
    const Skeleton& skeleton = fx.library.skeleton();
    const Clip& idle = fx.library.clip(fx.library.idle_index());
    PhysicsWorld world(kStep);
    const RagdollDef def = held_body();
    auto ragdoll =
        Ragdoll::build(world, skeleton, fx.body, def, clip_model_at(skeleton, idle, 0.0f),
                       clip_model_at(skeleton, idle, -kStep));
    REQUIRE(ragdoll.ok());
    ThreatDef ball;
    ball.position = Vec3(0.0f, 1.2f, 1.0f);
    ball.velocity = Vec3(0.0f, 0.0f, -10.0f);
    REQUIRE(world.add_threat(ball).ok());
    float lowest = 1.0f, contact_time = -1.0f, recovered_at = -1.0f;
    for (int i = 1; i <= 240; ++i) {
      (*ragdoll)->track(clip_model_at(skeleton, idle, static_cast<float>(i) * kStep));
      world.step();
      lowest = std::min(lowest, (*ragdoll)->gain_scale());
      if (world.ledger().contact && contact_time < 0.0f) contact_time = world.time();
      if (contact_time >= 0.0f && lowest < 1.0f && (*ragdoll)->gain_scale() >= 1.0f &&
          recovered_at < 0.0f) {
        recovered_at = world.time();
      }
    }
    REQUIRE(contact_time > 0.0f);
    CHECK(lowest == doctest::Approx(def.impact_gain_scale));
    CHECK(recovered_at - contact_time == doctest::Approx(def.recovery_time).epsilon(0.05));
  }

  TEST_CASE("momentum: in the step of a hit the body gains the ball's impulse over its mass") {
    const Fixture& fx = fixture();
    const Skeleton& skeleton = fx.library.skeleton();
    const Clip& idle = fx.library.clip(fx.library.idle_index());
    for (float mass : {0.2f, 1.0f, 5.0f}) {
      for (float speed : {5.0f, 20.0f}) {
        CAPTURE(mass);
        CAPTURE(speed);
        PhysicsWorld world(kStep);
        auto ragdoll = Ragdoll::build(world, skeleton, fx.body, held_body(),
                                      clip_model_at(skeleton, idle, 0.0f),
                                      clip_model_at(skeleton, idle, -kStep));
        REQUIRE(ragdoll.ok());
        ThreatDef ball;  // at the chest from the front, flying straight
        ball.mass = mass;
        ball.radius = 0.1f;
        ball.position = Vec3(0.0f, 1.25f, 0.6f);
        ball.velocity = Vec3(0.0f, 0.0f, -speed);
        ball.gravity = 0.0f;
        REQUIRE(world.add_threat(ball).ok());
        Vec3 before = Vec3::Zero();
        for (int i = 1; i <= 60 && !world.ledger().contact; ++i) {
          before = (*ragdoll)->com_velocity();
          (*ragdoll)->track(clip_model_at(skeleton, idle, static_cast<float>(i) * kStep));
          world.step();
        }
        REQUIRE(world.ledger().contact);
        Vec3 impulse = Vec3::Zero();
        for (const Vec3& j : world.ledger().impulse) impulse += j;
        const Vec3 expected = impulse / (*ragdoll)->mass();
        // The hold acts before the step, so the contact's momentum is all there after it (the
        // feet's friction on the ground takes a little); a few steps later the hold of today
        // has taken it back (issue 19, docs/decisions.md "What a hit leaves of its momentum").
        CHECK(((*ragdoll)->com_velocity() - before).z() ==
              doctest::Approx(expected.z()).epsilon(0.06));
      }
    }
  }

  TEST_CASE("stability: random impacts up to 30 m/s at every body part") {
    const Fixture& fx = fixture();
#if defined(FLINCH_SANITIZED_TESTS)
    const int impacts = 300;  // the release suite runs all 10,000; this build is ~20x slower
#else
    const int impacts = 10000;
#endif
    SplitMix64 rng{12345};
    int hits = 0;
    float worst_w = 0.0f, worst_v = 0.0f, worst_gap = 0.0f;
    for (int k = 0; k < impacts; ++k) {
      testing::RandomHit hit = testing::random_hit(fx, rng, 0.05f, 1.0f, 1.0f, 30.0f);
      // A tennis ball to a heavy medicine-size ball. It starts in the open: never inside or
      // touching a limb (an arm block can cover the aim).
      while (nearest_capsule(fx.body, hit.pose, hit.ball.position).clearance <
             hit.ball.radius + 0.02f) {
        hit.ball.position += 0.05f * hit.from;
      }
      testing::aim_ball(hit);
      const Clip& clip = *hit.clip;
      const float start = hit.start;
      const Segment target = hit.target;
      const ThreatDef& ball = hit.ball;
      const float speed = hit.speed;
      const ImpactRun r = run_impact(fx, clip, start, ball, 0.2f);
      hits += r.ledger.contact ? 1 : 0;
      worst_w = std::max(worst_w, r.max_angular_speed);
      worst_v = std::max(worst_v, r.max_linear_speed);
      worst_gap = std::max(worst_gap, r.max_gap);
      // Bounds: an explosion grows without limit; a hand struck at 30 m/s may spin at ~100 rad/s
      // but nothing may outrun 250 rad/s or the ball's own top speed (plus margin), and joints stay
      // within 3 cm (limb capsules overlap their joints by half a radius, 2-3 cm, so a stretch
      // that small stays inside the body and the joint pulls itself back).
      if (!r.finite || r.max_angular_speed > 250.0f || r.max_linear_speed > 40.0f ||
          r.max_gap > 0.03f) {
        FAIL_CHECK("impact " << k << " on " << segment_name(target) << " at " << speed
                             << " m/s: finite " << r.finite << ", angular " << r.max_angular_speed
                             << " rad/s, linear " << r.max_linear_speed << " m/s, gap " << r.max_gap
                             << " m at " << segment_name(segment_at(std::max(r.gap_segment, 0)))
                             << " at " << r.gap_time << " s, ball " << ball.mass << " kg r "
                             << ball.radius << ", first contact " << r.ledger.first_contact_time
                             << " s on " << r.ledger.first_contact_segment << ", clip "
                             << clip.name() << " at " << start);
      }
    }
    MESSAGE(impacts << " impacts, " << hits << " hit: worst body angular speed " << worst_w
                    << " rad/s, linear " << worst_v << " m/s, joint gap " << 1000.0f * worst_gap
                    << " mm");
    CHECK(hits > impacts * 9 / 10);
  }
}

}  // namespace flinch
