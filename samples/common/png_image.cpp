// SPDX-License-Identifier: MIT
// PNG (ISO/IEC 15948) and its zlib/deflate stream (RFC 1950, RFC 1951), the subset a writer needs.
#include "common/png_image.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace sample_files {
namespace {

// ---- CRC-32 (PNG chunks) and Adler-32 (zlib trailer) ------------------------------------------

const std::array<uint32_t, 256>& crc_table() {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  return table;
}

uint32_t crc32(const std::string& bytes, size_t from) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = from; i < bytes.size(); ++i) {
    c = crc_table()[(c ^ static_cast<uint8_t>(bytes[i])) & 0xFFu] ^ (c >> 8);
  }
  return c ^ 0xFFFFFFFFu;
}

uint32_t adler32(const std::vector<uint8_t>& bytes) {
  uint32_t a = 1, b = 0;
  for (uint8_t v : bytes) {
    a = (a + v) % 65521u;
    b = (b + a) % 65521u;
  }
  return (b << 16) | a;
}

void put_u32(std::string& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((v >> shift) & 0xFFu);
}

// ---- deflate with the fixed Huffman codes ---------------------------------------------------

class BitWriter {
 public:
  /// The low `count` bits of `value`, least significant first (deflate's order for data).
  void bits(uint32_t value, int count) {
    for (int i = 0; i < count; ++i) bit((value >> i) & 1u);
  }
  /// A Huffman code of `count` bits, most significant first (deflate's order for codes).
  void code(uint32_t value, int count) {
    for (int i = count - 1; i >= 0; --i) bit((value >> i) & 1u);
  }
  std::vector<uint8_t> finish() {
    if (used_ > 0) out_.push_back(current_);
    return std::move(out_);
  }

 private:
  void bit(uint32_t b) {
    current_ = static_cast<uint8_t>(current_ | (b << used_));
    if (++used_ == 8) {
      out_.push_back(current_);
      current_ = 0;
      used_ = 0;
    }
  }
  std::vector<uint8_t> out_;
  uint8_t current_ = 0;
  int used_ = 0;
};

void literal_or_length(BitWriter& w, int symbol) {
  if (symbol < 144) {
    w.code(static_cast<uint32_t>(0x30 + symbol), 8);
  } else if (symbol < 256) {
    w.code(static_cast<uint32_t>(0x190 + symbol - 144), 9);
  } else if (symbol < 280) {
    w.code(static_cast<uint32_t>(symbol - 256), 7);
  } else {
    w.code(static_cast<uint32_t>(0xC0 + symbol - 280), 8);
  }
}

