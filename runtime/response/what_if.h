// SPDX-License-Identifier: MIT
// What-if simulation (paper, "Implementation"): one threat against one candidate response — a
// library clip played through the real synthesis, or "keep idling" — answered by a
// PhysicalResponse that starts where the game's would, scored by the damage metric. The bake
// labels its training data with it and the evaluation compares choices with it. Deterministic:
// the same inputs give a bit-identical ledger, on any thread; simulate() shares nothing mutable,
// so many threads may call it at once with the same context.
//
// The fast path sweeps the ball's flight (gravity and ground bounces included) against the
// synthesised motion's capsules with the model's margin before touching Bullet: no possible
// contact means no physics at all; otherwise the physics starts the model's lead time before the
// earliest possible contact (as the game's response does), and stops once the ball can no longer
// reach the motion.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "runtime/anim/library.h"
#include "runtime/body/body_model.h"
#include "runtime/core/limits.h"
#include "runtime/physics/ball.h"
#include "runtime/physics/world.h"
#include "runtime/response/response_model.h"
#include "runtime/synthesis/transition.h"

namespace flinch {

/// Everything a what-if needs that does not change between scenarios. Build once, share.
struct WhatIfContext {
  const Library* library = nullptr;
  const BodyModel* body = nullptr;
  ResponseModel model;  ///< The physics, scoring and timing of every what-if.
  /// clip_work of every library clip, index by clip (filled by make_what_if_context).
  std::vector<std::array<float, kSegmentCount>> clip_work;
  /// Bounds how far the pelvis of any what-if motion gets from where it starts: the library's
  /// largest pelvis excursion within a clip, plus slack for the alignment, the balance offset and
  /// the blend (filled by make_what_if_context). The sweep skips synthesising a frame while the
  /// ball is farther than this plus the body's reach from the start. [Units: m] [Default: 2, safe
  /// for any library; make_what_if_context measures a tighter one]
  float pelvis_travel = 2.0f;
  /// Bounds how fast the pelvis of any motion moves: the library's fastest pelvis, played at the
  /// fastest retiming, plus slack for the balance shift and the blend (filled by
  /// make_what_if_context). A character's claim sweep skips synthesising the steps ahead while
  /// the ball is farther than this bound allows. [Units: m/s] [Default: 10, safe for any library]
  float pelvis_speed = 10.0f;
  /// The same for any point of the body's capsules (a hand in a block moves faster than the
  /// pelvis). [Units: m/s] [Default: 20, safe for any library]
  float surface_speed = 20.0f;
  /// The body's size over the size of the one the classifier is baked on (SizedBody::size_scale):
  /// the unit of length of the features the bake writes and the game reads (threat_features).
  static constexpr FieldLimit kSizeScaleLimit{"size_scale", {0.2f}, {5.0f}, ""};
  float size_scale = 1.0f;

