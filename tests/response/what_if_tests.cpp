// SPDX-License-Identifier: MIT
// What-if simulations (issue 5): determinism across runs and threads, the damage metric's
// sanity, bad input, and the fast path's agreement with full simulation.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <thread>
#include <vector>

#include "runtime/body/capsule_distance.h"
#include "runtime/core/random.h"
#include "runtime/io/library_archive.h"
#include "runtime/response/what_if.h"
#include "support/default_library.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

struct Fixture {
  Library library;
  BodyModel body;
  WhatIfContext context;
};

const Fixture& fixture() {
  static const Fixture* f = [] {
    Library lib = testing::load_default_library();
    BodyModel body = BodyModel::build(lib.skeleton()).value();
    // Leaked on purpose: the context points into the library and body, so they never move.
    auto* out = new Fixture{std::move(lib), body, {}};
    auto ctx = make_what_if_context(out->library, out->body);
    REQUIRE(ctx.ok());
    out->context = std::move(ctx).value();
    return out;
  }();
  return *f;
}

constexpr float kTransitionStep = 1.0f / 240.0f;  // the physics step the motion is sampled at

// Plans a transition from each of `sources(clip)` into every clip but the idle, for each apex,
// and hands `visit(pose, t)` its pose at every physics step of its first 1.5 s. A transition from
// the idle must plan; a re-plan the synthesis refuses is never played, and is skipped.
template <typename Sources, typename Visit>
void for_each_transition_step(const Fixture& fx, std::initializer_list<float> apexes,
                              Sources&& sources, Visit&& visit) {
  const Library& lib = fx.library;
  SynthesisScratch scratch(lib.skeleton().joint_count());
  Pose pose(lib.skeleton().joint_count());
  for (int clip = 0; clip < lib.clip_count(); ++clip) {
    if (lib.clip(clip).tags().is_idle) continue;
    for (const ClipPlayback& from : sources(clip)) {
      for (float apex : apexes) {
        TransitionTiming timing = fx.context.model.timing;
        timing.apex_at = apex;
        auto tr = Transition::plan(fx.context.rig(), from, lib.clip(clip), 0.0f, timing, scratch);
        if (!tr.ok()) {
          CHECK_FALSE(from.clip->tags().is_idle);
          continue;
        }
        for (int k = 0; static_cast<float>(k) * kTransitionStep <= 1.5f; ++k) {
          const float t = static_cast<float>(k) * kTransitionStep;
          tr->evaluate(t, scratch, pose);
          visit(pose, t);
        }
      }
    }
  }
}

int find_clip(const Library& lib, std::string_view name) {
  for (int i = 0; i < lib.clip_count(); ++i) {
    if (lib.clip(i).name() == name) return i;
  }
  FAIL("no clip " << name);
  return -1;
}

// A ball thrown from `distance` at `height`, from the direction `azimuth` (0 = in front), aimed
// at `target` with a horizontal `offset` to its side, at `speed`.
Scenario throw_at(const Vec3& target, float azimuth, float distance, float speed, float offset,
                  float mass = 0.45f) {
  Scenario s;
  const Vec3 dir(std::sin(azimuth), 0.0f, std::cos(azimuth));
  const Vec3 side(dir.z(), 0.0f, -dir.x());
  s.ball.mass = mass;
  s.ball.position = target + distance * dir;
  const Vec3 aim = target + offset * side;
  // Aim so that gravity brings it onto the aim point: v = d / t + g t / 2 upward.
  const float t = distance / speed;
  s.ball.velocity = (aim - s.ball.position) / t + Vec3(0.0f, 0.5f * 9.81f * t, 0.0f);
  s.impact_time = t;
  s.duration = std::min(t + 0.5f, 2.5f);
  return s;
}

