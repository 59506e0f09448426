// SPDX-License-Identifier: MIT
#include "editor_tools/lib/render/canvas.h"

#include <vector>

#include "editor_tools/lib/common/file_io.h"

namespace flinch::tools {
namespace {

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<std::byte>*>(closure);
  const auto* bytes = reinterpret_cast<const std::byte*>(data);
  out->insert(out->end(), bytes, bytes + length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

void set_colour(cairo_t* cr, const Rgb& c, double alpha) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

void set_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

void text(cairo_t* cr, double x, double y, std::string_view s, double size, bool bold,
          const Rgb& colour) {
  set_font(cr, size, bold);
  set_colour(cr, colour);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, std::string(s).c_str());
}

std::string printable(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (static_cast<unsigned char>(c) >= 0x80 || static_cast<unsigned char>(c) < 0x20) c = '?';
  }
  return out;
}

double text_width(cairo_t* cr, std::string_view s) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, std::string(s).c_str(), &e);
  return e.x_advance;
}

Canvas::Canvas(int width, int height, const Rgb& background)
    : surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)),
      cr_(cairo_create(surface_)) {
  set_colour(cr_, background);
  cairo_paint(cr_);
}

Canvas::~Canvas() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

Status Canvas::write_png(const std::filesystem::path& png) const {
  cairo_surface_flush(surface_);
  std::vector<std::byte> bytes;
  cairo_status_t status = cairo_status(cr_);
  if (status == CAIRO_STATUS_SUCCESS) {
    status = cairo_surface_write_to_png_stream(surface_, append_bytes, &bytes);
  }
  if (status != CAIRO_STATUS_SUCCESS) {
    return make_error(ErrorCode::kInternal,
                      png.string() + ": cannot render PNG: " + cairo_status_to_string(status));
  }
  Status written = write_file_bytes(png, bytes);
  if (!written) {
    return make_error(written.error().code,
                      png.string() + ": cannot write PNG (" + written.error().message + ")");
  }
  return written;
}

}  // namespace flinch::tools
