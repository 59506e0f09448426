// SPDX-License-Identifier: MIT
#include "editor_tools/lib/render/filmstrip.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <vector>

#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/render/canvas.h"

namespace flinch::tools {
namespace {

constexpr double kBoneWidthM = 0.035;  // about a forearm's thickness, so limbs read as limbs
// Head radius over the neck->head distance: the canonical head joint sits at the skull's base,
// and the skull is about 2.3 neck lengths tall (Winter's proportions).
constexpr double kHeadRadiusPerNeck = 1.15;
constexpr double kTwoPi = 6.283185307179586;
constexpr double kCellPadPx = 8.0;   // clear space at a cell's left and right
constexpr double kCellTopPx = 22.0;  // band at a cell's top for its time label

// ---- geometry ----

enum class View { kFront, kSide };

// Image-horizontal coordinate of a point (metres): the front view sees +X to the right, the side
// view (from the character's left) sees +Z to the left.
double across(View v, const Vec3& p) { return v == View::kFront ? p.x() : -p.z(); }
// Larger is nearer the camera; bones are painted far to near.
double toward_camera(View v, const Vec3& p) { return v == View::kFront ? p.z() : p.x(); }

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v, double pad) {
    lo = std::min(lo, v - pad);
    hi = std::max(hi, v + pad);
  }
  double size() const { return hi > lo ? hi - lo : 0.0; }
  double mid() const { return hi >= lo ? 0.5 * (lo + hi) : 0.0; }
};

// What a set of poses covers, in both views.
struct Extent {
  Range front, side, up;
  double lowest = 0.0;  // lowest joint height (unpadded) or 0; below 0 lifts the ground line
  void add(const Vec3& p, double pad) {
    front.add(across(View::kFront, p), pad);
    side.add(across(View::kSide, p), pad);
    up.add(p.y(), pad);
    lowest = std::min(lowest, static_cast<double>(p.y()));
  }
  const Range& of(View v) const { return v == View::kFront ? front : side; }
  // Metres of height to show: from the ground (or the lowest point) to the top.
  double height() const { return std::max(up.hi, 0.0) - lowest; }
};

struct Px {
  double x, y;
};

struct Rect {
  double x, y, w, h;
};

// World-to-pixel mapping of one cell. The scale is the sheet's; only the anchors move.
struct CellMap {
  View view;
  double scale;       // px per metre
  double centre_px;   // pixel x where across() equals across_mid
  double across_mid;  // metres
  double ground_px;   // pixel y of the ground, y = 0
  Px operator()(const Vec3& p) const {
    return {centre_px + (across(view, p) - across_mid) * scale, ground_px - p.y() * scale};
  }
};

// Largest scale at which `width` x `height` metres fit `w` x `h` pixels.
double fit_scale(double width, double height, double w, double h) {
  const double sx = w / std::max(width, 1e-3);
  const double sy = h / std::max(height, 1e-3);
  return std::min(sx, sy);
}

// ---- figures ----

using Model = std::vector<Transform>;

Model forward_kinematics(const Skeleton& skeleton, const Pose& pose) {
  Model model(static_cast<size_t>(skeleton.joint_count()));
  local_to_model(skeleton, pose, model);
  return model;
}

const Vec3& position(const Model& m, int joint) {
  return m[static_cast<size_t>(joint)].translation;
}

struct Head {
  Vec3 centre = Vec3::Zero();
  Vec3 face = kForward;  // where the face points
  double radius = 0.0;   // 0: the skeleton has no head joint
};

Head head_of(const Skeleton& skeleton, const Model& model) {
  Head head;
  const int j = skeleton.find("head");
  if (j <= 0) return head;
  const Vec3 neck_to_head = skeleton.bind_local(j).translation;
  const Quat& rotation = model[static_cast<size_t>(j)].rotation;
  head.radius = kHeadRadiusPerNeck * neck_to_head.norm();
  // The skull sits above the head joint along the head's own up axis, so a nod shows.
  const Vec3 up = rotation * neck_to_head.normalized();
  head.centre = position(model, j) + up * static_cast<float>(0.8 * head.radius);
  head.face = rotation * kForward;
  return head;
}

void line(cairo_t* cr, Px a, Px b) {
  cairo_move_to(cr, a.x, a.y);
  cairo_line_to(cr, b.x, b.y);
  cairo_stroke(cr);
}

