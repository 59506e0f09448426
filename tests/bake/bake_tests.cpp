// SPDX-License-Identifier: MIT
// The bake (issue 6): config errors, the mask, and determinism: the same config and seed give a
// byte-identical .fobs and .fcls whether baked straight, on several threads, in shards merged
// afterwards, or killed and resumed from its journal.
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

#include "editor_tools/lib/bake/bake.h"
#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/eval/evaluation.h"
#include "editor_tools/lib/eval/noise_floor.h"
#include "editor_tools/lib/eval/verified_play.h"
#include "editor_tools/lib/render/damage_plot.h"
#include "editor_tools/lib/render/regret_plot.h"
#include "editor_tools/lib/train/selector_training.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/io/library_archive.h"
#include "tests/support/default_library.h"
#include "tests/support/require_ok.h"

namespace flinch::tools {
namespace {

// The default library cut down to the idle and eight clips (two per region), so that a test
// bake of a few scenarios takes seconds.
struct SmallBake {
  Library library;
  BodyModel body;
  WhatIfContext context;
  uint64_t checksum = 0;
};

const SmallBake& small() {
  static const SmallBake* s = [] {
    auto bytes = read_file_bytes(std::filesystem::path(FLINCH_SOURCE_DIR) / "assets/default.flib");
    REQUIRE(bytes.ok());
    auto full = load_library(*bytes);
    REQUIRE(full.ok());
    RawLibrary raw = full->to_raw();
    const std::set<std::string> keep = {"idle",
                                        "duck_head_front_mild",
                                        "lean_head_left_mild",
                                        "arm_block_trunk_front_mild",
                                        "lean_trunk_left_mild",
                                        "hip_shift_pelvis_front_mild",
                                        "side_step_pelvis_front_left_mild",
                                        "leg_lift_legs_front_mild",
                                        "hop_legs_front_mild"};
    std::vector<RawClip> clips;
    for (RawClip& c : raw.clips) {
      if (keep.count(c.name)) clips.push_back(std::move(c));
    }
    raw.clips = std::move(clips);
    auto lib = Library::build(raw);
    REQUIRE_OK(lib);
    BodyModel body = BodyModel::build(lib->skeleton()).value();
    auto* out = new SmallBake{std::move(lib).value(), body, {}, 0};
    out->context = make_what_if_context(out->library, out->body).value();
    out->checksum = library_checksum(save_library(out->library)).value();
    return out;
  }();
  return *s;
}

BakeConfig test_config() {
  BakeConfig c;
  c.seed = 99;
#if defined(FLINCH_SANITIZED_TESTS)
  c.count = 4;
#else
  c.count = 12;
#endif
  return c;
}

// A grid of one point: these tests are about the bake's bytes, not the search.
TrainingGrid one_point_grid() {
  TrainingGrid grid;
  grid.c = {10.0};
  grid.gamma = {0.2};
  grid.coef0 = {1.0};
  grid.degree = {2};
  grid.folds = 2;
  return grid;
}

std::filesystem::path temp_dir() {
  const auto dir =
      std::filesystem::temp_directory_path() / ("flinch-bake-tests-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST_SUITE("bake") {
  TEST_CASE("config: unknown keys and out-of-range values are errors that name them") {
    auto unknown = parse_bake_config(R"({"seed": 1, "sped_m_s": [1, 2]})", "bake.json");
    REQUIRE(!unknown.ok());
    CHECK(unknown.error().message.find("sped_m_s") != std::string::npos);
    CHECK(unknown.error().message.find("bake.json") != std::string::npos);
    auto inverted = parse_bake_config(R"({"speed_m_s": [20, 5]})", "bake.json");
    REQUIRE(!inverted.ok());
    CHECK(inverted.error().message.find("speed_m_s") != std::string::npos);
    CHECK(!parse_bake_config(R"({"height_m": [0, 9]})", "b").ok());
    CHECK(!parse_bake_config(R"({"count": 0})", "b").ok());
    CHECK(!parse_bake_config("[1, 2", "b").ok());
    CHECK(parse_bake_config(R"({"seed": 3, "azimuth_deg": [0, 90], "note": "front quarter"})", "b")
              .ok());
  }

  TEST_CASE("config: an azimuth range may wrap through 0, written either way") {
    // The front half as [-90, 90] and as [270, 90]: the same throws, from in front only, from
    // both sides. No aim error, so that the ball starts straight out along its azimuth.
    const std::string rest = R"(, "aim_offset_m": [0, 0], "miss_share": 0})";
    auto below_zero = parse_bake_config(R"({"azimuth_deg": [-90, 90])" + rest, "b");
    auto wrapped = parse_bake_config(R"({"azimuth_deg": [270, 90])" + rest, "b");
    REQUIRE_OK(below_zero);
    REQUIRE_OK(wrapped);
    int left = 0, right = 0;
    for (int k = 0; k < 1000; ++k) {
      const Scenario a = sample_scenario(*below_zero, k, 8.0f);
      const Scenario b = sample_scenario(*wrapped, k, 8.0f);
      CHECK(a.ball.position.z() >= -1e-4f);  // never from behind
      CHECK((a.ball.position - b.ball.position).norm() <= 1e-4f);
      (a.ball.position.x() > 0.0f ? left : right) += 1;
    }
    CHECK(left > 400);
    CHECK(right > 400);
    // More than a full turn, or an end out of range, is an error naming the key.
    for (const char* bad : {R"({"azimuth_deg": [0, 400]})", R"({"azimuth_deg": [90, 91.5e3]})",
                            R"({"azimuth_deg": [-400, 0]})"}) {
      CAPTURE(bad);
      auto c = parse_bake_config(bad, "bake.json");
      REQUIRE(!c.ok());
      CHECK(c.error().message.find("azimuth_deg") != std::string::npos);
      CHECK(c.error().message.find("bake.json") != std::string::npos);
    }
    CHECK(parse_bake_config(R"({"azimuth_deg": [10, 5]})", "b").ok());  // 10 up through 360 to 5
    // The whole turn draws as it always did.
    auto full = parse_bake_config(R"({"azimuth_deg": [0, 360]})", "b");
    REQUIRE_OK(full);
    const Scenario s0 = sample_scenario(*full, 7, 8.0f);
    const Scenario s1 = sample_scenario(BakeConfig{}, 7, 8.0f);
    CHECK(s0.ball.position == s1.ball.position);
  }

  TEST_CASE("config: vulnerability tables and the brawn are data") {
    auto c = parse_bake_config(
        R"({"brawn": 0.2, "vulnerability": {"threat_type": "rock", "head": 2.5, "hand_l": 0.05}})",
        "b");
    REQUIRE_OK(c);
    CHECK(c->brawn == doctest::Approx(0.2));
    CHECK(c->vulnerability.threat_type == "rock");
    CHECK(c->vulnerability[Segment::kHead] == doctest::Approx(2.5f));
    CHECK(c->vulnerability[Segment::kHandL] == doctest::Approx(0.05f));
    CHECK(c->vulnerability[Segment::kChest] == doctest::Approx(0.6f));  // default kept
    auto unknown = parse_bake_config(R"({"vulnerability": {"tail": 1.0}})", "b");
    REQUIRE(!unknown.ok());
    CHECK(unknown.error().message.find("tail") != std::string::npos);
    CHECK(!parse_bake_config(R"({"vulnerability": {"head": 11}})", "b").ok());
    CHECK(!parse_bake_config(R"({"brawn": 1.5})", "b").ok());
  }

  TEST_CASE("config: the target body region and the time to impact") {
    const SmallBake& s = small();
    auto c = parse_bake_config(
        R"({"target": ["head", "legs"], "time_to_impact_s": [0.3, 0.5], "miss_share": 0,
            "aim_offset_m": [0, 0]})",
        "b");
    REQUIRE_OK(c);
    const TargetBands bands = target_bands(s.library, s.body);
    // Bands in body order, from the floor up, each within the body's height.
    CHECK(bands.region[3].lo == doctest::Approx(0.0));  // legs reach the floor
    CHECK(bands.region[0].hi > 1.6);                    // the head is the top
    CHECK(bands.region[0].lo > bands.region[1].lo);     // head above trunk
    CHECK(bands.region[2].hi > bands.region[3].lo);
    const Clip& idle = s.library.clip(s.library.idle_index());
    Pose pose(s.library.skeleton().joint_count());
    std::vector<Transform> model(static_cast<size_t>(s.library.skeleton().joint_count()));
    int on_target = 0;
    const int throws = 200;
    for (int k = 0; k < throws; ++k) {
      const Scenario sc = sample_scenario(*c, k, idle.duration(), &bands);
      CHECK(sc.impact_time >= 0.3f - 1e-4f);
      CHECK(sc.impact_time <= 0.5f + 1e-4f);
      idle.sample(sc.start_phase, pose);
      local_to_model(s.library.skeleton(), pose, model);
      const ThreatPrediction p = predict_threat(s.body, model, sc.ball, sc.duration);
      on_target += p.will_hit && (p.region == Region::kHead || p.region == Region::kLegs) ? 1 : 0;
    }
    // Most, not all, land there: bands overlap where regions meet (the neck and the shoulders,
    // the hips and the thighs), and a ball aimed at the thighs from the side meets the hanging
    // hands first (the arms belong to the trunk). 156 of 200 when this was written.
    MESSAGE(on_target << " of " << throws << " throws hit the head or the legs");
    CHECK(on_target >= throws * 7 / 10);

    auto both_speeds =
        parse_bake_config(R"({"speed_m_s": [5, 9], "time_to_impact_s": [0.3, 1]})", "b");
    REQUIRE(!both_speeds.ok());
    CHECK(both_speeds.error().message.find("time_to_impact_s") != std::string::npos);
    CHECK(!parse_bake_config(R"({"height_m": [0, 1], "target": ["head"]})", "b").ok());
    auto unknown = parse_bake_config(R"({"target": ["tail"]})", "b");
    REQUIRE(!unknown.ok());
    CHECK(unknown.error().message.find("tail") != std::string::npos);
    CHECK(!parse_bake_config(R"({"target": []})", "b").ok());
    CHECK(!parse_bake_config(R"({"time_to_impact_s": [0, 1]})", "b").ok());
  }

