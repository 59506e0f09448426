// SPDX-License-Identifier: MIT
// A body that can be pushed (issue 19): the response's ragdoll, held only as hard as its feet can
// push against the ground, takes a hit's momentum; its stance keeps planted feet where they stand,
// steps when the capture point leaves the support polygon by more than a foot's length and falls
// when no step can catch it. Everything runs through PhysicalResponse, the one path of the bake's
// what-ifs and the game's responses.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "runtime/core/random.h"
#include "runtime/response/physical_response.h"
#include "tests/support/default_library.h"
#include "tests/support/library_body.h"
#include "tests/support/require_ok.h"

#if FLINCH_HAVE_TOOLS
#include <filesystem>

#include "editor_tools/lib/render/filmstrip.h"
#endif

namespace flinch {
namespace {

constexpr float kStep = 1.0f / 240.0f;

using Fixture = testing::LibraryBody;
using testing::clip_model_at;
const Fixture& fixture() { return testing::shared_library_body(); }

ResponseModel pushable_model() {
  ResponseModel m;
  m.ragdoll.pushable = true;
  return m;
}

// What one hit did, step by step.
struct HitRun {
  bool contact = false;
  Vec3 com_velocity_before = Vec3::Zero();  ///< The step before the first contact.
  Vec3 com_velocity_after = Vec3::Zero();   ///< Once the ball has left (or 2 steps after).
  Vec3 impulse = Vec3::Zero();              ///< Total, threats' and the host's.
  int contact_steps = 0;                    ///< Steps over which the impulse grew.
  float mass = 0.0f;
  StanceState final_state = StanceState::kStanding;
  int steps_taken = 0;
  float capture_outside = 0.0f;    ///< The largest seen by the stance.
  float worst_slide = 0.0f;        ///< Of a pinned foot from where it was pinned. [Units: m]
  float worst_penetration = 0.0f;  ///< Of any body capsule below the floor. [Units: m]
  float worst_angular_speed = 0.0f;
  float worst_gap = 0.0f;
  float worst_planted_ankle_gap = 0.0f;  ///< Of an unstruck pinned foot's ankle. [Units: m]
  bool finite = true;
  Vec3 displacement = Vec3::Zero();
  Vec3 final_com = Vec3::Zero();
};

float lowest_point(const BodyModel& body, const Ragdoll& r) {
  float lowest = 1e9f;
  for (Segment s : all_segments()) {
    const BodySegment& seg = body.segment(s);
    const Transform joint =
        r.body_transform(s) * Transform{seg.inertia_rotation, seg.com}.inverse();
    lowest = std::min(lowest, capsule_lowest_point(seg, joint));
  }
  return lowest;
}

// Plays `clip` from `start` for `duration` with `ball` in the world (mass 0: none) and, at
// `host_at` seconds (negative: never), the host's impulse `host` on the chest's front.
HitRun run_hit(const Clip& clip, float start, const ThreatDef* ball, float duration,
               float host_at = -1.0f, const Vec3& host = Vec3::Zero(),
               Segment host_segment = Segment::kChest) {
  const Fixture& fx = fixture();
  const Skeleton& skeleton = fx.library.skeleton();
  auto begun = PhysicalResponse::begin(pushable_model(), skeleton, fx.body,
                                       clip_model_at(skeleton, clip, start),
                                       clip_model_at(skeleton, clip, start - kStep));
  REQUIRE_OK(begun);
  PhysicalResponse& response = **begun;
  if (ball != nullptr) REQUIRE_OK(response.hold(*ball));
  HitRun r;
  r.mass = response.ragdoll().mass();
  const int steps = static_cast<int>(std::lround(duration / kStep));
  std::array<Vec3, 2> pinned_at{Vec3::Zero(), Vec3::Zero()};
  std::array<bool, 2> was_pinned{false, false};
  std::array<bool, 2> struck{false, false};
  int contact_step = -1;
  bool ball_left = false;
  for (int i = 1; i <= steps; ++i) {
    const Vec3 v_before = response.ragdoll().com_velocity();
    if (host_at >= 0.0f && std::abs(static_cast<float>(i) * kStep - host_at) < 0.5f * kStep) {
      const Transform chest = response.ragdoll().body_transform(host_segment);
      response.apply_host_impulse(host_segment, chest.translation, host);
    }
    response.step(clip_model_at(skeleton, clip, start + static_cast<float>(i) * kStep));
    const Ragdoll& rag = response.ragdoll();
    const bool touched =
        response.ledger().contact || (host_at >= 0.0f && static_cast<float>(i) * kStep >= host_at);
    if (touched && contact_step < 0) {
      contact_step = i;
      r.com_velocity_before = v_before;
    }
    // Right after contact: at the end of the last step in which the impulse grew (a ball may
    // stay against the body for a few steps).
    if (contact_step >= 0 && !ball_left) {
      Vec3 total = Vec3::Zero();
      for (const Vec3& j : response.report({}).impulse_vector) total += j;
      if ((total - r.impulse).norm() > 1e-6f || i == contact_step) {
        r.impulse = total;
        r.com_velocity_after = rag.com_velocity();
        r.contact_steps = i - contact_step + 1;
      } else {
        ball_left = true;
      }
    }
    for (int side = 0; side < 2; ++side) {
      const Segment s = side == 0 ? Segment::kFootL : Segment::kFootR;
      const bool pinned = rag.foot_pinned(side);
      const Vec3 at = rag.body_transform(s).translation;
      if (pinned && !was_pinned[static_cast<size_t>(side)])
        pinned_at[static_cast<size_t>(side)] = at;
      // A foot the ball strikes is knocked off its place (the stance lets it go): its slide is
      // the hit's, not a skate.
      if (response.ledger().magnitude(index_of(s)) > 0.0f) struck[static_cast<size_t>(side)] = true;
      if (pinned && !struck[static_cast<size_t>(side)]) {
        const Vec3 d = at - pinned_at[static_cast<size_t>(side)];
        const float slide = Eigen::Vector2f(d.x(), d.z()).norm();
        r.worst_slide = std::max(r.worst_slide, slide);
        // What the foot kept still gives up goes into its ankle (Ragdoll::keep_planted_feet).
        r.worst_planted_ankle_gap = std::max(r.worst_planted_ankle_gap, rag.joint_gap(s));
      }
      was_pinned[static_cast<size_t>(side)] = pinned;
    }
    r.worst_penetration = std::max(r.worst_penetration, -lowest_point(fx.body, rag));
    r.worst_angular_speed = std::max(r.worst_angular_speed, rag.max_angular_speed());
    for (Segment s : all_segments()) r.worst_gap = std::max(r.worst_gap, rag.joint_gap(s));
    r.finite = r.finite && rag.finite();
    r.capture_outside = std::max(r.capture_outside, response.stance().capture_outside());
  }
  r.contact = contact_step >= 0;
  r.final_state = response.stance().state();
  r.steps_taken = response.stance().steps_taken();
  r.displacement = response.stance().displacement();
  r.final_com = response.ragdoll().com();
  return r;
}

float fixture_foot_length() {
  const BodySegment& foot = fixture().body.segment(Segment::kFootL);
  return 2.0f * (foot.capsule.half_length + foot.capsule.radius);
}

ThreatDef chest_ball(float mass, float speed) {
  ThreatDef ball;  // at the chest from the front, flying straight
  ball.mass = mass;
  ball.radius = 0.1f;
  ball.position = Vec3(0.0f, 1.25f, 0.6f);
  ball.velocity = Vec3(0.0f, 0.0f, -speed);
  ball.gravity = 0.0f;
  ball.restitution = 0.5f;
  return ball;
}

}  // namespace

// A host's push on the chest (N·s) that the stance must catch with a step, and one no step can
// catch. With the default 70 kg body a chest push of J gives the centre of mass J / 70 m/s and
// puts the capture point J / (70 omega0) past it, omega0 = sqrt(9.81 / 0.98) = 3.2 /s: 80 N·s
// puts it 0.36 m out, past the feet's polygon by more than a foot's length; 250 N·s puts it
// 1.1 m out, beyond the longest step (0.9 leg lengths, about 0.8 m, from the standing foot).
constexpr float kSteppingPush = 80.0f;
constexpr float kFellingPush = 250.0f;

TEST_SUITE("stance") {
  TEST_CASE(
      "pushable body: a trunk hit gives the centre of mass the impulse over the body's mass") {
    const Fixture& fx = fixture();
    const Clip& idle = fx.library.clip(fx.library.idle_index());
    const RagdollDef def;
    const float soft_friction = def.ground_friction * kGravity * def.impact_gain_scale;
    for (float mass : {0.2f, 0.5f, 1.0f, 2.0f, 5.0f}) {
      for (float speed : {5.0f, 10.0f, 20.0f}) {
        CAPTURE(mass);
        CAPTURE(speed);
        const ThreatDef ball = chest_ball(mass, speed);
        const HitRun r = run_hit(idle, 0.0f, &ball, 0.3f);
        REQUIRE(r.contact);
        const float expected = r.impulse.z() / r.mass;
        const float dv = (r.com_velocity_after - r.com_velocity_before).z();
        // Within 20 %, beside what the feet's friction (softened on impact: the legs' push comes
        // back with the reflexes) takes back over the steps the ball pressed on.
        const float friction = soft_friction * static_cast<float>(r.contact_steps) * kStep;
        CAPTURE(expected);
        CAPTURE(dv);
        CAPTURE(r.contact_steps);
        CHECK(std::abs(dv - expected) <= 0.2f * std::abs(expected) + friction);
        if (std::abs(expected) > 10.0f * friction) {
          CHECK(std::abs(dv - expected) <= 0.2f * std::abs(expected));
        }
      }
    }
  }

  TEST_CASE("pushable body: with no threat it tracks every clip as the held body does") {
    // The hold a pushable body gets from its feet must still carry the motions the library
    // authors: hops (both feet off the floor by the motion's own push), twists, steps.
    const Fixture& fx = fixture();
    const Skeleton& skeleton = fx.library.skeleton();
#if defined(FLINCH_SANITIZED_TESTS)
    const int stride = 6;  // a sample under the ~20x slower sanitizer build; release: every clip
#else
    const int stride = 1;
#endif
    double worst_rms = 0.0, worst_held = 0.0;
    for (int i = 0; i < fx.library.clip_count(); i += stride) {
      const Clip& clip = fx.library.clip(i);
      CAPTURE(std::string(clip.name()));
      double rms[2] = {0.0, 0.0};
      for (int pushable = 0; pushable < 2; ++pushable) {
        ResponseModel model;
        model.ragdoll.pushable = pushable == 1;
        auto begun =
            PhysicalResponse::begin(model, skeleton, fx.body, clip_model_at(skeleton, clip, 0.0f),
                                    clip_model_at(skeleton, clip, -kStep));
        REQUIRE_OK(begun);
        double sum = 0.0;
        long count = 0;
        const int steps = static_cast<int>(std::ceil(clip.duration() / kStep));
        for (int k = 1; k <= steps; ++k) {
          (*begun)->step(clip_model_at(skeleton, clip, static_cast<float>(k) * kStep));
          for (Segment s : all_segments()) {
            const double e = (*begun)->ragdoll().joint_error(s) * 180.0 / std::numbers::pi;
            sum += e * e;
            ++count;
          }
        }
        rms[pushable] = std::sqrt(sum / static_cast<double>(count));
      }
      // The held body's bound (tests/physics/ragdoll_tests.cpp), and never far worse than it
      // (the exaggerated pelvis twists lag most, 2.3 against 0.3 degrees: the feet turn the body
      // about the vertical no harder than they tip it).
      CHECK(rms[1] <= 3.0);
      CHECK(rms[1] <= rms[0] + 2.5);
      worst_rms = std::max(worst_rms, rms[1]);
      worst_held = std::max(worst_held, rms[0]);
    }
    MESSAGE("tracking every clip: worst clip RMS " << worst_rms << " deg pushable, " << worst_held
                                                   << " deg held");
  }

  TEST_CASE("pushable body: a light ball never makes the character step") {
    const Fixture& fx = fixture();
    const Clip& idle = fx.library.clip(fx.library.idle_index());
    // A football (0.45 kg) at up to 20 m/s and a 1 kg ball at up to 10 m/s, at the pelvis, chest
    // and head from the front, back and sides: the capture point stays within a foot's length.
    int hits = 0;
    for (float mass : {0.45f, 1.0f}) {
      for (float speed : {5.0f, 10.0f, 20.0f}) {
        if (mass > 0.5f && speed > 10.0f) continue;
        for (float height : {0.95f, 1.25f, 1.6f}) {
          for (int side = 0; side < 4; ++side) {
            const float a = 0.5f * std::numbers::pi_v<float> * static_cast<float>(side);
            ThreatDef ball = chest_ball(mass, speed);
            const Vec3 from(std::sin(a), 0.0f, std::cos(a));
            ball.position = Vec3(0.0f, height, 0.0f) + 0.6f * from;
            ball.velocity = -speed * from;
            const HitRun r = run_hit(idle, 0.0f, &ball, 1.0f);
            hits += r.contact ? 1 : 0;
            CAPTURE(mass);
            CAPTURE(speed);
            CAPTURE(height);
            CAPTURE(side);
            CHECK(r.steps_taken == 0);
            CHECK(r.final_state == StanceState::kStanding);
            CHECK(r.capture_outside < fixture_foot_length());
          }
        }
      }
    }
    CHECK(hits >= 48);
  }

  TEST_CASE("pushable body: a push past the feet by more than a foot's length steps") {
    const Fixture& fx = fixture();
    const Clip& idle = fx.library.clip(fx.library.idle_index());
    for (int side = 0; side < 4; ++side) {
      CAPTURE(side);
      const float a = 0.5f * std::numbers::pi_v<float> * static_cast<float>(side);
      const Vec3 push = -kSteppingPush * Vec3(std::sin(a), 0.0f, std::cos(a));
      const HitRun r = run_hit(idle, 0.0f, nullptr, 1.5f, 0.1f, push);
      CHECK(r.capture_outside > fixture_foot_length());
      CHECK(r.steps_taken >= 1);
      CHECK(r.final_state == StanceState::kStanding);
      // It ends where the step took it, toward the push, not back on its spot.
      CHECK(r.displacement.dot(push.normalized()) > 0.1f);
      CHECK(r.worst_slide <= 0.002f);  // the standing foot stays where it stands
      CHECK(r.finite);
    }
  }

  TEST_CASE("pushable body: a push no step can catch fells the body, and it stays down") {
    const Fixture& fx = fixture();
    const Clip& idle = fx.library.clip(fx.library.idle_index());
    const HitRun r = run_hit(idle, 0.0f, nullptr, 2.5f, 0.1f, Vec3(0.0f, 0.0f, -kFellingPush));
    CHECK(r.final_state == StanceState::kFallen);
    CHECK(r.steps_taken == 0);
    CHECK(r.finite);
    // The body lies on the floor: its centre of mass far below standing height.
    CHECK(r.final_com.y() < 0.4f);
  }

  TEST_CASE("pushable body: random hits keep unstruck planted feet in place and the body whole") {
    const Fixture& fx = fixture();
#if defined(FLINCH_SANITIZED_TESTS)
    const int impacts = 100;  // the release suite runs all 10,000
#else
    const int impacts = 10000;
#endif
    SplitMix64 rng{777};
    std::vector<float> slides, sinks, ankle_gaps;
    int stepped = 0, fell = 0;
    float worst_w = 0.0f, worst_gap = 0.0f;
    for (int k = 0; k < impacts; ++k) {
      // The range: 0.2 to 5 kg at 5 to 20 m/s.
      testing::RandomHit hit = testing::random_hit(fx, rng, 0.2f, 5.0f, 5.0f, 20.0f);
      testing::aim_ball(hit);
      const HitRun r =
          run_hit(*hit.clip, hit.start, &hit.ball, 0.6f);  // the steps come within 0.5 s
      REQUIRE_MESSAGE(r.finite, "hit " << k);
      stepped += r.steps_taken > 0 ? 1 : 0;
      fell += r.final_state == StanceState::kFallen ? 1 : 0;
      slides.push_back(r.worst_slide);
      sinks.push_back(r.worst_penetration);
      ankle_gaps.push_back(r.worst_planted_ankle_gap);
      worst_w = std::max(worst_w, r.worst_angular_speed);
      worst_gap = std::max(worst_gap, r.worst_gap);
    }
    auto mm = [](std::vector<float> v, double q) {
      std::sort(v.begin(), v.end());
      return 1000.0f * v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
    };
    MESSAGE(impacts << " hits: " << stepped << " stepped, " << fell << " fell; unstruck planted "
                    << "foot slide median " << mm(slides, 0.5) << " mm, p90 " << mm(slides, 0.9)
                    << ", p99 " << mm(slides, 0.99) << ", worst " << mm(slides, 1.0)
                    << "; floor penetration median " << mm(sinks, 0.5) << " mm, p90 "
                    << mm(sinks, 0.9) << ", p99 " << mm(sinks, 0.99) << ", worst " << mm(sinks, 1.0)
                    << "; planted ankle gap median " << mm(ankle_gaps, 0.5) << " mm, p99 "
                    << mm(ankle_gaps, 0.99) << ", worst " << mm(ankle_gaps, 1.0)
                    << "; body angular speed worst " << worst_w << " rad/s; joint gap worst "
                    << 1000.0f * worst_gap << " mm");
    // The bounds (docs/decisions.md, "The pushable body"): no unstruck planted foot
    // slides more than 2 mm (the weld is kept after each step: Ragdoll::keep_planted_feet; the
    // weld alone let the worst slide 3.6 mm), no body shows below the floor by more than 5 mm
    // (Ragdoll::keep_above_floor), and no body outruns 250 rad/s. What the kept foot gives up
    // goes into its ankle: the pivots part no more than they did before the weld was kept
    // (median 3.1 mm, p99 16.6, worst 42 mm), held here to 25 mm in 99 hits of 100.
    CHECK(mm(slides, 1.0) <= 2.0f);
    CHECK(mm(ankle_gaps, 0.99) <= 25.0f);
    CHECK(mm(sinks, 1.0) <= 5.0f);
    CHECK(worst_w <= 250.0f);
    CHECK(stepped > 0);
    CHECK(fell > 0);
  }

#if FLINCH_HAVE_TOOLS
  // The sheets of docs/stance/ (copied from the build folder when the stance changes): what an
  // animator judges the step and the fall by.
  TEST_CASE("pushable body: filmstrips of a caught push and a fall") {
    const Fixture& fx = fixture();
    const Skeleton& skeleton = fx.library.skeleton();
    const Clip& idle = fx.library.clip(fx.library.idle_index());
    const std::filesystem::path dir = std::filesystem::path(FLINCH_BINARY_DIR) / "stance";
    std::filesystem::create_directories(dir);
    struct Sheet {
      const char* name;
      Vec3 push;
      float seconds;
    };
    for (const Sheet& sheet : {Sheet{"push_back_80Ns_steps", Vec3(0, 0, -kSteppingPush), 1.2f},
                               Sheet{"push_left_80Ns_steps", Vec3(kSteppingPush, 0, 0), 1.2f},
                               Sheet{"push_back_250Ns_falls", Vec3(0, 0, -kFellingPush), 1.6f}}) {
      auto begun = PhysicalResponse::begin(pushable_model(), skeleton, fx.body,
                                           clip_model_at(skeleton, idle, 0.0f),
                                           clip_model_at(skeleton, idle, -kStep));
      REQUIRE_OK(begun);
      PhysicalResponse& response = **begun;
      std::vector<Pose> poses;
      std::vector<float> times;
      const int steps = static_cast<int>(std::lround(sheet.seconds / kStep));
      for (int i = 1; i <= steps; ++i) {
        const std::vector<Transform> target =
            clip_model_at(skeleton, idle, static_cast<float>(i) * kStep);
        if (i == 24) {
          const Transform chest = response.ragdoll().body_transform(Segment::kChest);
          response.apply_host_impulse(Segment::kChest, chest.translation, sheet.push);
        }
        response.step(target);
        if (i % 4 == 0) {
          poses.emplace_back(skeleton.joint_count());
          response.ragdoll().read_pose(skeleton, target, poses.back());
          times.push_back(static_cast<float>(i) * kStep);
        }
      }
      tools::FilmstripStyle style;
      style.frame_count = 10;
      style.title = std::string("pushable body: ") + sheet.name;
      style.subtitle = std::string("chest push at 0.1 s; ends ") +
                       to_string(response.stance().state()) + " after " +
                       std::to_string(response.stance().steps_taken()) + " step(s)";
      const std::filesystem::path png = dir / (std::string(sheet.name) + ".png");
      REQUIRE_OK(tools::render_pose_filmstrip(skeleton, poses, times, style, png));
      CHECK(std::filesystem::file_size(png) > 10000);
    }
  }
#endif
}

}  // namespace flinch
