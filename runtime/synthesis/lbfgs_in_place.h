// SPDX-License-Identifier: MIT
// LBFGS++'s L-BFGS iteration on vectors that are sized once.
//
// LBFGSSolver::minimize hands the BFGS update its two correction vectors as expressions
// (x - x_previous, gradient - gradient_previous); Eigen binds each to an Eigen::Ref by
// evaluating it into a fresh heap vector, so every iteration allocates twice. The balance solve
// runs a few hundred iterations a frame while characters anticipate, and a console title's
// budget wants none of that memory on the C heap. This driver evaluates the two corrections into
// vectors it keeps and otherwise makes LBFGS++'s calls (BFGSMat, LineSearchBacktracking) in
// LBFGS++'s order with LBFGS++'s tests, so its iterates, iteration counts and exceptions are
// LBFGS++'s to the bit (test "the in-place L-BFGS follows LBFGS++ to the bit"): the classifiers
// baked with LBFGSSolver stay valid.
#pragma once

#include <LBFGS.h>

#include <algorithm>
#include <cmath>

namespace flinch {

class InPlaceLbfgs {
 public:
  using Vector = Eigen::VectorXd;

  explicit InPlaceLbfgs(const LBFGSpp::LBFGSParam<double>& param) : param_(param) {
    param_.check_param();
  }

  /// Sizes every kept vector for problems of `n` variables; a solve of that size then allocates
  /// nothing (the line search's exceptions aside, as in LBFGS++).
  void prepare(Eigen::Index n) {
    bfgs_.reset(static_cast<int>(n), param_.m);
    for (Vector* v : {&previous_x_, &gradient_, &previous_gradient_, &direction_, &step_taken_,
                      &gradient_change_}) {
      v->resize(n);
    }
    if (param_.past > 0) objective_history_.resize(param_.past);
  }

  /// LBFGSSolver::minimize: minimises `f` (f(x, gradient) returns the value and writes the
  /// gradient) from `x`, leaving the best point in `x` and its value in `fx`; returns the
  /// iterations used. Throws what LBFGS++'s line search throws, with `x` as LBFGS++ leaves it.
  template <typename Objective>
  int minimize(Objective& f, Vector& x, double& fx) {
    prepare(x.size());
    const int past = param_.past;
    fx = f(x, gradient_);
    double gradient_norm = gradient_.norm();
    if (past > 0) objective_history_[0] = fx;
    if (converged(gradient_norm, x)) return 1;

    direction_.noalias() = -gradient_;
    double step = 1.0 / direction_.norm();
    for (int k = 1;; ++k) {
      previous_x_.noalias() = x;
      previous_gradient_.noalias() = gradient_;
      LBFGSpp::LineSearchBacktracking<double>::LineSearch(f, fx, x, gradient_, step, direction_,
                                                          previous_x_, param_);
      gradient_norm = gradient_.norm();
      if (converged(gradient_norm, x)) return k;
      if (past > 0) {
        const double then = objective_history_[k % past];
        const double scale = std::max(std::max(std::abs(fx), std::abs(then)), 1.0);
        if (k >= past && std::abs(then - fx) <= param_.delta * scale) return k;
        objective_history_[k % past] = fx;
      }
      if (param_.max_iterations != 0 && k >= param_.max_iterations) return k;
      // The two corrections LBFGSSolver passes as expressions, evaluated in place.
      step_taken_.noalias() = x - previous_x_;
      gradient_change_.noalias() = gradient_ - previous_gradient_;
      bfgs_.add_correction(step_taken_, gradient_change_);
      bfgs_.apply_Hv(gradient_, -1.0, direction_);
      step = 1.0;
    }
  }

 private:
  bool converged(double gradient_norm, const Vector& x) const {
    return gradient_norm <= param_.epsilon || gradient_norm <= param_.epsilon_rel * x.norm();
  }

  LBFGSpp::LBFGSParam<double> param_;
  LBFGSpp::BFGSMat<double> bfgs_;
  Vector objective_history_, previous_x_, gradient_, previous_gradient_, direction_, step_taken_,
      gradient_change_;
};

}  // namespace flinch
