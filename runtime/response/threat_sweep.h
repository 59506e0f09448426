// SPDX-License-Identifier: MIT
// The threat sweep: a ball's flight (BallFlight, exactly as the physics integrates it) stepped
// against the body's capsules. It is the one answer to "when can this ball touch this body?",
// asked by recognition (the exact contact, or the closest approach of a miss), by the what-if's
// fast path (when must the physics start, when can it stop) and by the game's response (when to
// hand the body to the ragdoll, when to let go). The body may stand still (one placed pose) or
// move (a capsule set per step, from the motion the character will play).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/body/capsule_distance.h"
#include "runtime/physics/ball.h"

namespace flinch {

/// The whole body fits in a sphere of this radius around the pelvis (arms up, a long step).
inline constexpr float kBodyReach = 1.4f;

/// The first time within [0, horizon] at which the ball's centre is within `reach` of `centre`
/// seen from above, or +inf. The cheap cull before any sweep: gravity and floor bounces change
/// only the vertical motion, so from above a ball flies a straight line at constant speed.
float horizontal_entry_time(const ThreatDef& ball, const Vec3& centre, float reach, float horizon);

struct SweepQuery {
  int from = 0;                ///< The ball's state is the one at this step.
  int last = 0;                ///< The last step looked at (inclusive).
  float step = 1.0f / 240.0f;  ///< [Units: s]
  /// Added to every capsule. [Units: m]
  float margin = 0.0f;
  /// Also widen the capsules by the distance the ball flies in one step, so that no contact falls
  /// between two samples (the physics' look-ahead); recognition, which wants the contact step
  /// itself, does not.
  bool conservative = true;
  /// Follow the closest approach when nothing is touched (recognition's miss distance). Every
  /// step is then looked at; otherwise steps where the ball is beyond the body's reach are not.
  bool track_closest = false;
  /// Where the pelvis of the motion starts and how far from there it may get: the sweep skips
  /// asking for a step's capsules while the ball is beyond that and the body's reach. A body
  /// standing still has travel 0. [Units: m]
  Vec3 pelvis_origin = Vec3::Zero();
  float pelvis_travel = 0.0f;
  /// A tighter bound, when set: the body's capsules at step `from` and the fastest any point of
  /// them can move. A step's capsules are not asked for while the ball is farther from these
  /// than that speed allows since `from`. [Units: m/s]
  const PlacedCapsules* surface_origin = nullptr;
  float surface_speed = 0.0f;
};

struct SweepResult {
  /// The first step at which the ball's centre is within reach of a capsule (its radius, the
  /// margin, and for a conservative sweep its travel in one step); -1 when none is.
  int contact_step = -1;
  /// The step of contact, or of the closest approach (track_closest).
  int closest_step = -1;
  /// Clearance between the ball's surface and the capsules at closest_step, less the margin; <= 0
  /// at a contact. [Units: m]
  float closest_clearance = std::numeric_limits<float>::infinity();
  Segment closest_segment = Segment::kPelvis;
  Vec3 closest_point = Vec3::Zero();  ///< The ball's centre at closest_step. [Units: m]
  /// Steps the flight went through, from query.from to where the sweep stopped: its work, for
  /// the what-if's cost model (WhatIfCost).
  int steps_swept = 0;
  bool touches() const { return contact_step >= 0; }
};

/// Capsules the caller already has, at some step: what the surface bound measures from.
struct KnownSurface {
  const PlacedCapsules* capsules = nullptr;
  int step = 0;
};

/// Steps `flight` (its state at query.from) up to query.last and tests it against
/// `capsules_at(k)`, a `const PlacedCapsules&` for step k, asked at most once per step and only
/// for the steps the ball is within reach of. With a surface bound (query.surface_origin), the
/// caller may also give `known_near(k)`, the KnownSurface nearest to step k it has without
/// synthesising (before or after k): the bound then grows with the steps from there rather than
/// from `from`, so a body already synthesised nearby is not synthesised again while the ball is
/// still far from it.
template <typename CapsulesAt, typename KnownNear>
SweepResult sweep_threat(BallFlight flight, const SweepQuery& query, CapsulesAt&& capsules_at,
                         KnownNear&& known_near) {
  SweepResult r;
  // The ball's clearance from the known surface, last measured at surface_at. Clearance is a
  // distance: it changes by no more than the ball moves, so until the ball has moved enough to
  // come within the bound it need not be measured again. The slack keeps rounding from skipping a
  // step the exact test would look at.
  constexpr float kBoundSlack = 1e-4f;  // [m]
  KnownSurface measured;
  float surface_clearance = -std::numeric_limits<float>::infinity();
  Vec3 surface_at = Vec3::Zero();
  for (int k = query.from; k <= query.last; ++k) {
    if (k > query.from) flight.advance(query.step);
    // The ball moves up to |v| dt between samples: a conservative sweep widens by that much.
    const float travel = query.conservative ? flight.velocity.norm() * query.step : 0.0f;
    const float reach = query.margin + flight.radius + travel;
    if (!query.track_closest) {
      // Too far from wherever the pelvis can be: no need for this step's capsules.
      const float far = kBodyReach + reach + query.pelvis_travel;
      if ((flight.position - query.pelvis_origin).norm() > far) continue;
    }
    if (query.surface_origin != nullptr) {
      const KnownSurface known = known_near(k);
      if (known.capsules != measured.capsules || known.step != measured.step) {
        measured = known;
        surface_clearance = -std::numeric_limits<float>::infinity();
      }
      const float apart = static_cast<float>(std::abs(k - known.step)) * query.step;
      const float bound = reach + query.surface_speed * apart;
      const float at_least = surface_clearance - (flight.position - surface_at).norm();
      if (at_least > bound + kBoundSlack) continue;
      surface_clearance = nearest_capsule(*known.capsules, flight.position).clearance;
      surface_at = flight.position;
      if (surface_clearance > bound) continue;
    }
    const PlacedCapsules& capsules = capsules_at(k);
    if (!query.track_closest && (flight.position - capsules.root).norm() > kBodyReach + reach) {
      continue;
    }
    const CapsuleDistance d = nearest_capsule(capsules, flight.position);
    if (query.track_closest) {
      const float clearance = d.clearance - flight.radius - query.margin;
      if (clearance < r.closest_clearance) {
        r.closest_clearance = clearance;
        r.closest_step = k;
        r.closest_segment = d.segment;
        r.closest_point = flight.position;
      }
    }
    if (d.clearance <= reach) {
      r.contact_step = k;
      r.steps_swept = k - query.from + 1;
      if (!query.track_closest) {
        r.closest_step = k;
        r.closest_clearance = d.clearance - flight.radius - query.margin;
        r.closest_segment = d.segment;
        r.closest_point = flight.position;
      }
      return r;
    }
  }
  r.steps_swept = std::max(0, query.last - query.from + 1);
  return r;
}

/// The sweep with the surface bound measured from query.surface_origin at query.from.
template <typename CapsulesAt>
SweepResult sweep_threat(BallFlight flight, const SweepQuery& query, CapsulesAt&& capsules_at) {
  return sweep_threat(flight, query, capsules_at, [&](int) {
    return KnownSurface{query.surface_origin, query.from};
  });
}

/// A sweep against one pose that stands still for the whole query.
inline SweepResult sweep_threat_at_rest(const BallFlight& flight, SweepQuery query,
                                        const PlacedCapsules& still_pose) {
  query.pelvis_origin = still_pose.root;
  query.pelvis_travel = 0.0f;
  return sweep_threat(flight, query, [&](int) -> const PlacedCapsules& { return still_pose; });
}

}  // namespace flinch
