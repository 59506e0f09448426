// SPDX-License-Identifier: MIT
// Training the selector from observations: features scaled to [-1, 1] with the training ranges,
// libsvm C-SVC with the polynomial kernel, and a grid search over C, gamma, coef0 and degree by
// k-fold cross-validation scored by regret (mean damage above the oracle's), not by accuracy:
// choosing a nearly-as-good clip costs little, choosing a useless one costs a lot.
#pragma once

#include <vector>

#include "editor_tools/lib/bake/observations.h"
#include "runtime/anim/library.h"
#include "runtime/io/classifier_archive.h"

namespace flinch::tools {

struct TrainingGrid {
  std::vector<double> c = {10.0, 100.0};
  std::vector<double> gamma = {0.25, 0.5};
  std::vector<double> coef0 = {1.0};
  std::vector<int> degree = {3};
  int folds = 2;
  int threads = 1;  ///< Grid points trained at once; the result does not depend on it.
  /// Also train on every observation's mirror image (mirror_features, the mirror clip as its
  /// label): the library is mirrored exactly and the body is symmetric, so this doubles the data
  /// without a simulation. An observation and its mirror always share a fold.
  bool mirror = true;
};

struct TrainingReport {
  PolyKernel kernel;
  double c = 1.0;
  double cv_regret = 0.0;      ///< Mean regret of the chosen parameters over the folds.
  double cv_accuracy = 0.0;    ///< Share of fold predictions equal to the oracle.
  double oracle_damage = 0.0;  ///< Mean damage of the oracle.
  int grid_points = 0;
};

/// Regret of predicting `predicted` for observation `o`: its damage minus the oracle's (a
/// prediction outside the observation's candidates costs keep-idling's damage).
double regret(const Observation& o, int32_t predicted);

/// Trains on `set` and returns the classifier archive (class names from `library`), carrying
/// `response_model`: the response model `set` was labelled with (the bake context's), which a game
/// plays the choices with. Fails on an invalid model.
Result<ClassifierArchive> train_selector(const ObservationSet& set, const Library& library,
                                         const ResponseModel& response_model,
                                         const TrainingGrid& grid,
                                         TrainingReport* report = nullptr);

}  // namespace flinch::tools
