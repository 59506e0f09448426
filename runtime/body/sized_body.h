// SPDX-License-Identifier: MIT
// A character of its own size and proportions. The library's clips are joint rotations on the
// canonical humanoid, which hold for any limb lengths; what changes with the character is the
// skeleton they play on (its bone lengths), how far the root travels (a child's side step is
// shorter), and the body model the prediction, the what-if and the ragdoll read. A SizedBody
// holds those for one character's skeleton, and the length that the classifier's features are
// measured in (runtime/selection/features.h), so that a threat means the same to a child as to
// the full-size character the classifier was baked on.
#pragma once

#include <memory_resource>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "runtime/anim/library.h"
#include "runtime/anim/math.h"
#include "runtime/anim/retarget.h"
#include "runtime/body/body_model.h"
#include "runtime/core/result.h"

namespace flinch {

struct SizedBodyDef {
  /// Mass of a character of the library's own size; a sized one weighs this times the cube of
  /// its size_scale, within BodyModelDef's limits. [Units: kg] [Default: 70]
  float library_mass = 70.0f;
};

struct SizedBody {
  SizedBody(Library&& clips, BodyModel&& model) : library(std::move(clips)), body(model) {}

  Library library;  ///< The library's clips on the character's own skeleton.
  BodyModel body;   ///< Built from that skeleton.
  /// Head-joint rest height over the library's: the features' unit of length.
  float size_scale = 1.0f;
  /// Pelvis rest height over the library's: every clip's root translation is scaled by it, so a
  /// crouch keeps the feet on the floor and a step is as long as the legs allow.
  float root_scale = 1.0f;
  /// How much higher the pelvis stands at rest than the offsets put it (above the lowest foot or
  /// toe joint): so high that the body model's soles touch y = 0, as the library's do. [Units: m]
  float floor_lift = 0.0f;
  /// The skeleton is the library's, scaled (size_body_for_host): the host's frame is the
  /// canonical one, scaled.
  bool library_proportions = false;
};

/// The character's skeleton from `role_offsets` (one per role, each in its parent's rest frame,
/// as Retargeter::canonical_offsets gives them: the pelvis entry is the pelvis height above the
/// lowest foot or toe joint), stood on the ground, with the library's clips on it and its body
/// model. Fails, naming what, on offsets of the wrong count or not finite, or on a skeleton that
/// makes no body (a bone the body model measures that is too short, named).
Result<SizedBody> size_body(const Library& library, std::span<const Vec3> role_offsets,
                            const SizedBodyDef& def = {},
                            std::pmr::memory_resource* memory = default_resource());

/// The clips of `library` on `skeleton` (a sized character's: SizedBody::library's skeleton),
/// their root translations scaled by `root_scale` (SizedBody::root_scale): how a SizedBody's
/// library is made, for another library of the same canonical skeleton (the hit reactions).
/// Fails, naming what, for a skeleton of another joint count.
Result<Library> library_on(const Library& library, const Skeleton& skeleton, float root_scale,
                           std::pmr::memory_resource* memory = default_resource());

/// A host skeleton's offsets this close to the library's (per component, times the scale) have the
/// library's proportions; at scale 1 they are the library's own size. [Units: m]
inline constexpr float kOwnProportionsTolerance = 1e-4f;

/// The body of a character whose host skeleton gives `host_offsets`
/// (Retargeter::canonical_offsets), on `library`; `library_host_offsets` are
/// offsets_through_retargeter(library.skeleton()), which a caller sizing many characters keeps.
/// Three kinds of skeleton: the library's own (nullopt: the library's skeleton and body serve),
/// the library's scaled (the library's skeleton scaled, exactly), and any other (its own
/// proportions). A skeleton whose proportions make no body (two roles on one joint where the
/// body model measures a bone) gets the library's proportions at its pelvis height instead, and
/// `refused_proportions` (when not null) says why. The bake and the C ABI size characters here.
Result<std::optional<SizedBody>> size_body_for_host(
    const Library& library, std::span<const Vec3> host_offsets,
    std::span<const Vec3> library_host_offsets, std::string* refused_proportions = nullptr,
    std::pmr::memory_resource* memory = default_resource());

/// A bind pose whose lowest foot or toe joint is this close to the ground (y = 0), as a fraction
/// of its pelvis height, stands on the ground (a skinned model's); one farther off (a mocap
/// skeleton with its root at the origin) is taken to touch it with that joint.
inline constexpr float kFloorTolerance = 0.1f;

/// How far above the host's model frame a character's canonical frame sits (the canonical root
/// translation is the host's pelvis raised by this): the height that puts the body model's soles
/// on the ground (y = 0) in the host's rest pose, retargeted onto `canonical` (the character's
/// skeleton, sized from the same host skeleton as `retargeter`), the rest standing on the ground
/// as kFloorTolerance says. [Units: m]
float rest_ground_offset(const Skeleton& canonical, const BodyModel& body,
                         const Retargeter& retargeter);

/// The role offsets of `skeleton` (a canonical one), in the form size_body takes: the pelvis
/// entry measured from the lowest foot or toe joint.
std::vector<Vec3> role_offsets_of(const Skeleton& skeleton);

/// The role offsets a host on `skeleton` (a canonical one) gives through the Retargeter: its bones
/// measured in the retargeter's rest frames (Retargeter::canonical_offsets), which differ from
/// the skeleton's own offsets where a bone leans at rest. A host skeleton whose offsets are
/// these, scaled, has the skeleton's proportions.
std::vector<Vec3> offsets_through_retargeter(const Skeleton& skeleton);

/// Rest height of the head joint above the ground (y = 0). [Units: m]
float head_rest_height(const Skeleton& skeleton);
/// Rest height of the pelvis above the ground (y = 0). [Units: m]
float pelvis_rest_height(const Skeleton& skeleton);

}  // namespace flinch