  SynthesisRig rig() const { return {&library->skeleton(), body}; }
  /// The effort of a candidate: the clip's work, nothing to keep idling (the character idles
  /// anyway, and the effort term weighs what an anticipation costs beyond that).
  std::array<float, kSegmentCount> work_of(int clip) const;
};

/// Builds the context for `library` (computes every clip's work) with `model`. Fails on a library
/// without an idle, a body model that does not match, or an invalid model.
Result<WhatIfContext> make_what_if_context(const Library& library, const BodyModel& body,
                                           const ResponseModel& model = {});

struct Scenario {
  ThreatDef ball;             ///< The threat at t = 0 (its state when recognised).
  float start_phase = 0.0f;   ///< Where in the idle the character is at t = 0. [Units: s]
  float impact_time = -1.0f;  ///< Predicted time to impact, for retiming (< 0: none). [Units: s]
  float duration = 1.5f;      ///< Simulated time. [Units: s] [Limit: 0.05..10]
};

/// A candidate response: a library clip, or keep idling.
struct Candidate {
  int clip = -1;  ///< Library clip index; kKeepIdling for the idle.
  static constexpr int kKeepIdling = -1;
};

struct WhatIfOptions {
  /// False: the physics runs over the whole duration (to test the fast path against).
  bool fast_path = true;
};

struct WhatIfResult {
  ImpulseLedger ledger;
  std::array<float, kSegmentCount> impulse{};  ///< |I_i| per segment. [Units: N·s]
  std::array<float, kSegmentCount>
      work{};                  ///< W_i the candidate costs (0 to keep idling). [Units: J]
  float damage = 0.0f;         ///< Eq. 1: impact and effort.
  float impact_damage = 0.0f;  ///< The impact part alone, sum (1 - h) v_i |I_i|.
  bool contact = false;
  int contact_segment = -1;
  float contact_time = -1.0f;  ///< Since t = 0. [Units: s]
  bool simulated = false;      ///< False when the fast path proved there is no contact.
  float physics_start = 0.0f;  ///< Where the physics started. [Units: s]
  int physics_steps = 0;
  /// Where the time went (CPU seconds of this call), for the bake's per-stage report.
  struct StageTimes {
    double synthesis_s = 0.0;  ///< Transition plan and every evaluated frame with its FK.
    double sweep_s = 0.0;      ///< The fast path's capsule tests.
    double physics_s = 0.0;    ///< Bullet: world and ragdoll build, tracking, steps.
  } times;
};

/// What simulate() refuses: a context without a library and idle, an invalid scenario, or a
/// candidate that is not a non-idle clip of the library (each named).
Status validate_what_if(const WhatIfContext& context, const Scenario& scenario,
                        const Candidate& candidate);

/// Runs one what-if. Fails on an invalid scenario or candidate (naming it).
Result<WhatIfResult> simulate(const WhatIfContext& context, const Scenario& scenario,
                              const Candidate& candidate, const WhatIfOptions& options = {});

/// What a what-if's work costs in the model the runtime's verification budgets with: modelled
/// nanoseconds per unit of work, the medians measured on the reference machine (the 2-core
/// x86-64 VM of docs/decisions.md, "What a what-if costs"; bench_what_if_slices compares them
/// with the CPU a slice really takes). A budget counted in work, not in a clock, gives the same
/// choices on any machine, on any thread, however loaded.
struct WhatIfCost {
  static constexpr int64_t kPlan = 34'000;          ///< The transition's plan.
  static constexpr int64_t kFrame = 1'700;          ///< One synthesised frame with its capsules.
  static constexpr int64_t kSweepStep = 51;         ///< One step of a flight swept.
  static constexpr int64_t kPhysicsBegin = 51'000;  ///< The ragdoll's world built.
  /// One tracked physics step without its solver: the collision, the tracking, the stance and
  /// setting the solver's rows up.
  static constexpr int64_t kPhysicsStep = 25'500;
  /// One iteration of the solver, counted as it runs: the solver stops when converged, so the
  /// iterations are most of what a step costs and differ from a few to kSolverIterations.
  static constexpr int64_t kSolverIteration = 2'550;
  /// Steps of the fast path's flight swept in one slice.
  static constexpr int kSweepChunk = 8;
  /// The most a slice can spend past its budget: it stops only between units of work, and the
  /// largest is a physics step with the frames it synthesises (its target and up to 8 for the
  /// contact check) and the check's sweep over the rest of the longest scenario (10 s).
  static constexpr int64_t kMaxOverrun =
      kPhysicsStep + kSolverIterations * kSolverIteration + 10 * kFrame + 2400 * kSweepStep;
};

/// A what-if run in slices, for a caller that spreads it over frames (the runtime's
/// verification): the same work as simulate(), in the same order, so its result is
/// bit-identical however it is sliced. Its cost is counted in WhatIfCost's model.
class WhatIfRun {
 public:
  /// Fails on an invalid scenario or candidate, as simulate() does. `context` must outlive the
  /// run. With `scratch`, the run synthesises in it (it must outlive the run, and serve one run
  /// at a time) instead of in a scratch of its own: a caller that runs what-ifs one after another
  /// (the runtime's verification) allocates its working poses and balance solver once. The
  /// result is the same either way.
  static Result<WhatIfRun> start(const WhatIfContext& context, const Scenario& scenario,
                                 const Candidate& candidate, const WhatIfOptions& options = {},
                                 SynthesisScratch* scratch = nullptr);
  WhatIfRun(WhatIfRun&&) noexcept;
  WhatIfRun& operator=(WhatIfRun&&) noexcept;
  ~WhatIfRun();

  /// Works until `budget` modelled nanoseconds are spent or the what-if is over; returns what
  /// it spent (it may pass the budget by up to WhatIfCost::kMaxOverrun). Does nothing once done.
  int64_t advance(int64_t budget);
  bool done() const;
  /// Modelled nanoseconds spent so far.
  int64_t spent() const;
  /// Solver iterations its physics ran so far (charged at WhatIfCost::kSolverIteration).
  int64_t solver_iterations() const;
  /// The outcome, once done(): the result, or the error simulate() would have returned.
  const Result<WhatIfResult>& outcome() const;
  const Candidate& candidate() const;

 private:
  struct State;
  explicit WhatIfRun(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace flinch
