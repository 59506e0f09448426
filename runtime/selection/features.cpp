// SPDX-License-Identifier: MIT
#include "runtime/selection/features.h"

#include <algorithm>
#include <cmath>

#include "runtime/response/threat_sweep.h"

namespace flinch {

Region region_of(Segment s) {
  switch (s) {
    case Segment::kHead:
      return Region::kHead;
    case Segment::kChest:
    case Segment::kAbdomen:
    case Segment::kUpperArmL:
    case Segment::kUpperArmR:
    case Segment::kForearmL:
    case Segment::kForearmR:
    case Segment::kHandL:
    case Segment::kHandR:
      return Region::kTrunk;
    case Segment::kPelvis:
    case Segment::kThighL:
    case Segment::kThighR:
      return Region::kPelvis;
    default:
      return Region::kLegs;
  }
}

SweepQuery prediction_query(float horizon, float step) {
  SweepQuery query;
  query.last = static_cast<int>(std::ceil(horizon / step));
  query.step = step;
  query.conservative = false;
  query.track_closest = true;
  return query;
}

ThreatPrediction prediction_from(const SweepResult& sweep, float step) {
  ThreatPrediction p;
  p.will_hit = sweep.touches();
  p.time = static_cast<float>(sweep.closest_step) * step;
  p.target = sweep.closest_segment;
  p.region = region_of(p.target);
  p.point = sweep.closest_point;
  p.miss_distance = p.will_hit ? 0.0f : sweep.closest_clearance;
  return p;
}

ThreatPrediction predict_threat(const BodyModel& body, std::span<const Transform> joint_model,
                                const ThreatDef& ball, float horizon, float step) {
  // The pose stands still.
  const SweepResult sweep = sweep_threat_at_rest(
      BallFlight::of(ball), prediction_query(horizon, step), place_capsules(body, joint_model));
  return prediction_from(sweep, step);
}

const std::array<std::string_view, kFeatureCount>& feature_names() {
  static const std::array<std::string_view, kFeatureCount> names = {
      "ball_x",      "ball_y",         "ball_z",        "velocity_x", "velocity_y", "velocity_z",
      "speed",       "time_to_impact", "contact_x",     "contact_y",  "contact_z",  "miss_distance",
      "region_head", "region_trunk",   "region_pelvis", "region_legs"};
  return names;
}

std::array<double, kFeatureCount> threat_features(const ThreatDef& ball, const ThreatPrediction& p,
                                                  float size_scale) {
  std::array<double, kFeatureCount> f{};
  using namespace feature_at;
  // Divided, not multiplied by a reciprocal: at size 1 the features are exactly the metres the
  // default classifier was baked on. Velocities by the square root of the size (Froude scaling,
  // under which a ballistic flight looks the same at any size): measured on the held-out sets
  // of characters 0.6 and 1.3 the size, docs/decisions.md "Characters of any size".
  const double length_unit = size_scale;
  const double velocity_unit = std::sqrt(static_cast<double>(size_scale));
  for (size_t i = 0; i < 3; ++i) {
    const int axis = static_cast<int>(i);
    f[kBall + i] = ball.position[axis] / length_unit;
    f[kVelocity + i] = ball.velocity[axis] / velocity_unit;
    f[kContact + i] = p.point[axis] / length_unit;
  }
  f[kSpeed] = ball.velocity.norm() / velocity_unit;
  f[kTimeToImpact] = p.time;
  f[kMissDistance] = p.miss_distance / length_unit;
  f[kRegionOneHot + 0] = p.region == Region::kHead ? 1.0 : 0.0;
  f[kRegionOneHot + 1] = p.region == Region::kTrunk ? 1.0 : 0.0;
  f[kRegionOneHot + 2] = p.region == Region::kPelvis ? 1.0 : 0.0;
  f[kRegionOneHot + 3] = p.region == Region::kLegs ? 1.0 : 0.0;
  return f;
}

std::array<double, kFeatureCount> mirror_features(const std::array<double, kFeatureCount>& f) {
  std::array<double, kFeatureCount> m = f;
  for (size_t x : {feature_at::kBall, feature_at::kVelocity, feature_at::kContact}) m[x] = -f[x];
  return m;
}

bool within_training(const std::array<double, kFeatureCount>& f, const FeatureScaling& training) {
  for (size_t i = 0; i < kFeatureCount; ++i) {
    // A feature that never varied (the bake throws from one height) is not read (its scaling
    // maps it to 0): any value of it is within.
    if (training.lo[i] == training.hi[i]) continue;
    if (!(f[i] >= training.lo[i] && f[i] <= training.hi[i])) return false;
  }
  return true;
}

bool project_into_training(std::array<double, kFeatureCount>& f, const FeatureScaling& training) {
  if (within_training(f, training)) return false;
  using namespace feature_at;
  const auto clamped = [&](size_t i) { return std::clamp(f[i], training.lo[i], training.hi[i]); };
  const double speed = f[kSpeed];
  const double trained_time = clamped(kTimeToImpact);
  double trained_speed = clamped(kSpeed);
  // No faster than a flight that starts within the trained positions (x and z).
  if (speed > 0.0) {
    for (size_t a : {size_t{0}, size_t{2}}) {
      const double along = f[kVelocity + a] / speed * trained_time;  // start offset per m/s
      const double room = along > 0.0   ? f[kContact + a] - training.lo[kBall + a]
                          : along < 0.0 ? f[kContact + a] - training.hi[kBall + a]
                                        : 0.0;
      if (along != 0.0) trained_speed = std::min(trained_speed, std::max(room / along, 0.0));
    }
    trained_speed = std::max(trained_speed, training.lo[kSpeed]);
    for (size_t a = 0; a < 3; ++a) f[kVelocity + a] *= trained_speed / speed;
  }
  f[kSpeed] = trained_speed;
  f[kTimeToImpact] = trained_time;
  for (size_t a : {size_t{0}, size_t{2}}) {
    f[kBall + a] = f[kContact + a] - f[kVelocity + a] * trained_time;
  }
  for (size_t i = 0; i < kFeatureCount; ++i) f[i] = clamped(i);
  return true;
}

}  // namespace flinch
