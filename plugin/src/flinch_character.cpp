// SPDX-License-Identifier: MIT
// The C ABI's character functions: create (host skeleton → retargeter, library and classifier
// checks, the scene's controller), destroy, state, pose, placement and host hits.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "abi_call.h"
#include "axes.h"
#include "flinch/flinch.h"
#include "host_rig.h"
#include "runtime/anim/humanoid.h"
#include "runtime/body/sized_body.h"
#include "runtime/control/hit_reactions.h"
#include "world.h"

namespace flinch::capi {
namespace {

// Set by flinch_default_character_def and checked on create. 'FLCH' in ASCII.
constexpr int32_t kCharacterDefCookie = 0x464C4348;

// The C enum is the runtime's role order: a role map index is a Role.
static_assert(FLINCH_ROLE_COUNT == kRoleCount);
static_assert(FLINCH_ROLE_PELVIS == index_of(Role::kPelvis));
static_assert(FLINCH_ROLE_HEAD == index_of(Role::kHead));
static_assert(FLINCH_ROLE_HAND_L == index_of(Role::kHandL));
static_assert(FLINCH_ROLE_HAND_R == index_of(Role::kHandR));
static_assert(FLINCH_ROLE_TOE_L == index_of(Role::kToeL));
static_assert(FLINCH_ROLE_TOE_R == index_of(Role::kToeR));

// Largest distance of a character's position from the ground plane. [Units: m]
constexpr float kGroundTolerance = 1e-3f;

CharacterEntry* find_character(Call& call, World& world, const flinch_character& handle) {
  CharacterEntry* entry = world.characters().find(handle);
  if (entry == nullptr) {
    call.fail(FLINCH_ERROR_INVALID_HANDLE, world.characters().describe_invalid(handle));
  }
  return entry;
}

flinch_result read_controller(Call& call, const flinch_character_def& def, ControllerDef& out) {
  struct Field {
    float value;
    const FieldLimit& limit;  // The runtime's (ControllerDef), in the same units as the ABI's.
    const char* name;
  };
  const Field fields[] = {
      {def.recognition_horizon, ControllerDef::kRecognitionHorizonLimit,
       "def->recognition_horizon"},
      {def.reaction_delay, ControllerDef::kReactionDelayLimit, "def->reaction_delay"},
      {def.selection_noise, ControllerDef::kSelectionNoiseLimit, "def->selection_noise"},
      {def.failure_rate, ControllerDef::kFailureRateLimit, "def->failure_rate"},
  };
  for (const Field& f : fields) {
    if (auto bad = outside_limit(f.value, f.limit, f.name)) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
    }
  }
  if (def.anticipate != 0 && def.anticipate != 1) {
    return call.fail(
        FLINCH_ERROR_INVALID_ARGUMENT,
        "def->anticipate is " + std::to_string(def.anticipate) + "; it must be 0 or 1");
  }
  out.recognition_horizon_s = def.recognition_horizon;
  out.reaction_delay_s = def.reaction_delay;
  out.selection_noise = def.selection_noise;
  out.failure_rate = def.failure_rate;
  out.seed = def.seed;
  out.anticipate = def.anticipate == 1;
  if (const Status s = out.validate(); !s.ok()) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, s.error().message);
  }
  return FLINCH_OK;
}

// The character's frame in the scene: the host's yaw about its up axis, converted, and the
// ground point.
flinch_result read_placement(Call& call, const flinch_character_def& def,
                             const AxesConversion& axes, Transform& out) {
  if (auto bad = first_non_finite(def.position, 3, "def->position")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  if (auto bad = first_non_finite(&def.yaw, 1, "def->yaw")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  const Vec3 position = axes.to_flinch(def.position);
  if (std::abs(position.y()) > kGroundTolerance) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "def->position is " + number_text(axes.length_to_host(position.y())) +
                         " (host units) off the ground along the host's up axis; a character "
                         "stands on the ground (up component 0)");
  }
  const Quat host_yaw(Eigen::AngleAxisf(def.yaw, axes.host_up()));
  out.rotation = axes.rotation_to_flinch(host_yaw).normalized();
  out.translation = position;
  return FLINCH_OK;
}

