// SPDX-License-Identifier: MIT
#include "runtime/body/sized_body.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "runtime/anim/humanoid.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/retarget.h"
#include "runtime/anim/skeleton.h"

namespace flinch {
namespace {

size_t at(Role r) { return static_cast<size_t>(index_of(r)); }

std::vector<Transform> rest_model(const Skeleton& skeleton) {
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  local_to_model(skeleton, bind_pose(skeleton), model);
  return model;
}

float lowest_foot_joint(const std::vector<Transform>& model) {
  return std::min({model[at(Role::kFootL)].translation.y(), model[at(Role::kFootR)].translation.y(),
                   model[at(Role::kToeL)].translation.y(), model[at(Role::kToeR)].translation.y()});
}

// The lowest point of the foot capsules in the rest pose: where the soles are.
float sole_height(const BodyModel& body, const std::vector<Transform>& model) {
  std::vector<Transform> segments(kSegmentCount);
  segment_transforms(body, model, segments);
  float lowest = INFINITY;
  for (Segment s : {Segment::kFootL, Segment::kFootR}) {
    const Capsule& c = body.segment(s).capsule;
    const Transform& t = segments[static_cast<size_t>(index_of(s))];
    const float axis_y = std::abs((t.rotation * Vec3::UnitY()).y());
    lowest = std::min(lowest, t.translation.y() - axis_y * c.half_length - c.radius);
  }
  return lowest;
}

}  // namespace

Result<Library> library_on(const Library& library, const Skeleton& skeleton, float root_scale,
                           std::pmr::memory_resource* memory) {
  RawLibrary raw = library.to_raw();
  raw.skeleton = skeleton.to_raw();
  for (RawClip& clip : raw.clips) {
    for (Vec3& root : clip.root_translations) root *= root_scale;
  }
  return Library::build(raw, memory);
}

float head_rest_height(const Skeleton& skeleton) {
  return rest_model(skeleton)[at(Role::kHead)].translation.y();
}

float pelvis_rest_height(const Skeleton& skeleton) {
  return rest_model(skeleton)[at(Role::kPelvis)].translation.y();
}

std::vector<Vec3> role_offsets_of(const Skeleton& skeleton) {
  std::vector<Vec3> offsets(kRoleCount);
  for (Role r : all_roles()) offsets[at(r)] = skeleton.bind_local(index_of(r)).translation;
  offsets[at(Role::kPelvis)].y() -= lowest_foot_joint(rest_model(skeleton));
  return offsets;
}

float rest_ground_offset(const Skeleton& canonical, const BodyModel& body,
                         const Retargeter& retargeter) {
  std::vector<Transform> host(static_cast<size_t>(retargeter.source_joint_count()));
  retargeter.rest_model(host);
  Pose pose(kRoleCount);
  retargeter.retarget(host, pose);
  std::vector<Transform> model(static_cast<size_t>(kRoleCount));
  local_to_model(canonical, pose, model);
  const float offset = -sole_height(body, model);
  // A skinned model's bind pose stands on its floor; a mocap skeleton's has its root at the
  // origin, its animation standing on the floor: then its lowest foot joint is taken to touch it.
  const float floor = retargeter.rest_floor_height();
  const bool stands_on_floor = std::abs(floor) <= kFloorTolerance * retargeter.pelvis_rest_height();
  return stands_on_floor ? offset : offset + floor;
}

std::vector<Vec3> offsets_through_retargeter(const Skeleton& skeleton) {
  SourceSkeleton source;
  RoleMap map;
  source.rest_global = rest_model(skeleton);
  for (Role r : all_roles()) {
    source.names.emplace_back(role_name(r));
    source.parents.push_back(skeleton.parent(index_of(r)));
    map.joint(r) = index_of(r);
  }
  Result<Retargeter> retargeter = Retargeter::build(source, map);
  if (!retargeter.ok()) return role_offsets_of(skeleton);  // a skeleton with no side-to-side axis
  return {retargeter->canonical_offsets().begin(), retargeter->canonical_offsets().end()};
}

Result<SizedBody> size_body(const Library& library, std::span<const Vec3> role_offsets,
                            const SizedBodyDef& def, std::pmr::memory_resource* memory) {
  if (role_offsets.size() != static_cast<size_t>(kRoleCount)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "sized body: " + std::to_string(role_offsets.size()) +
                          " role offsets; it needs one per role (" + std::to_string(kRoleCount) +
                          ")");
  }
  for (Role r : all_roles()) {
    if (!role_offsets[at(r)].allFinite()) {
      return make_error(
          ErrorCode::kInvalidArgument,
          "sized body: the offset of role '" + std::string(role_name(r)) + "' is not finite");
    }
  }
  const float library_head = head_rest_height(library.skeleton());
  const float library_pelvis = pelvis_rest_height(library.skeleton());

