// SPDX-License-Identifier: MIT
// Motion out of Flinch, for looking at it elsewhere: a glTF 2.0 scene (joints as nodes, a rigid
// stick-figure mesh on every bone, the balls) that opens in Blender and any glTF viewer, and a
// BVH of the character alone for animation packages. Both are written from poses on a Flinch
// skeleton; Flinch's frame (metres, +Y up, right-handed, front +Z) is glTF's own, so neither
// format needs an axis change.
#pragma once

#include <filesystem>
#include <span>
#include <string>

#include "editor_tools/lib/render/filmstrip.h"
#include "runtime/anim/math.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "runtime/core/result.h"

namespace flinch::tools {

/// One ball over the whole motion: a marker per frame, in the scene frame (the poses' frame).
struct BallTrack {
  /// glTF node name. Empty: "ball" for the first track, "ball_2", "ball_3", ... for the others.
  std::string name;
  /// One per pose. radius_m <= 0 hides the ball on that frame (not thrown yet, or gone).
  std::span<const PoseMarker> frames;
};

/// A motion to export. Nothing is copied: the spans and the skeleton must outlive the call.
struct ExportedMotion {
  const Skeleton* skeleton = nullptr;  ///< The poses' skeleton, e.g. the canonical one.
  /// One per frame: local rotations (full local rotations, as local_to_model() reads them) and
  /// the root translation, already in the scene frame. [Units: m]
  std::span<const Pose> poses;
  float frame_rate = 60.0f;          ///< [Units: frames/s] [Limit: > 0, <= 1000] [Default: 60]
  std::span<const BallTrack> balls;  ///< Optional; glTF only (BVH holds a skeleton, no props).
  std::string name;                  ///< The glTF animation and scene name. [Default: "motion"]

  /// Rules, each failure naming the frame, joint or track: a skeleton; a finite frame rate in
  /// (0, 1000]; at least one pose; every pose with skeleton->joint_count() rotations, a finite
  /// root translation and finite rotations of unit length (within 1e-3); every ball track with
  /// one marker per pose, finite positions and radii, and a node name that is unique and is no
  /// joint's name.
  Status validate() const;
};

/// The glTF 2.0 document as JSON text, with its one buffer embedded as a base64 data URI.
/// Errors: validate()'s.
Result<std::string> gltf_document(const ExportedMotion& motion);

/// Writes gltf_document() to `gltf`, which must end in ".gltf". One self-contained file rather
/// than .gltf + .bin: it is written atomically (write_file_text), so a failure never leaves a
/// document whose sibling buffer is stale or missing, and it can be mailed or dropped into a
/// viewer alone. The base64 costs a third more bytes, a few hundred kB for a demo take.
/// Scene layout:
///   - nodes 0 .. joint_count-1 are the joints, in skeleton order, named after them, with the
///     skeleton's hierarchy; their rest TRS is the bind transform.
///   - every joint has rigid mesh children (no skin): a box stretched to each child joint, a
///     sphere on a leaf (a bigger one on a leaf that points up at rest: the head). Bones of the
///     character's left (+X) are blue, of its right red, the centre line grey.
///   - one node per ball track at the scene root, a unit sphere scaled by the radius.
///   - one animation, one keyframe per frame at i / frame_rate s: LINEAR translation of the root
///     joint and rotation of every joint; per ball a LINEAR translation and a STEP scale that is
///     0 while the radius is <= 0.
/// Errors: validate()'s, a wrong extension, and write_file_text()'s (naming the path).
Status write_gltf(const ExportedMotion& motion, const std::filesystem::path& gltf);

/// The BVH text of the character (balls are left out). Units are metres, the scene's own, so
/// Blender (which takes 1 BVH unit as 1 m) shows it at its true size; tools that expect
/// centimetres need a scale of 100 on import. The ROOT is joint 0 with OFFSET 0 0 0 and
/// channels Xposition Yposition Zposition Zrotation Xrotation Yrotation holding the root's
/// position and rotation: with a zero OFFSET the position means the same in readers that add
/// the OFFSET to it and in readers that replace it. Every other joint has its bind translation
/// as OFFSET and Zrotation Xrotation Yrotation, the channel order meaning R = Rz · Rx · Ry in
/// the OFFSET frame. Leaves end in an End Site along their bone. Angles are continued from frame
/// to frame (no ±180° jumps). Errors: validate()'s, and a joint name with white space, which
/// BVH cannot hold.
Result<std::string> bvh_document(const ExportedMotion& motion);

/// Writes bvh_document() to `bvh`, which must end in ".bvh". Errors: bvh_document()'s, a wrong
/// extension, and write_file_text()'s (naming the path).
Status write_bvh(const ExportedMotion& motion, const std::filesystem::path& bvh);

/// Intrinsic Z-X-Y Euler angles, R = Rz(z_deg) · Rx(x_deg) · Ry(y_deg). [Units: degrees]
struct EulerZxy {
  double z_deg = 0.0;
  double x_deg = 0.0;
  double y_deg = 0.0;
};

/// The angles of q. Without `previous`: z and y in (-180, 180], x in [-90, 90]. With it, the
/// equivalent angles nearest to `previous` (either solution branch, any multiple of 360°), so a
/// sequence of frames gives continuous curves. At gimbal lock (x = ±90°) only z ± y is defined:
/// z is then kept from `previous` (0 without one) and y solved from what remains, so the angles
/// always reproduce q (within 2e-4°), near the lock too.
EulerZxy euler_zxy_degrees(const Quat& q, const EulerZxy* previous = nullptr);

}  // namespace flinch::tools
