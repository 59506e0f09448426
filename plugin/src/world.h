// SPDX-License-Identifier: MIT
// A world of the C ABI: one flinch::Scene, the host's axes and units, the characters and threats
// in it (each handle built from its scene id, see scene_handle_table.h), and the queue of events
// converted to the host's terms, waiting to be polled.
#pragma once

#include <cstdint>
#include <deque>
#include <memory_resource>
#include <optional>
#include <string_view>

#include "axes.h"
#include "classifier_table.h"
#include "flinch/flinch.h"
#include "handle_table.h"
#include "library_table.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/retarget.h"
#include "runtime/control/scene.h"
#include "scene_handle_table.h"

namespace flinch::capi {

/// How a character's canonical pose (the library's skeleton, which the scene animates) is put on
/// the host's own skeleton.
struct CharacterRig {
  Retargeter retargeter;
  Vector<String> names;    ///< The host's joint names, for messages.
  Vector<int> parents;     ///< The host's parent indices.
  Vector<int> joint_role;  ///< Per host joint: its role, else its nearest mapped ancestor's, or -1.
  /// How far the character's canonical frame sits above the host's model frame
  /// (rest_ground_offset, or 0 up to rounding for the library's proportions); set once the
  /// character's body is known. [Units: m]
  float ground_offset = 0.0f;
};

/// What the plugin keeps about a character beside the scene's controller, at its scene slot.
struct CharacterEntry {
  CharacterEntry(std::pmr::memory_resource* memory, SlotId id, CharacterRig&& built,
                 LibraryEntry& lib, ClassifierEntry& cls, CharacterBody& sized);
  ~CharacterEntry();
  CharacterEntry(const CharacterEntry&) = delete;
  CharacterEntry& operator=(const CharacterEntry&) = delete;

  /// The host joints' transforms for the scene's canonical pose: each in its parent (local) or
  /// in the character's frame (model), Flinch units and axes, into `local` (and `model`), which
  /// are sized to the host's joint count. Allocates nothing.
  void host_pose(const Pose& canonical, bool model_space);

  /// The host's base pose (flinch_character_set_base_pose) into `scaled`, a canonical pose in the
  /// character's frame (Flinch units and axes): FK of `base_flinch` into `model`, retargeted, the
  /// root raised by the ground offset. Allocates nothing.
  void canonical_base_pose();
  /// The root translation canonical_base_pose() would give for the host's local pose `joints`
  /// (host axes), from the pelvis joint's chain alone. Allocates nothing.
  Vec3 canonical_root(const flinch_transform* joints, const AxesConversion& axes) const;
  /// The host's base pose as given (host axes), composed parents first into `base_host_model`:
  /// the pass-through's FLINCH_POSE_MODEL. Allocates nothing.
  void base_model_in_host_axes();

  SlotId scene_id;
  CharacterRig rig;
  LibraryEntry* library;  ///< Its users count holds it alive (see LibraryEntry::users).
  ClassifierEntry* classifier;
  CharacterBody* body;  ///< Its users count holds it alive (ClassifierEntry::body_for).
  /// The classifiers of the other kinds of threat it anticipates (flinch_character_add_classifier);
  /// their users counts hold them alive.
  Vector<ClassifierEntry*> kind_classifiers;
  /// Its hit reactions (flinch_character_set_reactions), null for none; its users count holds it
  /// alive.
  LibraryEntry* reactions = nullptr;
  /// A sized character's reactions: their clips on its own skeleton (library_on), as its body's
  /// library holds the anticipation clips. Empty for the library's own size.
  std::optional<Library> sized_reactions;
  Pose scaled;              ///< Scratch: a canonical pose with its root moved to the host's frame.
  Vector<Transform> local;  ///< Scratch: host local transforms.
  Vector<Transform> model;  ///< Scratch: host model transforms.
  /// The host's base pose exactly as it gave it (host axes and units): what the pass-through
  /// hands back, bit for bit. Empty until the first flinch_character_set_base_pose.
  Vector<flinch_transform> base_host;
  Vector<flinch_transform> base_host_model;  ///< Scratch of base_model_in_host_axes().
  Vector<Transform> base_flinch;             ///< The base pose in Flinch's axes (local).
  bool follows_host = false;                 ///< flinch_character_set_animation_source.
};

/// What the plugin keeps about a threat, at its scene slot, from spawn until the host destroys
/// it. The scene holds the id (Scene::hold_threat_id) as long, so a retired ball's slot is not
/// given to another while the host can still ask for this one's last state.
struct ThreatEntry {
  SlotId scene_id = 0;
  ThreatDef last;         ///< The ball's state after the latest step (scene frame).
  bool in_flight = true;  ///< False once the scene has retired the ball.
  uint32_t kind = 0;      ///< World::kind_id of its kind; 0, the default kind.
};

using CharacterTable = SceneHandleTable<CharacterEntry, flinch_character>;
using ThreatTable = SceneHandleTable<ThreatEntry, flinch_threat>;
inline constexpr CharacterTable::Names kCharacterNames{"character", "created"};
inline constexpr ThreatTable::Names kThreatNames{"threat", "spawned"};

class World {
 public:
  World(std::pmr::memory_resource* memory, const SceneDef& def, const AxesConversion& axes);
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Called once the world has its handle: characters and threats carry its slot.
  void bind_handle(const flinch_world& handle);

