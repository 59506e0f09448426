// SPDX-License-Identifier: MIT
#include "editor_tools/lib/common/file_io.h"

#include <fstream>
#include <system_error>

namespace flinch::tools {

Result<std::vector<std::byte>> read_file_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return make_error(ErrorCode::kNotFound, path.string() + ": file not found");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    return make_error(ErrorCode::kInvalidArgument, path.string() + ": not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, path.string() + ": cannot be opened");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0) return make_error(ErrorCode::kInternal, path.string() + ": cannot tell its size");
  std::vector<std::byte> bytes(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    return make_error(ErrorCode::kInternal, path.string() + ": read failed");
  }
  return bytes;
}

Status write_file_bytes(const std::filesystem::path& path, std::span<const std::byte> bytes) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return make_error(ErrorCode::kInvalidArgument, tmp.string() + ": cannot be created");
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out) return make_error(ErrorCode::kInternal, tmp.string() + ": write failed");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    return make_error(ErrorCode::kInternal, path.string() + ": rename failed: " + ec.message());
  return Status::success();
}

Status write_file_text(const std::filesystem::path& path, std::string_view text) {
  const auto* data = reinterpret_cast<const std::byte*>(text.data());
  return write_file_bytes(path, std::span<const std::byte>(data, text.size()));
}

}  // namespace flinch::tools
