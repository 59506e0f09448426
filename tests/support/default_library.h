// SPDX-License-Identifier: MIT
// The committed default library (assets/default.flib), the hit reactions and other assets, for
// tests and benchmarks. Aborts with the reader's message when the file is missing or unreadable:
// every caller needs it.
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

/// A committed library archive (path relative to the source tree).
inline Library load_source_library(const char* relative) {
  auto library = load_library(read_source_file(relative));
  if (!library.ok()) {
    std::fprintf(stderr, "%s: %s\n", relative, library.error().message.c_str());
    std::abort();
  }
  return std::move(library).value();
}

inline Library load_default_library() { return load_source_library("assets/default.flib"); }
/// The hit reactions (assets/reactions.flib).
inline Library load_reactions_library() { return load_source_library("assets/reactions.flib"); }

}  // namespace flinch::testing