  TEST_CASE("config: a sized character bakes its own body, throws scaled, features in its size") {
    auto c = parse_bake_config(R"({"character": {"scale": 0.6}})", "b");
    REQUIRE_OK(c);
    CHECK(c->character_scale == 0.6);
    for (const char* bad : {R"({"character": {"scale": 0.1}})", R"({"character": {"size": 1}})",
                            R"({"character": {"scale": 1, "skeleton": "x.glb"}})",
                            R"({"character": {"skeleton": ""}})", R"({"character": 1})"}) {
      CAPTURE(bad);
      auto refused = parse_bake_config(bad, "b");
      REQUIRE_FALSE(refused.ok());
      CHECK(refused.error().message.find("character") != std::string::npos);
    }
    const SmallBake& s = small();
    auto character = make_bake_character(s.library, s.body, *c);
    REQUIRE_OK(character);
    REQUIRE((*character)->sized.has_value());
    CHECK((*character)->size_scale == doctest::Approx(0.6f).epsilon(1e-4));
    auto context = make_bake_context(**character, *c);
    REQUIRE_OK(context);
    CHECK(context->size_scale == (*character)->size_scale);
    CHECK(context->body == &(*character)->sized->body);
    // Scenario k aims at the same place on the body: heights and aim errors at its size.
    BakeConfig full = *c;
    full.character_scale = 1.0;
    const float idle = s.library.clip(s.library.idle_index()).duration();
    for (int64_t k = 0; k < 5; ++k) {
      const Scenario a = sample_scenario(full, k, idle);
      const Scenario b = sample_scenario(*c, k, idle, nullptr, 0.6f);
      CHECK(a.ball.position == b.ball.position);  // the same thrower
      CHECK(a.impact_time == b.impact_time);
      const Vec3 aim_a = a.ball.position + a.ball.velocity * a.impact_time -
                         Vec3(0.0f, 0.5f * kGravity * a.impact_time * a.impact_time, 0.0f);
      const Vec3 aim_b = b.ball.position + b.ball.velocity * b.impact_time -
                         Vec3(0.0f, 0.5f * kGravity * b.impact_time * b.impact_time, 0.0f);
      CHECK((aim_b - 0.6f * aim_a).norm() < 1e-4f);
    }
    // The committed held-out sets of other sizes load, and name their character.
    for (const char* name : {"heldout_x0.6.json", "heldout_x1.3.json", "heldout_cesiumman.json"}) {
      CAPTURE(name);
      auto committed =
          load_bake_config(std::filesystem::path(FLINCH_SOURCE_DIR) / "assets/bake" / name);
      REQUIRE_OK(committed);
      CHECK((committed->character_scale != 1.0 || !committed->character_skeleton.empty()));
    }
    // A model's skeleton that is not a file is an error that names it.
    BakeConfig missing;
    missing.character_skeleton = "no/such/model.glb";
    auto refused = make_bake_character(s.library, s.body, missing);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().message.find("no/such/model.glb") != std::string::npos);
  }