flinch_result create(Call& call, World& world, const flinch_character_def* def,
                     flinch_character* out) {
  if (out == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_character is NULL");
  *out = flinch_character{0, 0};
  if (def == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "def is NULL");
  if (def->internal_value != kCharacterDefCookie) {
    return call.fail(FLINCH_ERROR_UNINITIALIZED_DEF,
                     "def was not initialised by flinch_default_character_def() (its "
                     "internal_value is wrong)");
  }
  Context& context = call.context();
  LibraryEntry* library = context.libraries().find(def->library);
  if (library == nullptr) {
    return call.fail(FLINCH_ERROR_INVALID_HANDLE,
                     "def->library: " + context.libraries().describe_invalid(def->library));
  }
  ClassifierEntry* classifier = context.classifiers().find(def->classifier);
  if (classifier == nullptr) {
    return call.fail(FLINCH_ERROR_INVALID_HANDLE,
                     "def->classifier: " + context.classifiers().describe_invalid(def->classifier));
  }
  if (const Status fits = check_pair(*classifier, *library); !fits.ok()) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "def->classifier does not fit def->library: " + fits.error().message);
  }
  Transform placement;
  if (const flinch_result r = read_placement(call, *def, world.axes(), placement); r != FLINCH_OK) {
    return r;
  }
  if (const char* bad = non_finite_name(def->idle_phase); bad != nullptr) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, std::string("def->idle_phase is ") + bad);
  }
  if (def->idle_phase < 0.0f) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "def->idle_phase is " + number_text(def->idle_phase) + " s; it must be >= 0");
  }
  ControllerDef controller;
  if (const flinch_result r = read_controller(call, *def, controller); r != FLINCH_OK) return r;
  std::optional<CharacterRig> rig;
  if (const flinch_result r = build_host_rig(call, *def, world.axes(), library->library, rig);
      r != FLINCH_OK) {
    return r;
  }
  // The character's body on the library with the classifier's response model (the physics and
  // damage the classifier was baked with), at the host skeleton's size and proportions: built by
  // the first character of that skeleton, shared.
  const Result<CharacterBody*> body =
      classifier->body_for(def->library, *library, context.libraries(),
                           rig->retargeter.canonical_offsets(), context.memory());
  if (!body.ok()) return call.fail(to_flinch_result(body.error().code), body.error().message);
  if (!(*body)->proportions_refused.empty() && (*body)->users == 0) {
    const std::string message =
        std::string(call.function()) + ": the skeleton's proportions make no body (" +
        (*body)->proportions_refused + "); the character has the library's, at its size";
    context.log(FLINCH_LOG_WARNING, message.c_str());
  }
  // The library's proportions keep the host's frame the canonical one (scaled); a skeleton of
  // its own proportions stands its rest pose on the ground.
  const std::optional<SizedBody>& sized = (*body)->sized;
  rig->ground_offset =
      sized && !sized->library_proportions
          ? rest_ground_offset(sized->library.skeleton(), sized->body, rig->retargeter)
          : (*body)->floor_lift - rig->retargeter.rest_floor_height();
  CharacterAssets assets;
  assets.library = &(*body)->clips();
  assets.body = &(*body)->body();
  assets.classifier = &classifier->classifier;
  assets.what_if = &(*body)->what_if;
  // A world full of kinds leaves the character the default kind, which it always takes. The
  // name is kept once the character is.
  NewKind kind(world, classifier->kind());
  assets.kind = kind.id();
  // The scene refuses a character beyond its slots (kOutOfMemory), which is the world's limit.
  const Result<SlotId> id =
      world.scene().add_character(assets, controller, placement, def->idle_phase);
  if (!id.ok()) {
    return call.fail(to_flinch_result(id.error().code),
                     "cannot add the character to the world: " + id.error().message);
  }
  try {
    *out = world.characters().emplace(*id, context.memory(), *id, std::move(*rig), *library,
                                      *classifier, **body);
  } catch (...) {
    (void)world.scene().remove_character(*id);
    throw;
  }
  kind.keep();
  return FLINCH_OK;
}