  Scene& scene() { return scene_; }
  const AxesConversion& axes() const { return axes_; }
  CharacterTable& characters() { return characters_; }
  ThreatTable& threats() { return threats_; }

  /// After every scene step: records each threat's state (a retired one keeps its last), removes
  /// the balls the host destroyed while a character held them once they fly free, and queues the
  /// scene's events.
  void after_step();
  /// Moves the scene's events into the queue, converted to the host's terms. Called after every
  /// call that can make events, and before a character leaves (its handle is still known then).
  void collect_events();
  /// The oldest queued event into `out`, its names copied into buffers that stay valid until the
  /// next pop; false when the queue is empty.
  bool pop_event(flinch_event& out);
  size_t queued_events() const { return events_.size(); }

  /// Kinds of threat a world tells apart (flinch_threat_set_kind).
  static constexpr size_t kMaxThreatKinds = 64;
  /// The scene's id of the kind named `name` (SceneThreat::kind), from 1; a new name gets the
  /// next. 0 when the name is new and the world knows kMaxThreatKinds already.
  uint32_t kind_id(std::string_view name);
  /// Forgets the newest kind name (NewKind's undo).
  void forget_newest_kind() { kind_names_.pop_back(); }
  size_t kind_count() const { return kind_names_.size(); }
  /// The name of kind `id`; "" for the default kind 0.
  const String& kind_name(uint32_t id) const;

 private:
  struct QueuedEvent {
    flinch_event event;  ///< Names not set yet.
    String clip_name;
    int segment = -1;
  };

  std::pmr::memory_resource* memory_;
  Scene scene_;
  AxesConversion axes_;
  CharacterTable characters_;
  ThreatTable threats_;
  std::pmr::deque<QueuedEvent> events_;
  String polled_clip_name_;
  String polled_segment_name_;
  Vector<String> kind_names_;  ///< By kind id - 1.
  String default_kind_name_;   ///< "".
};

using WorldTable = HandleTable<World, flinch_world>;
inline constexpr WorldTable::Names kWorldNames{"world", "context", "created"};
/// Worlds per context: a character or threat handle keeps its world's slot in 8 bits.
inline constexpr uint32_t kMaxWorldsPerContext = 256;

/// A kind name kept for a call that may still be refused: the name is kept now (which may
/// throw, before anything else changes) and forgotten again unless the call succeeds (keep()).
class NewKind {
 public:
  NewKind(World& world, std::string_view name)
      : world_(world), kinds_before_(world.kind_count()), id_(world.kind_id(name)) {}
  ~NewKind() {
    if (!kept_ && world_.kind_count() > kinds_before_) world_.forget_newest_kind();
  }
  NewKind(const NewKind&) = delete;
  NewKind& operator=(const NewKind&) = delete;
  /// 0 when the world knows World::kMaxThreatKinds other kinds already.
  uint32_t id() const { return id_; }
  void keep() { kept_ = true; }

 private:
  World& world_;
  size_t kinds_before_;
  uint32_t id_;
  bool kept_ = false;
};

}  // namespace flinch::capi
