// SPDX-License-Identifier: MIT
// The interpolation synthesis (issue 4) over the whole default library: every clip from the idle
// at 8 phases and from a captured non-idle stance, into the example and back to the idle, held to
// the foot, ground and continuity limits; the naive blend measured beside it; determinism;
// retiming; bad input. The foot, ground and continuity measures are the editor tools' offline
// metrics (editor_tools/lib/quality), so the whole-library check is built with the tools only.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "runtime/anim/leg_ik.h"
#include "runtime/io/library_archive.h"
#include "runtime/synthesis/transition.h"
#include "support/default_library.h"
#if FLINCH_HAVE_TOOLS
#include "editor_tools/lib/import/start_state.h"
#include "editor_tools/lib/quality/transition_metrics.h"
#include "tests/support/require_ok.h"
#endif

namespace flinch {
namespace {

#if FLINCH_HAVE_TOOLS
using tools::measure_transition;
using tools::model_frames;
using tools::ModelFrames;
using tools::sole_model_for;
using tools::SoleModel;
using tools::TransitionQuality;
using tools::velocity_jump;
#endif

constexpr float kFps = 60.0f;
constexpr float kDt = 1.0f / kFps;

// Acceptance limits (issue 4).
constexpr float kMaxSupportSkate = 0.002f;
constexpr float kMaxOtherSkate = 0.01f;
constexpr float kMaxPenetration = 0.005f;
// A boundary frame may change joint velocity by at most this factor times the largest change the
// two motions being joined have on their own (played at the same speed), plus 5 cm/s: a seam no
// rougher than the motion on either side of it does not show, and 5 cm/s from one 60 Hz frame to
// the next is a 0.8 mm departure from the joint's path, well under what an observer sees. The
// quintic ease has zero slope and zero curvature at both ends, so a correct blend adds nothing
// at its boundaries; the floor covers boundaries that fall between two frames.
constexpr float kJumpFactor = 1.5f;
constexpr float kJumpFloor = 0.05f;

struct Fixture {
  Library library;
  BodyModel body;
  std::optional<Clip> guard;  // the captured non-idle start
#if FLINCH_HAVE_TOOLS
  SoleModel sole = {};  // set below, from the library's skeleton
#endif

