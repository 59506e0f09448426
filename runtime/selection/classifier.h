// SPDX-License-Identifier: MIT
// The runtime evaluator of the trained selector: a multi-class C-SVC with the polynomial kernel
// (gamma x.y + coef0)^degree, one-vs-one voting exactly as libsvm's svm_predict does it, over
// support vectors held in one contiguous array, with the feature scaling stored beside them.
// Built from a ClassifierDef (what the bake writes into the .fcls archive); predicting allocates
// nothing (the caller owns a ClassifierScratch).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "runtime/core/result.h"

namespace flinch {

/// Linear map of each feature to [-1, 1] from its training range: x' = -1 + 2 (x - lo) / (hi - lo);
/// a feature that never varied (hi == lo) maps to 0.
struct FeatureScaling {
  std::vector<double> lo, hi;
  double apply(size_t feature, double x) const;
};

struct PolyKernel {
  double gamma = 1.0;
  double coef0 = 0.0;
  int degree = 3;  ///< [Limit: 1..10]
};

/// Everything a classifier is made of, in libsvm's layout: class c's support vectors are rows
/// [start_c, start_c + count_c) of `support_vectors` (row-major, feature_count wide, already
/// scaled); `coefficients` holds (classes - 1) rows of sv_count; `rho` one value per class pair
/// (0,1), (0,2), ... (1,2), ...; `labels` the class labels in libsvm's order.
struct ClassifierDef {
  std::vector<std::string> feature_names;
  FeatureScaling scaling;
  PolyKernel kernel;
  std::vector<int32_t> labels;
  std::vector<int32_t> class_sv_counts;
  std::vector<double> support_vectors;
  std::vector<double> coefficients;
  std::vector<double> rho;

  /// Every size consistent, every number finite, degree within [1, 10], at least two classes.
  Status validate() const;
};

/// Per-thread working memory for predict().
struct ClassifierScratch {
  std::vector<double> scaled, kernel, decision;
  std::vector<int> votes;
  std::vector<double> margin;  ///< Per class: its signed one-vs-one decision values (rank()).
};

class Classifier;

/// One scratch per classifier, found by its address: a scene's characters share them (a scene
/// steps one character at a time), whichever of their classifiers a choice uses.
class ClassifierScratchPool {
 public:
  /// The scratch of `classifier`, made on its first use.
  ClassifierScratch& for_classifier(const Classifier& classifier);
  /// Drops the scratch of `classifier`: once nothing uses it, the host may destroy it and build
  /// another, of another size, at the same address.
  void forget(const Classifier* classifier);
  size_t size() const { return scratch_.size(); }

 private:
  std::vector<std::pair<const Classifier*, std::unique_ptr<ClassifierScratch>>> scratch_;
};

class Classifier {
 public:
  static Result<Classifier> build(ClassifierDef def);

  int feature_count() const { return static_cast<int>(def_.feature_names.size()); }
  int class_count() const { return static_cast<int>(def_.labels.size()); }
  int sv_count() const { return sv_count_; }
  /// Non-zero one-vs-one coefficients (the work of a prediction besides the kernels).
  size_t pair_term_count() const { return pair_coef_.size(); }
  const ClassifierDef& def() const { return def_; }

  /// Scratch sized for this classifier.
  ClassifierScratch make_scratch() const;

  /// The label for unscaled `features` (feature_count values). Allocates nothing.
  int32_t predict(std::span<const double> features, ClassifierScratch& scratch) const;

  /// The class labels best first, as many as fit in `out` (at most class_count()): predict()'s
  /// label, then the others by their one-vs-one votes, ties by their margin (the sum of their
  /// decision values, signed so that a pair won counts positive: how far from the boundaries
  /// the class stands). A shortlist of the candidates worth simulating. Returns how many were
  /// written. Allocates nothing.
  int rank(std::span<const double> features, ClassifierScratch& scratch,
           std::span<int32_t> out) const;

 private:
  // The kernels, the one-vs-one decisions and votes into `scratch`; the index of the class
  // libsvm predicts.
  int vote(std::span<const double> features, ClassifierScratch& scratch) const;

  explicit Classifier(ClassifierDef def);
  ClassifierDef def_;
  int sv_count_ = 0;
  std::vector<int> class_start_;
  // The one-vs-one decisions without their zero coefficients: pair p sums
  // pair_coef_[t] * kernel[pair_sv_[t]] for t in [pair_begin_[p], pair_begin_[p + 1]), in
  // libsvm's order. An SV of class i is a support vector of only some of the pairs (i, j), so
  // most of libsvm's (classes - 1) x SVs coefficients are zero; skipping exact zeros leaves every
  // sum bit-identical to libsvm's.
  std::vector<int32_t> pair_sv_;
  std::vector<double> pair_coef_;
  std::vector<size_t> pair_begin_;
};

}  // namespace flinch
