// SPDX-License-Identifier: MIT
// libFuzzer targets for the JSON a pipeline feeds the tools: a bake config (FLINCH_FUZZ_TARGET 1)
// and an import role map (2). Malformed JSON, wrong types, huge or non-finite numbers: an error
// naming the key, never a crash.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "editor_tools/lib/bake/bake_config.h"
#include "editor_tools/lib/import/importer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
#if FLINCH_FUZZ_TARGET == 1
  (void)flinch::tools::parse_bake_config(text, "fuzz.json");
#elif FLINCH_FUZZ_TARGET == 2
  // As flinch-import reads a role-map file: parsed without exceptions, then mapped.
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_discarded()) (void)flinch::tools::parse_role_map(j, "fuzz.json");
#else
#error "FLINCH_FUZZ_TARGET: 1 bake config, 2 role map"
#endif
  return 0;
}
