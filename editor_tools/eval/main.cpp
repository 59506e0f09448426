// SPDX-License-Identifier: MIT
// flinch-eval: how good a baked selector's choices are, on held-out scenarios.
//
//   flinch-eval --library lib.flib --classifier model.fcls --training train.fobs
//               --heldout heldout.fobs -o out_dir
//
// Writes out_dir/evaluation.md (also printed), out_dir/evaluation.json and out_dir/damage.png:
// regret against the oracle, top-1 agreement and damage reduction against keeping idling of the
// SVM and of the baselines (keep idling, random, k-NN with k = 1 and 5 on the same training
// data, a region/direction rule), per recognised target region, with the time of one choice.
#include <cstdio>
#include <filesystem>
#include <string>

#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/eval/evaluation.h"
#include "editor_tools/lib/render/damage_plot.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/io/library_archive.h"

namespace flinch::tools {
namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "flinch-eval: %s\n", message.c_str());
  return 1;
}

int usage() {
  std::fprintf(stderr,
               "usage: flinch-eval --library <lib.flib> --classifier <model.fcls>\n"
               "                   --training <train.fobs> --heldout <heldout.fobs> -o <dir>\n");
  return 2;
}

Result<ObservationSet> read_observations(const std::string& path) {
  auto bytes = read_file_bytes(path);
  if (!bytes.ok()) return bytes.error();
  auto set = load_observations(*bytes);
  if (!set.ok()) return Error{set.error().code, path + ": " + set.error().message};
  return set;
}

int run(int argc, char** argv) {
  std::string library_path, classifier_path, training_path, heldout_path, out;
  for (int i = 1; i < argc; i += 2) {
    if (i + 1 >= argc) return usage();
    const std::string flag = argv[i];
    const std::string value = argv[i + 1];
    if (flag == "--library") {
      library_path = value;
    } else if (flag == "--classifier") {
      classifier_path = value;
    } else if (flag == "--training") {
      training_path = value;
    } else if (flag == "--heldout") {
      heldout_path = value;
    } else if (flag == "-o") {
      out = value;
    } else {
      return fail("unknown argument '" + flag + "'");
    }
  }
  if (library_path.empty() || classifier_path.empty() || training_path.empty() ||
      heldout_path.empty() || out.empty()) {
    return usage();
  }
  auto library_bytes = read_file_bytes(library_path);
  if (!library_bytes.ok()) return fail(library_bytes.error().message);
  auto library = load_library(*library_bytes);
  if (!library.ok()) return fail(library_path + ": " + library.error().message);
  auto checksum = library_checksum(*library_bytes);
  if (!checksum.ok()) return fail(library_path + ": " + checksum.error().message);
  auto classifier_bytes = read_file_bytes(classifier_path);
  if (!classifier_bytes.ok()) return fail(classifier_bytes.error().message);
  auto classifier = load_classifier(*classifier_bytes);
  if (!classifier.ok()) return fail(classifier_path + ": " + classifier.error().message);
  auto training = read_observations(training_path);
  if (!training.ok()) return fail(training.error().message);
  auto heldout = read_observations(heldout_path);
  if (!heldout.ok()) return fail(heldout.error().message);

  auto evaluation = evaluate(*library, *checksum, *classifier, *training, *heldout);
  if (!evaluation.ok()) return fail(evaluation.error().message);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return fail(out + ": cannot create the directory (" + ec.message() + ")");
  const std::string markdown = evaluation_markdown(*evaluation);
  const std::filesystem::path dir(out);
  if (Status s = write_file_text(dir / "evaluation.md", markdown); !s.ok())
    return fail(s.error().message);
  if (Status s = write_file_text(dir / "evaluation.json", evaluation_json(*evaluation)); !s.ok())
    return fail(s.error().message);
  std::vector<DamageSeries> series;
  for (const SelectorScore& s : evaluation->selectors) series.push_back({s.name, s.damages});
  if (Status s = render_damage_plot(series, "Damage on " + std::to_string(evaluation->heldout) +
                                                " held-out scenarios",
                                    dir / "damage.png");
      !s.ok()) {
    return fail(s.error().message);
  }
  std::fputs(markdown.c_str(), stdout);
  return 0;
}

}  // namespace
}  // namespace flinch::tools

int main(int argc, char** argv) { return flinch::tools::run(argc, argv); }