void disc(cairo_t* cr, Px c, double radius) {
  cairo_new_sub_path(cr);
  cairo_arc(cr, c.x, c.y, radius, 0.0, kTwoPi);
}

const Rgb& bone_colour(const FilmstripStyle& style, std::string_view joint_name) {
  if (joint_name.ends_with("_l")) return style.left;
  if (joint_name.ends_with("_r")) return style.right;
  return style.centre;
}

void draw_head(cairo_t* cr, const Head& head, const CellMap& map, const FilmstripStyle& style,
               double width, double alpha) {
  disc(cr, map(head.centre), head.radius * map.scale);
  set_colour(cr, style.background, alpha);
  cairo_fill_preserve(cr);
  set_colour(cr, style.centre, alpha);
  cairo_set_line_width(cr, 0.6 * width);
  cairo_stroke(cr);
  // A dot on the face side: in the side view it shows where the head looks.
  const Vec3 nose = head.centre + head.face * static_cast<float>(0.6 * head.radius);
  disc(cr, map(nose), 0.45 * width);
  cairo_fill(cr);
}

// Bones as round-capped sticks painted far to near, the head with its bone, dots at joints.
void draw_figure(cairo_t* cr, const Skeleton& skeleton, const Model& model, const CellMap& map,
                 const FilmstripStyle& style, double alpha) {
  const int n = skeleton.joint_count();
  std::vector<int> order(static_cast<size_t>(std::max(n - 1, 0)));
  std::iota(order.begin(), order.end(), 1);
  auto depth = [&](int j) {
    return toward_camera(map.view, position(model, j) + position(model, skeleton.parent(j)));
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return depth(a) < depth(b); });
  const double width = std::max(2.0, kBoneWidthM * map.scale);
  const Head head = head_of(skeleton, model);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  auto joint_dot = [&](int j) {
    set_colour(cr, style.text, alpha);
    disc(cr, map(position(model, j)), 0.32 * width);
    cairo_fill(cr);
  };
  joint_dot(0);
  for (int j : order) {
    set_colour(cr, bone_colour(style, skeleton.name(j)), alpha);
    cairo_set_line_width(cr, width);
    line(cr, map(position(model, skeleton.parent(j))), map(position(model, j)));
    if (skeleton.name(j) == "head" && head.radius > 0.0) {
      draw_head(cr, head, map, style, width, alpha);  // the circle stands for the head's dot
    } else {
      joint_dot(j);
    }
  }
}

// ---- feet ----

struct Foot {
  int ankle = -1;
  int toe = -1;
  float rest_height = 0.0f;  // height of the lower of the two joints in the bind pose
};

std::vector<Foot> find_feet(const Skeleton& skeleton) {
  const Model rest = forward_kinematics(skeleton, bind_pose(skeleton));
  std::vector<Foot> feet;
  for (const char* side : {"_l", "_r"}) {
    Foot f{skeleton.find(std::string("foot") + side), skeleton.find(std::string("toe") + side)};
    if (f.ankle < 0 || f.toe < 0) continue;
    f.rest_height = std::min(position(rest, f.ankle).y(), position(rest, f.toe).y());
    feet.push_back(f);
  }
  return feet;
}

enum class Contact { kAir, kPlanted, kSliding };

// The foot's contact at pose i, from its lower joint's height and its speed between the
// neighbouring poses (a single pose has no speed and counts as still).
Contact contact_at(std::span<const Model> models, std::span<const float> times, int i,
                   const Foot& foot) {
  const Model& m = models[static_cast<size_t>(i)];
  const int j = position(m, foot.ankle).y() < position(m, foot.toe).y() ? foot.ankle : foot.toe;
  if (position(m, j).y() - foot.rest_height > kPlantedHeightM) return Contact::kAir;
  const int last = static_cast<int>(models.size()) - 1;
  const size_t a = static_cast<size_t>(std::max(i - 1, 0));
  const size_t b = static_cast<size_t>(std::min(i + 1, last));
  const float dt = times[b] - times[a];
  if (a == b || dt <= 0.0f) return Contact::kPlanted;
  const float speed = (position(models[b], j) - position(models[a], j)).norm() / dt;
  return speed < kPlantedSpeedMps ? Contact::kPlanted : Contact::kSliding;
}

