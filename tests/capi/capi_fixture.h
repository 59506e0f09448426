// SPDX-License-Identifier: MIT
// Fixture helpers for tests that drive a whole world through the C ABI, as a host would: a
// context with the committed default library (assets/default.flib) and classifier
// (assets/default.fcls), a world in a chosen host convention, a character built from the
// library's own skeleton read back through the ABI (as a host without a rig of its own does),
// and a helper that throws a ball at a given height from a given direction and steps until
// events arrive.
//
// The conversion between Flinch's frame and a host's is done here independently of the plugin
// (rotation matrices, R_host = M R M^T), so that tests can state a scenario once in Flinch's frame
// and check that every convention sees the same thing.
#pragma once

#include <doctest/doctest.h>
#include <flinch/flinch.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <new>
#include <numbers>
#include <string>
#include <vector>

#include "runtime/anim/humanoid.h"
#include "runtime/anim/library.h"
#include "runtime/anim/skeleton.h"
#include "runtime/io/library_archive.h"
#include "support/default_library.h"
#include "support/require_ok.h"

namespace flinch::capi_testing {

using Vec3f = Eigen::Vector3f;
using Quatf = Eigen::Quaternionf;

// ---- assets -------------------------------------------------------------------------------------

/// assets/default.flib and assets/default.fcls, read once.
// A tiny library archive that is not the default one: "idle" (31 frames at 30 Hz, 1 s) and
// "duck_front" (11 frames, 1/3 s), each a constant pose on the canonical skeleton (an idle
// loop's last frame must equal its first).
inline flinch::RawClip constant_clip(const char* name, int frames, bool idle) {
  flinch::RawClip clip;
  clip.name = name;
  clip.frame_rate = 30.0f;
  clip.looping = idle;
  clip.tags.is_idle = idle;
  if (!idle) {
    clip.tags.region = flinch::Region::kHead;
    clip.tags.direction = flinch::Direction::kFront;
    clip.tags.action = "duck";
  }
  clip.root_translations.assign(static_cast<size_t>(frames), flinch::Vec3(0.0f, 0.95f, 0.0f));
  clip.rotations.assign(static_cast<size_t>(frames) * flinch::kRoleCount, flinch::Quat::Identity());
  return clip;
}

// A host allocator that counts, checks that every free matches an allocation (same size and
// alignment), and can be told to fail after a number of allocations.
struct CountingAllocator {
  std::map<void*, std::pair<size_t, size_t>> live;
  size_t allocations = 0;
  size_t frees = 0;
  size_t mismatched_frees = 0;
  size_t fail_after = SIZE_MAX;  // Allocations allowed before alloc returns NULL.

  size_t live_bytes() const {
    size_t total = 0;
    for (const auto& [ptr, block] : live) total += block.first;
    return total;
  }

  static void* alloc(void* user_data, size_t size, size_t alignment) {
    auto* self = static_cast<CountingAllocator*>(user_data);
    if (self->allocations >= self->fail_after) return nullptr;
    void* ptr = ::operator new (size, std::align_val_t{alignment});
    ++self->allocations;
    self->live[ptr] = {size, alignment};
    return ptr;
  }

  static void free(void* user_data, void* ptr, size_t size, size_t alignment) {
    auto* self = static_cast<CountingAllocator*>(user_data);
    ++self->frees;
    const auto it = self->live.find(ptr);
    if (it == self->live.end() || it->second != std::make_pair(size, alignment)) {
      ++self->mismatched_frees;
      return;  // Not ours, or freed with the wrong size: leak it rather than corrupt the heap.
    }
    self->live.erase(it);
    ::operator delete (ptr, size, std::align_val_t{alignment});
  }

  void install(flinch_context_def& def) {
    def.alloc = &CountingAllocator::alloc;
    def.free = &CountingAllocator::free;
    def.user_data = this;
  }

