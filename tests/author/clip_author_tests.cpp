// SPDX-License-Identifier: MIT
// Authoring: plants, steps, raises, reach errors, loops and determinism on small sources.
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "editor_tools/lib/author/clip_author.h"
#include "editor_tools/lib/author/motion_checks.h"
#include "tests/support/require_ok.h"

namespace flinch::tools {
namespace {

struct Fixture {
  Skeleton skeleton = authoring_skeleton();
  Stance stance = [this] {
    auto src = parse_stance_source(R"({ "pelvis": { "knee_flex": 10 },
        "feet": { "width": 0.19, "forward": -0.03, "toe_out": 7 },
        "joints": { "upper_arm": { "side": -84 }, "forearm": { "flex": 14 } } })",
                                   "stance.json");
    REQUIRE_OK(src);
    auto s = resolve_stance(*src, skeleton);
    REQUIRE_OK(s);
    return std::move(s).value();
  }();

  Result<RawClip> author(const std::string& keys, bool ends_at_stance = true,
                         float duration = 1.0f) const {
    const std::string json =
        R"({ "name": "t", "tags": { "region": "legs", "direction": "front",
             "intensity": "mild", "action": "test" }, "duration": )" +
        std::to_string(duration) + R"(, "apex_time": 0.4, "ends_at_stance": )" +
        (ends_at_stance ? "true" : "false") + R"(, "keys": [)" + keys + "]}";
    auto src = parse_clip_source(json, "clips/t.json");
    REQUIRE_OK(src);
    return author_clip(*src, stance, skeleton);
  }

  ModelFrames frames(const RawClip& clip) const {
    return model_frames(skeleton, clip_poses(clip, skeleton.joint_count()));
  }
};

Vec3 joint(const ModelFrames& m, size_t frame, Role r) {
  return m[frame][static_cast<size_t>(index_of(r))].translation;
}

float yaw_deg(const Quat& q) {
  const Vec3 f = q * kForward;
  return std::atan2(f.x(), f.z()) * 180.0f / 3.14159265f;
}

}  // namespace

