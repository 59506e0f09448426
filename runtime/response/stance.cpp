// SPDX-License-Identifier: MIT
#include "runtime/response/stance.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "runtime/anim/leg_ik.h"
#include "runtime/anim/skeleton.h"
#include "runtime/physics/ragdoll.h"
#include "runtime/synthesis/balance.h"

namespace flinch {
namespace {

Segment foot_segment(int side) { return side == kLeftLeg ? Segment::kFootL : Segment::kFootR; }
size_t joint_index(Role r) { return static_cast<size_t>(r); }

// A foot's sole: its capsule's axis end points and radius, and its lowest point's height.
struct Sole {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  float radius = 0.0f;
  float lowest() const { return std::min(a.y(), b.y()) - radius; }
  Vec3 center() const { return 0.5f * (a + b); }
};

Sole sole_at(const BodySegment& foot, const Transform& foot_joint) {
  const Transform capsule = foot_joint * Transform{foot.capsule.rotation, foot.capsule.center};
  const Vec3 half = capsule.rotation * Vec3(0.0f, foot.capsule.half_length, 0.0f);
  return {capsule.translation - half, capsule.translation + half, foot.capsule.radius};
}

// The foot joint's world transform of the ragdoll's foot body.
Transform ragdoll_foot_joint(const Ragdoll& ragdoll, const BodySegment& foot, Segment s) {
  return ragdoll.body_transform(s) * Transform{foot.inertia_rotation, foot.com}.inverse();
}

using Point = Eigen::Vector2f;  // (x, z) on the floor
Point floor_point(const Vec3& v) { return {v.x(), v.z()}; }
float cross(const Point& o, const Point& a, const Point& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// A sole's footprint: the rectangle round its axis, radius wide and reaching a radius past
// either end.
void add_footprint(const Sole& sole, std::array<Point, 8>& points, int& n) {
  const Point a = floor_point(sole.a);
  const Point b = floor_point(sole.b);
  Point along = b - a;
  along = along.norm() > 1e-6f ? along.normalized() : Point(0.0f, 1.0f);
  const Point side(-along.y(), along.x());
  const float r = sole.radius;
  points[static_cast<size_t>(n++)] = a - r * along + r * side;
  points[static_cast<size_t>(n++)] = a - r * along - r * side;
  points[static_cast<size_t>(n++)] = b + r * along + r * side;
  points[static_cast<size_t>(n++)] = b + r * along - r * side;
}

// Distance from `p` to the convex hull of `points` (0 inside). Monotone chain; at most 8 points.
float outside_hull(std::array<Point, 8> points, int n, const Point& p) {
  // Insertion sort by (x, z): eight points at most.
  for (int i = 1; i < n; ++i) {
    for (int j = i; j > 0; --j) {
      Point& u = points[static_cast<size_t>(j - 1)];
      Point& v = points[static_cast<size_t>(j)];
      if (u.x() < v.x() || (u.x() == v.x() && u.y() <= v.y())) break;
      std::swap(u, v);
    }
  }
  std::array<Point, 16> hull;
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[static_cast<size_t>(k - 2)], hull[static_cast<size_t>(k - 1)],
                           points[static_cast<size_t>(i)]) <= 0.0f) {
      --k;
    }
    hull[static_cast<size_t>(k++)] = points[static_cast<size_t>(i)];
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[static_cast<size_t>(k - 2)], hull[static_cast<size_t>(k - 1)],
                               points[static_cast<size_t>(i)]) <= 0.0f) {
      --k;
    }
    hull[static_cast<size_t>(k++)] = points[static_cast<size_t>(i)];
  }
  const int edges = k - 1;  // the last point repeats the first
  bool inside = edges >= 3;
  float nearest = std::numeric_limits<float>::max();
  for (int i = 0; i < edges; ++i) {
    const Point& u = hull[static_cast<size_t>(i)];
    const Point& v = hull[static_cast<size_t>(i + 1)];
    if (cross(u, v, p) < 0.0f) inside = false;
    const Point e = v - u;
    const float t = std::clamp((p - u).dot(e) / std::max(e.squaredNorm(), 1e-12f), 0.0f, 1.0f);
    nearest = std::min(nearest, (p - (u + t * e)).norm());
  }
  if (edges < 1) nearest = (p - points[0]).norm();
  return inside ? 0.0f : nearest;
}

}  // namespace