  const Clip& idle() const { return library.clip(library.idle_index()); }
  SynthesisRig rig() const { return {&library.skeleton(), &body}; }
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Library lib = testing::load_default_library();
    BodyModel body = BodyModel::build(lib.skeleton()).value();
    Fixture out{std::move(lib), body, std::nullopt};
#if FLINCH_HAVE_TOOLS
    out.sole = sole_model_for(out.library.skeleton());
    auto raw = tools::import_start_state(
        std::filesystem::path(FLINCH_TEST_DATA_DIR) / "mocap/pab_idle_crossarms.fbx",
        out.library.skeleton(), "crossarms");
    REQUIRE_OK(raw);
    auto clip = Clip::build(*raw, out.library.skeleton().joint_count());
    REQUIRE_OK(clip);
    out.guard.emplace(std::move(clip).value());
#endif
    return out;
  }();
  return f;
}

#if FLINCH_HAVE_TOOLS
// The output of one transition, sampled at 60 Hz from one frame before its start (the source
// alone) to `until`, as model frames.
struct Run {
  ModelFrames frames;
  std::vector<Pose> poses;
  std::vector<int> boundaries;
  int support = 0;
  float time_scale = 1.0f;
  float reference_jump = 0.0f;  // the joined motions' own largest velocity change
};

ModelFrames frames_of(const Skeleton& skeleton, const std::vector<Pose>& poses) {
  return model_frames(skeleton, poses);
}

// Largest per-frame velocity change of a playback alone over [t0, t1] of output time.
float own_jump(const Skeleton& skeleton, const ClipPlayback& p, float t0, float t1) {
  std::vector<Pose> poses;
  Pose pose(skeleton.joint_count());
  for (float t = t0; t <= t1 + 1e-6f; t += kDt) {
    p.clip->sample(p.clip_time(t), pose);
    poses.push_back(pose);
  }
  const ModelFrames f = frames_of(skeleton, poses);
  float worst = 0.0f;
  for (size_t i = 1; i + 1 < f.size(); ++i) worst = std::max(worst, velocity_jump(f, i, kDt));
  return worst;
}

Run run_transition(const Fixture& fx, const ClipPlayback& from, const Clip& example,
                   const TransitionTiming& timing, float until) {
  const Skeleton& skeleton = fx.library.skeleton();
  SynthesisScratch scratch(skeleton.joint_count());
  auto tr = Transition::plan(fx.rig(), from, example, 0.0f, timing, scratch);
  REQUIRE_OK(tr);
  Run run;
  run.support = tr->support().side;
  run.time_scale = tr->time_scale();
  Pose pose(skeleton.joint_count());
  from.clip->sample(from.clip_time(-kDt), pose);  // the frame before: the source alone
  pose.root_translation = from.placement.apply(pose.root_translation);
  pose.rotations[0] = (from.placement.rotation * pose.rotations[0]).normalized();
  run.poses.push_back(pose);
  const int frames = static_cast<int>(std::ceil(until * kFps)) + 1;
  for (int f = 0; f < frames; ++f) {
    tr->evaluate(static_cast<float>(f) * kDt, scratch, pose);
    run.poses.push_back(pose);
  }
  auto frame_at = [](float t) { return static_cast<int>(std::lround(t * kFps)) + 1; };
  // The start and the end of the transition; the blend start in between is interior (the weight
  // shift flows into the blend), so it counts with the motion's own roughness.
  run.boundaries = {1, frame_at(tr->blend_end())};
  run.frames = frames_of(skeleton, run.poses);
  run.reference_jump = std::max(own_jump(skeleton, from, -kDt, tr->blend_end()),
                                own_jump(skeleton, tr->example_playback_at(tr->blend_start()), 0.0f,
                                         tr->blend_end() - tr->blend_start() + kDt));
  return run;
}

// Which joint jumps most at frame f, with its velocities before and after (diagnostics).
std::string worst_joint(const ModelFrames& frames, int f) {
  if (f < 1 || static_cast<size_t>(f) + 1 >= frames.size()) return "-";
  const size_t i = static_cast<size_t>(f);
  size_t worst = 0;
  float jump = -1.0f;
  for (size_t j = 0; j < frames[i].size(); ++j) {
    const Vec3 a = frames[i + 1][j].translation - frames[i][j].translation;
    const Vec3 b = frames[i][j].translation - frames[i - 1][j].translation;
    if ((a - b).norm() > jump) jump = (a - b).norm(), worst = j;
  }
  const Vec3 before = (frames[i][worst].translation - frames[i - 1][worst].translation) / kDt;
  const Vec3 after = (frames[i + 1][worst].translation - frames[i][worst].translation) / kDt;
  std::ostringstream out;
  out << role_name(static_cast<Role>(worst)) << " v before (" << before.transpose() << ") after ("
      << after.transpose() << ")";
  return out.str();
}

struct Tally {
  double support_skate = 0, other_skate = 0, penetration = 0, com_outside = 0;
  float worst_support = 0, worst_other = 0, worst_penetration = 0;
  int runs = 0;
  void add(const TransitionQuality& q) {
    support_skate += q.support_skate_m;
    other_skate += q.other_skate_m;
    penetration += q.penetration_m;
    com_outside += q.com_outside_m;
    worst_support = std::max(worst_support, q.support_skate_m);
    worst_other = std::max(worst_other, q.other_skate_m);
    worst_penetration = std::max(worst_penetration, q.penetration_m);
    ++runs;
  }
  double foot_error() const { return support_skate + other_skate + penetration; }
};

TransitionQuality check_run(const Fixture& fx, const Run& run, const std::string& what) {
  // Feet and ground on the transition's own output; continuity with the frame before included.
  const ModelFrames output(run.frames.begin() + 1, run.frames.end());
  TransitionQuality q = measure_transition(fx.body, fx.sole, output, kDt, run.support, {});
  const TransitionQuality seams =
      measure_transition(fx.body, fx.sole, run.frames, kDt, run.support, run.boundaries);
  q.worst_boundary_jump_m_s = seams.worst_boundary_jump_m_s;
  q.worst_boundary_frame = seams.worst_boundary_frame;
  CAPTURE(what);
  CHECK(q.support_skate_m <= kMaxSupportSkate);
  CHECK(q.other_skate_m <= kMaxOtherSkate);
  CHECK(q.penetration_m <= kMaxPenetration);
  CAPTURE(q.worst_boundary_frame);
  CAPTURE(worst_joint(run.frames, q.worst_boundary_frame));
  CAPTURE(run.reference_jump);
  CHECK(q.worst_boundary_jump_m_s <= kJumpFactor * run.reference_jump + kJumpFloor);
  return q;
}

// The naive blend of the same pair, over the same window.
TransitionQuality naive_run(const Fixture& fx, const ClipPlayback& from, const Clip& example,
                            const TransitionTiming& timing, float until, int support) {
  const Skeleton& skeleton = fx.library.skeleton();
  SynthesisScratch scratch(skeleton.joint_count());
  std::vector<Pose> poses;
  Pose pose(skeleton.joint_count());
  // The naive blend starts right away; give it the same total time (no balance phase).
  for (float t = 0.0f; t <= until + 1e-6f; t += kDt) {
    naive_blend(fx.rig(), from, example, 0.0f, timing, t, scratch, pose);
    poses.push_back(pose);
  }
  const int none[] = {0};
  return measure_transition(fx.body, fx.sole, frames_of(skeleton, poses), kDt, support, none);
}

std::vector<ClipPlayback> start_states(const Fixture& fx) {
  std::vector<ClipPlayback> starts;
  for (int phase = 0; phase < 8; ++phase) {
    starts.push_back({&fx.idle(), fx.idle().duration() * static_cast<float>(phase) / 8.0f, 1.0f,
                      Transform::identity()});
  }
  if (fx.guard) {
    // A different actor's captured stance, placed off the origin and turned, as a character
    // standing somewhere in a level would be.
    const Quat turn(Eigen::AngleAxisf(0.6f, Vec3::UnitY()));
    starts.push_back({&*fx.guard, 2.0f, 1.0f, Transform{turn, Vec3(1.5f, 0.0f, -2.0f)}});
  }
  return starts;
}
#endif  // FLINCH_HAVE_TOOLS

}  // namespace

