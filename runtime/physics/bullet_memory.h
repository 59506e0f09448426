// SPDX-License-Identifier: MIT
// Where a Bullet world's memory lives. Every responding character owns a Bullet world, and a scene
// of a thousand responding characters steps a thousand of them per frame: with Bullet's objects
// spread over the whole heap (blocks freed by earlier responses are reused in any order), the
// frame's cost was dominated by cache and TLB misses, not by the solver (docs/decisions.md,
// "Physics memory"). A WorldArena keeps one world's blocks together in a few chunks, so stepping
// the world touches a compact range.
//
// Bullet allocates through one process-wide hook (btAlignedAllocSetCustomAligned). Flinch installs
// it once, before its first world; the hook sends a block to the arena that is *current on the
// calling thread* (a WorldArena::Scope around building, stepping and destroying a world), and
// every other block to the C heap, so Bullet objects made outside a scope work as before. Blocks
// carry a header naming their owner, so a block is freed correctly from any scope; a block the
// hook did not allocate (made before it was installed) is freed the way Bullet's default
// allocator would.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory_resource>

namespace flinch {

/// Where the arenas made on the calling thread take their memory from while the scope lasts:
/// the C ABI opens one on the context's allocator for every call, so that each context's Bullet
/// memory comes from that context's hooks (two contexts, two allocators, side by side). Without
/// one (the tools, the tests), arenas take it from the C heap.
class ArenaMemoryScope {
 public:
  explicit ArenaMemoryScope(std::pmr::memory_resource* memory);
  ~ArenaMemoryScope();
  ArenaMemoryScope(const ArenaMemoryScope&) = delete;
  ArenaMemoryScope& operator=(const ArenaMemoryScope&) = delete;

 private:
  std::pmr::memory_resource* previous_;
};

class WorldArena {
 public:
  /// Takes its chunks, and its blocks too large or too aligned for a size class, from the
  /// calling thread's ArenaMemoryScope, else from the C heap.
  WorldArena();
  /// Frees the chunks. A block still allocated (none is expected: the world's owner destroys every
  /// Bullet object first) keeps its chunk alive rather than leave a dangling block.
  ~WorldArena();
  WorldArena(const WorldArena&) = delete;
  WorldArena& operator=(const WorldArena&) = delete;

  /// Makes `arena` the calling thread's current one until the scope ends (scopes nest).
  class Scope {
   public:
    explicit Scope(WorldArena& arena);
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    WorldArena* previous_;
  };

  /// Bytes taken from the heap for chunks. [Units: bytes]
  size_t reserved_bytes() const { return reserved_; }
  /// Blocks allocated and not yet freed.
  size_t live_blocks() const { return live_; }

  // The hook's side (bullet_memory.cpp).
  void* allocate(size_t size, size_t alignment);
  void release(void* block, uint32_t size_class);
  /// A block of its own from the arena's memory (too large or too aligned for a class).
  void* allocate_own(size_t size, size_t alignment);
  void release_own(void* block);

  /// Installs the hook; idempotent and thread-safe. PhysicsWorld calls it before building a world.
  static void install_hook();

 private:
  struct Chunk;
  static constexpr int kClasses = 60;  // to 64 KB; larger blocks go to the heap
  char* carve(size_t bytes);
  char* new_chunk(size_t bytes);

  std::pmr::memory_resource* memory_ = nullptr;  ///< Null: the C heap.
  Chunk* chunks_ = nullptr;
  char* cursor_ = nullptr;
  char* end_ = nullptr;
  size_t reserved_ = 0;
  size_t live_ = 0;
  std::array<void*, kClasses> free_{};  ///< Per size class, a list of freed blocks.
};

}  // namespace flinch
