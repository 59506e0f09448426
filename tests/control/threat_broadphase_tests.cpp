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

// A random scene of `characters` pelvises and `count` threats (some falling straight down, some
// held) over a square of `half` metres either side of the origin.
struct RandomScene {
  std::vector<Vec3> pelvis;
  ThreatMap threats;
};
RandomScene random_scene(int characters, int count, float half, uint64_t seed) {
  SplitMix64 rng(seed);
  RandomScene scene;
  for (int i = 0; i < characters; ++i) {
    scene.pelvis.push_back(Vec3(rng.uniform(-half, half), 0.95f, rng.uniform(-half, half)));
  }
  const float wide = 1.3f * half;
  for (int i = 0; i < count; ++i) {
    SceneThreat t;
    t.ball.radius = rng.uniform(0.02f, 0.4f);
    t.ball.position =
        Vec3(rng.uniform(-wide, wide), rng.uniform(0.1f, 3.0f), rng.uniform(-wide, wide));
    t.ball.velocity =
        Vec3(rng.uniform(-30.0f, 30.0f), rng.uniform(-5.0f, 5.0f), rng.uniform(-30.0f, 30.0f));
    if (i % 7 == 0) t.ball.velocity.x() = t.ball.velocity.z() = 0.0f;  // falling straight
    if (i % 11 == 0) t.holder = 1;                                     // held: never listed
    REQUIRE(scene.threats.insert(t));
  }
  return scene;
}

struct ListCount {
  size_t kept = 0;    // pairs a character's own cull lets through
  size_t listed = 0;  // pairs in the lists
};

// Every threat a character's own cull keeps is in its list, in slot order; held ones never are.
ListCount check_lists(const RandomScene& scene, float horizon, float reach) {
  ThreatBroadphase broadphase;
  broadphase.build(scene.threats, scene.pelvis, horizon, reach);
  ListCount count;
  for (size_t c = 0; c < scene.pelvis.size(); ++c) {
    const std::span<const SlotId> list = broadphase.candidates(c);
    CHECK(std::is_sorted(list.begin(), list.end(),
                         [](SlotId a, SlotId b) { return slot_index(a) < slot_index(b); }));
    count.listed += list.size();
    scene.threats.for_each([&](SlotId id, const SceneThreat& t) {
      const bool near = std::isfinite(
          horizontal_entry_time(t.ball, scene.pelvis[c], reach + t.ball.radius, horizon));
      const bool in_list = std::find(list.begin(), list.end(), id) != list.end();
      if (t.holder != 0) {
        CHECK_FALSE(in_list);
        return;
      }
      if (near) {
        ++count.kept;
        CHECK_MESSAGE(in_list, "character " << c << " threat " << id);
      }
    });
  }
  return count;
}

TEST_SUITE("control") {
  TEST_CASE("broadphase: every threat a character's cull keeps is a candidate, in slot order") {
    const RandomScene scene = random_scene(300, 400, 60.0f, 42);
    const ListCount count = check_lists(scene, 1.6f, kBodyReach + 0.25f);
    const size_t pairs = scene.pelvis.size() * scene.threats.size();
    MESSAGE(count.kept << " near pairs, " << count.listed << " listed of " << pairs);
    CHECK(count.kept > 20);            // the test sees near pairs at all
    CHECK(count.listed < pairs / 10);  // and the far ones are left out
  }

  TEST_CASE("broadphase: a scene of a few pairs, tested without the grid, lists the same") {
    static_assert(6 * 10 <= 64, "the scene must stay within the direct test's pair count");
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const RandomScene scene = random_scene(6, 10, 6.0f, seed);
      (void)check_lists(scene, 1.6f, kBodyReach + 0.25f);
    }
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