bool same_ledger(const ImpulseLedger& a, const ImpulseLedger& b) {
  for (size_t i = 0; i < kSegmentCount; ++i) {
    if (std::memcmp(a.impulse[i].data(), b.impulse[i].data(), 3 * sizeof(float)) != 0) return false;
  }
  return a.contact == b.contact && a.first_contact_segment == b.first_contact_segment &&
         std::memcmp(&a.first_contact_time, &b.first_contact_time, sizeof(float)) == 0 &&
         std::memcmp(a.first_contact_point.data(), b.first_contact_point.data(),
                     3 * sizeof(float)) == 0;
}

}  // namespace

TEST_SUITE("physics") {
  TEST_CASE("what-if: a ball at the face of an idling character hits the head") {
    const Fixture& fx = fixture();
    // Seen 6 m away at 9 m/s: 0.67 s to impact, time enough for the duck to reach its apex.
    const Scenario s = throw_at(Vec3(0.0f, 1.62f, 0.0f), 0.0f, 6.0f, 9.0f, 0.0f);
    auto idle = simulate(fx.context, s, Candidate{});
    REQUIRE_OK(idle);
    CHECK(idle->contact);
    CHECK(idle->contact_segment == index_of(Segment::kHead));
    CHECK(idle->impulse[static_cast<size_t>(index_of(Segment::kHead))] > 1.0f);
    CHECK(idle->damage > 1.0f);
    // A deep duck gets the head out of the way: far less damage.
    auto duck =
        simulate(fx.context, s, Candidate{find_clip(fx.library, "duck_head_front_exaggerated")});
    REQUIRE(duck.ok());
    MESSAGE("head-on ball: idle damage " << idle->damage << ", exaggerated duck " << duck->damage);
    CHECK(duck->damage < idle->damage);
  }

  TEST_CASE(
      "what-if: a ball that misses does no damage; keep idling costs only the idle's effort") {
    const Fixture& fx = fixture();
    const Scenario miss = throw_at(Vec3(0.0f, 1.2f, 0.0f), 0.5f, 4.0f, 10.0f, 1.5f);
    for (bool fast : {false, true}) {
      auto r = simulate(fx.context, miss, Candidate{}, WhatIfOptions{fast});
      REQUIRE(r.ok());
      CHECK(!r->contact);
      CHECK(r->impact_damage == 0.0f);
      CHECK(r->damage == 0.0f);        // and keeping idling costs no effort
      if (fast) CHECK(!r->simulated);  // the sweep proved it: no physics ran
    }
  }

  TEST_CASE(
      "what-if: the same scenario gives a bit-identical ledger, repeated and on two threads") {
    const Fixture& fx = fixture();
    const Scenario s = throw_at(Vec3(0.1f, 1.1f, 0.0f), 0.8f, 3.0f, 15.0f, 0.0f);
    const Candidate block{find_clip(fx.library, "arm_block_trunk_front_mild")};
    const WhatIfOptions full{false};
    auto a = simulate(fx.context, s, block, full);
    auto b = simulate(fx.context, s, block, full);
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    CHECK(a->contact);
    CHECK(same_ledger(a->ledger, b->ledger));
    std::optional<WhatIfResult> c, d;
    std::thread t1([&] { c = simulate(fx.context, s, block, full).value(); });
    std::thread t2([&] { d = simulate(fx.context, s, block, full).value(); });
    t1.join();
    t2.join();
    CHECK(same_ledger(a->ledger, c->ledger));
    CHECK(same_ledger(a->ledger, d->ledger));
  }

  TEST_CASE("what-if: bad scenarios and candidates are refused with a message") {
    const Fixture& fx = fixture();
    Scenario s = throw_at(Vec3(0.0f, 1.2f, 0.0f), 0.0f, 3.0f, 10.0f, 0.0f);
    Scenario nan = s;
    nan.ball.velocity.x() = std::numeric_limits<float>::quiet_NaN();
    auto r = simulate(fx.context, nan, Candidate{});
    REQUIRE(!r.ok());
    CHECK(r.error().message.find("finite") != std::string::npos);
    auto bad_clip = simulate(fx.context, s, Candidate{fx.library.clip_count() + 3});
    REQUIRE(!bad_clip.ok());
    CHECK(bad_clip.error().message.find("candidate clip") != std::string::npos);
    auto idle_clip = simulate(fx.context, s, Candidate{fx.library.idle_index()});
    CHECK(!idle_clip.ok());
    Scenario heavy = s;
    heavy.ball.mass = 500.0f;
    CHECK(!simulate(fx.context, heavy, Candidate{}).ok());
  }

  TEST_CASE("pelvis_travel bounds how far every what-if motion moves the pelvis") {
    // The sweep skips frames while the ball is farther from the start pelvis than the body's
    // reach plus pelvis_travel; that is sound only if no transition moves the pelvis farther.
    const Fixture& fx = fixture();
    const Clip& idle = fx.library.clip(fx.library.idle_index());
    float worst = 0.0f;
    auto from_idle = [&](int) {
      return std::vector<ClipPlayback>{{&idle, 0.0f, 1.0f, Transform::identity()},
                                       {&idle, 1.7f, 1.0f, Transform::identity()},
                                       {&idle, 4.1f, 1.0f, Transform::identity()}};
    };
    std::optional<Vec3> start;
    for_each_transition_step(fx, {-1.0f, 0.25f, 0.9f}, from_idle, [&](const Pose& pose, float t) {
      if (t == 0.0f) start = pose.root_translation;
      worst = std::max(worst, (pose.root_translation - *start).norm());
    });
    MESSAGE("largest pelvis excursion of a what-if motion " << worst << " m, bound "
                                                            << fx.context.pelvis_travel << " m");
    CHECK(worst <= fx.context.pelvis_travel);
  }

  TEST_CASE("surface_speed bounds how fast every transition moves the body's surface") {
    // The claim sweep skips synthesising a step while the ball is farther from the body than
    // surface_speed allows; that is sound only if no point of the capsules moves faster, in a
    // transition from the idle or in a re-plan from one clip into another (whose blend moves
    // the body between two poses far apart: the fastest case), sampled at physics steps.
    const Fixture& fx = fixture();
    const Library& lib = fx.library;
    const Clip& idle = lib.clip(lib.idle_index());
    auto from_idle_and_a_clip = [&](int clip) {
      const int other = (clip * 7 + 3) % lib.clip_count();
      return std::vector<ClipPlayback>{{&idle, 1.7f, 1.0f, Transform::identity()},
                                       {&lib.clip(other), 0.2f, 1.0f, Transform::identity()}};
    };
    std::vector<Transform> model(static_cast<size_t>(lib.skeleton().joint_count()));
    std::optional<PlacedCapsules> last;
    float fastest = 0.0f;
    for_each_transition_step(
        fx, {-1.0f, 0.25f}, from_idle_and_a_clip, [&](const Pose& pose, float t) {
          local_to_model(lib.skeleton(), pose, model);
          const PlacedCapsules capsules = place_capsules(fx.body, model);
          if (t == 0.0f) last.reset();
          for (size_t i = 0; last && i < kSegmentCount; ++i) {
            const float moved =
                std::max((capsules.a[i] - last->a[i]).norm(), (capsules.b[i] - last->b[i]).norm());
            fastest = std::max(fastest, moved / kTransitionStep);
          }
          last = capsules;
        });
    MESSAGE("fastest capsule point of a transition " << fastest << " m/s, bound "
                                                     << fx.context.surface_speed << " m/s");
    CHECK(fastest <= fx.context.surface_speed);
  }

  TEST_CASE("fast path: agrees with full simulation on random scenario x candidate pairs") {
    const Fixture& fx = fixture();
#if defined(FLINCH_SANITIZED_TESTS)
    const int pairs = 60;  // the release suite runs 2,000
#else
    const int pairs = 2000;
#endif
    SplitMix64 rng{2026};
    int full_contacts = 0, skipped = 0, missed = 0, glancing_missed = 0;
    double worst_abs = 0.0, sum_abs = 0.0, sum_damage = 0.0;
    int outside = 0;
    const char* only = std::getenv("FLINCH_PAIR");
    for (int k = 0; k < pairs; ++k) {
      const Vec3 target(rng.uniform(-0.25f, 0.25f), rng.uniform(0.1f, 1.8f),
                        rng.uniform(-0.15f, 0.15f));
      const float azimuth = rng.uniform(0.0f, 2.0f * std::numbers::pi_v<float>);
      const float offset = rng.uniform(0.0f, 1.0f) < 0.3f ? rng.uniform(-1.2f, 1.2f) : 0.0f;
      Scenario s = throw_at(target, azimuth, rng.uniform(1.5f, 5.0f), rng.uniform(4.0f, 25.0f),
                            offset, rng.uniform(0.1f, 1.0f));
      s.start_phase = rng.uniform(0.0f, 8.0f);
      Candidate candidate;
      if (rng.uniform(0.0f, 1.0f) < 0.8f) {
        do {
          candidate.clip =
              static_cast<int>(rng.next() % static_cast<uint64_t>(fx.library.clip_count()));
        } while (fx.library.clip(candidate.clip).tags().is_idle);
      }
      if (only != nullptr && k != std::atoi(only)) continue;
      auto full = simulate(fx.context, s, candidate, WhatIfOptions{false});
      auto fast = simulate(fx.context, s, candidate, WhatIfOptions{true});
      REQUIRE(full.ok());
      REQUIRE(fast.ok());
      const float full_total = full->ledger.total_magnitude();
      if (full->contact) ++full_contacts;
      if (!fast->simulated) ++skipped;
      // Never "no contact" where the full simulation has a real one. The pushable body may lag
      // its motion by more than the sweep's margin where an exaggerated clip moves the pelvis
      // faster than the feet's friction can carry the body: a glancing touch (under 1 N·s) it
      // brings about is missed now and then (docs/decisions.md, "The pushable body").
      if (full_total > 0.05f && !fast->contact) {
        ++missed;
        if (full_total < 1.0f) ++glancing_missed;
        MESSAGE("pair " << k << ": full has " << full_total << " N s at " << full->contact_time
                        << " s on segment " << full->contact_segment << ", fast path none; ball at "
                        << s.ball.position.transpose() << " v " << s.ball.velocity.transpose()
                        << " r " << s.ball.radius << ", candidate " << candidate.clip);
      }
      const double diff = std::abs(static_cast<double>(fast->damage - full->damage));
      sum_abs += diff;
      worst_abs = std::max(worst_abs, diff);
      // Tolerance (docs/decisions.md, fast path): within 10 % of the damage plus 0.1 (a glancing
      // touch of a forearm) on at least 99.5 % of the pairs, and a mean difference under 1 % of
      // the mean damage. Not every pair: a contact is chaotic (a ball that grazes a moving arm
      // can end on either side of it when the ragdoll differs by a float rounding), and the
      // fast path's ragdoll starts later, so it differs by more than rounding.
      if (diff > 0.1 * std::max(full->damage, fast->damage) + 0.1) {
        ++outside;
        MESSAGE("pair " << k << " outside the tolerance: full " << full->damage << ", fast "
                        << fast->damage);
      }
      sum_damage += full->damage;
    }
    MESSAGE(pairs << " pairs: " << full_contacts << " with contact, fast path skipped physics in "
                  << skipped << ", missed " << missed << "; damage difference mean "
                  << sum_abs / pairs << ", worst " << worst_abs << ", outside the tolerance "
                  << outside);
    CHECK(missed == glancing_missed);
    CHECK(glancing_missed <= std::max(1, pairs / 1000));
    CHECK(outside * 200 <= pairs);
    CHECK(sum_abs <= 0.01 * sum_damage);
  }
}

}  // namespace flinch

