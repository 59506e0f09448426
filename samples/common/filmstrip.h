// SPDX-License-Identifier: MIT
// A filmstrip of a stretch of a take: the stick figure and the ball, seen from the front and from
// the side, on frames equally spaced in time, with a title band. It is drawn into an Image and
// written as PNG (png_image.h), so it needs no graphics library.
#pragma once

#include <string>

#include "common/png_image.h"
#include "common/take.h"

namespace sample_files {

/// Sheet layout: a title band of title_height_px, then a row of frame_count cells per view
/// (front, side), each row led by a label column. Front: looking at the character's face (from
/// +Z toward -Z), its left (+X) on the image's right. Side: from the character's left (+X toward
/// -X), its front (+Z) on the image's left. Every cell is centred on the first shown frame's
/// pelvis, so a step or a lean shows as a move; the floor (y = 0) is a grey line.
struct FilmstripStyle {
  int frame_count =
      10;  ///< Cells per row; the first and last frame are always shown. [Limit: >= 2]
  int cell_width_px = 150;
  int cell_height_px = 210;
  int label_width_px = 84;
  int title_height_px = 64;
  float pixels_per_m = 85.0f;  ///< One scale for every cell, so heights compare across them.
  std::string title;           ///< First title line.
  std::string subtitle;        ///< Second title line.
  /// The take frame whose nearest cell gets a thick yellow frame and highlight_label; -1: none.
  long highlight_frame = -1;
  std::string highlight_label = "contact";
};

/// Bones are blue on the character's left (+X at rest), red on its right, grey on the centre
/// line; the head is a ring on the leaf that points up at rest. The ball is a purple disc; while
/// it is outside a cell (still metres away) a purple ring on the cell's edge shows where it comes
/// from. Precondition: take_problem(take) is empty and first <= last < take.frames.size().
Image render_filmstrip(const Take& take, size_t first, size_t last, const FilmstripStyle& style);

}  // namespace sample_files
