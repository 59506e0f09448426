// SPDX-License-Identifier: MIT
#include "runtime/physics/what_if.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "runtime/physics/ball_flight.h"

namespace flinch {
namespace {

// The whole body fits in a sphere of this radius around the pelvis (arms up, a long step); the
// sweep looks at capsules only when the ball comes this close.
constexpr float kBodyReach = 1.4f;

// The candidate's motion as a function of time: a transition into the clip, or the idle.
class MotionStream {
 public:
  MotionStream(const WhatIfContext& c, const Scenario& s, const Candidate& candidate,
               SynthesisScratch& scratch)
      : context_(c), scratch_(scratch), idle_(&c.library->clip(c.library->idle_index())) {
    source_ = ClipPlayback{idle_, s.start_phase, 1.0f, Transform::identity()};
    if (candidate.clip != Candidate::kKeepIdling) {
      TransitionTiming timing = c.timing;
      timing.apex_at = s.impact_time;
      auto tr = Transition::plan(c.rig(), source_, c.library->clip(candidate.clip), 0.0f, timing,
                                 scratch_);
      if (tr.ok())
        transition_.emplace(std::move(tr).value());
      else
        error_ = tr.error();
    }
  }
  const std::optional<Error>& error() const { return error_; }

  // Model-space FK at time t into `model`.
  void model_at(float t, Pose& pose, std::span<Transform> model) const {
    if (transition_) {
      transition_->evaluate(t, scratch_, pose);
    } else {
      idle_->sample(source_.clip_time(t), pose);
    }
    local_to_model(context_.library->skeleton(), pose, model);
  }