  // Stood with its lowest foot joint on the ground first, to find where the soles come.
  std::vector<Vec3> offsets(role_offsets.begin(), role_offsets.end());
  Result<Skeleton> trial = make_canonical_skeleton(offsets, memory);
  if (!trial.ok()) return trial.error();
  Result<BodyModel> trial_body = BodyModel::build(*trial);
  if (!trial_body.ok()) {
    return make_error(trial_body.error().code,
                      "the character's skeleton makes no body: " + trial_body.error().message);
  }
  const float lift = -sole_height(*trial_body, rest_model(*trial));
  offsets[at(Role::kPelvis)].y() += lift;

  Result<Skeleton> skeleton = make_canonical_skeleton(offsets, memory);
  if (!skeleton.ok()) return skeleton.error();
  const float size_scale = head_rest_height(*skeleton) / library_head;
  const float root_scale = pelvis_rest_height(*skeleton) / library_pelvis;
  if (!(size_scale > 0.0f) || !(root_scale > 0.0f)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the character's skeleton has its head or pelvis below its feet");
  }
  // Lengths follow the character's bones, thickness its size: radii from a rig's own joint
  // spacing would make a thin trunk of a rig with many short spine links.
  Result<BodyModel> library_body = BodyModel::build(library.skeleton());
  if (!library_body.ok()) return library_body.error();
  BodyModelDef body_def;
  body_def.total_mass = std::clamp(def.library_mass * size_scale * size_scale * size_scale,
                                   BodyModelDef::kMinMass, BodyModelDef::kMaxMass);
  for (Segment s : all_segments()) {
    body_def.radii[static_cast<size_t>(index_of(s))] =
        std::min(library_body->segment(s).capsule.radius * size_scale, BodyModelDef::kMaxRadius);
  }
  Result<BodyModel> body = BodyModel::build(*skeleton, body_def);
  if (!body.ok()) {
    return make_error(body.error().code,
                      "the character's skeleton makes no body: " + body.error().message);
  }
  Result<Library> clips = library_on(library, *skeleton, root_scale, memory);
  if (!clips.ok()) return clips.error();
  SizedBody sized(std::move(clips).value(), std::move(body).value());
  sized.size_scale = size_scale;
  sized.root_scale = root_scale;
  sized.floor_lift = lift;
  return sized;
}

namespace {

bool same_offsets(std::span<const Vec3> a, std::span<const Vec3> b, float tolerance) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!((a[i] - b[i]).cwiseAbs().maxCoeff() <= tolerance)) return false;
  }
  return true;
}

std::vector<Vec3> scaled(std::vector<Vec3> offsets, float scale) {
  for (Vec3& offset : offsets) offset *= scale;
  return offsets;
}

}  // namespace

Result<std::optional<SizedBody>> size_body_for_host(const Library& library,
                                                    std::span<const Vec3> host_offsets,
                                                    std::span<const Vec3> library_host_offsets,
                                                    std::string* refused_proportions,
                                                    std::pmr::memory_resource* memory) {
  if (host_offsets.size() != static_cast<size_t>(kRoleCount) ||
      library_host_offsets.size() != static_cast<size_t>(kRoleCount)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "sized body: the host's and the library's offsets need one per role (" +
                          std::to_string(kRoleCount) + ")");
  }
  const float scale =
      host_offsets[at(Role::kPelvis)].y() / library_host_offsets[at(Role::kPelvis)].y();
  if (!std::isfinite(scale) || !(scale > 0.0f)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "sized body: the host's pelvis is not above its feet");
  }
  const std::vector<Vec3> own(library_host_offsets.begin(), library_host_offsets.end());
  const bool own_proportions = same_offsets(host_offsets, scaled(own, scale),
                                            kOwnProportionsTolerance * std::max(scale, 1.0f));
  if (own_proportions && std::abs(scale - 1.0f) <= kOwnProportionsTolerance) {
    return std::optional<SizedBody>();
  }
  const std::vector<Vec3> library_scaled = scaled(role_offsets_of(library.skeleton()), scale);
  Result<SizedBody> sized = own_proportions ? size_body(library, library_scaled, {}, memory)
                                            : size_body(library, host_offsets, {}, memory);
  const bool refused = !sized.ok() && !own_proportions;
  if (refused) {
    if (refused_proportions != nullptr) *refused_proportions = sized.error().message;
    sized = size_body(library, library_scaled, {}, memory);
  }
  if (!sized.ok()) return sized.error();
  sized->library_proportions = own_proportions || refused;
  return std::optional<SizedBody>(std::move(sized).value());
}

}  // namespace flinch
