// SPDX-License-Identifier: MIT
// Generation-checked handles (Box2D style) for every kind of object the C ABI hands out: a
// destroyed, stale, foreign or made-up handle is detected and refused, never dereferenced.
//
// A handle is {index, generation}. The index holds the owner's slot (the context of a library,
// classifier or world; the world of a character or threat) in its top 8 bits and the object's
// slot in the table in the low 24, so that a handle passed with the wrong owner is named as such.
// Generations come from one process-wide counter: no two objects of any table ever share one
// (until 2^32 objects have been made), so a handle of a destroyed object never matches the object
// that reuses its slot, nor an object of another owner that happens to sit in the same slot.
// Objects live in memory of the owner's memory resource and never move: other objects may keep
// pointers to them (a character to its library).
#pragma once

#include <cstdint>
#include <memory_resource>
#include <new>
#include <string>
#include <utility>

#include "runtime/core/containers.h"

namespace flinch::capi {

/// The next generation of the process-wide counter; never 0 (the null handle's). Thread-safe.
uint32_t take_handle_generation();

template <typename T, typename Handle>
class HandleTable {
 public:
  static constexpr uint32_t kSlotBits = 24;
  static constexpr uint32_t kSlotMask = (1u << kSlotBits) - 1;

  /// Words for messages: the object ("library"), its owner ("context") and how an owner makes
  /// one ("loaded").
  struct Names {
    const char* object;
    const char* owner;
    const char* made;
  };

  HandleTable(std::pmr::memory_resource* memory, Names names, uint32_t max_slots = kSlotMask + 1)
      : slots_(memory), names_(names), max_slots_(max_slots) {}
  ~HandleTable() { clear(); }
  HandleTable(const HandleTable&) = delete;
  HandleTable& operator=(const HandleTable&) = delete;

  /// Called once the owner has its slot. [Limit: < 256]
  void bind_owner(uint32_t owner_slot) { owner_slot_ = owner_slot; }

  uint32_t max_slots() const { return max_slots_; }
  /// True when every slot holds an object: emplace would fail.
  bool full() const { return live_ == max_slots_; }
  uint32_t size() const { return live_; }

  /// Constructs a T from `args` in the table's memory. Throws std::bad_alloc when out of memory
  /// or full (check full() first for a message of your own), or what T's constructor throws.
  template <typename... Args>
  Handle emplace(Args&&... args) {
    size_t index = 0;
    while (index < slots_.size() && slots_[index].object != nullptr) ++index;
    if (index == slots_.size()) {
      if (index >= max_slots_) throw std::bad_alloc();
      slots_.emplace_back();
    }
    std::pmr::polymorphic_allocator<T> allocator(slots_.get_allocator().resource());
    T* object = allocator.template new_object<T>(std::forward<Args>(args)...);
    Slot& slot = slots_[index];
    slot.object = object;
    slot.generation = take_handle_generation();
    ++live_;
    Handle handle{};
    handle.index = (owner_slot_ << kSlotBits) | static_cast<uint32_t>(index);
    handle.generation = slot.generation;
    return handle;
  }

  /// The object, or nullptr when the handle is invalid for this table.
  T* find(const Handle& handle) const {
    const Slot* slot = slot_of(handle);
    return slot != nullptr ? slot->object : nullptr;
  }

  /// Destroys the object; false when the handle is invalid.
  bool erase(const Handle& handle) {
    Slot* slot = const_cast<Slot*>(slot_of(handle));
    if (slot == nullptr) return false;
    destroy(*slot);
    return true;
  }

  /// Destroys every object.
  void clear() {
    for (Slot& slot : slots_) {
      if (slot.object != nullptr) destroy(slot);
    }
  }

  /// Calls f(handle, object) for every live object, in slot order.
  template <typename F>
  void for_each(F&& f) const {
    for (size_t i = 0; i < slots_.size(); ++i) {
      if (slots_[i].object == nullptr) continue;
      Handle handle{};
      handle.index = (owner_slot_ << kSlotBits) | static_cast<uint32_t>(i);
      handle.generation = slots_[i].generation;
      f(handle, *slots_[i].object);
    }
  }

  /// Why find() refused `handle`, for the error message.
  std::string describe_invalid(const Handle& handle) const {
    const std::string id = std::string(names_.object) + " handle {index " +
                           std::to_string(handle.index) + ", generation " +
                           std::to_string(handle.generation) + "}";
    if (handle.generation == 0) return id + " is the null handle";
    if ((handle.index >> kSlotBits) != owner_slot_) {
      return id + " was not made by this " + names_.owner + "; pass the " + names_.owner +
             " that " + names_.made + " it";
    }
    return id + " is stale (the " + names_.object + " was destroyed) or was never created";
  }

 private:
  struct Slot {
    T* object = nullptr;
    uint32_t generation = 0;  // Of the live object, or of the last one when empty.
  };

  const Slot* slot_of(const Handle& handle) const {
    if (handle.generation == 0 || (handle.index >> kSlotBits) != owner_slot_) return nullptr;
    const size_t index = handle.index & kSlotMask;
    if (index >= slots_.size()) return nullptr;
    const Slot& slot = slots_[index];
    if (slot.object == nullptr || slot.generation != handle.generation) return nullptr;
    return &slot;
  }

  void destroy(Slot& slot) noexcept {
    // The slot is emptied first: T's destructor may look at the table (it never does today).
    T* object = std::exchange(slot.object, nullptr);
    --live_;
    std::pmr::polymorphic_allocator<T> allocator(slots_.get_allocator().resource());
    allocator.delete_object(object);
  }

  Vector<Slot> slots_;
  Names names_;
  uint32_t max_slots_;
  uint32_t owner_slot_ = 0;
  uint32_t live_ = 0;
};

}  // namespace flinch::capi
