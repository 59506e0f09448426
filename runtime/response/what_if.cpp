// SPDX-License-Identifier: MIT
#include "runtime/response/what_if.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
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
  /// Frames synthesised so far (the cost model's count).
  int frames_made() const { return frames_made_; }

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
      ++frames_made_;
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
  int frames_made_ = 0;
};

}  // namespace

Status validate_what_if(const WhatIfContext& c, const Scenario& s, const Candidate& candidate) {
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

// The state of a run. Heap-allocated and never moved: the motion stream holds the scratch.
struct WhatIfRun::State {
  State(const WhatIfContext& c, const Scenario& s, const Candidate& cand, const WhatIfOptions& o,
        SynthesisScratch* given_scratch)
      : context(c),
        scenario(s),
        candidate(cand),
        options(o),
        steps(static_cast<int>(std::lround(s.duration / c.model.step))),
        own_scratch(given_scratch != nullptr
                        ? nullptr
                        : std::make_unique<SynthesisScratch>(c.library->skeleton().joint_count())),
        scratch(given_scratch != nullptr ? *given_scratch : *own_scratch),
        sweep_flight(BallFlight::of(s.ball)) {}

  enum class Phase : uint8_t { kPlan, kSweep, kBegin, kPhysics, kPrefetch, kDone };

  const WhatIfContext& context;
  Scenario scenario;
  Candidate candidate;
  WhatIfOptions options;
  int steps;
  std::unique_ptr<SynthesisScratch> own_scratch;  // when the caller gave none
  SynthesisScratch& scratch;
  std::optional<MotionStream> motion;
  WhatIfResult r;
  StageClock clock;
  SweepQuery query;
  Phase phase = Phase::kPlan;
  int sweep_from = 0;       // the fast path's next chunk
  BallFlight sweep_flight;  // the ball at sweep_from
  int first_step = 0;       // where the physics starts
  int k = 0;                // the physics' last step
  std::unique_ptr<PhysicalResponse> response;
  std::optional<Result<WhatIfResult>> outcome;
  int64_t spent = 0;
  int64_t sweep_steps = 0;        // swept so far, for the cost model
  int64_t solver_iterations = 0;  // run by the physics so far, for the cost model
  // The frames the physics' contact check will look at, synthesised a few at a time before it
  // runs (kPrefetch), so that no one unit of work synthesises a whole flight's worth.
  int prefetch_step = 0;
  BallFlight prefetch_flight;

  // The sweeps look at the motion's capsules; placing them is the synthesis' share.
  const PlacedCapsules& capsules_at(int step) {
    clock.lap(r.times.sweep_s);
    const PlacedCapsules& placed = motion->capsules(step);
    clock.lap(r.times.synthesis_s);
    return placed;
  }
  SweepResult sweep(const BallFlight& flight, int from) {
    query.from = from;
    query.last = steps;
    return sweep_threat(flight, query,
                        [&](int step) -> const PlacedCapsules& { return capsules_at(step); });
  }
  void fail(Error e) {
    outcome.emplace(std::move(e));
    phase = Phase::kDone;
  }
  void finish() {
    outcome.emplace(r);
    phase = Phase::kDone;
  }
  // Modelled cost of the work done since the counters were last read.
  int64_t cost_since(int frames_before, int64_t swept_before) const {
    return static_cast<int64_t>(motion ? motion->frames_made() - frames_before : 0) *
               WhatIfCost::kFrame +
           (sweep_steps - swept_before) * WhatIfCost::kSweepStep;
  }

  void plan();
  void sweep_chunk();
  void begin_physics();
  void physics_step();
  void prefetch_chunk();
  void check_contact();
  void report();
};

void WhatIfRun::State::plan() {
  motion.emplace(context, scenario, candidate, steps, scratch);
  clock.lap(r.times.synthesis_s);
  if (motion->error()) return fail(*motion->error());
  r.work = context.work_of(candidate.clip);
  const ResponseModel& m = context.model;
  query.step = m.step;
  query.margin = m.sweep_margin;
  query.pelvis_origin = motion->capsules(0).root;
  query.pelvis_travel = context.pelvis_travel;
  phase = options.fast_path ? Phase::kSweep : Phase::kBegin;
}

// Fast path: where could the ball first touch the body? The physics starts the lead before. The
// flight is swept a chunk at a time; a chunk starts from the ball the last one ended on, flown
// by the same steps, so the answer is the one sweep's.
void WhatIfRun::State::sweep_chunk() {
  const int last = std::min(steps, sweep_from + WhatIfCost::kSweepChunk - 1);
  query.from = sweep_from;
  query.last = last;
  const SweepResult hit = sweep_threat(
      sweep_flight, query, [&](int step) -> const PlacedCapsules& { return capsules_at(step); });
  clock.lap(r.times.sweep_s);
  sweep_steps += hit.steps_swept;
  if (hit.touches()) {
    first_step = std::max(0, hit.contact_step - context.model.lead_steps());
    phase = Phase::kBegin;
    return;
  }
  for (int step = sweep_from; step <= last; ++step) sweep_flight.advance(context.model.step);
  sweep_from = last + 1;
  if (sweep_from > steps) {
    r.damage = damage(context.model.vulnerability, r.impulse, r.work, context.model.damage);
    finish();  // no contact possible: no physics
  }
}

void WhatIfRun::State::begin_physics() {
  const ResponseModel& m = context.model;
  // Until then the ball flies free, as the scene flies it in the game.
  BallFlight flight = BallFlight::of(scenario.ball);
  for (int step = 0; step < first_step; ++step) flight.advance(m.step);
  const std::span<const Transform> previous = motion->frame(first_step - 1);
  const std::span<const Transform> start_pose = motion->frame(first_step);
  clock.lap(r.times.synthesis_s);
  auto begun =
      PhysicalResponse::begin(m, context.library->skeleton(), *context.body, start_pose, previous);
  if (!begun.ok()) return fail(begun.error());
  response = std::move(begun).value();
  if (auto held = response->hold(with_state(scenario.ball, flight)); !held.ok()) {
    return fail(held.error());
  }
  r.simulated = true;
  r.physics_start = static_cast<float>(first_step) * m.step;
  k = first_step;
  phase = k < steps ? Phase::kPhysics : Phase::kDone;
  if (phase == Phase::kDone) report();
}

void WhatIfRun::State::physics_step() {
  ++k;
  clock.lap(r.times.physics_s);
  const std::span<const Transform> target = motion->frame(k);
  clock.lap(r.times.synthesis_s);
  const int64_t iterations_before = response->solver_iterations_run();
  response->step(target);
  solver_iterations += response->solver_iterations_run() - iterations_before;
  if (!options.fast_path || k < first_step + context.model.lead_steps()) {
    if (k >= steps) report();
    return;
  }
  // The check's frames are synthesised first, a few at a time: a ball that bounced back may
  // need a whole stretch of the motion that no check asked for before.
  prefetch_step = k;
  prefetch_flight = response->ball(0);
  phase = Phase::kPrefetch;
  prefetch_chunk();
}

// Up to kPrefetchFrames of the frames the contact check will ask for: the steps at which the
// ball, flying free from where it is now, is within the check's reach of wherever the pelvis
// can be (the sweep's own cull, so that the same steps are asked for).
void WhatIfRun::State::prefetch_chunk() {
  constexpr int kPrefetchFrames = 8;
  const int before = motion->frames_made();
  const float step = context.model.step;
  while (prefetch_step <= steps && motion->frames_made() - before < kPrefetchFrames) {
    if (prefetch_step > k) prefetch_flight.advance(step);
    const float travel = prefetch_flight.velocity.norm() * step;
    const float reach = query.margin + prefetch_flight.radius + travel;
    const float far = kBodyReach + reach + query.pelvis_travel;
    if ((prefetch_flight.position - query.pelvis_origin).norm() <= far) {
      motion->capsules(prefetch_step);
    }
    ++prefetch_step;
    ++sweep_steps;  // the cull is a sweep's step without its capsule test
  }
  clock.lap(r.times.synthesis_s);
  if (prefetch_step > steps) {
    phase = Phase::kPhysics;
    check_contact();
  }
}

// Fast path: stop once the ball, flying free from where it is now, cannot reach the motion any
// more (it bounced off, or passed by). Each check sweeps the rest of the flight; the frames it
// synthesises are the ones the physics would need next anyway.
void WhatIfRun::State::check_contact() {
  clock.lap(r.times.physics_s);
  query.from = k;
  query.last = steps;
  const SweepResult held = response->sweep_held(
      0, query, [&](int step) -> const PlacedCapsules& { return capsules_at(step); });
  sweep_steps += held.steps_swept;
  if (!held.touches() || k >= steps) report();
}

void WhatIfRun::State::report() {
  clock.lap(r.times.physics_s);
  r.physics_steps = response->steps();
  r.ledger = response->ledger();
  const ContactReport contact = response->report(r.work);
  r.impulse = contact.impulse;
  r.contact = contact.contact;
  r.contact_segment = contact.first_segment;
  r.contact_time = contact.contact ? contact.first_time + r.physics_start : -1.0f;
  r.damage = contact.damage;
  r.impact_damage = contact.impact_damage;
  response.reset();
  finish();
}

WhatIfRun::WhatIfRun(std::unique_ptr<State> state) : state_(std::move(state)) {}
WhatIfRun::WhatIfRun(WhatIfRun&&) noexcept = default;
WhatIfRun& WhatIfRun::operator=(WhatIfRun&&) noexcept = default;
WhatIfRun::~WhatIfRun() = default;

Result<WhatIfRun> WhatIfRun::start(const WhatIfContext& c, const Scenario& s,
                                   const Candidate& candidate, const WhatIfOptions& options,
                                   SynthesisScratch* scratch) {
  if (Status st = validate_what_if(c, s, candidate); !st.ok()) return st.error();
  return WhatIfRun(std::make_unique<State>(c, s, candidate, options, scratch));
}

int64_t WhatIfRun::advance(int64_t budget) {
  State& st = *state_;
  int64_t used = 0;
  while (st.phase != State::Phase::kDone && used < budget) {
    const int frames = st.motion ? st.motion->frames_made() : 0;
    const int64_t swept = st.sweep_steps;
    const int64_t iterations = st.solver_iterations;
    int64_t fixed = 0;
    switch (st.phase) {
      case State::Phase::kPlan:
        st.plan();
        fixed = WhatIfCost::kPlan;
        break;
      case State::Phase::kSweep:
        st.sweep_chunk();
        break;
      case State::Phase::kBegin:
        st.begin_physics();
        fixed = WhatIfCost::kPhysicsBegin;
        break;
      case State::Phase::kPhysics:
        st.physics_step();
        fixed = WhatIfCost::kPhysicsStep;
        break;
      case State::Phase::kPrefetch:
        st.prefetch_chunk();
        break;
      case State::Phase::kDone:
        break;
    }
    used += fixed + st.cost_since(frames, swept) +
            (st.solver_iterations - iterations) * WhatIfCost::kSolverIteration;
  }
  st.spent += used;
  return used;
}

bool WhatIfRun::done() const { return state_->phase == State::Phase::kDone; }
int64_t WhatIfRun::spent() const { return state_->spent; }
int64_t WhatIfRun::solver_iterations() const { return state_->solver_iterations; }
const Result<WhatIfResult>& WhatIfRun::outcome() const { return *state_->outcome; }
const Candidate& WhatIfRun::candidate() const { return state_->candidate; }

Result<WhatIfResult> simulate(const WhatIfContext& c, const Scenario& s, const Candidate& candidate,
                              const WhatIfOptions& options) {
  auto run = WhatIfRun::start(c, s, candidate, options);
  if (!run.ok()) return run.error();
  run->advance(std::numeric_limits<int64_t>::max());
  return run->outcome();
}

}  // namespace flinch
