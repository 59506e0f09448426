// SPDX-License-Identifier: MIT
// flinch-bake: turn a clip library into a classifier.
//
//   flinch-bake --config bake.json --library lib.flib -o obs.fobs [--classifier out.fcls]
//               [--threads N] [--shard i/n | --mpi] [--progress] [--progress-file <file>]
//   mpirun -np N flinch-bake --mpi --config ... (rank r bakes shard r/N; rank 0 writes the merge)
//   flinch-bake merge -o all.fobs shard0.fobs shard1.fobs ...
//   flinch-bake train --config bake.json --library lib.flib --observations all.fobs -o out.fcls
//
// A bake writes obs.fobs.journal as it goes; killed and restarted with the same arguments it
// continues from there, and its result is byte-identical to an uninterrupted bake.
// --progress-file rewrites <file> as the bake goes, one line "<done> <total> <stage>" (stage:
// baking, training, done), for a host that shows a progress dialog (the Godot editor's bake).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "editor_tools/bake/mpi.h"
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
  std::fprintf(stderr,
               "usage: flinch-bake --config <bake.json> --library <lib.flib> -o <obs.fobs>\n"
               "                   [--classifier <out.fcls>] [--threads N] [--shard i/n | --mpi]\n"
               "                   [--progress] [--progress-file <file>]\n"
               "       flinch-bake merge -o <all.fobs> <shard.fobs>...\n"
               "       flinch-bake train --config <bake.json> --library <lib.flib>\n"
               "                         --observations <all.fobs> -o <out.fcls> [--threads N]\n");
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

// `model` is the one the observations were labelled with; the .fcls carries it to the game.
int train(const Library& library, const ResponseModel& model, const ObservationSet& set,
          const std::string& out, int threads) {
  TrainingReport report;
  TrainingGrid grid;
  grid.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  auto archive = train_selector(set, library, model, grid, &report);
  const double training_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!archive.ok()) return fail(archive.error().message);
  if (Status s = write_file_bytes(out, save_classifier(*archive)); !s.ok())
    return fail(s.error().message);
  std::printf(
      "trained on %zu observations: kernel (%.3g x.y + %.3g)^%d, C %.3g; cross-validated "
      "regret %.4f (oracle mean damage %.4f), accuracy %.3f over %d grid points in %.1f s wall; "
      "wrote %s\n",
      set.observations.size(), report.kernel.gamma, report.kernel.coef0, report.kernel.degree,
      report.c, report.cv_regret, report.oracle_damage, report.cv_accuracy, report.grid_points,
      training_s, out.c_str());
  return 0;
}

