// SPDX-License-Identifier: MIT
// File reading and writing for the editor tools. The runtime never touches files: it takes bytes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "runtime/core/result.h"

namespace flinch::tools {

/// The whole file. Errors name the path: not found, not a regular file, unreadable.
Result<std::vector<std::byte>> read_file_bytes(const std::filesystem::path& path);

/// Writes atomically: to "<path>.tmp", then renames over `path`, so that a reader never sees a
/// half-written archive and a crash leaves the previous file intact. Creates parent folders.
Status write_file_bytes(const std::filesystem::path& path, std::span<const std::byte> bytes);

/// write_file_bytes for text.
Status write_file_text(const std::filesystem::path& path, std::string_view text);

}  // namespace flinch::tools
