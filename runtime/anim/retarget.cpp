// SPDX-License-Identifier: MIT
#include "runtime/anim/retarget.h"

#include <algorithm>
#include <cassert>
#include <initializer_list>

#include "runtime/anim/skeleton.h"

namespace flinch {
namespace {

// Positions closer than this are one point: a bone direction needs a longer vector. [m]
constexpr float kDegenerateLength = 1e-4f;

size_t at(Role r) { return static_cast<size_t>(index_of(r)); }

bool is_left(Role r) {
  switch (r) {
    case Role::kClavicleL:
    case Role::kUpperArmL:
    case Role::kForearmL:
    case Role::kHandL:
    case Role::kThighL:
    case Role::kShinL:
    case Role::kFootL:
    case Role::kToeL:
      return true;
    default:
      return false;
  }
}

// Frame whose +X is `left` and whose +Y is `up` made orthogonal to it; +Z = X × Y is forward.
// The side-to-side axis is kept exact because hips and shoulders define it better than a spine
// that may lean.
Quat frame_from_left_up(const Vec3& left, const Vec3& up) {
  const Vec3 x = left.normalized();
  const Vec3 z = x.cross(up).normalized();
  const Vec3 y = z.cross(x);
  Eigen::Matrix3f m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return Quat(m).normalized();
}

// The first of `candidates` that is long enough and not parallel to `left`, or nullopt.
std::optional<Vec3> usable_up(const Vec3& left, std::initializer_list<Vec3> candidates) {
  for (const Vec3& c : candidates) {
    if (c.norm() > kDegenerateLength && left.normalized().cross(c).norm() > 1e-3f * c.norm()) {
      return c;
    }
  }
  return std::nullopt;
}

}  // namespace

Status SourceSkeleton::validate() const {
  const size_t n = names.size();
  if (Status arrays =
          check_joint_arrays(n, parents.size(), rest_global.size(), "source skeleton", "rest");
      !arrays) {
    return arrays;
  }
  for (size_t i = 0; i < n; ++i) {
    const std::string where = "source joint " + std::to_string(i) + " '" + names[i] + "'";
    if (parents[i] < -1 || parents[i] >= static_cast<int>(i)) {
      return make_error(
          ErrorCode::kInvalidArgument,
          where + ": parent " + std::to_string(parents[i]) + " must be -1 or an earlier joint");
    }
    if (Status rest = check_rest_transform(rest_global[i], where, "rest"); !rest) return rest;
  }
  return Status::success();
}

int RoleMap::mapped_count() const {
  return static_cast<int>(
      std::count_if(joints.begin(), joints.end(), [](int j) { return j >= 0; }));
}

std::vector<Role> RoleMap::missing() const {
  std::vector<Role> out;
  for (Role r : all_roles()) {
    if (joint(r) < 0) out.push_back(r);
  }
  return out;
}

Result<Retargeter> Retargeter::build(const SourceSkeleton& skeleton, const RoleMap& map) {
  if (Status s = skeleton.validate(); !s) return s.error();
  for (Role r : all_roles()) {
    const int j = map.joint(r);
    if (j < 0 || j >= skeleton.joint_count()) {
      return make_error(ErrorCode::kInvalidArgument, "role '" + std::string(role_name(r)) +
                                                         "' is not mapped to a joint of the " +
                                                         std::to_string(skeleton.joint_count()) +
                                                         "-joint source skeleton");
    }
  }
  Retargeter rt;
  rt.map_ = map;
  rt.parents_ = skeleton.parents;
  const size_t n = skeleton.names.size();
  rt.rest_local_.resize(n);
  for (size_t j = 0; j < n; ++j) {
    const int p = skeleton.parents[j];
    rt.rest_local_[j] =
        p < 0 ? skeleton.rest_global[j]
              : skeleton.rest_global[static_cast<size_t>(p)].inverse() * skeleton.rest_global[j];
  }
  // Roles are walked in role order, so a joint shared by several roles belongs to the first
  // (the chest before a clavicle mapped onto it).
  rt.joint_role_.assign(n, -1);
  for (Role r : all_roles()) {
    int& owner = rt.joint_role_[static_cast<size_t>(map.joint(r))];
    if (owner < 0) owner = index_of(r);
  }
  rt.pelvis_root_ = map.joint(Role::kPelvis);
  while (rt.parents_[static_cast<size_t>(rt.pelvis_root_)] >= 0) {
    rt.pelvis_root_ = rt.parents_[static_cast<size_t>(rt.pelvis_root_)];
  }

  std::vector<Vec3> p(kRoleCount);
  for (Role r : all_roles()) {
    p[at(r)] = skeleton.rest_global[static_cast<size_t>(map.joint(r))].translation;
  }
  if (Status s = rt.compute_rest_rotations(p); !s) return s.error();
  for (Role r : all_roles()) {
    const Quat& g = skeleton.rest_global[static_cast<size_t>(map.joint(r))].rotation;
    rt.rotation_offsets_[at(r)] = (g.conjugate() * rt.rest_rotations_[at(r)]).normalized();
  }
  const float lowest = std::min({p[at(Role::kFootL)].y(), p[at(Role::kFootR)].y(),
                                 p[at(Role::kToeL)].y(), p[at(Role::kToeR)].y()});
  rt.floor_height_ = lowest;
  rt.pelvis_height_ = p[at(Role::kPelvis)].y() - lowest;
  if (!(rt.pelvis_height_ > kDegenerateLength)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the rest pelvis is not above the feet (pelvis height " +
                          std::to_string(rt.pelvis_height_) +
                          " m): the skeleton's up axis is probably not +Y");
  }
  rt.compute_offsets(p);
  return rt;
}

Status Retargeter::compute_rest_rotations(const std::vector<Vec3>& p) {
  auto pos = [&p](Role r) -> const Vec3& { return p[at(r)]; };
  const Vec3 hips = pos(Role::kThighL) - pos(Role::kThighR);
  const Vec3 shoulders = pos(Role::kUpperArmL) - pos(Role::kUpperArmR);
  if (hips.norm() <= kDegenerateLength || shoulders.norm() <= kDegenerateLength) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the left and right thighs or upper arms coincide at rest: cannot tell left "
                      "from right");
  }
  // A zero-length pelvis -> spine bone (CMU's LowerBack sits on the hips) falls back to the next
  // joint up the chain, and likewise for the chest.
  const Vec3 pelvis = pos(Role::kPelvis);
  const auto pelvis_up = usable_up(hips, {pos(Role::kSpine) - pelvis, pos(Role::kChest) - pelvis,
                                          pos(Role::kNeck) - pelvis, pos(Role::kHead) - pelvis});
  const Vec3 chest = pos(Role::kChest);
  const auto chest_up = usable_up(shoulders, {pos(Role::kNeck) - chest, pos(Role::kHead) - chest});
  if (!pelvis_up || !chest_up) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the spine has no length at rest: cannot tell up from down");
  }
  auto& R = rest_rotations_;
  // Minimal rotation of a canonical bone axis onto the source bone, or the parent's frame when
  // the bone has no length.
  auto bone = [&](Role r, Role child, const Vec3& axis) {
    const Vec3 d = pos(child) - pos(r);
    const Quat parent = R[at(*role_parent(r))];
    R[at(r)] = d.norm() > kDegenerateLength ? rotation_between(axis, d) : parent;
  };
  auto inherit = [&](Role r) { R[at(r)] = R[at(*role_parent(r))]; };
  const Vec3 down = -kUp;
  R[at(Role::kPelvis)] = frame_from_left_up(hips, *pelvis_up);
  bone(Role::kSpine, Role::kChest, kUp);
  R[at(Role::kChest)] = frame_from_left_up(shoulders, *chest_up);
  bone(Role::kNeck, Role::kHead, kUp);
  inherit(Role::kHead);
  bone(Role::kClavicleL, Role::kUpperArmL, kAxisLeft);
  bone(Role::kUpperArmL, Role::kForearmL, kAxisLeft);
  bone(Role::kForearmL, Role::kHandL, kAxisLeft);
  inherit(Role::kHandL);
  bone(Role::kClavicleR, Role::kUpperArmR, -kAxisLeft);
  bone(Role::kUpperArmR, Role::kForearmR, -kAxisLeft);
  bone(Role::kForearmR, Role::kHandR, -kAxisLeft);
  inherit(Role::kHandR);
  bone(Role::kThighL, Role::kShinL, down);
  bone(Role::kShinL, Role::kFootL, down);
  inherit(Role::kFootL);
  inherit(Role::kToeL);
  bone(Role::kThighR, Role::kShinR, down);
  bone(Role::kShinR, Role::kFootR, down);
  inherit(Role::kFootR);
  inherit(Role::kToeR);
  return Status::success();
}

