// SPDX-License-Identifier: MIT
#include "runtime/selection/classifier.h"

#include <algorithm>
#include <cmath>

namespace flinch {
namespace {

Error bad(const std::string& what) { return Error{ErrorCode::kCorruptData, "classifier: " + what}; }

bool all_finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// (gamma x.y + coef0)^degree by repeated multiplication, as libsvm's powi does.
double poly(double base, int degree) {
  double result = 1.0;
  for (int t = degree; t > 0; t /= 2) {
    if (t % 2 == 1) result *= base;
    base *= base;
  }
  return result;
}

}  // namespace

double FeatureScaling::apply(size_t feature, double x) const {
  const double l = lo[feature], h = hi[feature];
  if (h == l) return 0.0;
  return -1.0 + 2.0 * (x - l) / (h - l);
}

Status ClassifierDef::validate() const {
  const size_t d = feature_names.size();
  const size_t k = labels.size();
  if (d == 0) return bad("no features");
  if (k < 2) return bad("fewer than two classes");
  if (scaling.lo.size() != d || scaling.hi.size() != d)
    return bad("scaling does not match the features");
  if (!all_finite(scaling.lo) || !all_finite(scaling.hi)) return bad("scaling is not finite");
  for (size_t i = 0; i < d; ++i) {
    if (scaling.hi[i] < scaling.lo[i])
      return bad("scaling range of '" + feature_names[i] + "' is inverted");
  }
  if (!std::isfinite(kernel.gamma) || !std::isfinite(kernel.coef0) || kernel.degree < 1 ||
      kernel.degree > 10) {
    return bad("kernel parameters out of range");
  }
  if (class_sv_counts.size() != k) return bad("support-vector counts do not match the classes");
  size_t l = 0;
  for (int32_t c : class_sv_counts) {
    if (c < 0) return bad("negative support-vector count");
    l += static_cast<size_t>(c);
  }
  if (support_vectors.size() != l * d) return bad("support vectors do not match their counts");
  if (coefficients.size() != (k - 1) * l)
    return bad("coefficients do not match the support vectors");
  if (rho.size() != k * (k - 1) / 2) return bad("rho does not match the class pairs");
  if (!all_finite(support_vectors) || !all_finite(coefficients) || !all_finite(rho)) {
    return bad("a support vector, coefficient or rho is not finite");
  }
  return {};
}

Classifier::Classifier(ClassifierDef def) : def_(std::move(def)) {
  int start = 0;
  for (int32_t c : def_.class_sv_counts) {
    class_start_.push_back(start);
    start += c;
  }
  sv_count_ = start;
  const int k = class_count();
  const size_t l = static_cast<size_t>(sv_count_);
  // Pair (i, j) uses class i's SVs with coefficient row j - 1 and class j's with row i.
  const auto add_terms = [&](int cls, int row) {
    const double* coef = def_.coefficients.data() + static_cast<size_t>(row) * l;
    const int first = class_start_[static_cast<size_t>(cls)];
    for (int n = 0; n < def_.class_sv_counts[static_cast<size_t>(cls)]; ++n) {
      if (coef[first + n] != 0.0) {
        pair_sv_.push_back(first + n);
        pair_coef_.push_back(coef[first + n]);
      }
    }
  };
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j) {
      pair_begin_.push_back(pair_coef_.size());
      add_terms(i, j - 1);
      add_terms(j, i);
    }
  }
  pair_begin_.push_back(pair_coef_.size());
}

Result<Classifier> Classifier::build(ClassifierDef def) {
  if (Status s = def.validate(); !s.ok()) return s.error();
  return Classifier(std::move(def));
}

ClassifierScratch& ClassifierScratchPool::for_classifier(const Classifier& classifier) {
  for (auto& [owner, scratch] : scratch_) {
    if (owner == &classifier) return *scratch;
  }
  scratch_.emplace_back(&classifier,
                        std::make_unique<ClassifierScratch>(classifier.make_scratch()));
  return *scratch_.back().second;
}

