// SPDX-License-Identifier: MIT
#include "editor_tools/lib/import/start_state.h"

#include <algorithm>
#include <limits>
#include <vector>

#include "editor_tools/lib/import/importer.h"
#include "editor_tools/lib/quality/motion_metrics.h"

namespace flinch::tools {

Result<RawClip> import_start_state(const std::filesystem::path& file, const Skeleton& target,
                                   const std::string& name) {
  auto imported = import_file(file);
  if (!imported.ok()) return imported.error();
  if (imported->clips.empty() || imported->pelvis_rest_height <= 0.0f) {
    return Error{ErrorCode::kCorruptData, file.string() + ": no motion to start from"};
  }
  RawClip clip = std::move(imported->clips.front());
  clip.name = name;
  clip.looping = false;
  clip.tags = ClipTags{};
  const float scale = target.bind_local(0).translation.y() / imported->pelvis_rest_height;
  for (Vec3& root : clip.root_translations) root *= scale;

  // Ground it: the lowest sole of the first frame on the floor.
  const std::vector<Pose> first = clip_poses(clip, target.joint_count());
  if (first.empty()) return Error{ErrorCode::kCorruptData, file.string() + ": no frames"};
  const ModelFrames frames = model_frames(target, std::span<const Pose>(first).first(1));
  const SoleModel sole = sole_model_for(target);
  const float lowest = lowest_sole(frames, sole).lowest_m;
  for (Vec3& root : clip.root_translations) root.y() -= lowest;
  return clip;
}

}  // namespace flinch::tools
