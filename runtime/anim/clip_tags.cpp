// SPDX-License-Identifier: MIT
#include "runtime/anim/clip_tags.h"

#include <array>

namespace flinch {
namespace {

constexpr std::array<std::string_view, kRegionCount> kRegionNames = {"none", "head", "trunk",
                                                                     "pelvis", "legs"};
constexpr std::array<std::string_view, kDirectionCount> kDirectionNames = {
    "none", "front",      "front_left", "left",       "back_left",
    "back", "back_right", "right",      "front_right"};
constexpr std::array<std::string_view, kIntensityCount> kIntensityNames = {"none", "mild",
                                                                           "exaggerated"};

template <typename E, size_t N>
std::optional<E> lookup(const std::array<std::string_view, N>& names, std::string_view s) {
  for (size_t i = 0; i < N; ++i) {
    if (names[i] == s) return static_cast<E>(i);
  }
  return std::nullopt;
}

}  // namespace

std::string_view to_string(Region r) { return kRegionNames[static_cast<size_t>(r)]; }
std::string_view to_string(Direction d) { return kDirectionNames[static_cast<size_t>(d)]; }
std::string_view to_string(Intensity i) { return kIntensityNames[static_cast<size_t>(i)]; }
std::optional<Region> region_from_string(std::string_view s) {
  return lookup<Region>(kRegionNames, s);
}
std::optional<Direction> direction_from_string(std::string_view s) {
  return lookup<Direction>(kDirectionNames, s);
}
std::optional<Intensity> intensity_from_string(std::string_view s) {
  return lookup<Intensity>(kIntensityNames, s);
}

Direction mirror_direction(Direction d) {
  switch (d) {
    case Direction::kFrontLeft:
      return Direction::kFrontRight;
    case Direction::kFrontRight:
      return Direction::kFrontLeft;
    case Direction::kLeft:
      return Direction::kRight;
    case Direction::kRight:
      return Direction::kLeft;
    case Direction::kBackLeft:
      return Direction::kBackRight;
    case Direction::kBackRight:
      return Direction::kBackLeft;
    default:
      return d;
  }
}

}  // namespace flinch
