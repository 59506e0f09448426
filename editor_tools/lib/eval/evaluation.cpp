// SPDX-License-Identifier: MIT
#include "editor_tools/lib/eval/evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <span>

#include "editor_tools/lib/common/text_format.h"
#include "editor_tools/lib/train/selector_training.h"
#include "editor_tools/lib/train/svm_training.h"
#include "runtime/core/random.h"
#include "runtime/response/what_if.h"
#include "runtime/selection/classifier.h"

namespace flinch::tools {
namespace {

using Chooser = std::function<int32_t(const Observation&)>;

using feature_at::kMissDistance;
constexpr size_t kBallX = feature_at::kBall, kBallZ = feature_at::kBall + 2;
constexpr size_t kRegionHead = feature_at::kRegionOneHot;

constexpr std::array<Region, kEvalRegionCount> kRegions = {Region::kHead, Region::kTrunk,
                                                           Region::kPelvis, Region::kLegs};

// What a choice costs: a candidate outside the mask was never simulated, and is scored as
// keeping idling (what the runtime does with a choice it cannot play).
double damage_for(const Observation& o, int32_t choice) {
  float d = o.damage_of(choice);
  if (!std::isfinite(d)) d = o.damage_of(Candidate::kKeepIdling);
  return static_cast<double>(d);
}

// The direction the ball comes from, from its position in the character's frame (front +Z,
// left +X), in 45-degree sectors.
Direction approach_direction(const Observation& o) {
  const double azimuth = std::atan2(o.features[kBallX], o.features[kBallZ]);  // 0 front, + left
  const int sector = static_cast<int>(std::lround(azimuth / (std::numbers::pi / 4.0))) & 7;
  static constexpr std::array<Direction, 8> kSectors = {
      Direction::kFront, Direction::kFrontLeft, Direction::kLeft,  Direction::kBackLeft,
      Direction::kBack,  Direction::kBackRight, Direction::kRight, Direction::kFrontRight};
  return kSectors[static_cast<size_t>(sector)];
}

// The rule a designer would write by hand: keep idling when the recognition predicts a miss,
// otherwise the mild clip made for the target region and the side the ball comes from.
Chooser region_direction_rule(const Library& library) {
  std::map<std::pair<Region, Direction>, int32_t> cell;
  for (int i = 0; i < library.clip_count(); ++i) {
    const ClipTags& t = library.clip(i).tags();
    if (t.is_idle) continue;
    const auto key = std::pair{t.region, t.direction};
    const bool better =
        !cell.count(key) || (t.intensity == Intensity::kMild &&
                             library.clip(cell[key]).tags().intensity != Intensity::kMild);
    if (better) cell[key] = i;
  }
  return [cell](const Observation& o) -> int32_t {
    if (o.features[kMissDistance] > 0.0) return Candidate::kKeepIdling;
    const auto it =
        cell.find({kRegions[static_cast<size_t>(region_slot(o))], approach_direction(o)});
    return it == cell.end() ? Candidate::kKeepIdling : it->second;
  };
}

// k nearest training observations in the classifier's scaled feature space; the label most of
// them have, ties going to the label of the nearest among the tied.
class NearestNeighbours {
 public:
  NearestNeighbours(const ObservationSet& training, const FeatureScaling& scaling, int k)
      : scaling_(scaling), k_(k) {
    for (const Observation& o : training.observations) {
      for (size_t f = 0; f < kFeatureCount; ++f) rows_.push_back(scaling.apply(f, o.features[f]));
      labels_.push_back(o.label);
    }
    order_.resize(labels_.size());
  }

  /// The k nearest training observations (index into the training set), nearest first.
  std::span<const std::pair<double, size_t>> nearest(const Observation& o) {
    std::array<double, kFeatureCount> q{};
    for (size_t f = 0; f < kFeatureCount; ++f) q[f] = scaling_.apply(f, o.features[f]);
    for (size_t i = 0; i < labels_.size(); ++i) {
      double d = 0.0;
      for (size_t f = 0; f < kFeatureCount; ++f) {
        const double e = rows_[i * kFeatureCount + f] - q[f];
        d += e * e;
      }
      order_[i] = {d, i};
    }
    const size_t k = std::min(static_cast<size_t>(k_), order_.size());
    std::partial_sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(k),
                      order_.end());
    return {order_.data(), k};
  }

