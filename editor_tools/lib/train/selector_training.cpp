// SPDX-License-Identifier: MIT
#include "editor_tools/lib/train/selector_training.h"

#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include "editor_tools/lib/train/svm_training.h"
#include "runtime/response/what_if.h"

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

// The SVM's training rows: every observation, and (with the grid's `mirror`) its mirror image,
// each remembering the observation it came from so that both land in the same fold.
struct TrainingRows {
  std::vector<std::vector<double>> rows;  // scaled
  std::vector<int32_t> labels;
  std::vector<size_t> source;
};

// Library clip -> its mirror clip (by the "_mirror" name suffix); -1 when it has none.
std::vector<int> mirror_clips(const Library& library) {
  std::map<std::string, int, std::less<>> by_name;
  for (int i = 0; i < library.clip_count(); ++i) by_name[std::string(library.clip(i).name())] = i;
  constexpr std::string_view kSuffix = "_mirror";
  std::vector<int> mirror(static_cast<size_t>(library.clip_count()), -1);
  for (int i = 0; i < library.clip_count(); ++i) {
    const std::string name(library.clip(i).name());
    const bool is_mirror = name.size() > kSuffix.size() &&
                           name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) == 0;
    const std::string other =
        is_mirror ? name.substr(0, name.size() - kSuffix.size()) : name + std::string(kSuffix);
    if (auto it = by_name.find(other); it != by_name.end())
      mirror[static_cast<size_t>(i)] = it->second;
  }
  return mirror;
}

TrainingRows training_rows(const ObservationSet& set, const Library& library,
                           const FeatureScaling& scaling, bool with_mirrors) {
  const std::vector<int> mirror = mirror_clips(library);
  TrainingRows t;
  for (size_t i = 0; i < set.observations.size(); ++i) {
    const Observation& o = set.observations[i];
    t.rows.push_back(scaled(scaling, o.features));
    t.labels.push_back(o.label);
    t.source.push_back(i);
    if (!with_mirrors) continue;
    const int32_t label =
        o.label == Candidate::kKeepIdling
            ? o.label
            : (o.label >= 0 && o.label < library.clip_count() ? mirror[static_cast<size_t>(o.label)]
                                                              : -1);
    if (o.label != Candidate::kKeepIdling && label < 0) continue;  // no mirror clip to learn
    t.rows.push_back(scaled(scaling, mirror_features(o.features)));
    t.labels.push_back(label);
    t.source.push_back(i);
  }
  return t;
}

// k-fold cross-validation of one grid point: observation i (and its mirror) is in fold
// i % folds; regret is measured on the observations themselves.
Result<Fit> cross_validate(const ObservationSet& set, const TrainingRows& data,
                           const FeatureScaling& scaling, const SvmParams& params, int folds) {
  Fit fit;
  int64_t n = 0;
  for (int fold = 0; fold < folds; ++fold) {
    std::vector<std::vector<double>> rows;
    std::vector<int32_t> labels;
    for (size_t r = 0; r < data.rows.size(); ++r) {
      if (static_cast<int>(data.source[r] % static_cast<size_t>(folds)) == fold) continue;
      rows.push_back(data.rows[r]);
      labels.push_back(data.labels[r]);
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
                                         const ResponseModel& response_model,
                                         const TrainingGrid& grid, TrainingReport* report) {
  if (Status s = response_model.validate(); !s.ok()) {
    return Error{s.error().code, "train: " + s.error().message};
  }
  if (set.observations.size() < static_cast<size_t>(2 * grid.folds)) {
    return Error{ErrorCode::kInvalidArgument, "train: too few observations for the folds"};
  }
  std::vector<std::vector<double>> raw;
  for (const Observation& o : set.observations) {
    raw.emplace_back(o.features.begin(), o.features.end());
    if (grid.mirror) {
      const auto m = mirror_features(o.features);
      raw.emplace_back(m.begin(), m.end());
    }
  }
  const FeatureScaling scaling = fit_scaling(raw);
  const TrainingRows data = training_rows(set, library, scaling, grid.mirror);

  std::vector<SvmParams> points;
  for (double c : grid.c) {
    for (double gamma : grid.gamma) {
      for (double coef0 : grid.coef0) {
        for (int degree : grid.degree) {
          SvmParams params;
          params.c = c;
          params.kernel = PolyKernel{gamma, coef0, degree};
          points.push_back(params);
        }
      }
    }
  }
  // Every grid point is cross-validated on its own; threads take the next one from a counter,
  // and the best is chosen afterwards in grid order, so the result is the same on any count.
  std::vector<std::optional<Result<Fit>>> fits(points.size());
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i = next++; i < points.size(); i = next++) {
      fits[i] = cross_validate(set, data, scaling, points[i], grid.folds);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(grid.threads, static_cast<int>(points.size())); ++t) {
    pool.emplace_back(worker);
  }
  worker();
  for (std::thread& t : pool) t.join();

  TrainingReport best;
  best.cv_regret = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < points.size(); ++i) {
    const Result<Fit>& fit = *fits[i];
    if (!fit.ok()) return fit.error();
    ++best.grid_points;
    if (fit->regret < best.cv_regret) {
      best.cv_regret = fit->regret;
      best.cv_accuracy = fit->accuracy;
      best.kernel = points[i].kernel;
      best.c = points[i].c;
    }
  }
  double oracle = 0.0;
  for (const Observation& o : set.observations) oracle += o.oracle_damage();
  best.oracle_damage = oracle / static_cast<double>(set.observations.size());
  SvmParams params;
  params.c = best.c;
  params.kernel = best.kernel;
  auto model = SvmModel::train(data.rows, data.labels, params);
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
  archive.response_model = response_model;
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
