// SPDX-License-Identifier: MIT
#include "editor_tools/lib/train/selector_training.h"

#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "editor_tools/lib/train/svm_training.h"
#include "runtime/physics/what_if.h"

namespace flinch::tools {
namespace {

std::vector<double> scaled(const FeatureScaling& s, const std::array<double, kFeatureCount>& f) {
  std::vector<double> out(kFeatureCount);
  for (size_t i = 0; i < kFeatureCount; ++i) out[i] = s.apply(i, f[i]);
  return out;
}

struct Fit {
  double regret = 0.0, accuracy = 0.0;
};

// k-fold cross-validation of one grid point: fold of observation i is i % folds.
Result<Fit> cross_validate(const ObservationSet& set, const FeatureScaling& scaling,
                           const SvmParams& params, int folds) {
  Fit fit;
  int64_t n = 0;
  for (int fold = 0; fold < folds; ++fold) {
    std::vector<std::vector<double>> rows;
    std::vector<int32_t> labels;
    for (size_t i = 0; i < set.observations.size(); ++i) {
      if (static_cast<int>(i % static_cast<size_t>(folds)) == fold) continue;
      rows.push_back(scaled(scaling, set.observations[i].features));
      labels.push_back(set.observations[i].label);
    }
    auto model = SvmModel::train(rows, labels, params);
    if (!model.ok()) return model.error();
    for (size_t i = static_cast<size_t>(fold); i < set.observations.size();
         i += static_cast<size_t>(folds)) {
      const Observation& o = set.observations[i];
      const int32_t p = model->predict(scaled(scaling, o.features));
      fit.regret += regret(o, p);
      fit.accuracy += p == o.label ? 1.0 : 0.0;
      ++n;
    }
  }
  fit.regret /= static_cast<double>(std::max<int64_t>(n, 1));
  fit.accuracy /= static_cast<double>(std::max<int64_t>(n, 1));
  return fit;
}

}  // namespace

double regret(const Observation& o, int32_t predicted) {
  float d = o.damage_of(predicted);
  if (!std::isfinite(d)) d = o.damage_of(Candidate::kKeepIdling);
  return static_cast<double>(d - o.oracle_damage());
}

Result<ClassifierArchive> train_selector(const ObservationSet& set, const Library& library,
                                         const TrainingGrid& grid, TrainingReport* report) {
  if (set.observations.size() < static_cast<size_t>(2 * grid.folds)) {
    return Error{ErrorCode::kInvalidArgument, "train: too few observations for the folds"};
  }
  std::vector<std::vector<double>> raw;
  for (const Observation& o : set.observations)
    raw.emplace_back(o.features.begin(), o.features.end());
  const FeatureScaling scaling = fit_scaling(raw);

  TrainingReport best;
  best.cv_regret = std::numeric_limits<double>::infinity();
  for (double c : grid.c) {
    for (double gamma : grid.gamma) {
      for (double coef0 : grid.coef0) {
        for (int degree : grid.degree) {
          SvmParams params;
          params.c = c;
          params.kernel = PolyKernel{gamma, coef0, degree};
          auto fit = cross_validate(set, scaling, params, grid.folds);
          if (!fit.ok()) return fit.error();
          ++best.grid_points;
          if (fit->regret < best.cv_regret) {
            best.cv_regret = fit->regret;
            best.cv_accuracy = fit->accuracy;
            best.kernel = params.kernel;
            best.c = c;
          }
        }
      }
    }
  }
  std::vector<std::vector<double>> rows;
  std::vector<int32_t> labels;
  double oracle = 0.0;
  for (const Observation& o : set.observations) {
    rows.push_back(scaled(scaling, o.features));
    labels.push_back(o.label);
    oracle += o.oracle_damage();
  }
  best.oracle_damage = oracle / static_cast<double>(set.observations.size());
  SvmParams params;
  params.c = best.c;
  params.kernel = best.kernel;
  auto model = SvmModel::train(rows, labels, params);
  if (!model.ok()) return model.error();
  std::vector<std::string> names(feature_names().begin(), feature_names().end());
  ClassifierArchive archive;
  archive.def = model->to_def(names, scaling);
  for (int32_t label : archive.def.labels) {
    archive.class_names.push_back(label == Candidate::kKeepIdling
                                      ? std::string(kKeepIdlingName)
                                      : std::string(library.clip(label).name()));
  }
  archive.library_checksum = set.library_checksum;
  archive.stats = {{"observations", static_cast<double>(set.observations.size())},
                   {"cv_regret", best.cv_regret},
                   {"cv_accuracy", best.cv_accuracy},
                   {"oracle_damage", best.oracle_damage},
                   {"c", best.c},
                   {"grid_points", static_cast<double>(best.grid_points)}};
  if (report != nullptr) *report = best;
  return archive;
}

}  // namespace flinch::tools
