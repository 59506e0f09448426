// SPDX-License-Identifier: MIT
// The C ABI's classifiers, worlds, characters, threats and events, driven through libflinch.so
// with the committed default assets: every misuse is an error code and a message naming the
// function and the argument, never a crash; host conventions give the same events and poses.
#include <doctest/doctest.h>
#include <flinch/flinch.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "capi_fixture.h"
#include "runtime/anim/humanoid.h"
#include "runtime/anim/library.h"
#include "runtime/anim/skeleton.h"
#include "runtime/io/archive.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/io/library_archive.h"

using namespace flinch::capi_testing;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// The library's skeleton with an extra root above the pelvis ("Armature", no role and no mapped
// ancestor) and a prop under the right hand ("prop_r", no role: it stands for the hand).
HostSkeleton with_extra_joints(const HostSkeleton& s) {
  HostSkeleton out;
  out.names.push_back("Armature");
  out.parents.push_back(-1);
  flinch_transform identity{};
  identity.rotation[3] = 1.0f;
  out.bind_pose.push_back(identity);
  for (size_t j = 0; j < s.names.size(); ++j) {
    out.names.push_back(s.names[j]);
    out.parents.push_back(s.parents[j] < 0 ? 0 : s.parents[j] + 1);
    out.bind_pose.push_back(s.bind_pose[j]);
  }
  out.names.push_back("prop_r");
  out.parents.push_back(s.find("hand_r") + 1);
  flinch_transform prop = identity;
  prop.translation[1] = -0.05f;
  out.bind_pose.push_back(prop);
  return out;
}

flinch_threat_def ball_def(float x, float y, float z, float vx, float vy, float vz) {
  flinch_threat_def def = flinch_default_threat_def();
  def.position[0] = x;
  def.position[1] = y;
  def.position[2] = z;
  def.velocity[0] = vx;
  def.velocity[1] = vy;
  def.velocity[2] = vz;
  return def;
}

// One shared stage for the tests that only misuse calls on it (loading the default assets and
// preparing the library for characters is the slow part, especially under the sanitizers).
Stage& shared_stage() {
  static std::unique_ptr<Stage> stage = make_stage();
  return *stage;
}

}  // namespace