// Where the bake's CPU time went, stage by stage (summed over threads).
void print_stage_report(const BakeTimings& t) {
  const BakeStageTimes& s = t.stages;
  const double cpu = s.sampling_s + s.synthesis_s + s.sweep_s + s.physics_s + s.labelling_s;
  const double share = cpu > 0.0 ? 100.0 / cpu : 0.0;
  const double per_obs =
      t.observations > t.resumed ? 1e3 / static_cast<double>(t.observations - t.resumed) : 0.0;
  std::printf("stage        CPU s    share   ms/observation\n");
  const auto row = [&](const char* name, double v) {
    std::printf("%-11s %7.2f  %5.1f %%  %8.3f\n", name, v, v * share, v * per_obs);
  };
  row("sampling", s.sampling_s);
  row("synthesis", s.synthesis_s);
  row("sweep", s.sweep_s);
  row("physics", s.physics_s);
  row("labelling", s.labelling_s);
  std::printf(
      "total CPU %.2f s over %.2f s wall; %lld of %lld what-ifs needed physics, %.0f steps "
      "each\n",
      cpu, t.wall_s, static_cast<long long>(s.simulated), static_cast<long long>(t.what_ifs),
      s.simulated > 0 ? static_cast<double>(s.physics_steps) / static_cast<double>(s.simulated)
                      : 0.0);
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
  std::string config, library, observations, out;
  int threads = 1;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--threads")
      threads = std::max(1, std::atoi(argv[i + 1]));
    else if (flag == "--config")
      config = argv[i + 1];
    else if (flag == "--library")
      library = argv[i + 1];
    else if (flag == "--observations")
      observations = argv[i + 1];
    else if (flag == "-o")
      out = argv[i + 1];
    else
      return usage();
  }
  if (config.empty() || library.empty() || observations.empty() || out.empty()) return usage();
  auto bake_config = load_bake_config(config);
  if (!bake_config.ok()) return fail(bake_config.error().message);
  auto lib = load(library);
  if (!lib.ok()) return fail(lib.error().message);
  auto character = make_bake_character((*lib)->library, (*lib)->body, *bake_config);
  if (!character.ok()) return fail(config + ": " + character.error().message);
  // The observations were labelled with this config's model; the classifier carries it.
  auto context = make_bake_context(**character, *bake_config);
  if (!context.ok()) return fail(config + ": " + context.error().message);
  auto bytes = read_file_bytes(observations);
  if (!bytes.ok()) return fail(bytes.error().message);
  auto set = load_observations(*bytes);
  if (!set.ok()) return fail(observations + ": " + set.error().message);
  auto checksum = library_checksum((*lib)->bytes);
  if (checksum.ok() && *checksum != set->library_checksum) {
    return fail(observations + " was baked from another library than " + library);
  }
  return train((*lib)->library, context->model, *set, out, threads);
}

struct BakeCommand {
  std::string config, library, out, classifier;
  BakeOptions options;
  bool mpi = false;
};

// Parses the bake's flags; an error message, or nothing and `usage` set when it is a usage error.
std::optional<std::string> parse_bake_command(int argc, char** argv, BakeCommand& cmd,
                                              bool& usage_error) {
  bool sharded = false;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (flag == "--progress") {
      cmd.options.progress = true;
    } else if (flag == "--mpi") {
      cmd.mpi = true;
    } else if (flag == "--config" || flag == "--library" || flag == "-o" ||
               flag == "--classifier" || flag == "--threads" || flag == "--shard" ||
               flag == "--progress-file") {
      const char* v = value();
      if (v == nullptr) {
        usage_error = true;
        return std::nullopt;
      }
      if (flag == "--config") cmd.config = v;
      if (flag == "--library") cmd.library = v;
      if (flag == "-o") cmd.out = v;
      if (flag == "--classifier") cmd.classifier = v;
      if (flag == "--progress-file") cmd.options.progress_file = v;
      if (flag == "--threads") cmd.options.threads = std::atoi(v);
      if (flag == "--shard") {
        sharded = true;
        if (std::sscanf(v, "%d/%d", &cmd.options.shard, &cmd.options.shard_count) != 2) {
          return "--shard wants i/n, e.g. 0/4";
        }
      }
    } else {
      return "unknown argument '" + flag + "'";
    }
  }
  if (cmd.mpi && sharded) return "--mpi makes each rank a shard: leave out --shard";
  if (cmd.mpi && !cmd.options.progress_file.empty()) {
    return "--progress-file: one process's progress; leave it out with --mpi";
  }
  if (cmd.mpi && !MpiSession::available()) {
    return "--mpi: this flinch-bake was built without MPI (install libopenmpi-dev and rebuild)";
  }
  usage_error = cmd.config.empty() || cmd.library.empty() || cmd.out.empty();
  return std::nullopt;
}

void print_bake_summary(const BakeTimings& timings, int threads, const std::string& what) {
  std::printf(
      "baked %lld observations (%lld resumed from the journal), %lld what-ifs, in %.1f s wall "
      "on %d threads: %.1f observations/s; %s\n",
      static_cast<long long>(timings.observations), static_cast<long long>(timings.resumed),
      static_cast<long long>(timings.what_ifs), timings.wall_s, threads,
      static_cast<double>(timings.observations - timings.resumed) / std::max(timings.wall_s, 1e-9),
      what.c_str());
  print_stage_report(timings);
}

