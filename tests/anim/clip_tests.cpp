// SPDX-License-Identifier: MIT
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "runtime/anim/clip.h"
#include "runtime/anim/humanoid.h"
#include "runtime/anim/library.h"
#include "runtime/anim/skeleton.h"
#include "tests/support/default_library.h"

namespace flinch {
namespace {

Skeleton default_skeleton() { return make_canonical_skeleton(default_canonical_offsets()).value(); }

// A clip whose every joint turns about a different axis at a different rate, so that a swapped
// joint or a wrong sign shows in the comparisons.
RawClip wavy_clip(int frames, float rate) {
  RawClip c;
  c.name = "wavy";
  c.frame_rate = rate;
  for (int f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f) / rate;
    c.root_translations.emplace_back(0.1f * std::sin(t), 0.95f + 0.02f * t, 0.3f * t);
    for (int j = 0; j < kRoleCount; ++j) {
      const Vec3 axis =
          Vec3(std::sin(1.0f + static_cast<float>(j)), 0.5f, std::cos(2.0f * static_cast<float>(j)))
              .normalized();
      c.rotations.emplace_back(
          Eigen::AngleAxisf(0.3f * std::sin(2.0f * t + static_cast<float>(j)), axis));
    }
  }
  return c;
}

float angle_between(const Quat& a, const Quat& b) { return a.angularDistance(b); }

}  // namespace

