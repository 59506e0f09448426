// SPDX-License-Identifier: MIT
#include "runtime/physics/bullet_memory.h"

#include <LinearMath/btAlignedAllocator.h>

#include <algorithm>
#include <cstdlib>
#include <mutex>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/asan_interface.h>
#define FLINCH_POISON(p, n) ASAN_POISON_MEMORY_REGION(p, n)
#define FLINCH_UNPOISON(p, n) ASAN_UNPOISON_MEMORY_REGION(p, n)
#else
#define FLINCH_POISON(p, n) ((void)(p), (void)(n))
#define FLINCH_UNPOISON(p, n) ((void)(p), (void)(n))
#endif

namespace flinch {
namespace {

// Every block the hook hands out is preceded by this header. `raw` is last, right before the
// block, where Bullet's default allocator keeps its real pointer too: a heap block is freed
// through it, a freed arena block links the size class's free list through it.
struct Header {
  uint64_t magic;
  WorldArena* arena;    ///< Null: the block came from the C heap.
  uint32_t size_class;  ///< kOwnBlock: a block of its own from the arena's memory.
  uint32_t unused;      ///< A block of its own: the bytes taken for it.
  void* raw;
};
static_assert(sizeof(Header) == 32);

constexpr uint64_t kMagic = 0x464c494e43484d45ull;  // "FLINCHME"
constexpr size_t kAlign = 16;                       // what Bullet asks for
constexpr size_t kChunkBytes = 16 * 1024;
constexpr size_t kChunkHeader = 16;          // a chunk's list link, rounded to kAlign
constexpr int kSmallClasses = 32;            // 16-byte steps up to 512 bytes
constexpr int kStepsPerDoubling = 4;         // then four classes per doubling, to 64 KB
constexpr size_t kOwnChunkBytes = 4 * 1024;  // blocks this large get a chunk of their own

thread_local WorldArena* t_current = nullptr;
thread_local std::pmr::memory_resource* t_arena_memory = nullptr;

// A block header's size_class for a block of its own (from the arena's memory, not a class).
constexpr uint32_t kOwnBlock = UINT32_MAX;

Header* header_of(void* block) {
  return reinterpret_cast<Header*>(static_cast<char*>(block) - sizeof(Header));
}

size_t class_bytes(int c) {
  if (c < kSmallClasses) return static_cast<size_t>(c + 1) * 16;
  const int k = c - kSmallClasses;  // 0 -> 640, 1 -> 768, 2 -> 896, 3 -> 1024, 4 -> 1280 ...
  const size_t base = size_t{512} << (k / kStepsPerDoubling);
  return base + base / kStepsPerDoubling * static_cast<size_t>(k % kStepsPerDoubling + 1);
}

// The smallest class that holds `bytes` (header included), -1 past the largest.
int class_of(size_t bytes, int classes) {
  if (bytes <= 512) return static_cast<int>((bytes + 15) / 16) - 1;
  for (int c = kSmallClasses; c < classes; ++c) {
    if (bytes <= class_bytes(c)) return c;
  }
  return -1;
}

void* heap_allocate(size_t size, size_t alignment) {
  alignment = std::max(alignment, kAlign);
  void* raw = std::malloc(size + sizeof(Header) + alignment);
  if (raw == nullptr) return nullptr;
  const uintptr_t start = reinterpret_cast<uintptr_t>(raw) + sizeof(Header);
  void* block = reinterpret_cast<void*>((start + alignment - 1) & ~(uintptr_t{alignment} - 1));
  Header* h = header_of(block);
  *h = Header{kMagic, nullptr, 0, 0, raw};
  return block;
}

void* hook_allocate(size_t size, int alignment) {
  const size_t a = alignment > 0 ? static_cast<size_t>(alignment) : kAlign;
  if (t_current != nullptr) return t_current->allocate(size, a);
  return heap_allocate(size, a);
}

void hook_free(void* block) {
  if (block == nullptr) return;
  Header* h = header_of(block);
  if (h->magic != kMagic) {
    // Allocated before the hook was installed, by Bullet's default allocator.
    std::free(static_cast<void**>(block)[-1]);
    return;
  }
  if (h->arena != nullptr && h->size_class == kOwnBlock) {
    h->arena->release_own(block);
  } else if (h->arena != nullptr) {
    h->arena->release(block, h->size_class);
  } else {
    h->magic = 0;
    std::free(h->raw);
  }
}

}  // namespace

struct WorldArena::Chunk {
  Chunk* next;
  size_t bytes;
};

ArenaMemoryScope::ArenaMemoryScope(std::pmr::memory_resource* memory) : previous_(t_arena_memory) {
  t_arena_memory = memory;
}
ArenaMemoryScope::~ArenaMemoryScope() { t_arena_memory = previous_; }

WorldArena::WorldArena() : memory_(t_arena_memory) {}

WorldArena::~WorldArena() {
  if (live_ != 0) return;  // a block outlives the world: keep its memory valid (see the header)
  while (chunks_ != nullptr) {
    Chunk* next = chunks_->next;
    const size_t bytes = chunks_->bytes;
    FLINCH_UNPOISON(chunks_, bytes);
    if (memory_ != nullptr) {
      memory_->deallocate(chunks_, bytes, kAlign);
    } else {
      std::free(chunks_);
    }
    chunks_ = next;
  }
}

WorldArena::Scope::Scope(WorldArena& arena) : previous_(t_current) { t_current = &arena; }
WorldArena::Scope::~Scope() { t_current = previous_; }

char* WorldArena::new_chunk(size_t bytes) {
  static_assert(sizeof(Chunk) <= kChunkHeader);
  auto* c = static_cast<Chunk*>(memory_ != nullptr ? memory_->allocate(bytes, kAlign)
                                                   : std::malloc(bytes));
  if (c == nullptr) return nullptr;
  c->next = chunks_;
  c->bytes = bytes;
  chunks_ = c;
  reserved_ += bytes;
  char* start = reinterpret_cast<char*>(c) + kChunkHeader;
  FLINCH_POISON(start, bytes - kChunkHeader);
  return start;
}

char* WorldArena::carve(size_t bytes) {
  char* out;
  if (bytes >= kOwnChunkBytes) {
    // A large block (Bullet's pools) takes a chunk of its own, so that the shared chunk's rest
    // stays in use for the small ones.
    out = new_chunk(bytes + kChunkHeader);
  } else {
    if (static_cast<size_t>(end_ - cursor_) < bytes) {
      cursor_ = new_chunk(kChunkBytes);
      if (cursor_ == nullptr) return nullptr;
      end_ = cursor_ + (kChunkBytes - kChunkHeader);
    }
    out = cursor_;
    cursor_ += bytes;
  }
  if (out != nullptr) FLINCH_UNPOISON(out, bytes);
  return out;
}

void* WorldArena::allocate_own(size_t size, size_t alignment) {
  if (memory_ == nullptr) return heap_allocate(size, alignment);
  alignment = std::max(alignment, kAlign);
  const size_t total = size + sizeof(Header) + alignment;
  if (total > UINT32_MAX) return heap_allocate(size, alignment);  // its size fits no header
  void* raw = memory_->allocate(total, kAlign);
  const uintptr_t start = reinterpret_cast<uintptr_t>(raw) + sizeof(Header);
  void* block = reinterpret_cast<void*>((start + alignment - 1) & ~(uintptr_t{alignment} - 1));
  *header_of(block) = Header{kMagic, this, kOwnBlock, static_cast<uint32_t>(total), raw};
  ++live_;
  return block;
}

void WorldArena::release_own(void* block) {
  Header* h = header_of(block);
  h->magic = 0;
  memory_->deallocate(h->raw, h->unused, kAlign);
  --live_;
}

void* WorldArena::allocate(size_t size, size_t alignment) {
  const int c = class_of(size + sizeof(Header), kClasses);
  if (c < 0 || alignment > kAlign) return allocate_own(size, alignment);
  const size_t bytes = class_bytes(c);
  Header* h;
  if (free_[static_cast<size_t>(c)] != nullptr) {
    h = static_cast<Header*>(free_[static_cast<size_t>(c)]);
    free_[static_cast<size_t>(c)] = h->raw;
    FLINCH_UNPOISON(reinterpret_cast<char*>(h) + sizeof(Header), bytes - sizeof(Header));
  } else {
    h = reinterpret_cast<Header*>(carve(bytes));
    if (h == nullptr) return nullptr;
  }
  *h = Header{kMagic, this, static_cast<uint32_t>(c), 0, nullptr};
  ++live_;
  return reinterpret_cast<char*>(h) + sizeof(Header);
}

void WorldArena::release(void* block, uint32_t size_class) {
  Header* h = header_of(block);
  h->raw = free_[size_class];
  free_[size_class] = h;
  --live_;
  FLINCH_POISON(block, class_bytes(static_cast<int>(size_class)) - sizeof(Header));
}

void WorldArena::install_hook() {
  static std::once_flag once;
  std::call_once(once, [] { btAlignedAllocSetCustomAligned(hook_allocate, hook_free); });
}

}  // namespace flinch
