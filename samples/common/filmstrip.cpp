// SPDX-License-Identifier: MIT
#include "common/filmstrip.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/bitmap_font.h"

namespace sample_files {
namespace {

const Rgb kBackground{255, 255, 255};
const Rgb kInk{40, 40, 44};
const Rgb kLeft{41, 97, 217};  // the glTF materials' colours (gltf_writer.cpp)
const Rgb kRight{217, 51, 46};
const Rgb kCentre{64, 64, 69};
const Rgb kBall{140, 64, 191};
const Rgb kGround{150, 150, 156};
const Rgb kCellBorder{225, 225, 230};
const Rgb kHighlight{250, 194, 0};

constexpr int kGroundMarginPx = 14;
constexpr float kBoneHalfWidthPx = 2.0f;
constexpr float kHeadRadiusM = 0.1f;

struct Point {
  float x = 0.0f, y = 0.0f;
};

/// Pixels a drawing may touch: one cell.
struct Clip {
  int x0, y0, x1, y1;  // inclusive-exclusive
};

float distance_to_segment(const Point& p, const Point& a, const Point& b) {
  const float dx = b.x - a.x, dy = b.y - a.y;
  const float len2 = dx * dx + dy * dy;
  float t = len2 > 0.0f ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0f;
  t = std::clamp(t, 0.0f, 1.0f);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

/// Calls shade(px, py, centre) for every pixel of the box around [lo, hi] inside the clip; the
/// coverage it returns (distance based, so edges are anti-aliased) is blended in.
template <typename Coverage>
void paint(Image& image, const Clip& clip, Point lo, Point hi, Rgb colour, Coverage coverage) {
  const int x0 = std::max(clip.x0, static_cast<int>(std::floor(lo.x)) - 1);
  const int y0 = std::max(clip.y0, static_cast<int>(std::floor(lo.y)) - 1);
  const int x1 = std::min(clip.x1, static_cast<int>(std::ceil(hi.x)) + 2);
  const int y1 = std::min(clip.y1, static_cast<int>(std::ceil(hi.y)) + 2);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const Point centre{static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f};
      image.blend(x, y, colour, coverage(centre));
    }
  }
}

void line(Image& image, const Clip& clip, Point a, Point b, float half_width, Rgb colour) {
  const Point lo{std::min(a.x, b.x) - half_width, std::min(a.y, b.y) - half_width};
  const Point hi{std::max(a.x, b.x) + half_width, std::max(a.y, b.y) + half_width};
  paint(image, clip, lo, hi, colour, [&](const Point& p) {
    return std::clamp(half_width + 0.5f - distance_to_segment(p, a, b), 0.0f, 1.0f);
  });
}

void disc(Image& image, const Clip& clip, Point c, float radius, Rgb colour) {
  paint(image, clip, {c.x - radius, c.y - radius}, {c.x + radius, c.y + radius}, colour,
        [&](const Point& p) {
          return std::clamp(radius + 0.5f - std::hypot(p.x - c.x, p.y - c.y), 0.0f, 1.0f);
        });
}

void ring(Image& image, const Clip& clip, Point c, float radius, float half_width, Rgb colour) {
  const float r = radius + half_width;
  paint(image, clip, {c.x - r, c.y - r}, {c.x + r, c.y + r}, colour, [&](const Point& p) {
    const float d = std::abs(std::hypot(p.x - c.x, p.y - c.y) - radius);
    return std::clamp(half_width + 0.5f - d, 0.0f, 1.0f);
  });
}

void rectangle(Image& image, int x0, int y0, int x1, int y1, int width, Rgb colour) {
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const bool edge = x < x0 + width || x >= x1 - width || y < y0 + width || y >= y1 - width;
      if (edge) image.blend(x, y, colour, 1.0f);
    }
  }
}

std::string fixed(float v, int decimals) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, static_cast<double>(v));
  return buffer;
}

enum class View { kFront, kSide };

/// What the drawing needs of the skeleton, worked out once.
struct Figure {
  std::vector<Rgb> bone_colour;  // per joint: of the bone from its parent to it
  std::vector<bool> is_head;     // per joint: a leaf that points up at rest
  std::vector<Vec3> leaf_along;  // per joint: a leaf's bone direction in its own frame

  explicit Figure(const TakeSkeleton& s) {
    const size_t n = s.names.size();
    const std::vector<std::vector<int>> children = joint_children(s);
    const std::vector<Rigid> rest = rest_transforms(s);
    for (size_t j = 0; j < n; ++j) {
      const float x = rest[j].translation.x;
      bone_colour.push_back(x > 1e-3f ? kLeft : x < -1e-3f ? kRight : kCentre);
      const float bone = length(s.bind_local[j].translation);
      const Vec3 along = j > 0 && bone > 1e-6f ? rotate(conjugate(s.bind_local[j].rotation),
                                                        (1.0f / bone) * s.bind_local[j].translation)
                                               : Vec3{0.0f, 1.0f, 0.0f};
      leaf_along.push_back(along);
      is_head.push_back(children[j].empty() && rotate(rest[j].rotation, along).y > 0.7071f);
    }
  }
};

class Sheet {
 public:
  Sheet(const Take& take, const FilmstripStyle& style)
      : take_(take),
        style_(style),
        figure_(take.skeleton),
        image_(style.label_width_px + style.frame_count * style.cell_width_px,
               style.title_height_px + 2 * style.cell_height_px, kBackground) {}

