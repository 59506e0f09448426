// SPDX-License-Identifier: MIT
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "editor_tools/lib/author/curve.h"
#include "runtime/anim/clip.h"
#include "runtime/anim/joint_angles.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"

namespace flinch::tools {
namespace {

Quat mirrored(const Quat& q) { return Quat(q.w(), q.x(), -q.y(), -q.z()); }

float angle_between(const Quat& a, const Quat& b) { return a.angularDistance(b); }

// Direction of a bone after giving its joint `angles` on top of the anatomical zero, with every
// other joint at rest: the model-space vector from the joint to its child.
Vec3 bone_after(Role joint, Role child, const JointAngles& angles) {
  const Skeleton s = make_canonical_skeleton(default_canonical_offsets()).value();
  Pose pose = bind_pose(s);
  pose.rotations[static_cast<size_t>(index_of(joint))] =
      anatomical_neutral(joint) * rotation_from_angles(joint, angles);
  std::vector<Transform> model(static_cast<size_t>(s.joint_count()));
  local_to_model(s, pose, model);
  return (model[static_cast<size_t>(index_of(child))].translation -
          model[static_cast<size_t>(index_of(joint))].translation)
      .normalized();
}

}  // namespace

TEST_SUITE("author") {
  TEST_CASE("angles -> rotation -> angles round-trips on every joint") {
    const std::vector<JointAngles> samples = {{30.0f, 0.0f, 0.0f},    {0.0f, -40.0f, 0.0f},
                                              {0.0f, 0.0f, 25.0f},    {-20.0f, 35.0f, 15.0f},
                                              {95.0f, -30.0f, 40.0f}, {10.0f, 170.0f, -5.0f}};
    for (Role role : all_roles()) {
      for (const JointAngles& a : samples) {
        const JointAngles back = angles_from_rotation(role, rotation_from_angles(role, a));
        CAPTURE(role_name(role));
        CHECK(back.flex == doctest::Approx(a.flex).epsilon(1e-3));
        CHECK(back.twist == doctest::Approx(a.twist).epsilon(1e-3));
        CHECK(back.side == doctest::Approx(a.side).epsilon(1e-3));
      }
    }
  }

  TEST_CASE("the right side's angles are the mirror of the left side's") {
    const JointAngles a{40.0f, -25.0f, 30.0f};
    for (Role role : all_roles()) {
      const Quat q = rotation_from_angles(role, a);
      const Quat m = rotation_from_angles(mirror_role(role), a);
      CAPTURE(role_name(role));
      if (mirror_role(role) == role) {
        // A centre joint's mirror is the opposite twist and side.
        CHECK(angle_between(mirrored(q), rotation_from_angles(role, {a.flex, -a.twist, -a.side})) <
              1e-5f);
      } else {
        CHECK(angle_between(mirrored(q), m) < 1e-5f);
      }
    }
  }

  TEST_CASE("positive angles are the anatomical directions") {
    // Hip flexion swings the thigh forward, knee flexion the shin back.
    CHECK(bone_after(Role::kThighL, Role::kShinL, {30.0f, 0.0f, 0.0f}).z() > 0.4f);
    CHECK(bone_after(Role::kShinL, Role::kFootL, {30.0f, 0.0f, 0.0f}).z() < -0.4f);
    // Abduction moves a leg and an arm away from the midline, on both sides.
    CHECK(bone_after(Role::kThighL, Role::kShinL, {0.0f, 0.0f, 20.0f}).x() > 0.3f);
    CHECK(bone_after(Role::kThighR, Role::kShinR, {0.0f, 0.0f, 20.0f}).x() < -0.3f);
    CHECK(bone_after(Role::kUpperArmL, Role::kForearmL, {0.0f, 0.0f, 30.0f}).x() > 0.45f);
    CHECK(bone_after(Role::kUpperArmR, Role::kForearmR, {0.0f, 0.0f, 30.0f}).x() < -0.45f);
    // Shoulder flexion raises the hanging arm forward; the anatomical zero hangs it down.
    CHECK(bone_after(Role::kUpperArmL, Role::kForearmL, {}).y() < -0.99f);
    CHECK(bone_after(Role::kUpperArmR, Role::kForearmR, {90.0f, 0.0f, 0.0f}).z() > 0.99f);
    // Spine flexion bends forward; side leans to the character's left (+X).
    CHECK(bone_after(Role::kSpine, Role::kChest, {20.0f, 0.0f, 0.0f}).z() > 0.3f);
    CHECK(bone_after(Role::kSpine, Role::kChest, {0.0f, 0.0f, 20.0f}).x() > 0.3f);
    // Ankle flex lifts the toes.
    CHECK(bone_after(Role::kFootL, Role::kToeL, {20.0f, 0.0f, 0.0f}).y() >
          bone_after(Role::kFootL, Role::kToeL, {}).y() + 0.2f);
  }

  TEST_CASE("curves pass through their keys, never overshoot and have continuous velocity") {
    const std::vector<CurveKey> keys = {
        {0.0f, 0.0f}, {0.3f, 10.0f}, {0.5f, 12.0f}, {0.8f, -4.0f}, {1.2f, 0.0f}};
    const Curve c(keys, Curve::Ends::kClamped);
    for (const CurveKey& k : keys) CHECK(c(k.time) == doctest::Approx(k.value));
    CHECK(c(-1.0f) == doctest::Approx(0.0f));
    CHECK(c(2.0f) == doctest::Approx(0.0f));
    const float h = 1e-3f;
    // Starts and ends at rest: the difference slope is ~f'' h / 2, far below the ~35 /s between
    // keys.
    CHECK(std::abs(c(h) - c(0.0f)) / h < 1.0f);
    CHECK(std::abs(c(1.2f) - c(1.2f - h)) / h < 1.0f);
    for (const CurveKey& k : keys) {
      const float before = (c(k.time) - c(k.time - h)) / h;
      const float after = (c(k.time + h) - c(k.time)) / h;
      CAPTURE(k.time);
      CHECK(std::abs(after - before) < 1.5f);  // a jump would be the size of the slope itself
    }
    float max = -1e9f, min = 1e9f;
    for (float t = 0.0f; t < 1.2f; t += h) {
      max = std::max(max, c(t));
      min = std::min(min, c(t));
    }
    CHECK(max <= 12.0f + 1e-4f);  // the keyed extremes are the curve's extremes
    CHECK(min >= -4.0f - 1e-4f);
  }

  TEST_CASE("periodic curves join position and velocity at the seam") {
    const Curve c({{0.0f, 0.0f}, {1.0f, 3.0f}, {2.5f, -2.0f}}, Curve::Ends::kPeriodic, 4.0f);
    const float h = 1e-3f;
    CHECK(c(4.0f) == doctest::Approx(c(0.0f)));
    const float before = (c(4.0f) - c(4.0f - h)) / h;
    const float after = (c(h) - c(0.0f)) / h;
    CHECK(before == doctest::Approx(after).epsilon(0.02));
    CHECK(std::abs(after) > 0.1f);  // the loop passes through 0 moving, not stopping
  }
}

}  // namespace flinch::tools
#endif
