// SPDX-License-Identifier: MIT
#include "world.h"

#include <string_view>
#include <utility>

#include "runtime/body/body_model.h"

namespace flinch::capi {
namespace {

flinch_event_type event_type(SceneEvent::Type type) {
  switch (type) {
    case SceneEvent::Type::kAnticipationStarted:
      return FLINCH_EVENT_ANTICIPATION_STARTED;
    case SceneEvent::Type::kContact:
      return FLINCH_EVENT_CONTACT;
    case SceneEvent::Type::kRecovered:
      return FLINCH_EVENT_RECOVERED;
    case SceneEvent::Type::kHostHit:
      return FLINCH_EVENT_HOST_HIT;
    case SceneEvent::Type::kThreatRecognised:
      return FLINCH_EVENT_THREAT_RECOGNISED;
    case SceneEvent::Type::kThreatKindUnknown:
      return FLINCH_EVENT_THREAT_KIND_UNKNOWN;
    case SceneEvent::Type::kKnockedDown:
      return FLINCH_EVENT_KNOCKED_DOWN;
    case SceneEvent::Type::kReaction:
      return FLINCH_EVENT_REACTION;
  }
  return FLINCH_EVENT_NONE;
}

}  // namespace

CharacterEntry::CharacterEntry(std::pmr::memory_resource* memory, SlotId id, CharacterRig&& built,
                               LibraryEntry& lib, ClassifierEntry& cls, CharacterBody& sized)
    : scene_id(id),
      rig(std::move(built)),
      library(&lib),
      classifier(&cls),
      body(&sized),
      kind_classifiers(memory),
      scaled(kRoleCount, memory),
      local(static_cast<size_t>(rig.retargeter.source_joint_count()), memory),
      model(static_cast<size_t>(rig.retargeter.source_joint_count()), memory),
      base_host(memory),
      base_host_model(static_cast<size_t>(rig.retargeter.source_joint_count()), memory),
      base_flinch(static_cast<size_t>(rig.retargeter.source_joint_count()), memory) {
  ++library->users;
  ++classifier->users;
  ++body->users;
}

CharacterEntry::~CharacterEntry() {
  --library->users;
  --classifier->users;
  --body->users;
  for (ClassifierEntry* kind : kind_classifiers) --kind->users;
  if (reactions != nullptr) --reactions->users;
}

void CharacterEntry::host_pose(const Pose& canonical, bool model_space) {
  scaled.root_translation = canonical.root_translation - Vec3(0.0f, rig.ground_offset, 0.0f);
  for (size_t i = 0; i < scaled.rotations.size(); ++i) scaled.rotations[i] = canonical.rotations[i];
  // Joints no role maps keep the host's own animation when it animates the character.
  rig.retargeter.to_source(
      scaled, local,
      follows_host ? std::span<const Transform>(base_flinch) : std::span<const Transform>());
  if (!model_space) return;
  for (size_t j = 0; j < local.size(); ++j) {
    const int p = rig.parents[j];
    model[j] = p < 0 ? local[j] : model[static_cast<size_t>(p)] * local[j];
  }
}

void CharacterEntry::canonical_base_pose() {
  for (size_t j = 0; j < base_flinch.size(); ++j) {
    const int p = rig.parents[j];
    model[j] = p < 0 ? base_flinch[j] : model[static_cast<size_t>(p)] * base_flinch[j];
  }
  rig.retargeter.retarget(model, scaled);
  scaled.root_translation.y() += rig.ground_offset;
}

Vec3 CharacterEntry::canonical_root(const flinch_transform* joints,
                                    const AxesConversion& axes) const {
  // The pelvis joint's model position: its chain composed, walking up to the root.
  int j = rig.retargeter.role_map().joint(Role::kPelvis);
  Transform pelvis = axes.to_flinch(joints[static_cast<size_t>(j)]);
  for (j = rig.parents[static_cast<size_t>(j)]; j >= 0; j = rig.parents[static_cast<size_t>(j)]) {
    pelvis = axes.to_flinch(joints[static_cast<size_t>(j)]) * pelvis;
  }
  return pelvis.translation + Vec3(0.0f, rig.ground_offset, 0.0f);
}

void CharacterEntry::base_model_in_host_axes() {
  // Composed in the host's own axes and units: a rigid composition means the same in any basis.
  for (size_t j = 0; j < base_host.size(); ++j) {
    const flinch_transform& local_t = base_host[j];
    const int p = rig.parents[j];
    if (p < 0) {
      base_host_model[j] = local_t;
      continue;
    }
    const flinch_transform& parent = base_host_model[static_cast<size_t>(p)];
    const Quat pr(parent.rotation[3], parent.rotation[0], parent.rotation[1], parent.rotation[2]);
    const Quat lr(local_t.rotation[3], local_t.rotation[0], local_t.rotation[1],
                  local_t.rotation[2]);
    const Vec3 t =
        Vec3(parent.translation[0], parent.translation[1], parent.translation[2]) +
        pr * Vec3(local_t.translation[0], local_t.translation[1], local_t.translation[2]);
    const Quat r = (pr * lr).normalized();
    flinch_transform& out = base_host_model[j];
    for (int k = 0; k < 3; ++k) out.translation[k] = t[k];
    out.rotation[0] = r.x();
    out.rotation[1] = r.y();
    out.rotation[2] = r.z();
    out.rotation[3] = r.w();
  }
}

World::World(std::pmr::memory_resource* memory, const SceneDef& def, const AxesConversion& axes)
    : memory_(memory),
      scene_(def),
      axes_(axes),
      characters_(memory, kCharacterNames),
      threats_(memory, kThreatNames),
      events_(memory),
      polled_clip_name_(memory),
      polled_segment_name_(memory),
      kind_names_(memory),
      default_kind_name_(memory) {}

uint32_t World::kind_id(std::string_view name) {
  for (size_t i = 0; i < kind_names_.size(); ++i) {
    if (kind_names_[i] == name) return static_cast<uint32_t>(i + 1);
  }
  if (kind_names_.size() >= kMaxThreatKinds) return 0;
  kind_names_.emplace_back(name);
  return static_cast<uint32_t>(kind_names_.size());
}

const String& World::kind_name(uint32_t id) const {
  if (id == 0 || id > kind_names_.size()) return default_kind_name_;
  return kind_names_[id - 1];
}

void World::bind_handle(const flinch_world& handle) {
  const uint32_t slot = handle.index & WorldTable::kSlotMask;
  characters_.bind_world(slot, handle.generation);
  threats_.bind_world(slot, handle.generation);
}

void World::after_step() {
  threats_.for_each([this](SlotId id, ThreatEntry& threat) {
    if (!threat.in_flight) return;
    Result<ThreatDef> state = scene_.threat_state(id);
    if (state.ok()) {
      threat.last = *state;
    } else {
      // Retired by the scene (at rest on the floor, or too old). The scene keeps the id held
      // until the host destroys the handle, so no later ball can be taken for this one.
      threat.in_flight = false;
    }
  });
  collect_events();
}

void World::collect_events() {
  if (scene_.pending_event_count() == 0) return;
  for (const SceneEvent& e : scene_.events()) {
    QueuedEvent q{flinch_event{}, String(memory_), e.segment};
    flinch_event& out = q.event;
    out.type = event_type(e.type);
    // A handle is the id with the world's bits; an object the host already destroyed (a ball
    // still leaving the scene) has none, and its event carries the null handle.
    const CharacterEntry* character = characters_.find_id(e.character);
    if (character != nullptr) out.character = characters_.handle_of(e.character);
    if (e.threat != 0 && threats_.find_id(e.threat) != nullptr) {
      out.threat = threats_.handle_of(e.threat);
    }
    out.time = e.time;
    out.clip_index = e.clip;
    out.segment_index = e.segment;
    axes_.to_host(e.point, out.point);
    axes_.to_host(e.impulse, out.impulse);
    out.damage = e.damage;
    // The name is copied now: by the time the host polls, the character (and with it the
    // library's last user) may be gone.
    // A reaction's clip is of the character's reactions library.
    const LibraryEntry* clips = nullptr;
    if (character != nullptr) {
      clips = e.type == SceneEvent::Type::kReaction ? character->reactions : character->library;
    }
    if (clips != nullptr && e.clip >= 0 && e.clip < clips->library.clip_count()) {
      q.clip_name.assign(clips->library.clip(e.clip).name());
    }
    events_.push_back(std::move(q));
  }
  scene_.clear_events();
}

bool World::pop_event(flinch_event& out) {
  collect_events();
  if (events_.empty()) return false;
  QueuedEvent& q = events_.front();
  out = q.event;
  polled_clip_name_.swap(q.clip_name);
  polled_segment_name_.clear();
  if (q.segment >= 0 && q.segment < kSegmentCount) {
    polled_segment_name_.assign(segment_name(segment_at(q.segment)));
  }
  out.clip_name = polled_clip_name_.c_str();
  out.segment_name = polled_segment_name_.c_str();
  events_.pop_front();
  return true;
}

}  // namespace flinch::capi
