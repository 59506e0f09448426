// SPDX-License-Identifier: MIT
// The stance of a responding body: which feet are planted, whether the body can take a hit where
// it stands, steps to catch it, or falls.
//
// Before every physics step it pins the feet the motion has planted (and lets go of the ones the
// motion lifts or a ball strikes), so that a planted foot never skates. After a hit it watches the
// body's capture point (the centre of mass plus its horizontal velocity over omega0 = sqrt(g / h),
// the point the linear inverted pendulum comes to rest over): inside the support polygon of the
// pinned feet the hold (the feet's friction, Ragdoll) takes the push back where the body stands;
// outside it by more than a foot's length, the nearer foot steps onto the capture point, the body
// following to the middle of its new stance, with the legs solved by the synthesis' leg IK; farther
// than the longest step from the standing foot, the body falls (Ragdoll::knock_down). The bake's
// what-ifs and the game's responses run this one code (PhysicalResponse).
#pragma once

#include <array>
#include <span>
#include <vector>

#include "runtime/anim/math.h"
#include "runtime/anim/pose.h"
#include "runtime/body/body_model.h"

namespace flinch {

class Ragdoll;
class Skeleton;

struct StanceDef {
  /// A foot of the motion is planted while its sole is this close to the floor... [Units: m]
  float plant_height = 0.03f;
  /// ...and it moves slower than this. [Units: m/s]
  float plant_speed = 0.2f;
  /// The capture point may leave the support polygon by this many foot lengths before the body
  /// steps (within it, hips and ankles catch the push).
  float step_after_feet = 1.0f;
  /// The longest step, in leg lengths (hip to sole): a capture point farther than that from the
  /// standing foot cannot be caught and the body falls.
  float max_step_legs = 0.9f;
  float step_time = 0.3f;     ///< Lift to touch-down. [Units: s]
  float step_height = 0.08f;  ///< Of the swing foot at mid-step. [Units: m]
  /// Steps and falls are decided for this long after the last hit. [Units: s]
  float watch_time = 0.6f;
  int max_steps = 2;  ///< Steps per response; a push the last one does not catch fells the body.
  bool operator==(const StanceDef&) const = default;
};

enum class StanceState : uint8_t { kStanding, kStepping, kFallen };
const char* to_string(StanceState s);

class Stance {
 public:
  /// `skeleton` and `body` outlive the stance.
  Stance(const Skeleton& skeleton, const BodyModel& body, const StanceDef& def);

  /// Before a physics step: pins and lets go of feet after the motion's `target` (model
  /// transforms at the step's end), decides on a step or a fall when `hit_since` is the time since
  /// the last hit (negative: none yet), and returns the target the ragdoll should track: `target`
  /// itself, or the stepped body (in scratch owned by the stance). Allocates nothing after the
  /// first call.
  std::span<const Transform> before_step(Ragdoll& ragdoll, std::span<const Transform> target,
                                         float dt, float hit_since);

  StanceState state() const { return state_; }
  int steps_taken() const { return steps_taken_; }
  /// Where the steps have moved the body: the mean of the feet's displacements (model frame,
  /// horizontal). [Units: m]
  Vec3 displacement() const { return 0.5f * (shift_[0] + shift_[1]); }
  /// Of the last step: the capture point's distance outside the support polygon when it was
  /// checked (0 inside), and the polygon's own. [Units: m]
  float capture_outside() const { return capture_outside_; }
  float foot_length() const { return foot_length_; }
  float max_step() const { return max_step_; }

 private:
  void plant_feet(Ragdoll& ragdoll, std::span<const Transform> target, float dt);
  void decide(Ragdoll& ragdoll);
  std::span<const Transform> stepped_target(std::span<const Transform> target, float dt);

  const Skeleton& skeleton_;
  const BodyModel& body_;
  StanceDef def_;
  float foot_length_ = 0.0f;
  float max_step_ = 0.0f;
  StanceState state_ = StanceState::kStanding;
  int steps_taken_ = 0;
  float capture_outside_ = 0.0f;
  std::array<Vec3, 2> shift_{Vec3::Zero(), Vec3::Zero()};      // per foot, by the steps so far
  std::array<Vec3, 2> last_sole_{Vec3::Zero(), Vec3::Zero()};  // of the motion, for its speed
  bool have_last_sole_ = false;
  std::array<float, 2> struck_{0.0f, 0.0f};  // the threats' impulse on each foot so far
  int swing_ = -1;                           // the stepping foot's side
  Vec3 step_from_ = Vec3::Zero();
  Vec3 step_to_ = Vec3::Zero();
  float step_clock_ = 0.0f;
  Pose pose_;
  std::vector<Transform> model_;
};

}  // namespace flinch
