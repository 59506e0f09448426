// SPDX-License-Identifier: MIT
// For the tests of libraries authored from assets/library: where the sources are, and the bytes
// a built library archives to (to compare with a committed .flib).
#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

#include "runtime/io/library_archive.h"
#include "tests/support/require_ok.h"

namespace flinch::testing {

inline std::filesystem::path library_source_dir() {
  return std::filesystem::path(FLINCH_SOURCE_DIR) / "assets/library";
}

inline std::vector<std::byte> archive_bytes(const RawLibrary& raw) {
  auto lib = Library::build(raw);
  REQUIRE_OK(lib);
  return save_library(*lib);
}

}  // namespace flinch::testing
