// SPDX-License-Identifier: MIT
// A def's limits, written once: each def publishes a constexpr FieldLimit per limited field, next
// to the field, and everything that checks or states the limit reads it from there: the def's
// validate(), the C ABI's messages (in the host's units where it converts) and the test that holds
// flinch.h's "[Limit: a..b]" comments to the same numbers.
#pragma once

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

namespace flinch {

/// A bound as written: numerator / denominator, so that 1/240 s reads back as "1/240", not as a
/// rounded decimal.
struct LimitBound {
  float numerator = 0.0f;
  float denominator = 1.0f;

  constexpr float value() const { return numerator / denominator; }
  /// "0.05", "20", "1/1000".
  std::string text() const {
    std::string out = number(numerator);
    if (denominator != 1.0f) out.append("/").append(number(denominator));
    return out;
  }
  static std::string number(float v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", static_cast<double>(v));
    return buffer;
  }
};

/// A field's allowed range: [lowest, highest], or (lowest, highest] when the lowest is excluded.
struct FieldLimit {
  std::string_view field;  ///< As the def names it: "mass", "recognition_horizon_s".
  LimitBound lowest;
  LimitBound highest;
  std::string_view unit;  ///< "kg", "s", "N·s"; empty for a plain number.
  bool lowest_excluded = false;

  /// True for a finite value within the range.
  constexpr bool admits(float v) const {
    return std::isfinite(v) && (lowest_excluded ? v > lowest.value() : v >= lowest.value()) &&
           v <= highest.value();
  }
  /// "[0.01, 20] kg", "(0, 0.25] s", "[0, 1]". Built with append: GCC 12 warns falsely
  /// (-Wrestrict) on string + literal chains.
  std::string range_text() const {
    std::string text(lowest_excluded ? "(" : "[");
    text.append(lowest.text()).append(", ").append(highest.text()).append("]");
    if (!unit.empty()) text.append(" ").append(unit);
    return text;
  }
};

/// Nothing when `value` is within `limit`; else "<field> must be within <range>".
inline std::optional<std::string> check(float value, const FieldLimit& limit) {
  if (limit.admits(value)) return std::nullopt;
  std::string message(limit.field);
  return message.append(" must be within ").append(limit.range_text());
}

}  // namespace flinch
