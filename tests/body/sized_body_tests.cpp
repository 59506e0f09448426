// SPDX-License-Identifier: MIT
// A character's own size and proportions: the library's clips on its skeleton, its body model.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "runtime/anim/pose.h"
#include "runtime/body/capsule_distance.h"
#include "runtime/body/sized_body.h"
#include "tests/support/default_character.h"

namespace flinch {
namespace {

using testing::shared_default_character;

std::vector<Vec3> scaled(std::vector<Vec3> offsets, float s) {
  for (Vec3& o : offsets) o *= s;
  return offsets;
}

// The lowest point of the body's capsules at the clip's first frame.
float lowest_point(const SizedBody& sized, const Clip& clip) {
  Pose pose(sized.library.skeleton().joint_count());
  clip.sample(0.0f, pose);
  std::vector<Transform> model(static_cast<size_t>(kRoleCount));
  local_to_model(sized.library.skeleton(), pose, model);
  const PlacedCapsules capsules = place_capsules(sized.body, model);
  float lowest = INFINITY;
  for (size_t i = 0; i < capsules.a.size(); ++i) {
    lowest = std::min(
        {lowest, capsules.a[i].y() - capsules.radius[i], capsules.b[i].y() - capsules.radius[i]});
  }
  return lowest;
}

TEST_SUITE("sized_body") {
  TEST_CASE("the library's own offsets give back the library's skeleton, clips and body") {
    const auto& c = shared_default_character();
    const std::vector<Vec3> own = role_offsets_of(c.library.skeleton());
    auto sized = size_body(c.library, own);
    REQUIRE(sized.ok());
    CHECK(sized->size_scale == doctest::Approx(1.0f).epsilon(1e-5));
    CHECK(sized->root_scale == doctest::Approx(1.0f).epsilon(1e-5));
    for (int j = 0; j < kRoleCount; ++j) {
      CAPTURE(j);
      const Vec3 d = sized->library.skeleton().bind_local(j).translation -
                     c.library.skeleton().bind_local(j).translation;
      CHECK(d.norm() < 1e-5f);
    }
    CHECK(sized->body.total_mass() == doctest::Approx(c.body.total_mass()).epsilon(1e-4));
    REQUIRE(sized->library.clip_count() == c.library.clip_count());
    for (int i = 0; i < c.library.clip_count(); ++i) {
      CHECK(sized->library.clip(i).name() == c.library.clip(i).name());
    }
  }

  TEST_CASE("a scaled skeleton scales the body, the mass, the root travel; the soles stay down") {
    const auto& c = shared_default_character();
    const std::vector<Vec3> own = role_offsets_of(c.library.skeleton());
    const Clip& idle = c.library.clip(c.library.idle_index());
    for (float s : {0.6f, 1.3f}) {
      CAPTURE(s);
      auto sized = size_body(c.library, scaled(own, s));
      REQUIRE(sized.ok());
      CHECK(sized->size_scale == doctest::Approx(s).epsilon(1e-4));
      CHECK(sized->root_scale == doctest::Approx(s).epsilon(1e-4));
      CHECK(sized->body.total_mass() == doctest::Approx(70.0f * s * s * s).epsilon(1e-3));
      const Clip& sized_idle = sized->library.clip(sized->library.idle_index());
      const Vec3 root = idle.root_translation(5) * s;
      CHECK((sized_idle.root_translation(5) - root).norm() < 1e-5f);
      // Capsules scale with the bones: the head's radius too.
      CHECK(sized->body.segment(Segment::kHead).capsule.radius ==
            doctest::Approx(c.body.segment(Segment::kHead).capsule.radius * s).epsilon(1e-4));
      // Standing, the lowest point of the body is on the floor, as the library's is.
      CHECK(std::abs(lowest_point(*sized, sized_idle)) < 0.01f * s + 1e-3f);
    }
  }

  TEST_CASE("other proportions: long legs raise the pelvis and the root, the soles stay down") {
    const auto& c = shared_default_character();
    std::vector<Vec3> offsets = role_offsets_of(c.library.skeleton());
    for (Role r : {Role::kShinL, Role::kShinR, Role::kFootL, Role::kFootR}) {
      offsets[static_cast<size_t>(index_of(r))] *= 1.25f;
    }
    auto sized = size_body(c.library, offsets);
    REQUIRE(sized.ok());
    CHECK(sized->root_scale > 1.05f);
    CHECK(sized->size_scale > 1.02f);
    CHECK(sized->size_scale < sized->root_scale);  // the trunk did not grow
    CHECK(std::abs(lowest_point(*sized, sized->library.clip(sized->library.idle_index()))) <
          0.015f);
  }

  TEST_CASE("offsets that make no body are refused, naming the bone") {
    const auto& c = shared_default_character();
    std::vector<Vec3> offsets = role_offsets_of(c.library.skeleton());
    offsets[static_cast<size_t>(index_of(Role::kToeL))] = Vec3::Zero();  // toe on the ankle
    auto sized = size_body(c.library, offsets);
    REQUIRE_FALSE(sized.ok());
    CHECK(sized.error().message.find("foot_l") != std::string::npos);
    offsets = role_offsets_of(c.library.skeleton());
    offsets[3].x() = NAN;
    sized = size_body(c.library, offsets);
    REQUIRE_FALSE(sized.ok());
    CHECK(sized.error().message.find("neck") != std::string::npos);
    offsets.resize(5);
    CHECK_FALSE(size_body(c.library, offsets).ok());
  }
}

}  // namespace
}  // namespace flinch