flinch_result add_classifier(Call& call, World& world, const flinch_character& handle,
                             const flinch_classifier& cls) {
  CharacterEntry* c = find_character(call, world, handle);
  if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  Context& context = call.context();
  ClassifierEntry* classifier = context.classifiers().find(cls);
  if (classifier == nullptr) {
    return call.fail(FLINCH_ERROR_INVALID_HANDLE,
                     "cls: " + context.classifiers().describe_invalid(cls));
  }
  const std::string& kind = classifier->kind();
  const std::string what = "the classifier of kind '" + kind + "'";
  if (const Status fits = check_pair(*classifier, *c->library); !fits.ok()) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     what + " does not fit the character's library: " + fits.error().message);
  }
  // The controller refuses a kind it has and a physics that is not its own, naming them.
  NewKind kept(world, kind);
  const uint32_t id = kept.id();
  if (id == 0) {
    return call.fail(FLINCH_ERROR_OUT_OF_MEMORY,
                     "the world knows " + std::to_string(World::kMaxThreatKinds) +
                         " kinds of threat already; '" + kind + "' is not one of them");
  }
  c->kind_classifiers.reserve(c->kind_classifiers.size() + 1);
  const Status added = world.scene().add_threat_kind(
      c->scene_id, ThreatKindAssets{id, &classifier->classifier, &classifier->response_model});
  if (!added.ok()) {
    return call.fail(to_flinch_result(added.error().code),
                     "cannot add " + what + " to the character (its own is of kind '" +
                         c->classifier->kind() + "'): " + added.error().message);
  }
  c->kind_classifiers.push_back(classifier);  // reserved: cannot throw
  ++classifier->users;
  kept.keep();
  return FLINCH_OK;
}

// `space_value` holds the enum argument's bits: a host may pass any integer, and copying an enum
// argument that holds none of its enumerators is undefined behaviour in C++ (UBSan reports it).
flinch_result get_pose(Call& call, World& world, const flinch_character& handle,
                       uint32_t space_value, flinch_transform* out_joints, uint32_t joint_capacity,
                       uint32_t* out_joint_count) {
  CharacterEntry* c = find_character(call, world, handle);
  if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  if (space_value != FLINCH_POSE_LOCAL && space_value != FLINCH_POSE_MODEL) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "space is " + std::to_string(space_value) +
                         "; it must be FLINCH_POSE_LOCAL (0) or FLINCH_POSE_MODEL (1)");
  }
  const QueryOutputs outputs{.array = out_joints,
                             .array_name = "out_joints",
                             .capacity = joint_capacity,
                             .capacity_name = "joint_capacity",
                             .size = out_joint_count,
                             .size_name = "out_joint_count",
                             .asks_for = "count"};
  if (const flinch_result r = check_query_outputs(call, outputs); r != FLINCH_OK) return r;
  const auto count = static_cast<uint32_t>(c->local.size());
  if (out_joint_count != nullptr) *out_joint_count = count;
  if (out_joints == nullptr) return FLINCH_OK;
  if (joint_capacity < count) {
    return call.fail(FLINCH_ERROR_BUFFER_TOO_SMALL,
                     "joint_capacity " + std::to_string(joint_capacity) +
                         " is too small: the character's skeleton has " + std::to_string(count) +
                         " joints");
  }
  const bool model = space_value == FLINCH_POSE_MODEL;
  const CharacterController* controller = world.scene().character(c->scene_id);
  if (c->follows_host && controller != nullptr && controller->passing_through()) {
    // Nothing of Flinch's plays: the host's own pose goes back as it came, bit for bit.
    if (model) c->base_model_in_host_axes();
    const Vector<flinch_transform>& given = model ? c->base_host_model : c->base_host;
    std::copy(given.begin(), given.end(), out_joints);
    return FLINCH_OK;
  }
  const Result<const Pose*> pose = world.scene().character_pose(c->scene_id);
  if (!pose.ok()) return call.fail(to_flinch_result(pose.error().code), pose.error().message);
  c->host_pose(**pose, model);
  const Vector<Transform>& joints = model ? c->model : c->local;
  for (uint32_t j = 0; j < count; ++j) world.axes().to_host(joints[j], out_joints[j]);
  return FLINCH_OK;
}