Vec3 contact_point(const Model& m, const Foot& foot) {
  const Vec3& a = position(m, foot.ankle);
  const Vec3& t = position(m, foot.toe);
  return a.y() < t.y() ? a : t;
}

// ---- tracks and sheets ----

// A PoseSequence ready to draw: forward kinematics of every pose and the ones shown.
struct Track {
  std::string label;
  std::vector<Model> models;
  std::vector<float> times;
  std::vector<PoseMarker> markers;
  std::vector<int> shown;  // pose indices, one per cell
  int highlighted = -1;    // cell with the thicker frame, or -1
};

Status check_sequence(const Skeleton& skeleton, const PoseSequence& seq) {
  const std::string who = seq.label.empty() ? "pose sequence" : "pose sequence '" + seq.label + "'";
  if (seq.poses.empty()) return make_error(ErrorCode::kInvalidArgument, who + ": no poses to draw");
  if (seq.times.size() != seq.poses.size()) {
    return make_error(ErrorCode::kInvalidArgument, who + ": needs one time per pose");
  }
  if (!seq.markers.empty() && seq.markers.size() != seq.poses.size()) {
    return make_error(ErrorCode::kInvalidArgument, who + ": needs no markers or one per pose");
  }
  for (size_t i = 0; i < seq.poses.size(); ++i) {
    if (seq.poses[i].joint_count() != skeleton.joint_count()) {
      return make_error(ErrorCode::kInvalidArgument,
                        who + ": pose " + std::to_string(i) + " does not match the skeleton");
    }
    if (!std::isfinite(seq.times[i]) || (i > 0 && seq.times[i] < seq.times[i - 1])) {
      return make_error(ErrorCode::kInvalidArgument, who + ": times must be finite and ascending");
    }
    const Pose& p = seq.poses[i];
    const bool finite = is_finite(p.root_translation) &&
                        std::all_of(p.rotations.begin(), p.rotations.end(),
                                    [](const Quat& q) { return is_finite(q); }) &&
                        (seq.markers.empty() || is_finite(seq.markers[i].position));
    if (!finite) {
      return make_error(ErrorCode::kInvalidArgument,
                        who + ": pose " + std::to_string(i) + " is not finite");
    }
  }
  return Status::success();
}

// `count` poses equally spaced in time, first and last included: the nearest pose to each.
std::vector<int> pick_shown(std::span<const float> times, int count) {
  const int n = static_cast<int>(times.size());
  std::vector<int> shown;
  for (int k = 0; k < std::min(count, n); ++k) {
    if (count >= n) {
      shown.push_back(k);
      continue;
    }
    const float u = count > 1 ? static_cast<float>(k) / static_cast<float>(count - 1) : 0.0f;
    const float target = times.front() + u * (times.back() - times.front());
    int i = static_cast<int>(std::lower_bound(times.begin(), times.end(), target) - times.begin());
    if (i == n || (i > 0 && target - times[static_cast<size_t>(i - 1)] <=
                                times[static_cast<size_t>(i)] - target)) {
      --i;
    }
    shown.push_back(i);
  }
  shown.erase(std::unique(shown.begin(), shown.end()), shown.end());
  return shown;
}

int nearest_cell(const Track& track, float time) {
  if (time < 0.0f) return -1;
  int best = -1;
  float best_gap = std::numeric_limits<float>::infinity();
  for (size_t k = 0; k < track.shown.size(); ++k) {
    const float gap = std::abs(track.times[static_cast<size_t>(track.shown[k])] - time);
    if (gap < best_gap) {
      best = static_cast<int>(k);
      best_gap = gap;
    }
  }
  return best;
}

Track make_track(const Skeleton& skeleton, const PoseSequence& seq, const FilmstripStyle& style) {
  Track t{seq.label,
          {},
          {seq.times.begin(), seq.times.end()},
          {seq.markers.begin(), seq.markers.end()},
          pick_shown(seq.times, style.frame_count)};
  for (const Pose& p : seq.poses) t.models.push_back(forward_kinematics(skeleton, p));
  t.highlighted = nearest_cell(t, style.highlight_time);
  return t;
}

void add_to_extent(const Skeleton& skeleton, const Model& model, Extent& extent) {
  for (const Transform& joint : model) extent.add(joint.translation, 0.5 * kBoneWidthM);
  const Head head = head_of(skeleton, model);
  if (head.radius > 0.0) extent.add(head.centre, head.radius);
}

