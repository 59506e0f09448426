// SPDX-License-Identifier: MIT
// Training the selector with libsvm (C-SVC, polynomial kernel) and turning the trained model into
// the runtime's ClassifierDef. libsvm's own model files are never read: the runtime loads the
// .fcls archive with its own checked reader (DESIGN.md §3).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "runtime/core/result.h"
#include "runtime/selection/classifier.h"

struct svm_model;

namespace flinch::tools {

/// The training range of every feature (rows of equal width).
FeatureScaling fit_scaling(std::span<const std::vector<double>> rows);

struct SvmParams {
  double c = 1.0;  ///< Cost. [Limit: > 0]
  PolyKernel kernel;
  double eps = 1e-2;  ///< libsvm's stopping tolerance.
  double cache_mb = 100.0;
};

/// A trained libsvm model with the training rows it points into (libsvm keeps pointers to them).
class SvmModel {
 public:
  /// Trains on `rows` (already scaled) with integer `labels`. Fails when libsvm refuses the
  /// parameters (its message) or the data is empty or ragged.
  static Result<SvmModel> train(std::span<const std::vector<double>> rows,
                                std::span<const int32_t> labels, const SvmParams& params);
  /// libsvm's in-memory model for a runtime ClassifierDef (what svm_load_model would build from
  /// the same numbers), so that svm_predict can be compared with the evaluator on a shipped
  /// .fcls. Fails on a def that does not validate.
  static Result<SvmModel> from_def(const ClassifierDef& def);
  SvmModel(SvmModel&&) noexcept;
  SvmModel& operator=(SvmModel&&) noexcept;
  ~SvmModel();

  /// libsvm's own prediction (svm_predict) for a scaled row: the reference the runtime
  /// evaluator must match label for label.
  int32_t predict(std::span<const double> scaled_row) const;

  /// The runtime form: support vectors, coefficients, rho and labels copied out.
  ClassifierDef to_def(std::vector<std::string> feature_names, FeatureScaling scaling) const;

 private:
  SvmModel() = default;
  struct Data;
  std::unique_ptr<Data> data_;
};

}  // namespace flinch::tools