const char* to_string(StanceState s) {
  switch (s) {
    case StanceState::kStanding:
      return "standing";
    case StanceState::kStepping:
      return "stepping";
    case StanceState::kFallen:
      return "fallen";
  }
  return "?";
}

Stance::Stance(const Skeleton& skeleton, const BodyModel& body, const StanceDef& def)
    : skeleton_(skeleton), body_(body), def_(def), pose_(skeleton.joint_count()) {
  model_.resize(static_cast<size_t>(skeleton.joint_count()));
  const BodySegment& foot = body.segment(Segment::kFootL);
  foot_length_ = 2.0f * (foot.capsule.half_length + foot.capsule.radius);
  // The leg, hip to sole.
  const float leg = leg_length(skeleton, kLeftLeg) + foot.capsule.radius;
  max_step_ = def.max_step_legs * leg;
}

std::span<const Transform> Stance::before_step(Ragdoll& ragdoll, std::span<const Transform> target,
                                               float dt, float hit_since) {
  if (state_ == StanceState::kFallen) return target;
  plant_feet(ragdoll, target, dt);
  if (state_ == StanceState::kStanding && hit_since >= 0.0f && hit_since <= def_.watch_time) {
    decide(ragdoll);
  }
  if (state_ == StanceState::kFallen) return target;
  return stepped_target(target, dt);
}

// Pins the feet the motion has planted where the body's feet are, and lets go of the ones it
// lifts; the stepping foot is the step's, and stays free until it lands.
void Stance::plant_feet(Ragdoll& ragdoll, std::span<const Transform> target, float dt) {
  for (int side = 0; side < 2; ++side) {
    const Segment s = foot_segment(side);
    const BodySegment& foot = body_.segment(s);
    const Sole motion = sole_at(foot, target[joint_index(foot.joint)]);
    const Vec3 center = motion.center();
    const float speed =
        have_last_sole_ ? (center - last_sole_[static_cast<size_t>(side)]).norm() / dt : 0.0f;
    last_sole_[static_cast<size_t>(side)] = center;
    if (state_ == StanceState::kStepping && side == swing_) continue;
    // A foot the ball itself strikes is knocked off its place: it is let go for the strike and
    // planted again where it comes to rest.
    const float struck = ragdoll.threat_impulse(s);
    if (struck > struck_[static_cast<size_t>(side)]) {
      struck_[static_cast<size_t>(side)] = struck;
      ragdoll.pin_foot(side, false);
      continue;
    }
    const bool planted = motion.lowest() <= def_.plant_height && speed <= def_.plant_speed;
    const Sole body = sole_at(foot, ragdoll_foot_joint(ragdoll, foot, s));
    // The body's foot is pinned once it is down and still too: a foot landing from a step is
    // caught by the floor, not by the pin.
    const bool body_down = body.lowest() <= def_.plant_height + 0.02f &&
                           ragdoll.body_velocity(s).norm() <= def_.plant_speed;
    if (planted && !ragdoll.foot_pinned(side) && body_down) {
      ragdoll.pin_foot(side, true);
    } else if (!planted && ragdoll.foot_pinned(side)) {
      ragdoll.pin_foot(side, false);
    }
  }
  have_last_sole_ = true;
}