// `threat` null: a body of the host's own, not a threat of the world.
flinch_result report_hit(Call& call, World& world, const flinch_character& handle,
                         const flinch_threat* threat, uint32_t host_joint_index,
                         const float point[3], const float impulse[3]) {
  CharacterEntry* c = find_character(call, world, handle);
  if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  SlotId threat_id = 0;
  if (threat != nullptr) {
    const ThreatEntry* t = world.threats().find(*threat);
    if (t == nullptr) {
      return call.fail(FLINCH_ERROR_INVALID_HANDLE, world.threats().describe_invalid(*threat));
    }
    // A ball the scene has retired (at rest, or too old) hit all the same, but no longer flies.
    if (t->in_flight) threat_id = t->scene_id;
  }
  if (point == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "point is NULL");
  if (impulse == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "impulse is NULL");
  const auto count = static_cast<uint32_t>(c->rig.joint_role.size());
  if (host_joint_index >= count) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "host_joint_index " + std::to_string(host_joint_index) +
                         " is out of range: the character's skeleton has " + std::to_string(count) +
                         " joints");
  }
  if (auto bad = first_non_finite(point, 3, "point")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  if (auto bad = first_non_finite(impulse, 3, "impulse")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  const int role = c->rig.joint_role[host_joint_index];
  if (role < 0) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "host joint " + std::to_string(host_joint_index) + " '" +
                         std::string(c->rig.names[host_joint_index]) +
                         "' plays no role, and neither does any of its ancestors: it is not part "
                         "of the body Flinch simulates");
  }
  const Vec3 point_flinch = world.axes().to_flinch(point);
  const Vec3 impulse_flinch = world.axes().to_flinch(impulse);
  if (auto bad = first_non_finite(impulse_flinch.data(), 3, "impulse (in N s)")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad + ": it overflows");
  }
  if (!Scene::kReportedImpulseLimit.admits(impulse_flinch.norm())) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "impulse has a magnitude of " + number_text(impulse_flinch.norm()) +
                         " N s; it must be at most " + Scene::kReportedImpulseLimit.highest.text() +
                         " N s");
  }
  const Status s =
      world.scene().report_hit(c->scene_id, role_at(role), point_flinch, impulse_flinch, threat_id);
  if (!s.ok()) return call.fail(to_flinch_result(s.error().code), s.error().message);
  world.collect_events();
  return FLINCH_OK;
}

flinch_result get_up(Call& call, World& world, const flinch_character& handle) {
  CharacterEntry* c = find_character(call, world, handle);
  if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  const Status s = world.scene().get_up(c->scene_id);
  if (!s.ok()) return call.fail(to_flinch_result(s.error().code), s.error().message);
  world.collect_events();
  return FLINCH_OK;
}

flinch_result set_reactions(Call& call, World& world, const flinch_character& handle,
                            const flinch_library& lib) {
  CharacterEntry* c = find_character(call, world, handle);
  if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  LibraryEntry* reactions = nullptr;
  if (lib.generation != 0) {  // the null handle removes them
    reactions = call.context().libraries().find(lib);
    if (reactions == nullptr) {
      return call.fail(FLINCH_ERROR_INVALID_HANDLE,
                       "reactions: " + call.context().libraries().describe_invalid(lib));
    }
  }
  // Authored on the library's skeleton, they play on the character's (sized) one.
  std::optional<Library> sized;
  if (reactions != nullptr) {
    if (auto fits = HitReactions::create(reactions->library, c->library->library.skeleton());
        !fits.ok()) {
      return call.fail(to_flinch_result(fits.error().code), "reactions: " + fits.error().message);
    }
    if (const std::optional<SizedBody>& body = c->body->sized) {
      auto resized = library_on(reactions->library, body->library.skeleton(), body->root_scale,
                                call.context().memory());
      if (!resized.ok()) {
        return call.fail(to_flinch_result(resized.error().code),
                         "reactions: " + resized.error().message);
      }
      sized.emplace(std::move(resized).value());
    }
  }
  // The controller lets go of the old ones before they move.
  (void)world.scene().set_reactions(c->scene_id, nullptr);
  c->sized_reactions = std::move(sized);
  const Library* playing = nullptr;
  if (reactions != nullptr) {
    playing = c->sized_reactions ? &*c->sized_reactions : &reactions->library;
  }
  const Status s = world.scene().set_reactions(c->scene_id, playing);
  if (c->reactions != nullptr) --c->reactions->users;
  c->reactions = s.ok() ? reactions : nullptr;
  if (c->reactions != nullptr) ++c->reactions->users;
  if (!s.ok()) {
    return call.fail(to_flinch_result(s.error().code), "reactions: " + s.error().message);
  }
  return FLINCH_OK;
}