 private:
  const WhatIfContext& context_;
  SynthesisScratch& scratch_;
  const Clip* idle_;
  ClipPlayback source_;
  std::optional<Transition> transition_;
  std::optional<Error> error_;
};

Status validate(const WhatIfContext& c, const Scenario& s, const Candidate& candidate) {
  if (c.library == nullptr || c.body == nullptr || c.library->idle_index() < 0) {
    return Error{ErrorCode::kInvalidArgument, "what-if: the context has no library with an idle"};
  }
  if (Status st = s.ball.validate(); !st.ok()) return st.error();
  if (!std::isfinite(s.start_phase) || !std::isfinite(s.impact_time) ||
      !std::isfinite(s.duration) || s.duration < 0.05f || s.duration > 10.0f) {
    return Error{
        ErrorCode::kInvalidArgument,
        "what-if: scenario start phase, impact time and duration (0.05..10 s) must be finite"};
  }
  if (candidate.clip != Candidate::kKeepIdling &&
      (candidate.clip < 0 || candidate.clip >= c.library->clip_count() ||
       c.library->clip(candidate.clip).tags().is_idle)) {
    return Error{ErrorCode::kInvalidArgument, "what-if: candidate clip " +
                                                  std::to_string(candidate.clip) +
                                                  " is not a non-idle clip of the library"};
  }
  return {};
}

}  // namespace

Result<WhatIfContext> make_what_if_context(const Library& library, const BodyModel& body) {
  if (library.idle_index() < 0) {
    return Error{ErrorCode::kInvalidArgument, "what-if: the library has no idle clip"};
  }
  WhatIfContext c;
  c.library = &library;
  c.body = &body;
  for (const Clip& clip : library.clips()) {
    c.clip_work.push_back(clip_work(body, library.skeleton(), clip));
  }
  return c;
}

Result<WhatIfResult> simulate(const WhatIfContext& c, const Scenario& s, const Candidate& candidate,
                              const WhatIfOptions& options) {
  if (Status st = validate(c, s, candidate); !st.ok()) return st.error();
  const Skeleton& skeleton = c.library->skeleton();
  const int joints = skeleton.joint_count();
  SynthesisScratch scratch(joints);
  MotionStream motion(c, s, candidate, scratch);
  if (motion.error()) return *motion.error();

  WhatIfResult r;
  // The effort: the clip's own work. Keeping idling costs nothing: the character idles anyway,
  // and the effort term weighs what an anticipation costs beyond that.
  if (candidate.clip != Candidate::kKeepIdling) {
    r.work = c.clip_work[static_cast<size_t>(candidate.clip)];
  }

  Pose pose(joints);
  std::vector<Transform> model(static_cast<size_t>(joints)), previous(static_cast<size_t>(joints));
  const int steps = static_cast<int>(std::lround(s.duration / c.step));

  // Fast path: where could the ball first touch the body?
  int first_step = 0;
  if (options.fast_path) {
    BallFlight flight{s.ball.position, s.ball.velocity, s.ball.radius, s.ball.restitution};
    int earliest = -1;
    int first_bounce = -1;
    for (int k = 0; k <= steps && earliest < 0; ++k) {
      const float t = static_cast<float>(k) * c.step;
      if (k > 0) {
        if (flight.advance(c.step) && first_bounce < 0) first_bounce = k;
      }
      // The ball moves up to |v| dt between samples: widen the margin by that much.
      const float reach = options.sweep_margin + s.ball.radius + flight.velocity.norm() * c.step;
      motion.model_at(t, pose, model);
      if ((flight.position - model[0].translation).norm() > kBodyReach + reach) continue;
      if (nearest_capsule(*c.body, model, flight.position).clearance <= reach) earliest = k;
    }
    if (earliest < 0) {
      r.damage = damage(c.vulnerability, r.impulse, r.work, c.damage);
      return r;  // no contact possible: no physics
    }
    int start = earliest - static_cast<int>(std::lround(options.lead_time / c.step));
    // A bounce the sweep only approximates: start before it.
    if (first_bounce >= 0 && first_bounce <= earliest) {
      start =
          std::min(start, first_bounce - static_cast<int>(std::lround(options.lead_time / c.step)));
    }
    first_step = std::max(0, start);
  }

  // Physics from first_step: the ball where its own flight has it then, the ragdoll on the
  // synthesised motion.
  PhysicsWorld world(c.step);
  ThreatDef ball = s.ball;
  if (first_step > 0) {
    // The ball flies free until then (the start is before any bounce): step it the way Bullet
    // integrates it (velocity first, then position) so that both paths agree to float rounding.
    BallFlight flight{s.ball.position, s.ball.velocity, s.ball.radius, s.ball.restitution};
    for (int k = 0; k < first_step; ++k) flight.advance(c.step);
    ball.position = flight.position;
    ball.velocity = flight.velocity;
  }
  const float t_start = static_cast<float>(first_step) * c.step;
  motion.model_at(t_start - c.step, pose, previous);
  motion.model_at(t_start, pose, model);
  auto ragdoll = Ragdoll::build(world, skeleton, *c.body, c.ragdoll, model, previous);
  if (!ragdoll.ok()) return ragdoll.error();
  if (auto added = world.add_threat(ball); !added.ok()) return added.error();
  r.simulated = true;
  r.physics_start = t_start;
  for (int k = first_step + 1; k <= steps; ++k) {
    motion.model_at(static_cast<float>(k) * c.step, pose, model);
    (*ragdoll)->track(model);
    world.step();
    ++r.physics_steps;
    // Fast path: once the ball is out of reach and flying away, nothing more can happen to the
    // character (a ball never turns back in the air; a floor bounce keeps it going away).
    if (options.fast_path) {
      const Vec3 away = world.threat_position(0) - model[0].translation;
      const float reach = kBodyReach + options.sweep_margin + s.ball.radius;
      if (away.norm() > reach && away.dot(world.threat_velocity(0)) > 0.0f) break;
    }
  }
  r.ledger = world.ledger();
  for (size_t i = 0; i < kSegmentCount; ++i) r.impulse[i] = r.ledger.impulse[i].norm();
  r.contact = r.ledger.contact;
  r.contact_segment = r.ledger.first_contact_segment;
  r.contact_time = r.ledger.contact ? r.ledger.first_contact_time + t_start : -1.0f;
  r.damage = damage(c.vulnerability, r.impulse, r.work, c.damage);
  const std::array<float, kSegmentCount> no_work{};
  r.impact_damage = damage(c.vulnerability, r.impulse, no_work, c.damage);
  return r;
}

}  // namespace flinch
