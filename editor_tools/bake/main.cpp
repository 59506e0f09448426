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
#include "editor_tools/lib/common/cli.h"
#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/train/selector_training.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/io/library_archive.h"

namespace flinch::tools {
namespace {

namespace cli = flinch::tools::cli;

int fail(const std::string& message) { return cli::fail("flinch-bake", message); }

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

int run_merge(const cxxopts::ParseResult& args) {
  const std::string out = cli::required(args, "output");
  if (!args.count("shards")) throw cli::UsageError("give the shards (.fobs) to merge");
  std::vector<ObservationSet> shards;
  for (const std::string& path : args["shards"].as<std::vector<std::string>>()) {
    auto bytes = read_file_bytes(path);
    if (!bytes.ok()) return fail(bytes.error().message);
    auto set = load_observations(*bytes);
    if (!set.ok()) return fail(path + ": " + set.error().message);
    shards.push_back(std::move(set).value());
  }
  auto all = merge_observations(shards);
  if (!all.ok()) return fail(all.error().message);
  if (Status s = write_file_bytes(out, save_observations(*all)); !s.ok())
    return fail(s.error().message);
  std::printf("merged %zu shards: %zu observations into %s\n", shards.size(),
              all->observations.size(), out.c_str());
  return 0;
}

int run_train(const cxxopts::ParseResult& args) {
  const std::string config = cli::required(args, "config");
  const std::string library = cli::required(args, "library");
  const std::string observations = cli::required(args, "observations");
  const std::string out = cli::required(args, "output");
  const int threads = std::max(1, args["threads"].as<int>());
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

// The bake's options; a UsageError for a combination that cannot run.
BakeCommand parse_bake_command(const cxxopts::ParseResult& args) {
  BakeCommand cmd;
  cmd.config = cli::required(args, "config");
  cmd.library = cli::required(args, "library");
  cmd.out = cli::required(args, "output");
  if (args.count("classifier")) cmd.classifier = args["classifier"].as<std::string>();
  if (args.count("progress-file"))
    cmd.options.progress_file = args["progress-file"].as<std::string>();
  cmd.options.progress = args.count("progress") > 0;
  cmd.options.threads = args["threads"].as<int>();
  cmd.mpi = args.count("mpi") > 0;
  const bool sharded = args.count("shard") > 0;
  if (sharded) {
    const std::string shard = args["shard"].as<std::string>();
    if (std::sscanf(shard.c_str(), "%d/%d", &cmd.options.shard, &cmd.options.shard_count) != 2) {
      throw cli::UsageError("--shard wants i/n, e.g. 0/4, not '" + shard + "'");
    }
  }
  if (cmd.mpi && sharded) throw cli::UsageError("--mpi makes each rank a shard: leave out --shard");
  if (cmd.mpi && !cmd.options.progress_file.empty()) {
    throw cli::UsageError("--progress-file: one process's progress; leave it out with --mpi");
  }
  if (cmd.mpi && !MpiSession::available()) {
    throw cli::UsageError(
        "--mpi: this flinch-bake was built without MPI (install libopenmpi-dev and rebuild)");
  }
  return cmd;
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

int run_bake_command(BakeCommand cmd, int argc, char** argv) {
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

// The options each command shares.
void add_library_options(cxxopts::Options& options, const char* output_help) {
  // clang-format off
  options.add_options()
      ("config", "the bake config", cxxopts::value<std::string>(), "FILE.json")
      ("library", "the clip library to bake from", cxxopts::value<std::string>(), "FILE.flib")
      ("o,output", output_help, cxxopts::value<std::string>(), "FILE")
      ("threads", "worker threads", cxxopts::value<int>()->default_value("1"), "N");
  // clang-format on
}

int main_merge(int argc, char** argv) {
  cxxopts::Options options =
      cli::make_options("flinch-bake merge", "Merge the shards of a bake into one .fobs");
  options.add_options()("o,output", "the merged observations", cxxopts::value<std::string>(),
                        "FILE.fobs")("shards", "the shards",
                                     cxxopts::value<std::vector<std::string>>());
  options.parse_positional({"shards"});
  options.positional_help("SHARD.fobs...");
  return cli::run(options, argc, argv, run_merge);
}

int main_train(int argc, char** argv) {
  cxxopts::Options options =
      cli::make_options("flinch-bake train", "Train a classifier (.fcls) on a bake's observations");
  add_library_options(options, "the classifier to write (.fcls)");
  options.add_options()("observations", "the bake's observations", cxxopts::value<std::string>(),
                        "FILE.fobs");
  return cli::run(options, argc, argv, run_train);
}

int main_bake(int argc, char** argv) {
  cxxopts::Options options = cli::make_options(
      "flinch-bake",
      "Turn a clip library into a classifier: simulate the config's throws against every "
      "candidate, label, train.\n  flinch-bake merge --help, flinch-bake train --help: the "
      "other two commands");
  add_library_options(options, "the observations to write (.fobs)");
  // clang-format off
  options.add_options()
      ("classifier", "also train and write a classifier", cxxopts::value<std::string>(),
       "FILE.fcls")
      ("shard", "bake shard i of n (merge them with flinch-bake merge)",
       cxxopts::value<std::string>(), "I/N")
      ("mpi", "one shard per MPI rank; rank 0 writes the merge")
      ("progress", "show the progress on stderr")
      ("progress-file", "rewrite FILE with \"<done> <total> <stage>\" as the bake goes",
       cxxopts::value<std::string>(), "FILE");
  // clang-format on
  return cli::run(options, argc, argv, [&](const cxxopts::ParseResult& args) {
    return run_bake_command(parse_bake_command(args), argc, argv);
  });
}

}  // namespace
}  // namespace flinch::tools

int main(int argc, char** argv) {
  // "merge" and "train" are commands of their own, with their own options and --help.
  if (argc >= 2 && std::strcmp(argv[1], "merge") == 0) {
    return flinch::tools::main_merge(argc - 1, argv + 1);
  }
  if (argc >= 2 && std::strcmp(argv[1], "train") == 0) {
    return flinch::tools::main_train(argc - 1, argv + 1);
  }
  return flinch::tools::main_bake(argc, argv);
}
