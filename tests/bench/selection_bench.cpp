// SPDX-License-Identifier: MIT
// The selector's cost (issue 6): one choice of the runtime evaluator against libsvm's own
// svm_predict on the same model (the shipped assets/default.fcls) and the same queries (threats
// of the held-out bake config, recognised against the idle). The evaluator must be >= 3x faster.
#if FLINCH_HAVE_TOOLS
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "editor_tools/lib/train/svm_training.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/selection/features.h"
#include "support/default_library.h"
#include "support/threat_queries.h"

namespace flinch {
namespace {

struct Setup {
  ClassifierArchive archive;
  Classifier evaluator;
  tools::SvmModel libsvm;
  std::vector<std::array<double, kFeatureCount>> queries;
  std::vector<std::vector<double>> scaled;
};

const Setup& setup() {
  static const Setup* s = [] {
    auto archive = load_classifier(testing::read_source_file("assets/default.fcls"));
    if (!archive.ok()) {
      std::fprintf(stderr, "assets/default.fcls: %s\n", archive.error().message.c_str());
      std::abort();
    }
    auto evaluator = Classifier::build(archive->def).value();
    auto libsvm = tools::SvmModel::from_def(archive->def).value();
    auto* out =
        new Setup{std::move(archive).value(), std::move(evaluator), std::move(libsvm), {}, {}};
    out->queries = testing::threat_queries(testing::load_default_library(), 2, 512);
    for (const auto& f : out->queries) {
      std::vector<double> row(kFeatureCount);
      for (size_t i = 0; i < kFeatureCount; ++i) row[i] = out->archive.def.scaling.apply(i, f[i]);
      out->scaled.push_back(row);
    }
    return out;
  }();
  return *s;
}

void BM_SelectorEvaluator(benchmark::State& state) {
  const Setup& s = setup();
  ClassifierScratch scratch = s.evaluator.make_scratch();
  size_t next = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.evaluator.predict(s.queries[next], scratch));
    next = (next + 1) % s.queries.size();
  }
  state.counters["support_vectors"] = s.evaluator.sv_count();
  state.counters["classes"] = s.evaluator.class_count();
  state.counters["pair_terms"] = static_cast<double>(s.evaluator.pair_term_count());
}
BENCHMARK(BM_SelectorEvaluator)->Unit(benchmark::kMicrosecond);

// svm_predict on features already scaled: the comparison leaves our scaling out of libsvm's time.
void BM_SelectorLibsvmPredict(benchmark::State& state) {
  const Setup& s = setup();
  size_t next = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.libsvm.predict(s.scaled[next]));
    next = (next + 1) % s.scaled.size();
  }
}
BENCHMARK(BM_SelectorLibsvmPredict)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace flinch
#endif
