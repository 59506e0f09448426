// SPDX-License-Identifier: MIT
// A hand-made motion with known answers for the offline motion metrics (editor tools): the
// canonical skeleton's bind pose with its lowest sole point exactly on the floor, repeated over
// frames with the root moved by a given offset per frame. Include it only under FLINCH_HAVE_TOOLS.
#pragma once

#include <vector>

#include "editor_tools/lib/quality/motion_metrics.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "runtime/body/body_model.h"

namespace flinch::testing {

struct GroundedStance {
  Skeleton skeleton = make_canonical_skeleton(default_canonical_offsets()).value();
  tools::SoleModel sole = tools::sole_model_for(skeleton);
  BodyModel body = BodyModel::build(skeleton).value();
  // Lowered or raised so that every measure starts from a known zero.
  Pose grounded = [this] {
    Pose pose = bind_pose(skeleton);
    const std::vector<Pose> one = {pose};
    pose.root_translation.y() -=
        tools::lowest_sole(tools::model_frames(skeleton, one), sole).lowest_m;
    return pose;
  }();

  /// `count` frames of the grounded stance, the root moved by offset(frame) (a Vec3 per int).
  template <typename Offset>
  tools::ModelFrames frames(int count, Offset offset) const {
    std::vector<Pose> poses;
    for (int f = 0; f < count; ++f) {
      Pose pose = grounded;
      pose.root_translation += offset(f);
      poses.push_back(pose);
    }
    return tools::model_frames(skeleton, poses);
  }
};

}  // namespace flinch::testing
