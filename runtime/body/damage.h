// SPDX-License-Identifier: MIT
// The paper's damage metric (eq. 1): damage = sum over bodies i of
//   (1 - h) * v_i * |I_i|  +  h * W_i / v_ref
// v_i the body's vulnerability to this kind of threat, I_i the impulse the threat gave it, W_i
// the mechanical work the clip costs that body (clip_work), h the brawn. Impulse is in N·s and
// work in J; dividing the work by a reference speed v_ref (J / (m/s) = N·s) puts both in N·s.
// The paper adds the two raw (v_ref = 1 m/s), but its work came from its own capture and units:
// with ours, an exaggerated duck costs ~340 J, so raw work at h = 0.1 (34 N·s-equivalent) would
// outweigh a 0.45 kg ball in the face at 12 m/s (~7 N·s) and nothing would ever be worth doing.
// v_ref = 20 m/s, a hard throw's speed, makes that duck cost 1.7: an effort the size of a
// fraction of the hit it avoids, which is the trade the brawn is meant to weigh.
#pragma once

#include <array>
#include <string>

#include "runtime/body/body_model.h"
#include "runtime/core/result.h"

namespace flinch {

/// How much a hit on each body part matters, for one kind of threat. Data: a host or the bake
/// config supplies its own; default_ball() holds the defaults of DESIGN.md.
struct VulnerabilityTable {
  std::string threat_type = "ball";
  std::array<float, kSegmentCount> value{};  ///< Per segment, index_of(Segment). [Limit: 0..10]

  static VulnerabilityTable default_ball();
  float operator[](Segment s) const { return value[static_cast<size_t>(index_of(s))]; }
  /// Rules: every value finite and within [0, 10]; a non-empty threat type.
  Status validate() const;
};

struct DamageSettings {
  float brawn = 0.1f;             ///< h. [Limit: 0..1] [Default: 0.1]
  float reference_speed = 20.0f;  ///< v_ref: work / v_ref is in N·s. [Units: m/s] [Limit: > 0]
  Status validate() const;
};

/// Eq. 1 over the segments. `impulse` magnitudes in N·s, `work` in J.
float damage(const VulnerabilityTable& table, const std::array<float, kSegmentCount>& impulse,
             const std::array<float, kSegmentCount>& work, const DamageSettings& settings);

}  // namespace flinch
