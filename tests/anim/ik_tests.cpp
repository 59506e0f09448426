// SPDX-License-Identifier: MIT
#include <doctest/doctest.h>

#include <vector>

#include "runtime/anim/humanoid.h"
#include "runtime/anim/ik.h"
#include "runtime/anim/skeleton.h"

namespace flinch {
namespace {

struct Leg {
  Skeleton skeleton = make_canonical_skeleton(default_canonical_offsets()).value();
  Pose pose = bind_pose(skeleton);
  std::vector<Transform> model = std::vector<Transform>(static_cast<size_t>(kRoleCount));
  TwoBoneChain chain{index_of(Role::kThighL), index_of(Role::kShinL), index_of(Role::kFootL)};
  Leg() { local_to_model(skeleton, pose, model); }
  Vec3 at(Role r) const { return model[static_cast<size_t>(index_of(r))].translation; }
};

}  // namespace

TEST_SUITE("anim") {
  TEST_CASE("two-bone IK reaches a reachable target and bends the knee forward") {
    Leg leg;
    const Vec3 hip = leg.at(Role::kThighL);
    const Vec3 target = leg.at(Role::kFootL) + Vec3(0.05f, 0.15f, 0.02f);  // a crouch
    const float left =
        solve_two_bone_ik(leg.skeleton, leg.chain, target, kForward, leg.pose, leg.model);
    CHECK(left < 1e-4f);
    CHECK((leg.at(Role::kThighL) - hip).norm() < 1e-6f);  // the hip does not move
    // Knee in front of the hip-ankle line: knees bend forward.
    const Vec3 knee = leg.at(Role::kShinL);
    const Vec3 mid = 0.5f * (hip + leg.at(Role::kFootL));
    CHECK(knee.z() > mid.z() + 0.05f);
    // The recomputed FK agrees with the incrementally updated model.
    std::vector<Transform> fresh(static_cast<size_t>(kRoleCount));
    local_to_model(leg.skeleton, leg.pose, fresh);
    for (size_t j = 0; j < fresh.size(); ++j) {
      CHECK((fresh[j].translation - leg.model[j].translation).norm() < 1e-5f);
    }
  }

  TEST_CASE("two-bone IK keeps the bending plane of an already bent knee") {
    Leg leg;
    REQUIRE(solve_two_bone_ik(leg.skeleton, leg.chain, leg.at(Role::kFootL) + Vec3(0, 0.2f, 0),
                              kForward, leg.pose, leg.model) < 1e-4f);
    const Vec3 target = leg.at(Role::kFootL) + Vec3(0.0f, -0.05f, 0.1f);
    CHECK(solve_two_bone_ik(leg.skeleton, leg.chain, target, kForward, leg.pose, leg.model) <
          1e-4f);
    CHECK(leg.at(Role::kShinL).z() > leg.at(Role::kThighL).z());
  }

  TEST_CASE("two-bone IK stops short of an unreachable target, pointing at it") {
    Leg leg;
    const Vec3 hip = leg.at(Role::kThighL);
    const Vec3 target = hip + Vec3(0.0f, -2.0f, 0.5f);
    const float left =
        solve_two_bone_ik(leg.skeleton, leg.chain, target, kForward, leg.pose, leg.model);
    CHECK(left > 1.0f);
    const Vec3 dir = (leg.at(Role::kFootL) - hip).normalized();
    CHECK(dir.dot((target - hip).normalized()) > 0.999f);
  }
}

}  // namespace flinch
