// SPDX-License-Identifier: MIT
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "runtime/anim/clip.h"
#include "runtime/anim/humanoid.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "runtime/body/body_model.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

constexpr float kHeight = 1.75f;
constexpr float kPi = std::numbers::pi_v<float>;

Skeleton default_skeleton() {
  auto s = make_canonical_skeleton(default_canonical_offsets(kHeight));
  REQUIRE(s.ok());
  return std::move(s).value();
}

BodyModel default_model(const Skeleton& skeleton, float mass = 70.0f) {
  auto m = BodyModel::build(skeleton, BodyModelDef{mass});
  REQUIRE_OK(m);
  return std::move(m).value();
}

std::array<Transform, kRoleCount> model_transforms(const Skeleton& skeleton, const Pose& pose) {
  std::array<Transform, kRoleCount> joints;
  local_to_model(skeleton, pose, joints);
  return joints;
}

using FrameFn = std::function<void(float t, Pose& pose)>;

// A clip of the canonical skeleton whose frame at time t is the bind pose edited by `fn`.
Clip make_clip(const Skeleton& skeleton, float frame_rate, int frames, const FrameFn& fn,
               bool looping = false, const std::string& name = "test") {
  RawClip raw;
  raw.name = name;
  raw.frame_rate = frame_rate;
  raw.looping = looping;
  for (int f = 0; f < frames; ++f) {
    Pose pose = bind_pose(skeleton);
    fn(static_cast<float>(f) / frame_rate, pose);
    raw.root_translations.push_back(pose.root_translation);
    raw.rotations.insert(raw.rotations.end(), pose.rotations.begin(), pose.rotations.end());
  }
  auto clip = Clip::build(raw, kRoleCount);
  REQUIRE_OK(clip);
  return std::move(clip).value();
}

float total(const std::array<float, kSegmentCount>& w) {
  return std::accumulate(w.begin(), w.end(), 0.0f);
}

// The root sways left-right: x = amplitude · sin(2π f t), 2 s at 120 Hz.
float sway_work(const Skeleton& skeleton, const BodyModel& model, float amplitude, float freq) {
  const Vec3 rest = skeleton.bind_local(0).translation;
  const Clip clip = make_clip(skeleton, 120.0f, 241, [&](float t, Pose& pose) {
    pose.root_translation = rest + Vec3(amplitude * std::sin(2.0f * kPi * freq * t), 0.0f, 0.0f);
  });
  return total(clip_work(model, skeleton, clip));
}

void set_rotation(Pose& pose, Role role, const Quat& q) {
  pose.rotations[static_cast<size_t>(index_of(role))] = q;
}

}  // namespace

