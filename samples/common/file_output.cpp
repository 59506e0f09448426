// SPDX-License-Identifier: MIT
#include "common/file_output.h"

#include <fstream>
#include <system_error>

namespace sample_files {

std::string write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::filesystem::path partial = path;
  partial += ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) return "cannot open " + partial.string() + " for writing";
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(partial, ignored);
      return "cannot write " + partial.string();
    }
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    return "cannot rename " + partial.string() + " to " + path.string() + ": " + ec.message();
  }
  return {};
}

}  // namespace sample_files
