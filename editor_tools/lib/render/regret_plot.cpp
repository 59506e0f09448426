// SPDX-License-Identifier: MIT
#include "editor_tools/lib/render/regret_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "editor_tools/lib/render/canvas.h"

namespace flinch::tools {
namespace {

constexpr int kWidth = 900, kHeight = 520;
constexpr double kLeft = 80, kRight = 40, kTop = 50, kBottom = 60;
constexpr Rgb kInk{0.12, 0.12, 0.12}, kGrid{0.88, 0.88, 0.90}, kLine{0.16, 0.38, 0.85},
    kTarget{0.85, 0.20, 0.18};

struct Frame {
  double x_max, y_max;
  double x(double v) const { return kLeft + (kWidth - kLeft - kRight) * v / x_max; }
  double y(double v) const { return kTop + (kHeight - kTop - kBottom) * (1.0 - v / y_max); }
};

void draw_axes(cairo_t* cr, const Frame& f, const std::string& title) {
  char label[32];
  cairo_set_line_width(cr, 1.0);
  for (int i = 0; i <= 5; ++i) {
    const double gx = f.x(f.x_max * i / 5.0), gy = f.y(f.y_max * i / 5.0);
    set_colour(cr, kGrid);
    cairo_move_to(cr, gx, f.y(f.y_max));
    cairo_line_to(cr, gx, f.y(0.0));
    cairo_move_to(cr, f.x(0.0), gy);
    cairo_line_to(cr, f.x(f.x_max), gy);
    cairo_stroke(cr);
    std::snprintf(label, sizeof label, "%.1f", f.x_max * i / 5.0);
    text(cr, gx - 10, f.y(0.0) + 18, label, 11, false, kInk);
    std::snprintf(label, sizeof label, "%.0f %%", 100.0 * f.y_max * i / 5.0);
    text(cr, kLeft - 48, gy + 4, label, 11, false, kInk);
  }
  set_colour(cr, kInk);
  cairo_rectangle(cr, f.x(0.0), f.y(f.y_max), f.x(f.x_max) - f.x(0.0), f.y(0.0) - f.y(f.y_max));
  cairo_stroke(cr);
  text(cr, kLeft, 28, printable(title), 15, true, kInk);
  text(cr, kLeft + 180, kHeight - 18, "CPU per threat, median (whisker: 95th percentile) [ms]", 12,
       false, kInk);
  text(cr, 8, kTop - 10, "regret / oracle's mean damage", 11, false, kInk);
}

}  // namespace

Status render_regret_plot(std::span<const RegretPoint> points, double target,
                          const std::string& title, const std::filesystem::path& png) {
  if (points.empty()) return make_error(ErrorCode::kInvalidArgument, "regret plot: no points");
  Frame f{1.0, std::max(target, 0.05)};
  for (const RegretPoint& p : points) {
    if (!std::isfinite(p.cpu_ms) || !std::isfinite(p.cpu_p95_ms) ||
        !std::isfinite(p.regret_share)) {
      return make_error(ErrorCode::kInvalidArgument,
                        "regret plot: point '" + p.label + "' is not finite");
    }
    f.x_max = std::max(f.x_max, 1.1 * p.cpu_p95_ms);
    f.y_max = std::max(f.y_max, 1.1 * p.regret_share);
  }
  Canvas canvas(kWidth, kHeight, {1.0, 1.0, 1.0});
  cairo_t* cr = canvas.cr();
  draw_axes(cr, f, title);
  // The target.
  set_colour(cr, kTarget);
  const double dash[] = {6.0, 4.0};
  cairo_set_dash(cr, dash, 2, 0.0);
  cairo_move_to(cr, f.x(0.0), f.y(target));
  cairo_line_to(cr, f.x(f.x_max), f.y(target));
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  char label[64];
  std::snprintf(label, sizeof label, "target %.0f %%", 100.0 * target);
  text(cr, f.x(f.x_max) - 90, f.y(target) - 6, label, 11, false, kTarget);
  // The curve, its whiskers and labels.
  set_colour(cr, kLine);
  cairo_set_line_width(cr, 2.0);
  for (size_t i = 0; i < points.size(); ++i) {
    const double x = f.x(points[i].cpu_ms), y = f.y(points[i].regret_share);
    if (i == 0) {
      cairo_move_to(cr, x, y);
    } else {
      cairo_line_to(cr, x, y);
    }
  }
  cairo_stroke(cr);
  cairo_set_line_width(cr, 1.0);
  // The labels, top to bottom in the order of their points, each just above its whisker; one
  // that would overlap a label already placed moves down a line at a time, so that budgets that
  // spend the same per threat stay legible and in order.
  struct Placed {
    double y, left, right;
  };
  std::vector<Placed> placed;
  constexpr double kLineHeight = 13.0, kCharWidth = 6.5;
  std::vector<size_t> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return points[a].regret_share > points[b].regret_share;  // higher regret: higher up
  });
  for (size_t i = 0; i < points.size(); ++i) {
    const RegretPoint& p = points[i];
    const double x = f.x(p.cpu_ms), y = f.y(p.regret_share);
    set_colour(cr, kLine, 0.5);
    cairo_move_to(cr, x, y);
    cairo_line_to(cr, f.x(p.cpu_p95_ms), y);
    cairo_stroke(cr);
    set_colour(cr, kLine);
    cairo_arc(cr, x, y, 4.0, 0.0, 6.2832);
    cairo_fill(cr);
  }
  for (size_t i : order) {
    const RegretPoint& p = points[i];
    const double x = f.x(p.cpu_ms), y = f.y(p.regret_share);
    std::snprintf(label, sizeof label, "%s: %.1f %%", printable(p.label).c_str(),
                  100.0 * p.regret_share);
    const double left = x + 8, right = left + kCharWidth * static_cast<double>(std::strlen(label));
    double baseline = y - 6;
    auto overlaps = [&](double b) {
      return std::any_of(placed.begin(), placed.end(), [&](const Placed& q) {
        return std::abs(q.y - b) < kLineHeight && left < q.right && q.left < right;
      });
    };
    while (overlaps(baseline)) baseline += kLineHeight;
    placed.push_back({baseline, left, right});
    text(cr, left, baseline, label, 11, false, kInk);
  }
  return canvas.write_png(png);
}

}  // namespace flinch::tools