constexpr std::array<int, 29> kLengthBase = {3,  4,  5,  6,   7,   8,   9,   10,  11, 13,
                                             15, 17, 19, 23,  27,  31,  35,  43,  51, 59,
                                             67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<int, 29> kLengthExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                              2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr std::array<int, 30> kDistanceBase = {
    1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
    193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr std::array<int, 30> kDistanceExtra = {0, 0, 0,  0,  1,  1,  2,  2,  3,  3,
                                                4, 4, 5,  5,  6,  6,  7,  7,  8,  8,
                                                9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

void match(BitWriter& w, int length, int distance) {
  int l = static_cast<int>(kLengthBase.size()) - 1;
  while (kLengthBase[static_cast<size_t>(l)] > length) --l;
  literal_or_length(w, 257 + l);
  w.bits(static_cast<uint32_t>(length - kLengthBase[static_cast<size_t>(l)]),
         kLengthExtra[static_cast<size_t>(l)]);
  int d = static_cast<int>(kDistanceBase.size()) - 1;
  while (kDistanceBase[static_cast<size_t>(d)] > distance) --d;
  w.code(static_cast<uint32_t>(d), 5);
  w.bits(static_cast<uint32_t>(distance - kDistanceBase[static_cast<size_t>(d)]),
         kDistanceExtra[static_cast<size_t>(d)]);
}

/// One final fixed-Huffman block. Matches are found through a hash of the next three bytes
/// holding the latest position it was seen at (one candidate, greedy): enough for drawings.
std::vector<uint8_t> deflate(const std::vector<uint8_t>& data) {
  constexpr int kWindow = 32768, kMinMatch = 3, kMaxMatch = 258;
  constexpr size_t kHashSize = 1u << 15;
  std::vector<int> last_seen(kHashSize, -1);
  const auto hash = [&data](size_t i) {
    const uint32_t v = static_cast<uint32_t>(data[i]) << 16 |
                       static_cast<uint32_t>(data[i + 1]) << 8 | data[i + 2];
    return (v * 2654435761u) >> 17;  // 15 bits
  };
  BitWriter w;
  w.bits(1, 1);  // BFINAL
  w.bits(1, 2);  // BTYPE 01: fixed Huffman codes
  const size_t n = data.size();
  size_t i = 0;
  while (i < n) {
    int best = 0, distance = 0;
    if (i + kMinMatch <= n) {
      const size_t h = hash(i);
      const int candidate = last_seen[h];
      last_seen[h] = static_cast<int>(i);
      if (candidate >= 0 && static_cast<int>(i) - candidate <= kWindow) {
        const size_t limit = std::min<size_t>(kMaxMatch, n - i);
        size_t len = 0;
        while (len < limit && data[static_cast<size_t>(candidate) + len] == data[i + len]) ++len;
        if (len >= kMinMatch)
          best = static_cast<int>(len), distance = static_cast<int>(i) - candidate;
      }
    }
    if (best == 0) {
      literal_or_length(w, data[i]);
      ++i;
      continue;
    }
    match(w, best, distance);
    // Index the matched bytes too, so the next rows find this run.
    for (size_t k = i + 1; k < i + static_cast<size_t>(best) && k + kMinMatch <= n; ++k) {
      last_seen[hash(k)] = static_cast<int>(k);
    }
    i += static_cast<size_t>(best);
  }
  literal_or_length(w, 256);  // end of block
  return w.finish();
}

void chunk(std::string& png, const char* type, const std::string& data) {
  put_u32(png, static_cast<uint32_t>(data.size()));
  const size_t start = png.size();
  png += type;
  png += data;
  put_u32(png, crc32(png, start));
}

}  // namespace

Image::Image(int width, int height, Rgb background)
    : width_(width), height_(height), bytes_(static_cast<size_t>(width * height) * 3) {
  for (size_t p = 0; p < bytes_.size(); p += 3) {
    bytes_[p] = background.r, bytes_[p + 1] = background.g, bytes_[p + 2] = background.b;
  }
}

Rgb Image::at(int x, int y) const {
  const size_t p =
      (static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x)) * 3;
  return {bytes_[p], bytes_[p + 1], bytes_[p + 2]};
}

void Image::blend(int x, int y, Rgb colour, float coverage) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_ || !(coverage > 0.0f)) return;
  const float a = std::min(coverage, 1.0f);
  const size_t p =
      (static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x)) * 3;
  const auto mix = [a](uint8_t under, uint8_t over) {
    return static_cast<uint8_t>(
        std::lround(static_cast<float>(under) * (1.0f - a) + static_cast<float>(over) * a));
  };
  bytes_[p] = mix(bytes_[p], colour.r);
  bytes_[p + 1] = mix(bytes_[p + 1], colour.g);
  bytes_[p + 2] = mix(bytes_[p + 2], colour.b);
}

std::string png_bytes(const Image& image) {
  const size_t row = static_cast<size_t>(image.width()) * 3;
  std::vector<uint8_t> filtered;
  filtered.reserve((row + 1) * static_cast<size_t>(image.height()));
  for (int y = 0; y < image.height(); ++y) {
    const uint8_t* line = image.bytes().data() + static_cast<size_t>(y) * row;
    filtered.push_back(1);  // filter type Sub: each byte minus the one a pixel to its left
    for (size_t i = 0; i < row; ++i) {
      filtered.push_back(static_cast<uint8_t>(line[i] - (i >= 3 ? line[i - 3] : 0)));
    }
  }
  std::string zlib;
  zlib += static_cast<char>(0x78);  // deflate, 32 KiB window
  zlib += static_cast<char>(0x01);  // no dictionary, fastest; (0x7801 % 31 == 0)
  const std::vector<uint8_t> compressed = deflate(filtered);
  zlib.append(compressed.begin(), compressed.end());
  put_u32(zlib, adler32(filtered));

  std::string header;
  put_u32(header, static_cast<uint32_t>(image.width()));
  put_u32(header, static_cast<uint32_t>(image.height()));
  header += static_cast<char>(8);  // bit depth
  header += static_cast<char>(2);  // colour type: RGB
  header += std::string(3, '\0');  // deflate, adaptive filtering, no interlace
  std::string png = "\x89PNG\r\n\x1a\n";
  chunk(png, "IHDR", header);
  chunk(png, "IDAT", zlib);
  chunk(png, "IEND", "");
  return png;
}

}  // namespace sample_files
