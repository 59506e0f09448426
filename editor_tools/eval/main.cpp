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
//
// With --other-kind <other.fcls>, the classifier of another kind of threat (a rock's, for the
// ball's held-out set) is scored on the same throws and compared with this one choice by choice.
//
// With --noise-floor <heldout.json> (the config the held-out set was baked from), it also
// re-simulates the first --noise-scenarios held-out throws (default 200) --noise-samples times
// (default 8) with the ball moved by 3 mm, 1 cm and 3 cm, on --threads threads, and adds how
// close any selector can get to the oracle (editor_tools/lib/eval/noise_floor.h) to the report.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "editor_tools/lib/bake/bake.h"
#include "editor_tools/lib/common/cli.h"
#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/common/text_format.h"
#include "editor_tools/lib/eval/evaluation.h"
#include "editor_tools/lib/eval/noise_floor.h"
#include "editor_tools/lib/eval/verified_play.h"
#include "editor_tools/lib/render/damage_plot.h"
#include "editor_tools/lib/render/regret_plot.h"
#include "runtime/control/scene.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/io/library_archive.h"

namespace flinch::tools {
namespace {

namespace cli = flinch::tools::cli;

int fail(const std::string& message) { return cli::fail("flinch-eval", message); }

Result<ObservationSet> read_observations(const std::string& path) {
  auto bytes = read_file_bytes(path);
  if (!bytes.ok()) return bytes.error();
  auto set = load_observations(*bytes);
  if (!set.ok()) return Error{set.error().code, path + ": " + set.error().message};
  return set;
}

// A whole positive number, or an error that names the flag.
Result<int> parse_count(const std::string& flag, const std::string& value) {
  size_t used = 0;
  int n = 0;
  try {
    n = std::stoi(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || n < 1) {
    return Error{ErrorCode::kInvalidArgument, flag + " '" + value + "': a whole number >= 1"};
  }
  return n;
}

// Selector `selector`'s regret over the oracle's on the first `n` held-out scenarios.
double regret_share_on_first(const Evaluation& e, size_t selector, int n) {
  const std::vector<float>& oracle = e.selectors[0].damages;
  const std::vector<float>& chosen = e.selectors[selector].damages;
  double regret = 0.0, best = 0.0;
  for (size_t i = 0; i < static_cast<size_t>(n) && i < oracle.size(); ++i) {
    regret += static_cast<double>(chosen[i]) - static_cast<double>(oracle[i]);
    best += static_cast<double>(oracle[i]);
  }
  return best > 0.0 ? regret / best : 0.0;
}

// What the held-out set's throws are replayed with: its config (which draws them), its
// character, and a what-if context with the classifier's response model, the physics and
// scoring its choices are played with. The config only draws the throws; what it sets of the
// model (vulnerability, brawn) must be the classifier's, or the held-out damages would score
// another game. Heap-allocated: the context points into the body and the character.
struct HeldoutContext {
  BakeConfig config;
  BodyModel body;
  std::unique_ptr<BakeCharacter> character;
  WhatIfContext context;
};

Result<std::unique_ptr<HeldoutContext>> heldout_context(const Library& library,
                                                        const ResponseModel& model,
                                                        const std::string& config_path) {
  auto config = load_bake_config(config_path);
  if (!config.ok()) return config.error();
  if (config->vulnerability.threat_type != model.vulnerability.threat_type ||
      config->vulnerability.value != model.vulnerability.value ||
      static_cast<float>(config->brawn) != model.damage.brawn) {
    return Error{ErrorCode::kInvalidArgument,
                 config_path +
                     ": its vulnerability table or brawn is not the classifier's response "
                     "model's (brawn " +
                     std::to_string(config->brawn) + " against " +
                     std::to_string(model.damage.brawn) +
                     "); bake the held-out set with the classifier's settings"};
  }
  auto body = BodyModel::build(library.skeleton());
  if (!body.ok()) return body.error();
  auto out = std::make_unique<HeldoutContext>(
      HeldoutContext{std::move(config).value(), std::move(body).value(), nullptr, {}});
  // The held-out set's character (its config's "character"), with the classifier's physics.
  auto character = make_bake_character(library, out->body, out->config);
  if (!character.ok())
    return Error{character.error().code, config_path + ": " + character.error().message};
  out->character = std::move(character).value();
  auto context = make_what_if_context(*out->character->library, *out->character->body, model);
  if (!context.ok())
    return Error{context.error().code, "the classifier's " + context.error().message};
  out->context = std::move(context).value();
  out->context.size_scale = out->character->size_scale;
  return out;
}

// A comma-separated list of budgets in microseconds, each within SceneDef's limit.
Result<std::vector<float>> parse_budgets(const std::string& value) {
  std::vector<float> out;
  size_t at = 0;
  while (at <= value.size()) {
    const size_t comma = std::min(value.find(',', at), value.size());
    const std::string item = value.substr(at, comma - at);
    char* end = nullptr;
    const float b = std::strtof(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(b >= 0.0f) || !(b <= 100000.0f)) {
      return Error{ErrorCode::kInvalidArgument, "--verify-budgets '" + value + "': '" + item +
                                                    "' is not a budget within [0, 100000] us"};
    }
    out.push_back(b);
    at = comma + 1;
  }
  return out;
}

// How the out-of-range held-out set was drawn, for its report: its config's distances and
// speeds, or its file's name.
std::string outside_description(const std::string& fobs_path, const std::string& config_path) {
  if (!config_path.empty()) {
    if (auto c = load_bake_config(config_path); c.ok()) {
      std::string text;
      append_format(text, "thrown from %g to %g m at %g to %g m/s (%s)", c->distance_m.lo,
                    c->distance_m.hi, c->speed_m_s.lo, c->speed_m_s.hi, config_path.c_str());
      return text;
    }
  }
  return "from " + fobs_path;
}

int run(const cxxopts::ParseResult& args) {
  const std::string library_path = cli::required(args, "library");
  const std::string classifier_path = cli::required(args, "classifier");
  const std::string training_path = cli::required(args, "training");
  const std::string heldout_path = cli::required(args, "heldout");
  const std::string out = cli::required(args, "output");
  const auto optional = [&](const char* name) {
    return args.count(name) ? args[name].as<std::string>() : std::string();
  };
  const std::string noise_config = optional("noise-floor");
  const std::string other_kind_path = optional("other-kind");
  const std::string verify_config = optional("verify");
  const std::string outside_path = optional("outside");
  const std::string outside_config = optional("outside-config");
  NoiseFloorOptions noise;
  VerifiedPlayOptions verify;
  EvalOptions eval_options;
  if (args.count("size-scale")) {
    const std::string value = args["size-scale"].as<std::string>();
    char* end = nullptr;
    eval_options.size_scale = std::strtof(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0' || !(eval_options.size_scale >= 0.2f) ||
        !(eval_options.size_scale <= 5.0f)) {
      throw cli::UsageError("--size-scale '" + value + "': a number within [0.2, 5]");
    }
  }
  if (args.count("verify-budgets")) {
    auto budgets = parse_budgets(args["verify-budgets"].as<std::string>());
    if (!budgets.ok()) throw cli::UsageError(budgets.error().message);
    verify.budgets_us = *budgets;
  }
  for (auto [name, target] :
       {std::pair{"verify-scenarios", &verify.scenarios},
        std::pair{"verify-candidates", &verify.verify_candidates},
        std::pair{"noise-scenarios", &noise.scenarios}, std::pair{"noise-samples", &noise.samples},
        std::pair{"threads", &noise.threads}}) {
    if (!args.count(name)) continue;
    auto n = parse_count(std::string("--") + name, args[name].as<std::string>());
    if (!n.ok()) throw cli::UsageError(n.error().message);
    *target = *n;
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

  std::optional<ClassifierArchive> other_kind;
  if (!other_kind_path.empty()) {
    auto bytes = read_file_bytes(other_kind_path);
    if (!bytes.ok()) return fail(bytes.error().message);
    auto archive = load_classifier(*bytes);
    if (!archive.ok()) return fail(other_kind_path + ": " + archive.error().message);
    other_kind = std::move(archive).value();
    eval_options.other_kind = &*other_kind;
  }
  auto evaluation = evaluate(*library, *checksum, *classifier, *training, *heldout, eval_options);
  if (!evaluation.ok()) return fail(evaluation.error().message);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return fail(out + ": cannot create the directory (" + ec.message() + ")");
  std::string markdown = evaluation_markdown(*evaluation);
  auto json = nlohmann::ordered_json::parse(evaluation_json(*evaluation));
  if (!noise_config.empty()) {
    auto context = heldout_context(*library, classifier->response_model, noise_config);
    if (!context.ok()) return fail(context.error().message);
    auto floor = measure_noise_floor((*context)->context, (*context)->config, *heldout, noise);
    if (!floor.ok()) return fail(noise_config + ": " + floor.error().message);
    floor->selector_regret_share = regret_share_on_first(*evaluation, 1, floor->scenarios);
    floor->spacing = measure_training_spacing(*training, *heldout, floor->scenarios);
    markdown += noise_floor_markdown(*floor);
    json["noise_floor"] = nlohmann::ordered_json::parse(noise_floor_json(*floor));
  }
  std::optional<VerifiedPlay> verified;
  if (!verify_config.empty()) {
    auto context = heldout_context(*library, classifier->response_model, verify_config);
    if (!context.ok()) return fail(context.error().message);
    auto evaluator = Classifier::build(classifier->def);
    if (!evaluator.ok()) return fail(classifier_path + ": " + evaluator.error().message);
    verify.threads = noise.threads;
    auto played =
        play_verified((*context)->context, *evaluator, (*context)->config, *heldout, verify);
    if (!played.ok()) return fail(verify_config + ": " + played.error().message);
    markdown += verified_markdown(*played, verify.verify_candidates,
                                  "## The verified selector, played in the game", true);
    json["verified_play"] = nlohmann::ordered_json::parse(verified_json(*played));
    verified = std::move(played).value();
  }
  if (!outside_path.empty()) {
    auto outside = read_observations(outside_path);
    if (!outside.ok()) return fail(outside.error().message);
    auto scored = evaluate(*library, *checksum, *classifier, *training, *outside, eval_options);
    if (!scored.ok()) return fail(outside_path + ": " + scored.error().message);
    markdown +=
        outside_training_markdown(*scored, outside_description(outside_path, outside_config));
    json["outside_training_set"] = nlohmann::ordered_json::parse(evaluation_json(*scored));
    if (!verify_config.empty() && !outside_config.empty()) {
      auto context = heldout_context(*library, classifier->response_model, outside_config);
      if (!context.ok()) return fail(context.error().message);
      auto evaluator = Classifier::build(classifier->def);
      if (!evaluator.ok()) return fail(classifier_path + ": " + evaluator.error().message);
      auto played =
          play_verified((*context)->context, *evaluator, (*context)->config, *outside, verify);
      if (!played.ok()) return fail(outside_config + ": " + played.error().message);
      markdown += verified_markdown(*played, verify.verify_candidates,
                                    "### The verified selector on throws outside the training "
                                    "ranges, played in the game",
                                    false);
      json["outside_training_set"]["verified_play"] =
          nlohmann::ordered_json::parse(verified_json(*played));
    }
  }
  const std::filesystem::path dir(out);
  if (Status s = write_file_text(dir / "evaluation.md", markdown); !s.ok())
    return fail(s.error().message);
  if (Status s = write_file_text(dir / "evaluation.json", json.dump(2) + "\n"); !s.ok())
    return fail(s.error().message);
  std::vector<DamageSeries> series;
  for (const SelectorScore& s : evaluation->selectors) series.push_back({s.name, s.damages});
  if (Status s = render_damage_plot(
          series, "Damage on " + std::to_string(evaluation->heldout) + " held-out scenarios",
          dir / "damage.png");
      !s.ok()) {
    return fail(s.error().message);
  }
  if (verified) {
    std::vector<RegretPoint> points;
    for (const VerifiedPlayRow& r : verified->rows) {
      points.push_back({std::to_string(static_cast<int>(r.budget_us)) + " us/frame",
                        r.cpu_per_threat_p50_us * 1e-3, r.cpu_per_threat_p95_us * 1e-3,
                        r.regret_share});
    }
    if (Status s = render_regret_plot(points, 0.10,
                                      "Verified selector: regret against CPU per threat (" +
                                          std::to_string(verified->scenarios) + " held-out throws)",
                                      dir / "verified_regret.png");
        !s.ok()) {
      return fail(s.error().message);
    }
  }
  std::fputs(markdown.c_str(), stdout);
  return 0;
}

}  // namespace
}  // namespace flinch::tools

int main(int argc, char** argv) {
  namespace cli = flinch::tools::cli;
  cxxopts::Options options = cli::make_options(
      "flinch-eval", "How good a baked selector's choices are, on held-out scenarios");
  const auto text = [] { return cxxopts::value<std::string>(); };
  // clang-format off
  options.add_options()
      ("library", "the clip library the classifier was baked from", text(), "FILE.flib")
      ("classifier", "the classifier to evaluate", text(), "FILE.fcls")
      ("training", "the observations it was trained on", text(), "FILE.fobs")
      ("heldout", "held-out observations to score it on", text(), "FILE.fobs")
      ("o,output", "folder for evaluation.md, evaluation.json and the plots", text(), "DIR")
      ("size-scale", "score a size-blind classifier for a character this much larger, within "
       "[0.2, 5]", text(), "S")
      ("other-kind", "another kind of threat's classifier, scored on the same throws", text(),
       "FILE.fcls");
  options.add_options("Noise floor")
      ("noise-floor", "the held-out set's bake config: re-simulate its throws moved by 3 mm, "
       "1 cm and 3 cm", text(), "FILE.json")
      ("noise-scenarios", "held-out throws re-simulated (default 200)", text(), "N")
      ("noise-samples", "moved copies of each (default 8)", text(), "N")
      ("threads", "threads for the noise floor", text(), "N");
  options.add_options("Verified selector")
      ("verify", "the held-out set's bake config: play its throws through a Scene with run-time "
       "verification", text(), "FILE.json")
      ("verify-budgets", "verification budgets per world step", text(), "US,US,...")
      ("verify-scenarios", "held-out throws played", text(), "N")
      ("verify-candidates", "candidates verified per choice", text(), "N");
  options.add_options("Outside the training ranges")
      ("outside", "observations of throws outside the training ranges", text(), "FILE.fobs")
      ("outside-config", "their bake config", text(), "FILE.json");
  // clang-format on
  return cli::run(options, argc, argv, flinch::tools::run);
}
