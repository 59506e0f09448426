// SPDX-License-Identifier: MIT
// flinch-eval's picture: the distribution of per-scenario damage of every selector on the
// held-out set, as cumulative curves (the share of scenarios whose damage is at most x), so that
// a selector whose curve rises faster leaves the character hurt less often and less badly.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "runtime/core/result.h"

namespace flinch::tools {

struct DamageSeries {
  std::string name;
  std::vector<float> damages;
};

/// Draws the series (at least one, finite damages) as cumulative distributions into `png`.
Status render_damage_plot(std::span<const DamageSeries> series, const std::string& title,
                          const std::filesystem::path& png);

}  // namespace flinch::tools
