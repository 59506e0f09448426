// SPDX-License-Identifier: MIT
#include "common/bitmap_font.h"

#include <cctype>

namespace sample_files {
namespace {

constexpr int kGlyphWidth = 3, kGlyphHeight = 5, kAdvance = 4;  // font pixels

struct Glyph {
  char c;
  const char* rows;  // five rows of three, top first: '#' set, '.' clear
};

constexpr Glyph kGlyphs[] = {
    {'A', ".#.#.#####.##.#"}, {'B', "##.#.###.#.###."}, {'C', ".###..#..#...##"},
    {'D', "##.#.##.##.###."}, {'E', "####..##.#..###"}, {'F', "####..##.#..#.."},
    {'G', ".###..#.##.#.##"}, {'H', "#.##.#####.##.#"}, {'I', "###.#..#..#.###"},
    {'J', "..#..#..##.#.#."}, {'K', "#.##.###.#.##.#"}, {'L', "#..#..#..#..###"},
    {'M', "#.########.##.#"}, {'N', "##.#.##.##.##.#"}, {'O', ".#.#.##.##.#.#."},
    {'P', "##.#.###.#..#.."}, {'Q', ".#.#.##.###..##"}, {'R', "##.#.###.#.##.#"},
    {'S', ".###...#...###."}, {'T', "###.#..#..#..#."}, {'U', "#.##.##.##.####"},
    {'V', "#.##.##.##.#.#."}, {'W', "#.##.########.#"}, {'X', "#.##.#.#.#.##.#"},
    {'Y', "#.##.#.#..#..#."}, {'Z', "###..#.#.#..###"}, {'0', "####.##.##.####"},
    {'1', ".#.##..#..#.###"}, {'2', "##...#.#.#..###"}, {'3', "##...#.#...###."},
    {'4', "#.##.####..#..#"}, {'5', "####..##...###."}, {'6', ".###..####.####"},
    {'7', "###..#.#..#..#."}, {'8', "####.#####.####"}, {'9', "####.####..###."},
    {'.', ".............#."}, {',', "..........#..#."}, {':', "....#.....#...."},
    {'-', "......###......"}, {'>', "#...#...#.#.#.."}, {'(', ".#.#..#..#...#."},
    {')', ".#...#..#..#.#."}, {'/', "..#..#.#.#..#.."}, {'%', "#.#..#.#.#..#.#"},
    {'_', "............###"}, {'+', "....#.###.#...."}, {';', "....#.....#.#.."},
    {'=', "...###...###..."}, {'?', "##...#.#.....#."}, {' ', "..............."},
};

const char* rows_of(char c) {
  const char upper = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const char* unknown = nullptr;
  for (const Glyph& g : kGlyphs) {
    if (g.c == upper) return g.rows;
    if (g.c == '?') unknown = g.rows;
  }
  return unknown;
}

}  // namespace

int text_width(std::string_view text, int scale) {
  if (text.empty()) return 0;
  return (static_cast<int>(text.size()) * kAdvance - (kAdvance - kGlyphWidth)) * scale;
}

void draw_text(Image& image, int x, int y, std::string_view text, Rgb colour, int scale) {
  for (size_t i = 0; i < text.size(); ++i) {
    const char* rows = rows_of(text[i]);
    const int left = x + static_cast<int>(i) * kAdvance * scale;
    for (int r = 0; r < kGlyphHeight; ++r) {
      for (int c = 0; c < kGlyphWidth; ++c) {
        if (rows[r * kGlyphWidth + c] != '#') continue;
        for (int dy = 0; dy < scale; ++dy) {
          for (int dx = 0; dx < scale; ++dx) {
            image.blend(left + c * scale + dx, y + r * scale + dy, colour, 1.0f);
          }
        }
      }
    }
  }
}

}  // namespace sample_files
