// SPDX-License-Identifier: MIT
// The physical response (paper, "dynamic response"): a Bullet world of its own in the character's
// model frame, the ragdoll built on the character's motion, and the balls it holds. It tracks the
// motion step by step while the balls do what they do, and reports what they did to the body,
// scored by the damage metric. The bake's what-if runs one from the step the physics must start;
// the game's character runs one from the same step of the same motion: the two are one code path.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <vector>

#include "runtime/anim/skeleton.h"
#include "runtime/body/body_model.h"
#include "runtime/physics/ragdoll.h"
#include "runtime/physics/world.h"
#include "runtime/response/response_model.h"
#include "runtime/response/stance.h"
#include "runtime/response/threat_sweep.h"

namespace flinch {

/// What a response did to the body.
struct ContactReport {
  ContactReport() { impulse_vector.fill(Vec3::Zero()); }  // Eigen vectors do not zero themselves

  /// Per segment, the impulse the threats (and the host's reported hits) gave it. [Units: N·s]
  std::array<Vec3, kSegmentCount> impulse_vector;
  std::array<float, kSegmentCount> impulse{};  ///< |I_i|. [Units: N·s]
  Vec3 total_impulse = Vec3::Zero();           ///< Sum over segments. [Units: N·s]
  bool contact = false;                        ///< A threat or a reported hit touched the body.
  int first_segment = -1;                      ///< index_of(Segment) touched first, -1: none.
  float first_time = -1.0f;         ///< Of the first touch, since the response began. [Units: s]
  Vec3 first_point = Vec3::Zero();  ///< Model frame. [Units: m]
  float damage = 0.0f;              ///< Eq. 1: impact and the motion's effort.
  float impact_damage = 0.0f;       ///< The impact part alone, sum (1 - h) v_i |I_i|.
};

class PhysicalResponse {
 public:
  /// Starts a response on the motion's pose `pose` (model transforms of the canonical skeleton),
  /// moving as from `previous`, one physics step earlier. Fails on an invalid model or a pose the
  /// ragdoll cannot be built on.
  static Result<std::unique_ptr<PhysicalResponse>> begin(const ResponseModel& model,
                                                         const Skeleton& skeleton,
                                                         const BodyModel& body,
                                                         std::span<const Transform> pose,
                                                         std::span<const Transform> previous);
  ~PhysicalResponse();
  PhysicalResponse(const PhysicalResponse&) = delete;
  PhysicalResponse& operator=(const PhysicalResponse&) = delete;

  /// Takes a ball (model frame, its state now) into the response's world; returns its index.
  Result<int> hold(const ThreatDef& ball);
  int held_count() const { return static_cast<int>(held_.size()); }
  /// A held ball leaves the response's world (the scene flies it on from its state now): it
  /// touches the body no more. Its contacts so far stay in the report.
  void release(int index) { world_.release_threat(index); }
  /// A held ball's state now, as a free flight.
  BallFlight ball(int index) const;
  /// A held ball as it was held, with its state now (model frame).
  ThreatDef ball_state(int index) const {
    return with_state(held_[static_cast<size_t>(index)], ball(index));
  }

  /// One physics step, the ragdoll tracking `target` (the motion's pose at the step's end).
  void step(std::span<const Transform> target);
  /// Solver iterations from the next step on. [Limit: 1..kSolverIterations]
  void set_solver_iterations(int iterations) { world_.set_solver_iterations(iterations); }

  /// The contact sweep of a held ball from its state now (the model's margin and step), steps
  /// query.from..query.last against `capsules_at` (see sweep_threat).
  template <typename CapsulesAt>
  SweepResult sweep_held(int index, SweepQuery query, CapsulesAt&& capsules_at) const {
    query.margin = model_.sweep_margin;
    query.step = model_.step;
    query.conservative = true;
    query.track_closest = false;
    return sweep_threat(ball(index), query, capsules_at);
  }

  /// The host's own physics hit the body: `impulse` at `point` (model frame) on `segment`. It
  /// counts toward the report as a threat's would. [Units: N·s, m]
  void apply_host_impulse(Segment segment, const Vec3& point, const Vec3& impulse);

  int steps() const { return steps_; }
  /// Solver iterations run over all steps so far.
  int64_t solver_iterations_run() const { return world_.solver_iterations_run(); }
  float elapsed() const { return world_.time(); }  ///< Since begin(). [Units: s]
  const Ragdoll& ragdoll() const { return *ragdoll_; }
  /// Whether the body stands, steps or has fallen, and where its steps took it.
  const Stance& stance() const { return *stance_; }
  const ImpulseLedger& ledger() const { return world_.ledger(); }

  /// What the threats and the host's hits did so far, scored with the model's vulnerability and
  /// damage settings and `work`, the effort of the motion (zeros to keep idling).
  ContactReport report(const std::array<float, kSegmentCount>& work) const;

 private:
  explicit PhysicalResponse(const ResponseModel& model);

  ResponseModel model_;
  PhysicsWorld world_;
  std::unique_ptr<Ragdoll> ragdoll_;
  std::unique_ptr<Stance> stance_;
  float last_hit_ = -1.0f;         ///< World time of the last step a hit landed in, -1: none.
  float ledger_magnitude_ = 0.0f;  ///< The ledger's total when last looked at.
  std::vector<ThreatDef> held_;    ///< As held: for radius and restitution.
  std::array<Vec3, kSegmentCount> host_impulse_;
  bool host_contact_ = false;
  int host_first_segment_ = -1;
  float host_first_time_ = -1.0f;
  Vec3 host_first_point_ = Vec3::Zero();
  int steps_ = 0;
};

}  // namespace flinch
