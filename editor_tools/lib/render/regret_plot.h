// SPDX-License-Identifier: MIT
// flinch-eval's picture of verification: the regret (share of the oracle's mean damage) of the
// verified selector against the CPU it spent per threat, one point per budget, with the target
// line, so that a studio sees what each millisecond buys.
#pragma once

#include <filesystem>
#include <span>
#include <string>

#include "runtime/core/result.h"

namespace flinch::tools {

struct RegretPoint {
  std::string label;          ///< The budget, say "1000 us / frame".
  double cpu_ms = 0.0;        ///< CPU per threat (median). [Units: ms]
  double cpu_p95_ms = 0.0;    ///< Its 95th percentile, drawn as a whisker. [Units: ms]
  double regret_share = 0.0;  ///< Regret over the oracle's mean damage.
};

/// Draws the points (at least one, finite) in order, joined, with a dashed line at `target`.
Status render_regret_plot(std::span<const RegretPoint> points, double target,
                          const std::string& title, const std::filesystem::path& png);

}  // namespace flinch::tools