  int32_t choose(const Observation& o) {
    const size_t k = nearest(o).size();
    int32_t best = labels_[order_[0].second];
    int best_votes = 0;
    for (size_t a = 0; a < k; ++a) {  // nearest first: the first label reaching a count wins ties
      const int32_t label = labels_[order_[a].second];
      int votes = 0;
      for (size_t b = 0; b < k; ++b) votes += labels_[order_[b].second] == label ? 1 : 0;
      if (votes > best_votes) {
        best_votes = votes;
        best = label;
      }
    }
    return best;
  }

 private:
  const FeatureScaling& scaling_;
  int k_;
  std::vector<double> rows_;
  std::vector<int32_t> labels_;
  std::vector<std::pair<double, size_t>> order_;
};

// A ranking of a throw's candidates, best first (any labels; shortlist() keeps the masked ones).
using Ranker = std::function<std::vector<int32_t>(const Observation&)>;

inline constexpr std::array<int, 4> kShortlistSizes = {1, 2, 4, 8};

// The first k of `ranked` that the bake simulated for `o` (its masked candidates).
std::vector<int32_t> shortlist(const Observation& o, const std::vector<int32_t>& ranked, int k) {
  std::vector<int32_t> out;
  for (int32_t c : ranked) {
    if (static_cast<int>(out.size()) == k) break;
    if (std::isfinite(o.damage_of(c)) && std::find(out.begin(), out.end(), c) == out.end()) {
      out.push_back(c);
    }
  }
  return out;
}

void score_shortlists(const std::string& name, const ObservationSet& heldout, const Ranker& rank,
                      const Evaluation& e, std::vector<ShortlistScore>& out) {
  std::array<double, kShortlistSizes.size()> hits{}, damage{};
  for (const Observation& o : heldout.observations) {
    const std::vector<int32_t> ranked = rank(o);
    for (size_t i = 0; i < kShortlistSizes.size(); ++i) {
      const std::vector<int32_t> top = shortlist(o, ranked, kShortlistSizes[i]);
      double best = damage_for(o, Candidate::kKeepIdling);
      if (!top.empty()) {
        best = std::numeric_limits<double>::infinity();
        for (int32_t c : top) best = std::min(best, damage_for(o, c));
      }
      damage[i] += best;
      hits[i] += std::find(top.begin(), top.end(), o.label) != top.end() ? 1.0 : 0.0;
    }
  }
  const double n = static_cast<double>(heldout.observations.size());
  for (size_t i = 0; i < kShortlistSizes.size(); ++i) {
    ShortlistScore s;
    s.ranking = name;
    s.k = kShortlistSizes[i];
    s.oracle_in_top_k = hits[i] / n;
    s.regret_share =
        e.oracle_damage > 0.0 ? (damage[i] / n - e.oracle_damage) / e.oracle_damage : 0.0;
    out.push_back(s);
  }
}

// The candidates ordered by their damage as the nearest training throws measured it: a k-NN
// regression of each candidate's damage (the mean over the neighbours that tried it; one no
// neighbour tried goes last).
class NeighbourDamageRanking {
 public:
  NeighbourDamageRanking(const ObservationSet& training, const FeatureScaling& scaling, int k)
      : training_(training), neighbours_(training, scaling, k) {}

