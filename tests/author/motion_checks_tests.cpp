// SPDX-License-Identifier: MIT
// The motion measures on hand-made motions whose answers are known.
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "editor_tools/lib/author/clip_author.h"
#include "editor_tools/lib/author/motion_checks.h"

namespace flinch::tools {
namespace {

constexpr float kDt = 1.0f / 60.0f;

struct Fixture {
  Skeleton skeleton = authoring_skeleton();
  SoleModel sole = sole_model_for(skeleton);
  BodyModel body = BodyModel::build(skeleton).value();
  Pose stance = [this] {
    auto src = parse_stance_source(R"({ "pelvis": { "knee_flex": 10 },
        "feet": { "width": 0.19, "forward": -0.03, "toe_out": 7 },
        "joints": { "upper_arm": { "side": -84 }, "forearm": { "flex": 14 } } })",
                                   "stance.json");
    REQUIRE(src.ok());
    auto s = resolve_stance(*src, skeleton);
    REQUIRE(s.ok());
    return s->pose;
  }();

  std::vector<Pose> still(int frames) const {
    return std::vector<Pose>(static_cast<size_t>(frames), stance);
  }
};

}  // namespace

TEST_SUITE("author") {
  TEST_CASE("convex hull and signed distance") {
    const std::vector<Vec2> hull =
        convex_hull({{0.0f, 0.0f}, {1.0f, 0.0f}, {0.5f, 0.5f}, {1.0f, 1.0f}, {0.0f, 1.0f}});
    CHECK(hull.size() == 4);  // the inner point is dropped
    CHECK(signed_distance_inside(hull, {0.5f, 0.5f}) == doctest::Approx(0.5f));
    CHECK(signed_distance_inside(hull, {0.9f, 0.5f}) == doctest::Approx(0.1f));
    CHECK(signed_distance_inside(hull, {1.3f, 0.5f}) == doctest::Approx(-0.3f));
  }

  TEST_CASE("the stance's centre of mass is at a human height, over the feet") {
    Fixture fx;
    std::vector<Transform> m(kRoleCount);
    local_to_model(fx.skeleton, fx.stance, m);
    const Vec3 com = center_of_mass(fx.body, m);
    // Standing COM height is ~0.55-0.57 of body height (Winter 2009; de Leva 1996).
    CHECK(com.y() > 0.53f * kAuthorHeight);
    CHECK(com.y() < 0.59f * kAuthorHeight);
    CHECK(std::abs(com.x()) < 1e-4f);
    const auto flags = contact_flags(model_frames(fx.skeleton, fx.still(3)), fx.sole);
    CHECK(flags[1][0]);
    CHECK(flags[1][1]);
    const SupportMeasure s =
        support_margin(fx.body, model_frames(fx.skeleton, fx.still(3)), flags, fx.sole);
    CHECK(s.frames_checked == 3);
    CHECK(s.min_margin_m > 0.05f);
  }

  TEST_CASE("a foot dragged along the floor is a planted foot that slides") {
    Fixture fx;
    std::vector<Pose> poses = fx.still(21);
    for (size_t f = 0; f < poses.size(); ++f) {
      poses[f].root_translation.x() += 0.001f * static_cast<float>(f);  // no IK: the feet drag
    }
    const ModelFrames m = model_frames(fx.skeleton, poses);
    const auto plants = detect_plants(contact_flags(m, fx.sole));
    REQUIRE(plants.size() == 2);
    CHECK(plants[0].first == 0);
    CHECK(plants[0].last == 20);
    CHECK(planted_slide(m, plants).max_m == doctest::Approx(0.020f).epsilon(1e-3));
  }

  TEST_CASE("a sunken pose goes below the ground; a raised one is flight") {
    Fixture fx;
    std::vector<Pose> poses = fx.still(30);
    poses[5].root_translation.y() -= 0.02f;
    for (size_t f = 10; f < 22; ++f) poses[f].root_translation.y() += 0.05f;
    const ModelFrames m = model_frames(fx.skeleton, poses);
    const GroundMeasure g = lowest_sole(m, fx.sole);
    CHECK(g.lowest_m == doctest::Approx(-0.02f).epsilon(1e-3));
    CHECK(g.frame == 5);
    const FlightMeasure fl = flight(contact_flags(m, fx.sole), kDt);
    CHECK(fl.longest_s == doctest::Approx(12.0f * kDt));
    CHECK(fl.first == 10);
  }

  TEST_CASE("range of motion: an over-bent elbow and an over-turned neck are caught") {
    Fixture fx;
    std::vector<Pose> poses = fx.still(2);
    CHECK(range_of_motion(poses).worst_excess_deg == 0.0f);
    poses[1].rotations[index_of(Role::kForearmL)] =
        rotation_from_angles(Role::kForearmL, {170.0f, 0.0f, 0.0f});
    RomMeasure r = range_of_motion(poses);
    CHECK(r.worst_excess_deg == doctest::Approx(20.0f).epsilon(1e-3));
    CHECK(r.what.find("forearm_l flex") == 0);
    CHECK(r.frame == 1);
    // Each joint within its own range, but together past the cervical total of 60.
    poses[1] = fx.stance;
    poses[1].rotations[index_of(Role::kNeck)] = rotation_from_angles(Role::kNeck, {0, 28, 0});
    poses[1].rotations[index_of(Role::kHead)] = rotation_from_angles(Role::kHead, {0, 40, 0});
    r = range_of_motion(poses);
    CHECK(r.worst_excess_deg == doctest::Approx(8.0f).epsilon(1e-3));
    CHECK(r.what.find("cervical") == 0);
  }

  TEST_CASE("peak angular speed against the limit") {
    Fixture fx;
    std::vector<Pose> poses = fx.still(3);
    // 20 degrees in one 60 Hz frame: 1200 deg/s, twice the head's 600 deg/s.
    poses[2].rotations[index_of(Role::kHead)] = rotation_from_angles(Role::kHead, {0, 20, 0});
    const SpeedMeasure s = peak_angular_speed(poses, kDt);
    CHECK(s.role == Role::kHead);
    CHECK(s.peak_deg_s == doctest::Approx(1200.0f).epsilon(1e-3));
    CHECK(s.worst_ratio == doctest::Approx(2.0f).epsilon(1e-3));
  }

  TEST_CASE("a loop's seam: smooth when periodic, a jump when cut") {
    Fixture fx;
    auto loop = [&](float cycles) {
      std::vector<Pose> poses = fx.still(121);
      for (size_t f = 0; f < poses.size(); ++f) {
        const float t = static_cast<float>(f) / 120.0f;
        poses[f].root_translation.x() += 0.02f * std::sin(6.2831853f * cycles * t);
      }
      return loop_seam(model_frames(fx.skeleton, poses), kDt);
    };
    const LoopSeam good = loop(1.0f);
    CHECK(good.position_gap_m < 1e-5f);
    CHECK(good.velocity_jump_m_s <= 1.5f * good.max_interior_jump_m_s + 1e-6f);
    const LoopSeam cut = loop(0.75f);  // stops three quarters of the way round
    CHECK(cut.position_gap_m > 0.015f);
    CHECK(cut.velocity_jump_m_s > 10.0f * cut.max_interior_jump_m_s);
  }

  TEST_CASE("mean joint distance at normalised times") {
    Fixture fx;
    const std::vector<Pose> a = fx.still(30);
    std::vector<Pose> b = fx.still(50);  // other length, same motion
    const ModelFrames ma = model_frames(fx.skeleton, a);
    CHECK(mean_joint_distance(ma, model_frames(fx.skeleton, b)) < 1e-6f);
    for (Pose& p : b) p.root_translation.z() += 0.05f;
    CHECK(mean_joint_distance(ma, model_frames(fx.skeleton, b)) == doctest::Approx(0.05f));
  }
}

}  // namespace flinch::tools
#endif