TEST_SUITE("synthesis") {
#if FLINCH_HAVE_TOOLS
  TEST_CASE("every clip from every start state and back to the idle: feet, ground, continuity") {
    const Fixture& fx = fixture();
    const TransitionTiming timing;
    Tally ours, naive, back;
    for (const ClipPlayback& from : start_states(fx)) {
      for (const Clip& example : fx.library.clips()) {
        if (example.tags().is_idle) continue;
        const std::string what = std::string(example.name()) + " from " +
                                 std::string(from.clip->name()) + " at " +
                                 std::to_string(from.start_time) + " s";
        const float window = timing.balance_time + timing.blend_time + 0.25f;
        const Run run = run_transition(fx, from, example, timing, window);
        ours.add(check_run(fx, run, what));
        naive.add(naive_run(fx, from, example, timing, window, run.support));
      }
    }
    // Back to the idle from the end of every example (started from the idle at phase 0).
    const ClipPlayback idle0{&fx.idle(), 0.0f, 1.0f, Transform::identity()};
    for (const Clip& example : fx.library.clips()) {
      if (example.tags().is_idle) continue;
      SynthesisScratch scratch(fx.library.skeleton().joint_count());
      auto into = Transition::plan(fx.rig(), idle0, example, 0.0f, timing, scratch);
      REQUIRE(into.ok());
      const ClipPlayback ending = into->example_playback_at(into->end_time());
      const Run run = run_transition(fx, ending, fx.idle(), timing,
                                     timing.balance_time + timing.blend_time + 0.25f);
      back.add(check_run(fx, run, std::string(example.name()) + " back to the idle"));
    }
    MESSAGE("transitions: " << ours.runs << " into examples, " << back.runs << " back to idle");
    MESSAGE("mean support skate ours " << 1000.0 * ours.support_skate / ours.runs << " mm, naive "
                                       << 1000.0 * naive.support_skate / naive.runs << " mm");
    MESSAGE("mean other-foot skate ours " << 1000.0 * ours.other_skate / ours.runs << " mm, naive "
                                          << 1000.0 * naive.other_skate / naive.runs << " mm");
    MESSAGE("mean penetration ours " << 1000.0 * ours.penetration / ours.runs << " mm, naive "
                                     << 1000.0 * naive.penetration / naive.runs << " mm");
    MESSAGE("worst: support " << 1000.0 * ours.worst_support << " mm, other "
                              << 1000.0 * ours.worst_other << " mm, penetration "
                              << 1000.0 * ours.worst_penetration << " mm; naive worst support "
                              << 1000.0 * naive.worst_support << " mm");
    // The balance step must win: the naive blend's foot errors are a multiple of ours.
    CHECK(naive.foot_error() > 2.0 * ours.foot_error());
  }

  TEST_CASE("stances from untidy mocap (no role map) start every third clip within the limits") {
    // The three edited CMU takes of tests/data/mocap/SOURCES.md, whose names follow no one
    // convention (toes "LeftToes"; Daz names without toes; Blender names without hands or toes,
    // translation channels on every joint): each standing stance is a start state.
    const Fixture& fx = fixture();
    const TransitionTiming timing;
    const float window = timing.balance_time + timing.blend_time + 0.25f;
    Tally tally;
    for (const char* file :
         {"mocap/cmu_131_03_stand_lefttoes.bvh", "mocap/cmu_131_01_stand_daz_endsites.bvh",
          "mocap/cmu_131_01_stand_blender.bvh"}) {
      auto raw = tools::import_start_state(std::filesystem::path(FLINCH_TEST_DATA_DIR) / file,
                                           fx.library.skeleton(), file);
      REQUIRE_OK(raw);
      auto stance = Clip::build(*raw, fx.library.skeleton().joint_count());
      REQUIRE_OK(stance);
      // 0.8 s in: the takes' own stances are quiet there (earlier, CMU 131's stand is still
      // settling, and the unedited files miss the limits there by the same amounts).
      const ClipPlayback from{&*stance, 0.8f, 1.0f, Transform::identity()};
      for (size_t c = 0; c < fx.library.clips().size(); c += 3) {
        const Clip& example = fx.library.clips()[c];
        if (example.tags().is_idle) continue;
        const Run run = run_transition(fx, from, example, timing, window);
        tally.add(check_run(fx, run, std::string(example.name()) + " from " + file));
      }
    }
    MESSAGE(tally.runs << " transitions from untidy stances: worst support skate "
                       << 1000.0 * tally.worst_support << " mm, other foot "
                       << 1000.0 * tally.worst_other << " mm, penetration "
                       << 1000.0 * tally.worst_penetration << " mm");
    CHECK(tally.runs > 100);
  }
#endif  // FLINCH_HAVE_TOOLS

  TEST_CASE("a scratch's balance solver gives what a fresh one gives, whatever it solved before") {
    // The L-BFGS solver lives in the scratch so that a balance allocates nothing; its earlier
    // solves must leave no trace in the next one, or a game's choices would depend on history
    // that the bake never had.
    const Fixture& fx = fixture();
    const ClipPlayback from{&fx.idle(), 1.3f, 1.0f, Transform::identity()};
    const TransitionTiming timing;
    auto plan_pose = [&](SynthesisScratch& scratch, const Clip& example) {
      auto tr = Transition::plan(fx.rig(), from, example, 0.0f, timing, scratch);
      REQUIRE(tr.ok());
      Pose pose(fx.library.skeleton().joint_count());
      tr->evaluate(timing.balance_time, scratch, pose);
      return pose;
    };
    SynthesisScratch used(fx.library.skeleton().joint_count());
    for (int c = 0; c < 10; ++c) plan_pose(used, fx.library.clip(c * 7 % fx.library.clip_count()));
    for (int c = 1; c < fx.library.clip_count(); c += 11) {
      SynthesisScratch fresh(fx.library.skeleton().joint_count());
      const Pose a = plan_pose(used, fx.library.clip(c));
      const Pose b = plan_pose(fresh, fx.library.clip(c));
      CHECK(a.root_translation == b.root_translation);
      for (size_t j = 0; j < a.rotations.size(); ++j) {
        CHECK(a.rotations[j].coeffs() == b.rotations[j].coeffs());
      }
    }
  }

  TEST_CASE("the same inputs give a bit-identical pose stream, also from two threads") {
    const Fixture& fx = fixture();
    const Clip& example = fx.library.clip(5);
    const ClipPlayback from{&fx.idle(), 3.1f, 1.0f, Transform::identity()};
    auto stream = [&] {
      SynthesisScratch scratch(fx.library.skeleton().joint_count());
      TransitionTiming timing;
      timing.apex_at = 0.5f;
      auto tr = Transition::plan(fx.rig(), from, example, 0.0f, timing, scratch);
      REQUIRE(tr.ok());
      std::vector<float> out;
      Pose pose(fx.library.skeleton().joint_count());
      for (int f = 0; f < 90; ++f) {
        tr->evaluate(static_cast<float>(f) * kDt, scratch, pose);
        out.insert(out.end(), pose.root_translation.data(), pose.root_translation.data() + 3);
        for (const Quat& q : pose.rotations)
          out.insert(out.end(), q.coeffs().data(), q.coeffs().data() + 4);
      }
      return out;
    };
    const std::vector<float> a = stream();
    const std::vector<float> b = stream();
    std::vector<float> c, d;
    std::thread t1([&] { c = stream(); });
    std::thread t2([&] { d = stream(); });
    t1.join();
    t2.join();
    REQUIRE(a.size() == b.size());
    CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    CHECK(std::memcmp(a.data(), c.data(), a.size() * sizeof(float)) == 0);
    CHECK(std::memcmp(a.data(), d.data(), a.size() * sizeof(float)) == 0);
  }

  TEST_CASE("retiming puts the apex at the predicted impact, within the bounds") {
    const Fixture& fx = fixture();
    const ClipPlayback from{&fx.idle(), 0.0f, 1.0f, Transform::identity()};
    SynthesisScratch scratch(fx.library.skeleton().joint_count());
    for (const Clip& example : fx.library.clips()) {
      if (example.tags().is_idle || example.tags().apex_time <= 0.0f) continue;
      CAPTURE(std::string(example.name()));
      for (float impact : {0.35f, 0.5f, 0.7f, 2.0f}) {
        TransitionTiming timing;
        timing.apex_at = impact;
        auto tr = Transition::plan(fx.rig(), from, example, 0.0f, timing, scratch);
        REQUIRE(tr.ok());
        CHECK(tr->time_scale() >= timing.min_time_scale - 1e-6f);
        CHECK(tr->time_scale() <= timing.max_time_scale + 1e-6f);
        const bool clamped = tr->time_scale() <= timing.min_time_scale + 1e-6f ||
                             tr->time_scale() >= timing.max_time_scale - 1e-6f;
        if (!clamped) CHECK(tr->apex_time() == doctest::Approx(impact).epsilon(1e-4));
      }
      TransitionTiming natural;
      auto tr = Transition::plan(fx.rig(), from, example, 0.0f, natural, scratch);
      REQUIRE(tr.ok());
      CHECK(tr->time_scale() == 1.0f);
    }
  }

  TEST_CASE("the support foot is the one the example stands on") {
    const Fixture& fx = fixture();
    for (const Clip& example : fx.library.clips()) {
      if (example.tags().is_idle) continue;
      const SupportChoice c = choose_support_foot(fx.rig(), example);
      CAPTURE(std::string(example.name()));
      CHECK((c.side == kLeftLeg || c.side == kRightLeg));
      CHECK(c.weight_fraction >= 0.0f);
      CHECK(c.weight_fraction <= 1.0f);
      if (!c.lifts_other) CHECK(c.weight_fraction >= 0.5f);
    }
    // A leg lift of the left foot stands on the right one, and its mirror on the left.
    const auto find = [&](std::string_view name) -> const Clip& {
      for (const Clip& c : fx.library.clips()) {
        if (c.name() == name) return c;
      }
      FAIL("no clip " << name);
      return fx.idle();
    };
    CHECK(choose_support_foot(fx.rig(), find("leg_lift_legs_left_mild")).side == kRightLeg);
    CHECK(choose_support_foot(fx.rig(), find("leg_lift_legs_left_mild_mirror")).side == kLeftLeg);
  }

  TEST_CASE("the balance step puts the centre of mass over the support foot") {
    const Fixture& fx = fixture();
    const ClipPlayback from{&fx.idle(), 0.0f, 1.0f, Transform::identity()};
    SynthesisScratch scratch(fx.library.skeleton().joint_count());
    for (const Clip& example : fx.library.clips()) {
      if (example.tags().is_idle) continue;
      auto tr = Transition::plan(fx.rig(), from, example, 0.0f, TransitionTiming{}, scratch);
      REQUIRE(tr.ok());
      CAPTURE(std::string(example.name()));
      CHECK(tr->balance().goal_error_m <= 0.002f);
      // The weight shift is a shift, not a crouch.
      CHECK(std::abs(tr->balance().pelvis_offset.y()) <= 0.03f);
    }
  }

  TEST_CASE("bad timing and mismatched clips are refused with a message") {
    const Fixture& fx = fixture();
    const ClipPlayback from{&fx.idle(), 0.0f, 1.0f, Transform::identity()};
    SynthesisScratch scratch(fx.library.skeleton().joint_count());
    const Clip& example = fx.library.clip(1);
    TransitionTiming nan_timing;
    nan_timing.blend_time = std::numeric_limits<float>::quiet_NaN();
    auto r = Transition::plan(fx.rig(), from, example, 0.0f, nan_timing, scratch);
    REQUIRE(!r.ok());
    CHECK(r.error().message.find("not finite") != std::string::npos);
    TransitionTiming short_blend;
    short_blend.blend_time = 0.0f;
    CHECK(!Transition::plan(fx.rig(), from, example, 0.0f, short_blend, scratch).ok());
    auto late = Transition::plan(fx.rig(), from, example, 99.0f, TransitionTiming{}, scratch);
    REQUIRE(!late.ok());
    CHECK(late.error().message.find(std::string(example.name())) != std::string::npos);
    ClipPlayback nan_from = from;
    nan_from.start_time = std::numeric_limits<float>::infinity();
    CHECK(!Transition::plan(fx.rig(), nan_from, example, 0.0f, TransitionTiming{}, scratch).ok());
    RawClip tiny;
    tiny.name = "two_joints";
    tiny.frame_rate = 30.0f;
    tiny.root_translations = {Vec3::Zero(), Vec3::Zero()};
    tiny.rotations.assign(4, Quat::Identity());
    auto other = Clip::build(tiny, 2);
    REQUIRE(other.ok());
    auto mismatch = Transition::plan(fx.rig(), from, *other, 0.0f, TransitionTiming{}, scratch);
    REQUIRE(!mismatch.ok());
    CHECK(mismatch.error().message.find("two_joints") != std::string::npos);
  }
}

}  // namespace flinch
