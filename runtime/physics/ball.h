// SPDX-License-Identifier: MIT
// The ball: a thrown threat (ThreatDef) and its flight as Bullet integrates it (BallFlight:
// gravity, then position, per fixed step; floor bounces with the combined restitution). Every
// path that flies a ball without Bullet flies this one: recognition, the response's contact
// sweep, the scene's free flight and the what-if's flight up to the physics. So they all agree
// with the physics to float rounding, and a ball handed from one to another keeps its state bit
// for bit.
#pragma once

#include "runtime/anim/math.h"
#include "runtime/core/limits.h"
#include "runtime/core/result.h"

namespace flinch {

/// A thrown ball. [Units: kg, m, m/s] Each limit is the constant above its field.
struct ThreatDef {
  static constexpr FieldLimit kMassLimit{"mass", {0.01f}, {20.0f}, "kg"};
  float mass = 0.45f;
  static constexpr FieldLimit kRadiusLimit{"radius", {0.01f}, {0.5f}, "m"};
  float radius = 0.11f;
  static constexpr FieldLimit kRestitutionLimit{"restitution", {0.0f}, {1.0f}, ""};
  float restitution = 0.6f;
  Vec3 position = Vec3::Zero();  ///< [Limit: finite]
  Vec3 velocity = Vec3::Zero();  ///< [Limit: finite]
  /// The ball's downward acceleration: the Earth's by default, a host's own for a projectile of
  /// its physics (a lobbed grenade at 2 g, a magic bolt at 0). Along -Y only, so that every
  /// horizontal bound of a flight stays a straight line.
  static constexpr FieldLimit kGravityLimit{"gravity", {0.0f}, {50.0f}, "m/s²"};
  float gravity = 9.81f;

  /// Rules: the limits above.
  Status validate() const;
};

inline constexpr float kGravity = 9.81f;  ///< ThreatDef::gravity's default. [Units: m/s²]
/// The floor's restitution (PhysicsWorld); Bullet multiplies it with the ball's.
inline constexpr float kGroundRestitution = 0.5f;

struct BallFlight {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  float radius = 0.1f;
  float restitution = 0.5f;
  float gravity = kGravity;  ///< Downward. [Units: m/s²]

  /// The flight of `ball` from its state now.
  static BallFlight of(const ThreatDef& ball) {
    return {ball.position, ball.velocity, ball.radius, ball.restitution, ball.gravity};
  }

  /// One step: velocity first, then position, as Bullet's integrator; bounces off y = 0.
  /// Returns true when it bounced in this step.
  bool advance(float dt);
};

/// `ball` with the position and velocity of `flight` (mass, radius and restitution kept).
inline ThreatDef with_state(ThreatDef ball, const BallFlight& flight) {
  ball.position = flight.position;
  ball.velocity = flight.velocity;
  return ball;
}

}  // namespace flinch
