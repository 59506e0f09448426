// SPDX-License-Identifier: MIT
// A character's own idle in a clip library: the idle loop a library plays and bakes from,
// taken from another library (flinch-import of the character's idle animation, its clip tagged
// "idle": true in the manifest), so that a character baked with its own idle anticipates from
// the poses it really stands in.
#pragma once

#include "runtime/anim/library.h"
#include "runtime/core/result.h"

namespace flinch::tools {

/// Puts the idle loop of `source` in `library` in place of its own (or first, when it has none),
/// named "idle" and tagged the library's idle. Canonical rotations carry over between canonical
/// skeletons as they are; root translations are scaled by the ratio of the two skeletons' pelvis
/// rest heights and moved on the ground so that the loop starts where `library`'s idle started
/// (at the origin when it had none). `source`'s idle is its clip tagged idle, or its only clip
/// when that one loops; anything else is an error naming what is missing. The result validates.
Status replace_idle(RawLibrary& library, const Library& source);

}  // namespace flinch::tools