// A placement from the host: a rotation about its up axis and a point on the ground.
flinch_result set_placement(Call& call, World& world, const flinch_character& handle,
                            const flinch_transform* placement) {
  CharacterEntry* c = find_character(call, world, handle);
  if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  if (placement == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "placement is NULL");
  if (auto bad = first_non_finite(placement->translation, 3, "placement->translation")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  if (auto bad = first_non_finite(placement->rotation, 4, "placement->rotation")) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, *bad);
  }
  const Transform flinch_placement = world.axes().to_flinch(*placement);
  if (std::abs(flinch_placement.translation.y()) > kGroundTolerance) {
    return call.fail(
        FLINCH_ERROR_INVALID_ARGUMENT,
        "placement->translation is " +
            number_text(world.axes().length_to_host(flinch_placement.translation.y())) +
            " (host units) off the ground along the host's up axis; a character "
            "stands on the ground (up component 0)");
  }
  const Status s = world.scene().set_character_placement(c->scene_id, flinch_placement);
  if (!s.ok()) {
    return call.fail(to_flinch_result(s.error().code), "placement: " + s.error().message);
  }
  world.collect_events();
  return FLINCH_OK;
}

flinch_result set_base_pose(Call& call, World& world, const flinch_character& handle,
                            const flinch_transform* joints, uint32_t joint_count) {
  CharacterEntry* c = find_character(call, world, handle);
  if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  if (joints == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "joints is NULL");
  const auto count = static_cast<uint32_t>(c->rig.parents.size());
  if (joint_count != count) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "joint_count is " + std::to_string(joint_count) +
                         "; the character's skeleton has " + std::to_string(count) + " joints");
  }
  // Checked whole before anything is kept: a bad joint changes nothing. A quick pass first; the
  // one that names the bad value runs only when it finds one.
  bool all_good = true;
  for (uint32_t j = 0; j < count && all_good; ++j) {
    const flinch_transform& t = joints[j];
    const float n2 = t.rotation[0] * t.rotation[0] + t.rotation[1] * t.rotation[1] +
                     t.rotation[2] * t.rotation[2] + t.rotation[3] * t.rotation[3];
    // |n - 1| <= 1e-3 as a squared norm: (1 ± 1e-3)^2. NaN and infinities fail the comparison.
    all_good = std::isfinite(t.translation[0]) && std::isfinite(t.translation[1]) &&
               std::isfinite(t.translation[2]) && n2 >= 0.998001f && n2 <= 1.002001f;
  }
  for (uint32_t j = 0; j < count && !all_good; ++j) {
    const flinch_transform& t = joints[j];
    auto named = [&](const std::string& what) {
      return "joints[" + std::to_string(j) + "] (joint '" + std::string(c->rig.names[j]) + "') " +
             what;
    };
    if (auto bad = first_non_finite(t.translation, 3, "translation")) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, named(*bad));
    }
    if (auto bad = first_non_finite(t.rotation, 4, "rotation")) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, named(*bad));
    }
    const float norm = std::sqrt(t.rotation[0] * t.rotation[0] + t.rotation[1] * t.rotation[1] +
                                 t.rotation[2] * t.rotation[2] + t.rotation[3] * t.rotation[3]);
    if (!(std::abs(norm - 1.0f) <= 1e-3f)) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                       named("has a rotation of length " + number_text(norm) +
                             "; it must be a unit quaternion (x, y, z, w) within 1e-3"));
    }
  }
  const CharacterController* controller = world.scene().character(c->scene_id);
  Status s;
  if (controller != nullptr && !controller->needs_host_rotations()) {
    // Passing through with nothing near: Flinch looks at the pelvis only (the broadphase).
    s = world.scene().set_character_host_root(c->scene_id, c->canonical_root(joints, world.axes()));
  } else {
    for (uint32_t j = 0; j < count; ++j) c->base_flinch[j] = world.axes().to_flinch(joints[j]);
    c->canonical_base_pose();
    s = world.scene().set_character_host_pose(c->scene_id, c->scaled);
  }
  if (!s.ok()) return call.fail(to_flinch_result(s.error().code), s.error().message);
  c->base_host.assign(joints, joints + count);
  return FLINCH_OK;
}

