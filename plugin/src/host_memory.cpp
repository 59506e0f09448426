// SPDX-License-Identifier: MIT
#include "host_memory.h"

#include <cstdint>
#include <cstdio>

namespace flinch::capi {
namespace {

void* default_alloc(void* /*user_data*/, size_t size, size_t alignment) {
  return ::operator new (size, std::align_val_t{alignment}, std::nothrow);
}

// Unsized: the sized aligned delete is declared only under -fsized-deallocation, which clang,
// unlike GCC, leaves off by default.
void default_free(void* /*user_data*/, void* ptr, size_t /*size*/, size_t alignment) {
  ::operator delete (ptr, std::align_val_t{alignment});
}

// Hosts are told that size is never 0: some allocators return NULL for it, which would read as
// out of memory. Requests for 0 bytes are rounded up here and in deallocate alike.
size_t nonzero(size_t size) { return size == 0 ? 1 : size; }

}  // namespace

HostHooks HostHooks::from_def(const flinch_context_def& def) {
  if (def.alloc == nullptr) return HostHooks{default_alloc, default_free, nullptr};
  return HostHooks{def.alloc, def.free, def.user_data};
}

void* HostHooks::allocate(size_t size, size_t alignment) const {
  void* ptr = alloc(user_data, nonzero(size), alignment);
  if (ptr == nullptr) throw std::bad_alloc();
  if (reinterpret_cast<uintptr_t>(ptr) % alignment != 0) {
    free(user_data, ptr, nonzero(size), alignment);
    throw MisalignedAllocation(size, alignment);
  }
  return ptr;
}

void HostHooks::deallocate(void* ptr, size_t size, size_t alignment) const noexcept {
  if (ptr != nullptr) free(user_data, ptr, nonzero(size), alignment);
}

MisalignedAllocation::MisalignedAllocation(size_t size, size_t alignment) {
  std::snprintf(message_, sizeof message_,
                "the host alloc hook returned memory for %zu bytes that is not aligned to %zu",
                size, alignment);
}

void* HostMemoryResource::do_allocate(size_t bytes, size_t alignment) {
  return hooks_.allocate(bytes, alignment);
}

void HostMemoryResource::do_deallocate(void* ptr, size_t bytes, size_t alignment) {
  hooks_.deallocate(ptr, bytes, alignment);
}

}  // namespace flinch::capi
