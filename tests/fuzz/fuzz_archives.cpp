// SPDX-License-Identifier: MIT
// libFuzzer targets for the archive readers a shipped game trusts with files it did not make:
// the clip library (.flib), the classifier (.fcls) and the bake's observations (.fobs). Any
// input must give a value or an error, never a crash, a leak or undefined behaviour (the fuzz
// build has ASan and UBSan). One source, three targets: FLINCH_FUZZ_TARGET picks the reader.
#include <cstddef>
#include <cstdint>
#include <span>

#include "editor_tools/lib/bake/observations.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/io/library_archive.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
#if FLINCH_FUZZ_TARGET == 1
  (void)flinch::load_library(bytes);
#elif FLINCH_FUZZ_TARGET == 2
  (void)flinch::load_classifier(bytes);
#elif FLINCH_FUZZ_TARGET == 3
  (void)flinch::tools::load_observations(bytes);
#else
#error "FLINCH_FUZZ_TARGET: 1 .flib, 2 .fcls, 3 .fobs"
#endif
  return 0;
}
