// SPDX-License-Identifier: MIT
// Edits of the committed CMU run excerpt (tests/data/mocap/cmu_run_excerpt_75f.bvh) that the
// import tests feed to the loader, so that each test names the fault it makes, not how.
#pragma once

#include <doctest/doctest.h>

#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace flinch::testing {

/// The run excerpt's text with one motion value made "nan": the 4th number of the third MOTION
/// line, which is the Hips' Zrotation on frame 2.
inline std::string run_excerpt_with_nan(std::string text) {
  size_t start = text.find("Frame Time:");
  for (int line = 0; line < 3; ++line) start = text.find('\n', start) + 1;
  const size_t end = text.find('\n', start);
  std::istringstream in(text.substr(start, end - start));
  std::vector<std::string> numbers{std::istream_iterator<std::string>(in),
                                   std::istream_iterator<std::string>()};
  REQUIRE(numbers.size() == 96);
  numbers[3] = "nan";
  std::string line;
  for (const std::string& number : numbers) line += number + " ";
  return text.replace(start, end - start, line);
}

}  // namespace flinch::testing