  std::vector<int32_t> rank(const Observation& o) {
    const auto nearest = neighbours_.nearest(o);
    std::vector<std::pair<double, int32_t>> estimate;
    for (const CandidateDamage& c : o.candidates) {
      double sum = 0.0;
      int seen = 0;
      for (const auto& [distance, index] : nearest) {
        const float d = training_.observations[index].damage_of(c.candidate);
        if (!std::isfinite(d)) continue;
        sum += d;
        ++seen;
      }
      estimate.emplace_back(seen > 0 ? sum / seen : std::numeric_limits<double>::infinity(),
                            c.candidate);
    }
    std::stable_sort(estimate.begin(), estimate.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<int32_t> out;
    for (const auto& [d, c] : estimate) out.push_back(c);
    return out;
  }

 private:
  const ObservationSet& training_;
  NearestNeighbours neighbours_;
};

// The action a choice plays: its clip's name before the region ("arm_block_head_front_mild" is
// an "arm_block"), or "keep_idling".
std::string action_of(const Library& library, int32_t choice) {
  if (choice < 0 || choice >= library.clip_count()) return "keep_idling";
  const std::string name(library.clip(choice).name());
  for (const char* region : {"_head", "_trunk", "_pelvis", "_legs"}) {
    const size_t at = name.find(region);
    if (at != std::string::npos && at > 0) return name.substr(0, at);
  }
  return name;
}

// `own` and `other` scored on `heldout` (their choices, throw by throw).
KindComparison compare_kinds(const Library& library, const ObservationSet& heldout,
                             const SelectorScore& own, const SelectorScore& other,
                             std::string own_kind, std::string other_kind) {
  KindComparison c;
  c.kind = std::move(other_kind);
  c.own_kind = std::move(own_kind);
  std::map<std::string, KindComparison::ActionCounts> actions;
  for (size_t i = 0; i < heldout.observations.size(); ++i) {
    const Observation& o = heldout.observations[i];
    const int32_t a = own.choices[i], b = other.choices[i];
    if (a != b) {
      ++c.differ;
      ++c.differ_per_region[static_cast<size_t>(region_slot(o))];
    }
    ++actions[action_of(library, o.label)].oracle;
    ++actions[action_of(library, a)].own;
    ++actions[action_of(library, b)].other;
  }
  for (auto& [name, counts] : actions) {
    counts.action = name;
    c.actions.push_back(counts);
  }
  return c;
}

SelectorScore score(const std::string& name, const ObservationSet& heldout, const Chooser& choose,
                    const Evaluation& e, int repeats) {
  SelectorScore s;
  s.name = name;
  const auto& obs = heldout.observations;
  std::vector<int32_t> choices(obs.size());
  std::vector<double> pass_ns;
  for (int pass = 0; pass < std::max(repeats, 1); ++pass) {
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < obs.size(); ++i) choices[i] = choose(obs[i]);
    const double ns =
        std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
    pass_ns.push_back(ns / static_cast<double>(obs.size()));
  }
  std::sort(pass_ns.begin(), pass_ns.end());
  s.predict_ns = pass_ns[pass_ns.size() / 2];
  double agree = 0.0;
  for (size_t i = 0; i < obs.size(); ++i) {
    const double d = damage_for(obs[i], choices[i]);
    s.damages.push_back(static_cast<float>(d));
    s.choices.push_back(choices[i]);
    s.mean_damage += d;
    agree += choices[i] == obs[i].label ? 1.0 : 0.0;
    RegionScore& r = s.regions[static_cast<size_t>(region_slot(obs[i]))];
    ++r.count;
    r.mean_damage += d;
  }
  const double n = static_cast<double>(obs.size());
  s.mean_damage /= n;
  s.top1 = agree / n;
  s.regret = s.mean_damage - e.oracle_damage;
  s.regret_share = e.oracle_damage > 0.0 ? s.regret / e.oracle_damage : 0.0;
  return s;
}

}  // namespace

