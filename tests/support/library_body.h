// SPDX-License-Identifier: MIT
// The committed default library with its body model, built once per test program, and a clip's
// model transforms at a time: what the ragdoll and stance tests build their bodies on.
#pragma once

#include <utility>
#include <vector>

#include "runtime/anim/pose.h"
#include "runtime/body/body_model.h"
#include "tests/support/default_library.h"

namespace flinch::testing {

struct LibraryBody {
  Library library;
  BodyModel body;
};

inline const LibraryBody& shared_library_body() {
  static const LibraryBody f = [] {
    Library lib = load_default_library();
    BodyModel body = BodyModel::build(lib.skeleton()).value();
    return LibraryBody{std::move(lib), body};
  }();
  return f;
}

/// The model transforms of `clip` at time `t` (seconds).
inline std::vector<Transform> clip_model_at(const Skeleton& skeleton, const Clip& clip, float t) {
  Pose pose(skeleton.joint_count());
  clip.sample(t, pose);
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  local_to_model(skeleton, pose, model);
  return model;
}

/// A random hit: a clip at a time, the segment aimed at and a ball on its way there from a random
/// direction (up to 35° below and 60° above the horizontal), as far out as its speed asks.
struct RandomHit {
  const Clip* clip = nullptr;
  float start = 0.0f;
  Segment target = Segment::kPelvis;
  std::vector<Transform> pose;  ///< The clip's model transforms at `start`.
  Vec3 aim = Vec3::Zero();      ///< The target segment's centre of mass.
  Vec3 from = Vec3::Zero();     ///< Unit direction from the aim to the ball.
  ThreatDef ball;               ///< Placed, not yet moving: aim_ball() sends it.
  float speed = 0.0f;
};

inline RandomHit random_hit(const LibraryBody& fx, SplitMix64& rng, float mass_lo, float mass_hi,
                            float speed_lo, float speed_hi) {
  RandomHit h;
  h.clip = &fx.library.clip(
      static_cast<int>(rng.next() % static_cast<uint64_t>(fx.library.clip_count())));
  h.start = rng.uniform(0.0f, std::min(h.clip->duration(), 0.6f));
  h.target = segment_at(static_cast<int>(rng.next() % kSegmentCount));
  h.pose = clip_model_at(fx.library.skeleton(), *h.clip, h.start);
  const BodySegment& seg = fx.body.segment(h.target);
  h.aim = h.pose[static_cast<size_t>(index_of(seg.joint))].apply(seg.com);
  const float azimuth = rng.uniform(0.0f, 2.0f * std::numbers::pi_v<float>);
  const float elevation = rng.uniform(-0.4f, 0.6f);
  h.from = Vec3(std::cos(azimuth) * std::cos(elevation), std::sin(elevation),
                std::sin(azimuth) * std::cos(elevation));
  h.ball.mass = rng.uniform(mass_lo, mass_hi);
  h.ball.radius = rng.uniform(0.04f, 0.15f);
  h.ball.restitution = rng.uniform(0.0f, 0.9f);
  h.speed = rng.uniform(speed_lo, speed_hi);
  h.ball.position = h.aim + h.from * std::max(0.35f, 0.05f * h.speed);
  return h;
}

/// Sends the hit's ball at its aim, from no lower than resting on the floor.
inline void aim_ball(RandomHit& h) {
  if (h.ball.position.y() < h.ball.radius) h.ball.position.y() = h.ball.radius;
  h.ball.velocity = (h.aim - h.ball.position).normalized() * h.speed;
}

}  // namespace flinch::testing
