// SPDX-License-Identifier: MIT
#include "runtime/physics/ball.h"

#include <cmath>
#include <utility>

namespace flinch {

Status ThreatDef::validate() const {
  const std::pair<float, const FieldLimit&> fields[] = {{mass, kMassLimit},
                                                        {radius, kRadiusLimit},
                                                        {restitution, kRestitutionLimit},
                                                        {gravity, kGravityLimit}};
  for (const auto& [value, limit] : fields) {
    if (auto bad = check(value, limit))
      return Error{ErrorCode::kInvalidArgument, "threat: " + *bad};
  }
  if (!is_finite(position) || !is_finite(velocity)) {
    return Error{ErrorCode::kInvalidArgument, "threat: position and velocity must be finite"};
  }
  return {};
}

bool BallFlight::advance(float dt) {
  velocity.y() -= gravity * dt;
  position += velocity * dt;
  if (position.y() < radius && velocity.y() < 0.0f) {
    position.y() = radius;
    velocity.y() = -velocity.y() * restitution * kGroundRestitution;
    return true;
  }
  return false;
}

}  // namespace flinch
