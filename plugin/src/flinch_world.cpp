// SPDX-License-Identifier: MIT
// The C ABI's world functions: create, destroy, step, time and events.
#include <cmath>
#include <optional>
#include <string>

#include "abi_call.h"
#include "axes.h"
#include "flinch/flinch.h"
#include "world.h"

namespace flinch::capi {
namespace {

// Set by flinch_default_world_def and checked on create. 'FLWD' in ASCII.
constexpr int32_t kWorldDefCookie = 0x464C5744;

flinch_result create(Call& call, const flinch_world_def* def, flinch_world* out) {
  if (out == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_world is NULL");
  *out = flinch_world{0, 0, 0};
  if (def == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "def is NULL");
  if (def->internal_value != kWorldDefCookie) {
    return call.fail(FLINCH_ERROR_UNINITIALIZED_DEF,
                     "def was not initialised by flinch_default_world_def() (its internal_value "
                     "is wrong)");
  }
  const uint32_t axes_value = enum_bits(def->axes);
  const std::optional<AxesConversion> axes = AxesConversion::of(axes_value);
  if (!axes) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     AxesConversion::refusal("def->axes", axes_value));
  }
  if (auto bad = first_non_finite(&def->physics_step, 1, "def->physics_step")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  if (auto bad = first_non_finite(&def->verify_budget_us, 1, "def->verify_budget_us")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  SceneDef scene_def;
  scene_def.physics_step = def->physics_step;
  scene_def.verify_budget_us = def->verify_budget_us;
  if (auto bad =
          outside_limit(def->physics_step, SceneDef::kPhysicsStepLimit, "def->physics_step")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  if (auto bad = outside_limit(def->verify_budget_us, SceneDef::kVerifyBudgetLimit,
                               "def->verify_budget_us")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  if (const Status s = scene_def.validate(); !s.ok()) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, s.error().message);
  }
  WorldTable& worlds = call.context().worlds();
  if (worlds.full()) {
    return call.fail(FLINCH_ERROR_OUT_OF_MEMORY, "the context already has " +
                                                     std::to_string(worlds.max_slots()) +
                                                     " worlds; destroy one first");
  }
  flinch_world handle = worlds.emplace(call.context().memory(), scene_def, *axes);
  handle.context_generation = call.context().handle().generation;
  worlds.find(handle)->bind_handle(handle);
  *out = handle;
  return FLINCH_OK;
}

flinch_result step(Call& call, World& world, float dt) {
  if (auto bad = outside_limit(dt, Scene::kStepDtLimit, "dt")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  const Status s = world.scene().step(dt);
  if (!s.ok()) return call.fail(to_flinch_result(s.error().code), s.error().message);
  world.after_step();
  return FLINCH_OK;
}

}  // namespace
}  // namespace flinch::capi

using flinch::capi::Call;
using flinch::capi::with_context;
using flinch::capi::with_world;
using flinch::capi::World;

flinch_world_def flinch_default_world_def(void) {
  flinch_world_def def{};
  def.axes = FLINCH_AXES_FLINCH;
  def.physics_step = 1.0f / 240.0f;
  def.verify_budget_us = flinch::SceneDef{}.verify_budget_us;
  def.internal_value = flinch::capi::kWorldDefCookie;
  return def;
}

flinch_result flinch_world_create(flinch_context ctx, const flinch_world_def* def,
                                  flinch_world* out_world) {
  return with_context(ctx, "flinch_world_create",
                      [&](Call& call) { return flinch::capi::create(call, def, out_world); });
}

flinch_result flinch_world_destroy(flinch_world world) {
  return with_world(world, "flinch_world_destroy", [&](Call& call, World&) {
    call.context().worlds().erase(world);
    return FLINCH_OK;
  });
}

flinch_result flinch_world_step(flinch_world world, float dt) {
  return with_world(world, "flinch_world_step",
                    [&](Call& call, World& w) { return flinch::capi::step(call, w, dt); });
}

flinch_result flinch_world_get_time(flinch_world world, float* out_seconds) {
  return with_world(world, "flinch_world_get_time", [&](Call& call, World& w) {
    if (out_seconds == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_seconds is NULL");
    *out_seconds = w.scene().time();
    return FLINCH_OK;
  });
}

flinch_result flinch_world_poll_event(flinch_world world, flinch_event* out_event,
                                      int32_t* out_has_event) {
  return with_world(world, "flinch_world_poll_event", [&](Call& call, World& w) {
    if (out_event == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_event is NULL");
    if (out_has_event == nullptr) {
      return call.fail(FLINCH_ERROR_NULL_POINTER, "out_has_event is NULL");
    }
    if (w.pop_event(*out_event)) {
      *out_has_event = 1;
      return FLINCH_OK;
    }
    *out_event = flinch_event{};
    out_event->type = FLINCH_EVENT_NONE;
    out_event->clip_index = -1;
    out_event->segment_index = -1;
    out_event->clip_name = "";
    out_event->segment_name = "";
    *out_has_event = 0;
    return FLINCH_OK;
  });
}
