// SPDX-License-Identifier: MIT
// Threat recognition and the selector's features. The paper was handed the time to impact and
// the target body part; we predict them: the ball's flight (as the physics will integrate it) is
// swept against the character's capsules in its current pose, which gives the first contact (or
// the closest approach of a miss). The features then describe the threat in the character's own
// frame, so that the classifier is independent of where the character stands and faces.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string_view>
#include <utility>

#include "runtime/anim/clip_tags.h"
#include "runtime/anim/math.h"
#include "runtime/body/body_model.h"
#include "runtime/physics/ball.h"
#include "runtime/response/threat_sweep.h"
#include "runtime/selection/classifier.h"

namespace flinch {

struct ThreatPrediction {
  bool will_hit = false;              ///< Touches a capsule within the horizon.
  float time = 0.0f;                  ///< First contact, or closest approach of a miss. [Units: s]
  Segment target = Segment::kPelvis;  ///< The body part touched (or passed closest).
  Region region = Region::kTrunk;     ///< Its region (head, trunk, pelvis, legs).
  Vec3 point = Vec3::Zero();          ///< The ball's centre then (model frame). [Units: m]
  float miss_distance = 0.0f;  ///< Clearance at the closest approach (0 when it hits). [Units: m]
};

/// Sweeps `ball` for up to `horizon` seconds at `step` against the body in `joint_model` (the
/// pose now; the character is assumed not to move). Deterministic; allocates nothing.
ThreatPrediction predict_threat(const BodyModel& body, std::span<const Transform> joint_model,
                                const ThreatDef& ball, float horizon = 2.0f,
                                float step = 1.0f / 240.0f);

/// The sweep recognition asks for: the exact contact (no margin, no widening), else the closest
/// approach, over `horizon` seconds at `step`.
SweepQuery prediction_query(float horizon, float step);
/// A prediction read from that sweep.
ThreatPrediction prediction_from(const SweepResult& sweep, float step);

/// As predict_threat, against a body that moves: `capsules_at(k)` gives its placed capsules at
/// step k (a `const PlacedCapsules&`, valid until the next call), asked for every step in turn.
template <typename CapsulesAt>
ThreatPrediction predict_threat_moving(const ThreatDef& ball, float horizon, float step,
                                       CapsulesAt&& capsules_at) {
  return prediction_from(sweep_threat(BallFlight::of(ball), prediction_query(horizon, step),
                                      std::forward<CapsulesAt>(capsules_at)),
                         step);
}

/// The region a body part belongs to.
Region region_of(Segment s);

inline constexpr int kFeatureCount = 16;
/// Where each feature sits in the vector (see threat_features); three-vectors take x, y, z.
namespace feature_at {
inline constexpr size_t kBall = 0, kVelocity = 3, kSpeed = 6, kTimeToImpact = 7, kContact = 8,
                        kMissDistance = 11, kRegionOneHot = 12;
}  // namespace feature_at
/// Names of the features, in order (the .fcls schema).
const std::array<std::string_view, kFeatureCount>& feature_names();

/// The feature vector of a threat in the character's model frame (the host converts from the
/// world; `prediction` from predict_threat, in the same frame):
/// ball position and velocity in the character frame (6), speed, time to impact, contact point in
/// the character frame (3), miss distance, and the target region one-hot (4).
/// Lengths (positions, the miss distance) are in units of `size_scale` metres, the character's
/// size over the size of the one the classifier was baked on (SizedBody::size_scale), and
/// velocities in units of sqrt(size_scale) m/s (Froude scaling). A ball at a child's head then
/// reads as a ball at the full-size character's head; times stay in seconds, as the clips play
/// at the same speed at any size.
std::array<double, kFeatureCount> threat_features(const ThreatDef& ball_in_model_frame,
                                                  const ThreatPrediction& prediction,
                                                  float size_scale = 1.0f);

/// The features of the left/right mirror image of a threat (x = 0 plane of the character frame):
/// every x component negates. With the mirrored library, the mirror clip of the best response to
/// a threat is the best response to its mirror image.
std::array<double, kFeatureCount> mirror_features(const std::array<double, kFeatureCount>& f);

/// Whether every feature lies within the range the classifier was trained on (`training`, the
/// classifier's FeatureScaling: the lowest and highest value of each over the training throws
/// and their mirror images). A feature that never varied in training is not read and not
/// checked.
bool within_training(const std::array<double, kFeatureCount>& f, const FeatureScaling& training);

/// A threat outside the training ranges (a ball from 30 m at 60 m/s, when the bake threw from
/// 2-6 m at 5-20 m/s) is classified as the throw the bake would have made in its place: the same
/// contact point, body region, miss distance and direction of flight, at the nearest trained
/// speed and time to impact, from where that flight would have started (a flight is straight
/// across the ground, so the start's x and z follow from the contact, the velocity and the
/// time); then every feature is clamped to its range. A throw within the ranges is left as it
/// is. Returns whether `f` was outside (and so moved).
bool project_into_training(std::array<double, kFeatureCount>& f, const FeatureScaling& training);

}  // namespace flinch
