// SPDX-License-Identifier: MIT
#include "runtime/response/what_if.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "runtime/body/capsule_distance.h"
#include "runtime/response/physical_response.h"
#include "runtime/response/threat_sweep.h"

namespace flinch {
namespace {

// Added to the library's pelvis excursion for WhatIfContext::pelvis_travel. The transition moves
// the pelvis by the balance offset (centimetres) and aligns the clip on the support foot, which
// may turn it; 30 cm is several times what the tests measure (test "pelvis_travel bounds ...").
constexpr float kPelvisTravelSlack = 0.3f;
// Added to the fastest retimed pelvis (and capsule) speed for WhatIfContext::pelvis_speed and
// surface_speed: the balance shift moves the pelvis a few centimetres in 0.1 s, and the blend
// mixes two motions' speeds.
constexpr float kPelvisSpeedSlack = 1.0f;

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
// and their placed capsules are evaluated at the physics steps, each at most once: the sweeps and
// the physics share them.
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
        capsules_(static_cast<size_t>(steps + 2)),
        frame_ready_(static_cast<size_t>(steps + 2), 0),
        capsules_ready_(static_cast<size_t>(steps + 2), 0) {
    source_ = ClipPlayback{idle_, s.start_phase, 1.0f, Transform::identity()};
    if (candidate.clip != Candidate::kKeepIdling) {
      TransitionTiming timing = c.model.timing;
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
    if (!frame_ready_[slot]) {
      const float t = static_cast<float>(k) * context_.model.step;
      if (transition_) {
        transition_->evaluate(t, scratch_, pose_);
      } else {
        sample_playback(source_, t, pose_);
      }
      local_to_model(context_.library->skeleton(), pose_, model);
      frame_ready_[slot] = 1;
    }
    return model;
  }

  /// The body's capsules at physics step k.
  const PlacedCapsules& capsules(int k) {
    const size_t slot = static_cast<size_t>(k + 1);
    if (!capsules_ready_[slot]) {
      capsules_[slot] = place_capsules(*context_.body, frame(k));
      capsules_ready_[slot] = 1;
    }
    return capsules_[slot];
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
  std::vector<PlacedCapsules> capsules_;
  std::vector<char> frame_ready_;
  std::vector<char> capsules_ready_;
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

std::array<float, kSegmentCount> WhatIfContext::work_of(int clip) const {
  if (clip == Candidate::kKeepIdling) return {};
  return clip_work[static_cast<size_t>(clip)];
}

Result<WhatIfContext> make_what_if_context(const Library& library, const BodyModel& body,
                                           const ResponseModel& model) {
  if (library.idle_index() < 0) {
    return Error{ErrorCode::kInvalidArgument, "what-if: the library has no idle clip"};
  }
  if (Status s = model.validate(); !s.ok()) return s.error();
  WhatIfContext c;
  c.library = &library;
  c.body = &body;
  c.model = model;
  Pose pose(library.skeleton().joint_count());
  float excursion = 0.0f, speed = 0.0f, surface = 0.0f;
  constexpr float kSampling = 1.0f / 60.0f;
  std::vector<Transform> joint_model(static_cast<size_t>(library.skeleton().joint_count()));
  for (const Clip& clip : library.clips()) {
    c.clip_work.push_back(clip_work(body, library.skeleton(), clip));
    clip.sample(0.0f, pose);
    const Vec3 start = pose.root_translation;
    Vec3 last = start;
    local_to_model(library.skeleton(), pose, joint_model);
    PlacedCapsules last_capsules = place_capsules(body, joint_model);
    for (float t = 0.0f; t <= clip.duration(); t += kSampling) {
      clip.sample(t, pose);
      excursion = std::max(excursion, (pose.root_translation - start).norm());
      speed = std::max(speed, (pose.root_translation - last).norm() / kSampling);
      last = pose.root_translation;
      local_to_model(library.skeleton(), pose, joint_model);
      const PlacedCapsules capsules = place_capsules(body, joint_model);
      for (size_t i = 0; i < kSegmentCount; ++i) {
        const float moved = std::max((capsules.a[i] - last_capsules.a[i]).norm(),
                                     (capsules.b[i] - last_capsules.b[i]).norm());
        surface = std::max(surface, moved / kSampling);
      }
      last_capsules = capsules;
    }
  }
  c.pelvis_travel = excursion + kPelvisTravelSlack;
  c.pelvis_speed = speed * model.timing.max_time_scale + kPelvisSpeedSlack;
  c.surface_speed = surface * model.timing.max_time_scale + kPelvisSpeedSlack;
  return c;
}

Result<WhatIfResult> simulate(const WhatIfContext& c, const Scenario& s, const Candidate& candidate,
                              const WhatIfOptions& options) {
  if (Status st = validate(c, s, candidate); !st.ok()) return st.error();
  const ResponseModel& m = c.model;
  WhatIfResult r;
  StageClock clock;
  const int steps = static_cast<int>(std::lround(s.duration / m.step));
  SynthesisScratch scratch(c.library->skeleton().joint_count());
  MotionStream motion(c, s, candidate, steps, scratch);
  clock.lap(r.times.synthesis_s);
  if (motion.error()) return *motion.error();
  r.work = c.work_of(candidate.clip);

  // The sweeps look at the motion's capsules; placing them is the synthesis' share.
  auto capsules_at = [&](int k) -> const PlacedCapsules& {
    clock.lap(r.times.sweep_s);
    const PlacedCapsules& placed = motion.capsules(k);
    clock.lap(r.times.synthesis_s);
    return placed;
  };
  SweepQuery query;
  query.step = m.step;
  query.margin = m.sweep_margin;
  query.pelvis_origin = motion.capsules(0).root;
  query.pelvis_travel = c.pelvis_travel;

  // Fast path: where could the ball first touch the body? The physics starts the lead before.
  const int lead_steps = m.lead_steps();
  int first_step = 0;
  if (options.fast_path) {
    query.from = 0;
    query.last = steps;
    const SweepResult hit = sweep_threat(BallFlight::of(s.ball), query, capsules_at);
    clock.lap(r.times.sweep_s);
    if (!hit.touches()) {
      r.damage = damage(m.vulnerability, r.impulse, r.work, m.damage);
      return r;  // no contact possible: no physics
    }
    first_step = std::max(0, hit.contact_step - lead_steps);
  }

  // Until then the ball flies free, as the scene flies it in the game.
  BallFlight flight = BallFlight::of(s.ball);
  for (int k = 0; k < first_step; ++k) flight.advance(m.step);
  const std::span<const Transform> previous = motion.frame(first_step - 1);
  const std::span<const Transform> start_pose = motion.frame(first_step);
  clock.lap(r.times.synthesis_s);
  auto begun = PhysicalResponse::begin(m, c.library->skeleton(), *c.body, start_pose, previous);
  if (!begun.ok()) return begun.error();
  std::unique_ptr<PhysicalResponse> response = std::move(begun).value();
  if (auto held = response->hold(with_state(s.ball, flight)); !held.ok()) return held.error();
  r.simulated = true;
  r.physics_start = static_cast<float>(first_step) * m.step;
  const int first_check = first_step + lead_steps;
  for (int k = first_step + 1; k <= steps; ++k) {
    clock.lap(r.times.physics_s);
    const std::span<const Transform> target = motion.frame(k);
    clock.lap(r.times.synthesis_s);
    response->step(target);
    if (!options.fast_path || k < first_check) continue;
    // Fast path: stop once the ball, flying free from where it is now, cannot reach the motion
    // any more (it bounced off, or passed by). Each check sweeps the rest of the flight; the
    // frames it synthesises are the ones the physics would need next anyway.
    clock.lap(r.times.physics_s);
    query.from = k;
    query.last = steps;
    if (!response->sweep_held(0, query, capsules_at).touches()) break;
  }
  clock.lap(r.times.physics_s);
  r.physics_steps = response->steps();
  r.ledger = response->ledger();
  const ContactReport report = response->report(r.work);
  r.impulse = report.impulse;
  r.contact = report.contact;
  r.contact_segment = report.first_segment;
  r.contact_time = report.contact ? report.first_time + r.physics_start : -1.0f;
  r.damage = report.damage;
  r.impact_damage = report.impact_damage;
  return r;
}

}  // namespace flinch
