// SPDX-License-Identifier: MIT
// The libraries of one context, reached through generation-checked handles (handle_table.h), each
// with what the characters built on it share: the archive's checksum (which a classifier must
// name), and, built on first use, the body model. The what-if context depends on the classifier's
// response model too, so the classifier entry keeps it (classifier_table.h).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "flinch/flinch.h"
#include "handle_table.h"
#include "runtime/anim/library.h"
#include "runtime/body/body_model.h"
#include "runtime/core/result.h"

namespace flinch::capi {

struct LibraryEntry {
  LibraryEntry(Library&& loaded, uint64_t archive_checksum)
      : library(std::move(loaded)), checksum(archive_checksum) {}
  LibraryEntry(const LibraryEntry&) = delete;
  LibraryEntry& operator=(const LibraryEntry&) = delete;

  /// Builds the body model once; later calls return at once. It lives in this entry, which never
  /// moves (HandleTable), as long as the entry does.
  Status prepare_characters();

  Library library;
  uint64_t checksum = 0;  ///< library_checksum() of the archive it was loaded from.
  std::optional<BodyModel> body;
  /// The role offsets a host on the library's own skeleton gives (offsets_through_retargeter),
  /// built with the body.
  std::vector<Vec3> host_offsets;
  /// Characters (of any world of the context) built on this library: it cannot be destroyed
  /// while this is not 0.
  uint32_t users = 0;
};

using LibraryTable = HandleTable<LibraryEntry, flinch_library>;

inline constexpr LibraryTable::Names kLibraryNames{"library", "context", "loaded"};

}  // namespace flinch::capi
