// SPDX-License-Identifier: MIT
// Writing the samples' output files whole or not at all.
#pragma once

#include <filesystem>
#include <string>

namespace sample_files {

/// Writes `bytes` to `path` through a temporary file beside it that is renamed over `path`, so
/// that a failure never leaves a half-written file where a viewer would open it. Returns an
/// empty string on success, else the reason, naming the path.
std::string write_file(const std::filesystem::path& path, const std::string& bytes);

}  // namespace sample_files
