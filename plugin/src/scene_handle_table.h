// SPDX-License-Identifier: MIT
// The C handles of a world's characters and threats, built from their scene ids (Box2D's
// b2BodyId: index, world, generation), and the plugin's own data about each, kept at the scene
// slot the id names. A handle is resolved in O(1), and a scene id (from an event) becomes its
// handle by arithmetic, without a search.
//
// A handle is {index, generation}:
//   index      = world slot (top 8 bits) | scene slot index (low 16; bits 16..23 are 0)
//   generation = low 16 bits of the world's generation (top 16) | scene slot generation (low 16)
// The world's bits name a handle passed to the wrong world, also to a newer world in a destroyed
// world's slot. The scene generation is never 0, so neither is a handle's: 0 is the null handle.
// A handle is valid while the table keeps an entry for exactly that scene id; the caller keeps
// the scene from giving the id to a later object until the entry is erased (threats:
// Scene::hold_threat_id; characters are only ever removed with their entry).
#pragma once

#include <cstdint>
#include <memory_resource>
#include <string>
#include <utility>

#include "runtime/core/containers.h"
#include "runtime/core/slot_map.h"

namespace flinch::capi {

template <typename T, typename Handle>
class SceneHandleTable {
 public:
  static constexpr uint32_t kWorldShift = 24;
  static constexpr uint32_t kWorldTagShift = 16;
  static constexpr uint32_t kSceneGenerationMask = (1u << kWorldTagShift) - 1;

  /// Words for messages: the object ("threat") and how a world makes one ("spawned").
  struct Names {
    const char* object;
    const char* made;
  };

  SceneHandleTable(std::pmr::memory_resource* memory, Names names)
      : entries_(memory), names_(names) {}
  ~SceneHandleTable() { clear(); }
  SceneHandleTable(const SceneHandleTable&) = delete;
  SceneHandleTable& operator=(const SceneHandleTable&) = delete;

  /// Called once the world has its handle. [Limit: world_slot < 256]
  void bind_world(uint32_t world_slot, uint32_t world_generation) {
    world_slot_ = world_slot;
    world_tag_ = world_generation & 0xFFFFu;
  }

  /// The handle of scene id `id` in this world: arithmetic only, whether or not it is held.
  Handle handle_of(SlotId id) const {
    Handle handle{};
    handle.index = (world_slot_ << kWorldShift) | slot_index(id);
    handle.generation = (world_tag_ << kWorldTagShift) | slot_generation(id);
    return handle;
  }

  /// The scene id a handle of this world names, or 0 when the handle is null or another world's.
  SlotId id_of(const Handle& handle) const {
    const uint32_t scene_generation = handle.generation & kSceneGenerationMask;
    if (scene_generation == 0) return 0;
    if ((handle.index >> kWorldShift) != world_slot_) return 0;
    if ((handle.generation >> kWorldTagShift) != world_tag_) return 0;
    if ((handle.index & ((1u << kWorldShift) - 1)) >= kMaxSlots) return 0;
    return make_slot_id(handle.index & (kMaxSlots - 1), scene_generation);
  }

  /// The entry of a handle, or nullptr when it is invalid here (null, another world's, stale).
  T* find(const Handle& handle) const { return find_id(id_of(handle)); }
  /// The entry of a scene id, or nullptr when the table holds none for exactly that id.
  T* find_id(SlotId id) const {
    if (id == 0) return nullptr;
    const size_t index = slot_index(id);
    if (index >= entries_.size() || entries_[index].id != id) return nullptr;
    return entries_[index].object;
  }

  /// Makes the entry of scene id `id` (which must have none) from `args`, in the table's memory,
  /// and returns its handle. Throws std::bad_alloc or what T's constructor throws.
  template <typename... Args>
  Handle emplace(SlotId id, Args&&... args) {
    const size_t index = slot_index(id);
    if (index >= entries_.size()) entries_.resize(index + 1);
    std::pmr::polymorphic_allocator<T> allocator(entries_.get_allocator().resource());
    entries_[index].object = allocator.template new_object<T>(std::forward<Args>(args)...);
    entries_[index].id = id;
    ++live_;
    return handle_of(id);
  }

  /// Destroys the entry; false when the handle is invalid.
  bool erase(const Handle& handle) {
    const SlotId id = id_of(handle);
    if (find_id(id) == nullptr) return false;
    destroy(entries_[slot_index(id)]);
    return true;
  }

  void clear() {
    for (Entry& entry : entries_) {
      if (entry.object != nullptr) destroy(entry);
    }
  }

  uint32_t size() const { return live_; }

  /// Calls f(scene id, entry) for every entry, in slot order.
  template <typename F>
  void for_each(F&& f) const {
    for (const Entry& entry : entries_) {
      if (entry.object != nullptr) f(entry.id, *entry.object);
    }
  }

  /// Why find() refused `handle`, for the error message.
  std::string describe_invalid(const Handle& handle) const {
    const std::string id = std::string(names_.object) + " handle {index " +
                           std::to_string(handle.index) + ", generation " +
                           std::to_string(handle.generation) + "}";
    if (handle.generation == 0) return id + " is the null handle";
    if ((handle.index >> kWorldShift) != world_slot_ ||
        (handle.generation >> kWorldTagShift) != world_tag_) {
      return id + " was not made by this world; pass the world that " + names_.made + " it";
    }
    return id + " is stale (the " + names_.object + " was destroyed) or was never " + names_.made;
  }

 private:
  struct Entry {
    SlotId id = 0;  // The scene id the entry belongs to; 0 when empty.
    T* object = nullptr;
  };

  void destroy(Entry& entry) noexcept {
    T* object = std::exchange(entry.object, nullptr);
    entry.id = 0;
    --live_;
    std::pmr::polymorphic_allocator<T> allocator(entries_.get_allocator().resource());
    allocator.delete_object(object);
  }

  Vector<Entry> entries_;
  Names names_;
  uint32_t world_slot_ = 0;
  uint32_t world_tag_ = 0;
  uint32_t live_ = 0;
};

}  // namespace flinch::capi
