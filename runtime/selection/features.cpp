// SPDX-License-Identifier: MIT
#include "runtime/selection/features.h"

#include <cmath>

#include "runtime/physics/ball_flight.h"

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

ThreatPrediction predict_threat(const BodyModel& body, std::span<const Transform> joint_model,
                                const ThreatDef& ball, float horizon, float step) {
  BallFlight flight{ball.position, ball.velocity, ball.radius, ball.restitution};
  ThreatPrediction p;
  float closest = 1e9f;
  const int steps = static_cast<int>(std::ceil(horizon / step));
  const PlacedCapsules capsules = place_capsules(body, joint_model);  // the pose does not move
  for (int k = 0; k <= steps; ++k) {
    if (k > 0) flight.advance(step);
    const CapsuleDistance d = nearest_capsule(capsules, flight.position);
    const float clearance = d.clearance - ball.radius;
    if (clearance < closest) {
      closest = clearance;
      p.time = static_cast<float>(k) * step;
      p.target = d.segment;
      p.point = flight.position;
    }
    if (clearance <= 0.0f) {
      p.will_hit = true;
      break;
    }
  }
  p.region = region_of(p.target);
  p.miss_distance = p.will_hit ? 0.0f : closest;
  return p;
}

const std::array<std::string_view, kFeatureCount>& feature_names() {
  static const std::array<std::string_view, kFeatureCount> names = {
      "ball_x",      "ball_y",         "ball_z",        "velocity_x", "velocity_y", "velocity_z",
      "speed",       "time_to_impact", "contact_x",     "contact_y",  "contact_z",  "miss_distance",
      "region_head", "region_trunk",   "region_pelvis", "region_legs"};
  return names;
}

std::array<double, kFeatureCount> threat_features(const ThreatDef& ball,
                                                  const ThreatPrediction& p) {
  std::array<double, kFeatureCount> f{};
  using namespace feature_at;
  for (size_t i = 0; i < 3; ++i) {
    const int axis = static_cast<int>(i);
    f[kBall + i] = ball.position[axis];
    f[kVelocity + i] = ball.velocity[axis];
    f[kContact + i] = p.point[axis];
  }
  f[kSpeed] = ball.velocity.norm();
  f[kTimeToImpact] = p.time;
  f[kMissDistance] = p.miss_distance;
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

}  // namespace flinch
