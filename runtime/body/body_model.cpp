// SPDX-License-Identifier: MIT
#include "runtime/body/body_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "runtime/anim/clip.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "runtime/core/enum_values.h"

namespace flinch {
namespace {

// Inertial parameters from de Leva (1996), "Adjustments to Zatsiorsky-Seluyanov's segment inertia
// parameters", J. Biomech. 29(9):1223-1230, Table 4, male column. Mass is a fraction of body
// mass; the CM position and the radii of gyration (about the sagittal, transverse and
// longitudinal axes) are fractions of the segment length between the table's two endpoints, the
// CM measured from the first ("origin") endpoint.
//
//   segment       endpoints    mass    CM      r_sag  r_trans r_long
//   head          VERT-MIDG    6.94    59.76   36.2   37.6    31.2
//   upper trunk   SUPR-XYPH   15.96    29.99   71.6   45.4    65.9
//   middle trunk  XYPH-OMPH   16.33    45.02   48.2   38.3    46.8
//   lower trunk   OMPH-MIDH   11.17    61.15   61.5   55.1    58.7
//   upper arm     SJC-EJC      2.71    57.72   28.5   26.9    15.8
//   forearm       EJC-WJC      1.62    45.74   27.6   26.5    12.1
//   hand          WJC-MET3     0.61    79.00   62.8   51.3    40.1
//   thigh         HJC-KJC     14.16    40.95   32.9   32.9    14.9
//   shank         KJC-LMAL     4.33    44.59   25.5   24.9    10.3
//   foot          HEEL-TTIP    1.37    44.15   25.7   24.5    12.4
//
// The canonical neck joint sits at the base of the neck, at the cervicale (CERV, C7) rather than
// at the suprasternale or the mid-gonion. So the head (which includes the neck) and the upper
// trunk use de Leva's values for the same segments referred to CERV: head VERT-CERV CM 50.02,
// radii 30.3/31.5/26.1 (the same CM point: 59.76 % of 203.3 mm = 50.02 % of 242.9 mm); upper
// trunk CERV-XYPH CM 50.66, radii 50.5/32.0/46.5. The shank's LMAL (lateral malleolus) stands in
// for the ankle joint centre (the foot joint). Masses sum to exactly 100 %.
struct SegmentInfo {
  std::string_view name;
  Role joint;
  int mirror;
  float mass_fraction;
  float com_fraction;
  float r_sag;
  float r_trans;
  float r_long;
};

constexpr std::array<SegmentInfo, kSegmentCount> kSegments = {{
    {"pelvis", Role::kPelvis, 0, 0.1117f, 0.6115f, 0.615f, 0.551f, 0.587f},
    {"abdomen", Role::kSpine, 1, 0.1633f, 0.4502f, 0.482f, 0.383f, 0.468f},
    {"chest", Role::kChest, 2, 0.1596f, 0.5066f, 0.505f, 0.320f, 0.465f},
    {"head", Role::kHead, 3, 0.0694f, 0.5002f, 0.303f, 0.315f, 0.261f},
    {"upper_arm_l", Role::kUpperArmL, 7, 0.0271f, 0.5772f, 0.285f, 0.269f, 0.158f},
    {"forearm_l", Role::kForearmL, 8, 0.0162f, 0.4574f, 0.276f, 0.265f, 0.121f},
    {"hand_l", Role::kHandL, 9, 0.0061f, 0.7900f, 0.628f, 0.513f, 0.401f},
    {"upper_arm_r", Role::kUpperArmR, 4, 0.0271f, 0.5772f, 0.285f, 0.269f, 0.158f},
    {"forearm_r", Role::kForearmR, 5, 0.0162f, 0.4574f, 0.276f, 0.265f, 0.121f},
    {"hand_r", Role::kHandR, 6, 0.0061f, 0.7900f, 0.628f, 0.513f, 0.401f},
    {"thigh_l", Role::kThighL, 13, 0.1416f, 0.4095f, 0.329f, 0.329f, 0.149f},
    {"shin_l", Role::kShinL, 14, 0.0433f, 0.4459f, 0.255f, 0.249f, 0.103f},
    {"foot_l", Role::kFootL, 15, 0.0137f, 0.4415f, 0.257f, 0.245f, 0.124f},
    {"thigh_r", Role::kThighR, 10, 0.1416f, 0.4095f, 0.329f, 0.329f, 0.149f},
    {"shin_r", Role::kShinR, 11, 0.0433f, 0.4459f, 0.255f, 0.249f, 0.103f},
    {"foot_r", Role::kFootR, 12, 0.0137f, 0.4415f, 0.257f, 0.245f, 0.124f},
}};

const SegmentInfo& info(Segment s) { return kSegments[static_cast<size_t>(s)]; }

// --- geometry rules ------------------------------------------------------------------------------
// Proportions that the skeleton does not carry, as ratios of lengths it does carry.
// Vertex above the head joint, in neck->head lengths: the default skeleton puts the head joint at
// 0.900 H and the neck->head bone at 0.053 H, and the vertex is at 1.0 H (1.9 x 0.053 = 0.1007).
constexpr float kVertexOverNeckHead = 1.9f;
// Full hand (wrist to fingertip) per forearm: 0.108 H / 0.146 H (Winter 2009, Fig. 4.1).
constexpr float kHandOverForearm = 0.108f / 0.146f;
// Wrist to third metacarpal (de Leva's hand endpoint) per forearm: 86.2 / 268.9 mm, the mean male
// WJC-MET3 and EJC-WJC lengths of the same Table 4.
constexpr float kMet3OverForearm = 86.2f / 268.9f;
// Heel behind the ankle and toe tip ahead of the toe (MTP) joint, in ankle->toe horizontal
// lengths: heel to tip is then 1.6 of that, 0.158 H on the default skeleton (Winter: 0.152 H).
constexpr float kHeelBehindAnkle = 0.3f;
constexpr float kTipBeyondToe = 0.3f;
// The sole lies below the toe joint by this fraction of the ankle-toe height difference (the MTP
// joint centre is about 2 cm above the sole, the ankle about 7 cm); on the default skeleton the
// sole is then exactly at the ground.
constexpr float kSoleBelowToe = 0.3f;

// Capsule radii, as fractions of the segment's own length, chosen from adult male circumferences
// (a 1.75 m, 70 kg man: head breadth/length 15.5/19.7 cm, chest and abdomen depth ~21-24 cm, hip
// breadth ~35 cm, mid-thigh ~52 cm, calf ~37 cm, upper arm ~31 cm, forearm ~27 cm). A capsule is
// one radius for the whole segment, so limb radii sit between the segment's thick and thin ends.
// With these, the capsules of the default skeleton hold 0.065 m³, i.e. 70 kg at 1.08 kg/L.
constexpr float kHeadRadius = 0.32f;      // of neck->vertex: 8.5 cm
constexpr float kChestRadius = 0.55f;     // of chest->neck: 11.4 cm (chest depth ~23 cm)
constexpr float kChestWidth = 0.80f;      // of the shoulder-joint span: 36 cm
constexpr float kAbdomenRadius = 0.55f;   // of spine->chest: 10.6 cm
constexpr float kAbdomenWidth = 1.9f;     // of the hip-joint spacing: 32 cm
constexpr float kPelvisRadius = 0.60f;    // of spine->mid-hip: 9.5 cm; spans the hips: 36 cm
constexpr float kPelvisLift = 0.35f;      // centre above the mid-hip, towards the spine joint
constexpr float kUpperArmRadius = 0.13f;  // 4.2 cm
constexpr float kForearmRadius = 0.135f;  // 3.4 cm
constexpr float kHandRadius = 0.13f;      // of the full hand: 2.5 cm
constexpr float kThighRadius = 0.18f;     // 7.7 cm; the two thighs just clear each other
constexpr float kShinRadius = 0.11f;      // 4.7 cm
constexpr float kFootRadius = 0.11f;      // of heel->tip: 3.0 cm
// Limb capsules reach half a radius past each joint, so neighbours overlap there and a ball
// cannot slip through the knee or the elbow between two rounded ends.
constexpr float kLimbOverhang = 0.5f;

// Bones shorter than this cannot define a segment. [Units: m]
constexpr float kMinBoneLength = 1e-3f;

// A segment in bind-pose model space, before it is expressed in its joint's frame.
struct ModelSegment {
  Vec3 proximal;
  Vec3 distal;
  Vec3 cm_origin;  // de Leva's endpoints (see the table above)
  Vec3 cm_other;
  Vec3 tip0;  // the capsule's two extreme points
  Vec3 tip1;
  float radius;
};

struct BindGeometry {
  std::array<Transform, kRoleCount> joints;
  const Vec3& at(Role r) const { return joints[static_cast<size_t>(index_of(r))].translation; }
};

Status require_distance(const BindGeometry& g, Role a, Role b, std::string_view needed_by) {
  const float d = (g.at(a) - g.at(b)).norm();
  if (d >= kMinBoneLength) return Status::success();
  return make_error(ErrorCode::kInvalidArgument,
                    "body model: bone '" + std::string(role_name(a)) + "' -> '" +
                        std::string(role_name(b)) + "' is degenerate (" + std::to_string(d) +
                        " m long at bind); the " + std::string(needed_by) + " needs it");
}

Status check_bones(const BindGeometry& g) {
  struct Need {
    Role a, b;
    std::string_view by;
  };
  static constexpr Need kNeeds[] = {
      {Role::kPelvis, Role::kSpine, "pelvis segment"},
      {Role::kSpine, Role::kChest, "abdomen segment"},
      {Role::kChest, Role::kNeck, "chest segment"},
      {Role::kNeck, Role::kHead, "head segment"},
      {Role::kThighL, Role::kThighR, "pelvis segment (hip width)"},
      {Role::kUpperArmL, Role::kUpperArmR, "chest segment (shoulder width)"},
      {Role::kUpperArmL, Role::kForearmL, "upper_arm_l segment"},
      {Role::kForearmL, Role::kHandL, "forearm_l segment"},
      {Role::kUpperArmR, Role::kForearmR, "upper_arm_r segment"},
      {Role::kForearmR, Role::kHandR, "forearm_r segment"},
      {Role::kThighL, Role::kShinL, "thigh_l segment"},
      {Role::kShinL, Role::kFootL, "shin_l segment"},
      {Role::kFootL, Role::kToeL, "foot_l segment"},
      {Role::kThighR, Role::kShinR, "thigh_r segment"},
      {Role::kShinR, Role::kFootR, "shin_r segment"},
      {Role::kFootR, Role::kToeR, "foot_r segment"},
  };
  for (const Need& n : kNeeds) {
    if (Status s = require_distance(g, n.a, n.b, n.by); !s) return s;
  }
  return Status::success();
}

Status check_canonical(const Skeleton& skeleton) {
  if (skeleton.is_canonical()) return Status::success();
  std::string why = "has " + std::to_string(skeleton.joint_count()) + " joints, expected " +
                    std::to_string(kRoleCount);
  if (skeleton.joint_count() == kRoleCount) {
    for (int j = 0; j < kRoleCount; ++j) {
      const Role role = role_at(j);
      const auto parent_role = role_parent(role);
      const int expected_parent = parent_role ? index_of(*parent_role) : -1;
      if (skeleton.name(j) != role_name(role) || skeleton.parent(j) != expected_parent) {
        why = "joint " + std::to_string(j) + " is '" + std::string(skeleton.name(j)) +
              "' with parent " + std::to_string(skeleton.parent(j)) + ", expected '" +
              std::string(role_name(role)) + "' with parent " + std::to_string(expected_parent);
        break;
      }
    }
  }
  return make_error(ErrorCode::kInvalidArgument,
                    "body model needs the canonical humanoid skeleton: the skeleton " + why);
}

Vec3 midpoint(const Vec3& a, const Vec3& b) { return 0.5f * (a + b); }

// A limb from joint a to joint b: the capsule reaches kLimbOverhang radii past each joint.
// A radius given (> 0) overrides the fraction of the segment's length (BodyModelDef::radii).
float radius_of(float given, float fraction, float length) {
  return given > 0.0f ? given : fraction * length;
}

ModelSegment limb(const Vec3& a, const Vec3& b, float radius_fraction, float given) {
  const Vec3 axis = b - a;
  const float radius = radius_of(given, radius_fraction, axis.norm());
  const Vec3 overhang = kLimbOverhang * radius * axis.normalized();
  return {a, b, a, b, a - overhang, b + overhang, radius};
}

// A lateral capsule (pelvis, abdomen, chest) of total width `width` centred at `center`.
void lateral_tips(ModelSegment& s, const Vec3& center, const Vec3& lateral, float width) {
  s.tip0 = center - 0.5f * width * lateral;
  s.tip1 = center + 0.5f * width * lateral;
}

ModelSegment pelvis(const BindGeometry& g, float given) {
  const Vec3 hip_l = g.at(Role::kThighL);
  const Vec3 hip_r = g.at(Role::kThighR);
  const Vec3 mid_hip = midpoint(hip_l, hip_r);
  const Vec3 spine = g.at(Role::kSpine);
  ModelSegment s{hip_r,
                 hip_l,
                 spine,
                 mid_hip,
                 {},
                 {},
                 radius_of(given, kPelvisRadius, (spine - mid_hip).norm())};
  const Vec3 center = mid_hip + kPelvisLift * (spine - mid_hip);
  lateral_tips(s, center, (hip_l - hip_r).normalized(), (hip_l - hip_r).norm() + 2.0f * s.radius);
  return s;
}

ModelSegment abdomen(const BindGeometry& g, float given) {
  const Vec3 spine = g.at(Role::kSpine);
  const Vec3 chest = g.at(Role::kChest);
  const Vec3 hips = g.at(Role::kThighL) - g.at(Role::kThighR);
  ModelSegment s{
      spine, chest, chest, spine, {}, {}, radius_of(given, kAbdomenRadius, (chest - spine).norm())};
  lateral_tips(s, midpoint(spine, chest), hips.normalized(), kAbdomenWidth * hips.norm());
  return s;
}

ModelSegment chest(const BindGeometry& g, float given) {
  const Vec3 chest = g.at(Role::kChest);
  const Vec3 neck = g.at(Role::kNeck);
  const Vec3 shoulders = g.at(Role::kUpperArmL) - g.at(Role::kUpperArmR);
  ModelSegment s{
      chest, neck, neck, chest, {}, {}, radius_of(given, kChestRadius, (neck - chest).norm())};
  lateral_tips(s, midpoint(chest, neck), shoulders.normalized(), kChestWidth * shoulders.norm());
  return s;
}

// The vertex is straight above the head joint (+Y is up at rest), not along the neck->head bone,
// which leans forward on most rigs.
ModelSegment head(const BindGeometry& g, float given) {
  const Vec3 neck = g.at(Role::kNeck);
  const Vec3 head_joint = g.at(Role::kHead);
  const Vec3 vertex = head_joint + kVertexOverNeckHead * (head_joint - neck).norm() * kUp;
  return {neck,
          vertex,
          vertex,
          neck,
          neck,
          vertex,
          radius_of(given, kHeadRadius, (vertex - neck).norm())};
}

// The hand carries on along the forearm; its CM is on the wrist->MET3 line of de Leva's table.
ModelSegment hand(const BindGeometry& g, Role forearm, Role wrist, float given) {
  const Vec3 elbow = g.at(forearm);
  const Vec3 w = g.at(wrist);
  const float forearm_length = (w - elbow).norm();
  const Vec3 dir = (w - elbow) / forearm_length;
  const float length = kHandOverForearm * forearm_length;
  const Vec3 tip = w + length * dir;
  return {w,
          tip,
          w,
          w + kMet3OverForearm * forearm_length * dir,
          w,
          tip,
          radius_of(given, kHandRadius, length)};
}

// The foot capsule lies flat at rest, from the heel to past the toes, resting on the sole plane.
ModelSegment foot(const BindGeometry& g, Role ankle_role, Role toe_role, float given) {
  const Vec3 ankle = g.at(ankle_role);
  const Vec3 toe = g.at(toe_role);
  Vec3 forward = toe - ankle;
  forward.y() = 0.0f;
  const float reach = forward.norm();
  forward = reach > kMinBoneLength ? Vec3(forward / reach) : kForward;
  const float length = (1.0f + kHeelBehindAnkle + kTipBeyondToe) * reach;
  const float radius = radius_of(given, kFootRadius, length);
  const float axis_height = toe.y() - kSoleBelowToe * (ankle.y() - toe.y()) + radius;
  const Vec3 heel = Vec3(ankle.x(), axis_height, ankle.z()) - kHeelBehindAnkle * reach * forward;
  const Vec3 tip = Vec3(toe.x(), axis_height, toe.z()) + kTipBeyondToe * reach * forward;
  return {ankle, tip, heel, tip, heel, tip, radius};
}

ModelSegment model_segment(const BindGeometry& g, Segment s, float r) {
  switch (s) {
    case Segment::kPelvis:
      return pelvis(g, r);
    case Segment::kAbdomen:
      return abdomen(g, r);
    case Segment::kChest:
      return chest(g, r);
    case Segment::kHead:
      return head(g, r);
    case Segment::kUpperArmL:
      return limb(g.at(Role::kUpperArmL), g.at(Role::kForearmL), kUpperArmRadius, r);
    case Segment::kForearmL:
      return limb(g.at(Role::kForearmL), g.at(Role::kHandL), kForearmRadius, r);
    case Segment::kHandL:
      return hand(g, Role::kForearmL, Role::kHandL, r);
    case Segment::kUpperArmR:
      return limb(g.at(Role::kUpperArmR), g.at(Role::kForearmR), kUpperArmRadius, r);
    case Segment::kForearmR:
      return limb(g.at(Role::kForearmR), g.at(Role::kHandR), kForearmRadius, r);
    case Segment::kHandR:
      return hand(g, Role::kForearmR, Role::kHandR, r);
    case Segment::kThighL:
      return limb(g.at(Role::kThighL), g.at(Role::kShinL), kThighRadius, r);
    case Segment::kShinL:
      return limb(g.at(Role::kShinL), g.at(Role::kFootL), kShinRadius, r);
    case Segment::kFootL:
      return foot(g, Role::kFootL, Role::kToeL, r);
    case Segment::kThighR:
      return limb(g.at(Role::kThighR), g.at(Role::kShinR), kThighRadius, r);
    case Segment::kShinR:
      return limb(g.at(Role::kShinR), g.at(Role::kFootR), kShinRadius, r);
    case Segment::kFootR:
      return foot(g, Role::kFootR, Role::kToeR, r);
  }
  return {};
}

// Principal axes: y along de Leva's segment line, x transverse (medio-lateral), z sagittal
// (antero-posterior). A limb lying sideways at rest (T-pose arms) keeps z forward instead, which is
// where its anatomical axes go when the arm is abducted from the side.
Quat principal_frame(const Vec3& long_axis) {
  const Vec3 y = long_axis.normalized();
  Vec3 x, z;
  if (std::abs(y.dot(kAxisLeft)) < 0.7f) {
    x = (kAxisLeft - kAxisLeft.dot(y) * y).normalized();
    z = x.cross(y);
  } else {
    z = (kForward - kForward.dot(y) * y).normalized();
    x = y.cross(z);
  }
  Eigen::Matrix3f m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return Quat(m).normalized();
}

BodySegment make_segment(const BindGeometry& g, Segment s, float total_mass, float radius) {
  const SegmentInfo& in = info(s);
  const ModelSegment ms = model_segment(g, s, radius);
  const Transform to_local = g.joints[static_cast<size_t>(index_of(in.joint))].inverse();

  BodySegment out;
  out.joint = in.joint;
  out.mass = in.mass_fraction * total_mass;
  out.proximal = to_local.apply(ms.proximal);
  out.distal = to_local.apply(ms.distal);
  out.com = to_local.apply(ms.cm_origin + in.com_fraction * (ms.cm_other - ms.cm_origin));

  const Vec3 axis = ms.tip1 - ms.tip0;
  out.capsule.radius = ms.radius;
  out.capsule.half_length = std::max(0.0f, 0.5f * axis.norm() - ms.radius);
  out.capsule.center = to_local.apply(midpoint(ms.tip0, ms.tip1));
  out.capsule.rotation = (to_local.rotation * rotation_between(kUp, axis)).normalized();

  const Vec3 table_line = ms.cm_other - ms.cm_origin;
  const float l2 = table_line.squaredNorm();
  out.inertia =
      out.mass * l2 * Vec3(in.r_trans * in.r_trans, in.r_long * in.r_long, in.r_sag * in.r_sag);
  out.inertia_rotation = (to_local.rotation * principal_frame(table_line)).normalized();
  return out;
}

}  // namespace

std::string_view segment_name(Segment segment) { return info(segment).name; }

std::optional<Segment> segment_from_name(std::string_view name) {
  for (int i = 0; i < kSegmentCount; ++i) {
    if (kSegments[static_cast<size_t>(i)].name == name) return segment_at(i);
  }
  return std::nullopt;
}

Segment mirror_segment(Segment segment) { return segment_at(info(segment).mirror); }

const std::array<Segment, kSegmentCount>& all_segments() {
  static constexpr std::array<Segment, kSegmentCount> segments =
      enum_values<Segment, kSegmentCount>();
  return segments;
}

float Capsule::volume() const {
  constexpr float pi = std::numbers::pi_v<float>;
  return pi * radius * radius * (2.0f * half_length) +
         (4.0f / 3.0f) * pi * radius * radius * radius;
}

Status BodyModelDef::validate() const {
  if (!std::isfinite(total_mass)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "body model def: total_mass is not finite (NaN or Inf)");
  }
  if (total_mass < kMinMass || total_mass > kMaxMass) {
    return make_error(
        ErrorCode::kInvalidArgument,
        "body model def: total_mass " + std::to_string(total_mass) + " kg is outside [5, 300] kg");
  }
  for (Segment s : all_segments()) {
    const float r = radii[static_cast<size_t>(index_of(s))];
    if (!(r >= 0.0f && r <= kMaxRadius)) {
      return make_error(ErrorCode::kInvalidArgument,
                        "body model def: radii[" + std::string(segment_name(s)) + "] is " +
                            std::to_string(r) + " m; it must be 0 (from the bone) or within (0, " +
                            std::to_string(kMaxRadius) + "] m");
    }
  }
  return Status::success();
}

