// SPDX-License-Identifier: MIT
#include "editor_tools/lib/author/library_idle.h"

#include <algorithm>
#include <string>

namespace flinch::tools {
namespace {

// The source library's idle: its clip tagged idle, or its only clip when that one loops.
Result<RawClip> idle_of(const Library& source) {
  if (source.idle_index() >= 0) return source.clip(source.idle_index()).to_raw();
  if (source.clip_count() == 1 && source.clip(0).looping()) return source.clip(0).to_raw();
  return make_error(ErrorCode::kInvalidArgument,
                    "the idle's library has no idle clip: " + std::to_string(source.clip_count()) +
                        " clips, none tagged idle (import the idle with \"idle\": true in the "
                        "manifest)");
}

int idle_index(const RawLibrary& library) {
  const auto it = std::find_if(library.clips.begin(), library.clips.end(),
                               [](const RawClip& c) { return c.tags.is_idle; });
  return it == library.clips.end() ? -1 : static_cast<int>(it - library.clips.begin());
}

}  // namespace

Status replace_idle(RawLibrary& library, const Library& source) {
  auto idle = idle_of(source);
  if (!idle.ok()) return idle.error();
  const float source_pelvis = source.skeleton().bind_local(0).translation.y();
  const float pelvis =
      library.skeleton.bind_local.empty() ? 0.0f : library.skeleton.bind_local[0].translation.y();
  if (!(source_pelvis > 0.0f) || !(pelvis > 0.0f)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "a skeleton's pelvis rest height is not above the ground");
  }
  const float scale = pelvis / source_pelvis;
  const int old = idle_index(library);
  // Where the loop starts on the ground: the old idle's first root position, else the origin.
  Vec3 start = Vec3::Zero();
  if (old >= 0) start = library.clips[static_cast<size_t>(old)].root_translations.front();
  const Vec3 first = scale * idle->root_translations.front();
  for (Vec3& t : idle->root_translations) {
    t = scale * t;
    t.x() += start.x() - first.x();
    t.z() += start.z() - first.z();
  }
  idle->name = old >= 0 ? library.clips[static_cast<size_t>(old)].name : std::string("idle");
  idle->tags.is_idle = true;
  idle->looping = true;
  if (old >= 0) {
    library.clips[static_cast<size_t>(old)] = std::move(*idle);
  } else {
    library.clips.insert(library.clips.begin(), std::move(*idle));
  }
  return library.validate();
}

}  // namespace flinch::tools
