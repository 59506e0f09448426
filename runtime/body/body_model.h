// SPDX-License-Identifier: MIT
// The body model of the canonical humanoid: 16 rigid segments with anthropometric masses, centres
// of mass, principal inertias and collision capsules, each rigidly attached to one joint. The
// ragdoll, the balance adjustment (whole-body COM) and the damage metric's work term (paper eq. 1,
// W_i = ∫ F_internal · dS) all read it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "runtime/anim/clip.h"
#include "runtime/anim/humanoid.h"
#include "runtime/anim/math.h"
#include "runtime/core/result.h"

namespace flinch {

class Skeleton;

enum class Segment : uint8_t {
  kPelvis,
  kAbdomen,
  kChest,
  kHead,  ///< Head and neck.
  kUpperArmL,
  kForearmL,
  kHandL,
  kUpperArmR,
  kForearmR,
  kHandR,
  kThighL,
  kShinL,
  kFootL,
  kThighR,
  kShinR,
  kFootR,
};

inline constexpr int kSegmentCount = 16;

constexpr int index_of(Segment s) { return static_cast<int>(s); }
constexpr Segment segment_at(int i) { return static_cast<Segment>(i); }

/// snake_case name of a segment ("upper_arm_l").
std::string_view segment_name(Segment segment);
std::optional<Segment> segment_from_name(std::string_view name);
/// The segment on the other side (hand_l <-> hand_r); centre segments map to themselves.
Segment mirror_segment(Segment segment);
/// Every segment, in enum order.
const std::array<Segment, kSegmentCount>& all_segments();

/// A capsule: a cylinder of half-height `half_length` along the local +Y axis of `rotation`,
/// capped by two hemispheres of `radius` (Bullet's btCapsuleShape convention). Total length is
/// 2·(half_length + radius).
struct Capsule {
  float radius = 0.0f;               ///< [Units: m] [Limit: > 0]
  float half_length = 0.0f;          ///< Half-height of the cylinder part. [Units: m] [Limit: >= 0]
  Vec3 center = Vec3::Zero();        ///< Centre in the segment's joint frame. [Units: m]
  Quat rotation = Quat::Identity();  ///< Local frame of the capsule in the joint frame.

  float volume() const;  ///< [Units: m³]
};

/// One rigid segment. Points and frames are in the local frame of `joint`: the segment follows
/// that joint's model transform rigidly.
struct BodySegment {
  Role joint = Role::kPelvis;
  float mass = 0.0f;             ///< [Units: kg]
  Vec3 proximal = Vec3::Zero();  ///< Root-side end of the segment's line. [Units: m]
  Vec3 distal = Vec3::Zero();    ///< Far end of the segment's line. [Units: m]
  Vec3 com = Vec3::Zero();       ///< Centre of mass. [Units: m]
  Capsule capsule;
  /// Principal moments of inertia about the COM, along the axes of `inertia_rotation` (x =
  /// transverse, y = longitudinal, z = sagittal axis of the segment). [Units: kg·m²]
  Vec3 inertia = Vec3::Zero();
  Quat inertia_rotation = Quat::Identity();
};

/// The height of the lowest point of `segment`'s capsule when its joint stands at `joint` (a model
/// or world transform: the floor is the plane y = 0). [Units: m]
float capsule_lowest_point(const BodySegment& segment, const Transform& joint);

struct BodyModelDef {
  /// From a child's to a giant's (runtime/body/sized_body.h). [Units: kg]
  static constexpr float kMinMass = 5.0f;
  static constexpr float kMaxMass = 300.0f;
  float total_mass = 70.0f;  ///< Whole-body mass. [Units: kg] [Limit: finite, 5..300] [Default: 70]
  static constexpr float kMaxRadius = 1.0f;  ///< [Units: m]
  /// Per segment, its capsule's radius; 0 (the default) takes it from the segment's bone length
  /// (the table in body_model.cpp). A sized body gives the library body's radii at its size, so
  /// that a rig with short spine links does not make a thin trunk. [Units: m]
  std::array<float, kSegmentCount> radii{};

  /// Rules: total_mass is finite and within [kMinMass, kMaxMass]; each radius is 0 or within
  /// (0, kMaxRadius].
  Status validate() const;
};

/// Segment masses, COM positions and radii of gyration from de Leva (1996), Table 4 (males);
/// capsules sized from the skeleton's bind-pose bone lengths. Immutable; holds no heap memory.
class BodyModel {
 public:
  /// Fails when the def is invalid, when `canonical` is not the canonical humanoid (naming the
  /// first joint that differs), or when a bone the model measures has (near) zero length, naming
  /// the bone.
  static Result<BodyModel> build(const Skeleton& canonical, const BodyModelDef& def = {});

  float total_mass() const { return total_mass_; }  ///< [Units: kg]
  const BodySegment& segment(Segment s) const { return segments_[static_cast<size_t>(s)]; }
  std::span<const BodySegment, kSegmentCount> segments() const { return segments_; }

 private:
  BodyModel() = default;

  std::array<BodySegment, kSegmentCount> segments_{};
  float total_mass_ = 0.0f;
};

/// Model-space transform of every segment's capsule (joint transform × capsule local frame).
/// `joint_model` holds the canonical skeleton's model transforms (local_to_model); `out_segment`
/// must hold kSegmentCount transforms. Allocates nothing.
void segment_transforms(const BodyModel& model, std::span<const Transform> joint_model,
                        std::span<Transform> out_segment);

/// Model-space COM of every segment; `out` must hold kSegmentCount points. Allocates nothing.
void segment_centers_of_mass(const BodyModel& model, std::span<const Transform> joint_model,
                             std::span<Vec3> out);

/// Whole-body centre of mass (mass-weighted mean of the segment COMs). [Units: m]
Vec3 center_of_mass(const BodyModel& model, std::span<const Transform> joint_model);

/// Mechanical work that `clip` costs each segment (paper eq. 1): W_i = Σ_frames |m_i a_i · Δs_i|,
/// a_i the central-difference acceleration of segment i's COM (FK of every frame, root translation
/// included) and Δs_i its central-difference displacement. Looping clips wrap around; non-looping
/// clips leave out their first and last frame (no central difference there). Internal force only,
/// as in the paper: gravity is not counted. Computed once per clip at bake time; allocates.
/// Precondition: `clip` animates `skeleton`, the canonical skeleton `model` was built from
/// (asserted; on a mismatch release builds return NaN for every segment). [Units: J]
std::array<float, kSegmentCount> clip_work(const BodyModel& model, const Skeleton& skeleton,
                                           const Clip& clip);

}  // namespace flinch
