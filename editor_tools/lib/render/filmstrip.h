// SPDX-License-Identifier: MIT
// Contact sheets of motion as PNG files, for judging a clip the way an animator does: stick
// figures drawn from the skeleton's forward kinematics, a row per view, equally spaced frames,
// one scale for the whole sheet so that a duck, a lean or a step reads as a change of shape and
// position from cell to cell, and planted or sliding feet marked.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "editor_tools/lib/render/colour.h"
#include "runtime/anim/clip.h"
#include "runtime/anim/library.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "runtime/core/result.h"

namespace flinch::tools {

/// Layout and colours of a sheet. Pixel layout: a title band of title_height_px at the top, then
/// one row of cells per (sequence, view), each row led by a label column of label_width_px. The
/// sheet is label_width_px + cells × cell_width_px wide and title_height_px + rows ×
/// cell_height_px tall. In every cell the ground (y = 0) is a 2 px line whose top pixel row is
/// ground_margin_px above the cell's bottom edge (the row just below its last), unless part of the
/// motion goes below the ground, in which case the line rises so that the lowest point shows.
struct FilmstripStyle {
  int frame_count = 8;  ///< Cells per row; the first and last pose are always shown.
  int cell_width_px = 150;
  int cell_height_px = 210;
  int label_width_px = 84;
  int title_height_px = 64;  ///< Title, subtitle and the colour legend.
  int ground_margin_px = 14;
  /// Front: looking at the character's face (from +Z toward −Z), its left (+X) on the image's
  /// right. Side: from the character's left (+X toward −X), its front (+Z) on the image's left.
  bool front_view = true;
  bool side_view = true;
  /// Whether markers (a ball) count when fitting the scale. Off by default: a ball thrown from
  /// metres away would shrink the character; markers outside a cell are clipped.
  bool fit_markers = false;
  /// First title line; render_clip_filmstrip uses the clip's name when empty.
  std::string title;
  /// Second title line; render_clip_filmstrip uses the clip's tags when empty.
  std::string subtitle;
  /// Time whose nearest cell gets a thicker frame; render_clip_filmstrip uses the apex time.
  /// [Units: s] [Default: -1 = none]
  float highlight_time = -1.0f;
  std::string highlight_label = "apex";  ///< Written after the highlighted cell's time.

  Rgb background{1.0, 1.0, 1.0};
  Rgb text{0.12, 0.12, 0.12};
  Rgb left{0.16, 0.38, 0.85};    ///< Bones of the character's left side (+X).
  Rgb right{0.85, 0.20, 0.18};   ///< Bones of its right side.
  Rgb centre{0.25, 0.25, 0.27};  ///< Pelvis, spine, neck, head.
  Rgb ground{0.45, 0.36, 0.26};
  Rgb start_line{0.70, 0.70, 0.74};  ///< Vertical line through the first pose's pelvis.
  Rgb planted{0.10, 0.62, 0.20};     ///< Foot on the ground and still (filled square).
  Rgb sliding{1.00, 0.45, 0.00};     ///< Foot on the ground but moving (hollow square).
  Rgb highlight{0.98, 0.76, 0.00};   ///< Frame of the cell nearest highlight_time.
  Rgb marker{0.55, 0.25, 0.75};      ///< Ball fill.
};

/// Something drawn with a pose, e.g. the ball of a throw: a circle of radius_m at position
/// (character space). A radius <= 0 draws nothing (the ball is not in flight yet).
struct PoseMarker {
  Vec3 position = Vec3::Zero();  ///< [Units: m]
  float radius_m = 0.0f;         ///< [Units: m]
};

/// A motion as poses with times, e.g. a transition or a clip sampled densely. Pass every pose,
/// not just the ones to show: the sheet picks frame_count of them equally spaced in time, and the
/// neighbours of a shown pose give its feet's speed.
struct PoseSequence {
  std::string label;                    ///< Row label, e.g. "ours"; may be empty.
  std::span<const Pose> poses;          ///< At least one.
  std::span<const float> times;         ///< One per pose, ascending. [Units: s]
  std::span<const PoseMarker> markers;  ///< Empty, or one per pose.
};

/// Foot contact rule: the foot's lower joint (ankle or toe) is within 1 cm of its height in the
/// bind pose (joints sit above the sole, so the bind pose is the standing height) and moves
/// slower than 2 cm/s.
inline constexpr float kPlantedHeightM = 0.01f;
inline constexpr float kPlantedSpeedMps = 0.02f;

/// Two rows (front, side) of style.frame_count frames equally spaced over the clip, first and
/// last included, each cell labelled with its time; the title holds the clip's name and tags.
/// Errors: a clip with no frames or of another skeleton; a PNG that cannot be encoded or written
/// (the message names the path).
Status render_clip_filmstrip(const Skeleton& skeleton, const Clip& clip,
                             const FilmstripStyle& style, const std::filesystem::path& png);

/// The same sheet for any poses with times; markers (empty, or one per pose) are drawn as
/// circles, with a faint trail of their earlier positions.
Status render_pose_filmstrip(const Skeleton& skeleton, std::span<const Pose> poses,
                             std::span<const float> times, const FilmstripStyle& style,
                             const std::filesystem::path& png,
                             std::span<const PoseMarker> markers = {});

/// Two motions on one sheet at one scale, rows "naive · front", "naive · side", "ours · front",
/// "ours · side" (labels from the sequences; "naive" and "ours" when empty), to compare blends.
Status render_comparison_filmstrip(const Skeleton& skeleton, const PoseSequence& naive,
                                   const PoseSequence& ours, const FilmstripStyle& style,
                                   const std::filesystem::path& png);

/// One small cell per clip in a grid of `columns`: front and side views side by side of the apex
/// frame (the middle frame when the clip has no apex) over a faint ghost of the first frame,
/// labelled with the clip's name. Every cell has the same scale, so sizes compare.
Status render_library_overview(const Library& library, const std::filesystem::path& png,
                               int columns = 10);

/// `name` made safe as a file name: every character other than ASCII letters, digits, '-', '_'
/// and '.' becomes '_', as does a leading '.' (no hidden files, no "..").
std::string sanitize_file_name(std::string_view name);

}  // namespace flinch::tools
