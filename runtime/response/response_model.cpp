// SPDX-License-Identifier: MIT
#include "runtime/response/response_model.h"

#include <cmath>
#include <string>
#include <utility>

namespace flinch {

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
  if (Status s = vulnerability.validate(); !s.ok()) return fail(s.error().message);
  if (Status s = damage.validate(); !s.ok()) return fail(s.error().message);
  if (Status s = timing.validate(); !s.ok()) return fail(s.error().message);
  return {};
}

}  // namespace flinch
