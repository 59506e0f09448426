// SPDX-License-Identifier: MIT
#include "common/bvh_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

namespace sample_files {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

/// a + k·360 nearest to `target`.
double nearest_turn(double a, double target) {
  return a + 360.0 * std::round((target - a) / 360.0);
}

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6f", v);
  return buffer;
}

struct Writer {
  explicit Writer(const Take& recorded) : take(recorded) {}

  const Take& take;
  std::vector<std::vector<int>> children = joint_children(take.skeleton);
  std::vector<int> order;  // joints in the order the hierarchy lists them (depth first)
  // A stream, not std::string +: GCC 12 reports a false -Wrestrict on chained string
  // concatenation at -O3 (GCC bug 105329).
  std::ostringstream text;

  void line(int depth, const std::string& s) { text << std::string(2 * depth, ' ') << s << '\n'; }

  void joint(int j, int depth) {
    order.push_back(j);
    const TakeSkeleton& s = take.skeleton;
    const size_t at = static_cast<size_t>(j);
    if (j == 0) {
      line(depth, "ROOT " + s.names[at]);
      line(depth, "{");
      line(depth + 1, "OFFSET 0.000000 0.000000 0.000000");
      line(depth + 1, "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation");
    } else {
      const Vec3& o = s.bind_local[at].translation;
      line(depth, "JOINT " + s.names[at]);
      line(depth, "{");
      line(depth + 1, "OFFSET " + num(o.x) + " " + num(o.y) + " " + num(o.z));
      line(depth + 1, "CHANNELS 3 Zrotation Xrotation Yrotation");
    }
    for (int child : children[at]) joint(child, depth + 1);
    if (children[at].empty()) {
      // Along the bone that leads here, half its length (a root alone points up).
      // The bone's offset is in the parent's frame; the End Site's OFFSET is in the leaf's own.
      const Rigid& bind = s.bind_local[at];
      const float bone = length(bind.translation);
      const Vec3 end = j == 0 || bone < 1e-6f
                           ? Vec3{0.0f, 0.1f, 0.0f}
                           : rotate(conjugate(bind.rotation), 0.5f * bind.translation);
      line(depth + 1, "End Site");
      line(depth + 1, "{");
      line(depth + 2, "OFFSET " + num(end.x) + " " + num(end.y) + " " + num(end.z));
      line(depth + 1, "}");
    }
    line(depth, "}");
  }
};

}  // namespace

EulerZxy euler_zxy(const Quat& q_in, const EulerZxy* previous) {
  const Quat q = normalized(q_in);
  const double x = q.x, y = q.y, z = q.z, w = q.w;
  // Rotation matrix entries used by R = Rz · Rx · Ry:
  //   r21 = sin x, r01 = -sin z cos x, r11 = cos z cos x, r20 = -cos x sin y, r22 = cos x cos y.
  const double r00 = 1 - 2 * (y * y + z * z), r01 = 2 * (x * y - z * w);
  const double r10 = 2 * (x * y + z * w), r11 = 1 - 2 * (x * x + z * z);
  const double r20 = 2 * (x * z - y * w), r21 = 2 * (y * z + x * w), r22 = 1 - 2 * (x * x + y * y);
  const double sx = std::clamp(r21, -1.0, 1.0);
  EulerZxy a;
  a.x = std::asin(sx) * kDeg;
  if (std::sqrt(r01 * r01 + r11 * r11) < 1e-6) {
    // Gimbal lock: cos x = 0. With sin x = +1, R00 = cos(z + y) and R10 = sin(z + y); with
    // sin x = -1 the same entries give z - y.
    a.z = previous ? previous->z : 0.0;
    const double sum = std::atan2(r10, r00) * kDeg;
    a.y = sx > 0 ? sum - a.z : a.z - sum;
    if (previous) a.y = nearest_turn(a.y, previous->y);
    return a;
  }
  a.z = std::atan2(-r01, r11) * kDeg;
  a.y = std::atan2(-r20, r22) * kDeg;
  if (!previous) return a;
  // The other solution: x' = 180 - x, z' = z + 180, y' = y + 180. Each angle moved by whole
  // turns toward the previous frame's; the pair that moves least wins.
  const EulerZxy other{a.z + 180.0, 180.0 - a.x, a.y + 180.0};
  const auto near = [previous](const EulerZxy& e) {
    return EulerZxy{nearest_turn(e.z, previous->z), nearest_turn(e.x, previous->x),
                    nearest_turn(e.y, previous->y)};
  };
  const auto distance = [previous](const EulerZxy& e) {
    return std::abs(e.z - previous->z) + std::abs(e.x - previous->x) + std::abs(e.y - previous->y);
  };
  const EulerZxy first = near(a), second = near(other);
  return distance(first) <= distance(second) ? first : second;
}

std::string bvh_document(const Take& take) {
  Writer w(take);
  w.text << "HIERARCHY\n";
  w.joint(0, 0);
  w.text << "MOTION\nFrames: " << take.frames.size() << '\n';
  w.text << "Frame Time: " << num(1.0 / static_cast<double>(take.frame_rate)) << '\n';
  std::vector<EulerZxy> previous(take.skeleton.names.size());
  for (size_t f = 0; f < take.frames.size(); ++f) {
    const std::vector<Rigid>& frame = take.frames[f];
    const Vec3& root = frame[0].translation;
    w.text << num(root.x) << ' ' << num(root.y) << ' ' << num(root.z);
    for (int j : w.order) {
      const size_t at = static_cast<size_t>(j);
      const EulerZxy e = euler_zxy(frame[at].rotation, f == 0 ? nullptr : &previous[at]);
      previous[at] = e;
      w.text << ' ' << num(e.z) << ' ' << num(e.x) << ' ' << num(e.y);
    }
    w.text << '\n';
  }
  return w.text.str();
}

}  // namespace sample_files
