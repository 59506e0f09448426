// SPDX-License-Identifier: MIT
// The paper's mask: which responses are worth considering for a threat at a body region. The bake
// labels only these, and the game's selection noise draws from the same set.
#pragma once

#include <vector>

#include "runtime/anim/clip_tags.h"
#include "runtime/anim/library.h"

namespace flinch {

/// Keep idling, and every clip whose region is the target region or a neighbouring one
/// (head-trunk, trunk-pelvis, pelvis-legs). Clip indices, Candidate::kKeepIdling (-1) first.
std::vector<int> masked_candidates(const Library& library, Region target);

}  // namespace flinch