int region_slot(const Observation& o) {
  for (int r = 0; r < kEvalRegionCount; ++r) {
    if (o.features[kRegionHead + static_cast<size_t>(r)] > 0.5) return r;
  }
  return 1;  // unreachable for a bake's observation; the trunk is the middle of the body
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

Result<Evaluation> evaluate(const Library& library, uint64_t library_checksum,
                            const ClassifierArchive& classifier, const ObservationSet& training,
                            const ObservationSet& heldout, const EvalOptions& options) {
  if (classifier.library_checksum != library_checksum ||
      training.library_checksum != library_checksum ||
      heldout.library_checksum != library_checksum) {
    return Error{ErrorCode::kInvalidArgument,
                 "eval: the classifier, the training and the held-out observations must all come "
                 "from this library (checksum mismatch)"};
  }
  if (training.observations.empty() || heldout.observations.empty()) {
    return Error{ErrorCode::kInvalidArgument, "eval: empty training or held-out observations"};
  }
  auto svm = Classifier::build(classifier.def);
  if (!svm.ok()) return svm.error();
  Evaluation e;
  e.heldout = static_cast<int>(heldout.observations.size());
  e.training = static_cast<int>(training.observations.size());
  for (const Observation& o : heldout.observations) {
    e.oracle_damage += o.oracle_damage();
    e.idle_damage += o.damage_of(Candidate::kKeepIdling);
  }
  e.oracle_damage /= e.heldout;
  e.idle_damage /= e.heldout;

  ClassifierScratch scratch = svm->make_scratch();
  auto reference = SvmModel::from_def(classifier.def);
  if (!reference.ok()) return reference.error();
  for (const Observation& o : heldout.observations) {
    std::vector<double> row(kFeatureCount);
    for (size_t f = 0; f < kFeatureCount; ++f) {
      row[f] = classifier.def.scaling.apply(f, o.features[f]);
    }
    e.libsvm_identical += reference->predict(row) == svm->predict(o.features, scratch) ? 1 : 0;
  }
  // The runtime's choice: a throw outside a classifier's training ranges is classified as the
  // nearest trained throw (project_into_training); one within them as it is.
  const auto features_for = [](const Observation& o, const FeatureScaling& trained) {
    std::array<double, kFeatureCount> f = o.features;
    project_into_training(f, trained);
    return f;
  };
  const auto runtime_features = [&](const Observation& o) {
    return features_for(o, classifier.def.scaling);
  };
  for (const Observation& o : heldout.observations) {
    e.outside_training += within_training(o.features, classifier.def.scaling) ? 0 : 1;
  }
  NearestNeighbours nn1(training, classifier.def.scaling, 1);
  NearestNeighbours nn5(training, classifier.def.scaling, 5);
  const std::vector<std::pair<std::string, Chooser>> choosers = {
      {"oracle", [](const Observation& o) { return o.label; }},
      {"svm", [&](const Observation& o) { return svm->predict(runtime_features(o), scratch); }},
      {"keep_idling", [](const Observation&) { return int32_t{Candidate::kKeepIdling}; }},
      {"random",
       [&](const Observation& o) {
         SplitMix64 rng = SplitMix64::for_item(options.random_seed, static_cast<uint64_t>(o.index));
         return o.candidates[rng.next() % o.candidates.size()].candidate;
       }},
      {"knn_1", [&](const Observation& o) { return nn1.choose(o); }},
      {"knn_5", [&](const Observation& o) { return nn5.choose(o); }},
      {"region_direction_rule", region_direction_rule(library)},
  };
  for (const auto& [name, choose] : choosers) {
    e.selectors.push_back(score(name, heldout, choose, e, options.timing_repeats));
  }
  if (e.outside_training > 0) {
    // What the classifier would choose without the projection: an arbitrary class.
    e.selectors.push_back(score(
        "svm_unprojected", heldout,
        [&](const Observation& o) { return svm->predict(o.features, scratch); }, e,
        options.timing_repeats));
  }
  if (options.size_scale != 1.0f) {
    // threat_features divides lengths by the size and velocities by its square root. Rescaled,
    // they are what a classifier reading other units would see: metres (size-blind), or
    // velocities divided by the size too (all of the flight scaled like the body).
    const float s = options.size_scale;
    const auto in_units = [&](float length_unit, float velocity_unit) {
      const float length = s / length_unit;
      const float velocity = std::sqrt(s) / velocity_unit;
      return [&, length, velocity](const Observation& o) {
        std::array<double, kFeatureCount> f = o.features;
        for (size_t i :
             {feature_at::kBall, feature_at::kBall + 1, feature_at::kBall + 2, feature_at::kContact,
              feature_at::kContact + 1, feature_at::kContact + 2, feature_at::kMissDistance}) {
          f[i] *= length;
        }
        for (size_t i = feature_at::kVelocity; i <= feature_at::kSpeed; ++i) f[i] *= velocity;
        return svm->predict(f, scratch);
      };
    };
    const std::pair<const char*, Chooser> variants[] = {
        {"svm_features_in_metres", in_units(1.0f, 1.0f)},
        {"svm_lengths_by_size_only", in_units(s, 1.0f)},
        {"svm_velocities_by_size", in_units(s, s)},
    };
    for (const auto& [name, choose] : variants) {
      e.selectors.push_back(score(name, heldout, choose, e, options.timing_repeats));
    }
  }
  if (options.other_kind != nullptr) {
    if (options.other_kind->library_checksum != library_checksum) {
      return Error{ErrorCode::kInvalidArgument,
                   "eval: the other kind's classifier was baked from another library (checksum "
                   "mismatch)"};
    }
    auto built = Classifier::build(options.other_kind->def);
    if (!built.ok())
      return Error{built.error().code,
                   "eval: the other kind's classifier: " + built.error().message};
    ClassifierScratch other_scratch = built->make_scratch();
    const Chooser other_choice = [&](const Observation& o) {
      return built->predict(features_for(o, options.other_kind->def.scaling), other_scratch);
    };
    const std::string kind = options.other_kind->response_model.vulnerability.threat_type;
    e.selectors.push_back(
        score("svm_of_" + kind, heldout, other_choice, e, options.timing_repeats));
    e.other_kind = compare_kinds(library, heldout, e.selectors[1], e.selectors.back(),
                                 classifier.response_model.vulnerability.threat_type, kind);
  }
  // Shortlists: how far down each ranking the oracle's choice sits.
  {
    std::vector<int32_t> ranked(static_cast<size_t>(svm->class_count()));
    const Ranker svm_votes = [&](const Observation& o) {
      svm->rank(runtime_features(o), scratch, ranked);
      return ranked;
    };
    score_shortlists("svm_votes", heldout, svm_votes, e, e.shortlists);
    score_shortlists(
        "svm_votes_and_idle", heldout,
        [&](const Observation& o) {
          std::vector<int32_t> r = svm_votes(o);
          r.insert(r.begin() + 1, Candidate::kKeepIdling);
          return r;
        },
        e, e.shortlists);
    // A regression of each candidate's damage by its nearest training throws: the ranking
    // that needs no classifier (docs/decisions.md, "The shortlist").
    NeighbourDamageRanking neighbours(training, classifier.def.scaling, 10);
    score_shortlists(
        "neighbour_damage_10", heldout, [&](const Observation& o) { return neighbours.rank(o); }, e,
        e.shortlists);
  }
  // Per region, against keeping idling in the same region.
  for (SelectorScore& s : e.selectors) {
    for (RegionScore& region : s.regions) {
      if (region.count > 0) region.mean_damage /= region.count;
    }
  }
  const SelectorScore& idle = e.selectors[2];
  for (SelectorScore& s : e.selectors) {
    s.reduction_vs_idle = e.idle_damage > 0.0 ? 1.0 - s.mean_damage / e.idle_damage : 0.0;
    for (size_t r = 0; r < kEvalRegionCount; ++r) {
      const double idle_mean = idle.regions[r].mean_damage;
      RegionScore& region = s.regions[r];
      region.reduction_vs_idle = idle_mean > 0.0 ? 1.0 - region.mean_damage / idle_mean : 0.0;
    }
  }
  e.oracle_regions = e.selectors[0].regions;
  return e;
}

std::string evaluation_markdown(const Evaluation& e) {
  std::string md;
  const auto add = [&md](const char* format, auto... args) { append_format(md, format, args...); };
  add("# Selector evaluation\n\n");
  add("%d held-out scenarios (a seed the training never saw), %d training observations. Damage is "
      "eq. 1 of the paper (impact and effort); the oracle is the best masked candidate, known "
      "because the bake simulated them all.\n\n",
      e.heldout, e.training);
  if (e.outside_training > 0) {
    add("%d of the held-out throws have a feature outside the classifier's training ranges; *svm* "
        "classifies them as the nearest trained throw, as the runtime does, *svm_unprojected* on "
        "their own features.\n\n",
        e.outside_training);
  }
  add("| selector | mean damage | regret | regret / oracle | top-1 | reduction vs idling | choice "
      "time |\n|---|---|---|---|---|---|---|\n");
  for (const SelectorScore& s : e.selectors) {
    add("| %s | %.4f | %.4f | %.1f %% | %.1f %% | %.1f %% | %.2f us |\n", s.name.c_str(),
        s.mean_damage, s.regret, 100.0 * s.regret_share, 100.0 * s.top1,
        100.0 * s.reduction_vs_idle, s.predict_ns * 1e-3);
  }
  add("\n## Damage reduction against keeping idling, per recognised target region\n\n| selector |");
  for (size_t r = 0; r < kEvalRegionCount; ++r) {
    add(" %s (n = %d) |", std::string(to_string(kRegions[r])).c_str(), e.oracle_regions[r].count);
  }
  add("\n|---|---|---|---|---|\n");
  for (const SelectorScore& s : e.selectors) {
    if (s.name == "keep_idling") continue;
    add("| %s |", s.name.c_str());
    for (const RegionScore& r : s.regions) add(" %.1f %% |", 100.0 * r.reduction_vs_idle);
    add("\n");
  }
  const SelectorScore& svm = e.selectors[1];
  const SelectorScore& knn1 = e.selectors[4];
  const SelectorScore& knn5 = e.selectors[5];
  if (e.other_kind) {
    const KindComparison& k = *e.other_kind;
    add("\n## The classifier of kind '%s' on these throws of kind '%s'\n\n", k.kind.c_str(),
        k.own_kind.c_str());
    add("The two classifiers choose differently on %d of %d held-out throws (%.1f %%): head %d, "
        "trunk %d, pelvis %d, legs %d. Row svm_of_%s above scores the other kind's choices on "
        "these throws. How often each chose each action:\n\n",
        k.differ, e.heldout, 100.0 * k.differ / std::max(e.heldout, 1), k.differ_per_region[0],
        k.differ_per_region[1], k.differ_per_region[2], k.differ_per_region[3], k.kind.c_str());
    add("| action | oracle (%s) | svm (%s) | svm_of_%s |\n|---|---|---|---|\n", k.own_kind.c_str(),
        k.own_kind.c_str(), k.kind.c_str());
    for (const KindComparison::ActionCounts& a : k.actions) {
      add("| %s | %d | %d | %d |\n", a.action.c_str(), a.oracle, a.own, a.other);
    }
  }
  if (!e.shortlists.empty()) {
    add("\n## Shortlists: the first k masked candidates of a ranking\n\n"
        "What a selector that simulates its shortlist against the throw and plays the best would "
        "get. *In top k*: the oracle's choice is among them; *regret*: the best of them, over the "
        "oracle's mean damage.\n\n| ranking | k | in top k | regret / oracle "
        "|\n|---|---|---|---|\n");
    for (const ShortlistScore& s : e.shortlists) {
      add("| %s | %d | %.1f %% | %.1f %% |\n", s.ranking.c_str(), s.k, 100.0 * s.oracle_in_top_k,
          100.0 * s.regret_share);
    }
  }
  add("\n## Acceptance\n\n");
  add("- The runtime evaluator chose what libsvm's svm_predict chooses on %d of %d held-out "
      "queries: %s\n",
      e.libsvm_identical, e.heldout, e.libsvm_identical == e.heldout ? "met" : "NOT met");
  add("- SVM regret %.1f %% of the oracle's mean damage (limit 10 %%): %s\n",
      100.0 * svm.regret_share, svm.regret_share <= 0.10 ? "met" : "NOT met");
  add("- SVM regret %.4f below k-NN k = 1 (%.4f) and k = 5 (%.4f): %s\n", svm.regret, knn1.regret,
      knn5.regret, svm.regret < knn1.regret && svm.regret < knn5.regret ? "met" : "NOT met");
  return md;
}

std::string outside_training_markdown(const Evaluation& e, const std::string& drawn) {
  std::string md;
  const auto add = [&md](const char* format, auto... args) { append_format(md, format, args...); };
  add("\n## Throws outside the training ranges\n\n"
      "%d held-out throws %s; %d of them have a feature outside the classifier's training ranges. "
      "*svm* is the runtime's choice, which classifies such a throw as the nearest trained one "
      "(the same contact, region and direction at a trained speed and time to impact); "
      "*svm_unprojected* is the classifier on the throw's own features.\n\n",
      e.heldout, drawn.c_str(), e.outside_training);
  add("| selector | mean damage | regret / oracle | reduction vs idling |");
  for (size_t r = 0; r < kEvalRegionCount; ++r) {
    add(" %s (n = %d) |", std::string(to_string(kRegions[r])).c_str(), e.oracle_regions[r].count);
  }
  add("\n|---|---|---|---|---|---|---|---|\n");
  for (const SelectorScore& s : e.selectors) {
    add("| %s | %.4f | %.1f %% | %.1f %% |", s.name.c_str(), s.mean_damage, 100.0 * s.regret_share,
        100.0 * s.reduction_vs_idle);
    for (const RegionScore& r : s.regions) add(" %.1f %% |", 100.0 * r.reduction_vs_idle);
    add("\n");
  }
  return md;
}

std::string evaluation_json(const Evaluation& e) {
  nlohmann::ordered_json j;
  j["heldout"] = e.heldout;
  j["training"] = e.training;
  j["oracle_mean_damage"] = e.oracle_damage;
  j["keep_idling_mean_damage"] = e.idle_damage;
  j["libsvm_identical_choices"] = e.libsvm_identical;
  j["outside_training"] = e.outside_training;
  for (const SelectorScore& s : e.selectors) {
    nlohmann::ordered_json js;
    js["name"] = s.name;
    js["mean_damage"] = s.mean_damage;
    js["regret"] = s.regret;
    js["regret_share_of_oracle"] = s.regret_share;
    js["top1_agreement"] = s.top1;
    js["reduction_vs_keep_idling"] = s.reduction_vs_idle;
    js["choice_time_ns"] = s.predict_ns;
    for (size_t r = 0; r < kEvalRegionCount; ++r) {
      js["regions"][std::string(to_string(kRegions[r]))] = {
          {"count", s.regions[r].count},
          {"mean_damage", s.regions[r].mean_damage},
          {"reduction_vs_keep_idling", s.regions[r].reduction_vs_idle}};
    }
    j["selectors"].push_back(js);
  }
  for (const ShortlistScore& s : e.shortlists) {
    j["shortlists"].push_back({{"ranking", s.ranking},
                               {"k", s.k},
                               {"oracle_in_top_k", s.oracle_in_top_k},
                               {"regret_share_of_oracle", s.regret_share}});
  }
  if (e.other_kind) {
    const KindComparison& k = *e.other_kind;
    nlohmann::ordered_json jk;
    jk["kind"] = k.kind;
    jk["own_kind"] = k.own_kind;
    jk["choices_differ"] = k.differ;
    for (size_t r = 0; r < kEvalRegionCount; ++r) {
      jk["choices_differ_per_region"][std::string(to_string(kRegions[r]))] = k.differ_per_region[r];
    }
    for (const KindComparison::ActionCounts& a : k.actions) {
      jk["actions"].push_back(
          {{"action", a.action}, {"oracle", a.oracle}, {"own", a.own}, {"other", a.other}});
    }
    j["other_kind"] = jk;
  }
  return j.dump(2) + "\n";
}

}  // namespace flinch::tools