  TEST_CASE(
      "the rock's committed configs are the rock's classifier's, and it is the ball's physics") {
    // assets/rock.fcls is baked from assets/bake/rock.json (./flinch.sh bake-rock): its response
    // model scores with the config's table and brawn; its held-out set draws the same rocks; and
    // its physics is the default classifier's, so a character may hold both.
    const auto dir = std::filesystem::path(FLINCH_SOURCE_DIR) / "assets";
    auto rock = load_bake_config(dir / "bake/rock.json");
    auto heldout = load_bake_config(dir / "bake/heldout_rock.json");
    REQUIRE_OK(rock);
    REQUIRE_OK(heldout);
    auto archive = load_classifier(testing::read_source_file("assets/rock.fcls"));
    auto ball = load_classifier(testing::read_source_file("assets/default.fcls"));
    REQUIRE_OK(archive);
    REQUIRE_OK(ball);
    const ResponseModel& model = archive->response_model;
    CHECK(model.vulnerability.threat_type == "rock");
    CHECK(model.vulnerability.value == rock->vulnerability.value);
    CHECK(model.damage.brawn == static_cast<float>(rock->brawn));
    CHECK(heldout->vulnerability.value == rock->vulnerability.value);
    CHECK(heldout->seed != rock->seed);
    CHECK((heldout->mass_kg.lo == rock->mass_kg.lo && heldout->mass_kg.hi == rock->mass_kg.hi));
    CHECK((heldout->radius_m.lo == rock->radius_m.lo && heldout->radius_m.hi == rock->radius_m.hi));
    CHECK(physics_difference(model, ball->response_model) == nullptr);
    CHECK(archive->library_checksum == ball->library_checksum);
    // Every contact costs: no segment is as cheap as the ball's arms, hands and legs.
    for (Segment seg : all_segments()) CHECK(model.vulnerability[seg] >= 0.8f);
  }

