// SPDX-License-Identifier: MIT
#include "runtime/response/response_model.h"

#include <cmath>
#include <string>
#include <utility>

namespace flinch {
namespace {

bool within(float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// RagdollDef has no validate() of its own: its rules live with the model that carries it (and
// that a .fcls brings from outside).
std::string ragdoll_problem(const RagdollDef& r) {
  if (!within(r.servo_time, 1e-4f, 1.0f)) return "ragdoll servo_time must be within [1e-4, 1] s";
  if (!within(r.root_servo, 0.0f, 1.0f)) return "ragdoll root_servo must be within [0, 1]";
  if (!within(r.root_force, 0.0f, 1e6f)) return "ragdoll root_force must be within [0, 1e6] N";
  if (!within(r.root_torque, 0.0f, 1e6f)) {
    return "ragdoll root_torque must be within [0, 1e6] N·m";
  }
  if (!within(r.impact_gain_scale, 0.0f, 1.0f)) {
    return "ragdoll impact_gain_scale must be within [0, 1]";
  }
  if (!within(r.recovery_time, 1e-3f, 10.0f)) {
    return "ragdoll recovery_time must be within [1e-3, 10] s";
  }
  if (!within(r.limit_margin_deg, 0.0f, 90.0f)) {
    return "ragdoll limit_margin_deg must be within [0, 90] deg";
  }
  if (!within(r.ground_friction, 0.0f, 10.0f)) {
    return "ragdoll ground_friction must be within [0, 10]";
  }
  for (Segment s : all_segments()) {
    const JointGain& g = r.joints[static_cast<size_t>(index_of(s))];
    if (!within(g.servo, 0.0f, 1.0f) || !within(g.strength, 0.0f, 1e5f)) {
      return "ragdoll joint gain of " + std::string(segment_name(s)) +
             ": servo must be within [0, 1] and strength within [0, 1e5] N·m";
    }
  }
  return {};
}

std::string stance_problem(const StanceDef& d) {
  if (!within(d.plant_height, 0.0f, 0.5f)) return "stance plant_height must be within [0, 0.5] m";
  if (!within(d.plant_speed, 0.0f, 10.0f)) return "stance plant_speed must be within [0, 10] m/s";
  if (!within(d.step_after_feet, 0.0f, 10.0f)) {
    return "stance step_after_feet must be within [0, 10] foot lengths";
  }
  if (!within(d.max_step_legs, 0.0f, 3.0f)) {
    return "stance max_step_legs must be within [0, 3] leg lengths";
  }
  if (!within(d.step_time, 0.05f, 2.0f)) return "stance step_time must be within [0.05, 2] s";
  if (!within(d.step_height, 0.0f, 0.5f)) return "stance step_height must be within [0, 0.5] m";
  if (!within(d.watch_time, 0.0f, 5.0f)) return "stance watch_time must be within [0, 5] s";
  if (d.max_steps < 0 || d.max_steps > 8) return "stance max_steps must be within [0, 8]";
  return {};
}

}  // namespace

int ResponseModel::lead_steps() const { return static_cast<int>(std::lround(lead_time / step)); }

Status ResponseModel::validate() const {
  auto fail = [](const std::string& what) {
    return Status(Error{ErrorCode::kInvalidArgument, "response model: " + what});
  };
  const std::pair<float, const FieldLimit&> fields[] = {
      {step, kStepLimit}, {sweep_margin, kSweepMarginLimit}, {lead_time, kLeadTimeLimit}};
  for (const auto& [value, limit] : fields) {
    if (auto bad = check(value, limit)) return fail(*bad);
  }
  if (const std::string problem = ragdoll_problem(ragdoll); !problem.empty()) return fail(problem);
  if (const std::string problem = stance_problem(stance); !problem.empty()) return fail(problem);
  if (Status s = vulnerability.validate(); !s.ok()) return fail(s.error().message);
  if (Status s = damage.validate(); !s.ok()) return fail(s.error().message);
  if (Status s = timing.validate(); !s.ok()) return fail(s.error().message);
  return {};
}

const char* physics_difference(const ResponseModel& a, const ResponseModel& b) {
  if (!(a.ragdoll == b.ragdoll)) return "ragdoll";
  if (!(a.stance == b.stance)) return "stance";
  if (!(a.timing == b.timing)) return "timing";
  if (a.step != b.step) return "step";
  if (a.sweep_margin != b.sweep_margin) return "sweep_margin";
  if (a.lead_time != b.lead_time) return "lead_time";
  return nullptr;
}

}  // namespace flinch