  Image draw(size_t first, size_t last) {
    draw_text(image_, 10, 10, style_.title, kInk, 2);
    draw_text(image_, 10, 28, style_.subtitle, kInk, 2);
    legend(10, 46);
    const std::vector<size_t> shown = shown_frames(first, last);
    const Vec3 origin = scene_transforms(take_, shown.front())[0].translation;
    const size_t highlighted = highlighted_cell(shown);
    for (int row = 0; row < 2; ++row) {
      const View view = row == 0 ? View::kFront : View::kSide;
      const int top = style_.title_height_px + row * style_.cell_height_px;
      draw_text(image_, 10, top + style_.cell_height_px / 2 - 5,
                view == View::kFront ? "front" : "side", kInk, 2);
      for (size_t c = 0; c < shown.size(); ++c) {
        const int left = style_.label_width_px + static_cast<int>(c) * style_.cell_width_px;
        const Clip clip{left, top, left + style_.cell_width_px, top + style_.cell_height_px};
        rectangle(image_, clip.x0, clip.y0, clip.x1, clip.y1, 1, kCellBorder);
        cell(clip, view, shown[c], origin);
        if (row == 0) {
          const float t = static_cast<float>(shown[c] - first) / take_.frame_rate;
          draw_text(image_, left + 6, top + 6, fixed(t, 2) + " s", kInk, 2);
        }
        if (c == highlighted) {
          rectangle(image_, clip.x0, clip.y0, clip.x1, clip.y1, 3, kHighlight);
          if (row == 0) {
            draw_text(image_, left + 6, top + 20, style_.highlight_label, kInk, 2);
          }
        }
      }
    }
    return std::move(image_);
  }

 private:
  std::vector<size_t> shown_frames(size_t first, size_t last) const {
    std::vector<size_t> shown;
    const int count = std::max(2, style_.frame_count);
    for (int i = 0; i < count; ++i) {
      const double u = static_cast<double>(i) / static_cast<double>(count - 1);
      shown.push_back(first +
                      static_cast<size_t>(std::lround(u * static_cast<double>(last - first))));
    }
    return shown;
  }

  size_t highlighted_cell(const std::vector<size_t>& shown) const {
    if (style_.highlight_frame < 0) return shown.size();  // none
    size_t best = 0;
    for (size_t c = 1; c < shown.size(); ++c) {
      const long d = std::labs(static_cast<long>(shown[c]) - style_.highlight_frame);
      if (d < std::labs(static_cast<long>(shown[best]) - style_.highlight_frame)) best = c;
    }
    return best;
  }

  void legend(int x, int y) {
    const struct {
      Rgb colour;
      const char* text;
    } entries[] = {{kLeft, "left"}, {kRight, "right"}, {kCentre, "centre"}, {kBall, "ball"}};
    for (const auto& e : entries) {
      for (int dy = 0; dy < 10; ++dy) {
        for (int dx = 0; dx < 10; ++dx) image_.blend(x + dx, y + dy, e.colour, 1.0f);
      }
      draw_text(image_, x + 14, y, e.text, kInk, 2);
      x += 14 + text_width(e.text, 2) + 18;
    }
  }

  Point project(const Clip& clip, View view, const Vec3& p, const Vec3& origin) const {
    const float centre_x = 0.5f * static_cast<float>(clip.x0 + clip.x1);
    const float ground_y = static_cast<float>(clip.y1 - kGroundMarginPx);
    const float across = view == View::kFront ? p.x - origin.x : -(p.z - origin.z);
    return {centre_x + across * style_.pixels_per_m, ground_y - p.y * style_.pixels_per_m};
  }

  void cell(const Clip& clip, View view, size_t frame, const Vec3& origin) {
    const float ground_y = static_cast<float>(clip.y1 - kGroundMarginPx);
    line(image_, clip, {static_cast<float>(clip.x0), ground_y},
         {static_cast<float>(clip.x1), ground_y}, 1.0f, kGround);
    const std::vector<Rigid> scene = scene_transforms(take_, frame);
    const TakeSkeleton& s = take_.skeleton;
    for (size_t j = 1; j < scene.size(); ++j) {
      const size_t parent = static_cast<size_t>(s.parents[j]);
      line(image_, clip, project(clip, view, scene[parent].translation, origin),
           project(clip, view, scene[j].translation, origin), kBoneHalfWidthPx,
           figure_.bone_colour[j]);
    }
    for (size_t j = 0; j < scene.size(); ++j) {
      if (!figure_.is_head[j]) continue;
      const Vec3 up = rotate(scene[j].rotation, figure_.leaf_along[j]);
      const Vec3 centre = scene[j].translation + (0.8f * kHeadRadiusM) * up;
      ring(image_, clip, project(clip, view, centre, origin), kHeadRadiusM * style_.pixels_per_m,
           1.5f, kCentre);
    }
    if (take_.ball.empty() || take_.ball[frame].radius_m <= 0.0f) return;
    const BallFrame& ball = take_.ball[frame];
    const Point at = project(clip, view, ball.position, origin);
    const float radius = std::max(3.0f, ball.radius_m * style_.pixels_per_m);
    const float inset = radius + 3.0f;
    const Point edge{
        std::clamp(at.x, static_cast<float>(clip.x0) + inset, static_cast<float>(clip.x1) - inset),
        std::clamp(at.y, static_cast<float>(clip.y0) + inset, static_cast<float>(clip.y1) - inset)};
    if (edge.x == at.x && edge.y == at.y) {
      disc(image_, clip, at, radius, kBall);
    } else {
      ring(image_, clip, edge, radius, 1.5f, kBall);  // still outside the cell: where it comes from
    }
  }

  const Take& take_;
  const FilmstripStyle& style_;
  Figure figure_;
  Image image_;
};

}  // namespace

Image render_filmstrip(const Take& take, size_t first, size_t last, const FilmstripStyle& style) {
  return Sheet(take, style).draw(first, last);
}

}  // namespace sample_files
