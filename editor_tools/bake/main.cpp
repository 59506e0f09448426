// SPDX-License-Identifier: MIT
// flinch-bake: turn a clip library into a classifier.
//
//   flinch-bake --config bake.json --library lib.flib -o obs.fobs [--classifier out.fcls]
//               [--threads N] [--shard i/n] [--progress]
//   flinch-bake merge -o all.fobs shard0.fobs shard1.fobs ...
//   flinch-bake train --library lib.flib --observations all.fobs -o out.fcls
//
// A bake writes obs.fobs.journal as it goes; killed and restarted with the same arguments it
// continues from there, and its result is byte-identical to an uninterrupted bake.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "editor_tools/lib/bake/bake.h"
#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/train/selector_training.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/io/library_archive.h"

namespace flinch::tools {
namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "flinch-bake: %s\n", message.c_str());
  return 1;
}

int usage() {
  std::fprintf(
      stderr,
      "usage: flinch-bake --config <bake.json> --library <lib.flib> -o <obs.fobs>\n"
      "                   [--classifier <out.fcls>] [--threads N] [--shard i/n] [--progress]\n"
      "       flinch-bake merge -o <all.fobs> <shard.fobs>...\n"
      "       flinch-bake train --library <lib.flib> --observations <all.fobs> -o <out.fcls>\n");
  return 2;
}

struct Loaded {
  std::vector<std::byte> bytes;
  Library library;
  BodyModel body;
};

Result<std::unique_ptr<Loaded>> load(const std::string& path) {
  auto bytes = read_file_bytes(path);
  if (!bytes.ok()) return bytes.error();
  auto lib = load_library(*bytes);
  if (!lib.ok()) return Error{lib.error().code, path + ": " + lib.error().message};
  auto body = BodyModel::build(lib->skeleton());
  if (!body.ok()) return body.error();
  return std::make_unique<Loaded>(Loaded{std::move(bytes).value(), std::move(lib).value(), *body});
}

int train(const Library& library, const ObservationSet& set, const std::string& out) {
  TrainingReport report;
  auto archive = train_selector(set, library, TrainingGrid{}, &report);
  if (!archive.ok()) return fail(archive.error().message);
  if (Status s = write_file_bytes(out, save_classifier(*archive)); !s.ok())
    return fail(s.error().message);
  std::printf(
      "trained on %zu observations: kernel (%.3g x.y + %.3g)^%d, C %.3g; cross-validated "
      "regret %.4f (oracle mean damage %.4f), accuracy %.3f over %d grid points; wrote %s\n",
      set.observations.size(), report.kernel.gamma, report.kernel.coef0, report.kernel.degree,
      report.c, report.cv_regret, report.oracle_damage, report.cv_accuracy, report.grid_points,
      out.c_str());
  return 0;
}

int run_merge(int argc, char** argv) {
  std::string out;
  std::vector<ObservationSet> shards;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "-o") == 0 && i + 1 < argc) {
      out = argv[++i];
      continue;
    }
    auto bytes = read_file_bytes(argv[i]);
    if (!bytes.ok()) return fail(bytes.error().message);
    auto set = load_observations(*bytes);
    if (!set.ok()) return fail(std::string(argv[i]) + ": " + set.error().message);
    shards.push_back(std::move(set).value());
  }
  if (out.empty() || shards.empty()) return usage();
  auto all = merge_observations(shards);
  if (!all.ok()) return fail(all.error().message);
  if (Status s = write_file_bytes(out, save_observations(*all)); !s.ok())
    return fail(s.error().message);
  std::printf("merged %zu shards: %zu observations into %s\n", shards.size(),
              all->observations.size(), out.c_str());
  return 0;
}

int run_train(int argc, char** argv) {
  std::string library, observations, out;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--library")
      library = argv[i + 1];
    else if (flag == "--observations")
      observations = argv[i + 1];
    else if (flag == "-o")
      out = argv[i + 1];
    else
      return usage();
  }
  if (library.empty() || observations.empty() || out.empty()) return usage();
  auto lib = load(library);
  if (!lib.ok()) return fail(lib.error().message);
  auto bytes = read_file_bytes(observations);
  if (!bytes.ok()) return fail(bytes.error().message);
  auto set = load_observations(*bytes);
  if (!set.ok()) return fail(observations + ": " + set.error().message);
  auto checksum = library_checksum((*lib)->bytes);
  if (checksum.ok() && *checksum != set->library_checksum) {
    return fail(observations + " was baked from another library than " + library);
  }
  return train((*lib)->library, *set, out);
}

int run_bake_command(int argc, char** argv) {
  std::string config_path, library, out, classifier;
  BakeOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (flag == "--progress") {
      options.progress = true;
    } else if (flag == "--config" || flag == "--library" || flag == "-o" ||
               flag == "--classifier" || flag == "--threads" || flag == "--shard") {
      const char* v = value();
      if (v == nullptr) return usage();
      if (flag == "--config") config_path = v;
      if (flag == "--library") library = v;
      if (flag == "-o") out = v;
      if (flag == "--classifier") classifier = v;
      if (flag == "--threads") options.threads = std::atoi(v);
      if (flag == "--shard" && std::sscanf(v, "%d/%d", &options.shard, &options.shard_count) != 2) {
        return fail("--shard wants i/n, e.g. 0/4");
      }
    } else {
      return fail("unknown argument '" + flag + "'");
    }
  }
  if (config_path.empty() || library.empty() || out.empty()) return usage();
  auto config = load_bake_config(config_path);
  if (!config.ok()) return fail(config.error().message);
  auto lib = load(library);
  if (!lib.ok()) return fail(lib.error().message);
  auto context = make_what_if_context((*lib)->library, (*lib)->body);
  if (!context.ok()) return fail(context.error().message);
  context->vulnerability = config->vulnerability;
  context->damage.brawn = static_cast<float>(config->brawn);
  auto checksum = library_checksum((*lib)->bytes);
  if (!checksum.ok()) return fail(checksum.error().message);
  options.journal = out + ".journal";
  BakeTimings timings;
  auto set = flinch::tools::run_bake(*context, *checksum, *config, options, &timings);
  if (!set.ok()) return fail(set.error().message);
  if (Status s = write_file_bytes(out, save_observations(*set)); !s.ok())
    return fail(s.error().message);
  std::filesystem::remove(options.journal);
  std::printf(
      "baked %lld observations (%lld resumed from the journal), %lld what-ifs, in %.1f s wall "
      "on %d threads: %.1f observations/s; wrote %s\n",
      static_cast<long long>(timings.observations), static_cast<long long>(timings.resumed),
      static_cast<long long>(timings.what_ifs), timings.wall_s, options.threads,
      static_cast<double>(timings.observations - timings.resumed) / std::max(timings.wall_s, 1e-9),
      out.c_str());
  if (!classifier.empty()) return train((*lib)->library, *set, classifier);
  return 0;
}

}  // namespace
}  // namespace flinch::tools

int main(int argc, char** argv) {
  if (argc < 2) return flinch::tools::usage();
  if (std::strcmp(argv[1], "merge") == 0) return flinch::tools::run_merge(argc, argv);
  if (std::strcmp(argv[1], "train") == 0) return flinch::tools::run_train(argc, argv);
  return flinch::tools::run_bake_command(argc, argv);
}
