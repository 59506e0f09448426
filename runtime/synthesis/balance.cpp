// SPDX-License-Identifier: MIT
#include "runtime/synthesis/balance.h"

#include <algorithm>
#include <cmath>

#include "runtime/anim/leg_ik.h"
#include "runtime/anim/skeleton.h"
#include "runtime/synthesis/lbfgs_in_place.h"

namespace flinch {
namespace {

size_t at(Role r) { return static_cast<size_t>(index_of(r)); }

// How much of a pelvis translation each leg segment's COM follows when the feet are held: the
// thigh's COM (41 % down from the hip, de Leva) moves with the hip more than the shank's (the
// knee moves about half as far as the hip); the foot stays. Exactness is not needed: the outer
// rounds correct with the true centre of mass.
constexpr float kThighFollow = 0.6f;
constexpr float kShankFollow = 0.25f;

// The linearised problem: COM(x) = com0 + gain * x for a pelvis offset x; hips at hip0 + x must
// stay within reach of the held ankles.
struct PelvisProblem {
  Eigen::Vector2d com0_xz, goal_xz;
  double gain = 1.0;
  std::array<Eigen::Vector3d, 2> hip0, ankle;
  double reach = 1.0;
  double lowering_weight = 4.0;

  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& grad) const {
    const Eigen::Vector2d com = com0_xz + gain * Eigen::Vector2d(x[0], x[2]);
    const Eigen::Vector2d miss = com - goal_xz;
    double f = 100.0 * miss.squaredNorm();
    grad.setZero(3);
    grad[0] = 200.0 * gain * miss[0];
    grad[2] = 200.0 * gain * miss[1];
    // Small moves are preferred; lowering costs more than shifting (it shows as a crouch).
    f += 0.01 * (x[0] * x[0] + x[2] * x[2]) + 0.01 * lowering_weight * x[1] * x[1];
    grad[0] += 0.02 * x[0];
    grad[2] += 0.02 * x[2];
    grad[1] += 0.02 * lowering_weight * x[1];
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d leg =
          hip0[static_cast<size_t>(side)] + x - ankle[static_cast<size_t>(side)];
      const double length = leg.norm();
      const double over = length - reach;
      if (over > 0.0 && length > 1e-9) {
        f += 1e4 * over * over;
        grad += 2e4 * over * leg / length;
      }
    }
    return f;
  }
};

float follow_gain(const BodyModel& body) {
  float moved = 0.0f;
  for (const BodySegment& s : body.segments()) moved += s.mass;
  float legs = 0.0f;
  for (Segment s : {Segment::kThighL, Segment::kThighR}) {
    legs += (1.0f - kThighFollow) * body.segment(s).mass;
  }
  for (Segment s : {Segment::kShinL, Segment::kShinR}) {
    legs += (1.0f - kShankFollow) * body.segment(s).mass;
  }
  for (Segment s : {Segment::kFootL, Segment::kFootR}) legs += body.segment(s).mass;
  return (moved - legs) / body.total_mass();
}

}  // namespace

void hold_feet(const Skeleton& skeleton, const std::array<FootTarget, 2>& feet, Pose& pose,
               std::span<Transform> model, const std::array<Vec3, 2>* knee_poles) {
  local_to_model(skeleton, pose, model);
  for (int side = 0; side < 2; ++side) {
    const FootTarget& f = feet[static_cast<size_t>(side)];
    // The pose's own knee plane is kept: holding a foot where it already is changes nothing, so
    // the synthesis starts and ends exactly on its source and its example.
    solve_leg(skeleton, side, f.ankle, f.rotation, yaw_of(f.rotation), pose, model,
              KneeSeed::kKeepCurrent);
    if (knee_poles != nullptr) {
      aim_knee(skeleton, side, (*knee_poles)[static_cast<size_t>(side)], pose, model);
    }
  }
}

struct BalanceSolver::State {
  static LBFGSpp::LBFGSParam<double> parameters() {
    LBFGSpp::LBFGSParam<double> param;
    param.epsilon = 1e-9;
    param.max_iterations = 50;
    return param;
  }
  InPlaceLbfgs solver{parameters()};
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3);

  State() { solver.prepare(3); }
};

BalanceSolver::BalanceSolver() : state_(std::make_unique<State>()) {}
BalanceSolver::~BalanceSolver() = default;
BalanceSolver::BalanceSolver(const BalanceSolver&) : BalanceSolver() {}
BalanceSolver& BalanceSolver::operator=(const BalanceSolver&) { return *this; }

BalanceResult balance_pelvis(const Skeleton& skeleton, const BodyModel& body,
                             const std::array<FootTarget, 2>& feet,
                             const Eigen::Vector2f& com_goal_xz, Pose& pose,
                             std::span<Transform> model, BalanceSolver& balance_solver,
                             const BalanceSettings& settings) {
  BalanceResult result;
  const Vec3 root0 = pose.root_translation;
  PelvisProblem problem;
  problem.gain = follow_gain(body);
  problem.lowering_weight = settings.lowering_weight;
  problem.reach = settings.reach_margin *
                  std::min(leg_length(skeleton, kLeftLeg), leg_length(skeleton, kRightLeg));
  for (int side = 0; side < 2; ++side) {
    problem.ankle[static_cast<size_t>(side)] = feet[static_cast<size_t>(side)].ankle.cast<double>();
  }
  InPlaceLbfgs& solver = balance_solver.state().solver;
  const Eigen::Vector2d goal = com_goal_xz.cast<double>();
  Eigen::VectorXd& x = balance_solver.state().x;
  x.setZero();
  for (int round = 0;; ++round) {
    // Evaluate the offset with the true centre of mass, then linearise around it.
    pose.root_translation = root0 + x.cast<float>();
    hold_feet(skeleton, feet, pose, model);
    const Vec3 com = center_of_mass(body, model);
    result.com = com;
    result.pelvis_offset = x.cast<float>();
    result.goal_error_m = (Eigen::Vector2f(com.x(), com.z()) - com_goal_xz).norm();
    if (result.goal_error_m <= settings.tolerance_m || round == settings.max_rounds) break;
    problem.com0_xz =
        Eigen::Vector2d(com.x(), com.z()) - problem.gain * Eigen::Vector2d(x[0], x[2]);
    problem.goal_xz = goal;
    for (int side = 0; side < 2; ++side) {
      const LegRoles leg = leg_roles(side);
      problem.hip0[static_cast<size_t>(side)] =
          (model[at(leg.thigh)].translation.cast<double>() - x);
    }
    double fx = 0.0;
    try {
      result.solver_iterations += solver.minimize(problem, x, fx);
    } catch (const std::exception&) {
      // LBFGS++ throws when the line search cannot improve further: x holds the best point.
    }
  }
  return result;
}
}  // namespace flinch