  /// A context with the default def whose every allocation goes through this allocator.
  flinch_context create_context() {
    flinch_context_def def = flinch_default_context_def();
    install(def);
    flinch_context ctx{};
    REQUIRE_MESSAGE(flinch_context_create(&def, &ctx) == FLINCH_OK, flinch_last_create_error());
    return ctx;
  }
};

inline std::vector<std::byte> two_clip_library_archive() {
  flinch::RawLibrary raw;
  auto skeleton = flinch::make_canonical_skeleton(flinch::default_canonical_offsets());
  REQUIRE(skeleton.ok());
  raw.skeleton = skeleton->to_raw();
  raw.clips.push_back(constant_clip("idle", 31, true));
  raw.clips.push_back(constant_clip("duck_front", 11, false));
  auto library = flinch::Library::build(raw);
  REQUIRE_OK(library);
  return flinch::save_library(*library);
}

inline const std::vector<std::byte>& default_flib() {
  static const std::vector<std::byte> bytes =
      flinch::testing::read_source_file("assets/default.flib");
  REQUIRE_MESSAGE(!bytes.empty(), "assets/default.flib is missing");
  return bytes;
}
inline const std::vector<std::byte>& default_fcls() {
  static const std::vector<std::byte> bytes =
      flinch::testing::read_source_file("assets/default.fcls");
  REQUIRE_MESSAGE(!bytes.empty(), "assets/default.fcls is missing");
  return bytes;
}

inline bool contains(const char* text, const char* part) {
  return text != nullptr && std::string(text).find(part) != std::string::npos;
}

// ---- host conventions, converted by the test itself
// ----------------------------------------------

/// A host convention as a matrix (host axes = m · Flinch axes) and units per metre.
struct HostFrame {
  Eigen::Matrix3f m = Eigen::Matrix3f::Identity();
  float units_per_metre = 1.0f;

  static HostFrame of(flinch_axes axes) {
    HostFrame f;
    switch (axes) {
      case FLINCH_AXES_UNITY:  // +X right (Flinch -X), +Y up, +Z forward
        f.m << -1, 0, 0, 0, 1, 0, 0, 0, 1;
        break;
      case FLINCH_AXES_UNREAL:  // +X forward (Flinch +Z), +Y right (Flinch -X), +Z up (+Y), cm
        f.m << 0, 0, 1, -1, 0, 0, 0, 1, 0;
        f.units_per_metre = 100.0f;
        break;
      default:
        break;
    }
    return f;
  }

  Vec3f point_to_host(const Vec3f& p) const { return (m * p) * units_per_metre; }
  Vec3f point_to_flinch(const Vec3f& p) const { return m.transpose() * (p / units_per_metre); }
  Quatf rotation_to_host(const Quatf& q) const {
    return Quatf(Eigen::Matrix3f(m * q.toRotationMatrix() * m.transpose())).normalized();
  }
  Quatf rotation_to_flinch(const Quatf& q) const {
    return Quatf(Eigen::Matrix3f(m.transpose() * q.toRotationMatrix() * m)).normalized();
  }
  Vec3f up() const { return m * Vec3f::UnitY(); }
  /// The host yaw (about its up axis, by the host's rotation convention) of a Flinch heading.
  float yaw_to_host(float yaw_flinch) const {
    const Quatf r = rotation_to_host(Quatf(Eigen::AngleAxisf(yaw_flinch, Vec3f::UnitY())));
    const Eigen::AngleAxisf aa(r);
    return aa.angle() * aa.axis().dot(up());
  }
};

inline Vec3f vec(const float v[3]) { return Vec3f(v[0], v[1], v[2]); }
inline Quatf quat(const flinch_transform& t) {
  return Quatf(t.rotation[3], t.rotation[0], t.rotation[1], t.rotation[2]);
}

/// Angle between two rotations. [rad]
inline float angle_between(const Quatf& a, const Quatf& b) {
  // Eigen's angularDistance (atan2 of the relative rotation's parts) resolves small angles that
  // acos of the dot product rounds to 0 below about 7e-4 rad.
  return a.normalized().angularDistance(b.normalized());
}

// ---- the host skeleton --------------------------------------------------------------------------

/// A host skeleton as a character def takes it, with storage for every array.
struct HostSkeleton {
  std::vector<std::string> names;
  std::vector<int32_t> parents;
  std::vector<flinch_transform> bind_pose;
  std::vector<const char*> name_pointers;