struct Sheet {
  const Skeleton& skeleton;
  const FilmstripStyle& style;
  std::vector<View> views;
  std::vector<Track> tracks;
  std::vector<Foot> feet;
  Extent extent;
  double scale = 1.0;
};

// One scale for every cell: the whole motion of every track fits every cell of its view.
void fit_sheet(Sheet& sheet) {
  for (const Track& track : sheet.tracks) {
    for (const Model& m : track.models) add_to_extent(sheet.skeleton, m, sheet.extent);
    if (!sheet.style.fit_markers) continue;
    for (const PoseMarker& mk : track.markers) {
      if (mk.radius_m > 0.0f) sheet.extent.add(mk.position, mk.radius_m);
    }
  }
  const FilmstripStyle& s = sheet.style;
  const double w = s.cell_width_px - 2.0 * kCellPadPx;
  const double h = s.cell_height_px - kCellTopPx - s.ground_margin_px;
  sheet.scale = std::numeric_limits<double>::infinity();
  for (View v : sheet.views) {
    sheet.scale =
        std::min(sheet.scale, fit_scale(sheet.extent.of(v).size(), sheet.extent.height(), w, h));
  }
}

Rect cell_rect(const FilmstripStyle& s, int row, int column) {
  return {static_cast<double>(s.label_width_px + column * s.cell_width_px),
          static_cast<double>(s.title_height_px + row * s.cell_height_px),
          static_cast<double>(s.cell_width_px), static_cast<double>(s.cell_height_px)};
}

// The ground sits on a whole pixel row so that it is one crisp line in every cell.
double ground_row(const Rect& cell, double margin_px, double lowest_m, double scale) {
  return std::round(cell.y + cell.h - margin_px + std::min(lowest_m, 0.0) * scale);
}

CellMap cell_map(const Sheet& sheet, View view, const Rect& cell) {
  return {view, sheet.scale, cell.x + 0.5 * cell.w, sheet.extent.of(view).mid(),
          ground_row(cell, sheet.style.ground_margin_px, sheet.extent.lowest, sheet.scale)};
}

// ---- drawing ----

std::string seconds(float s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", static_cast<double>(s));
  return buf;
}

// A 2 px ground line from the row `ground_px` down, over a faint floor.
void draw_ground(cairo_t* cr, const FilmstripStyle& style, const Rect& cell, double ground_px) {
  set_colour(cr, style.ground, 0.10);
  cairo_rectangle(cr, cell.x, ground_px + 2.0, cell.w, cell.y + cell.h - ground_px - 2.0);
  cairo_fill(cr);
  set_colour(cr, style.ground);
  cairo_rectangle(cr, cell.x, ground_px, cell.w, 2.0);
  cairo_fill(cr);
}

// Dashed vertical line through the start pelvis, against which drift shows.
void draw_start_line(cairo_t* cr, const FilmstripStyle& style, double x_px, double top,
                     double bottom) {
  const double dash[] = {4.0, 3.0};
  set_colour(cr, style.start_line);
  cairo_set_line_width(cr, 1.0);
  cairo_set_dash(cr, dash, 2, 0.0);
  line(cr, {std::round(x_px) + 0.5, top}, {std::round(x_px) + 0.5, bottom});
  cairo_set_dash(cr, nullptr, 0, 0.0);
}

// The marker of pose i with a faint trail through the markers before it.
void draw_marker(cairo_t* cr, const FilmstripStyle& style, const Track& track, int i,
                 const CellMap& map) {
  if (track.markers.empty()) return;
  set_colour(cr, style.marker, 0.6);
  cairo_set_line_width(cr, 1.5);
  bool started = false;
  for (int k = 0; k <= i; ++k) {
    const PoseMarker& mk = track.markers[static_cast<size_t>(k)];
    if (mk.radius_m <= 0.0f) continue;
    const Px p = map(mk.position);
    if (started) {
      cairo_line_to(cr, p.x, p.y);
    } else {
      cairo_move_to(cr, p.x, p.y);
    }
    started = true;
  }
  cairo_stroke(cr);
  const PoseMarker& mk = track.markers[static_cast<size_t>(i)];
  if (mk.radius_m <= 0.0f) return;
  disc(cr, map(mk.position), std::max(2.0, mk.radius_m * map.scale));
  set_colour(cr, style.marker);
  cairo_fill_preserve(cr);
  set_colour(cr, style.text);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
}