  TEST_CASE("the mask: keep idling plus the target region and its neighbours") {
    const Library& lib = small().library;
    for (Region target : {Region::kHead, Region::kTrunk, Region::kPelvis, Region::kLegs}) {
      const std::vector<int> m = masked_candidates(lib, target);
      REQUIRE(!m.empty());
      CHECK(m.front() == Candidate::kKeepIdling);
      for (size_t i = 1; i < m.size(); ++i) {
        const int d =
            std::abs(static_cast<int>(lib.clip(m[i]).tags().region) - static_cast<int>(target));
        CHECK(d <= 1);
      }
    }
    // Head-targeted throws never try a leg lift.
    for (int c : masked_candidates(lib, Region::kHead)) {
      if (c >= 0) CHECK(lib.clip(c).tags().region != Region::kLegs);
    }
  }

  TEST_CASE("determinism: straight, threaded, sharded and resumed bakes give the same bytes") {
    const SmallBake& s = small();
    const BakeConfig config = test_config();
    auto straight = run_bake(s.context, s.checksum, config, BakeOptions{});
    REQUIRE(straight.ok());
    const std::vector<std::byte> reference = save_observations(*straight);
    CHECK(straight->observations.size() == static_cast<size_t>(config.count));
    for (const Observation& o : straight->observations) {
      CHECK(o.candidates.front().candidate == Candidate::kKeepIdling);
      CHECK(o.oracle_damage() <= o.damage_of(Candidate::kKeepIdling));
    }

    BakeOptions threaded;
    threaded.threads = 2;
    CHECK(save_observations(run_bake(s.context, s.checksum, config, threaded).value()) ==
          reference);

    std::vector<ObservationSet> shards;
    for (int i = 0; i < 3; ++i) {
      BakeOptions shard;
      shard.shard = i;
      shard.shard_count = 3;
      shards.push_back(run_bake(s.context, s.checksum, config, shard).value());
    }
    CHECK(save_observations(merge_observations(shards).value()) == reference);

    // Killed mid-bake: the journal holds some whole records and a torn one.
    const auto journal = temp_dir() / "killed.fobs.journal";
    std::vector<std::byte> partial;
    for (size_t i = 0; i < straight->observations.size() / 2; ++i) {
      const auto r = journal_record(straight->observations[i]);
      partial.insert(partial.end(), r.begin(), r.end());
    }
    const auto torn = journal_record(straight->observations.back());
    partial.insert(partial.end(), torn.begin(), torn.begin() + static_cast<long>(torn.size() / 2));
    REQUIRE(write_file_bytes(journal, partial).ok());
    BakeOptions resumed;
    resumed.journal = journal;
    BakeTimings timings;
    auto again = run_bake(s.context, s.checksum, config, resumed, &timings);
    REQUIRE(again.ok());
    CHECK(timings.resumed == static_cast<int64_t>(straight->observations.size() / 2));
    CHECK(save_observations(*again) == reference);

    // And the classifier trained from it is the same bytes every time.
    const TrainingGrid grid = one_point_grid();
    auto a = train_selector(*straight, s.library, s.context.model, grid);
    auto b = train_selector(*again, s.library, s.context.model, grid);
    REQUIRE_OK(a);
    REQUIRE(b.ok());
    CHECK(save_classifier(*a) == save_classifier(*b));
    auto loaded = load_classifier(save_classifier(*a));
    REQUIRE(loaded.ok());
    CHECK(loaded->library_checksum == s.checksum);
    std::filesystem::remove_all(temp_dir());
  }

  TEST_CASE("the progress file: one whole line, the last one the bake's count") {
    // The Godot editor's bake dialog reads this file while the bake runs.
    const SmallBake& s = small();
    BakeConfig config = test_config();
    config.count = 5;
    BakeOptions options;
    options.threads = 2;
    options.progress_file = temp_dir() / "bake.progress";
    REQUIRE_OK(run_bake(s.context, s.checksum, config, options));
    auto text = read_file_bytes(options.progress_file);
    REQUIRE_OK(text);
    CHECK(std::string(reinterpret_cast<const char*>(text->data()), text->size()) == "5 5 baking\n");
    CHECK(!std::filesystem::exists(options.progress_file.string() + ".tmp"));
    // A file that cannot be written is an error before any scenario is baked, naming it.
    const auto blocker = temp_dir() / "not_a_folder";
    REQUIRE(write_file_text(blocker, "x").ok());
    options.progress_file = blocker / "bake.progress";
    auto refused = run_bake(s.context, s.checksum, config, options);
    REQUIRE(!refused.ok());
    CHECK(refused.error().message.find("not_a_folder") != std::string::npos);
    std::filesystem::remove_all(temp_dir());
  }