  uint32_t joint_count() const { return static_cast<uint32_t>(names.size()); }
  /// Points the def's skeleton fields at this storage (valid while this object lives).
  void fill(flinch_character_def& def) {
    name_pointers.clear();
    for (const std::string& n : names) name_pointers.push_back(n.c_str());
    def.joint_count = joint_count();
    def.joint_names = name_pointers.data();
    def.joint_parents = parents.data();
    def.bind_pose = bind_pose.data();
  }
  int find(const std::string& name) const {
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

/// The library's canonical skeleton read back through the ABI, in the host convention `axes`.
inline HostSkeleton library_skeleton(flinch_context ctx, flinch_library lib, flinch_axes axes) {
  HostSkeleton s;
  uint32_t count = 0;
  REQUIRE(flinch_library_skeleton(ctx, lib, axes, nullptr, nullptr, 0, &count) == FLINCH_OK);
  s.parents.resize(count);
  s.bind_pose.resize(count);
  REQUIRE(flinch_library_skeleton(ctx, lib, axes, s.parents.data(), s.bind_pose.data(), count,
                                  &count) == FLINCH_OK);
  for (uint32_t j = 0; j < count; ++j) {
    size_t length = 0;
    REQUIRE(flinch_library_joint_name(ctx, lib, j, nullptr, 0, &length) == FLINCH_OK);
    std::string name(length + 1, '\0');
    REQUIRE(flinch_library_joint_name(ctx, lib, j, name.data(), name.size(), nullptr) == FLINCH_OK);
    name.resize(length);
    s.names.push_back(name);
  }
  return s;
}

// ---- a whole world ------------------------------------------------------------------------------

struct StageOptions {
  flinch_axes axes = FLINCH_AXES_FLINCH;
  /// Where the character stands and which way it faces, in Flinch's frame (converted here).
  Vec3f position_flinch = Vec3f::Zero();
  float yaw_flinch = 0.0f;  ///< [rad] about +Y: 0 faces +Z.
  bool with_character = true;
  /// Changes the def before the character is created (skeleton already filled).
  std::function<void(flinch_character_def&)> tweak;
  /// Changes the context's def before it is created (a log hook, say).
  std::function<void(flinch_context_def&)> context_tweak;
  /// Changes the world's def before it is created (its verification budget, say).
  std::function<void(flinch_world_def&)> world_tweak;
};

/// A context owning the default library and classifier, a world and (optionally) one character.
/// Destroying it destroys the context, and with it everything.
struct Stage {
  flinch_context ctx{};
  flinch_library lib{};
  flinch_classifier cls{};
  flinch_world world{};
  flinch_character character{};
  flinch_axes axes = FLINCH_AXES_FLINCH;
  HostFrame frame;
  HostSkeleton skeleton;
  Vec3f position_flinch = Vec3f::Zero();
  float yaw_flinch = 0.0f;

  Stage() = default;
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;
  ~Stage() {
    if (ctx.generation != 0) flinch_context_destroy(ctx);
  }
  const char* error() const { return flinch_context_last_error(ctx); }

  flinch_character_def character_def() {
    flinch_character_def def = flinch_default_character_def();
    def.library = lib;
    def.classifier = cls;
    skeleton.fill(def);
    const Vec3f p = frame.point_to_host(position_flinch);
    def.position[0] = p.x();
    def.position[1] = p.y();
    def.position[2] = p.z();
    def.yaw = frame.yaw_to_host(yaw_flinch);
    return def;
  }
};

inline std::unique_ptr<Stage> make_stage(const StageOptions& options = {}) {
  auto stage = std::make_unique<Stage>();
  flinch_context_def cdef = flinch_default_context_def();
  if (options.context_tweak) options.context_tweak(cdef);
  REQUIRE_MESSAGE(flinch_context_create(&cdef, &stage->ctx) == FLINCH_OK,
                  flinch_last_create_error());
  const std::vector<std::byte>& flib = default_flib();
  REQUIRE_MESSAGE(
      flinch_library_load(stage->ctx, flib.data(), flib.size(), &stage->lib) == FLINCH_OK,
      stage->error());
  const std::vector<std::byte>& fcls = default_fcls();
  REQUIRE_MESSAGE(
      flinch_classifier_load(stage->ctx, fcls.data(), fcls.size(), &stage->cls) == FLINCH_OK,
      stage->error());
  flinch_world_def wdef = flinch_default_world_def();
  wdef.axes = options.axes;
  if (options.world_tweak) options.world_tweak(wdef);
  REQUIRE_MESSAGE(flinch_world_create(stage->ctx, &wdef, &stage->world) == FLINCH_OK,
                  stage->error());
  stage->axes = options.axes;
  stage->frame = HostFrame::of(options.axes);
  stage->skeleton = library_skeleton(stage->ctx, stage->lib, options.axes);
  stage->position_flinch = options.position_flinch;
  stage->yaw_flinch = options.yaw_flinch;
  if (options.with_character) {
    flinch_character_def def = stage->character_def();
    if (options.tweak) options.tweak(def);
    REQUIRE_MESSAGE(flinch_character_create(stage->world, &def, &stage->character) == FLINCH_OK,
                    stage->error());
  }
  return stage;
}

// ---- throws and events --------------------------------------------------------------------------

/// An event as polled, with its names copied (the ABI's pointers last until the next poll).
struct EventRecord {
  flinch_event_type type = FLINCH_EVENT_NONE;
  flinch_character character{};
  flinch_threat threat{};
  float time = 0.0f;
  int32_t clip_index = -1;
  std::string clip_name;
  int32_t segment_index = -1;
  std::string segment_name;
  Vec3f point = Vec3f::Zero();    ///< Host units and axes.
  Vec3f impulse = Vec3f::Zero();  ///< Host units and axes.
  float damage = 0.0f;
};

/// Every event waiting in the world's queue.
inline std::vector<EventRecord> poll_all(flinch_world world) {
  std::vector<EventRecord> out;
  for (;;) {
    flinch_event e{};
    int32_t has = -1;
    REQUIRE(flinch_world_poll_event(world, &e, &has) == FLINCH_OK);
    if (has == 0) break;
    REQUIRE(has == 1);
    EventRecord r;
    r.type = e.type;
    r.character = e.character;
    r.threat = e.threat;
    r.time = e.time;
    r.clip_index = e.clip_index;
    r.clip_name = e.clip_name;
    r.segment_index = e.segment_index;
    r.segment_name = e.segment_name;
    r.point = vec(e.point);
    r.impulse = vec(e.impulse);
    r.damage = e.damage;
    out.push_back(std::move(r));
  }
  return out;
}

/// A ball thrown at the character, stated in the character's own frame (Flinch's axes).
struct ThrowSpec {
  float height = 1.6f;       ///< Where it crosses the character's vertical axis. [m]
  float azimuth_deg = 0.0f;  ///< Where it comes from: 0 in front, 90 the character's left.
  float distance = 4.0f;     ///< Horizontal distance of the launch point. [m]
  float flight_time = 0.5f;  ///< Until it reaches the character's axis. [s]
  float mass = 0.45f;        ///< [kg]
  float radius = 0.11f;      ///< [m]
  float restitution = 0.6f;
};

/// The launch state of a throw in Flinch's world frame: it leaves at `height`, flies a ballistic
/// arc and crosses the character's axis at `height` again after flight_time.
inline void throw_state(const Stage& stage, const ThrowSpec& t, Vec3f& position, Vec3f& velocity) {
  const float az = t.azimuth_deg * std::numbers::pi_v<float> / 180.0f;
  const Vec3f from_local(t.distance * std::sin(az), t.height, t.distance * std::cos(az));
  const Eigen::AngleAxisf heading(stage.yaw_flinch, Vec3f::UnitY());
  position = stage.position_flinch + heading * from_local;
  const Vec3f target = stage.position_flinch + Vec3f(0.0f, t.height, 0.0f);
  const float g = 9.81f;
  velocity = (target - position) / t.flight_time;
  velocity.y() = 0.5f * g * t.flight_time;
}

/// Spawns the throw in the stage's host convention (converted here, not by the plugin).
/// A throw's def (see throw_state), in the host's axes and units.
inline flinch_threat_def throw_def(const Stage& stage, const ThrowSpec& t) {
  Vec3f p, v;
  throw_state(stage, t, p, v);
  const Vec3f hp = stage.frame.point_to_host(p);
  const Vec3f hv = stage.frame.point_to_host(v);
  flinch_threat_def def = flinch_default_threat_def();
  for (int i = 0; i < 3; ++i) {
    def.position[i] = hp[i];
    def.velocity[i] = hv[i];
  }
  def.mass = t.mass;
  def.radius = t.radius * stage.frame.units_per_metre;
  def.restitution = t.restitution;
  return def;
}

inline flinch_threat throw_ball(Stage& stage, const ThrowSpec& t) {
  const flinch_threat_def def = throw_def(stage, t);
  flinch_threat threat{};
  REQUIRE_MESSAGE(flinch_threat_spawn(stage.world, &def, &threat) == FLINCH_OK, stage.error());
  return threat;
}

/// Steps the world at `dt` for up to `seconds`, collecting every event; stops early once
/// `done(events)` is true (when given).
inline std::vector<EventRecord> step_for(
    Stage& stage, float seconds, float dt = 1.0f / 60.0f,
    const std::function<bool(const std::vector<EventRecord>&)>& done = {}) {
  std::vector<EventRecord> events;
  const int steps = static_cast<int>(std::ceil(seconds / dt));
  for (int i = 0; i < steps; ++i) {
    REQUIRE_MESSAGE(flinch_world_step(stage.world, dt) == FLINCH_OK, stage.error());
    for (EventRecord& e : poll_all(stage.world)) events.push_back(std::move(e));
    if (done && done(events)) break;
  }
  return events;
}

/// True once an event of `type` arrived.
inline std::function<bool(const std::vector<EventRecord>&)> until(flinch_event_type type) {
  return [type](const std::vector<EventRecord>& events) {
    for (const EventRecord& e : events) {
      if (e.type == type) return true;
    }
    return false;
  };
}

/// Throws, then steps until an event of `type` arrives or `seconds` pass.
inline std::vector<EventRecord> throw_and_step(Stage& stage, const ThrowSpec& t,
                                               flinch_event_type until_type, float seconds = 3.0f) {
  throw_ball(stage, t);
  return step_for(stage, seconds, 1.0f / 60.0f, until(until_type));
}

/// The character's pose on its host joints.
inline std::vector<flinch_transform> pose_of(Stage& stage, flinch_pose_space space) {
  uint32_t count = 0;
  REQUIRE(flinch_character_get_pose(stage.world, stage.character, space, nullptr, 0, &count) ==
          FLINCH_OK);
  std::vector<flinch_transform> joints(count);
  REQUIRE_MESSAGE(flinch_character_get_pose(stage.world, stage.character, space, joints.data(),
                                            count, &count) == FLINCH_OK,
                  stage.error());
  return joints;
}

}  // namespace flinch::capi_testing
