// SPDX-License-Identifier: MIT
// The committed default library (assets/default.flib), loaded once for tests and benchmarks.
// Aborts with the reader's message when the file is missing or unreadable: every caller needs it.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "runtime/io/library_archive.h"

namespace flinch::testing {

inline Library load_default_library() {
  std::ifstream in(FLINCH_SOURCE_DIR "/assets/default.flib", std::ios::binary);
  const std::vector<char> chars((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  if (!chars.empty()) std::memcpy(bytes.data(), chars.data(), chars.size());
  auto library = load_library(bytes);
  if (!library.ok()) {
    std::fprintf(stderr, "assets/default.flib: %s\n", library.error().message.c_str());
    std::abort();
  }
  return std::move(library).value();
}

}  // namespace flinch::testing