Result<BodyModel> BodyModel::build(const Skeleton& canonical, const BodyModelDef& def) {
  if (Status s = def.validate(); !s) return s.error();
  if (Status s = check_canonical(canonical); !s) return s.error();
  BindGeometry g;
  local_to_model(canonical, bind_pose(canonical), g.joints);
  if (Status s = check_bones(g); !s) return s.error();

  BodyModel model;
  model.total_mass_ = def.total_mass;
  for (Segment s : all_segments()) {
    const size_t i = static_cast<size_t>(index_of(s));
    model.segments_[i] = make_segment(g, s, def.total_mass, def.radii[i]);
  }
  return model;
}

void segment_transforms(const BodyModel& model, std::span<const Transform> joint_model,
                        std::span<Transform> out_segment) {
  assert(joint_model.size() >= static_cast<size_t>(kRoleCount));
  assert(out_segment.size() >= static_cast<size_t>(kSegmentCount));
  for (size_t i = 0; i < static_cast<size_t>(kSegmentCount); ++i) {
    const BodySegment& s = model.segments()[i];
    const Transform& joint = joint_model[static_cast<size_t>(index_of(s.joint))];
    out_segment[i] = joint * Transform{s.capsule.rotation, s.capsule.center};
  }
}

void segment_centers_of_mass(const BodyModel& model, std::span<const Transform> joint_model,
                             std::span<Vec3> out) {
  assert(joint_model.size() >= static_cast<size_t>(kRoleCount));
  assert(out.size() >= static_cast<size_t>(kSegmentCount));
  for (size_t i = 0; i < static_cast<size_t>(kSegmentCount); ++i) {
    const BodySegment& s = model.segments()[i];
    out[i] = joint_model[static_cast<size_t>(index_of(s.joint))].apply(s.com);
  }
}

