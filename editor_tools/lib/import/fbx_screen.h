// SPDX-License-Identifier: MIT
// A look at an FBX file's animation curves before Assimp converts them.
//
// Assimp 5.2's FBX converter adds keys between two rotation keys in proportion to the angle
// between them, so one corrupt value (a float of 1e27 degrees, found by fuzz_import) makes it
// allocate gigabytes before Flinch sees the scene: the process is killed, or it fails minutes
// later with std::bad_alloc. This screen reads every AnimationCurve's KeyValueFloat array (the
// binary format's, inflated if compressed, and the ASCII format's) and refuses a file whose
// curves hold a non-finite value or change by more in total than any capture does, naming the
// curve and the value, so that a build farm gets an error in milliseconds instead.
#pragma once

#include <cstddef>
#include <span>

#include "runtime/core/result.h"

namespace flinch::tools {

/// Summed over all of a file's curves, how far their values may travel from key to key
/// (degrees for rotations, the file's units for translations). A 40-minute capture of 60
/// rotation curves at 2,000 degrees a second, the speed of a fast arm swing, stays under it;
/// at the limit Assimp's added keys take about 130 MB.
inline constexpr double kMaxFbxCurveTravel = 2e8;

/// Checks the curves of an FBX file's bytes (binary or ASCII). A structure this screen cannot
/// follow is left to Assimp, which reports it; only curves it can read are judged.
Status screen_fbx_curves(std::span<const std::byte> bytes);

}  // namespace flinch::tools
