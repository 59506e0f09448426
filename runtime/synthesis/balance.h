// SPDX-License-Identifier: MIT
// Balance adjustment (paper, "Balance Adjustment"): place the pelvis so that the centre of mass
// moves over the support foot while both feet stay where they are. An L-BFGS solve (LBFGS++) of a
// linearised centre-of-mass model places the pelvis; analytic leg IK then re-poses the legs, and
// the true centre of mass (runtime/body) corrects the linearisation in a few outer rounds.
#pragma once

#include <array>
#include <memory>
#include <span>

#include "runtime/anim/math.h"
#include "runtime/anim/pose.h"
#include "runtime/body/body_model.h"

namespace flinch {

class Skeleton;

/// Where a foot is held: ankle (foot joint) position and the foot's world rotation, model space.
struct FootTarget {
  Vec3 ankle = Vec3::Zero();
  Quat rotation = Quat::Identity();
};

struct BalanceSettings {
  int max_rounds = 4;            ///< Outer corrections with the true centre of mass.
  float tolerance_m = 0.001f;    ///< Stop when the COM is this close to its goal. [Units: m]
  float reach_margin = 0.995f;   ///< A held leg may stretch to this fraction of its length.
  float lowering_weight = 4.0f;  ///< Cost of lowering the pelvis relative to moving it aside.
};

struct BalanceResult {
  Vec3 pelvis_offset = Vec3::Zero();  ///< Added to the pose's root translation. [Units: m]
  Vec3 com = Vec3::Zero();            ///< The centre of mass reached (model space). [Units: m]
  float goal_error_m = 0.0f;          ///< Horizontal distance left to the goal. [Units: m]
  int solver_iterations = 0;          ///< L-BFGS iterations over all rounds.
};

/// L-BFGS's working memory for balance_pelvis (lbfgs_in_place.h: LBFGS++'s iteration on kept
/// vectors), so one solver that lives with its caller's scratch makes a balance allocate nothing
/// (a game frame that plans a transition takes no heap memory). Made ready on construction; a
/// copy is a solver of its own. Each solve starts from a clean state, so the result does not
/// depend on the solves before it.
class BalanceSolver {
 public:
  BalanceSolver();
  ~BalanceSolver();
  BalanceSolver(const BalanceSolver&);
  BalanceSolver& operator=(const BalanceSolver&);

  struct State;
  State& state() { return *state_; }

 private:
  std::unique_ptr<State> state_;
};

/// Finds the pelvis offset that puts the horizontal centre of mass of `pose` (legs re-solved to
/// hold `feet`) on `com_goal_xz` (x, z), preferring small moves, keeping both legs within reach.
/// `pose` is left with the offset applied and its legs solved; `model` (scratch, joint_count
/// transforms) holds its FK on return. Deterministic; allocates nothing.
BalanceResult balance_pelvis(const Skeleton& skeleton, const BodyModel& body,
                             const std::array<FootTarget, 2>& feet,
                             const Eigen::Vector2f& com_goal_xz, Pose& pose,
                             std::span<Transform> model, BalanceSolver& solver,
                             const BalanceSettings& settings = {});

/// Both legs of `pose` solved to `feet` (FK in `model` first computed from `pose`), each knee
/// kept in the pose's own bending plane or, with `knee_poles`, pointed toward its pole.
void hold_feet(const Skeleton& skeleton, const std::array<FootTarget, 2>& feet, Pose& pose,
               std::span<Transform> model, const std::array<Vec3, 2>* knee_poles = nullptr);

}  // namespace flinch
