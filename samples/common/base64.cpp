// SPDX-License-Identifier: MIT
#include "common/base64.h"

#include <cstdint>

namespace sample_files {
namespace {

constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

int digit_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

}  // namespace

// Each 3 bytes (zero-padded at the end) as 4 digits of 6 bits, then the digits that stand only
// for padding turned into '='.
std::string base64_encode(const std::vector<unsigned char>& bytes) {
  const auto byte_at = [&bytes](size_t i) -> uint32_t { return i < bytes.size() ? bytes[i] : 0u; };
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t group = byte_at(i) << 16 | byte_at(i + 1) << 8 | byte_at(i + 2);
    for (int shift = 18; shift >= 0; shift -= 6) out += kDigits[(group >> shift) & 0x3Fu];
  }
  const size_t padding = (3 - bytes.size() % 3) % 3;
  out.replace(out.size() - padding, padding, padding, '=');
  return out;
}

std::string base64_decode(std::string_view text, std::vector<unsigned char>& out) {
  out.clear();
  if (text.size() % 4 != 0) {
    return "base64 of " + std::to_string(text.size()) + " characters, not a multiple of 4";
  }
  out.reserve(text.size() / 4 * 3);
  for (size_t i = 0; i < text.size(); i += 4) {
    uint32_t group = 0;
    int padding = 0;
    for (size_t k = 0; k < 4; ++k) {
      const char c = text[i + k];
      const bool last_group = i + 4 == text.size();
      // '=' may only fill the last one or two places of the last group.
      if (c == '=' && last_group && k >= 2 && (padding > 0 || k == 3 || text[i + 3] == '=')) {
        ++padding;
        group <<= 6;
        continue;
      }
      const int value = digit_value(c);
      if (value < 0 || padding > 0) {
        return "base64: unexpected character at " + std::to_string(i + k);
      }
      group = group << 6 | static_cast<uint32_t>(value);
    }
    out.push_back(static_cast<unsigned char>(group >> 16));
    if (padding < 2) out.push_back(static_cast<unsigned char>(group >> 8));
    if (padding < 1) out.push_back(static_cast<unsigned char>(group));
  }
  return {};
}

}  // namespace sample_files
