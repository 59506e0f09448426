// SPDX-License-Identifier: MIT
// A start state for the synthesis from motion capture: a captured stance (arms crossed, a guard)
// imported with flinch-import's pipeline and fitted onto the skeleton of a clip library, so that
// a transition can start from it. The paper names the narrow range of start states as its main
// limitation; this is how the tests and flinch-synth reach beyond the idle.
#pragma once

#include <filesystem>
#include <string>

#include "runtime/anim/clip.h"
#include "runtime/anim/skeleton.h"
#include "runtime/core/result.h"

namespace flinch::tools {

/// Imports `file` (any format flinch-import reads; the first take) onto the canonical humanoid
/// and fits it onto `target`: joint rotations are kept (canonical rest frames are world-aligned,
/// so they mean the same on any canonical skeleton), the root path is scaled by the ratio of the
/// pelvis rest heights, and the clip is lifted or lowered so that its lowest sole on the first
/// frame touches the floor. Non-looping, named `name`.
Result<RawClip> import_start_state(const std::filesystem::path& file, const Skeleton& target,
                                   const std::string& name);

}  // namespace flinch::tools
