// SPDX-License-Identifier: MIT
// Text for the filmstrip's titles and labels: a 3 × 5 pixel font of capitals, digits and the
// punctuation the sample writes, scaled up by whole pixels. Lower case is drawn as upper case and
// a character the font lacks as '?'. A font file and a text renderer would be a dependency an
// engine's runtime-only build does not have.
#pragma once

#include <string_view>

#include "common/png_image.h"

namespace sample_files {

/// Width of `text` drawn at `scale` (pixels per font pixel). [Units: px]
int text_width(std::string_view text, int scale);

/// Draws `text` with its top-left corner at (x, y); whatever falls outside the image is dropped.
void draw_text(Image& image, int x, int y, std::string_view text, Rgb colour, int scale);

}  // namespace sample_files