TEST_SUITE("c_abi_world") {
  // ---- defs -------------------------------------------------------------------------------------

  TEST_CASE("the default defs hold the documented defaults") {
    const flinch_world_def w = flinch_default_world_def();
    CHECK(w.axes == FLINCH_AXES_FLINCH);
    CHECK(w.physics_step == doctest::Approx(1.0f / 240.0f));
    CHECK(w.verify_budget_us == 1000.0f);
    const flinch_character_def c = flinch_default_character_def();
    CHECK(c.library.generation == 0);
    CHECK(c.classifier.generation == 0);
    CHECK(c.joint_count == 0);
    CHECK((c.joint_names == nullptr));
    CHECK((c.role_map == nullptr));
    CHECK(c.recognition_horizon == doctest::Approx(1.6f));
    CHECK(c.reaction_delay == doctest::Approx(0.08f));
    CHECK(c.selection_noise == 0.0f);
    CHECK(c.failure_rate == 0.0f);
    CHECK(c.seed == 1);
    CHECK(c.anticipate == 1);
    const flinch_threat_def t = flinch_default_threat_def();
    CHECK(t.mass == doctest::Approx(0.45f));
    CHECK(t.radius == doctest::Approx(0.11f));
    CHECK(t.restitution == doctest::Approx(0.6f));
  }

  TEST_CASE("uninitialised (zeroed) world, character and threat defs are refused") {
    Stage& s = shared_stage();
    flinch_world_def wdef;
    std::memset(&wdef, 0, sizeof wdef);
    flinch_world world{1, 1, 1};
    CHECK(flinch_world_create(s.ctx, &wdef, &world) == FLINCH_ERROR_UNINITIALIZED_DEF);
    CHECK(world.generation == 0);
    CHECK(contains(s.error(), "flinch_world_create: def was not initialised"));
    CHECK(contains(s.error(), "flinch_default_world_def"));

    flinch_character_def cdef;
    std::memset(&cdef, 0, sizeof cdef);
    flinch_character character{1, 1};
    CHECK(flinch_character_create(s.world, &cdef, &character) == FLINCH_ERROR_UNINITIALIZED_DEF);
    CHECK(character.generation == 0);
    CHECK(contains(s.error(), "flinch_default_character_def"));

    flinch_threat_def tdef;
    std::memset(&tdef, 0, sizeof tdef);
    flinch_threat threat{1, 1};
    CHECK(flinch_threat_spawn(s.world, &tdef, &threat) == FLINCH_ERROR_UNINITIALIZED_DEF);
    CHECK(threat.generation == 0);
    CHECK(contains(s.error(), "flinch_default_threat_def"));
  }

  TEST_CASE("world def fields out of range are refused, naming them") {
    Stage& s = shared_stage();
    flinch_world world{};
    flinch_world_def def = flinch_default_world_def();
    const uint32_t bad_axes = 7;
    std::memcpy(&def.axes, &bad_axes, sizeof bad_axes);
    CHECK(flinch_world_create(s.ctx, &def, &world) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->axes is 7"));
    def = flinch_default_world_def();
    def.physics_step = kNaN;
    CHECK(flinch_world_create(s.ctx, &def, &world) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->physics_step is NaN"));
    def.physics_step = 0.1f;
    CHECK(flinch_world_create(s.ctx, &def, &world) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->physics_step is 0.1 s"));
    def = flinch_default_world_def();
    for (float bad : {-1.0f, kNaN, 1e9f}) {
      def.verify_budget_us = bad;
      CHECK(flinch_world_create(s.ctx, &def, &world) == FLINCH_ERROR_INVALID_ARGUMENT);
      CHECK(contains(s.error(), "def->verify_budget_us"));
    }
    CHECK(world.generation == 0);
  }

  // ---- null pointers and handles ----------------------------------------------------------------

  TEST_CASE("every new function refuses NULL pointers, naming the argument") {
    Stage& s = shared_stage();
    const std::vector<std::byte>& fcls = default_fcls();
    flinch_classifier cls{};
    CHECK(flinch_classifier_load(s.ctx, fcls.data(), fcls.size(), nullptr) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "flinch_classifier_load: out_classifier is NULL"));
    CHECK(flinch_classifier_load(s.ctx, nullptr, 100, &cls) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "bytes is NULL"));
    CHECK(flinch_classifier_load(s.ctx, fcls.data(), 0, &cls) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "size is 0"));

    flinch_world world{};
    const flinch_world_def wdef = flinch_default_world_def();
    CHECK(flinch_world_create(s.ctx, nullptr, &world) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "flinch_world_create: def is NULL"));
    CHECK(flinch_world_create(s.ctx, &wdef, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "out_world is NULL"));
    CHECK(flinch_world_get_time(s.world, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "flinch_world_get_time: out_seconds is NULL"));
    flinch_event event{};
    int32_t has = 0;
    CHECK(flinch_world_poll_event(s.world, nullptr, &has) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "out_event is NULL"));
    CHECK(flinch_world_poll_event(s.world, &event, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "out_has_event is NULL"));

    flinch_character character{};
    flinch_character_def cdef = s.character_def();
    CHECK(flinch_character_create(s.world, nullptr, &character) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "flinch_character_create: def is NULL"));
    CHECK(flinch_character_create(s.world, &cdef, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "out_character is NULL"));
    for (const char* field : {"joint_names", "joint_parents", "bind_pose"}) {
      CAPTURE(field);
      flinch_character_def d = s.character_def();
      if (std::string(field) == "joint_names") d.joint_names = nullptr;
      if (std::string(field) == "joint_parents") d.joint_parents = nullptr;
      if (std::string(field) == "bind_pose") d.bind_pose = nullptr;
      CHECK(flinch_character_create(s.world, &d, &character) == FLINCH_ERROR_NULL_POINTER);
      CHECK(contains(s.error(), (std::string("def->") + field + " is NULL").c_str()));
    }
    std::vector<const char*> names = s.skeleton.name_pointers;
    names[3] = nullptr;
    cdef.joint_names = names.data();
    CHECK(flinch_character_create(s.world, &cdef, &character) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "def->joint_names[3] is NULL"));

    flinch_character_state state{};
    CHECK(flinch_character_get_state(s.world, s.character, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "out_state is NULL"));
    CHECK(flinch_character_get_pose(s.world, s.character, FLINCH_POSE_LOCAL, nullptr, 0, nullptr) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(flinch_character_get_pose(s.world, s.character, FLINCH_POSE_LOCAL, nullptr, 21,
                                    nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "out_joints is NULL but joint_capacity is 21"));
    CHECK(flinch_character_get_placement(s.world, s.character, nullptr) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "out_placement is NULL"));
    const float point[3] = {0.0f, 1.0f, 0.0f};
    CHECK(flinch_character_report_hit(s.world, s.character, 4, nullptr, point) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "flinch_character_report_hit: point is NULL"));
    CHECK(flinch_character_report_hit(s.world, s.character, 4, point, nullptr) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "impulse is NULL"));

    flinch_threat threat{};
    const flinch_threat_def tdef = flinch_default_threat_def();
    CHECK(flinch_threat_spawn(s.world, nullptr, &threat) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "flinch_threat_spawn: def is NULL"));
    CHECK(flinch_threat_spawn(s.world, &tdef, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "out_threat is NULL"));
    REQUIRE(flinch_threat_spawn(s.world, &tdef, &threat) == FLINCH_OK);
    CHECK(flinch_threat_get_state(s.world, threat, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "flinch_threat_get_state: out_state is NULL"));
    CHECK(flinch_threat_destroy(s.world, threat) == FLINCH_OK);

    uint32_t count = 0;
    CHECK(flinch_library_joint_count(s.ctx, s.lib, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(flinch_library_joint_name(s.ctx, s.lib, 0, nullptr, 0, nullptr) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(flinch_library_skeleton(s.ctx, s.lib, FLINCH_AXES_FLINCH, nullptr, nullptr, 0, nullptr) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(flinch_library_skeleton(s.ctx, s.lib, FLINCH_AXES_FLINCH, nullptr, nullptr, 21, &count) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(s.error(), "joint_capacity is 21"));
    (void)state;
  }

  TEST_CASE("null handles are refused by every new function, naming the argument") {
    Stage& s = shared_stage();
    const flinch_library no_lib{};
    const flinch_classifier no_cls{};
    const flinch_threat no_threat{};
    uint32_t count = 0;
    size_t length = 0;
    CHECK(flinch_library_joint_count(s.ctx, no_lib, &count) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "flinch_library_joint_count: library handle"));
    CHECK(contains(s.error(), "is the null handle"));
    CHECK(flinch_library_joint_name(s.ctx, no_lib, 0, nullptr, 0, &length) ==
          FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_library_skeleton(s.ctx, no_lib, FLINCH_AXES_FLINCH, nullptr, nullptr, 0, &count) ==
          FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_classifier_destroy(s.ctx, no_cls) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "flinch_classifier_destroy: classifier handle"));
    CHECK(contains(s.error(), "is the null handle"));
    CHECK(flinch_classifier_check_library(s.ctx, no_cls, s.lib) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_classifier_check_library(s.ctx, s.cls, no_lib) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "library handle"));
    const flinch_threat_def tdef = flinch_default_threat_def();
    flinch_threat_state state{};
    CHECK(flinch_threat_get_state(s.world, no_threat, &state) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_threat_destroy(s.world, no_threat) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "flinch_threat_destroy: threat handle"));
    flinch_character character{};
    flinch_character_def cdef = s.character_def();
    cdef.library = no_lib;
    CHECK(flinch_character_create(s.world, &cdef, &character) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "def->library: library handle"));
    cdef = s.character_def();
    cdef.classifier = no_cls;
    CHECK(flinch_character_create(s.world, &cdef, &character) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "def->classifier: classifier handle"));
    // A null context: nothing to record in, still a clean refusal.
    flinch_classifier cls{};
    flinch_world world{};
    const flinch_world_def wdef = flinch_default_world_def();
    const std::vector<std::byte>& fcls = default_fcls();
    CHECK(flinch_classifier_load(flinch_context{}, fcls.data(), fcls.size(), &cls) ==
          FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_world_create(flinch_context{}, &wdef, &world) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_library_joint_count(flinch_context{}, s.lib, &count) ==
          FLINCH_ERROR_INVALID_HANDLE);
    (void)tdef;
  }

  TEST_CASE("null, stale and made-up world handles are refused by every world function") {
    Stage& s = shared_stage();
    flinch_world stale{};
    const flinch_world_def wdef = flinch_default_world_def();
    REQUIRE(flinch_world_create(s.ctx, &wdef, &stale) == FLINCH_OK);
    REQUIRE(flinch_world_destroy(stale) == FLINCH_OK);
    flinch_world made_up = s.world;
    made_up.index += 7;
    flinch_world wrong_generation = s.world;
    wrong_generation.generation += 1000;
    for (const flinch_world bad : {flinch_world{}, stale, made_up, wrong_generation}) {
      CAPTURE(bad.index);
      CAPTURE(bad.generation);
      flinch_event event{};
      int32_t has = 0;
      float seconds = 0.0f;
      flinch_character character{};
      flinch_threat threat{};
      const flinch_character_def cdef = s.character_def();
      const flinch_threat_def tdef = flinch_default_threat_def();
      CHECK(flinch_world_step(bad, 1.0f / 60.0f) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_world_get_time(bad, &seconds) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_world_poll_event(bad, &event, &has) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_character_create(bad, &cdef, &character) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_threat_spawn(bad, &tdef, &threat) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_world_destroy(bad) == FLINCH_ERROR_INVALID_HANDLE);
    }
    // A world of a live context names why (it has a context to record in).
    CHECK(flinch_world_step(stale, 0.01f) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "flinch_world_step: world: world handle"));
    CHECK(contains(s.error(), "stale"));
    // The shared world still works.
    CHECK(flinch_world_step(s.world, 1.0f / 60.0f) == FLINCH_OK);
  }

  TEST_CASE("null, stale and another world's character handles are refused") {
    Stage& s = shared_stage();
    flinch_world other{};
    const flinch_world_def wdef = flinch_default_world_def();
    REQUIRE(flinch_world_create(s.ctx, &wdef, &other) == FLINCH_OK);
    flinch_character_def cdef = s.character_def();
    flinch_character mine{};
    REQUIRE_MESSAGE(flinch_character_create(other, &cdef, &mine) == FLINCH_OK, s.error());
    flinch_character stale{};
    REQUIRE(flinch_character_create(s.world, &cdef, &stale) == FLINCH_OK);
    REQUIRE(flinch_character_destroy(s.world, stale) == FLINCH_OK);

    for (const flinch_character bad : {flinch_character{}, stale, mine}) {
      CAPTURE(bad.index);
      flinch_character_state state{};
      flinch_transform placement{};
      flinch_transform joints[32];
      uint32_t count = 0;
      const float v[3] = {0.0f, 1.0f, 0.0f};
      CHECK(flinch_character_get_state(s.world, bad, &state) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_character_get_placement(s.world, bad, &placement) ==
            FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_character_get_pose(s.world, bad, FLINCH_POSE_MODEL, joints, 32, &count) ==
            FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_character_report_hit(s.world, bad, 4, v, v) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_character_destroy(s.world, bad) == FLINCH_ERROR_INVALID_HANDLE);
    }
    CHECK(flinch_character_destroy(s.world, mine) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "was not made by this world"));
    CHECK(flinch_character_destroy(s.world, stale) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "stale"));
    CHECK(flinch_character_destroy(s.world, flinch_character{}) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "null handle"));
    CHECK(flinch_world_destroy(other) == FLINCH_OK);
  }

  TEST_CASE("a library or classifier of another context is refused") {
    Stage& s = shared_stage();
    flinch_context other{};
    const flinch_context_def def = flinch_default_context_def();
    REQUIRE(flinch_context_create(&def, &other) == FLINCH_OK);
    const std::vector<std::byte>& fcls = default_fcls();
    flinch_classifier foreign_cls{};
    REQUIRE(flinch_classifier_load(other, fcls.data(), fcls.size(), &foreign_cls) == FLINCH_OK);
    const std::vector<std::byte> small = two_clip_library_archive();
    flinch_library foreign_lib{};
    REQUIRE(flinch_library_load(other, small.data(), small.size(), &foreign_lib) == FLINCH_OK);

    flinch_character character{};
    flinch_character_def cdef = s.character_def();
    cdef.classifier = foreign_cls;
    CHECK(flinch_character_create(s.world, &cdef, &character) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "def->classifier: classifier handle"));
    CHECK(contains(s.error(), "not made by this context"));
    cdef = s.character_def();
    cdef.library = foreign_lib;
    CHECK(flinch_character_create(s.world, &cdef, &character) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "def->library: library handle"));
    CHECK(flinch_classifier_destroy(s.ctx, foreign_cls) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_classifier_check_library(s.ctx, foreign_cls, s.lib) ==
          FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_classifier_check_library(s.ctx, s.cls, foreign_lib) ==
          FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_context_destroy(other) == FLINCH_OK);
    // The other context is gone: its world-less handles do not resolve in the shared one either.
    CHECK(flinch_classifier_destroy(s.ctx, foreign_cls) == FLINCH_ERROR_INVALID_HANDLE);
  }

  TEST_CASE("destroying twice: world, character, threat and classifier") {
    auto s = make_stage();
    const flinch_threat_def tdef = ball_def(0.0f, 1.0f, 3.0f, 0.0f, 0.0f, 0.0f);
    flinch_threat threat{};
    REQUIRE(flinch_threat_spawn(s->world, &tdef, &threat) == FLINCH_OK);
    CHECK(flinch_threat_destroy(s->world, threat) == FLINCH_OK);
    CHECK(flinch_threat_destroy(s->world, threat) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s->error(), "flinch_threat_destroy: threat handle"));
    CHECK(contains(s->error(), "stale"));

    CHECK(flinch_character_destroy(s->world, s->character) == FLINCH_OK);
    CHECK(flinch_character_destroy(s->world, s->character) == FLINCH_ERROR_INVALID_HANDLE);

    CHECK(flinch_classifier_destroy(s->ctx, s->cls) == FLINCH_OK);
    CHECK(flinch_classifier_destroy(s->ctx, s->cls) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s->error(), "flinch_classifier_destroy: classifier handle"));

    CHECK(flinch_world_destroy(s->world) == FLINCH_OK);
    CHECK(flinch_world_destroy(s->world) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s->error(), "flinch_world_destroy"));

    // After the context is gone, world handles record nothing anywhere and still fail cleanly.
    REQUIRE(flinch_context_destroy(s->ctx) == FLINCH_OK);
    CHECK(flinch_world_destroy(s->world) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_threat_destroy(s->world, threat) == FLINCH_ERROR_INVALID_HANDLE);
    s->ctx = flinch_context{};
  }

  TEST_CASE("a stale threat (destroyed, then used) is refused; a fresh one is not confused") {
    Stage& s = shared_stage();
    flinch_threat first{}, second{};
    const flinch_threat_def def = ball_def(0.0f, 1.5f, 6.0f, 0.0f, 0.0f, 1.0f);
    REQUIRE(flinch_threat_spawn(s.world, &def, &first) == FLINCH_OK);
    REQUIRE(flinch_threat_destroy(s.world, first) == FLINCH_OK);
    // The next threat reuses the slot under a new generation.
    REQUIRE(flinch_threat_spawn(s.world, &def, &second) == FLINCH_OK);
    CHECK((first.index & 0xFFFFFFu) == (second.index & 0xFFFFFFu));
    flinch_threat_state state{};
    CHECK(flinch_threat_get_state(s.world, first, &state) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "flinch_threat_get_state: threat handle"));
    CHECK(contains(s.error(), "stale (the threat was destroyed)"));
    CHECK(flinch_threat_destroy(s.world, first) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_threat_get_state(s.world, second, &state) == FLINCH_OK);
    CHECK(state.in_flight == 1);
    CHECK(flinch_threat_get_state(s.world, flinch_threat{}, &state) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(s.error(), "null handle"));
    CHECK(flinch_threat_destroy(s.world, second) == FLINCH_OK);
  }

  // ---- NaN, infinity, ranges --------------------------------------------------------------------

  TEST_CASE("a threat def with NaN or infinite values, or out of range, is refused by field") {
    Stage& s = shared_stage();
    flinch_threat threat{5, 5};
    flinch_threat_def def = ball_def(0.0f, 1.5f, 5.0f, 0.0f, kNaN, -8.0f);
    CHECK(flinch_threat_spawn(s.world, &def, &threat) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(threat.generation == 0);
    CHECK(contains(s.error(), "flinch_threat_spawn: def->velocity[1] is NaN"));
    def = ball_def(0.0f, 1.5f, kInf, 0.0f, 0.0f, -8.0f);
    CHECK(flinch_threat_spawn(s.world, &def, &threat) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->position[2] is +inf"));
    def = ball_def(0.0f, 1.5f, 5.0f, 0.0f, 0.0f, -8.0f);
    def.mass = kNaN;
    CHECK(flinch_threat_spawn(s.world, &def, &threat) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->mass is NaN"));
    def.mass = 50.0f;
    CHECK(flinch_threat_spawn(s.world, &def, &threat) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->mass is 50 kg"));
    def.mass = 0.45f;
    def.restitution = 1.5f;
    CHECK(flinch_threat_spawn(s.world, &def, &threat) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->restitution is 1.5"));
    def.restitution = 0.6f;
    def.radius = -kInf;
    CHECK(flinch_threat_spawn(s.world, &def, &threat) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->radius is -inf"));
  }

  TEST_CASE("a threat radius is in host units: 0.11 is refused in centimetres, 11 is accepted") {
    auto s = make_stage({FLINCH_AXES_UNREAL, Vec3f::Zero(), 0.0f, false, {}, {}, {}});
    flinch_threat_def def = ball_def(500.0f, 0.0f, 150.0f, -800.0f, 0.0f, 0.0f);
    flinch_threat threat{};
    CHECK(flinch_threat_spawn(s->world, &def, &threat) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK_MESSAGE(contains(s->error(), "def->radius is 0.11 host units (0.0011 m)"), s->error());
    CHECK(contains(s->error(), "[1, 50] host units"));
    def.radius = 11.0f;
    REQUIRE(flinch_threat_spawn(s->world, &def, &threat) == FLINCH_OK);
    flinch_threat_state state{};
    REQUIRE(flinch_threat_get_state(s->world, threat, &state) == FLINCH_OK);
    // Before the first step, the spawn state comes back as given.
    CHECK(state.position[0] == doctest::Approx(500.0f));
    CHECK(state.position[2] == doctest::Approx(150.0f));
    CHECK(state.velocity[0] == doctest::Approx(-800.0f));
    CHECK(state.in_flight == 1);
    REQUIRE(flinch_world_step(s->world, 0.1f) == FLINCH_OK);
    REQUIRE(flinch_threat_get_state(s->world, threat, &state) == FLINCH_OK);
    CHECK(state.position[0] < 500.0f - 70.0f);  // about 80 cm in 0.1 s
    CHECK(state.velocity[2] < 0.0f);            // falling (Unreal's up is +Z)
  }

  TEST_CASE("a bind pose with NaN, a non-unit rotation or a bad parent is refused, named") {
    Stage& s = shared_stage();
    HostSkeleton skeleton = s.skeleton;
    flinch_character character{5, 5};
    skeleton.bind_pose[3].translation[1] = kNaN;
    flinch_character_def def = s.character_def();
    skeleton.fill(def);
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(character.generation == 0);
    CHECK_MESSAGE(contains(s.error(),
                           "flinch_character_create: def->bind_pose[3].translation[1] "
                           "is NaN (joint 'neck')"),
                  s.error());
    skeleton = s.skeleton;
    skeleton.bind_pose[5].rotation[3] = kInf;
    skeleton.fill(def);
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->bind_pose[5].rotation[3] is +inf"));
    skeleton = s.skeleton;
    skeleton.bind_pose[6].rotation[3] = 0.5f;
    skeleton.fill(def);
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->bind_pose[6].rotation (joint 'upper_arm_l') has length 0.5"));
    skeleton = s.skeleton;
    skeleton.parents[2] = 5;
    skeleton.fill(def);
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->joint_parents[2] (joint 'chest') is 5"));
    def = s.character_def();
    def.joint_count = 0;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->joint_count is 0"));
  }

  TEST_CASE("character def values: NaN, out of range, off the ground") {
    Stage& s = shared_stage();
    flinch_character character{};
    flinch_character_def def = s.character_def();
    def.position[0] = kNaN;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->position[0] is NaN"));
    def = s.character_def();
    def.position[1] = 0.5f;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "off the ground"));
    def = s.character_def();
    def.yaw = kInf;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->yaw is +inf"));
    def = s.character_def();
    def.recognition_horizon = 9.0f;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->recognition_horizon is 9 s; it must be within [0.05, 5] s"));
    def = s.character_def();
    def.reaction_delay = kNaN;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->reaction_delay is NaN"));
    def = s.character_def();
    def.failure_rate = -0.5f;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->failure_rate is -0.5"));
    def = s.character_def();
    def.anticipate = 2;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->anticipate is 2"));
    def = s.character_def();
    def.idle_phase = -1.0f;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->idle_phase is -1 s"));
  }

  TEST_CASE("joints named foo: name matching fails listing the roles; a role map fixes it") {
    Stage& s = shared_stage();
    HostSkeleton foo = s.skeleton;
    for (size_t j = 0; j < foo.names.size(); ++j) foo.names[j] = "foo" + std::to_string(j);
    flinch_character_def def = s.character_def();
    foo.fill(def);
    flinch_character character{};
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_NOT_FOUND);
    CHECK_MESSAGE(contains(s.error(),
                           "flinch_character_create: def's skeleton: the skeleton "
                           "lacks 21 required role(s)"),
                  s.error());
    CHECK(contains(s.error(), "pelvis"));
    CHECK(contains(s.error(), "toe_r"));

    // An explicit map: the joints are in role order.
    int32_t roles[FLINCH_ROLE_COUNT];
    for (int r = 0; r < FLINCH_ROLE_COUNT; ++r) roles[r] = r;
    def.role_map = roles;
    REQUIRE_MESSAGE(flinch_character_create(s.world, &def, &character) == FLINCH_OK, s.error());
    CHECK(flinch_character_destroy(s.world, character) == FLINCH_OK);

    // A partial map leaves the rest to the names, which cannot find them.
    roles[FLINCH_ROLE_HEAD] = -1;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_NOT_FOUND);
    CHECK(contains(s.error(), "lacks 1 required role(s): head"));
    // Out of range.
    roles[FLINCH_ROLE_HEAD] = 99;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->role_map[4] (role 'head') is 99"));
    roles[FLINCH_ROLE_HEAD] = -2;
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "def->role_map[4] (role 'head') is -2"));
  }

  TEST_CASE("the enum role order is the runtime's") {
    CHECK(FLINCH_ROLE_COUNT == flinch::kRoleCount);
    CHECK(std::string(flinch::role_name(flinch::role_at(FLINCH_ROLE_UPPER_ARM_L))) ==
          "upper_arm_l");
    CHECK(std::string(flinch::role_name(flinch::role_at(FLINCH_ROLE_TOE_R))) == "toe_r");
  }

  // ---- archives ---------------------------------------------------------------------------------

  TEST_CASE("truncated and bit-flipped default archives are refused, never crash") {
    Stage& s = shared_stage();
    const std::vector<std::byte>& flib = default_flib();
    const std::vector<std::byte>& fcls = default_fcls();
    for (const size_t size : {size_t{1}, size_t{16}, size_t{31}, size_t{32}, size_t{100},
                              fcls.size() / 2, fcls.size() - 1}) {
      CAPTURE(size);
      flinch_classifier cls{};
      CHECK(flinch_classifier_load(s.ctx, fcls.data(), size, &cls) == FLINCH_ERROR_CORRUPT_DATA);
      CHECK(cls.generation == 0);
      CHECK(contains(s.error(), "flinch_classifier_load: cannot load the classifier archive"));
    }
    for (const size_t size : {size_t{1}, size_t{32}, flib.size() / 3, flib.size() - 1}) {
      CAPTURE(size);
      flinch_library lib{};
      CHECK(flinch_library_load(s.ctx, flib.data(), size, &lib) == FLINCH_ERROR_CORRUPT_DATA);
    }
    std::vector<std::byte> bytes = fcls;
    for (const size_t at : {size_t{40}, size_t{1000}, bytes.size() / 2, bytes.size() - 1}) {
      CAPTURE(at);
      bytes[at] ^= std::byte{0x10};
      flinch_classifier cls{};
      CHECK(flinch_classifier_load(s.ctx, bytes.data(), bytes.size(), &cls) ==
            FLINCH_ERROR_CORRUPT_DATA);
      CHECK(contains(s.error(), "checksum"));
      bytes[at] = fcls[at];
    }
    std::vector<std::byte> lbytes = flib;
    for (const size_t at : {size_t{33}, lbytes.size() / 2, lbytes.size() - 1}) {
      CAPTURE(at);
      lbytes[at] ^= std::byte{0x01};
      flinch_library lib{};
      CHECK(flinch_library_load(s.ctx, lbytes.data(), lbytes.size(), &lib) ==
            FLINCH_ERROR_CORRUPT_DATA);
      lbytes[at] = flib[at];
    }
    // A classifier archive is not a library archive, and the other way round.
    flinch_library lib{};
    flinch_classifier cls{};
    CHECK(flinch_library_load(s.ctx, fcls.data(), fcls.size(), &lib) != FLINCH_OK);
    CHECK(flinch_classifier_load(s.ctx, flib.data(), flib.size(), &cls) != FLINCH_OK);
  }

  TEST_CASE("a classifier of another library is refused, naming both checksums") {
    Stage& s = shared_stage();
    const std::vector<std::byte> small = two_clip_library_archive();
    flinch_library other{};
    REQUIRE(flinch_library_load(s.ctx, small.data(), small.size(), &other) == FLINCH_OK);
    CHECK(flinch_classifier_check_library(s.ctx, s.cls, s.lib) == FLINCH_OK);
    CHECK(flinch_classifier_check_library(s.ctx, s.cls, other) == FLINCH_ERROR_INVALID_ARGUMENT);
    const std::string message = s.error();
    const auto expected = flinch::library_checksum(default_flib());
    const auto got = flinch::library_checksum(small);
    REQUIRE(expected.ok());
    REQUIRE(got.ok());
    char a[24], b[24];
    std::snprintf(a, sizeof a, "0x%016llx", static_cast<unsigned long long>(*expected));
    std::snprintf(b, sizeof b, "0x%016llx", static_cast<unsigned long long>(*got));
    CHECK_MESSAGE(message.find(a) != std::string::npos, message);
    CHECK_MESSAGE(message.find(b) != std::string::npos, message);

    flinch_character_def def = s.character_def();
    def.library = other;
    flinch_character character{};
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(
        contains(s.error(), "flinch_character_create: def->classifier does not fit def->library"));
    CHECK(contains(s.error(), a));
    CHECK(contains(s.error(), b));
    CHECK(flinch_library_destroy(s.ctx, other) == FLINCH_OK);
  }

  TEST_CASE("a classifier whose class names are not the library's clips is refused") {
    Stage& s = shared_stage();
    auto archive = flinch::load_classifier(default_fcls());
    REQUIRE(archive.ok());
    // Swap the names of the first two clip classes: the checksum still matches, the labels lie.
    size_t first = archive->class_names.size(), second = first;
    for (size_t i = 0; i < archive->class_names.size(); ++i) {
      if (archive->def.labels[i] < 0) continue;
      if (first == archive->class_names.size()) {
        first = i;
      } else {
        second = i;
        break;
      }
    }
    REQUIRE(second < archive->class_names.size());
    std::swap(archive->class_names[first], archive->class_names[second]);
    const std::vector<std::byte> bytes = flinch::save_classifier(*archive);
    flinch_classifier liar{};
    REQUIRE(flinch_classifier_load(s.ctx, bytes.data(), bytes.size(), &liar) == FLINCH_OK);
    CHECK(flinch_classifier_check_library(s.ctx, liar, s.lib) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK_MESSAGE(contains(s.error(), ("classifier class " + std::to_string(first)).c_str()),
                  s.error());
    CHECK(contains(s.error(), "not the class's clip"));
    flinch_character_def def = s.character_def();
    def.classifier = liar;
    flinch_character character{};
    CHECK(flinch_character_create(s.world, &def, &character) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(flinch_classifier_destroy(s.ctx, liar) == FLINCH_OK);
  }

  // ---- ownership --------------------------------------------------------------------------------

  TEST_CASE("a library or classifier in use cannot be destroyed until its characters are") {
    auto s = make_stage();
    CHECK(flinch_library_destroy(s->ctx, s->lib) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s->error(), "flinch_library_destroy: the library is used by 1 character(s)"));
    CHECK(flinch_classifier_destroy(s->ctx, s->cls) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s->error(), "the classifier is used by 1 character(s)"));
    // Nothing was destroyed: the character still runs.
    CHECK(flinch_world_step(s->world, 1.0f / 60.0f) == FLINCH_OK);
    // A second character in a second world counts too.
    flinch_world second{};
    const flinch_world_def wdef = flinch_default_world_def();
    REQUIRE(flinch_world_create(s->ctx, &wdef, &second) == FLINCH_OK);
    flinch_character_def def = s->character_def();
    flinch_character other{};
    REQUIRE(flinch_character_create(second, &def, &other) == FLINCH_OK);
    CHECK(flinch_character_destroy(s->world, s->character) == FLINCH_OK);
    CHECK(flinch_library_destroy(s->ctx, s->lib) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s->error(), "used by 1 character(s)"));
    // Destroying the world releases its characters.
    CHECK(flinch_world_destroy(second) == FLINCH_OK);
    CHECK(flinch_classifier_destroy(s->ctx, s->cls) == FLINCH_OK);
    CHECK(flinch_library_destroy(s->ctx, s->lib) == FLINCH_OK);
  }

  TEST_CASE("all host memory is returned when the context is destroyed") {
    CountingAllocator counter;
    const flinch_context ctx = counter.create_context();
    const std::vector<std::byte>& flib = default_flib();
    const std::vector<std::byte>& fcls = default_fcls();
    flinch_library lib{};
    flinch_classifier cls{};
    REQUIRE(flinch_library_load(ctx, flib.data(), flib.size(), &lib) == FLINCH_OK);
    REQUIRE(flinch_classifier_load(ctx, fcls.data(), fcls.size(), &cls) == FLINCH_OK);
    flinch_world world{};
    const flinch_world_def wdef = flinch_default_world_def();
    REQUIRE(flinch_world_create(ctx, &wdef, &world) == FLINCH_OK);
    HostSkeleton skeleton = library_skeleton(ctx, lib, FLINCH_AXES_FLINCH);
    flinch_character_def def = flinch_default_character_def();
    def.library = lib;
    def.classifier = cls;
    skeleton.fill(def);
    flinch_character character{};
    REQUIRE_MESSAGE(flinch_character_create(world, &def, &character) == FLINCH_OK,
                    flinch_context_last_error(ctx));
    const flinch_threat_def tdef = ball_def(0.0f, 1.6f, 4.0f, 0.0f, 2.5f, -8.0f);
    flinch_threat threat{};
    REQUIRE(flinch_threat_spawn(world, &tdef, &threat) == FLINCH_OK);
    for (int i = 0; i < 30; ++i) REQUIRE(flinch_world_step(world, 1.0f / 60.0f) == FLINCH_OK);
    CHECK(counter.allocations > 0);
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
    CHECK(counter.live.empty());
    CHECK(counter.mismatched_frees == 0);
  }

  TEST_CASE("a host allocator that runs out during world or character creation leaks nothing") {
    CountingAllocator counter;
    const flinch_context ctx = counter.create_context();
    flinch_library lib{};
    flinch_classifier cls{};
    REQUIRE(flinch_library_load(ctx, default_flib().data(), default_flib().size(), &lib) ==
            FLINCH_OK);
    REQUIRE(flinch_classifier_load(ctx, default_fcls().data(), default_fcls().size(), &cls) ==
            FLINCH_OK);
    HostSkeleton skeleton = library_skeleton(ctx, lib, FLINCH_AXES_UNITY);
    // A long error first, so that the last-error text owns its heap block from here on.
    flinch_world_def wdef = flinch_default_world_def();
    wdef.physics_step = 12345.0f;
    flinch_world world{};
    REQUIRE(flinch_world_create(ctx, &wdef, &world) == FLINCH_ERROR_INVALID_ARGUMENT);
    wdef = flinch_default_world_def();
    wdef.axes = FLINCH_AXES_UNITY;
    // And a world made and destroyed: the context's world table keeps its (empty) slot.
    REQUIRE(flinch_world_create(ctx, &wdef, &world) == FLINCH_OK);
    REQUIRE(flinch_world_destroy(world) == FLINCH_OK);
    const size_t baseline = counter.live.size();
    bool created = false;
    size_t failures = 0;
    for (size_t budget = 0; budget < 5000 && !created; ++budget) {
      CAPTURE(budget);
      counter.fail_after = counter.allocations + budget;
      world = flinch_world{};
      const flinch_result w = flinch_world_create(ctx, &wdef, &world);
      if (w != FLINCH_OK) {
        REQUIRE(w == FLINCH_ERROR_OUT_OF_MEMORY);
        CHECK(world.generation == 0);
        CHECK(counter.live.size() == baseline);
        ++failures;
        continue;
      }
      flinch_character_def def = flinch_default_character_def();
      def.library = lib;
      def.classifier = cls;
      skeleton.fill(def);
      flinch_character character{};
      const flinch_result c = flinch_character_create(world, &def, &character);
      if (c == FLINCH_OK) {
        created = true;
      } else {
        REQUIRE(c == FLINCH_ERROR_OUT_OF_MEMORY);
        CHECK(character.generation == 0);
        ++failures;
      }
      counter.fail_after = SIZE_MAX;
      REQUIRE(flinch_world_destroy(world) == FLINCH_OK);
      CHECK(counter.live.size() == baseline);
    }
    CHECK(created);
    CHECK(failures >= 5);
    // The library and classifier are free again: no character holds them.
    CHECK(flinch_classifier_destroy(ctx, cls) == FLINCH_OK);
    CHECK(flinch_library_destroy(ctx, lib) == FLINCH_OK);
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
    CHECK(counter.live.empty());
    CHECK(counter.mismatched_frees == 0);
  }

  // ---- step, events, pose -----------------------------------------------------------------------

  TEST_CASE("world step refuses NaN, infinite, zero, negative and too long dt") {
    Stage& s = shared_stage();
    float before = -1.0f, after = -1.0f;
    REQUIRE(flinch_world_get_time(s.world, &before) == FLINCH_OK);
    CHECK(flinch_world_step(s.world, kNaN) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "flinch_world_step: dt is NaN"));
    CHECK(flinch_world_step(s.world, kInf) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "dt is +inf"));
    CHECK(flinch_world_step(s.world, 0.0f) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "dt is 0 s; it must be within (0, 0.25] s"));
    CHECK(flinch_world_step(s.world, -0.01f) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(flinch_world_step(s.world, 0.5f) == FLINCH_ERROR_INVALID_ARGUMENT);
    REQUIRE(flinch_world_get_time(s.world, &after) == FLINCH_OK);
    CHECK(after == before);
    CHECK(flinch_world_step(s.world, 0.25f) == FLINCH_OK);
    REQUIRE(flinch_world_get_time(s.world, &after) == FLINCH_OK);
    CHECK(after == doctest::Approx(before + 0.25f).epsilon(1e-3));
  }

  TEST_CASE("an empty event queue is not an error and records nothing") {
    auto s = make_stage({FLINCH_AXES_FLINCH, Vec3f::Zero(), 0.0f, false, {}, {}, {}});
    flinch_threat_def tdef = flinch_default_threat_def();
    flinch_threat bad{};
    tdef.mass = kNaN;
    REQUIRE(flinch_threat_spawn(s->world, &tdef, &bad) == FLINCH_ERROR_INVALID_ARGUMENT);
    const std::string last = s->error();
    flinch_event event;
    std::memset(&event, 0xAB, sizeof event);
    int32_t has = 7;
    CHECK(flinch_world_poll_event(s->world, &event, &has) == FLINCH_OK);
    CHECK(has == 0);
    CHECK(event.type == FLINCH_EVENT_NONE);
    CHECK(event.clip_index == -1);
    CHECK(std::string(event.clip_name).empty());
    CHECK(std::string(event.segment_name).empty());
    CHECK(event.character.generation == 0);
    CHECK(std::string(s->error()) == last);
  }

  TEST_CASE("the pose buffer is checked: count query, too small, exact") {
    Stage& s = shared_stage();
    uint32_t count = 0;
    REQUIRE(flinch_character_get_pose(s.world, s.character, FLINCH_POSE_LOCAL, nullptr, 0,
                                      &count) == FLINCH_OK);
    CHECK(count == s.skeleton.joint_count());
    std::vector<flinch_transform> joints(count);
    uint32_t reported = 0;
    CHECK(flinch_character_get_pose(s.world, s.character, FLINCH_POSE_MODEL, joints.data(),
                                    count - 1, &reported) == FLINCH_ERROR_BUFFER_TOO_SMALL);
    CHECK(reported == count);
    CHECK(contains(s.error(), ("joint_capacity " + std::to_string(count - 1) +
                               " is too small: the character's skeleton has " +
                               std::to_string(count) + " joints")
                                  .c_str()));
    CHECK(flinch_character_get_pose(s.world, s.character, FLINCH_POSE_MODEL, joints.data(), count,
                                    nullptr) == FLINCH_OK);
    flinch_pose_space bad{};
    const uint32_t bits = 2;
    std::memcpy(&bad, &bits, sizeof bits);
    CHECK(flinch_character_get_pose(s.world, s.character, bad, joints.data(), count, nullptr) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "space is 2"));
  }

  TEST_CASE("the library skeleton reads back in each convention") {
    Stage& s = shared_stage();
    uint32_t count = 0;
    REQUIRE(flinch_library_joint_count(s.ctx, s.lib, &count) == FLINCH_OK);
    CHECK(count == FLINCH_ROLE_COUNT);
    CHECK(s.skeleton.names[0] == "pelvis");
    CHECK(s.skeleton.names[FLINCH_ROLE_UPPER_ARM_L] == "upper_arm_l");
    CHECK(s.skeleton.parents[0] == -1);
    CHECK(s.skeleton.parents[FLINCH_ROLE_HEAD] == FLINCH_ROLE_NECK);
    const float pelvis_height = s.skeleton.bind_pose[0].translation[1];
    CHECK(pelvis_height > 0.7f);
    const HostSkeleton unreal = library_skeleton(s.ctx, s.lib, FLINCH_AXES_UNREAL);
    CHECK(unreal.bind_pose[0].translation[2] == doctest::Approx(pelvis_height * 100.0f));
    // The left upper arm is toward Flinch's +X, which is Unreal's -Y (its right is +Y).
    const flinch_transform& arm = s.skeleton.bind_pose[FLINCH_ROLE_CLAVICLE_L];
    CHECK(arm.translation[0] > 0.0f);
    CHECK(unreal.bind_pose[FLINCH_ROLE_CLAVICLE_L].translation[1] ==
          doctest::Approx(-arm.translation[0] * 100.0f));

    std::vector<int32_t> parents(4);
    std::vector<flinch_transform> bind(4);
    CHECK(flinch_library_skeleton(s.ctx, s.lib, FLINCH_AXES_FLINCH, parents.data(), bind.data(), 4,
                                  &count) == FLINCH_ERROR_BUFFER_TOO_SMALL);
    CHECK(count == FLINCH_ROLE_COUNT);
    flinch_axes bad{};
    const uint32_t bits = 9;
    std::memcpy(&bad, &bits, sizeof bits);
    CHECK(flinch_library_skeleton(s.ctx, s.lib, bad, nullptr, nullptr, 0, &count) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "axes is 9"));
    char name[4];
    CHECK(flinch_library_joint_name(s.ctx, s.lib, FLINCH_ROLE_UPPER_ARM_L, name, sizeof name,
                                    nullptr) == FLINCH_ERROR_BUFFER_TOO_SMALL);
    CHECK(name[0] == '\0');
    size_t length = 0;
    CHECK(flinch_library_joint_name(s.ctx, s.lib, 21, nullptr, 0, &length) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s.error(), "joint_index 21 is out of range"));
  }

  TEST_CASE("host hits: an unmapped joint stands for its mapped ancestor; one with none is named") {
    auto s = make_stage({FLINCH_AXES_FLINCH, Vec3f::Zero(), 0.0f, false, {}, {}, {}});
    HostSkeleton extra = with_extra_joints(s->skeleton);
    flinch_character_def def = s->character_def();
    extra.fill(def);
    flinch_character character{};
    REQUIRE_MESSAGE(flinch_character_create(s->world, &def, &character) == FLINCH_OK, s->error());
    uint32_t count = 0;
    REQUIRE(flinch_character_get_pose(s->world, character, FLINCH_POSE_LOCAL, nullptr, 0, &count) ==
            FLINCH_OK);
    CHECK(count == extra.joint_count());

    const float point[3] = {0.0f, 1.0f, 0.1f};
    const float impulse[3] = {0.0f, 0.0f, -2.0f};
    CHECK(flinch_character_report_hit(s->world, character, 0, point, impulse) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK_MESSAGE(contains(s->error(), "host joint 0 'Armature' plays no role"), s->error());
    CHECK(flinch_character_report_hit(s->world, character, count, point, impulse) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s->error(), "host_joint_index 23 is out of range"));
    const float nan_point[3] = {0.0f, kNaN, 0.0f};
    CHECK(flinch_character_report_hit(s->world, character, 1, nan_point, impulse) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s->error(), "point[1] is NaN"));
    const float huge[3] = {0.0f, 0.0f, 5000.0f};
    CHECK(flinch_character_report_hit(s->world, character, 1, point, huge) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(s->error(), "at most 1000 N s"));

    // The prop under the right hand stands for the hand.
    const uint32_t prop = extra.joint_count() - 1;
    REQUIRE_MESSAGE(
        flinch_character_report_hit(s->world, character, prop, point, impulse) == FLINCH_OK,
        s->error());
    const std::vector<EventRecord> events = poll_all(s->world);
    REQUIRE(!events.empty());
    CHECK(events[0].type == FLINCH_EVENT_HOST_HIT);
    CHECK(events[0].character.generation == character.generation);
    CHECK(events[0].threat.generation == 0);
  }

  TEST_CASE("a taller host character keeps its feet on the ground") {
    auto s = make_stage({FLINCH_AXES_FLINCH, Vec3f(-1.5f, 0.0f, 0.0f), 0.0f, true, {}, {}, {}});
    HostSkeleton tall = s->skeleton;
    for (flinch_transform& t : tall.bind_pose) {
      for (float& v : t.translation) v *= 1.25f;
    }
    flinch_character_def def = s->character_def();
    tall.fill(def);
    def.position[0] = 1.5f;
    flinch_character big{};
    REQUIRE_MESSAGE(flinch_character_create(s->world, &def, &big) == FLINCH_OK, s->error());
    for (int i = 0; i < 20; ++i) REQUIRE(flinch_world_step(s->world, 1.0f / 60.0f) == FLINCH_OK);
    const std::vector<flinch_transform> normal = pose_of(*s, FLINCH_POSE_MODEL);
    std::vector<flinch_transform> scaled(normal.size());
    REQUIRE(flinch_character_get_pose(s->world, big, FLINCH_POSE_MODEL, scaled.data(),
                                      static_cast<uint32_t>(scaled.size()), nullptr) == FLINCH_OK);
    float lowest_normal = 1e9f, lowest_scaled = 1e9f;
    for (size_t j = 0; j < normal.size(); ++j) {
      CAPTURE(j);
      // Same motion, 1.25 times the size: every model-space point scales, every rotation is kept.
      CHECK((vec(scaled[j].translation) - 1.25f * vec(normal[j].translation)).norm() < 2e-3f);
      CHECK(angle_between(quat(scaled[j]), quat(normal[j])) < 1e-3f);
      lowest_normal = std::min(lowest_normal, normal[j].translation[1]);
      lowest_scaled = std::min(lowest_scaled, scaled[j].translation[1]);
    }
    CHECK(lowest_normal > -0.01f);
    CHECK(lowest_scaled > -0.01f);
    CHECK(lowest_scaled < 0.15f);
  }

  TEST_CASE("placement: position and heading come back in the host's terms") {
    const float yaw = 0.7f;
    for (const flinch_axes axes : {FLINCH_AXES_FLINCH, FLINCH_AXES_UNITY, FLINCH_AXES_UNREAL}) {
      CAPTURE(static_cast<int>(axes));
      auto s = make_stage({axes, Vec3f(1.0f, 0.0f, -2.0f), yaw, true, {}, {}, {}});
      flinch_transform placement{};
      REQUIRE(flinch_character_get_placement(s->world, s->character, &placement) == FLINCH_OK);
      const Vec3f expected = s->frame.point_to_host(Vec3f(1.0f, 0.0f, -2.0f));
      CHECK((vec(placement.translation) - expected).norm() < 1e-3f * s->frame.units_per_metre);
      const Quatf heading =
          s->frame.rotation_to_host(Quatf(Eigen::AngleAxisf(yaw, Vec3f::UnitY())));
      CHECK(angle_between(quat(placement), heading) < 1e-4f);
      flinch_character_state state{};
      REQUIRE(flinch_character_get_state(s->world, s->character, &state) == FLINCH_OK);
      CHECK(state == FLINCH_CHARACTER_IDLE);
    }
  }

  TEST_CASE("fixture smoke test: anticipate, then recover to the idle, through the ABI alone") {
    auto s = make_stage();
    ThrowSpec t;
    t.height = 1.6f;
    std::vector<EventRecord> events =
        throw_and_step(*s, t, FLINCH_EVENT_ANTICIPATION_STARTED, 1.0f);
    REQUIRE_MESSAGE(until(FLINCH_EVENT_ANTICIPATION_STARTED)(events), "no anticipation in 1 s");
    const EventRecord& started = events.back();
    CHECK(started.character.generation == s->character.generation);
    CHECK(started.threat.generation != 0);
    CHECK(started.clip_index >= 0);
    CHECK(!started.clip_name.empty());
    CHECK(!started.segment_name.empty());
    size_t length = 0;
    REQUIRE(flinch_library_clip_name(s->ctx, s->lib, static_cast<uint32_t>(started.clip_index),
                                     nullptr, 0, &length) == FLINCH_OK);
    CHECK(length == started.clip_name.size());
    flinch_character_state state{};
    REQUIRE(flinch_character_get_state(s->world, s->character, &state) == FLINCH_OK);
    CHECK(state == FLINCH_CHARACTER_ANTICIPATING);
    events = step_for(*s, 5.0f, 1.0f / 60.0f, until(FLINCH_EVENT_RECOVERED));
    REQUIRE_MESSAGE(until(FLINCH_EVENT_RECOVERED)(events), "not back to the idle in 5 s");
    REQUIRE(flinch_character_get_state(s->world, s->character, &state) == FLINCH_OK);
    CHECK(state == FLINCH_CHARACTER_IDLE);
  }

  TEST_CASE("fixture smoke test: a character that does not anticipate is hit and responds") {
    auto s = make_stage({FLINCH_AXES_UNITY,
                         Vec3f::Zero(),
                         0.0f,
                         true,
                         [](flinch_character_def& def) { def.anticipate = 0; },
                         {},
                         {}});
    ThrowSpec t;
    t.height = 1.25f;  // chest
    t.flight_time = 0.4f;
    const std::vector<EventRecord> events = throw_and_step(*s, t, FLINCH_EVENT_CONTACT, 3.0f);
    REQUIRE_MESSAGE(until(FLINCH_EVENT_CONTACT)(events), "no contact in 3 s");
    for (const EventRecord& e : events) {
      CHECK(e.type != FLINCH_EVENT_ANTICIPATION_STARTED);
      if (e.type != FLINCH_EVENT_CONTACT) continue;
      CHECK(!e.segment_name.empty());
      CHECK(e.impulse.norm() > 0.1f);
      CHECK(e.damage > 0.0f);
      // The ball came from the front (+Z in Unity too) and pushed the body back.
      CHECK(e.impulse.z() < 0.0f);
    }
  }

  TEST_CASE("worlds of different contexts step on different threads at once, deterministically") {
    // One context per thread, as the header says; each throws the same ball.
    struct Result {
      std::vector<EventRecord> events;
      std::vector<flinch_transform> pose;
    };
    Result results[2];
    // A failed check inside the fixture throws; it is carried to this thread, where doctest can
    // report it, instead of ending the process from another thread.
    std::exception_ptr failures[2];
    auto run = [](Result& out, std::exception_ptr& failure) {
      try {
        auto s = make_stage();
        ThrowSpec t;  // at the head from 3 m in front: a throw the character answers
        t.height = 1.62f;
        t.distance = 3.0f;
        throw_ball(*s, t);
        out.events = step_for(*s, 4.0f);
        out.pose = pose_of(*s, FLINCH_POSE_MODEL);
      } catch (...) {
        failure = std::current_exception();
      }
    };
    std::thread a(run, std::ref(results[0]), std::ref(failures[0]));
    std::thread b(run, std::ref(results[1]), std::ref(failures[1]));
    a.join();
    b.join();
    for (const std::exception_ptr& f : failures) {
      if (f) std::rethrow_exception(f);
    }
    // The throw was answered and the character came back, so there is something to compare.
    REQUIRE(until(FLINCH_EVENT_ANTICIPATION_STARTED)(results[0].events));
    REQUIRE(until(FLINCH_EVENT_RECOVERED)(results[0].events));
    REQUIRE(results[0].events.size() == results[1].events.size());
    for (size_t i = 0; i < results[0].events.size(); ++i) {
      CHECK(results[0].events[i].type == results[1].events[i].type);
      CHECK(results[0].events[i].time == results[1].events[i].time);
      CHECK(results[0].events[i].clip_name == results[1].events[i].clip_name);
    }
    REQUIRE(results[0].pose.size() == results[1].pose.size());
    for (size_t j = 0; j < results[0].pose.size(); ++j) {
      CHECK(std::memcmp(&results[0].pose[j], &results[1].pose[j], sizeof(flinch_transform)) == 0);
    }
  }

  TEST_CASE("the same throw in FLINCH, UNITY and UNREAL gives the same events and poses") {
    struct Run {
      std::vector<EventRecord> events;
      std::vector<std::vector<flinch_transform>> local, model;
      std::vector<flinch_transform> placement;
      HostFrame frame;
    };
    const flinch_axes conventions[] = {FLINCH_AXES_FLINCH, FLINCH_AXES_UNITY, FLINCH_AXES_UNREAL};
    std::vector<Run> runs;
    for (const flinch_axes axes : conventions) {
      auto s = make_stage({axes, Vec3f(0.5f, 0.0f, -1.0f), 0.6f, true, {}, {}, {}});
      Run run;
      run.frame = s->frame;
      ThrowSpec t;
      t.height = 1.55f;
      t.azimuth_deg = 20.0f;
      throw_ball(*s, t);
      for (int frame = 1; frame <= 150; ++frame) {
        REQUIRE_MESSAGE(flinch_world_step(s->world, 1.0f / 60.0f) == FLINCH_OK, s->error());
        for (EventRecord& e : poll_all(s->world)) run.events.push_back(std::move(e));
        if (frame % 15 == 0) {
          run.local.push_back(pose_of(*s, FLINCH_POSE_LOCAL));
          run.model.push_back(pose_of(*s, FLINCH_POSE_MODEL));
          flinch_transform p{};
          REQUIRE(flinch_character_get_placement(s->world, s->character, &p) == FLINCH_OK);
          run.placement.push_back(p);
        }
      }
      runs.push_back(std::move(run));
    }
    const Run& ref = runs[0];
    // The throw is at head height from the front: the character must have done something.
    REQUIRE_MESSAGE(!ref.events.empty(), "no event in 2.5 s after a head-level throw");
    bool anticipated = false;
    std::string seen;
    for (const EventRecord& e : ref.events) {
      anticipated = anticipated || e.type == FLINCH_EVENT_ANTICIPATION_STARTED;
      seen += "event " + std::to_string(static_cast<int>(e.type)) + " at " +
              std::to_string(e.time) + " clip '" + e.clip_name + "' segment '" + e.segment_name +
              "'\n";
    }
    INFO(seen);
    CHECK(anticipated);

    auto same_transform = [](const HostFrame& f, const flinch_transform& host,
                             const flinch_transform& flinch_frame) {
      const Vec3f t = f.point_to_flinch(vec(host.translation));
      const Quatf r = f.rotation_to_flinch(quat(host));
      return (t - vec(flinch_frame.translation)).norm() < 1e-4f &&
             angle_between(r, quat(flinch_frame)) < 1e-3f;
    };
    for (size_t k = 1; k < runs.size(); ++k) {
      CAPTURE(k);
      const Run& run = runs[k];
      REQUIRE(run.events.size() == ref.events.size());
      for (size_t i = 0; i < ref.events.size(); ++i) {
        CAPTURE(i);
        const EventRecord& a = ref.events[i];
        const EventRecord& b = run.events[i];
        CHECK(a.type == b.type);
        CHECK(a.time == doctest::Approx(b.time));
        CHECK(a.clip_index == b.clip_index);
        CHECK(a.clip_name == b.clip_name);
        CHECK(a.segment_index == b.segment_index);
        CHECK(a.segment_name == b.segment_name);
        CHECK((run.frame.point_to_flinch(b.point) - a.point).norm() < 1e-3f);
        CHECK((run.frame.point_to_flinch(b.impulse) - a.impulse).norm() <
              1e-3f * (1.0f + a.impulse.norm()));
        CHECK(a.damage == doctest::Approx(b.damage).epsilon(1e-3));
      }
      REQUIRE(run.local.size() == ref.local.size());
      for (size_t f = 0; f < ref.local.size(); ++f) {
        CAPTURE(f);
        CHECK(same_transform(run.frame, run.placement[f], ref.placement[f]));
        for (size_t j = 0; j < ref.local[f].size(); ++j) {
          CAPTURE(j);
          CHECK(same_transform(run.frame, run.local[f][j], ref.local[f][j]));
          CHECK(same_transform(run.frame, run.model[f][j], ref.model[f][j]));
        }
      }
    }
  }
}
