// SPDX-License-Identifier: MIT
// The transition measure on hand-made frames: a still stance scores zero everywhere; a support
// foot that skates is reported as the support foot's skate and not the other one's; a kink in a
// joint's path is a velocity jump of the size the kink has, at a boundary or inside.
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>

#include <vector>

#include "editor_tools/lib/quality/transition_metrics.h"
#include "tests/support/grounded_stance.h"

namespace flinch::tools {
namespace {

constexpr float kDt = 1.0f / 60.0f;

using Stance = testing::GroundedStance;

// Moves one joint (and only it) of every frame from `from` on by `by`: a foot that drifts while
// the rest of the body stays.
void shift_joint(ModelFrames& frames, Role joint, size_t from, const Vec3& by) {
  for (size_t f = from; f < frames.size(); ++f) {
    frames[f][static_cast<size_t>(index_of(joint))].translation += by;
  }
}

}  // namespace

TEST_SUITE("quality.transition_metrics") {
  TEST_CASE("a still stance: no skate, no penetration, COM inside, no velocity jump") {
    const Stance s;
    const ModelFrames still = s.frames(10, [](int) { return Vec3::Zero(); });
    const int boundaries[] = {3};
    const TransitionQuality q =
        measure_transition(s.body, s.sole, still, kDt, kLeftFoot, boundaries);
    CHECK(q.support_skate_m == 0.0f);
    CHECK(q.other_skate_m == 0.0f);
    CHECK(q.penetration_m == doctest::Approx(0.0f));
    CHECK(q.com_outside_m == 0.0f);
    CHECK(q.worst_boundary_jump_m_s == 0.0f);
    CHECK(q.interior_jump_m_s == 0.0f);
  }

  TEST_CASE("the support foot's skate is told apart from the other foot's") {
    const Stance s;
    ModelFrames frames = s.frames(10, [](int) { return Vec3::Zero(); });
    // The left foot and toe drift 3 mm along z from frame 5 on; the right one stays.
    shift_joint(frames, Role::kFootL, 5, Vec3(0.0f, 0.0f, 0.003f));
    shift_joint(frames, Role::kToeL, 5, Vec3(0.0f, 0.0f, 0.003f));
    const TransitionQuality left_support =
        measure_transition(s.body, s.sole, frames, kDt, kLeftFoot, {});
    CHECK(left_support.support_skate_m == doctest::Approx(0.003f).epsilon(1e-3));
    CHECK(left_support.other_skate_m == 0.0f);
    const TransitionQuality right_support =
        measure_transition(s.body, s.sole, frames, kDt, kRightFoot, {});
    CHECK(right_support.support_skate_m == 0.0f);
    CHECK(right_support.other_skate_m == doctest::Approx(0.003f).epsilon(1e-3));
  }

  TEST_CASE("a sole below the floor is the penetration depth") {
    const Stance s;
    const ModelFrames sunk =
        s.frames(4, [](int f) { return Vec3(0.0f, f == 2 ? -0.004f : 0.0f, 0.0f); });
    const TransitionQuality q = measure_transition(s.body, s.sole, sunk, kDt, kLeftFoot, {});
    CHECK(q.penetration_m == doctest::Approx(0.004f).epsilon(1e-3));
  }

  TEST_CASE("a kink in the path is a velocity jump of its size, counted where it happens") {
    const Stance s;
    // Still for frames 0..4, then moving 1 cm a frame along x: at frame 4 the velocity goes from
    // 0 to 0.6 m/s.
    const ModelFrames kinked = s.frames(9, [](int f) {
      return Vec3(f > 4 ? 0.01f * static_cast<float>(f - 4) : 0.0f, 0.0f, 0.0f);
    });
    CHECK(velocity_jump(kinked, 4, kDt) == doctest::Approx(0.6f).epsilon(1e-3));
    CHECK(velocity_jump(kinked, 6, kDt) == doctest::Approx(0.0f));
    CHECK(velocity_jump(kinked, 0, kDt) == 0.0f);  // no frame before: nothing to compare
    const int at_kink[] = {4};
    const TransitionQuality boundary =
        measure_transition(s.body, s.sole, kinked, kDt, kLeftFoot, at_kink);
    CHECK(boundary.worst_boundary_frame == 4);
    CHECK(boundary.worst_boundary_jump_m_s == doctest::Approx(0.6f).epsilon(1e-3));
    CHECK(boundary.interior_jump_m_s == doctest::Approx(0.0f));
    const int elsewhere[] = {2};
    const TransitionQuality interior =
        measure_transition(s.body, s.sole, kinked, kDt, kLeftFoot, elsewhere);
    CHECK(interior.worst_boundary_jump_m_s == 0.0f);
    CHECK(interior.interior_jump_m_s == doctest::Approx(0.6f).epsilon(1e-3));
  }
}

}  // namespace flinch::tools
#endif  // FLINCH_HAVE_TOOLS
