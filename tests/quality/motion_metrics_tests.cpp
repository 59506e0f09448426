// SPDX-License-Identifier: MIT
// The offline motion metrics on motions built by hand, whose answers are known: a still stance
// has no slide, no flight and its soles on the floor; a stance dragged sideways slides by exactly
// the distance it was dragged; a stance sunk into the floor or lifted off it is reported as such.
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>

#include <array>
#include <vector>

#include "editor_tools/lib/quality/motion_metrics.h"
#include "tests/support/grounded_stance.h"

namespace flinch::tools {
namespace {

constexpr float kDt = 1.0f / 60.0f;

using Stance = testing::GroundedStance;

}  // namespace

TEST_SUITE("quality.motion_metrics") {
  TEST_CASE("a still stance: both feet planted throughout, no slide, soles on the floor") {
    const Stance s;
    const ModelFrames still = s.frames(12, [](int) { return Vec3::Zero(); });
    const auto contacts = contact_flags(still, s.sole);
    for (const auto& frame : contacts) {
      CHECK(frame[kLeftFoot]);
      CHECK(frame[kRightFoot]);
    }
    const std::vector<FootPlant> plants = detect_plants(contacts);
    REQUIRE(plants.size() == 2);
    for (const FootPlant& p : plants) {
      CHECK(p.first == 0);
      CHECK(p.last == 11);
    }
    CHECK(planted_slide(still, plants).max_m == 0.0f);
    CHECK(lowest_sole(still, s.sole).lowest_m == doctest::Approx(0.0f));
    const FlightMeasure air = flight(contacts, kDt);
    CHECK(air.longest_s == 0.0f);
    CHECK(air.total_s == 0.0f);
  }

  TEST_CASE("a stance dragged 1 cm a frame along x slides by the whole drag") {
    const Stance s;
    const ModelFrames dragged =
        s.frames(11, [](int f) { return Vec3(0.01f * static_cast<float>(f), 0.0f, 0.0f); });
    const auto contacts = contact_flags(dragged, s.sole);
    const std::vector<FootPlant> plants = detect_plants(contacts);
    REQUIRE(plants.size() == 2);  // height alone decides contact: a skating foot is planted
    const SlideMeasure slide = planted_slide(dragged, plants);
    CHECK(slide.max_m == doctest::Approx(0.10f).epsilon(1e-4));
    CHECK(slide.first == 0);
    CHECK(slide.last == 10);
    // A diagonal drag is measured on the ground plane: 3 cm by 4 cm is 5 cm, the height ignored.
    const ModelFrames diagonal =
        s.frames(2, [](int f) { return f == 0 ? Vec3::Zero() : Vec3(0.03f, 0.002f, 0.04f); });
    const std::vector<FootPlant> both = detect_plants(contact_flags(diagonal, s.sole));
    REQUIRE(both.size() == 2);
    CHECK(planted_slide(diagonal, both).max_m == doctest::Approx(0.05f).epsilon(1e-4));
  }

  TEST_CASE("sinking into the floor is the lowest sole; lifting off it is flight") {
    const Stance s;
    const ModelFrames sunk =
        s.frames(3, [](int f) { return Vec3(0.0f, -0.01f * static_cast<float>(f), 0.0f); });
    const GroundMeasure lowest = lowest_sole(sunk, s.sole);
    CHECK(lowest.lowest_m == doctest::Approx(-0.02f).epsilon(1e-3));
    CHECK(lowest.frame == 2);

    // Frames 4..8 (five frames) 10 cm up: neither foot in contact there.
    const ModelFrames hop =
        s.frames(12, [](int f) { return Vec3(0.0f, f >= 4 && f <= 8 ? 0.10f : 0.0f, 0.0f); });
    const auto contacts = contact_flags(hop, s.sole);
    CHECK(!contacts[6][kLeftFoot]);
    CHECK(!contacts[6][kRightFoot]);
    CHECK(contacts[3][kLeftFoot]);
    CHECK(contacts[9][kRightFoot]);
    const FlightMeasure air = flight(contacts, kDt);
    CHECK(air.longest_s == doctest::Approx(5.0f * kDt));
    CHECK(air.first == 4);
    CHECK(air.last == 8);
    CHECK(detect_plants(contacts).size() == 4);  // each foot: before and after the hop
  }

  TEST_CASE("the centre of mass of a symmetric stance is inside both feet, outside one") {
    const Stance s;
    const ModelFrames still = s.frames(3, [](int) { return Vec3::Zero(); });
    const auto contacts = contact_flags(still, s.sole);
    const SupportMeasure inside = support_margin(s.body, still, contacts, s.sole);
    CHECK(inside.frames_checked == 3);
    CHECK(inside.min_margin_m > 0.0f);
    // Standing on the left foot alone (flags made by hand): the COM, between the feet, lies
    // outside that one footprint.
    const std::vector<std::array<bool, 2>> left_only(still.size(), {true, false});
    const SupportMeasure single = support_margin(s.body, still, left_only, s.sole, true);
    CHECK(single.frames_checked == 3);
    CHECK(single.min_margin_m < 0.0f);
    // The polygon measure on its own: a unit square (the inner point dropped from the hull).
    const std::vector<Vec2> square =
        convex_hull({Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1), Vec2(0.5f, 0.5f)});
    CHECK(square.size() == 4);
    CHECK(signed_distance_inside(square, Vec2(0.5f, 0.5f)) == doctest::Approx(0.5f));
    CHECK(signed_distance_inside(square, Vec2(0.5f, 1.25f)) == doctest::Approx(-0.25f));
  }

  TEST_CASE("joint distances: zero between a motion and itself, the offset between shifted ones") {
    const Stance s;
    const ModelFrames a = s.frames(5, [](int) { return Vec3::Zero(); });
    const ModelFrames b = s.frames(5, [](int) { return Vec3(0.0f, 0.0f, 0.25f); });
    CHECK(max_joint_distance(a[0], a[0]) == 0.0f);
    CHECK(max_joint_distance(a[0], b[0]) == doctest::Approx(0.25f));
    CHECK(mean_joint_distance(a, a) == 0.0f);
    CHECK(mean_joint_distance(a, b) == doctest::Approx(0.25f));
  }
}

}  // namespace flinch::tools
#endif  // FLINCH_HAVE_TOOLS
