// SPDX-License-Identifier: MIT
// An 8-bit RGB raster and its PNG encoding, written here rather than with a graphics library so
// that the samples build wherever libflinch.so does (an engine's runtime-only build has no
// Cairo). The drawing the filmstrip needs is blending a colour into a pixel with a coverage.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sample_files {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

class Image {
 public:
  Image(int width, int height, Rgb background);

  int width() const { return width_; }
  int height() const { return height_; }
  Rgb at(int x, int y) const;
  /// Mixes `colour` into the pixel by `coverage` in [0, 1]; pixels outside the image are skipped.
  void blend(int x, int y, Rgb colour, float coverage);
  /// Row-major RGB bytes, top row first.
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  int width_, height_;
  std::vector<uint8_t> bytes_;
};

/// The PNG file (8-bit RGB, no interlace): each row filtered with PNG's Sub filter, then
/// compressed with deflate (LZ77 over fixed Huffman codes), which shrinks a drawing of flat
/// colours about twentyfold without a zlib dependency.
std::string png_bytes(const Image& image);

}  // namespace sample_files