  TEST_CASE("the classifier carries the response model the bake labelled with") {
    // A config that overrides the scoring: the archive must hold the overrides, and its model
    // must reproduce every damage of the observations it was trained on.
    const SmallBake& s = small();
    BakeConfig config = test_config();
    config.count = 6;
    config.vulnerability.value[static_cast<size_t>(index_of(Segment::kHead))] = 5.0f;
    config.brawn = 0.0;
    auto character = make_bake_character(s.library, s.body, config);
    REQUIRE_OK(character);
    auto context = make_bake_context(**character, config);
    REQUIRE_OK(context);
    auto set = run_bake(*context, s.checksum, config, BakeOptions{});
    REQUIRE_OK(set);
    auto trained = train_selector(*set, s.library, context->model, one_point_grid());
    REQUIRE_OK(trained);
    auto archive = load_classifier(save_classifier(*trained));
    REQUIRE_OK(archive);
    const ResponseModel& m = archive->response_model;
    CHECK(m.vulnerability[Segment::kHead] == 5.0f);
    CHECK(m.damage.brawn == 0.0f);
    CHECK(m.vulnerability.value == config.vulnerability.value);
    CHECK(m.step == context->model.step);
    auto replay = make_what_if_context(s.library, s.body, m);
    REQUIRE_OK(replay);
    for (const Observation& o : set->observations) {
      std::vector<int> candidates;
      for (const CandidateDamage& d : o.candidates) candidates.push_back(d.candidate);
      const Observation again =
          observe_scenario(*replay, bake_scenario(*replay, config, o.index), candidates);
      REQUIRE(again.candidates.size() == o.candidates.size());
      for (size_t i = 0; i < o.candidates.size(); ++i) {
        CHECK(again.candidates[i].damage == o.candidates[i].damage);
      }
    }
    // An invalid model is refused before any training.
    ResponseModel bad = context->model;
    bad.step = 1.0f;
    auto refused = train_selector(*set, s.library, bad, one_point_grid());
    REQUIRE(!refused.ok());
    CHECK(refused.error().message.find("step") != std::string::npos);
  }

  TEST_CASE("observations: a truncated or flipped .fobs is refused") {
    const SmallBake& s = small();
    BakeConfig config = test_config();
    config.count = 2;
    const auto bytes =
        save_observations(run_bake(s.context, s.checksum, config, BakeOptions{}).value());
    REQUIRE(load_observations(bytes).ok());
    for (size_t n = 0; n < bytes.size(); n += 7) {
      CHECK(!load_observations(std::span<const std::byte>(bytes).first(n)).ok());
    }
    for (size_t bit = 0; bit < bytes.size() * 8; bit += 13) {
      std::vector<std::byte> flipped = bytes;
      flipped[bit / 8] ^= std::byte{static_cast<uint8_t>(1u << (bit % 8))};
      CHECK(!load_observations(flipped).ok());
    }
  }

  TEST_CASE("flinch-eval --verify: held-out throws played in the game at several budgets") {
    const SmallBake& s = small();
    BakeConfig config = test_config();
    auto training = run_bake(s.context, s.checksum, config, BakeOptions{}).value();
    config.seed = 101;
    auto heldout = run_bake(s.context, s.checksum, config, BakeOptions{}).value();
    auto archive = train_selector(training, s.library, s.context.model, one_point_grid()).value();
    const Classifier classifier = Classifier::build(archive.def).value();
    VerifiedPlayOptions options;
    options.budgets_us = {0.0f, 4000.0f};
    options.threads = 2;
    auto played = play_verified(s.context, classifier, config, heldout, options);
    REQUIRE_OK(played);
    REQUIRE(played->rows.size() == 2);
    CHECK(played->scenarios == static_cast<int>(heldout.observations.size()));
    const VerifiedPlayRow& off = played->rows[0];
    const VerifiedPlayRow& on = played->rows[1];
    CHECK(off.switched == 0);
    CHECK(off.cpu_per_threat_p95_us == 0.0);
    CHECK(on.cpu_per_threat_p95_us > 0.0);
    CHECK(on.largest_frame_us <= 4000.0 + WhatIfCost::kMaxOverrun * 1e-3);
    CHECK(on.mean_damage <= off.mean_damage + 1e-6);  // verification never chooses worse here
    // The report: a row per budget; the targets checked only where asked for.
    const std::string md = verified_markdown(*played, 8, "## played", true);
    CHECK(md.find("| 4000 us |") != std::string::npos);
    CHECK(md.find("The classifier alone, played: regret") != std::string::npos);
    CHECK(verified_markdown(*played, 8, "## played", false).find("limit") == std::string::npos);
    CHECK(nlohmann::json::parse(verified_json(*played))["rows"].size() == 2);
    // A held-out set from another config is refused.
    BakeConfig other = config;
    other.seed = 7;
    CHECK_FALSE(play_verified(s.context, classifier, other, heldout, options).ok());
    // The plot of the rows.
    std::vector<RegretPoint> points;
    for (const VerifiedPlayRow& r : played->rows) {
      points.push_back(
          {"b", r.cpu_per_threat_p50_us * 1e-3, r.cpu_per_threat_p95_us * 1e-3, r.regret_share});
    }
    const auto png = temp_dir() / "verified_regret.png";
    REQUIRE_OK(render_regret_plot(points, 0.1, "test", png));
    CHECK(std::filesystem::file_size(png) > 1000);
    points[0].regret_share = std::nan("");
    CHECK_FALSE(render_regret_plot(points, 0.1, "test", png).ok());
    std::filesystem::remove_all(temp_dir());
  }