TEST_SUITE("body") {
  TEST_CASE("segment names round-trip and mirror") {
    CHECK(kSegmentCount == 16);
    for (Segment s : all_segments()) {
      const auto back = segment_from_name(segment_name(s));
      REQUIRE(back.has_value());
      CHECK(*back == s);
      CHECK(mirror_segment(mirror_segment(s)) == s);
    }
    CHECK(segment_name(Segment::kUpperArmL) == "upper_arm_l");
    CHECK(mirror_segment(Segment::kHandL) == Segment::kHandR);
    CHECK(mirror_segment(Segment::kShinR) == Segment::kShinL);
    CHECK(mirror_segment(Segment::kHead) == Segment::kHead);
    CHECK_FALSE(segment_from_name("neck").has_value());
  }

  TEST_CASE("segment masses sum to the total mass") {
    const Skeleton skeleton = default_skeleton();
    for (float mass : {5.0f, 20.0f, 70.0f, 83.7f, 300.0f}) {
      const BodyModel model = default_model(skeleton, mass);
      float sum = 0.0f;
      for (const BodySegment& s : model.segments()) sum += s.mass;
      CHECK(model.total_mass() == mass);
      CHECK(sum == doctest::Approx(mass).epsilon(1e-4));
    }
  }

  TEST_CASE("mass fractions match de Leva (1996) Table 4, males") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton, 70.0f);
    struct Expected {
      Segment segment;
      float percent;
    };
    const Expected expected[] = {
        {Segment::kHead, 6.94f},    {Segment::kChest, 15.96f},    {Segment::kAbdomen, 16.33f},
        {Segment::kPelvis, 11.17f}, {Segment::kUpperArmL, 2.71f}, {Segment::kForearmL, 1.62f},
        {Segment::kHandL, 0.61f},   {Segment::kThighL, 14.16f},   {Segment::kShinL, 4.33f},
        {Segment::kFootL, 1.37f},   {Segment::kUpperArmR, 2.71f}, {Segment::kForearmR, 1.62f},
        {Segment::kHandR, 0.61f},   {Segment::kThighR, 14.16f},   {Segment::kShinR, 4.33f},
        {Segment::kFootR, 1.37f},
    };
    for (const Expected& e : expected) {
      CAPTURE(segment_name(e.segment));
      CHECK(100.0f * model.segment(e.segment).mass / 70.0f == doctest::Approx(e.percent));
    }
  }

  TEST_CASE("segments are attached to their joints") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton);
    CHECK(model.segment(Segment::kPelvis).joint == Role::kPelvis);
    CHECK(model.segment(Segment::kAbdomen).joint == Role::kSpine);
    CHECK(model.segment(Segment::kChest).joint == Role::kChest);
    CHECK(model.segment(Segment::kHead).joint == Role::kHead);
    CHECK(model.segment(Segment::kForearmR).joint == Role::kForearmR);
    CHECK(model.segment(Segment::kFootL).joint == Role::kFootL);
    // The thigh runs from its joint to the knee (the shin joint) in the thigh's own frame.
    const BodySegment& thigh = model.segment(Segment::kThighL);
    CHECK((thigh.proximal).norm() == doctest::Approx(0.0f));
    const Vec3 knee = skeleton.bind_local(index_of(Role::kShinL)).translation;
    CHECK((thigh.distal - knee).norm() == doctest::Approx(0.0f).epsilon(1e-6));
  }

  TEST_CASE("left and right segments mirror on the default skeleton") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton);
    const auto joints = model_transforms(skeleton, bind_pose(skeleton));
    std::array<Vec3, kSegmentCount> com;
    segment_centers_of_mass(model, joints, com);
    for (Segment s : all_segments()) {
      CAPTURE(segment_name(s));
      const BodySegment& a = model.segment(s);
      const BodySegment& b = model.segment(mirror_segment(s));
      CHECK(a.mass == b.mass);
      CHECK(a.capsule.radius == doctest::Approx(b.capsule.radius).epsilon(1e-6));
      CHECK(a.capsule.half_length == doctest::Approx(b.capsule.half_length).epsilon(1e-6));
      for (int k = 0; k < 3; ++k) {
        CHECK(a.inertia[k] == doctest::Approx(b.inertia[k]).epsilon(1e-5));
      }
      const Vec3& p = com[static_cast<size_t>(index_of(s))];
      const Vec3& q = com[static_cast<size_t>(index_of(mirror_segment(s)))];
      CHECK(p.x() == doctest::Approx(-q.x()).epsilon(1e-5));
      CHECK(p.y() == doctest::Approx(q.y()).epsilon(1e-5));
      CHECK(p.z() == doctest::Approx(q.z()).epsilon(1e-5));
    }
  }

  TEST_CASE("capsules have positive sizes and adult volumes") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton);
    float volume = 0.0f;
    for (Segment s : all_segments()) {
      CAPTURE(segment_name(s));
      const BodySegment& seg = model.segment(s);
      CHECK(seg.capsule.radius > 0.01f);
      CHECK(seg.capsule.half_length > 0.0f);
      CHECK(std::abs(seg.capsule.rotation.norm() - 1.0f) < 1e-5f);
      for (int k = 0; k < 3; ++k) CHECK(seg.inertia[k] > 0.0f);
      // Mean density of the proxy between 0.7 and 1.6 kg/L: the capsule neither swallows the
      // neighbours nor shrinks to a stick.
      const float density = seg.mass / seg.capsule.volume();
      CAPTURE(density);
      CHECK(density > 700.0f);
      CHECK(density < 1600.0f);
      volume += seg.capsule.volume();
    }
    // A 70 kg adult is ~0.067 m³ (1.04 kg/L); capsules are a coarse proxy.
    CAPTURE(volume);
    CHECK(volume > 0.055f);
    CHECK(volume < 0.080f);
  }

  TEST_CASE("the capsule frames follow the joints") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton);
    Pose pose = bind_pose(skeleton);
    set_rotation(pose, Role::kForearmL, Quat(Eigen::AngleAxisf(1.0f, Vec3::UnitY())));
    pose.root_translation += Vec3(0.3f, 0.0f, -0.2f);
    const auto joints = model_transforms(skeleton, pose);
    std::array<Transform, kSegmentCount> segments;
    segment_transforms(model, joints, segments);
    for (Segment s : all_segments()) {
      const BodySegment& seg = model.segment(s);
      const Transform& joint = joints[static_cast<size_t>(index_of(seg.joint))];
      const Transform& out = segments[static_cast<size_t>(index_of(s))];
      CHECK((out.translation - joint.apply(seg.capsule.center)).norm() < 1e-5f);
      CHECK(out.rotation.angularDistance(joint.rotation * seg.capsule.rotation) < 1e-4f);
    }
    // The forearm capsule's axis (local +Y) runs from the elbow to the wrist.
    const Transform& forearm = segments[static_cast<size_t>(index_of(Segment::kForearmL))];
    const Vec3 elbow_to_wrist = joints[static_cast<size_t>(index_of(Role::kHandL))].translation -
                                joints[static_cast<size_t>(index_of(Role::kForearmL))].translation;
    CHECK((forearm.rotation * kUp).dot(elbow_to_wrist.normalized()) == doctest::Approx(1.0f));
  }

  TEST_CASE("the standing centre of mass is over the feet at ~56% of height") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton);
    auto check_over_feet = [&](const std::array<Transform, kRoleCount>& joints, float lo,
                               float hi) {
      const Vec3 com = center_of_mass(model, joints);
      const Vec3 foot_l = joints[static_cast<size_t>(index_of(Role::kFootL))].translation;
      const Vec3 foot_r = joints[static_cast<size_t>(index_of(Role::kFootR))].translation;
      const Vec3 toe_l = joints[static_cast<size_t>(index_of(Role::kToeL))].translation;
      CAPTURE(com.y() / kHeight);
      CHECK(com.x() > std::min(foot_l.x(), foot_r.x()));
      CHECK(com.x() < std::max(foot_l.x(), foot_r.x()));
      CHECK(std::abs(com.x()) < 1e-4f);
      // Between the heel (a few cm behind the ankle) and the toes.
      CHECK(com.z() > foot_l.z() - 0.06f);
      CHECK(com.z() < toe_l.z());
      CHECK(com.y() / kHeight > lo);
      CHECK(com.y() / kHeight < hi);
    };
    SUBCASE("bind pose (T-pose: the raised arms lift the COM by ~1.5% of height)") {
      check_over_feet(model_transforms(skeleton, bind_pose(skeleton)), 0.55f, 0.59f);
    }
    SUBCASE("arms hanging at the sides, the posture the 55-57% figure is measured in") {
      Pose pose = bind_pose(skeleton);
      set_rotation(pose, Role::kUpperArmL, Quat(Eigen::AngleAxisf(-kPi / 2, Vec3::UnitZ())));
      set_rotation(pose, Role::kUpperArmR, Quat(Eigen::AngleAxisf(kPi / 2, Vec3::UnitZ())));
      const auto joints = model_transforms(skeleton, pose);
      // Sanity: the hands now hang below the shoulders.
      CHECK(joints[static_cast<size_t>(index_of(Role::kHandL))].translation.y() < 1.0f);
      check_over_feet(joints, 0.55f, 0.58f);
    }
  }

  TEST_CASE("a static clip costs exactly no work") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton);
    const Quat bent(Eigen::AngleAxisf(0.7f, Vec3::UnitX()));
    for (bool looping : {false, true}) {
      const Clip clip = make_clip(
          skeleton, 30.0f, 31,
          [&](float, Pose& pose) {
            set_rotation(pose, Role::kShinL, bent);
            pose.root_translation += Vec3(0.1f, -0.05f, 0.2f);
          },
          looping);
      for (float w : clip_work(model, skeleton, clip)) CHECK(w == 0.0f);
    }
  }

  TEST_CASE("constant-velocity root translation costs ~no work") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton);
    const Vec3 rest = skeleton.bind_local(0).translation;
    const Vec3 velocity(1.2f, 0.0f, -0.8f);
    const Clip clip = make_clip(skeleton, 60.0f, 61, [&](float t, Pose& pose) {
      pose.root_translation = rest + t * velocity;
    });
    const float w = total(clip_work(model, skeleton, clip));
    // Only the float rounding of the trace is left: under a thousandth of the kinetic energy.
    const float kinetic = 0.5f * model.total_mass() * velocity.squaredNorm();
    CAPTURE(w);
    CHECK(w < 1e-3f * kinetic);
  }

  TEST_CASE("work of an oscillation scales with amplitude² · frequency³") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton);
    const float base = sway_work(skeleton, model, 0.05f, 1.0f);
    // Σ|m a·v| dt over whole periods of x = A sin ωt is m A² ω³ T / π.
    const float omega = 2.0f * kPi;
    const float analytic = 70.0f * 0.05f * 0.05f * omega * omega * omega * 2.0f / kPi;
    CHECK(base == doctest::Approx(analytic).epsilon(0.03));
    CHECK(sway_work(skeleton, model, 0.10f, 1.0f) / base == doctest::Approx(4.0f).epsilon(0.02));
    CHECK(sway_work(skeleton, model, 0.05f, 2.0f) / base == doctest::Approx(8.0f).epsilon(0.03));
  }

  TEST_CASE("a looping clip is differenced across its seam") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton);
    const Vec3 rest = skeleton.bind_local(0).translation;
    auto sway = [&](float t, Pose& pose) {
      pose.root_translation = rest + Vec3(0.05f * std::sin(2.0f * kPi * t + kPi / 4), 0.0f, 0.0f);
    };
    // One period, 1 s: the loop's work is the full period's. The phase puts the seam at peak
    // power, which the open clip, without a central difference at its ends, misses.
    const float looped =
        total(clip_work(model, skeleton, make_clip(skeleton, 60.0f, 61, sway, true)));
    const float open = total(clip_work(model, skeleton, make_clip(skeleton, 60.0f, 61, sway)));
    const float omega = 2.0f * kPi;
    CHECK(looped ==
          doctest::Approx(70.0f * 0.05f * 0.05f * omega * omega * omega / kPi).epsilon(0.03));
    CHECK(open < 0.985f * looped);
  }

  TEST_CASE("a mirrored clip costs the same work, left and right swapped") {
    const Skeleton skeleton = default_skeleton();
    const BodyModel model = default_model(skeleton);
    const Vec3 rest = skeleton.bind_local(0).translation;
    // A left-arm block with a lean to the right and a step of the left foot.
    RawClip raw =
        make_clip(skeleton, 30.0f, 46, [&](float t, Pose& pose) {
          const float u = ease_in_out(t / 1.5f);
          set_rotation(pose, Role::kUpperArmL,
                       Quat(Eigen::AngleAxisf(1.2f * u, Vec3(0, 0.3f, 1).normalized())));
          set_rotation(pose, Role::kForearmL, Quat(Eigen::AngleAxisf(1.6f * u, Vec3::UnitY())));
          set_rotation(pose, Role::kSpine, Quat(Eigen::AngleAxisf(-0.3f * u, Vec3::UnitZ())));
          set_rotation(pose, Role::kThighL,
                       Quat(Eigen::AngleAxisf(-0.5f * std::sin(kPi * u), Vec3::UnitX())));
          pose.root_translation = rest + Vec3(-0.12f * u, -0.05f * u, 0.04f * u);
        }).to_raw();
    const Clip clip = std::move(Clip::build(raw, kRoleCount)).value();
    const Clip mirrored = std::move(Clip::build(mirror_clip(raw), kRoleCount)).value();
    const auto w = clip_work(model, skeleton, clip);
    const auto wm = clip_work(model, skeleton, mirrored);
    CHECK(total(wm) == doctest::Approx(total(w)).epsilon(1e-4));
    CHECK(w[static_cast<size_t>(index_of(Segment::kHandL))] >
          10.0f * w[static_cast<size_t>(index_of(Segment::kHandR))]);
    for (Segment s : all_segments()) {
      CAPTURE(segment_name(s));
      const float expected = w[static_cast<size_t>(index_of(s))];
      CHECK(wm[static_cast<size_t>(index_of(mirror_segment(s)))] ==
            doctest::Approx(expected).epsilon(1e-3));
    }
  }

  TEST_CASE("bad definitions are refused, naming the problem") {
    const Skeleton skeleton = default_skeleton();
    SUBCASE("NaN mass") {
      auto m = BodyModel::build(skeleton, BodyModelDef{std::nanf("")});
      REQUIRE_FALSE(m.ok());
      CHECK(m.error().code == ErrorCode::kInvalidArgument);
      CHECK(m.error().message.find("total_mass") != std::string::npos);
      CHECK(m.error().message.find("not finite") != std::string::npos);
    }
    SUBCASE("zero and out-of-range masses") {
      for (float mass : {0.0f, -70.0f, 4.9f, 300.5f, INFINITY}) {
        CAPTURE(mass);
        auto m = BodyModel::build(skeleton, BodyModelDef{mass});
        REQUIRE_FALSE(m.ok());
        CHECK(m.error().message.find("total_mass") != std::string::npos);
      }
      CHECK(BodyModelDef{}.validate().ok());
    }
  }

  TEST_CASE("non-canonical and degenerate skeletons are refused, naming the joint") {
    SUBCASE("renamed joint") {
      RawSkeleton raw = default_skeleton().to_raw();
      raw.names[static_cast<size_t>(index_of(Role::kNeck))] = "Neck";
      const Skeleton skeleton = std::move(Skeleton::build(raw)).value();
      auto m = BodyModel::build(skeleton);
      REQUIRE_FALSE(m.ok());
      CHECK(m.error().message.find("canonical") != std::string::npos);
      CHECK(m.error().message.find("'Neck'") != std::string::npos);
    }
    SUBCASE("too few joints") {
      RawSkeleton raw;
      raw.names = {"pelvis", "spine"};
      raw.parents = {-1, 0};
      raw.bind_local = {Transform{}, Transform{Quat::Identity(), Vec3(0, 0.1f, 0)}};
      const Skeleton skeleton = std::move(Skeleton::build(raw)).value();
      auto m = BodyModel::build(skeleton);
      REQUIRE_FALSE(m.ok());
      CHECK(m.error().message.find("2 joints") != std::string::npos);
    }
    SUBCASE("zero-length forearm") {
      std::vector<Vec3> offsets = default_canonical_offsets(kHeight);
      offsets[static_cast<size_t>(index_of(Role::kHandL))] = Vec3::Zero();
      const Skeleton skeleton = std::move(make_canonical_skeleton(offsets)).value();
      auto m = BodyModel::build(skeleton);
      REQUIRE_FALSE(m.ok());
      CHECK(m.error().message.find("'forearm_l' -> 'hand_l'") != std::string::npos);
    }
  }
}

}  // namespace flinch
