// SPDX-License-Identifier: MIT
// The C ABI's threat functions: balls that Flinch flies in a world, and those the host flies.
#include <cctype>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>

#include "abi_call.h"
#include "axes.h"
#include "flinch/flinch.h"
#include "world.h"

namespace flinch::capi {
namespace {

// Set by flinch_default_threat_def and checked on spawn. 'FLTH' in ASCII.
constexpr int32_t kThreatDefCookie = 0x464C5448;

ThreatEntry* find_threat(Call& call, World& world, const flinch_threat& handle) {
  ThreatEntry* entry = world.threats().find(handle);
  if (entry == nullptr)
    call.fail(FLINCH_ERROR_INVALID_HANDLE, world.threats().describe_invalid(handle));
  return entry;
}

flinch_result spawn(Call& call, World& world, const flinch_threat_def* def,
                    const ThreatFlight& flight, flinch_threat* out) {
  if (out == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_threat is NULL");
  *out = flinch_threat{0, 0};
  if (def == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "def is NULL");
  if (def->internal_value != kThreatDefCookie) {
    return call.fail(FLINCH_ERROR_UNINITIALIZED_DEF,
                     "def was not initialised by flinch_default_threat_def() (its internal_value "
                     "is wrong)");
  }
  struct Field {
    const float* values;
    size_t count;
    const char* name;
  };
  const Field fields[] = {{def->position, 3, "def->position"},
                          {def->velocity, 3, "def->velocity"},
                          {&def->mass, 1, "def->mass"},
                          {&def->radius, 1, "def->radius"},
                          {&def->restitution, 1, "def->restitution"}};
  for (const Field& f : fields) {
    if (auto bad = first_non_finite(f.values, f.count, f.name)) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
    }
  }
  // The runtime's limits (ThreatDef), checked here first so that the message speaks the host's
  // units.
  const AxesConversion& axes = world.axes();
  if (auto bad = outside_limit(def->mass, ThreatDef::kMassLimit, "def->mass")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  const float radius = axes.length_to_flinch(def->radius);
  if (const FieldLimit& limit = ThreatDef::kRadiusLimit; !limit.admits(radius)) {
    return call.fail(
        FLINCH_ERROR_INVALID_ARGUMENT,
        "def->radius is " + number_text(def->radius) + " host units (" + number_text(radius) +
            " m); it must be within [" + number_text(axes.length_to_host(limit.lowest.value())) +
            ", " + number_text(axes.length_to_host(limit.highest.value())) + "] host units (" +
            limit.lowest.text() + " to " + limit.highest.text() + " m)");
  }
  if (auto bad =
          outside_limit(def->restitution, ThreatDef::kRestitutionLimit, "def->restitution")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  ThreatDef ball;
  ball.mass = def->mass;
  ball.radius = radius;
  ball.restitution = def->restitution;
  ball.position = axes.to_flinch(def->position);
  ball.velocity = axes.to_flinch(def->velocity);
  if (!is_finite(ball.position) || !is_finite(ball.velocity)) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "def->position or def->velocity overflows when converted to metres");
  }
  const Result<SlotId> id = world.scene().spawn_threat(ball, flight);
  if (!id.ok()) {
    return call.fail(to_flinch_result(id.error().code),
                     "cannot spawn the threat: " + id.error().message);
  }
  // The handle is the scene id: held until the host destroys it, so that once the scene retires
  // the ball its slot goes to no other ball while the host can still ask for this one.
  (void)world.scene().hold_threat_id(*id);
  try {
    *out = world.threats().emplace(*id, ThreatEntry{*id, ball, true});
  } catch (...) {
    (void)world.scene().remove_threat(*id);
    (void)world.scene().release_threat_id(*id);
    throw;
  }
  return FLINCH_OK;
}

flinch_result update(Call& call, World& world, const flinch_threat& handle, const float position[3],
                     const float velocity[3]) {
  ThreatEntry* t = find_threat(call, world, handle);
  if (t == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  if (position == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "position is NULL");
  if (velocity == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "velocity is NULL");
  if (auto bad = first_non_finite(position, 3, "position")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  if (auto bad = first_non_finite(velocity, 3, "velocity")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  const Vec3 p = world.axes().to_flinch(position), v = world.axes().to_flinch(velocity);
  const Status s = world.scene().update_threat(t->scene_id, p, v);
  if (!s.ok()) return call.fail(to_flinch_result(s.error().code), s.error().message);
  if (Result<ThreatDef> state = world.scene().threat_state(t->scene_id); state.ok()) {
    t->last = *state;
  }
  return FLINCH_OK;
}

// Longest kind name, in bytes.
constexpr size_t kMaxKindLength = 63;

flinch_result set_kind(Call& call, World& world, const flinch_threat& handle, const char* kind) {
  ThreatEntry* t = find_threat(call, world, handle);
  if (t == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  if (kind == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "kind is NULL");
  const std::string_view name(kind, strnlen(kind, kMaxKindLength + 1));
  if (name.empty() || name.size() > kMaxKindLength) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     std::string("kind is ") + (name.empty() ? "empty" : "longer than 63 bytes") +
                         "; a kind is 1 to 63 bytes of letters, digits, '_', '-' and '.'");
  }
  for (size_t i = 0; i < name.size(); ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (std::isalnum(c) == 0 && c != '_' && c != '-' && c != '.') {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                       "kind has byte " + std::to_string(c) + " at " + std::to_string(i) +
                           "; a kind is 1 to 63 bytes of letters, digits, '_', '-' and '.'");
    }
  }
  NewKind kept(world, name);
  const uint32_t id = kept.id();
  if (id == 0) {
    return call.fail(FLINCH_ERROR_OUT_OF_MEMORY, "the world knows " +
                                                     std::to_string(World::kMaxThreatKinds) +
                                                     " kinds of threat already; '" +
                                                     std::string(name) + "' is not one of them");
  }
  // A ball the scene has retired keeps its kind for the host to read back.
  if (world.scene().has_threat(t->scene_id)) {
    const Status s = world.scene().set_threat_kind(t->scene_id, id);
    if (!s.ok()) return call.fail(to_flinch_result(s.error().code), s.error().message);
  }
  t->kind = id;
  kept.keep();
  return FLINCH_OK;
}

flinch_result set_gravity(Call& call, World& world, const flinch_threat& handle, float gravity) {
  ThreatEntry* t = find_threat(call, world, handle);
  if (t == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  if (auto bad = first_non_finite(&gravity, 1, "gravity")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  const AxesConversion& axes = world.axes();
  const float metres = axes.length_to_flinch(gravity);
  if (const FieldLimit& limit = ThreatDef::kGravityLimit; !limit.admits(metres)) {
    return call.fail(
        FLINCH_ERROR_INVALID_ARGUMENT,
        "gravity is " + number_text(gravity) + " host units/s² (" + number_text(metres) +
            " m/s²); it must be within [" + number_text(axes.length_to_host(limit.lowest.value())) +
            ", " + number_text(axes.length_to_host(limit.highest.value())) + "] host units/s² (" +
            limit.lowest.text() + " to " + limit.highest.text() + " m/s², downward)");
  }
  // A ball the scene has retired no longer flies: nothing to change.
  if (!world.scene().has_threat(t->scene_id)) return FLINCH_OK;
  const Status s = world.scene().set_threat_gravity(t->scene_id, metres);
  if (!s.ok()) return call.fail(to_flinch_result(s.error().code), s.error().message);
  t->last.gravity = metres;
  return FLINCH_OK;
}

}  // namespace
}  // namespace flinch::capi

using flinch::capi::Call;
using flinch::capi::ThreatEntry;
using flinch::capi::with_world;
using flinch::capi::World;

flinch_threat_def flinch_default_threat_def(void) {
  const flinch::ThreatDef ball;
  flinch_threat_def def{};
  for (int i = 0; i < 3; ++i) {
    def.position[i] = 0.0f;
    def.velocity[i] = 0.0f;
  }
  def.mass = ball.mass;
  def.radius = ball.radius;
  def.restitution = ball.restitution;
  def.internal_value = flinch::capi::kThreatDefCookie;
  return def;
}

flinch_result flinch_threat_spawn(flinch_world world, const flinch_threat_def* def,
                                  flinch_threat* out_threat) {
  return with_world(world, "flinch_threat_spawn", [&](Call& call, World& w) {
    return flinch::capi::spawn(call, w, def, flinch::ThreatFlight{}, out_threat);
  });
}

flinch_result flinch_threat_spawn_hosted(flinch_world world, const flinch_threat_def* def,
                                         flinch_threat_contact contact, flinch_threat* out_threat) {
  return with_world(world, "flinch_threat_spawn_hosted", [&](Call& call, World& w) {
    const uint32_t bits = flinch::capi::enum_bits(contact);
    if (bits != FLINCH_CONTACT_BY_FLINCH && bits != FLINCH_CONTACT_BY_HOST) {
      if (out_threat != nullptr) *out_threat = flinch_threat{0, 0};
      return call.fail(
          FLINCH_ERROR_INVALID_ARGUMENT,
          "contact is " + std::to_string(bits) +
              "; it must be FLINCH_CONTACT_BY_FLINCH (0) or FLINCH_CONTACT_BY_HOST (1)");
    }
    const flinch::ThreatFlight flight{true, bits == FLINCH_CONTACT_BY_HOST};
    return flinch::capi::spawn(call, w, def, flight, out_threat);
  });
}

flinch_result flinch_threat_update(flinch_world world, flinch_threat threat,
                                   const float position[3], const float velocity[3]) {
  return with_world(world, "flinch_threat_update", [&](Call& call, World& w) {
    return flinch::capi::update(call, w, threat, position, velocity);
  });
}

flinch_result flinch_threat_destroy(flinch_world world, flinch_threat threat) {
  return with_world(world, "flinch_threat_destroy", [&](Call& call, World& w) {
    ThreatEntry* t = flinch::capi::find_threat(call, w, threat);
    if (t == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
    // A ball a character holds in its physics world leaves once it flies free; one the scene
    // already retired is simply forgotten.
    if (w.scene().has_threat(t->scene_id)) (void)w.scene().remove_threat_when_free(t->scene_id);
    (void)w.scene().release_threat_id(t->scene_id);
    w.threats().erase(threat);
    return FLINCH_OK;
  });
}

flinch_result flinch_threat_get_state(flinch_world world, flinch_threat threat,
                                      flinch_threat_state* out_state) {
  return with_world(world, "flinch_threat_get_state", [&](Call& call, World& w) {
    const ThreatEntry* t = flinch::capi::find_threat(call, w, threat);
    if (t == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
    if (out_state == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_state is NULL");
    w.axes().to_host(t->last.position, out_state->position);
    w.axes().to_host(t->last.velocity, out_state->velocity);
    out_state->in_flight = t->in_flight ? 1 : 0;
    return FLINCH_OK;
  });
}

flinch_result flinch_threat_set_kind(flinch_world world, flinch_threat threat, const char* kind) {
  return with_world(world, "flinch_threat_set_kind", [&](Call& call, World& w) {
    return flinch::capi::set_kind(call, w, threat, kind);
  });
}

flinch_result flinch_threat_get_kind(flinch_world world, flinch_threat threat,
                                     const char** out_kind) {
  return with_world(world, "flinch_threat_get_kind", [&](Call& call, World& w) {
    const ThreatEntry* t = flinch::capi::find_threat(call, w, threat);
    if (t == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
    if (out_kind == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_kind is NULL");
    *out_kind = w.kind_name(t->kind).c_str();
    return FLINCH_OK;
  });
}

flinch_result flinch_threat_set_gravity(flinch_world world, flinch_threat threat, float gravity) {
  return with_world(world, "flinch_threat_set_gravity", [&](Call& call, World& w) {
    return flinch::capi::set_gravity(call, w, threat, gravity);
  });
}
