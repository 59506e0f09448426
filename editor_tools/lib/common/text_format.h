// SPDX-License-Identifier: MIT
// printf-style appending for the tools' reports, of any length.
#pragma once

#include <cstdio>
#include <string>

namespace flinch::tools {

// The format is the caller's literal, forwarded: clang's -Wformat-security cannot see through the
// template to it, GCC's does not look.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-security"
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
template <typename... Args>
void append_format(std::string& out, const char* format, Args... args) {
  const int length = std::snprintf(nullptr, 0, format, args...);
  if (length <= 0) return;
  const size_t start = out.size();
  out.resize(start + static_cast<size_t>(length) + 1);  // snprintf writes the terminator too
  std::snprintf(out.data() + start, static_cast<size_t>(length) + 1, format, args...);
  out.resize(start + static_cast<size_t>(length));
}
#pragma GCC diagnostic pop

}  // namespace flinch::tools