void draw_contact(cairo_t* cr, const FilmstripStyle& style, Contact c, Px at, double size) {
  if (c == Contact::kAir) return;
  cairo_rectangle(cr, at.x - 0.5 * size, at.y - 0.5 * size, size, size);
  set_colour(cr, c == Contact::kPlanted ? style.planted : style.sliding);
  if (c == Contact::kPlanted) {
    cairo_fill(cr);
  } else {
    cairo_set_line_width(cr, 2.0);
    cairo_stroke(cr);
  }
}

void draw_feet(cairo_t* cr, const Sheet& sheet, const Track& track, int i, const CellMap& map) {
  const double size = std::max(6.0, 0.07 * map.scale);
  for (const Foot& foot : sheet.feet) {
    const Contact c = contact_at(track.models, track.times, i, foot);
    const Px at = map(contact_point(track.models[static_cast<size_t>(i)], foot));
    draw_contact(cr, sheet.style, c, {at.x, at.y + 0.3 * size}, size);
  }
}

void draw_cell_frame(cairo_t* cr, const FilmstripStyle& style, const Rect& cell, bool highlight) {
  if (highlight) {
    set_colour(cr, style.highlight);
    cairo_set_line_width(cr, 4.0);
    cairo_rectangle(cr, cell.x + 2.0, cell.y + 2.0, cell.w - 4.0, cell.h - 4.0);
  } else {
    set_colour(cr, style.start_line);
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, cell.x + 0.5, cell.y + 0.5, cell.w - 1.0, cell.h - 1.0);
  }
  cairo_stroke(cr);
}

void draw_cell(cairo_t* cr, const Sheet& sheet, const Track& track, View view, int cell_index,
               const Rect& cell) {
  const FilmstripStyle& style = sheet.style;
  const int i = track.shown[static_cast<size_t>(cell_index)];
  const CellMap map = cell_map(sheet, view, cell);
  cairo_save(cr);
  cairo_rectangle(cr, cell.x, cell.y, cell.w, cell.h);
  cairo_clip(cr);
  draw_ground(cr, style, cell, map.ground_px);
  draw_start_line(cr, style, map(position(track.models.front(), 0)).x, cell.y + kCellTopPx,
                  cell.y + cell.h);
  // A marker nearer the camera than the pelvis is painted over the figure, else under it.
  const Model& model = track.models[static_cast<size_t>(i)];
  const bool marker_in_front = !track.markers.empty() &&
                               toward_camera(view, track.markers[static_cast<size_t>(i)].position) >
                                   toward_camera(view, position(model, 0));
  if (!marker_in_front) draw_marker(cr, style, track, i, map);
  draw_figure(cr, sheet.skeleton, model, map, style, 1.0);
  if (marker_in_front) draw_marker(cr, style, track, i, map);
  draw_feet(cr, sheet, track, i, map);
  const bool highlight = cell_index == track.highlighted;
  const std::string time = seconds(track.times[static_cast<size_t>(i)]);
  text(cr, cell.x + 7.0, cell.y + 16.0,
       highlight ? time + "  " + printable(style.highlight_label) : time, 11.0, highlight,
       style.text);
  cairo_restore(cr);
  draw_cell_frame(cr, style, cell, highlight);
}

// Row label: the track's name, the view, and which way is which in that view.
void draw_row_label(cairo_t* cr, const FilmstripStyle& style, const Track& track, View view,
                    double y) {
  double line_y = y + 20.0;
  if (!track.label.empty()) {
    text(cr, 8.0, line_y, printable(track.label), 13.0, true, style.text);
    line_y += 18.0;
  }
  text(cr, 8.0, line_y, view == View::kFront ? "front" : "side", 12.0, track.label.empty(),
       style.text);
  const Rgb grey{0.45, 0.45, 0.45};
  if (view == View::kSide) text(cr, 8.0, line_y + 14.0, "(from its left)", 10.0, false, grey);
  text(cr, 8.0, line_y + 30.0, view == View::kFront ? "its left \u2192" : "\u2190 its front", 10.0,
       false, grey);
}