namespace flinch {
namespace {

// A what-if run to its end in slices of `budget` modelled nanoseconds.
WhatIfResult run_in_slices(const Fixture& fx, const Scenario& s, const Candidate& c, int64_t budget,
                           int64_t& spent, int64_t& worst_slice) {
  auto run = WhatIfRun::start(fx.context, s, c);
  REQUIRE(run.ok());
  spent = 0;
  worst_slice = 0;
  while (!run->done()) {
    const int64_t used = run->advance(budget);
    worst_slice = std::max(worst_slice, used);
    spent += used;
  }
  CHECK(run->spent() == spent);
  REQUIRE(run->outcome().ok());
  return *run->outcome();
}

}  // namespace

TEST_SUITE("physics") {
  TEST_CASE("a what-if run in slices is the whole what-if, bit for bit, and costs the same") {
    const Fixture& fx = fixture();
#if defined(FLINCH_SANITIZED_TESTS)
    const int pairs = 12;
#else
    const int pairs = 120;
#endif
    SplitMix64 rng{77};
    int simulated = 0;
    int64_t largest_unit = 0;
    for (int k = 0; k < pairs; ++k) {
      const Vec3 target(rng.uniform(-0.25f, 0.25f), rng.uniform(0.1f, 1.8f), 0.0f);
      Scenario s = throw_at(target, rng.uniform(0.0f, 6.28f), rng.uniform(1.5f, 5.0f),
                            rng.uniform(4.0f, 20.0f), rng.uniform(0.0f, 1.0f) < 0.2f ? 0.8f : 0.0f);
      s.start_phase = rng.uniform(0.0f, 8.0f);
      Candidate candidate;
      if (k % 4 != 0) {
        do {
          candidate.clip =
              static_cast<int>(rng.next() % static_cast<uint64_t>(fx.library.clip_count()));
        } while (fx.library.clip(candidate.clip).tags().is_idle);
      }
      auto whole = simulate(fx.context, s, candidate);
      REQUIRE(whole.ok());
      simulated += whole->simulated ? 1 : 0;
      int64_t first_total = -1;
      // One unit of work a slice, a few, and a frame's worth.
      for (int64_t budget : {int64_t{1}, int64_t{150'000}, int64_t{1'000'000}}) {
        int64_t spent = 0, worst = 0;
        const WhatIfResult sliced = run_in_slices(fx, s, candidate, budget, spent, worst);
        CAPTURE(k);
        CAPTURE(budget);
        CHECK(same_ledger(sliced.ledger, whole->ledger));
        CHECK(std::memcmp(&sliced.damage, &whole->damage, sizeof(float)) == 0);
        CHECK(sliced.physics_steps == whole->physics_steps);
        CHECK(sliced.contact_segment == whole->contact_segment);
        CHECK(worst <= budget + WhatIfCost::kMaxOverrun);
        if (budget == 1) largest_unit = std::max(largest_unit, worst);
        // The cost is the work's, not the slicing's.
        if (first_total < 0) first_total = spent;
        CHECK(spent == first_total);
      }
    }
    CHECK(simulated > pairs / 4);  // the physics, not only the fast path, was sliced
    MESSAGE("largest unit of work: " << largest_unit << " modelled ns");
  }

  TEST_CASE("a what-if run refuses what simulate refuses") {
    const Fixture& fx = fixture();
    Scenario s;
    s.ball.position = Vec3(0.0f, 1.0f, 3.0f);
    s.ball.velocity = Vec3(0.0f, 0.0f, -8.0f);
    s.duration = std::numeric_limits<float>::quiet_NaN();
    CHECK_FALSE(WhatIfRun::start(fx.context, s, Candidate{}).ok());
    s.duration = 1.0f;
    const auto bad = WhatIfRun::start(fx.context, s, Candidate{fx.library.idle_index()});
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.error().message.find("candidate clip") != std::string::npos);
  }
}

}  // namespace flinch
