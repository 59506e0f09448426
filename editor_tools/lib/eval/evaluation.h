// SPDX-License-Identifier: MIT
// flinch-eval's measurements: how good the trained selector's choices are on held-out scenarios
// (another seed than the training bake), against the oracle (the best masked candidate, known
// because every candidate's damage is in the .fobs) and against baselines a studio could build
// without a bake: keep idling, a random masked clip, k-nearest neighbours on the same training
// data, and a rule that picks the clip made for the threat's region and direction.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "editor_tools/lib/bake/observations.h"
#include "runtime/anim/library.h"
#include "runtime/io/classifier_archive.h"

namespace flinch::tools {

inline constexpr int kEvalRegionCount = 4;  ///< head, trunk, pelvis, legs

/// The recognised target region of a held-out throw, from its features' one-hot: 0 head,
/// 1 trunk, 2 pelvis, 3 legs.
int region_slot(const Observation& o);

/// The nearest-rank q-quantile of `v` (0 for an empty one).
double percentile(std::vector<double> v, double q);

struct RegionScore {
  int count = 0;
  double mean_damage = 0.0;
  double reduction_vs_idle = 0.0;  ///< 1 - mean damage / keep idling's mean damage.
};

struct SelectorScore {
  std::string name;
  double mean_damage = 0.0;
  double regret = 0.0;             ///< Mean damage above the oracle's.
  double regret_share = 0.0;       ///< regret / the oracle's mean damage.
  double top1 = 0.0;               ///< Share of choices equal to the oracle's.
  double reduction_vs_idle = 0.0;  ///< 1 - mean damage / keep idling's mean damage.
  double predict_ns = 0.0;         ///< Median time of one choice. [Units: ns]
  std::array<RegionScore, kEvalRegionCount> regions{};
  std::vector<float> damages;    ///< Per held-out scenario, in order (for the plot).
  std::vector<int32_t> choices;  ///< Per held-out scenario, in order: the candidate chosen.
};

/// The classifier of another kind of threat (EvalOptions::other_kind) on these throws: how its
/// choices differ from the evaluated classifier's.
struct KindComparison {
  std::string kind;      ///< The other classifier's kind (its vulnerability table's threat type).
  std::string own_kind;  ///< The evaluated classifier's.
  int differ = 0;        ///< Held-out throws on which the two chose differently.
  std::array<int, kEvalRegionCount> differ_per_region{};
  /// Per action (the clip name before its region: "arm_block", "duck", ..., and "keep_idling"),
  /// how many throws each chose it for: the oracle of these throws, this classifier, the other.
  struct ActionCounts {
    std::string action;
    int oracle = 0, own = 0, other = 0;
  };
  std::vector<ActionCounts> actions;
};

/// A ranking of the candidates for a throw, cut to its first k masked candidates: the shortlist a
/// verifying selector simulates.
struct ShortlistScore {
  std::string ranking;  ///< How the candidates are ordered.
  int k = 0;
  double oracle_in_top_k = 0.0;  ///< Share of throws whose oracle choice is in the shortlist.
  double regret_share = 0.0;     ///< Regret of the shortlist's best, over the oracle's damage.
};

struct Evaluation {
  int heldout = 0;
  int training = 0;
  double oracle_damage = 0.0;  ///< Mean over the held-out set.
  double idle_damage = 0.0;
  std::array<RegionScore, kEvalRegionCount> oracle_regions{};
  /// Held-out queries on which the runtime evaluator chose what libsvm's svm_predict chooses.
  int libsvm_identical = 0;
  /// The oracle first, then the SVM, keep idling, random, k-NN k = 1, k-NN k = 5, the rule, and
  /// for a sized character the SVM on features in other units (EvalOptions::size_scale).
  std::vector<SelectorScore> selectors;
  /// With EvalOptions::other_kind: its choices, also scored as the selector "svm_of_<kind>".
  std::optional<KindComparison> other_kind;
  /// Per ranking and k = 1, 2, 4, 8.
  std::vector<ShortlistScore> shortlists;
  /// Held-out throws with a feature outside the classifier's training ranges; when there are
  /// any, the selector "svm_unprojected" scores the classifier on their features as they are
  /// ("svm" is the runtime's choice, which classifies such a throw as the nearest trained one).
  int outside_training = 0;
};

struct EvalOptions {
  uint64_t random_seed = 1;  ///< For the random baseline.
  int timing_repeats = 5;    ///< Prediction time: median over this many passes.
  /// The held-out character's size_scale (a bake config's "character"; flinch-bake prints it).
  /// When not 1, the SVM is also scored on the features in other units: metres (as a size-blind
  /// classifier reads them), lengths alone divided by the size, or velocities divided by it too.
  float size_scale = 1.0f;
  /// The classifier baked for another kind of threat on the same library: scored on these throws
  /// (what a character would do that met this kind with the other kind's classifier) and compared
  /// choice by choice. Null: none.
  const ClassifierArchive* other_kind = nullptr;
};

/// Fails when the classifier, the training set and the held-out set were not all made from the
/// same library, or a set is empty.
Result<Evaluation> evaluate(const Library& library, uint64_t library_checksum,
                            const ClassifierArchive& classifier, const ObservationSet& training,
                            const ObservationSet& heldout, const EvalOptions& options = {});

std::string evaluation_markdown(const Evaluation& e);
/// A section for a report on in-range throws: the selectors on a held-out set drawn outside the
/// training ranges (`outside`, evaluated like the in-range one), described by `drawn`.
std::string outside_training_markdown(const Evaluation& outside, const std::string& drawn);
std::string evaluation_json(const Evaluation& e);

}  // namespace flinch::tools
