// SPDX-License-Identifier: MIT
#include "runtime/response/physical_response.h"

namespace flinch {

PhysicalResponse::PhysicalResponse(const ResponseModel& model) : model_(model), world_(model.step) {
  host_impulse_.fill(Vec3::Zero());
}

PhysicalResponse::~PhysicalResponse() = default;

Result<std::unique_ptr<PhysicalResponse>> PhysicalResponse::begin(
    const ResponseModel& model, const Skeleton& skeleton, const BodyModel& body,
    std::span<const Transform> pose, std::span<const Transform> previous) {
  if (Status s = model.validate(); !s.ok()) return s.error();
  std::unique_ptr<PhysicalResponse> response(new PhysicalResponse(model));
  auto ragdoll = Ragdoll::build(response->world_, skeleton, body, model.ragdoll, pose, previous);
  if (!ragdoll.ok()) return ragdoll.error();
  response->ragdoll_ = std::move(ragdoll).value();
  response->stance_ = std::make_unique<Stance>(skeleton, body, model.stance);
  return response;
}

Result<int> PhysicalResponse::hold(const ThreatDef& ball) {
  auto added = world_.add_threat(ball);
  if (!added.ok()) return added.error();
  held_.push_back(ball);
  return *added;
}

BallFlight PhysicalResponse::ball(int index) const {
  const ThreatDef& def = held_[static_cast<size_t>(index)];
  return {world_.threat_position(index), world_.threat_velocity(index), def.radius,
          def.restitution};
}

void PhysicalResponse::step(std::span<const Transform> target) {
  const float hit_since = last_hit_ < 0.0f ? -1.0f : world_.time() - last_hit_;
  ragdoll_->track(model_.ragdoll.pushable
                      ? stance_->before_step(*ragdoll_, target, model_.step, hit_since)
                      : target);
  world_.step();
  // The feet first: a foot pinned as it settled into the floor is lifted back onto it.
  ragdoll_->keep_planted_feet();
  ragdoll_->keep_above_floor();
  ++steps_;
  if (const float total = world_.ledger().total_magnitude(); total > ledger_magnitude_) {
    ledger_magnitude_ = total;
    last_hit_ = world_.time();
  }
}

void PhysicalResponse::apply_host_impulse(Segment segment, const Vec3& point, const Vec3& impulse) {
  ragdoll_->apply_impulse(segment, point, impulse);
  last_hit_ = world_.time();
  host_impulse_[static_cast<size_t>(index_of(segment))] += impulse;
  if (!host_contact_) {
    host_contact_ = true;
    host_first_segment_ = index_of(segment);
    host_first_time_ = world_.time();
    host_first_point_ = point;
  }
}

ContactReport PhysicalResponse::report(const std::array<float, kSegmentCount>& work) const {
  const ImpulseLedger& ledger = world_.ledger();
  ContactReport r;
  for (size_t i = 0; i < kSegmentCount; ++i) {
    r.impulse_vector[i] = ledger.impulse[i] + host_impulse_[i];
    r.impulse[i] = r.impulse_vector[i].norm();
    r.total_impulse += r.impulse_vector[i];
  }
  r.contact = ledger.contact || host_contact_;
  // The earlier of the first threat contact and the first reported hit.
  const bool host_first =
      host_contact_ && (!ledger.contact || host_first_time_ <= ledger.first_contact_time);
  if (host_first) {
    r.first_segment = host_first_segment_;
    r.first_time = host_first_time_;
    r.first_point = host_first_point_;
  } else if (ledger.contact) {
    r.first_segment = ledger.first_contact_segment;
    r.first_time = ledger.first_contact_time;
    r.first_point = ledger.first_contact_point;
  }
  r.damage = damage(model_.vulnerability, r.impulse, work, model_.damage);
  const std::array<float, kSegmentCount> no_work{};
  r.impact_damage = damage(model_.vulnerability, r.impulse, no_work, model_.damage);
  return r;
}

}  // namespace flinch
