// SPDX-License-Identifier: MIT
// The clip library archive (.flib): a versioned, checksummed, tagged-chunk file holding a Library.
// Loading takes bytes, never a path (the engine reads its own files), and refuses any malformed
// byte with an error instead of crashing.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "runtime/anim/library.h"
#include "runtime/core/result.h"

namespace flinch {

/// Format versions of .flib, append-only. A reader accepts exactly the versions it lists.
enum class LibraryFormatVersion : uint32_t {
  kV1 = 1,
  kCurrent = kV1,
};
/// The versions load_library() reads.
inline constexpr std::array<uint32_t, 1> kLibraryVersionsRead = {
    static_cast<uint32_t>(LibraryFormatVersion::kV1)};

/// Serialises a library (layout: runtime/io/archive.h, chunks: library_archive.cpp). The bytes
/// are a pure function of the library's contents, always in the current format version.
std::vector<std::byte> save_library(const Library& library);

/// Parses and validates a .flib archive. Every field is bounds-checked; a wrong magic, unknown
/// version or flags, checksum mismatch, truncated chunk, out-of-range count or a library that
/// fails RawLibrary::validate() gives an error naming the problem; structural errors also name
/// the byte offset and chunk. Messages start with "library archive: ". Codes: kWrongVersion for
/// a version this build does not read, kUnsupported for unknown header flags, kCorruptData for
/// everything else (including validation failures: from a file they mean corrupt data).
/// Allocates the library from `memory`; temporaries use the default resource.
Result<Library> load_library(std::span<const std::byte> bytes,
                             std::pmr::memory_resource* memory = default_resource());

/// The archive's checksum as stored in its header (identifies a library; a classifier records
/// the checksum of the library it was baked from). Fails like load_library on a bad header.
Result<uint64_t> library_checksum(std::span<const std::byte> bytes);

}  // namespace flinch
