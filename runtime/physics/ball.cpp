// SPDX-License-Identifier: MIT
#include "runtime/physics/ball.h"

#include <cmath>

namespace flinch {

Status ThreatDef::validate() const {
  if (!std::isfinite(mass) || mass < 0.01f || mass > 20.0f) {
    return Error{ErrorCode::kInvalidArgument, "threat: mass must be within [0.01, 20] kg"};
  }
  if (!std::isfinite(radius) || radius < 0.01f || radius > 0.5f) {
    return Error{ErrorCode::kInvalidArgument, "threat: radius must be within [0.01, 0.5] m"};
  }
  if (!std::isfinite(restitution) || restitution < 0.0f || restitution > 1.0f) {
    return Error{ErrorCode::kInvalidArgument, "threat: restitution must be within [0, 1]"};
  }
  if (!is_finite(position) || !is_finite(velocity)) {
    return Error{ErrorCode::kInvalidArgument, "threat: position and velocity must be finite"};
  }
  return {};
}

bool BallFlight::advance(float dt) {
  velocity.y() -= kGravity * dt;
  position += velocity * dt;
  if (position.y() < radius && velocity.y() < 0.0f) {
    position.y() = radius;
    velocity.y() = -velocity.y() * restitution * kGroundRestitution;
    return true;
  }
  return false;
}

}  // namespace flinch
