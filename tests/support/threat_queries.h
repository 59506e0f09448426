// SPDX-License-Identifier: MIT
// Selector queries like the ones a game asks: threats drawn by a bake config, recognised against
// the idling character, as feature vectors. For tests and benchmarks of the evaluator. It reads a
// bake config (editor tools), so include it only under FLINCH_HAVE_TOOLS.
#pragma once

#include <array>
#include <vector>

#include "editor_tools/lib/bake/bake_config.h"
#include "runtime/selection/features.h"

namespace flinch::testing {

inline std::vector<std::array<double, kFeatureCount>> threat_queries(const Library& library,
                                                                     uint64_t seed, int count) {
  const BodyModel body = BodyModel::build(library.skeleton()).value();
  const Clip& idle = library.clip(library.idle_index());
  tools::BakeConfig config;
  config.seed = seed;
  Pose pose(library.skeleton().joint_count());
  std::vector<Transform> model(static_cast<size_t>(library.skeleton().joint_count()));
  std::vector<std::array<double, kFeatureCount>> out;
  for (int64_t k = 0; k < count; ++k) {
    const Scenario sc = tools::sample_scenario(config, k, idle.duration());
    idle.sample(sc.start_phase, pose);
    local_to_model(library.skeleton(), pose, model);
    out.push_back(threat_features(sc.ball, predict_threat(body, model, sc.ball, sc.duration)));
  }
  return out;
}

}  // namespace flinch::testing