flinch_result set_animation_source(Call& call, World& world, const flinch_character& handle,
                                   uint32_t source_value) {
  CharacterEntry* c = find_character(call, world, handle);
  if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  if (source_value != FLINCH_ANIMATION_FLINCH_IDLE && source_value != FLINCH_ANIMATION_HOST_POSE) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "source is " + std::to_string(source_value) +
                         "; it must be FLINCH_ANIMATION_FLINCH_IDLE (0) or "
                         "FLINCH_ANIMATION_HOST_POSE (1)");
  }
  const bool follow = source_value == FLINCH_ANIMATION_HOST_POSE;
  if (follow && c->base_host.empty()) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "source is FLINCH_ANIMATION_HOST_POSE but the character has no base pose "
                     "yet; call flinch_character_set_base_pose first");
  }
  const Status s = world.scene().set_character_follows_host(c->scene_id, follow);
  if (!s.ok()) return call.fail(to_flinch_result(s.error().code), s.error().message);
  c->follows_host = follow;
  return FLINCH_OK;
}

flinch_character_state to_c(ControllerState state) {
  switch (state) {
    case ControllerState::kIdle:
      return FLINCH_CHARACTER_IDLE;
    case ControllerState::kAnticipate:
      return FLINCH_CHARACTER_ANTICIPATING;
    case ControllerState::kRespond:
      return FLINCH_CHARACTER_RESPONDING;
    case ControllerState::kRecover:
      return FLINCH_CHARACTER_RECOVERING;
    case ControllerState::kKnockedDown:
      return FLINCH_CHARACTER_KNOCKED_DOWN;
  }
  return FLINCH_CHARACTER_IDLE;
}

}  // namespace
}  // namespace flinch::capi

using flinch::capi::Call;
using flinch::capi::CharacterEntry;
using flinch::capi::with_world;
using flinch::capi::World;

flinch_character_def flinch_default_character_def(void) {
  const flinch::ControllerDef controller;
  flinch_character_def def{};
  def.library = flinch_library{0, 0};
  def.classifier = flinch_classifier{0, 0};
  def.joint_count = 0;
  def.joint_names = nullptr;
  def.joint_parents = nullptr;
  def.bind_pose = nullptr;
  def.role_map = nullptr;
  def.position[0] = def.position[1] = def.position[2] = 0.0f;
  def.yaw = 0.0f;
  def.idle_phase = 0.0f;
  def.recognition_horizon = controller.recognition_horizon_s;
  def.reaction_delay = controller.reaction_delay_s;
  def.selection_noise = controller.selection_noise;
  def.failure_rate = controller.failure_rate;
  def.seed = controller.seed;
  def.anticipate = controller.anticipate ? 1 : 0;
  def.internal_value = flinch::capi::kCharacterDefCookie;
  return def;
}

flinch_result flinch_character_create(flinch_world world, const flinch_character_def* def,
                                      flinch_character* out_character) {
  return with_world(world, "flinch_character_create", [&](Call& call, World& w) {
    return flinch::capi::create(call, w, def, out_character);
  });
}

flinch_result flinch_character_destroy(flinch_world world, flinch_character character) {
  return with_world(world, "flinch_character_destroy", [&](Call& call, World& w) {
    CharacterEntry* c = flinch::capi::find_character(call, w, character);
    if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
    // Its events are converted while its handle is still known.
    w.collect_events();
    const flinch::Status s = w.scene().remove_character(c->scene_id);
    if (!s.ok())
      return call.fail(flinch::capi::to_flinch_result(s.error().code), s.error().message);
    w.characters().erase(character);
    return FLINCH_OK;
  });
}