void draw_legend(cairo_t* cr, const FilmstripStyle& style, double x, double y) {
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_width(cr, 4.0);
  auto stick = [&](const Rgb& c, const char* what) {
    set_colour(cr, c);
    line(cr, {x, y - 4.0}, {x + 16.0, y - 4.0});
    text(cr, x + 22.0, y, what, 11.0, false, style.text);
    x += 30.0 + text_width(cr, what);
  };
  auto mark = [&](Contact c, const char* what) {
    draw_contact(cr, style, c, {x + 5.0, y - 4.0}, 8.0);
    text(cr, x + 14.0, y, what, 11.0, false, style.text);
    x += 24.0 + text_width(cr, what);
  };
  stick(style.left, "left side");
  stick(style.right, "right side");
  stick(style.centre, "centre");
  mark(Contact::kPlanted, "planted foot");
  mark(Contact::kSliding, "foot on ground, sliding");
  draw_start_line(cr, style, x + 4.0, y - 12.0, y + 2.0);
  text(cr, x + 12.0, y, "start pelvis", 11.0, false, style.text);
}

void draw_title(cairo_t* cr, const FilmstripStyle& style) {
  text(cr, 10.0, 20.0, printable(style.title), 15.0, true, style.text);
  text(cr, 10.0, 38.0, printable(style.subtitle), 12.0, false, style.text);
  draw_legend(cr, style, 14.0, 56.0);
}

// ---- output ----

// Refuses layouts that leave no room to draw in (the scale would be zero or negative).
Status check_style(const FilmstripStyle& s) {
  const bool room = s.cell_width_px >= 2 * kCellPadPx + 16 && s.ground_margin_px >= 0 &&
                    s.cell_height_px >= kCellTopPx + s.ground_margin_px + 16;
  if (s.frame_count < 1 || !room || s.label_width_px < 0 || s.title_height_px < 0 ||
      (!s.front_view && !s.side_view)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "filmstrip style: needs a frame, a view and cells with room to draw in");
  }
  return Status::success();
}

Status render_sheet(Sheet& sheet, const std::filesystem::path& png) {
  const FilmstripStyle& s = sheet.style;
  fit_sheet(sheet);
  size_t columns = 0;
  for (const Track& t : sheet.tracks) columns = std::max(columns, t.shown.size());
  const int rows = static_cast<int>(sheet.tracks.size() * sheet.views.size());
  Canvas canvas(s.label_width_px + static_cast<int>(columns) * s.cell_width_px,
                s.title_height_px + rows * s.cell_height_px, s.background);
  cairo_t* cr = canvas.cr();
  draw_title(cr, s);
  int row = 0;
  for (const Track& track : sheet.tracks) {
    for (View view : sheet.views) {
      draw_row_label(cr, s, track, view, cell_rect(s, row, 0).y);
      for (size_t k = 0; k < track.shown.size(); ++k) {
        draw_cell(cr, sheet, track, view, static_cast<int>(k),
                  cell_rect(s, row, static_cast<int>(k)));
      }
      ++row;
    }
  }
  return canvas.write_png(png);
}

Status render_sequences(const Skeleton& skeleton, std::span<const PoseSequence> sequences,
                        const FilmstripStyle& style, const std::filesystem::path& png) {
  if (Status ok = check_style(style); !ok) return ok;
  Sheet sheet{skeleton, style, {}, {}, find_feet(skeleton), {}};
  if (style.front_view) sheet.views.push_back(View::kFront);
  if (style.side_view) sheet.views.push_back(View::kSide);
  for (const PoseSequence& seq : sequences) {
    if (Status ok = check_sequence(skeleton, seq); !ok) return ok;
    sheet.tracks.push_back(make_track(skeleton, seq, style));
  }
  return render_sheet(sheet, png);
}

std::string tag_line(const Clip& clip) {
  const ClipTags& t = clip.tags();
  std::string s = t.is_idle ? "idle"
                            : "region " + std::string(to_string(t.region)) + ", from " +
                                  std::string(to_string(t.direction)) + ", " +
                                  std::string(to_string(t.intensity));
  if (!t.action.empty()) s += ", action " + t.action;
  if (t.apex_time >= 0.0f) s += ", apex " + seconds(t.apex_time);
  s += ", duration " + seconds(clip.duration()) + " (" + std::to_string(clip.frame_count()) +
       " frames";
  s += clip.looping() ? ", loops)" : ")";
  return s;
}

