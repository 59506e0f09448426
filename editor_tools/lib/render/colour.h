// SPDX-License-Identifier: MIT
// A colour of the tools' pictures.
#pragma once

namespace flinch::tools {

struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;  ///< [Limit: 0..1]
};

}  // namespace flinch::tools