  TEST_CASE("flinch-eval: throws outside the training ranges, read as the nearest trained ones") {
    const SmallBake& s = small();
    BakeConfig config = test_config();
    auto training = run_bake(s.context, s.checksum, config, BakeOptions{}).value();
    config.seed = 102;
    config.distance_m = {12.0, 20.0};  // the training throws from 2-6 m at 5-20 m/s
    config.speed_m_s = {30.0, 50.0};
    auto outside = run_bake(s.context, s.checksum, config, BakeOptions{}).value();
    auto archive = train_selector(training, s.library, s.context.model, one_point_grid()).value();
    EvalOptions options;
    options.timing_repeats = 1;
    auto e = evaluate(s.library, s.checksum, archive, training, outside, options);
    REQUIRE_OK(e);
    CHECK(e->outside_training == e->heldout);
    REQUIRE(e->selectors.back().name == "svm_unprojected");
    // "svm" is the runtime's choice: the classifier on the projected features.
    const Classifier classifier = Classifier::build(archive.def).value();
    ClassifierScratch scratch = classifier.make_scratch();
    for (size_t i = 0; i < outside.observations.size(); ++i) {
      std::array<double, kFeatureCount> f = outside.observations[i].features;
      CHECK(project_into_training(f, archive.def.scaling));
      CHECK(e->selectors[1].choices[i] == classifier.predict(f, scratch));
      CHECK(e->selectors.back().choices[i] ==
            classifier.predict(outside.observations[i].features, scratch));
    }
    const std::string md = outside_training_markdown(*e, "from 12-20 m");
    CHECK(md.find("## Throws outside the training ranges") != std::string::npos);
    CHECK(md.find("| svm_unprojected |") != std::string::npos);
    CHECK(nlohmann::json::parse(evaluation_json(*e))["outside_training"] == e->heldout);
  }

