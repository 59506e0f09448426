// SPDX-License-Identifier: MIT
// The runtime SVM evaluator (issue 6, item 4): label-identical to libsvm's svm_predict on
// held-out queries, and it refuses malformed models.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "runtime/io/archive.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/selection/classifier.h"
#if FLINCH_HAVE_TOOLS
#include "editor_tools/lib/train/svm_training.h"
#include "runtime/io/library_archive.h"
#include "runtime/selection/features.h"
#include "support/default_library.h"
#include "support/threat_queries.h"
#endif

#include "runtime/core/random.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

// Points in 6 features whose class (5 labels, not contiguous) depends nonlinearly on them, with
// overlap so that the margin is soft.
void make_data(SplitMix64& rng, int n, std::vector<std::vector<double>>& x,
               std::vector<int32_t>& y) {
  const int32_t labels[] = {-1, 3, 7, 12, 40};
  for (int i = 0; i < n; ++i) {
    std::vector<double> row(6);
    for (double& v : row) v = rng.uniform(-3.0, 5.0);
    row[5] = 2.5;  // a feature that never varies
    const double score =
        row[0] * row[1] - 0.5 * row[2] * row[2] + row[3] + 0.8 * rng.uniform(-1.0, 1.0);
    const int c = score < -4 ? 0 : score < 0 ? 1 : score < 3 ? 2 : score < 8 ? 3 : 4;
    x.push_back(row);
    y.push_back(labels[c]);
  }
}

ClassifierArchive small_archive() {
  ClassifierArchive a;
  a.def.feature_names = {"height", "speed", "time_to_impact"};
  a.def.scaling.lo = {0.0, 2.0, 0.1};
  a.def.scaling.hi = {2.0, 30.0, 1.5};
  a.def.kernel = PolyKernel{0.5, 1.0, 3};
  a.def.labels = {-1, 4, 9};
  a.def.class_sv_counts = {2, 1, 1};
  a.def.support_vectors = {0.1, -0.2, 0.3, 0.9, 0.5, -0.5, -0.7, 0.2, 0.0, 0.4, 0.4, -0.9};
  a.def.coefficients = {1.0, -0.5, 0.7, -1.2, 0.3, 0.8, -0.4, 0.6};
  a.def.rho = {0.1, -0.2, 0.05};
  a.class_names = {"keep_idling", "duck_head_front_mild", "lean_trunk_left_mild"};
  a.library_checksum = 0x1234567890abcdefull;
  a.stats = {{"observations", 8200.0}, {"cv_regret", 0.31}};
  return a;
}

}  // namespace