// The capture point against the pinned feet: stand, step or fall.
void Stance::decide(Ragdoll& ragdoll) {
  std::array<Point, 8> points;
  int n = 0;
  std::array<Sole, 2> soles;
  for (int side = 0; side < 2; ++side) {
    const Segment s = foot_segment(side);
    soles[static_cast<size_t>(side)] =
        sole_at(body_.segment(s), ragdoll_foot_joint(ragdoll, body_.segment(s), s));
    if (ragdoll.foot_pinned(side)) add_footprint(soles[static_cast<size_t>(side)], points, n);
  }
  if (n == 0) return;  // mid-stride in the motion itself: nothing stands to be pushed over
  const Vec3 com = ragdoll.com();
  const Vec3 v = ragdoll.com_velocity();
  const float omega0 = std::sqrt(kGravity / std::max(com.y(), 0.2f));
  const Point capture = floor_point(com) + floor_point(v) / omega0;
  capture_outside_ = outside_hull(points, n, capture);
  if (capture_outside_ <= def_.step_after_feet * foot_length_) return;
  // The standing foot is the pinned one farther from the capture point; the other steps.
  auto distance = [&](int side) {
    return (floor_point(soles[static_cast<size_t>(side)].center()) - capture).norm();
  };
  int stand = ragdoll.foot_pinned(kLeftLeg) ? kLeftLeg : kRightLeg;
  if (ragdoll.foot_pinned(kLeftLeg) && ragdoll.foot_pinned(kRightLeg)) {
    stand = distance(kLeftLeg) >= distance(kRightLeg) ? kLeftLeg : kRightLeg;
  }
  if (steps_taken_ >= def_.max_steps || distance(stand) > max_step_) {
    state_ = StanceState::kFallen;
    ragdoll.knock_down();
    return;
  }
  swing_ = 1 - stand;
  ragdoll.pin_foot(swing_, false);
  // Onto the capture point, but never onto the standing foot.
  const Point stand_at = floor_point(soles[static_cast<size_t>(stand)].center());
  Point land = capture;
  const float min_gap = 2.0f * soles[static_cast<size_t>(stand)].radius + 0.1f;
  if ((land - stand_at).norm() < min_gap) {
    const Point away = land - stand_at;
    land = stand_at + min_gap * (away.norm() > 1e-6f ? away.normalized() : Point(0.0f, -1.0f));
  }
  const Point from = floor_point(soles[static_cast<size_t>(swing_)].center());
  step_from_ = shift_[static_cast<size_t>(swing_)];
  step_to_ = step_from_ + Vec3(land.x() - from.x(), 0.0f, land.y() - from.y());
  step_clock_ = 0.0f;
  state_ = StanceState::kStepping;
}

// The motion with the steps taken: the body above the legs moved by the mean of the feet's
// displacements (lowered where the legs cannot reach), each ankle on its displaced place (the
// swing foot on its arc), the legs solved by the synthesis' leg IK.
std::span<const Transform> Stance::stepped_target(std::span<const Transform> target, float dt) {
  std::array<Vec3, 2> shift = shift_;
  float lift = 0.0f;
  if (state_ == StanceState::kStepping) {
    step_clock_ += dt;
    const float u = step_clock_ / def_.step_time;
    shift[static_cast<size_t>(swing_)] = step_from_ + ease_in_out(u) * (step_to_ - step_from_);
    lift = def_.step_height * std::sin(std::numbers::pi_v<float> * std::clamp(u, 0.0f, 1.0f));
    if (u >= 1.0f) {
      shift_[static_cast<size_t>(swing_)] = step_to_;
      ++steps_taken_;
      state_ = StanceState::kStanding;  // plant_feet pins it from the next step
    }
  }
  if (shift[0].isZero() && shift[1].isZero()) return target;
  const int n = skeleton_.joint_count();
  pose_.root_translation = target[0].translation + 0.5f * (shift[0] + shift[1]);
  pose_.rotations[0] = target[0].rotation;
  for (int j = 1; j < n; ++j) {
    const size_t p = static_cast<size_t>(skeleton_.parent(j));
    pose_.rotations[static_cast<size_t>(j)] =
        (target[p].rotation.conjugate() * target[static_cast<size_t>(j)].rotation).normalized();
  }
  std::array<FootTarget, 2> feet;
  for (int side = 0; side < 2; ++side) {
    const Transform& ankle = target[joint_index(leg_roles(side).foot)];
    feet[static_cast<size_t>(side)] = {ankle.translation + shift[static_cast<size_t>(side)],
                                       ankle.rotation};
  }
  if (state_ == StanceState::kStepping) feet[static_cast<size_t>(swing_)].ankle.y() += lift;
  // A wide stance lowers the pelvis so that both legs reach.
  local_to_model(skeleton_, pose_, model_);
  float drop = 0.0f;
  for (int side = 0; side < 2; ++side) {
    const Vec3& hip = model_[joint_index(leg_roles(side).thigh)].translation;
    const float reach = 0.98f * leg_length(skeleton_, side);
    const Vec3 to = feet[static_cast<size_t>(side)].ankle - hip;
    const float across = Eigen::Vector2f(to.x(), to.z()).norm();
    if (to.norm() > reach && across < reach) {
      drop = std::max(drop, hip.y() - feet[static_cast<size_t>(side)].ankle.y() -
                                std::sqrt(reach * reach - across * across));
    }
  }
  pose_.root_translation.y() -= drop;
  hold_feet(skeleton_, feet, pose_, model_);
  return model_;
}

}  // namespace flinch