// ---- library overview ----

constexpr int kOverviewCellW = 160;
constexpr int kOverviewCellH = 200;
constexpr int kOverviewTitleH = 40;
constexpr double kOverviewLabelH = 26.0;
constexpr double kOverviewGroundMargin = 10.0;
constexpr double kOverviewGapPx = 14.0;  // between the front and the side panel

// A clip's key frame (apex, else middle) and first frame, moved so that the first frame's pelvis
// is above the origin: every cell then shows drift from its own start.
struct KeyFrames {
  Model first, key;
  float key_time = 0.0f;
  bool is_apex = false;
};

KeyFrames key_frames(const Skeleton& skeleton, const Clip& clip) {
  KeyFrames k;
  k.is_apex = clip.tags().apex_time >= 0.0f;
  k.key_time = k.is_apex ? clip.tags().apex_time : 0.5f * clip.duration();
  Pose first(clip.joint_count()), key(clip.joint_count());
  clip.frame_pose(0, first);
  clip.sample(k.key_time, key);
  const Vec3 shift(first.root_translation.x(), 0.0f, first.root_translation.z());
  first.root_translation -= shift;
  key.root_translation -= shift;
  k.first = forward_kinematics(skeleton, first);
  k.key = forward_kinematics(skeleton, key);
  return k;
}

// The front and side panels of one overview cell, side by side at the library's scale, a gap
// of kOverviewGapPx between them.
struct Panels {
  CellMap front, side;
  double divider_px;  // pixel x of the middle of the gap
};

Panels overview_panels(const Extent& e, double scale, const Rect& cell) {
  const double front_w = e.front.size() * scale;
  const double side_w = e.side.size() * scale;
  const double x0 = cell.x + 0.5 * (cell.w - front_w - side_w - kOverviewGapPx);
  const double ground = ground_row(cell, kOverviewGroundMargin, e.lowest, scale);
  return {{View::kFront, scale, x0 + 0.5 * front_w, e.front.mid(), ground},
          {View::kSide, scale, x0 + front_w + kOverviewGapPx + 0.5 * side_w, e.side.mid(), ground},
          std::round(x0 + front_w + 0.5 * kOverviewGapPx) + 0.5};
}

void draw_overview_label(cairo_t* cr, const FilmstripStyle& style, const Clip& clip,
                         const KeyFrames& k, const Rect& cell) {
  std::string name = printable(clip.name());
  const double room = cell.w - 8.0;
  set_font(cr, 10.0, true);
  const double size = std::clamp(10.0 * room / std::max(1.0, text_width(cr, name)), 8.0, 10.0);
  set_font(cr, size, true);
  if (text_width(cr, name) > room) {
    while (name.size() > 1 && text_width(cr, name + "...") > room) name.pop_back();
    name += "...";
  }
  text(cr, cell.x + 4.0, cell.y + 12.0, name, size, true, style.text);
  const std::string when = (k.is_apex ? "apex " : "middle ") + seconds(k.key_time);
  text(cr, cell.x + 4.0, cell.y + 23.0, when, 9.0, false, {0.45, 0.45, 0.45});
}

void draw_overview_cell(cairo_t* cr, const Skeleton& skeleton, const Clip& clip, const KeyFrames& k,
                        const Panels& panels, const Rect& cell) {
  const FilmstripStyle style;
  cairo_save(cr);
  cairo_rectangle(cr, cell.x, cell.y, cell.w, cell.h);
  cairo_clip(cr);
  draw_ground(cr, style, cell, panels.front.ground_px);
  set_colour(cr, style.start_line, 0.5);
  cairo_set_line_width(cr, 1.0);
  line(cr, {panels.divider_px, cell.y + kOverviewLabelH + 6.0},
       {panels.divider_px, panels.front.ground_px - 6.0});
  for (const CellMap& map : {panels.front, panels.side}) {
    draw_start_line(cr, style, map(Vec3::Zero()).x, cell.y + kOverviewLabelH, cell.y + cell.h);
    draw_figure(cr, skeleton, k.first, map, style, 0.2);
    draw_figure(cr, skeleton, k.key, map, style, 1.0);
  }
  draw_overview_label(cr, style, clip, k, cell);
  cairo_restore(cr);
  draw_cell_frame(cr, style, cell, false);
}

}  // namespace

