// SPDX-License-Identifier: MIT
#include "runtime/response/response_model.h"

#include <cmath>
#include <string>

namespace flinch {

int ResponseModel::lead_steps() const { return static_cast<int>(std::lround(lead_time / step)); }

Status ResponseModel::validate() const {
  auto fail = [](const std::string& what) {
    return Status(Error{ErrorCode::kInvalidArgument, "response model: " + what});
  };
  if (!std::isfinite(step) || step < 1.0f / 1000.0f || step > 1.0f / 30.0f) {
    return fail("step must be within [1/1000, 1/30] s");
  }
  if (!std::isfinite(sweep_margin) || sweep_margin < 0.0f || sweep_margin > 0.5f) {
    return fail("sweep_margin must be within [0, 0.5] m");
  }
  if (!std::isfinite(lead_time) || lead_time < 0.0f || lead_time > 0.5f) {
    return fail("lead_time must be within [0, 0.5] s");
  }
  if (Status s = vulnerability.validate(); !s.ok()) return fail(s.error().message);
  if (Status s = damage.validate(); !s.ok()) return fail(s.error().message);
  if (Status s = timing.validate(); !s.ok()) return fail(s.error().message);
  return {};
}

}  // namespace flinch
