// SPDX-License-Identifier: MIT
// The cairo drawing the tools' PNG pictures share (filmstrips, plots): an RGB canvas written
// atomically as PNG, colours, and text. Included by the renderers' .cpp files only: cairo is a
// private dependency of libflinch_tools.
#pragma once

#include <cairo.h>

#include <filesystem>
#include <string>
#include <string_view>

#include "editor_tools/lib/render/colour.h"
#include "runtime/core/result.h"

namespace flinch::tools {

void set_colour(cairo_t* cr, const Rgb& c, double alpha = 1.0);
void set_font(cairo_t* cr, double size, bool bold);
void text(cairo_t* cr, double x, double y, std::string_view s, double size, bool bold,
          const Rgb& colour);
double text_width(cairo_t* cr, std::string_view s);
/// Names come from imported files and may not be UTF-8, which would put cairo in an error state;
/// non-ASCII bytes become '?'.
std::string printable(std::string_view s);

// An RGB image surface and its context, destroyed together.
class Canvas {
 public:
  Canvas(int width, int height, const Rgb& background);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  cairo_t* cr() const { return cr_; }
  /// Encodes in memory, then writes through write_file_bytes, which replaces the file atomically.
  Status write_png(const std::filesystem::path& png) const;

 private:
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

}  // namespace flinch::tools