Status render_pose_filmstrip(const Skeleton& skeleton, std::span<const Pose> poses,
                             std::span<const float> times, const FilmstripStyle& style,
                             const std::filesystem::path& png,
                             std::span<const PoseMarker> markers) {
  const PoseSequence seq{"", poses, times, markers};
  return render_sequences(skeleton, std::span<const PoseSequence>(&seq, 1), style, png);
}

Status render_comparison_filmstrip(const Skeleton& skeleton, const PoseSequence& naive,
                                   const PoseSequence& ours, const FilmstripStyle& style,
                                   const std::filesystem::path& png) {
  PoseSequence both[2] = {naive, ours};
  if (both[0].label.empty()) both[0].label = "naive";
  if (both[1].label.empty()) both[1].label = "ours";
  return render_sequences(skeleton, both, style, png);
}

Status render_clip_filmstrip(const Skeleton& skeleton, const Clip& clip,
                             const FilmstripStyle& style, const std::filesystem::path& png) {
  const std::string name(clip.name());
  if (clip.frame_count() < 1) {
    return make_error(ErrorCode::kInvalidArgument, "clip '" + name + "': no frames to draw");
  }
  if (clip.joint_count() != skeleton.joint_count()) {
    return make_error(ErrorCode::kInvalidArgument, "clip '" + name + "': not of this skeleton");
  }
  // Every frame, not only the shown ones: the neighbours give the feet's speed.
  std::vector<Pose> poses;
  std::vector<float> times;
  for (int f = 0; f < clip.frame_count(); ++f) {
    clip.frame_pose(f, poses.emplace_back(clip.joint_count()));
    times.push_back(static_cast<float>(f) / clip.frame_rate());
  }
  FilmstripStyle s = style;
  if (s.title.empty()) s.title = name;
  if (s.subtitle.empty()) s.subtitle = tag_line(clip);
  if (s.highlight_time < 0.0f) s.highlight_time = clip.tags().apex_time;
  return render_pose_filmstrip(skeleton, poses, times, s, png);
}

Status render_library_overview(const Library& library, const std::filesystem::path& png,
                               int columns) {
  if (library.clip_count() == 0)
    return make_error(ErrorCode::kInvalidArgument, "library has no clips");
  if (columns < 1)
    return make_error(ErrorCode::kInvalidArgument, "overview needs a column or more");
  const Skeleton& skeleton = library.skeleton();
  std::vector<KeyFrames> keys;
  Extent extent;
  for (const Clip& clip : library.clips()) {
    keys.push_back(key_frames(skeleton, clip));
    add_to_extent(skeleton, keys.back().first, extent);
    add_to_extent(skeleton, keys.back().key, extent);
  }
  const double scale = fit_scale(extent.front.size() + extent.side.size(), extent.height(),
                                 kOverviewCellW - 2.0 * kCellPadPx - kOverviewGapPx,
                                 kOverviewCellH - kOverviewLabelH - kOverviewGroundMargin - 4.0);
  columns = std::min(columns, library.clip_count());
  const int rows = (library.clip_count() + columns - 1) / columns;
  const FilmstripStyle style;
  Canvas canvas(columns * kOverviewCellW, kOverviewTitleH + rows * kOverviewCellH,
                style.background);
  text(canvas.cr(), 10.0, 18.0, std::to_string(library.clip_count()) + " clips", 14.0, true,
       style.text);
  text(canvas.cr(), 10.0, 34.0,
       "each cell: front | side (from its left) at the apex (middle frame if none); faint: first "
       "frame",
       11.0, false, style.text);
  for (int i = 0; i < library.clip_count(); ++i) {
    const Rect cell{static_cast<double>((i % columns) * kOverviewCellW),
                    static_cast<double>(kOverviewTitleH + (i / columns) * kOverviewCellH),
                    kOverviewCellW, kOverviewCellH};
    draw_overview_cell(canvas.cr(), skeleton, library.clip(i), keys[static_cast<size_t>(i)],
                       overview_panels(extent, scale, cell), cell);
  }
  return canvas.write_png(png);
}

std::string sanitize_file_name(std::string_view name) {
  std::string out(name);
  for (char& c : out) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_' || c == '.';
    if (!safe) c = '_';
  }
  if (out.empty()) return "_";
  if (out.front() == '.') out.front() = '_';
  return out;
}

}  // namespace flinch::tools