TEST_SUITE("selection") {
  TEST_CASE("classifier archive: round trip is byte-identical and predicts the same") {
    const ClassifierArchive a = small_archive();
    const std::vector<std::byte> bytes = save_classifier(a);
    auto loaded = load_classifier(bytes);
    REQUIRE_OK(loaded);
    CHECK(save_classifier(*loaded) == bytes);
    CHECK(loaded->class_names == a.class_names);
    CHECK(loaded->library_checksum == a.library_checksum);
    CHECK(loaded->stats == a.stats);
    auto c1 = Classifier::build(a.def);
    auto c2 = Classifier::build(loaded->def);
    REQUIRE(c1.ok());
    REQUIRE(c2.ok());
    ClassifierScratch s1 = c1->make_scratch(), s2 = c2->make_scratch();
    SplitMix64 rng{3};
    for (int i = 0; i < 200; ++i) {
      const double q[] = {rng.uniform(0.0, 2.0), rng.uniform(2.0, 30.0), rng.uniform(0.1, 1.5)};
      CHECK(c1->predict(q, s1) == c2->predict(q, s2));
    }
  }

  TEST_CASE("classifier archive: every truncation and every bit flip is refused, never a crash") {
    const std::vector<std::byte> bytes = save_classifier(small_archive());
    for (size_t n = 0; n < bytes.size(); ++n) {
      const auto r = load_classifier(std::span<const std::byte>(bytes).first(n));
      REQUIRE(!r.ok());
      CHECK(r.error().message.rfind("classifier archive: ", 0) == 0);
    }
    for (size_t bit = 0; bit < bytes.size() * 8; ++bit) {
      std::vector<std::byte> flipped = bytes;
      flipped[bit / 8] ^= std::byte{static_cast<uint8_t>(1u << (bit % 8))};
      CHECK(!load_classifier(flipped).ok());  // the checksum catches every single flip
    }
  }

  TEST_CASE("classifier archive: hostile contents with a valid checksum are refused") {
    ClassifierArchive a = small_archive();
    a.def.rho.pop_back();  // sizes no longer match
    std::vector<std::byte> bytes = save_classifier(a);
    auto r = load_classifier(bytes);
    REQUIRE(!r.ok());
    CHECK(r.error().message.find("rho") != std::string::npos);
    ClassifierArchive b = small_archive();
    b.def.kernel.degree = 11;
    auto r2 = load_classifier(save_classifier(b));
    REQUIRE(!r2.ok());
    CHECK(r2.error().message.find("degree") != std::string::npos);
  }

#if FLINCH_HAVE_TOOLS
  TEST_CASE("the evaluator is label-identical to libsvm's svm_predict on held-out queries") {
    SplitMix64 rng{7};
    std::vector<std::vector<double>> train_x, test_x;
    std::vector<int32_t> train_y, test_y;
    make_data(rng, 600, train_x, train_y);
    make_data(rng, 3000, test_x, test_y);
    const FeatureScaling scaling = tools::fit_scaling(train_x);
    auto scale = [&](const std::vector<double>& row) {
      std::vector<double> s(row.size());
      for (size_t f = 0; f < row.size(); ++f) s[f] = scaling.apply(f, row[f]);
      return s;
    };
    std::vector<std::vector<double>> scaled;
    for (const auto& r : train_x) scaled.push_back(scale(r));
    for (const PolyKernel kernel :
         {PolyKernel{0.5, 1.0, 2}, PolyKernel{0.25, 0.0, 3}, PolyKernel{1.0, 2.0, 4}}) {
      tools::SvmParams params;
      params.c = 4.0;
      params.kernel = kernel;
      auto model = tools::SvmModel::train(scaled, train_y, params);
      REQUIRE_OK(model);
      std::vector<std::string> names;
      for (int f = 0; f < 6; ++f) {
        std::string name = "feature_";  // (appending dodges GCC 12's false -Wrestrict on "f" + s)
        name += std::to_string(f);
        names.push_back(name);
      }
      auto classifier = Classifier::build(model->to_def(names, scaling));
      REQUIRE_OK(classifier);
      CHECK(classifier->class_count() == 5);
      ClassifierScratch scratch = classifier->make_scratch();
      int mismatches = 0, correct = 0;
      for (size_t i = 0; i < test_x.size(); ++i) {
        const int32_t ours = classifier->predict(test_x[i], scratch);
        const int32_t theirs = model->predict(scale(test_x[i]));
        mismatches += ours != theirs ? 1 : 0;
        correct += ours == test_y[i] ? 1 : 0;
      }
      CAPTURE(kernel.degree);
      CHECK(mismatches == 0);
      CHECK(correct > 1200);  // it learned something (5 classes: chance is 600)
    }
  }
#endif

  TEST_CASE("malformed classifiers are refused with a message") {
    ClassifierDef def;
    def.feature_names = {"a", "b"};
    def.scaling.lo = {0.0, 0.0};
    def.scaling.hi = {1.0, 1.0};
    def.labels = {0, 1};
    def.class_sv_counts = {1, 1};
    def.support_vectors = {0.1, 0.2, 0.3, 0.4};
    def.coefficients = {1.0, -1.0};
    def.rho = {0.0};
    REQUIRE(Classifier::build(def).ok());
    auto broken = [&](auto edit, const char* words) {
      ClassifierDef d = def;
      edit(d);
      auto r = Classifier::build(d);
      REQUIRE(!r.ok());
      CHECK(r.error().message.find(words) != std::string::npos);
    };
    broken([](ClassifierDef& d) { d.rho.clear(); }, "rho");
    broken([](ClassifierDef& d) { d.support_vectors.pop_back(); }, "support vectors");
    broken([](ClassifierDef& d) { d.coefficients[0] = std::nan(""); }, "finite");
    broken([](ClassifierDef& d) { d.kernel.degree = 0; }, "kernel");
    broken([](ClassifierDef& d) { d.labels = {0}; }, "two classes");
    broken([](ClassifierDef& d) { d.scaling.hi[1] = -1.0; }, "inverted");
  }

#if FLINCH_HAVE_TOOLS
  TEST_CASE("the shipped assets/default.fcls: baked from assets/default.flib, libsvm's choices") {
    const auto library_bytes = testing::read_source_file("assets/default.flib");
    auto archive = load_classifier(testing::read_source_file("assets/default.fcls"));
    REQUIRE_OK(archive);
    CHECK(archive->library_checksum == library_checksum(library_bytes).value());
    const Library library = load_library(library_bytes).value();
    for (size_t c = 0; c < archive->class_names.size(); ++c) {
      const int32_t label = archive->def.labels[c];
      const std::string expected = label == Candidate::kKeepIdling
                                       ? std::string(kKeepIdlingName)
                                       : std::string(library.clip(label).name());
      CHECK(archive->class_names[c] == expected);
    }
    // Label-identical to svm_predict on threats of the held-out config.
    auto evaluator = Classifier::build(archive->def).value();
    auto libsvm = tools::SvmModel::from_def(archive->def).value();
    ClassifierScratch scratch = evaluator.make_scratch();
#if defined(FLINCH_SANITIZED_TESTS)
    const int queries = 200;  // the release suite runs 2,000
#else
    const int queries = 2000;
#endif
    int identical = 0;
    for (const auto& f : testing::threat_queries(library, 2, queries)) {
      std::vector<double> row(kFeatureCount);
      for (size_t i = 0; i < kFeatureCount; ++i) row[i] = archive->def.scaling.apply(i, f[i]);
      identical += evaluator.predict(f, scratch) == libsvm.predict(row) ? 1 : 0;
    }
    CHECK(identical == queries);
  }

  TEST_CASE(
      "the ranking starts with the prediction, holds every class once and follows the "
      "votes") {
    const Library library = testing::load_default_library();
    auto archive = load_classifier(testing::read_source_file("assets/default.fcls"));
    REQUIRE_OK(archive);
    auto evaluator = Classifier::build(archive->def).value();
    ClassifierScratch scratch = evaluator.make_scratch();
    std::vector<int32_t> ranked(static_cast<size_t>(evaluator.class_count()));
    std::vector<int32_t> short_list(4);
    for (const auto& f : testing::threat_queries(library, 3, 200)) {
      const int32_t predicted = evaluator.predict(f, scratch);
      REQUIRE(evaluator.rank(f, scratch, ranked) == evaluator.class_count());
      CHECK(ranked[0] == predicted);
      std::vector<int32_t> sorted = ranked, labels = archive->def.labels;
      std::sort(sorted.begin(), sorted.end());
      std::sort(labels.begin(), labels.end());
      CHECK(sorted == labels);
      // A shorter list is the longer one's head; predicting after ranking is unchanged.
      REQUIRE(evaluator.rank(f, scratch, short_list) == 4);
      CHECK(std::equal(short_list.begin(), short_list.end(), ranked.begin()));
      CHECK(evaluator.predict(f, scratch) == predicted);
      // After the first, no class has more one-vs-one votes than one ranked above it.
      const std::vector<int> votes = scratch.votes;  // predict() leaves its votes there
      int previous = std::numeric_limits<int>::max();
      for (size_t r = 1; r < ranked.size(); ++r) {
        const auto at =
            std::find(archive->def.labels.begin(), archive->def.labels.end(), ranked[r]);
        const int v = votes[static_cast<size_t>(at - archive->def.labels.begin())];
        CHECK(v <= previous);
        previous = v;
      }
    }
  }
#endif
}

}  // namespace flinch
