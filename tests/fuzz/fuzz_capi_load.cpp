// SPDX-License-Identifier: MIT
// libFuzzer target for the C ABI's load calls, as an engine makes them: the first byte picks
// flinch_library_load or flinch_classifier_load, the rest is the file. A bad file must come back
// as an error result with a message, and a good one must destroy cleanly.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "flinch/flinch.h"

namespace {

flinch_context shared_context() {
  static flinch_context ctx = [] {
    const flinch_context_def def = flinch_default_context_def();
    flinch_context c{};
    if (flinch_context_create(&def, &c) != FLINCH_OK) std::abort();
    return c;
  }();
  return ctx;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const flinch_context ctx = shared_context();
  if (data[0] % 2 == 0) {
    flinch_library lib{};
    if (flinch_library_load(ctx, data + 1, size - 1, &lib) == FLINCH_OK) {
      if (flinch_library_destroy(ctx, lib) != FLINCH_OK) std::abort();
    }
  } else {
    flinch_classifier cls{};
    if (flinch_classifier_load(ctx, data + 1, size - 1, &cls) == FLINCH_OK) {
      if (flinch_classifier_destroy(ctx, cls) != FLINCH_OK) std::abort();
    }
  }
  return 0;
}
