// SPDX-License-Identifier: MIT
// printf-style appending for the tools' reports, of any length.
#pragma once

#include <cstdio>
#include <string>

namespace flinch::tools {

template <typename... Args>
void append_format(std::string& out, const char* format, Args... args) {
  const int length = std::snprintf(nullptr, 0, format, args...);
  if (length <= 0) return;
  const size_t start = out.size();
  out.resize(start + static_cast<size_t>(length) + 1);  // snprintf writes the terminator too
  std::snprintf(out.data() + start, static_cast<size_t>(length) + 1, format, args...);
  out.resize(start + static_cast<size_t>(length));
}

}  // namespace flinch::tools