Vec3 center_of_mass(const BodyModel& model, std::span<const Transform> joint_model) {
  assert(joint_model.size() >= static_cast<size_t>(kRoleCount));
  Vec3 weighted = Vec3::Zero();
  for (const BodySegment& s : model.segments()) {
    weighted += s.mass * joint_model[static_cast<size_t>(index_of(s.joint))].apply(s.com);
  }
  return weighted / model.total_mass();
}

namespace {

// The motion trace: every segment's COM at every frame (frame-major), in the clip's (character)
// space, so the root translation is part of the motion. A loop's last frame repeats its first:
// it is dropped, and the differencing wraps around the seam instead.
std::vector<Vec3> com_trace(const BodyModel& model, const Skeleton& skeleton, const Clip& clip) {
  const int frames = clip.looping() ? clip.frame_count() - 1 : clip.frame_count();
  const size_t n = static_cast<size_t>(kSegmentCount);
  std::vector<Vec3> trace(static_cast<size_t>(frames) * n);
  Pose pose(kRoleCount);
  std::array<Transform, kRoleCount> joints;
  for (int f = 0; f < frames; ++f) {
    clip.frame_pose(f, pose);
    local_to_model(skeleton, pose, joints);
    segment_centers_of_mass(model, joints, std::span(trace).subspan(static_cast<size_t>(f) * n, n));
  }
  return trace;
}

// Σ_f |a_f · Δs_f| per segment, the work per unit mass. Central differences, in double so that
// the differences of nearby float positions lose nothing more: a = (p+ - 2p + p-) / dt²,
// Δs = (p+ - p-) / 2. Absolute values are summed because speeding a limb up and braking it both
// cost the character effort: negative work must not cancel positive work.
std::array<double, kSegmentCount> work_per_kg(std::span<const Vec3> trace, float frame_rate,
                                              bool looping) {
  const size_t n = static_cast<size_t>(kSegmentCount);
  const int frames = static_cast<int>(trace.size() / n);
  const double rate2 = static_cast<double>(frame_rate) * frame_rate;
  const int first = looping ? 0 : 1;
  const int last = looping ? frames - 1 : frames - 2;
  std::array<double, kSegmentCount> sum{};
  for (int f = first; f <= last; ++f) {
    const size_t prev = static_cast<size_t>((f - 1 + frames) % frames) * n;
    const size_t here = static_cast<size_t>(f) * n;
    const size_t next = static_cast<size_t>((f + 1) % frames) * n;
    for (size_t s = 0; s < n; ++s) {
      const Eigen::Vector3d p0 = trace[prev + s].cast<double>();
      const Eigen::Vector3d p1 = trace[here + s].cast<double>();
      const Eigen::Vector3d p2 = trace[next + s].cast<double>();
      const Eigen::Vector3d accel = (p2 - 2.0 * p1 + p0) * rate2;
      sum[s] += std::abs(accel.dot(0.5 * (p2 - p0)));
    }
  }
  return sum;
}

}  // namespace

std::array<float, kSegmentCount> clip_work(const BodyModel& model, const Skeleton& skeleton,
                                           const Clip& clip) {
  std::array<float, kSegmentCount> work{};
  const bool matches = skeleton.joint_count() == kRoleCount && clip.joint_count() == kRoleCount;
  assert(matches && "clip_work needs a clip of the canonical skeleton");
  if (!matches) {
    work.fill(std::numeric_limits<float>::quiet_NaN());
    return work;
  }
  const std::vector<Vec3> trace = com_trace(model, skeleton, clip);
  const auto per_kg = work_per_kg(trace, clip.frame_rate(), clip.looping());
  for (size_t s = 0; s < work.size(); ++s) {
    work[s] = static_cast<float>(static_cast<double>(model.segments()[s].mass) * per_kg[s]);
  }
  return work;
}

float capsule_lowest_point(const BodySegment& segment, const Transform& joint) {
  const Transform capsule = joint * Transform{segment.capsule.rotation, segment.capsule.center};
  const Vec3 half = capsule.rotation * Vec3(0.0f, segment.capsule.half_length, 0.0f);
  return std::min(capsule.translation.y() - half.y(), capsule.translation.y() + half.y()) -
         segment.capsule.radius;
}

}  // namespace flinch
