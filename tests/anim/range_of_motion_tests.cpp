// SPDX-License-Identifier: MIT
// The range-of-motion and joint-speed table on poses built from anatomical angles: the
// anatomical zero is inside every range, a neck bent past its limit is flagged by the amount and
// frame it is out, and a forearm turned too fast between two frames exceeds its speed limit.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "runtime/anim/range_of_motion.h"

namespace flinch {
namespace {

constexpr float kDt = 1.0f / 60.0f;

size_t at(Role r) { return static_cast<size_t>(index_of(r)); }

// Every joint at its anatomical zero (arms hanging at the sides): all angles 0.
Pose anatomical_zero() {
  Pose pose(kRoleCount);
  for (Role role : all_roles()) pose.rotations[at(role)] = anatomical_neutral(role);
  return pose;
}

// `role` at the given anatomical angles, the rest of the pose unchanged.
void set_angles(Pose& pose, Role role, const JointAngles& angles) {
  pose.rotations[at(role)] = anatomical_neutral(role) * rotation_from_angles(role, angles);
}

}  // namespace

TEST_SUITE("anim.range_of_motion") {
  TEST_CASE("the anatomical zero is inside every joint's and region's range") {
    const std::vector<Pose> poses = {anatomical_zero()};
    const RomMeasure m = range_of_motion(poses);
    CHECK(m.worst_excess_deg == 0.0f);
    CHECK(m.what.empty());
    CHECK(m.frame == -1);
  }

  TEST_CASE("a neck flexed to 50 degrees is 15 past its 35, on the frame it happens") {
    std::vector<Pose> poses(3, anatomical_zero());
    set_angles(poses[1], Role::kNeck, {30.0f, 0.0f, 0.0f});  // inside: not the worst
    set_angles(poses[2], Role::kNeck, {50.0f, 0.0f, 0.0f});
    const RomMeasure m = range_of_motion(poses);
    CHECK(m.worst_excess_deg == doctest::Approx(15.0f).epsilon(1e-3));
    CHECK(m.frame == 2);
    CAPTURE(m.what);
    CHECK(m.what.find("neck flex") == 0);
  }

  TEST_CASE("neck and head each inside their range can still exceed the cervical total") {
    std::vector<Pose> poses(1, anatomical_zero());
    set_angles(poses[0], Role::kNeck, {30.0f, 0.0f, 0.0f});  // limit 35
    set_angles(poses[0], Role::kHead, {20.0f, 0.0f, 0.0f});  // limit 25; total 50 > 45
    const RomMeasure m = range_of_motion(poses);
    CHECK(m.worst_excess_deg == doctest::Approx(5.0f).epsilon(1e-3));
    CAPTURE(m.what);
    CHECK(m.what.find("cervical spine") == 0);
  }

  TEST_CASE("the right side is held to the left side's limits") {
    std::vector<Pose> poses(1, anatomical_zero());
    set_angles(poses[0], Role::kForearmR, {170.0f, 0.0f, 0.0f});  // elbow flex limit 150
    const RomMeasure m = range_of_motion(poses);
    CHECK(m.worst_excess_deg == doctest::Approx(20.0f).epsilon(1e-3));
    CHECK(m.what.find("forearm_r flex") == 0);
  }

  TEST_CASE("a joint turned faster than its limit between two frames is the worst speed") {
    std::vector<Pose> poses(2, anatomical_zero());
    const float limit = speed_limit(Role::kForearmL);
    REQUIRE(limit > 0.0f);
    // Twice the limit: limit * 2 * dt degrees in one frame.
    const float step_deg = 2.0f * limit * kDt;
    REQUIRE(step_deg < 180.0f);  // beyond a half turn a rotation reads as the shorter way back
    set_angles(poses[1], Role::kForearmL, {step_deg, 0.0f, 0.0f});
    const SpeedMeasure m = peak_angular_speed(poses, kDt);
    CHECK(m.role == Role::kForearmL);
    CHECK(m.frame == 1);
    CHECK(m.worst_ratio == doctest::Approx(2.0f).epsilon(1e-3));
    CHECK(m.peak_deg_s == doctest::Approx(step_deg / kDt).epsilon(1e-3));
    // A still pair is no speed at all.
    const std::vector<Pose> still(2, anatomical_zero());
    CHECK(peak_angular_speed(still, kDt).worst_ratio == 0.0f);
  }
}

}  // namespace flinch
