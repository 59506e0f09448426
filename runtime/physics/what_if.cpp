// SPDX-License-Identifier: MIT
#include "runtime/physics/what_if.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "runtime/physics/ball_flight.h"

namespace flinch {
namespace {

// The whole body fits in a sphere of this radius around the pelvis (arms up, a long step); the
// sweep looks at capsules only when the ball comes this close.
constexpr float kBodyReach = 1.4f;

// Added to the library's pelvis excursion for WhatIfContext::pelvis_travel. The transition moves
// the pelvis by the balance offset (centimetres) and aligns the clip on the support foot, which
// may turn it; 30 cm is several times what the tests measure (test "pelvis_travel bounds ...").
constexpr float kPelvisTravelSlack = 0.3f;

// While the physics runs, how often (in steps) the fast path asks whether it can stop. Every step:
// a check returns at once while the ball is within reach, and skips the frames while it is far.
constexpr int kStopCheckEvery = 1;

// Adds the time since the last lap to one stage's total.
class StageClock {
 public:
  void lap(double& stage) {
    const auto now = std::chrono::steady_clock::now();
    stage += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// The candidate's motion as a function of time: a transition into the clip, or the idle. Frames
// are evaluated at the physics steps, each at most once: the sweeps and the physics share them.
class MotionStream {
 public:
  MotionStream(const WhatIfContext& c, const Scenario& s, const Candidate& candidate, int steps,
               SynthesisScratch& scratch)
      : context_(c),
        scratch_(scratch),
        idle_(&c.library->clip(c.library->idle_index())),
        joints_(c.library->skeleton().joint_count()),
        pose_(joints_),
        frames_(static_cast<size_t>((steps + 2) * joints_)),
        ready_(static_cast<size_t>(steps + 2), 0) {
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

  /// Model-space joint transforms at physics step k (-1 <= k <= steps).
  std::span<const Transform> frame(int k) {
    const size_t slot = static_cast<size_t>(k + 1);
    std::span<Transform> model(frames_.data() + slot * static_cast<size_t>(joints_),
                               static_cast<size_t>(joints_));
    if (!ready_[slot]) {
      const float t = static_cast<float>(k) * context_.step;
      if (transition_) {
        transition_->evaluate(t, scratch_, pose_);
      } else {
        idle_->sample(source_.clip_time(t), pose_);
      }
      local_to_model(context_.library->skeleton(), pose_, model);
      ready_[slot] = 1;
    }
    return model;
  }

 private:
  const WhatIfContext& context_;
  SynthesisScratch& scratch_;
  const Clip* idle_;
  int joints_;
  Pose pose_;
  ClipPlayback source_;
  std::optional<Transition> transition_;
  std::optional<Error> error_;
  std::vector<Transform> frames_;
  std::vector<char> ready_;
};

struct SweepHit {
  int earliest = -1;      ///< First step the ball may touch the body; -1: never.
  int first_bounce = -1;  ///< First floor bounce at or before `earliest`; -1: none.
};

// Flies `flight` from step `from` to `last` against the motion's capsules, widened by `margin`.
SweepHit sweep(const WhatIfContext& c, MotionStream& motion, BallFlight flight, int from, int last,
               float margin, StageClock& clock, WhatIfResult::StageTimes& times) {
  SweepHit hit;
  const Vec3 pelvis_at_start = motion.frame(0)[0].translation;
  for (int k = from; k <= last; ++k) {
    if (k > from && flight.advance(c.step) && hit.first_bounce < 0) hit.first_bounce = k;
    // The ball moves up to |v| dt between samples: widen the margin by that much.
    const float reach = margin + flight.radius + flight.velocity.norm() * c.step;
    // Too far from wherever the pelvis can be: no need for this frame.
    if ((flight.position - pelvis_at_start).norm() > kBodyReach + reach + c.pelvis_travel) continue;
    const std::span<const Transform> model = motion.frame(k);
    clock.lap(times.synthesis_s);
    const bool near = (flight.position - model[0].translation).norm() <= kBodyReach + reach &&
                      nearest_capsule(*c.body, model, flight.position).clearance <= reach;
    clock.lap(times.sweep_s);
    if (near) {
      hit.earliest = k;
      return hit;
    }
  }
  return hit;
}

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
  Pose pose(library.skeleton().joint_count());
  float excursion = 0.0f;
  for (const Clip& clip : library.clips()) {
    c.clip_work.push_back(clip_work(body, library.skeleton(), clip));
    clip.sample(0.0f, pose);
    const Vec3 start = pose.root_translation;
    for (float t = 0.0f; t <= clip.duration(); t += 1.0f / 60.0f) {
      clip.sample(t, pose);
      excursion = std::max(excursion, (pose.root_translation - start).norm());
    }
  }
  c.pelvis_travel = excursion + kPelvisTravelSlack;
  return c;
}

Result<WhatIfResult> simulate(const WhatIfContext& c, const Scenario& s, const Candidate& candidate,
                              const WhatIfOptions& options) {
  if (Status st = validate(c, s, candidate); !st.ok()) return st.error();
  const Skeleton& skeleton = c.library->skeleton();
  const int joints = skeleton.joint_count();
  WhatIfResult r;
  StageClock clock;
  const int steps = static_cast<int>(std::lround(s.duration / c.step));
  SynthesisScratch scratch(joints);
  MotionStream motion(c, s, candidate, steps, scratch);
  clock.lap(r.times.synthesis_s);
  if (motion.error()) return *motion.error();

  // The effort: the clip's own work. Keeping idling costs nothing: the character idles anyway,
  // and the effort term weighs what an anticipation costs beyond that.
  if (candidate.clip != Candidate::kKeepIdling) {
    r.work = c.clip_work[static_cast<size_t>(candidate.clip)];
  }

  // Fast path: where could the ball first touch the body?
  const int lead_steps = static_cast<int>(std::lround(options.lead_time / c.step));
  int first_step = 0;
  if (options.fast_path) {
    const BallFlight flight{s.ball.position, s.ball.velocity, s.ball.radius, s.ball.restitution};
    const SweepHit hit =
        sweep(c, motion, flight, 0, steps, options.sweep_margin, clock, r.times);
    if (hit.earliest < 0) {
      r.damage = damage(c.vulnerability, r.impulse, r.work, c.damage);
      return r;  // no contact possible: no physics
    }
    // A bounce the sweep only approximates: start before it.
    const int start = hit.first_bounce >= 0 ? std::min(hit.earliest, hit.first_bounce)
                                             : hit.earliest;
    first_step = std::max(0, start - lead_steps);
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
  clock.lap(r.times.physics_s);
  const std::span<const Transform> previous = motion.frame(first_step - 1);
  const std::span<const Transform> start_pose = motion.frame(first_step);
  clock.lap(r.times.synthesis_s);
  auto ragdoll = Ragdoll::build(world, skeleton, *c.body, c.ragdoll, start_pose, previous);
  if (!ragdoll.ok()) return ragdoll.error();
  if (auto added = world.add_threat(ball); !added.ok()) return added.error();
  r.simulated = true;
  r.physics_start = t_start;
  int next_check = first_step + lead_steps;
  for (int k = first_step + 1; k <= steps; ++k) {
    clock.lap(r.times.physics_s);
    const std::span<const Transform> model = motion.frame(k);
    clock.lap(r.times.synthesis_s);
    (*ragdoll)->track(model);
    world.step();
    ++r.physics_steps;
    if (!options.fast_path || k < next_check) continue;
    // Fast path: stop once the ball, flying free from where it is now, cannot reach the motion
    // any more (it bounced off, or passed by). Each check sweeps the rest of the flight; the
    // frames it synthesises are the ones the physics would need next anyway.
    next_check = k + kStopCheckEvery;
    clock.lap(r.times.physics_s);
    const BallFlight now{world.threat_position(0), world.threat_velocity(0), s.ball.radius,
                         s.ball.restitution};
    if (sweep(c, motion, now, k, steps, options.sweep_margin, clock, r.times).earliest < 0) break;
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
