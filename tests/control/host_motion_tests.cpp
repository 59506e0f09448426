// SPDX-License-Identifier: MIT
// The host's motion history: it finds the cycle a repeating motion has and plays it on, and
// finds none in a motion that stands still or does not come back within a slow walk's cycle.
// (The mocap walk's foresight is tested with the walking character, walking_prediction_tests.)
#include <doctest/doctest.h>

#include <cmath>

#include "runtime/anim/humanoid.h"
#include "runtime/control/host_motion.h"

namespace flinch {
namespace {

constexpr float kFrame = 1.0f / 60.0f;
constexpr float kTwoPi = 6.2831853f;

// Every joint swings about its own axis with `period`, each a little out of phase with the
// last; the character walks on along +Z at 1.3 m/s, swaying sideways with the same period.
struct Swing {
  float period = 0.9f;
  float amplitude = 0.6f;  // [rad]

  void at(float t, Pose& pose, Transform& placement) const {
    const float phase = kTwoPi * t / period;
    for (size_t j = 0; j < pose.rotations.size(); ++j) {
      const float a = amplitude * std::sin(phase + 0.3f * static_cast<float>(j));
      const Vec3 axis = Vec3(1.0f, 0.2f * static_cast<float>(j % 3), 0.0f).normalized();
      pose.rotations[j] = Quat(Eigen::AngleAxisf(a, axis));
    }
    pose.root_translation = Vec3(0.0f, 0.9f + 0.03f * std::sin(2.0f * phase), 0.0f);
    placement = {Quat::Identity(), Vec3(0.04f * std::sin(phase), 0.0f, 1.3f * t)};
  }
};

// Records `swing` at 60 Hz up to `until`; leaves `pose` and `placement` at the time returned.
float record_swing(const Swing& swing, float until, HostMotionHistory& history, Pose& pose,
                   Transform& placement) {
  float t = 0.0f;
  for (; t < until; t += kFrame) {
    swing.at(t, pose, placement);
    history.record(t, pose, placement);
  }
  swing.at(t, pose, placement);
  return t;
}

float worst_joint_error(const Pose& a, const Pose& b) {
  float worst = 0.0f;
  for (size_t j = 0; j < a.rotations.size(); ++j) {
    worst = std::max(worst, a.rotations[j].angularDistance(b.rotations[j]));
  }
  return worst;
}

}  // namespace

TEST_SUITE("host_motion") {
  TEST_CASE("a repeating motion's cycle is found, and played on with the placement") {
    for (const float period : {0.5f, 0.9f, 1.4f}) {
      CAPTURE(period);
      Swing swing;
      swing.period = period;
      HostMotionHistory history;
      Pose pose(kRoleCount);
      Transform placement;
      const float t = record_swing(swing, 2.0f, history, pose, placement);
      REQUIRE(history.find_cycle(t, pose, placement));
      CHECK(history.cycle() == doctest::Approx(period).epsilon(0.01));
      for (const float ahead : {0.05f, 0.3f, 0.7f, 1.2f}) {
        CAPTURE(ahead);
        Pose truth(kRoleCount), foreseen(kRoleCount);
        Transform truth_placement, moved;
        swing.at(t + ahead, truth, truth_placement);
        history.predict(ahead, foreseen, moved);
        CHECK(worst_joint_error(truth, foreseen) < 0.05f);
        CHECK((truth.root_translation - foreseen.root_translation).norm() < 0.005f);
        CHECK(((placement * moved).translation - truth_placement.translation).norm() < 0.02f);
      }
    }
  }

  TEST_CASE("a motion that stands still or does not come back has no cycle") {
    HostMotionHistory history;
    Pose pose(kRoleCount);
    Transform placement;
    SUBCASE("standing still") {
      float t = 0.0f;
      for (; t < 2.0f; t += kFrame) history.record(t, pose, placement);
      CHECK_FALSE(history.find_cycle(t, pose, placement));
      // The prediction is then the pose of the moment, where it stands.
      Pose foreseen(kRoleCount);
      Transform moved;
      history.predict(0.4f, foreseen, moved);
      CHECK(worst_joint_error(pose, foreseen) == 0.0f);
      CHECK(moved.translation.norm() == 0.0f);
    }
    SUBCASE("a slow turn of every joint, one way") {
      float t = 0.0f;
      auto turn = [&](float time) {
        for (Quat& q : pose.rotations) q = Quat(Eigen::AngleAxisf(0.8f * time, Vec3::UnitY()));
      };
      for (; t < 2.0f; t += kFrame) {
        turn(t);
        history.record(t, pose, placement);
      }
      turn(t);
      CHECK_FALSE(history.find_cycle(t, pose, placement));
    }
    SUBCASE("too little history for a cycle") {
      const float t = record_swing(Swing{}, 0.5f, history, pose, placement);
      CHECK_FALSE(history.find_cycle(t, pose, placement));
    }
    SUBCASE("forgotten after a reset") {
      const float t = record_swing(Swing{}, 2.0f, history, pose, placement);
      REQUIRE(history.find_cycle(t, pose, placement));
      history.reset();
      CHECK_FALSE(history.find_cycle(t, pose, placement));
    }
  }

  TEST_CASE("poses are kept at the sample interval, not every frame") {
    HostMotionHistory history;
    Pose pose(kRoleCount);
    const Transform placement;
    CHECK(history.wants_sample(0.0f));
    history.record(0.0f, pose, placement);
    CHECK_FALSE(history.wants_sample(kFrame));
    CHECK(history.wants_sample(HostMotionHistory::kSampleInterval));
  }
}

}  // namespace flinch
