// SPDX-License-Identifier: MIT
// The one identity scheme of the runtime: objects live in the slots of a SlotMap, and an id is the
// slot's index with the slot's generation (Box2D's b2BodyId is the model). Lookup is O(1): the
// index says where, the generation says whether the object there is still the one the id was made
// for. A removed object's id never reaches the object that reuses its slot, until the slot's
// 16-bit generation comes round (65,535 reuses of that one slot). The C ABI builds its handles
// from these ids and its own world bits.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <queue>
#include <utility>
#include <vector>

namespace flinch {

/// An object's identity in a SlotMap: slot index in the low 16 bits, generation (never 0) in the
/// high 16. 0 is no object.
using SlotId = uint32_t;

inline constexpr uint32_t kSlotIndexBits = 16;
/// Slots a map can hold.
inline constexpr uint32_t kMaxSlots = 1u << kSlotIndexBits;
inline constexpr uint32_t slot_index(SlotId id) { return id & (kMaxSlots - 1); }
inline constexpr uint32_t slot_generation(SlotId id) { return id >> kSlotIndexBits; }
inline constexpr SlotId make_slot_id(uint32_t index, uint32_t generation) {
  return (generation << kSlotIndexBits) | index;
}

template <typename T>
class SlotMap {
 public:
  /// The id that the next insert() will return (0 when the map is full): for objects that must
  /// know their id when they are built.
  SlotId next_id() const {
    if (!free_.empty())
      return make_slot_id(free_.top(), next_generation(slots_[free_.top()].generation));
    if (slots_.size() >= kMaxSlots) return 0;
    return make_slot_id(static_cast<uint32_t>(slots_.size()), 1);
  }

  /// Puts `value` in the lowest free slot; nullopt when all kMaxSlots are taken.
  std::optional<SlotId> insert(T value) {
    uint32_t index = 0;
    if (!free_.empty()) {
      index = free_.top();
      free_.pop();
    } else {
      if (slots_.size() >= kMaxSlots) return std::nullopt;
      index = static_cast<uint32_t>(slots_.size());
      slots_.emplace_back();
    }
    Slot& slot = slots_[index];
    slot.generation = next_generation(slot.generation);
    slot.value = std::move(value);
    ++size_;
    return make_slot_id(index, slot.generation);
  }

  /// The object, or nullptr for an id that is 0, stale or never made.
  T* find(SlotId id) {
    const uint32_t index = slot_index(id);
    if (index >= slots_.size()) return nullptr;
    Slot& slot = slots_[index];
    if (!slot.value || slot.generation != slot_generation(id) || slot_generation(id) == 0) {
      return nullptr;
    }
    return &*slot.value;
  }
  const T* find(SlotId id) const { return const_cast<SlotMap*>(this)->find(id); }

  /// Removes the object; false when the id does not name one. A held slot stays out of reuse.
  bool erase(SlotId id) {
    if (find(id) == nullptr) return false;
    const uint32_t index = slot_index(id);
    slots_[index].value.reset();
    if (!slots_[index].held) free_.push(index);
    --size_;
    return true;
  }

  /// Keeps the slot of a live object from being reused after its erase, until release(id): an id
  /// that someone outside keeps (a C ABI handle) then names no later object while they keep it,
  /// whatever the map's owner erases meanwhile. False when the id does not name a live object.
  bool hold(SlotId id) {
    if (find(id) == nullptr) return false;
    slots_[slot_index(id)].held = true;
    return true;
  }
  /// Ends hold(id); the slot is free again if its object is gone. False when `id` is not held.
  bool release(SlotId id) {
    if (!held(id)) return false;
    Slot& slot = slots_[slot_index(id)];
    slot.held = false;
    if (!slot.value) free_.push(slot_index(id));
    return true;
  }
  /// True from hold(id) to release(id), whether or not the object is still there.
  bool held(SlotId id) const {
    const uint32_t index = slot_index(id);
    return slot_generation(id) != 0 && index < slots_.size() && slots_[index].held &&
           slots_[index].generation == slot_generation(id);
  }

  size_t size() const { return size_; }
  /// One past the highest slot in use or ever used: the range for_each walks.
  size_t slot_count() const { return slots_.size(); }

  /// Calls f(id, object) for every live object, in slot order.
  template <typename F>
  void for_each(F&& f) {
    for (uint32_t i = 0; i < slots_.size(); ++i) {
      if (slots_[i].value) f(make_slot_id(i, slots_[i].generation), *slots_[i].value);
    }
  }
  template <typename F>
  void for_each(F&& f) const {
    for (uint32_t i = 0; i < slots_.size(); ++i) {
      if (slots_[i].value) f(make_slot_id(i, slots_[i].generation), *slots_[i].value);
    }
  }

 private:
  struct Slot {
    std::optional<T> value;
    uint32_t generation = 0;  // Of the live object, or of the last one when empty.
    bool held = false;        // Out of reuse until released, even when empty.
  };
  static uint32_t next_generation(uint32_t g) {
    const uint32_t n = (g + 1) & 0xFFFFu;
    return n != 0 ? n : 1u;
  }

  std::vector<Slot> slots_;
  // Freed slots, lowest first: reuse is a pure function of the calls made, so a scene replays
  // identically, and the slots in use stay packed at the front.
  std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<uint32_t>> free_;
  size_t size_ = 0;
};

}  // namespace flinch
