// SPDX-License-Identifier: MIT
// The balance's L-BFGS driver (runtime/synthesis/lbfgs_in_place.h) against LBFGS++'s own
// LBFGSSolver: the classifiers were baked with LBFGSSolver, so the driver must reproduce its
// iterates exactly, not merely converge to the same minimum.
#include <LBFGS.h>
#include <doctest/doctest.h>

#include <array>
#include <cstring>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "runtime/synthesis/lbfgs_in_place.h"

namespace flinch {
namespace {

// A pelvis-like problem: pull two coordinates toward a goal, prefer small moves, keep two
// "hips" within reach of two "ankles" (a stiff penalty, where the line search works hardest).
// With `rosenbrock`, a curved valley on top; with a large `offset`, values whose rounding hides
// the last decreases, so that the line search gives up and throws, as it sometimes does in the
// balance.
struct TestProblem {
  Eigen::Vector2d goal;
  std::array<Eigen::Vector3d, 2> hip, ankle;
  double reach = 0.9;
  double lowering = 4.0;
  bool rosenbrock = false;
  double offset = 0.0;

  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& grad) const {
    const Eigen::Vector2d miss = Eigen::Vector2d(x[0], x[2]) - goal;
    double f = offset + 100.0 * miss.squaredNorm() + 0.01 * lowering * x[1] * x[1];
    grad.setZero(3);
    grad[0] = 200.0 * miss[0];
    grad[2] = 200.0 * miss[1];
    grad[1] = 0.02 * lowering * x[1];
    for (size_t side = 0; side < 2; ++side) {
      const Eigen::Vector3d leg = hip[side] + x - ankle[side];
      const double over = leg.norm() - reach;
      if (over > 0.0) {
        f += 1e4 * over * over;
        grad += 2e4 * over * leg / leg.norm();
      }
    }
    if (rosenbrock) {
      const double a = 1.0 - x[0], b = x[2] - x[0] * x[0];
      f += a * a + 100.0 * b * b;
      grad[0] += -2.0 * a - 400.0 * x[0] * b;
      grad[2] += 200.0 * b;
    }
    return f;
  }
};

struct Outcome {
  Eigen::VectorXd x;
  double fx = 0.0;
  int iterations = -1;
  std::optional<std::string> thrown;  // the exception's message, if the solve threw
};

template <typename Solver>
Outcome solve(Solver& solver, TestProblem& problem, const Eigen::VectorXd& start) {
  Outcome out;
  out.x = start;
  try {
    out.iterations = solver.minimize(problem, out.x, out.fx);
  } catch (const std::exception& e) {
    out.thrown = e.what();
  }
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

LBFGSpp::LBFGSParam<double> balance_parameters() {
  LBFGSpp::LBFGSParam<double> param;  // as BalanceSolver sets them
  param.epsilon = 1e-9;
  param.max_iterations = 50;
  return param;
}

}  // namespace

TEST_SUITE("synthesis") {
  TEST_CASE("the in-place L-BFGS follows LBFGS++ to the bit, exceptions included") {
    std::mt19937 rng(20261224);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto vec3 = [&](double scale) {
      Eigen::Vector3d v;
      for (int i = 0; i < 3; ++i) v[i] = scale * u(rng);
      return v;
    };
    for (const bool history : {false, true}) {
      LBFGSpp::LBFGSParam<double> param = balance_parameters();
      if (history) param.past = 3;  // the objective-history test too
      // One in-place solver across every problem, as a character's scratch keeps it.
      InPlaceLbfgs kept(param);
      int thrown = 0, capped = 0;
      for (int trial = 0; trial < 600; ++trial) {
        CAPTURE(trial);
        CAPTURE(history);
        TestProblem problem;
        problem.goal = Eigen::Vector2d(u(rng), u(rng)) * 0.2;
        for (size_t side = 0; side < 2; ++side) {
          problem.hip[side] = Eigen::Vector3d(side == 0 ? 0.1 : -0.1, 0.9, 0.0) + vec3(0.02);
          problem.ankle[side] = Eigen::Vector3d(side == 0 ? 0.12 : -0.12, 0.08, 0.0) + vec3(0.1);
        }
        problem.rosenbrock = trial % 3 == 0;
        problem.offset = trial % 4 == 1 ? 1e8 : 0.0;
        Eigen::VectorXd start = Eigen::VectorXd::Zero(3);
        if (trial % 2 == 1) start = vec3(0.3);
        LBFGSpp::LBFGSSolver<double> reference(param);
        const Outcome a = solve(reference, problem, start);
        const Outcome b = solve(kept, problem, start);
        REQUIRE(a.thrown.has_value() == b.thrown.has_value());
        if (a.thrown) {
          CHECK(*a.thrown == *b.thrown);
          ++thrown;
        } else {
          CHECK(a.iterations == b.iterations);
          CHECK(same_bits(a.fx, b.fx));
          capped += a.iterations == param.max_iterations ? 1 : 0;
        }
        for (int i = 0; i < 3; ++i) CHECK(same_bits(a.x[i], b.x[i]));
      }
      MESSAGE(std::string(history ? "with" : "without")
              << " history: " << thrown << " solves threw, " << capped
              << " ran to the iteration cap");
      // Without the history test (the balance's parameters) the battery reaches the line
      // search's failures and the iteration cap, not only easy minima; with it, the history test
      // stops the flat runs before the line search fails.
      if (!history) {
        CHECK(thrown > 0);
        CHECK(capped > 0);
      }
    }
  }
}

}  // namespace flinch