flinch_result flinch_character_get_state(flinch_world world, flinch_character character,
                                         flinch_character_state* out_state) {
  return with_world(world, "flinch_character_get_state", [&](Call& call, World& w) {
    CharacterEntry* c = flinch::capi::find_character(call, w, character);
    if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
    if (out_state == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_state is NULL");
    const flinch::Result<flinch::ControllerState> state = w.scene().character_state(c->scene_id);
    if (!state.ok()) {
      return call.fail(flinch::capi::to_flinch_result(state.error().code), state.error().message);
    }
    *out_state = flinch::capi::to_c(*state);
    return FLINCH_OK;
  });
}

flinch_result flinch_character_get_pose(flinch_world world, flinch_character character,
                                        flinch_pose_space space, flinch_transform* out_joints,
                                        uint32_t joint_capacity, uint32_t* out_joint_count) {
  const uint32_t space_value = flinch::capi::enum_bits(space);
  return with_world(world, "flinch_character_get_pose", [&](Call& call, World& w) {
    return flinch::capi::get_pose(call, w, character, space_value, out_joints, joint_capacity,
                                  out_joint_count);
  });
}

flinch_result flinch_character_get_placement(flinch_world world, flinch_character character,
                                             flinch_transform* out_placement) {
  return with_world(world, "flinch_character_get_placement", [&](Call& call, World& w) {
    CharacterEntry* c = flinch::capi::find_character(call, w, character);
    if (c == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
    if (out_placement == nullptr) {
      return call.fail(FLINCH_ERROR_NULL_POINTER, "out_placement is NULL");
    }
    const flinch::Result<flinch::Transform> placement = w.scene().character_placement(c->scene_id);
    if (!placement.ok()) {
      return call.fail(flinch::capi::to_flinch_result(placement.error().code),
                       placement.error().message);
    }
    w.axes().to_host(*placement, *out_placement);
    return FLINCH_OK;
  });
}

flinch_result flinch_character_set_placement(flinch_world world, flinch_character character,
                                             const flinch_transform* placement) {
  return with_world(world, "flinch_character_set_placement", [&](Call& call, World& w) {
    return flinch::capi::set_placement(call, w, character, placement);
  });
}

flinch_result flinch_character_set_base_pose(flinch_world world, flinch_character character,
                                             const flinch_transform* joints, uint32_t joint_count) {
  return with_world(world, "flinch_character_set_base_pose", [&](Call& call, World& w) {
    return flinch::capi::set_base_pose(call, w, character, joints, joint_count);
  });
}

flinch_result flinch_character_set_animation_source(flinch_world world, flinch_character character,
                                                    flinch_animation_source source) {
  const uint32_t source_value = flinch::capi::enum_bits(source);
  return with_world(world, "flinch_character_set_animation_source", [&](Call& call, World& w) {
    return flinch::capi::set_animation_source(call, w, character, source_value);
  });
}

flinch_result flinch_character_report_hit(flinch_world world, flinch_character character,
                                          uint32_t host_joint_index, const float point[3],
                                          const float impulse[3]) {
  return with_world(world, "flinch_character_report_hit", [&](Call& call, World& w) {
    return flinch::capi::report_hit(call, w, character, nullptr, host_joint_index, point, impulse);
  });
}

flinch_result flinch_character_get_up(flinch_world world, flinch_character character) {
  return with_world(world, "flinch_character_get_up",
                    [&](Call& call, World& w) { return flinch::capi::get_up(call, w, character); });
}

flinch_result flinch_character_set_reactions(flinch_world world, flinch_character character,
                                             flinch_library reactions) {
  return with_world(world, "flinch_character_set_reactions", [&](Call& call, World& w) {
    return flinch::capi::set_reactions(call, w, character, reactions);
  });
}

flinch_result flinch_character_report_threat_hit(flinch_world world, flinch_character character,
                                                 flinch_threat threat, uint32_t host_joint_index,
                                                 const float point[3], const float impulse[3]) {
  return with_world(world, "flinch_character_report_threat_hit", [&](Call& call, World& w) {
    return flinch::capi::report_hit(call, w, character, &threat, host_joint_index, point, impulse);
  });
}

flinch_result flinch_character_add_classifier(flinch_world world, flinch_character character,
                                              flinch_classifier cls) {
  return with_world(world, "flinch_character_add_classifier", [&](Call& call, World& w) {
    return flinch::capi::add_classifier(call, w, character, cls);
  });
}
