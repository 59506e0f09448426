// SPDX-License-Identifier: MIT
// A host's skeleton as a character def gives it (host axes and units, local bind transforms,
// joint names, an optional role map) turned into the rig that puts Flinch's canonical poses on
// it: a SourceSkeleton in Flinch's frame, the role map, the Retargeter, and the root scale.
#pragma once

#include <optional>

#include "abi_call.h"
#include "axes.h"
#include "flinch/flinch.h"
#include "runtime/anim/library.h"
#include "world.h"

namespace flinch::capi {

/// Largest host skeleton a character def may give. [Units: joints]
inline constexpr uint32_t kMaxHostJoints = 4096;

/// Checks the def's skeleton fields (counts, NULLs, names, parents, NaN and non-unit rotations,
/// the role map's range), converts the skeleton to Flinch's axes and units, maps its roles
/// (explicit entries first, then Flinch's own role names, then the built-in naming conventions)
/// and builds the retargeter. On failure the error is recorded on `call` and returned.
flinch_result build_host_rig(Call& call, const flinch_character_def& def,
                             const AxesConversion& axes, const Library& library,
                             std::optional<CharacterRig>& out);

/// Height of the canonical pelvis above its lowest foot or toe joint in the library's bind
/// pose. [Units: m]
float library_pelvis_height(const Library& library);

}  // namespace flinch::capi