void ClassifierScratchPool::forget(const Classifier* classifier) {
  std::erase_if(scratch_, [&](const auto& s) { return s.first == classifier; });
}

ClassifierScratch Classifier::make_scratch() const {
  ClassifierScratch s;
  s.scaled.resize(def_.feature_names.size());
  s.kernel.resize(static_cast<size_t>(sv_count_));
  s.decision.resize(def_.rho.size());
  s.votes.resize(def_.labels.size());
  s.margin.resize(def_.labels.size());
  return s;
}

int32_t Classifier::predict(std::span<const double> features, ClassifierScratch& s) const {
  return def_.labels[static_cast<size_t>(vote(features, s))];
}

int Classifier::vote(std::span<const double> features, ClassifierScratch& s) const {
  const size_t d = def_.feature_names.size();
  for (size_t i = 0; i < d; ++i) s.scaled[i] = def_.scaling.apply(i, features[i]);
  const double* sv = def_.support_vectors.data();
  for (int i = 0; i < sv_count_; ++i) {
    double dot = 0.0;
    const double* row = sv + static_cast<size_t>(i) * d;
    for (size_t f = 0; f < d; ++f) dot += s.scaled[f] * row[f];
    s.kernel[static_cast<size_t>(i)] =
        poly(def_.kernel.gamma * dot + def_.kernel.coef0, def_.kernel.degree);
  }
  const int k = class_count();
  for (int i = 0; i < k; ++i) s.votes[static_cast<size_t>(i)] = 0;
  // One-vs-one in libsvm's pair order, over the non-zero terms only.
  size_t p = 0;
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j, ++p) {
      double sum = 0.0;
      for (size_t t = pair_begin_[p]; t < pair_begin_[p + 1]; ++t) {
        sum += pair_coef_[t] * s.kernel[static_cast<size_t>(pair_sv_[t])];
      }
      sum -= def_.rho[p];
      s.decision[p] = sum;
      ++s.votes[static_cast<size_t>(sum > 0.0 ? i : j)];
    }
  }
  int best = 0;
  for (int i = 1; i < k; ++i) {
    if (s.votes[static_cast<size_t>(i)] > s.votes[static_cast<size_t>(best)]) best = i;
  }
  return best;
}

int Classifier::rank(std::span<const double> features, ClassifierScratch& s,
                     std::span<int32_t> out) const {
  const int first = vote(features, s);
  const int k = class_count();
  size_t p = 0;
  for (int i = 0; i < k; ++i) s.margin[static_cast<size_t>(i)] = 0.0;
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j, ++p) {
      s.margin[static_cast<size_t>(i)] += s.decision[p];
      s.margin[static_cast<size_t>(j)] -= s.decision[p];
    }
  }
  const auto better = [&](int a, int b) {
    const int va = s.votes[static_cast<size_t>(a)], vb = s.votes[static_cast<size_t>(b)];
    if (va != vb) return va > vb;
    return s.margin[static_cast<size_t>(a)] > s.margin[static_cast<size_t>(b)];
  };
  const int n = std::min(k, static_cast<int>(out.size()));
  if (n == 0) return 0;
  // A selection over the classes: the shortlist is a handful of a few dozen. A class taken is
  // marked by a vote count no class can have.
  out[0] = def_.labels[static_cast<size_t>(first)];
  s.votes[static_cast<size_t>(first)] = -1;
  for (int r = 1; r < n; ++r) {
    int pick = -1;
    for (int i = 0; i < k; ++i) {
      if (s.votes[static_cast<size_t>(i)] < 0) continue;
      if (pick < 0 || better(i, pick)) pick = i;
    }
    out[static_cast<size_t>(r)] = def_.labels[static_cast<size_t>(pick)];
    s.votes[static_cast<size_t>(pick)] = -1;
  }
  return n;
}

}  // namespace flinch