int run_bake_command(int argc, char** argv) {
  BakeCommand cmd;
  bool usage_error = false;
  if (auto problem = parse_bake_command(argc, argv, cmd, usage_error)) return fail(*problem);
  if (usage_error) return usage();
  std::optional<MpiSession> mpi;
  if (cmd.mpi) {
    mpi.emplace(&argc, &argv);
    cmd.options.shard = mpi->rank();
    cmd.options.shard_count = mpi->size();
  }
  // Under MPI a failing rank ends them all, so that none waits for it in the gather.
  const auto die = [&](const std::string& message) {
    const int code = fail(message);
    if (mpi) mpi->abort(code);
    return code;
  };
  auto config = load_bake_config(cmd.config);
  if (!config.ok()) return die(config.error().message);
  auto lib = load(cmd.library);
  if (!lib.ok()) return die(lib.error().message);
  auto character = make_bake_character((*lib)->library, (*lib)->body, *config);
  if (!character.ok()) return die(cmd.config + ": " + character.error().message);
  auto context = make_bake_context(**character, *config);
  if (!context.ok()) return die(context.error().message);
  if ((*character)->sized) {
    // flinch-eval --size-scale takes this, to score a size-blind classifier beside the SVM.
    std::printf("character: size_scale %.6g, pelvis %.6g of the library's, %.4g kg\n",
                static_cast<double>((*character)->size_scale),
                static_cast<double>((*character)->sized->root_scale),
                static_cast<double>((*character)->body->total_mass()));
  }
  auto checksum = library_checksum((*lib)->bytes);
  if (!checksum.ok()) return die(checksum.error().message);
  cmd.options.journal =
      mpi ? cmd.out + ".rank" + std::to_string(mpi->rank()) + ".journal" : cmd.out + ".journal";
  BakeTimings timings;
  auto set = flinch::tools::run_bake(*context, *checksum, *config, cmd.options, &timings);
  if (!set.ok()) return die(set.error().message);

  ObservationSet result = std::move(set).value();
  if (mpi) {
    const auto shards_bytes = mpi->gather(save_observations(result));
    print_bake_summary(
        timings, cmd.options.threads,
        "rank " + std::to_string(mpi->rank()) + " of " + std::to_string(mpi->size()));
    if (mpi->rank() != 0) {
      std::filesystem::remove(cmd.options.journal);
      return 0;
    }
    std::vector<ObservationSet> shards;
    for (const auto& bytes : shards_bytes) {
      auto shard = load_observations(bytes);
      if (!shard.ok()) return die("a rank sent broken observations: " + shard.error().message);
      shards.push_back(std::move(shard).value());
    }
    auto merged = merge_observations(shards);
    if (!merged.ok()) return die(merged.error().message);
    result = std::move(merged).value();
  }
  if (Status s = write_file_bytes(cmd.out, save_observations(result)); !s.ok())
    return die(s.error().message);
  std::filesystem::remove(cmd.options.journal);
  if (mpi) {
    std::printf("merged %zu observations from %d ranks; wrote %s\n", result.observations.size(),
                mpi->size(), cmd.out.c_str());
  } else {
    print_bake_summary(timings, cmd.options.threads, "wrote " + cmd.out);
  }
  const int64_t count = static_cast<int64_t>(result.observations.size());
  const auto stage = [&](const char* name) {
    if (!cmd.options.progress_file.empty())
      (void)write_progress_file(cmd.options.progress_file, count, count, name);
  };
  if (!cmd.classifier.empty()) {
    stage("training");
    const int code =
        train((*lib)->library, context->model, result, cmd.classifier, cmd.options.threads);
    if (code != 0) return code;
  }
  stage("done");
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