void Retargeter::compute_offsets(const std::vector<Vec3>& p) {
  for (Role r : all_roles()) {
    const auto parent = role_parent(r);
    if (!parent) continue;
    offsets_[at(r)] = rest_rotations_[at(*parent)].conjugate() * (p[at(r)] - p[at(*parent)]);
  }
  offsets_[at(Role::kPelvis)] = Vec3(0.0f, pelvis_height_, 0.0f);
  // Symmetrise: a left offset and the mirror (x -> -x) of its right twin are averaged, so that
  // mirror_clip maps the skeleton onto itself exactly.
  for (Role r : all_roles()) {
    if (!is_left(r)) continue;
    Vec3& l = offsets_[at(r)];
    Vec3& rr = offsets_[at(mirror_role(r))];
    const Vec3 avg = 0.5f * (l + Vec3(-rr.x(), rr.y(), rr.z()));
    l = avg;
    rr = Vec3(-avg.x(), avg.y(), avg.z());
  }
  for (Role r : {Role::kSpine, Role::kChest, Role::kNeck, Role::kHead}) offsets_[at(r)].x() = 0.0f;
}

void Retargeter::rest_model(std::span<Transform> out) const {
  assert(out.size() == parents_.size());
  for (size_t j = 0; j < parents_.size(); ++j) {
    const int p = parents_[j];
    out[j] = p < 0 ? rest_local_[j] : out[static_cast<size_t>(p)] * rest_local_[j];
  }
}

