// SPDX-License-Identifier: MIT
#include "runtime/body/damage.h"

#include <cmath>

namespace flinch {

VulnerabilityTable VulnerabilityTable::default_ball() {
  VulnerabilityTable t;
  auto set = [&](Segment s, float v) { t.value[static_cast<size_t>(index_of(s))] = v; };
  // DESIGN.md §3: head 1.0, neck 1.0 (our head segment carries the neck), chest 0.6, abdomen 0.7,
  // pelvis 0.6, upper arm 0.15, forearm 0.1, hand 0.2, thigh 0.2, shin 0.3, foot 0.2.
  set(Segment::kHead, 1.0f);
  set(Segment::kChest, 0.6f);
  set(Segment::kAbdomen, 0.7f);
  set(Segment::kPelvis, 0.6f);
  for (Segment s : {Segment::kUpperArmL, Segment::kUpperArmR}) set(s, 0.15f);
  for (Segment s : {Segment::kForearmL, Segment::kForearmR}) set(s, 0.1f);
  for (Segment s : {Segment::kHandL, Segment::kHandR}) set(s, 0.2f);
  for (Segment s : {Segment::kThighL, Segment::kThighR}) set(s, 0.2f);
  for (Segment s : {Segment::kShinL, Segment::kShinR}) set(s, 0.3f);
  for (Segment s : {Segment::kFootL, Segment::kFootR}) set(s, 0.2f);
  return t;
}

Status VulnerabilityTable::validate() const {
  if (threat_type.empty()) {
    return Error{ErrorCode::kInvalidArgument, "vulnerability table: the threat type is empty"};
  }
  for (Segment s : all_segments()) {
    const float v = (*this)[s];
    if (!std::isfinite(v) || v < 0.0f || v > 10.0f) {
      return Error{ErrorCode::kInvalidArgument, "vulnerability table '" + threat_type +
                                                    "': " + std::string(segment_name(s)) +
                                                    " must be within [0, 10]"};
    }
  }
  return {};
}

Status DamageSettings::validate() const {
  if (!std::isfinite(brawn) || brawn < 0.0f || brawn > 1.0f) {
    return Error{ErrorCode::kInvalidArgument, "damage: brawn must be within [0, 1]"};
  }
  if (!std::isfinite(reference_speed) || reference_speed <= 0.0f) {
    return Error{ErrorCode::kInvalidArgument, "damage: reference_speed must be > 0"};
  }
  return {};
}

float damage(const VulnerabilityTable& table, const std::array<float, kSegmentCount>& impulse,
             const std::array<float, kSegmentCount>& work, const DamageSettings& settings) {
  const float h = settings.brawn;
  float sum = 0.0f;
  for (size_t i = 0; i < kSegmentCount; ++i) {
    sum += (1.0f - h) * table.value[i] * impulse[i] + h * work[i] / settings.reference_speed;
  }
  return sum;
}

}  // namespace flinch