TEST_SUITE("author") {
  TEST_CASE("the stance bends the knees as asked and is symmetric") {
    Fixture fx;
    const float knee =
        angles_from_rotation(Role::kShinL, fx.stance.pose.rotations[index_of(Role::kShinL)]).flex;
    CHECK(knee == doctest::Approx(10.0f).epsilon(0.01));
    Pose mirrored(kRoleCount);
    mirror_pose(fx.stance.pose, mirrored);
    for (int j = 0; j < kRoleCount; ++j) {
      CHECK(mirrored.rotations[static_cast<size_t>(j)].angularDistance(
                fx.stance.pose.rotations[static_cast<size_t>(j)]) < 1e-4f);
    }
    // Planted feet: both sole points on the floor.
    std::vector<Transform> m(kRoleCount);
    local_to_model(fx.skeleton, fx.stance.pose, m);
    CHECK(m[index_of(Role::kFootL)].translation.y() == doctest::Approx(fx.stance.sole.foot_height));
    CHECK(m[index_of(Role::kToeL)].translation.y() ==
          doctest::Approx(fx.stance.sole.toe_height).epsilon(1e-3));
  }

  TEST_CASE("a planted foot stays put while the body moves; a stepping foot lands on its spot") {
    Fixture fx;
    auto clip = fx.author(R"(
        { "time": 0.2, "pelvis": { "offset": [-0.04, -0.03, 0] }, "feet": { "left": "planted" } },
        { "time": 0.55, "pelvis": { "offset": [0.08, -0.06, 0], "twist": 10 },
          "feet": { "left": { "step_to": [0.25, 0.05], "yaw": 15, "lift": 0.06 } } })",
                          false);
    REQUIRE_OK(clip);
    const ModelFrames m = fx.frames(*clip);
    const Vec3 right0 = joint(m, 0, Role::kFootR);
    float max_height = 0.0f;
    for (size_t f = 0; f < m.size(); ++f) {
      CHECK((joint(m, f, Role::kFootR) - right0).norm() < 2e-4f);
      max_height = std::max(max_height, joint(m, f, Role::kFootL).y() - fx.stance.sole.foot_height);
    }
    CHECK(max_height == doctest::Approx(0.06f).epsilon(0.05));  // the arc's clearance
    const Vec3 landed = joint(m, m.size() - 1, Role::kFootL);
    const Vec3 spot = fx.stance.foot_spot[0] + Vec3(0.25f, fx.stance.sole.foot_height, 0.05f);
    CHECK((landed - spot).norm() < 1e-3f);
    // Level and turned out by stance + step yaw.
    const Quat foot = m.back()[static_cast<size_t>(index_of(Role::kFootL))].rotation;
    CHECK(std::abs((foot * kUp).dot(kUp) - 1.0f) < 1e-4f);
    CHECK(yaw_deg(foot) == doctest::Approx(7.0f + 15.0f).epsilon(0.01));
    // The landed foot does not move after the landing frame.
    const size_t landing = static_cast<size_t>(std::lround(0.55 * kAuthorFrameRate));
    CHECK((joint(m, landing, Role::kFootL) - landed).norm() < 2e-4f);
  }

  TEST_CASE("a raised foot goes up and comes back to the same spot") {
    Fixture fx;
    auto clip = fx.author(R"(
        { "time": 0.2, "pelvis": { "offset": [-0.06, -0.02, 0] }, "feet": { "left": "planted" } },
        { "time": 0.45, "feet": { "left": { "lift": 0.25 } } },
        { "time": 0.8, "feet": { "left": "planted" } })");
    REQUIRE_OK(clip);
    const ModelFrames m = fx.frames(*clip);
    const size_t top = static_cast<size_t>(std::lround(0.45 * kAuthorFrameRate));
    CHECK(joint(m, top, Role::kFootL).y() - fx.stance.sole.foot_height ==
          doctest::Approx(0.25f).epsilon(1e-3));
    CHECK((joint(m, m.size() - 1, Role::kFootL) - joint(m, 0, Role::kFootL)).norm() < 1e-4f);
  }

  TEST_CASE("a foot the leg cannot reach is an error naming the file and the time") {
    Fixture fx;
    auto clip = fx.author(R"({ "time": 0.4, "pelvis": { "offset": [0, 0.08, 0] } })");
    REQUIRE(!clip.ok());
    CAPTURE(clip.error().message);
    CHECK(clip.error().message.find("clips/t.json") == 0);
    CHECK(clip.error().message.find("reach") != std::string::npos);
    CHECK(clip.error().message.find(" s ") != std::string::npos);
  }

  TEST_CASE("ends_at_stance with a foot left elsewhere is an error") {
    Fixture fx;
    auto clip = fx.author(R"({ "time": 0.5, "feet": { "right": { "step_to": [-0.1, 0] } } })");
    REQUIRE(!clip.ok());
    CHECK(clip.error().message.find("feet.right") != std::string::npos);
    CHECK(clip.error().message.find("ends_at_stance") != std::string::npos);
  }

  TEST_CASE("channels start at the stance and return to it") {
    Fixture fx;
    auto clip = fx.author(R"({ "time": 0.4, "joints": { "chest": { "flex": 20 } } })");
    REQUIRE_OK(clip);
    const auto poses = clip_poses(*clip, kRoleCount);
    const size_t chest = static_cast<size_t>(index_of(Role::kChest));
    CHECK(poses.front().rotations[chest].angularDistance(fx.stance.pose.rotations[chest]) < 1e-6f);
    CHECK(poses.back().rotations[chest].angularDistance(fx.stance.pose.rotations[chest]) < 1e-6f);
    const size_t key = static_cast<size_t>(std::lround(0.4 * kAuthorFrameRate));
    CHECK(angles_from_rotation(Role::kChest, poses[key].rotations[chest]).flex ==
          doctest::Approx(20.0f).epsilon(1e-3));
  }

  TEST_CASE("authoring is deterministic") {
    Fixture fx;
    const std::string keys = R"({ "time": 0.3, "joints": { "neck": { "flex": 12, "twist": 5 } },
                                  "pelvis": { "offset": [0.02, -0.05, 0] } })";
    auto a = fx.author(keys);
    auto b = fx.author(keys);
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    REQUIRE(a->rotations.size() == b->rotations.size());
    for (size_t i = 0; i < a->rotations.size(); ++i) {
      CHECK(a->rotations[i].coeffs() == b->rotations[i].coeffs());
    }
  }
}

}  // namespace flinch::tools
#endif
