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
  for (Segment s : all_segments()) {
    const JointGain& g = r.joints[static_cast<size_t>(index_of(s))];
    if (!within(g.servo, 0.0f, 1.0f) || !within(g.strength, 0.0f, 1e5f)) {
      return "ragdoll joint gain of " + std::string(segment_name(s)) +
             ": servo must be within [0, 1] and strength within [0, 1e5] N·m";
    }
  }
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
  if (Status s = vulnerability.validate(); !s.ok()) return fail(s.error().message);
  if (Status s = damage.validate(); !s.ok()) return fail(s.error().message);
  if (Status s = timing.validate(); !s.ok()) return fail(s.error().message);
  return {};
}

const char* physics_difference(const ResponseModel& a, const ResponseModel& b) {
  if (!(a.ragdoll == b.ragdoll)) return "ragdoll";
  if (!(a.timing == b.timing)) return "timing";
  if (a.step != b.step) return "step";
  if (a.sweep_margin != b.sweep_margin) return "sweep_margin";
  if (a.lead_time != b.lead_time) return "lead_time";
  return nullptr;
}

}  // namespace flinch
