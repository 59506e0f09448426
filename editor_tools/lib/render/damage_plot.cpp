// SPDX-License-Identifier: MIT
#include "editor_tools/lib/render/damage_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "editor_tools/lib/render/canvas.h"

namespace flinch::tools {
namespace {

constexpr int kWidth = 1000, kHeight = 560;
constexpr double kLeft = 70, kRight = 310, kTop = 50, kBottom = 60;

constexpr Rgb kPalette[] = {{0.10, 0.10, 0.10}, {0.85, 0.20, 0.18}, {0.55, 0.55, 0.58},
                            {0.90, 0.60, 0.10}, {0.16, 0.38, 0.85}, {0.10, 0.60, 0.55},
                            {0.55, 0.30, 0.75}, {0.40, 0.65, 0.20}};

// The x range: up to the 98th percentile of all damages, so one extreme hit does not squash
// every curve against the left edge.
double x_limit(std::span<const DamageSeries> series) {
  std::vector<float> all;
  for (const DamageSeries& s : series) all.insert(all.end(), s.damages.begin(), s.damages.end());
  std::sort(all.begin(), all.end());
  const double p98 = all.empty() ? 1.0 : all[all.size() * 98 / 100];
  return std::max(p98, 1e-3);
}

void draw_axes(cairo_t* cr, double x_max, const std::string& title) {
  const Rgb ink{0.12, 0.12, 0.12}, grid{0.88, 0.88, 0.90};
  const double w = kWidth - kLeft - kRight, h = kHeight - kTop - kBottom;
  char label[32];
  cairo_set_line_width(cr, 1.0);
  for (int i = 0; i <= 5; ++i) {
    const double gx = kLeft + w * i / 5.0, gy = kTop + h * (1.0 - i / 5.0);
    set_colour(cr, grid);
    cairo_move_to(cr, gx, kTop);
    cairo_line_to(cr, gx, kTop + h);
    cairo_move_to(cr, kLeft, gy);
    cairo_line_to(cr, kLeft + w, gy);
    cairo_stroke(cr);
    std::snprintf(label, sizeof label, "%.2f", x_max * i / 5.0);
    text(cr, gx - 12, kTop + h + 18, label, 11, false, ink);
    std::snprintf(label, sizeof label, "%d %%", 20 * i);
    text(cr, kLeft - 42, gy + 4, label, 11, false, ink);
  }
  set_colour(cr, ink);
  cairo_rectangle(cr, kLeft, kTop, w, h);
  cairo_stroke(cr);
  text(cr, kLeft, 28, printable(title), 15, true, ink);
  text(cr, kLeft + w / 2 - 110, kHeight - 18, "damage of the chosen response (eq. 1)", 12, false,
       ink);
  text(cr, 8, kTop - 10, "share of scenarios with at most that damage", 11, false, ink);
}

void draw_series(cairo_t* cr, const DamageSeries& s, double x_max, const Rgb& colour, int slot) {
  const double w = kWidth - kLeft - kRight, h = kHeight - kTop - kBottom;
  std::vector<float> d = s.damages;
  std::sort(d.begin(), d.end());
  set_colour(cr, colour);
  cairo_set_line_width(cr, 2.0);
  cairo_move_to(cr, kLeft, kTop + h);
  for (size_t i = 0; i < d.size(); ++i) {
    const double x = kLeft + w * std::min(1.0, static_cast<double>(d[i]) / x_max);
    const double y = kTop + h * (1.0 - static_cast<double>(i + 1) / static_cast<double>(d.size()));
    cairo_line_to(cr, x, y);
  }
  cairo_stroke(cr);
  // Legend with the mean.
  double mean = 0.0;
  for (float v : d) mean += v;
  mean /= static_cast<double>(std::max<size_t>(d.size(), 1));
  const double ly = kTop + 14 + 22.0 * slot;
  cairo_move_to(cr, kWidth - kRight + 14, ly - 4);
  cairo_line_to(cr, kWidth - kRight + 38, ly - 4);
  cairo_stroke(cr);
  char label[96];
  std::snprintf(label, sizeof label, "%s  (mean %.3f)", printable(s.name).c_str(), mean);
  text(cr, kWidth - kRight + 44, ly, label, 11, false, {0.12, 0.12, 0.12});
}

}  // namespace

Status render_damage_plot(std::span<const DamageSeries> series, const std::string& title,
                          const std::filesystem::path& png) {
  if (series.empty()) return make_error(ErrorCode::kInvalidArgument, "damage plot: no series");
  for (const DamageSeries& s : series) {
    if (s.damages.empty() || !std::all_of(s.damages.begin(), s.damages.end(),
                                          [](float v) { return std::isfinite(v); })) {
      return make_error(ErrorCode::kInvalidArgument,
                        "damage plot: series '" + s.name + "' is empty or not finite");
    }
  }
  Canvas canvas(kWidth, kHeight, {1.0, 1.0, 1.0});
  const double x_max = x_limit(series);
  draw_axes(canvas.cr(), x_max, title);
  for (size_t i = 0; i < series.size(); ++i) {
    draw_series(canvas.cr(), series[i], x_max, kPalette[i % std::size(kPalette)],
                static_cast<int>(i));
  }
  return canvas.write_png(png);
}

}  // namespace flinch::tools
