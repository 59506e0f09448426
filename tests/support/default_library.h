// SPDX-License-Identifier: MIT
// The committed default library (assets/default.flib) and other assets, for tests and benchmarks.
// Aborts with the reader's message when the file is missing or unreadable: every caller needs it.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "runtime/io/library_archive.h"

namespace flinch::testing {

/// The bytes of a committed asset (path relative to the source tree); empty when missing.
inline std::vector<std::byte> read_source_file(const char* relative) {
  std::ifstream in(std::string(FLINCH_SOURCE_DIR) + "/" + relative, std::ios::binary);
  const std::vector<char> chars((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  if (!chars.empty()) std::memcpy(bytes.data(), chars.data(), chars.size());
  return bytes;
}

inline Library load_default_library() {
  auto library = load_library(read_source_file("assets/default.flib"));
  if (!library.ok()) {
    std::fprintf(stderr, "assets/default.flib: %s\n", library.error().message.c_str());
    std::abort();
  }
  return std::move(library).value();
}

}  // namespace flinch::testing