  TEST_CASE("flinch-eval: the oracle, the baselines, per region, against libsvm, and the plot") {
    const SmallBake& s = small();
    BakeConfig config = test_config();
    auto training = run_bake(s.context, s.checksum, config, BakeOptions{}).value();
    config.seed = 100;  // held out: another seed
    config.count = std::max<int64_t>(config.count / 2, 3);
    auto heldout = run_bake(s.context, s.checksum, config, BakeOptions{}).value();
    const TrainingGrid grid = one_point_grid();
    auto classifier = train_selector(training, s.library, s.context.model, grid).value();
    EvalOptions options;
    options.timing_repeats = 1;
    auto e = evaluate(s.library, s.checksum, classifier, training, heldout, options);
    REQUIRE_OK(e);
    CHECK(e->heldout == static_cast<int>(heldout.observations.size()));
    CHECK(e->libsvm_identical == e->heldout);
    const std::vector<std::string> names = {"oracle", "svm",   "keep_idling",          "random",
                                            "knn_1",  "knn_5", "region_direction_rule"};
    // Held-out throws outside twelve training throws' ranges are also scored unprojected.
    const size_t unprojected = e->outside_training > 0 ? 1 : 0;
    const size_t base = names.size() + unprojected;  // the selectors every evaluation has
    REQUIRE(e->selectors.size() == base);
    for (size_t i = 0; i < names.size(); ++i) {
      const SelectorScore& sel = e->selectors[i];
      CHECK(sel.name == names[i]);
      CHECK(sel.regret >= -1e-9);  // nothing beats the oracle
      CHECK(sel.damages.size() == heldout.observations.size());
      int counted = 0;
      for (const RegionScore& r : sel.regions) counted += r.count;
      CHECK(counted == e->heldout);
    }
    CHECK(e->selectors[0].regret == doctest::Approx(0.0));
    CHECK(e->selectors[0].top1 == 1.0);
    CHECK(e->selectors[2].reduction_vs_idle == doctest::Approx(0.0));
    CHECK(e->selectors[2].mean_damage == doctest::Approx(e->idle_damage));
    const std::string md = evaluation_markdown(*e);
    CHECK(md.find("| knn_5 |") != std::string::npos);
    CHECK(md.find("per recognised target region") != std::string::npos);
    auto json = nlohmann::json::parse(evaluation_json(*e));
    CHECK(json["selectors"].size() == base);
    CHECK(json["selectors"][1]["regions"].contains("legs"));
    // Shortlists: a longer one holds the shorter, so it finds the oracle no less often and its
    // best is no worse.
    REQUIRE(e->shortlists.size() == 12);
    for (size_t i = 0; i < e->shortlists.size(); ++i) {
      const ShortlistScore& sl = e->shortlists[i];
      CHECK(sl.regret_share >= -1e-9);
      if (i % 4 == 0) continue;
      CHECK(sl.ranking == e->shortlists[i - 1].ranking);
      CHECK(sl.k > e->shortlists[i - 1].k);
      CHECK(sl.oracle_in_top_k >= e->shortlists[i - 1].oracle_in_top_k);
      CHECK(sl.regret_share <= e->shortlists[i - 1].regret_share + 1e-9);
    }
    CHECK(md.find("| svm_votes | 8 |") != std::string::npos);
    CHECK(json["shortlists"].size() == 12);

    std::vector<DamageSeries> series;
    for (const SelectorScore& sel : e->selectors) series.push_back({sel.name, sel.damages});
    const auto png = temp_dir() / "damage.png";
    REQUIRE(render_damage_plot(series, "test", png).ok());
    CHECK(std::filesystem::file_size(png) > 1000);
    std::filesystem::remove_all(temp_dir());

    // A sized held-out set also scores the SVM reading other units; at size 1 they are its own.
    options.size_scale = 0.6f;
    auto sized = evaluate(s.library, s.checksum, classifier, training, heldout, options);
    REQUIRE_OK(sized);
    REQUIRE(sized->selectors.size() == base + 3);
    CHECK(sized->selectors[base].name == "svm_features_in_metres");
    CHECK(sized->selectors[base + 2].name == "svm_velocities_by_size");
    for (size_t i = base; i < sized->selectors.size(); ++i) {
      CHECK(sized->selectors[i].regret >= -1e-9);
    }
    options.size_scale = 1.0f;

    // Another kind's classifier is scored on the same throws and compared choice by choice: a
    // classifier against itself chooses the same everywhere; one with every decision value 0
    // (each one-vs-one vote goes to the same side) chooses one class for every throw, and differs
    // from this one at least wherever this one plays another action.
    options.other_kind = &classifier;
    auto same = evaluate(s.library, s.checksum, classifier, training, heldout, options);
    REQUIRE_OK(same);
    REQUIRE(same->other_kind.has_value());
    CHECK(same->other_kind->differ == 0);
    REQUIRE(same->selectors.size() == base + 1);
    CHECK(same->selectors.back().name ==
          "svm_of_" + classifier.response_model.vulnerability.threat_type);
    CHECK(same->selectors.back().mean_damage == doctest::Approx(same->selectors[1].mean_damage));
    ClassifierArchive constant = classifier;
    constant.response_model.vulnerability.threat_type = "constant";
    std::fill(constant.def.coefficients.begin(), constant.def.coefficients.end(), 0.0);
    std::fill(constant.def.rho.begin(), constant.def.rho.end(), 0.0);
    options.other_kind = &constant;
    auto against = evaluate(s.library, s.checksum, classifier, training, heldout, options);
    REQUIRE_OK(against);
    const KindComparison& k = *against->other_kind;
    CHECK(k.kind == "constant");
    const KindComparison::ActionCounts* only = nullptr;
    int own_total = 0;
    for (const KindComparison::ActionCounts& a : k.actions) {
      if (a.other == e->heldout) only = &a;
      own_total += a.own;
    }
    CHECK(own_total == e->heldout);
    REQUIRE(only != nullptr);
    CHECK(k.differ >= e->heldout - only->own);
    CHECK(evaluation_markdown(*against).find("The classifier of kind 'constant'") !=
          std::string::npos);
    CHECK(nlohmann::json::parse(evaluation_json(*against))["other_kind"]["kind"] == "constant");
    options.other_kind = nullptr;

    // Observations from another library are refused.
    ObservationSet foreign = heldout;
    foreign.library_checksum ^= 1;
    auto refused = evaluate(s.library, s.checksum, classifier, training, foreign, options);
    REQUIRE(!refused.ok());
    CHECK(refused.error().message.find("checksum") != std::string::npos);
  }

