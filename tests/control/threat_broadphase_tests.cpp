// SPDX-License-Identifier: MIT
// The broadphase never hides a threat a character's own cull would let through, keeps each list
// in slot order, and does leave out the threats that are far away.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "runtime/control/threat_broadphase.h"
#include "runtime/core/random.h"
#include "runtime/response/threat_sweep.h"

namespace flinch {
namespace {

TEST_SUITE("control") {
  TEST_CASE("broadphase: every threat a character's cull keeps is a candidate, in slot order") {
    SplitMix64 rng(42);
    std::vector<Vec3> pelvis;
    for (int i = 0; i < 300; ++i) {
      pelvis.push_back(Vec3(rng.uniform(-60.0f, 60.0f), 0.95f, rng.uniform(-60.0f, 60.0f)));
    }
    ThreatMap threats;
    for (int i = 0; i < 400; ++i) {
      SceneThreat t;
      t.ball.radius = rng.uniform(0.02f, 0.4f);
      t.ball.position =
          Vec3(rng.uniform(-80.0f, 80.0f), rng.uniform(0.1f, 3.0f), rng.uniform(-80.0f, 80.0f));
      t.ball.velocity =
          Vec3(rng.uniform(-30.0f, 30.0f), rng.uniform(-5.0f, 5.0f), rng.uniform(-30.0f, 30.0f));
      if (i % 7 == 0) t.ball.velocity.x() = t.ball.velocity.z() = 0.0f;  // falling straight
      if (i % 11 == 0) t.holder = 1;                                     // held: never listed
      REQUIRE(threats.insert(t));
    }
    const float horizon = 1.6f, reach = kBodyReach + 0.25f;
    ThreatBroadphase broadphase;
    broadphase.build(threats, pelvis, horizon, reach);
    size_t listed = 0, kept = 0;
    for (size_t c = 0; c < pelvis.size(); ++c) {
      const std::span<const SlotId> list = broadphase.candidates(c);
      CHECK(std::is_sorted(list.begin(), list.end(),
                           [](SlotId a, SlotId b) { return slot_index(a) < slot_index(b); }));
      listed += list.size();
      threats.for_each([&](SlotId id, const SceneThreat& t) {
        const bool near =
            std::isfinite(horizontal_entry_time(t.ball, pelvis[c], reach + t.ball.radius, horizon));
        const bool in_list = std::find(list.begin(), list.end(), id) != list.end();
        if (t.holder != 0) {
          CHECK_FALSE(in_list);
          return;
        }
        if (near) {
          ++kept;
          CHECK_MESSAGE(in_list, "character " << c << " threat " << id);
        }
      });
    }
    MESSAGE(kept << " near pairs, " << listed << " listed of " << pelvis.size() * threats.size());
    CHECK(kept > 20);                                     // the test sees near pairs at all
    CHECK(listed < pelvis.size() * threats.size() / 10);  // and the far ones are left out
  }

  TEST_CASE("broadphase: no characters or no threats give empty lists") {
    ThreatMap threats;
    ThreatBroadphase broadphase;
    const std::vector<Vec3> one{Vec3::Zero()};
    broadphase.build(threats, one, 1.0f, 2.0f);
    CHECK(broadphase.candidates(0).empty());
    SceneThreat t;
    REQUIRE(threats.insert(t));
    broadphase.build(threats, {}, 1.0f, 2.0f);
    broadphase.build(threats, one, 1.0f, 2.0f);
    CHECK(broadphase.candidates(0).size() == 1);
  }
}

}  // namespace
}  // namespace flinch
