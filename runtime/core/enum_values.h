// SPDX-License-Identifier: MIT
// Every value of a dense enum, in order, for range-for loops over roles, segments and the like.
#pragma once

#include <array>
#include <cstddef>

namespace flinch {

/// The enumerators 0 .. Count - 1 of `Enum`, in order: for an enum whose values are dense from 0.
template <typename Enum, size_t Count>
constexpr std::array<Enum, Count> enum_values() {
  std::array<Enum, Count> values{};
  for (size_t i = 0; i < Count; ++i) values[i] = static_cast<Enum>(i);
  return values;
}

}  // namespace flinch