  TEST_CASE("noise floor: an unshifted throw is the bake's, and a shift is re-simulated") {
    const SmallBake& s = small();
    BakeConfig config = test_config();
    config.seed = 100;
    config.count = 3;
    auto heldout = run_bake(s.context, s.checksum, config, BakeOptions{}).value();

    // The study and the bake share one observation: the same scenario, the same damages.
    for (const Observation& o : heldout.observations) {
      std::vector<int> candidates;
      for (const CandidateDamage& d : o.candidates) candidates.push_back(d.candidate);
      const Observation again =
          observe_scenario(s.context, bake_scenario(s.context, config, o.index), candidates);
      REQUIRE(again.candidates.size() == o.candidates.size());
      for (size_t k = 0; k < o.candidates.size(); ++k) {
        CHECK(again.candidates[k].damage == o.candidates[k].damage);
      }
      CHECK(again.label == o.label);
    }

    NoiseFloorOptions options;
    options.samples = 2;
    options.radii_m = {0.0, 0.05};
    auto floor = measure_noise_floor(s.context, config, heldout, options);
    REQUIRE_OK(floor);
    CHECK(floor->scenarios == 3);
    int64_t candidates = 0;
    for (const Observation& o : heldout.observations) candidates += std::ssize(o.candidates);
    CHECK(floor->what_ifs == candidates * (2 * 2 + 1));  // and each throw once unshifted
    REQUIRE(floor->rows.size() == 2);
    // No shift: every shifted throw is the held-out one, so nothing is lost.
    CHECK(floor->rows[0].neighbour_regret_share == 0.0);
    CHECK(floor->rows[0].neighbour_same_choice == 1.0);
    CHECK(floor->rows[0].locally_best_regret_share == 0.0);
    for (const NoiseFloorRow& row : floor->rows) {
      CHECK(row.neighbour_regret_share >= 0.0);
      CHECK(row.locally_best_regret_share >= 0.0);
    }

    // Threads do not change the result.
    options.threads = 2;
    auto threaded = measure_noise_floor(s.context, config, heldout, options);
    REQUIRE_OK(threaded);
    CHECK(threaded->rows[1].neighbour_regret_share == floor->rows[1].neighbour_regret_share);
    CHECK(threaded->rows[1].neighbour_same_choice == floor->rows[1].neighbour_same_choice);
    CHECK(threaded->rows[1].locally_best_regret_share == floor->rows[1].locally_best_regret_share);
    const std::string md = noise_floor_markdown(*floor);
    CHECK(md.find("| 50 mm |") != std::string::npos);

    // A shift really moves the ball: half a metre away the damages are not the held-out ones.
    NoiseFloorOptions far = options;
    far.threads = 1;
    far.radii_m = {0.5};
    auto moved = measure_noise_floor(s.context, config, heldout, far);
    REQUIRE_OK(moved);
    MESSAGE("0.5 m: neighbour regret " << moved->rows[0].neighbour_regret_share << ", same choice "
                                       << moved->rows[0].neighbour_same_choice);
    CHECK(moved->rows[0].neighbour_same_choice < 1.0);

    // The held-out set must come from this config.
    BakeConfig other = config;
    other.seed = 101;
    auto refused = measure_noise_floor(s.context, other, heldout, options);
    REQUIRE(!refused.ok());
    CHECK(refused.error().message.find("seed") != std::string::npos);
    // A held-out set whose damages this config and library do not give is refused.
    ObservationSet tampered = heldout;
    tampered.observations.back().candidates.back().damage += 0.25f;
    auto mismatch = measure_noise_floor(s.context, config, tampered, options);
    REQUIRE(!mismatch.ok());
    CHECK(mismatch.error().message.find("another config or library") != std::string::npos);
    options.radii_m = {-0.01};
    CHECK(!measure_noise_floor(s.context, config, heldout, options).ok());
  }

  TEST_CASE("noise floor: the training spacing counts only throws that come the same way") {
    const auto throw_at = [](Vec3 contact, Vec3 velocity) {
      Observation o;
      for (size_t i = 0; i < 3; ++i) {
        o.features[feature_at::kVelocity + i] = velocity[static_cast<int>(i)];
        o.features[feature_at::kContact + i] = contact[static_cast<int>(i)];
      }
      o.features[feature_at::kSpeed] = velocity.norm();
      return o;
    };
    ObservationSet heldout, training;
    heldout.observations = {throw_at({0.05f, 1.0f, 0.0f}, {0.0f, 0.0f, -10.0f})};
    // Where the held-out throw meets the body, but from behind; and 5 cm off, the same way.
    training.observations = {throw_at({0.05f, 1.0f, 0.0f}, {0.0f, 0.0f, 10.0f}),
                             throw_at({0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, -10.5f})};
    const TrainingSpacing spacing = measure_training_spacing(training, heldout, 1);
    CHECK(spacing.any_median_m == doctest::Approx(0.0));
    CHECK(spacing.comparable_median_m == doctest::Approx(0.05));
    // Mirror images count: the mirror of a throw 5 cm to the other side meets it exactly.
    training.observations = {throw_at({-0.05f, 1.0f, 0.0f}, {0.0f, 0.0f, -10.0f})};
    CHECK(measure_training_spacing(training, heldout, 1).comparable_median_m ==
          doctest::Approx(0.0));
  }
}

}  // namespace flinch::tools
#endif