TEST_SUITE("anim") {
  TEST_CASE("canonical roles have consistent parents and mirrors") {
    for (Role r : all_roles()) {
      CHECK(mirror_role(mirror_role(r)) == r);
      CHECK(role_from_name(role_name(r)) == r);
      if (auto p = role_parent(r)) CHECK(index_of(*p) < index_of(r));
    }
    CHECK(mirror_role(Role::kHandL) == Role::kHandR);
    CHECK(mirror_role(Role::kHead) == Role::kHead);
    CHECK(!role_from_name("tail").has_value());
  }

  TEST_CASE("default canonical skeleton is canonical and standing") {
    Skeleton s = default_skeleton();
    CHECK(s.is_canonical());
    std::vector<Transform> model(static_cast<size_t>(s.joint_count()));
    local_to_model(s, bind_pose(s), model);
    const float head = model[static_cast<size_t>(index_of(Role::kHead))].translation.y();
    const float pelvis = model[0].translation.y();
    const float foot = model[static_cast<size_t>(index_of(Role::kFootL))].translation.y();
    CHECK(head > pelvis);
    CHECK(pelvis > foot);
    CHECK(foot > 0.0f);
    CHECK(model[static_cast<size_t>(index_of(Role::kHandL))].translation.x() > 0.5f);  // left = +X
    CHECK(model[static_cast<size_t>(index_of(Role::kToeL))].translation.z() > 0.1f);   // faces +Z
  }

  TEST_CASE("skeleton validation names the bad joint") {
    RawSkeleton raw = default_skeleton().to_raw();
    raw.parents[5] = 7;
    auto r = Skeleton::build(raw);
    REQUIRE(!r.ok());
    CHECK(r.error().message.find("clavicle_l") != std::string::npos);
    raw = default_skeleton().to_raw();
    raw.bind_local[3].translation.x() = std::nanf("");
    r = Skeleton::build(raw);
    REQUIRE(!r.ok());
    CHECK(r.error().message.find("not finite") != std::string::npos);
  }

  TEST_CASE("clip sampling hits frames exactly and interpolates between them") {
    Skeleton s = default_skeleton();
    auto clip = Clip::build(wavy_clip(31, 30.0f), s.joint_count()).value();
    CHECK(clip.duration() == doctest::Approx(1.0));
    Pose pose(s.joint_count()), frame(s.joint_count());
    clip.sample(10.0f / 30.0f, pose);
    clip.frame_pose(10, frame);
    for (int j = 0; j < s.joint_count(); ++j) {
      CHECK(angle_between(pose.rotations[static_cast<size_t>(j)],
                          frame.rotations[static_cast<size_t>(j)]) < 1e-4f);
    }
    // Halfway between frames 10 and 11 the rotation is equidistant from both.
    clip.sample(10.5f / 30.0f, pose);
    Pose next(s.joint_count());
    clip.frame_pose(11, next);
    const float d0 = angle_between(pose.rotations[3], frame.rotations[3]);
    const float d1 = angle_between(pose.rotations[3], next.rotations[3]);
    CHECK(d0 == doctest::Approx(d1).epsilon(1e-2));
    // Past the end a non-looping clip holds its last frame.
    clip.sample(5.0f, pose);
    clip.frame_pose(30, frame);
    CHECK((pose.root_translation - frame.root_translation).norm() < 1e-6f);
  }

  // Clip::sample interpolates neighbouring frames with nlerp_shortest, not slerp: on every clip of
  // the default library, at a quarter, half and three quarters between every pair of frames, the
  // two stay within 1e-4 rad (the largest frame-to-frame step there is 0.28 rad at 60 Hz).
  TEST_CASE("sampling between frames stays within 1e-4 rad of slerp on the default library") {
    const Library library = testing::load_default_library();
    float worst = 0.0f, widest_step = 0.0f;
    for (const Clip& clip : library.clips()) {
      Pose sampled(clip.joint_count());
      for (int f = 0; f + 1 < clip.frame_count(); ++f) {
        const auto a = clip.frame_rotations(f), b = clip.frame_rotations(f + 1);
        for (const float alpha : {0.25f, 0.5f, 0.75f}) {
          clip.sample((static_cast<float>(f) + alpha) / clip.frame_rate(), sampled);
          for (size_t j = 0; j < a.size(); ++j) {
            widest_step = std::max(widest_step, angle_between(a[j], same_hemisphere(b[j], a[j])));
            worst = std::max(
                worst, angle_between(sampled.rotations[j], slerp_shortest(a[j], b[j], alpha)));
          }
        }
      }
    }
    CHECK(widest_step > 0.1f);  // the library does hold fast motion, where nlerp departs most
    CHECK(worst < 1e-4f);
  }

  TEST_CASE("looping clips wrap") {
    Skeleton s = default_skeleton();
    RawClip raw = wavy_clip(31, 30.0f);
    raw.looping = true;
    auto clip = Clip::build(raw, s.joint_count()).value();
    Pose a(s.joint_count()), b(s.joint_count());
    clip.sample(0.25f, a);
    clip.sample(1.25f, b);
    CHECK((a.root_translation - b.root_translation).norm() < 1e-5f);
    clip.sample(-0.75f, b);
    CHECK((a.root_translation - b.root_translation).norm() < 1e-5f);
  }

  TEST_CASE("clip validation refuses NaN, zero frame rate and short clips") {
    const int n = kRoleCount;
    RawClip raw = wavy_clip(5, 30.0f);
    raw.frame_rate = 0.0f;
    CHECK(raw.validate(n).error().message.find("frame rate") != std::string::npos);
    raw = wavy_clip(5, 30.0f);
    raw.rotations[17] = Quat(std::nanf(""), 0, 0, 0);
    const auto err = raw.validate(n);
    REQUIRE(!err.ok());
    CHECK(err.error().message.find("frame 0 joint 17") != std::string::npos);
    raw = wavy_clip(1, 30.0f);
    CHECK(!raw.validate(n).ok());
  }

  TEST_CASE("mirror of mirror is the identity") {
    RawClip raw = wavy_clip(20, 30.0f);
    raw.tags.direction = Direction::kFrontLeft;
    RawClip once = mirror_clip(raw);
    CHECK(once.name == "wavy_mirror");
    CHECK(once.tags.direction == Direction::kFrontRight);
    RawClip twice = mirror_clip(once);
    CHECK(twice.name == "wavy");
    CHECK(twice.tags.direction == Direction::kFrontLeft);
    for (size_t i = 0; i < raw.rotations.size(); ++i) {
      CHECK((twice.rotations[i].coeffs() - raw.rotations[i].coeffs()).cwiseAbs().maxCoeff() <
            1e-5f);
    }
    for (size_t f = 0; f < raw.root_translations.size(); ++f) {
      CHECK((twice.root_translations[f] - raw.root_translations[f]).norm() < 1e-5f);
    }
  }

  TEST_CASE("a mirrored pose is the geometric mirror image on a symmetric skeleton") {
    Skeleton s = default_skeleton();
    RawClip raw = wavy_clip(3, 30.0f);
    RawClip mirrored = mirror_clip(raw);
    Pose p(s.joint_count()), m(s.joint_count());
    auto clip = Clip::build(raw, s.joint_count()).value();
    auto mclip = Clip::build(mirrored, s.joint_count()).value();
    clip.frame_pose(2, p);
    mclip.frame_pose(2, m);
    std::vector<Transform> mp(static_cast<size_t>(kRoleCount)), mm(static_cast<size_t>(kRoleCount));
    local_to_model(s, p, mp);
    local_to_model(s, m, mm);
    for (Role r : all_roles()) {
      const Vec3 a = mp[static_cast<size_t>(index_of(r))].translation;
      const Vec3 b = mm[static_cast<size_t>(index_of(mirror_role(r)))].translation;
      CHECK((Vec3(-a.x(), a.y(), a.z()) - b).norm() < 1e-4f);
    }
  }

  TEST_CASE("library validation") {
    RawLibrary lib;
    lib.skeleton = default_skeleton().to_raw();
    lib.clips.push_back(wavy_clip(5, 30.0f));
    lib.clips.push_back(wavy_clip(5, 30.0f));
    auto r = Library::build(lib);
    REQUIRE(!r.ok());
    CHECK(r.error().message.find("duplicate clip name 'wavy'") != std::string::npos);
    lib.clips[1].name = "idle";
    lib.clips[1].tags.is_idle = true;
    CHECK(Library::build(lib).error().message.find("must be a loop") != std::string::npos);
    lib.clips[1].looping = true;
    auto ok = Library::build(lib);
    REQUIRE(ok.ok());
    CHECK(ok->idle_index() == 1);
    CHECK(ok->find("wavy") == 0);
    CHECK(ok->find("missing") == -1);
  }
}

}  // namespace flinch