void Retargeter::retarget(std::span<const Transform> source, Pose& out) const {
  assert(source.size() == parents_.size() && out.joint_count() == kRoleCount);
  std::array<Quat, kRoleCount> global;
  for (Role r : all_roles()) {
    global[at(r)] = source[static_cast<size_t>(map_.joint(r))].rotation * rotation_offsets_[at(r)];
  }
  out.rotations[0] = global[0].normalized();
  for (int i = 1; i < kRoleCount; ++i) {
    const size_t parent = at(*role_parent(role_at(i)));
    const size_t ii = static_cast<size_t>(i);
    out.rotations[ii] = (global[parent].conjugate() * global[ii]).normalized();
  }
  out.root_translation = source[static_cast<size_t>(map_.joint(Role::kPelvis))].translation;
}

void Retargeter::to_source(const Pose& canonical, std::span<Transform> out,
                           std::span<const Transform> unmapped_local) const {
  assert(canonical.joint_count() == kRoleCount && out.size() == parents_.size());
  assert(unmapped_local.empty() || unmapped_local.size() == parents_.size());
  std::array<Quat, kRoleCount> global;
  global[0] = canonical.rotations[0];
  for (int i = 1; i < kRoleCount; ++i) {
    const size_t ii = static_cast<size_t>(i);
    global[ii] = global[at(*role_parent(role_at(i)))] * canonical.rotations[ii];
  }
  // Pass 1, parents first: model-space transforms, held in `out` itself so nothing is allocated.
  const size_t n = parents_.size();
  for (size_t j = 0; j < n; ++j) {
    const int p = parents_[j];
    const int role = joint_role_[j];
    Transform& g = out[j];
    const Quat& local_rotation =
        role < 0 && !unmapped_local.empty() ? unmapped_local[j].rotation : rest_local_[j].rotation;
    if (p < 0) {
      g = Transform{local_rotation, rest_local_[j].translation};
    } else {
      const Transform& gp = out[static_cast<size_t>(p)];
      g.rotation = gp.rotation * local_rotation;
      g.translation = gp.apply(rest_local_[j].translation);
    }
    if (role >= 0) {
      const size_t r = static_cast<size_t>(role);
      g.rotation = (global[r] * rotation_offsets_[r].conjugate()).normalized();
    }
  }
  const Vec3 shift =
      canonical.root_translation - out[static_cast<size_t>(map_.joint(Role::kPelvis))].translation;
  // Pass 2, children first, so each parent is still model-space when its children read it.
  for (size_t j = n; j-- > 0;) {
    const int p = parents_[j];
    if (p < 0) {
      if (static_cast<int>(j) == pelvis_root_) out[j].translation += shift;
      continue;
    }
    out[j].rotation =
        (out[static_cast<size_t>(p)].rotation.conjugate() * out[j].rotation).normalized();
    out[j].translation = rest_local_[j].translation;
  }
}

}  // namespace flinch
