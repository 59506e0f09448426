// SPDX-License-Identifier: MIT
#include "handle_table.h"

#include <atomic>

namespace flinch::capi {

uint32_t take_handle_generation() {
  // Process-wide (the plugin's second global, after the context table): a generation is never
  // handed out twice, whichever context or world asks. Lock-free, so contexts on different
  // threads never wait on each other for it.
  static std::atomic<uint32_t> counter{0};
  uint32_t generation = counter.fetch_add(1, std::memory_order_relaxed) + 1;
  // 0 marks the null handle: skipped when the counter wraps.
  while (generation == 0) generation = counter.fetch_add(1, std::memory_order_relaxed) + 1;
  return generation;
}

}  // namespace flinch::capi
