// SPDX-License-Identifier: MIT
#include "editor_tools/lib/author/clip_author.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "editor_tools/lib/author/curve.h"
#include "runtime/anim/ik.h"
#include "runtime/anim/leg_ik.h"

namespace flinch::tools {
namespace {

constexpr float kDegToRad = std::numbers::pi_v<float> / 180.0f;
// A leg whose foot stays further than this from its target is an authoring error: the planted
// foot would visibly lift or slide. The IK itself stops 0.1 % (< 1 mm) short of a straight leg.
constexpr float kMaxReachError = 0.001f;
// A swing spends its first and last 15 % going up and coming down with no horizontal travel: the
// foot clears the floor before it moves and is placed, not slid, when it lands.
constexpr float kSwingLead = 0.15f;
// Keyed foot angles (pointing the toes in the air) blend in as the foot rises, fully at this
// height, so that a foot leaving or reaching the floor is level.
constexpr float kFootPoseHeight = 0.12f;

size_t at(Role r) { return static_cast<size_t>(index_of(r)); }

std::string seconds(float t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", static_cast<double>(t));
  return buf;
}

const char* foot_name(int side) { return side == kLeftFoot ? "left" : "right"; }

// Toe-out is an anatomical angle: +Y (toward +X) on the left foot, -Y on the right.
Quat foot_heading(int side, float toe_out_deg) {
  const float sign = side == kLeftFoot ? 1.0f : -1.0f;
  return Quat(Eigen::AngleAxisf(sign * toe_out_deg * kDegToRad, Vec3::UnitY()));
}

// Where a foot is at one instant.
struct FootState {
  Vec3 ankle_ground = Vec3::Zero();  // the ankle's ground point; y is the sole's height
  float toe_out = 0.0f;              // degrees
  float air = 0.0f;                  // 0 on the floor .. 1 high enough to take keyed angles
};

// Solves one leg for a foot state: the ankle over the foot's ground point at the sole's height,
// the foot level on the floor (or taking its keyed air pose as it rises). Returns the reach error.
float solve_leg(const Skeleton& skeleton, int side, const FootState& state, const Quat& air_pose,
                const SoleModel& sole, Pose& pose, std::vector<Transform>& model) {
  const Quat heading = foot_heading(side, state.toe_out);
  const Vec3 target = state.ankle_ground + Vec3(0.0f, sole.foot_height, 0.0f);
  const Quat foot_world = heading * Quat::Identity().slerp(state.air, air_pose);
  return flinch::solve_leg(skeleton, side, target, foot_world, heading, pose, model);
}

// ---- channels -----------------------------------------------------------------------------------

struct ClipTiming {
  float duration = 0.0f;
  bool loop = false;
  bool ends_at_stance = true;
};

// One channel's curve from the keys that set it. It starts from the stance (0) at time 0 unless
// a key at 0 says otherwise; a clip that ends at the stance returns to 0 at its end.
Curve channel_curve(std::vector<CurveKey> keys, const ClipTiming& timing) {
  if (keys.empty()) return Curve();
  if (keys.front().time > 0.0f) keys.insert(keys.begin(), CurveKey{0.0f, 0.0f, false});
  if (timing.loop) return Curve(std::move(keys), Curve::Ends::kPeriodic, timing.duration);
  if (timing.ends_at_stance && keys.back().time < timing.duration - 1e-6f) {
    keys.push_back(CurveKey{timing.duration, 0.0f, false});
  }
  return Curve(std::move(keys), Curve::Ends::kClamped);
}

// Joint-angle, pelvis-angle and pelvis-offset curves of a clip.
struct ChannelSet {
  std::array<std::array<Curve, kAngleChannelCount>, kRoleCount> joints;
  std::array<Curve, 3> pelvis_offset;

  JointAngles angles(Role role, float t) const {
    const auto& c = joints[at(role)];
    return JointAngles{c[0](t), c[1](t), c[2](t)};
  }
  Vec3 offset(float t) const {
    return Vec3(pelvis_offset[0](t), pelvis_offset[1](t), pelvis_offset[2](t));
  }
};

Status check_end_keys(const ClipSource& src, const ClipTiming& timing) {
  if (timing.loop || !timing.ends_at_stance || src.keys.empty()) return Status::success();
  const SourceKey& last = src.keys.back();
  if (last.time < timing.duration - 1e-6f) return Status::success();
  const std::string where = src.file + ": keys[" + std::to_string(src.keys.size() - 1) + "]";
  auto nonzero = [](const KeyedAngles& a) {
    return std::any_of(a.begin(), a.end(), [](const auto& v) { return v && *v != 0.0f; });
  };
  for (const auto& [role, angles] : last.joints) {
    if (nonzero(angles)) {
      return make_error(ErrorCode::kInvalidArgument,
                        where + ".joints." + std::string(role_name(role)) +
                            ": the clip ends_at_stance, so a key at its end must be 0");
    }
  }
  const bool offset = std::any_of(last.pelvis_offset.begin(), last.pelvis_offset.end(),
                                  [](const auto& v) { return v && *v != 0.0f; });
  if (nonzero(last.pelvis) || offset) {
    return make_error(ErrorCode::kInvalidArgument,
                      where + ".pelvis: the clip ends_at_stance, so a key at its end must be 0");
  }
  return Status::success();
}

ChannelSet build_channels(const ClipSource& src, const ClipTiming& timing) {
  std::array<std::array<std::vector<CurveKey>, kAngleChannelCount>, kRoleCount> joint_keys;
  std::array<std::vector<CurveKey>, 3> offset_keys;
  for (const SourceKey& key : src.keys) {
    for (const auto& [role, angles] : key.joints) {
      for (size_t c = 0; c < angles.size(); ++c) {
        if (angles[c]) joint_keys[at(role)][c].push_back({key.time, *angles[c], false});
      }
    }
    for (size_t c = 0; c < key.pelvis.size(); ++c) {
      if (key.pelvis[c]) joint_keys[at(Role::kPelvis)][c].push_back({key.time, *key.pelvis[c]});
    }
    for (size_t c = 0; c < 3; ++c) {
      if (key.pelvis_offset[c]) offset_keys[c].push_back({key.time, *key.pelvis_offset[c]});
    }
  }
  ChannelSet set;
  for (size_t r = 0; r < joint_keys.size(); ++r) {
    for (size_t c = 0; c < kAngleChannelCount; ++c) {
      set.joints[r][c] = channel_curve(std::move(joint_keys[r][c]), timing);
    }
  }
  for (size_t c = 0; c < 3; ++c) set.pelvis_offset[c] = channel_curve(offset_keys[c], timing);
  return set;
}

// ---- feet ---------------------------------------------------------------------------------------

struct FootEvent {
  float time = 0.0f;
  bool contact = true;
  float x = 0.0f, z = 0.0f, yaw = 0.0f;  // spot offset from the stance spot (m, m, degrees)
  float height = 0.0f;                   // sole above the floor
  float arc = 0.0f;                      // clearance of the swing that ends here
};

// A foot's plant/step/raise schedule: a list of events, horizontal motion only on the way to a
// landing, height as a curve through the events plus the swing arc of a step.
class FootTrack {
 public:
  static Result<FootTrack> build(const ClipSource& src, const ClipTiming& timing, int side);
  // Spot offset (x, height, z) from the stance spot, toe-out offset and air weight.
  void at(float t, Vec3& offset, float& yaw, float& air) const;

 private:
  std::vector<FootEvent> events_;
  Curve height_;
};

Result<FootTrack> FootTrack::build(const ClipSource& src, const ClipTiming& timing, int side) {
  FootTrack track;
  std::vector<FootEvent>& ev = track.events_;
  ev.push_back(FootEvent{});
  FootEvent spot;  // the last spot the foot stood on
  for (size_t i = 0; i < src.keys.size(); ++i) {
    const auto& fk = src.keys[i].feet[static_cast<size_t>(side)];
    if (!fk) continue;
    const float t = src.keys[i].time;
    const std::string where =
        src.file + ": keys[" + std::to_string(i) + "].feet." + foot_name(side);
    if (t <= 0.0f) {
      if (fk->kind != FootKeyKind::kPlanted) {
        return make_error(ErrorCode::kInvalidArgument,
                          where + ": a clip starts with both feet planted at the stance");
      }
      continue;
    }
    FootEvent e = spot;
    e.time = t;
    e.arc = 0.0f;
    if (fk->kind == FootKeyKind::kStep) {
      e.x = fk->step_x;
      e.z = fk->step_z;
      e.yaw = fk->yaw;
      e.arc = ev.back().contact ? fk->lift : 0.0f;
      spot = e;
    } else if (fk->kind == FootKeyKind::kRaise) {
      e.contact = false;
      e.height = fk->lift;
    }
    ev.push_back(e);
  }
  if (!ev.back().contact) {
    if (ev.back().time >= timing.duration - 1e-6f) {
      return make_error(ErrorCode::kInvalidArgument,
                        src.file + ": feet." + foot_name(side) +
                            ": the clip ends with the foot in the air; plant it before the end");
    }
    FootEvent land = spot;
    land.time = timing.duration;
    land.arc = 0.0f;
    ev.push_back(land);
  }
  const float away = std::hypot(spot.x, spot.z);
  if (timing.ends_at_stance && !timing.loop && (away > 1e-6f || std::abs(spot.yaw) > 1e-6f)) {
    return make_error(ErrorCode::kInvalidArgument,
                      src.file + ": feet." + foot_name(side) +
                          ": the clip is tagged ends_at_stance but this foot ends away from its "
                          "stance spot; step it back (\"step_to\": [0, 0]) or set "
                          "ends_at_stance to false");
  }
  std::vector<CurveKey> heights;
  for (const FootEvent& e : ev) heights.push_back({e.time, e.height, e.contact});
  track.height_ = Curve(std::move(heights), Curve::Ends::kClamped);
  return track;
}

void FootTrack::at(float t, Vec3& offset, float& yaw, float& air) const {
  size_t i = 0;
  while (i + 1 < events_.size() && events_[i + 1].time <= t) ++i;
  const FootEvent& a = events_[i];
  float x = a.x, z = a.z, y = a.yaw, h = height_(t);
  if (i + 1 < events_.size()) {
    const FootEvent& b = events_[i + 1];
    const float u = (t - a.time) / (b.time - a.time);
    const float lead = a.contact ? kSwingLead : 0.0f;
    const float p = smoothstep01((u - lead) / (1.0f - lead - kSwingLead));
    x = a.x + p * (b.x - a.x);
    z = a.z + p * (b.z - a.z);
    y = a.yaw + p * (b.yaw - a.yaw);
    // 16 u^2 (1 - u)^2: peak 1 at mid-swing, zero height and zero vertical speed at both ends.
    const float bump = 16.0f * u * u * (1.0f - u) * (1.0f - u);
    if (a.contact && b.contact) h += b.arc * bump;
  }
  offset = Vec3(x, h, z);
  yaw = y;
  air = smoothstep01(h / kFootPoseHeight);
}

// ---- frames -------------------------------------------------------------------------------------

struct Authoring {
  const ClipSource& src;
  const Stance& stance;
  const Skeleton& skeleton;
  ClipTiming timing;
  ChannelSet channels;
  std::array<FootTrack, kFootCount> feet;
};

Status pose_at(const Authoring& a, float t, Pose& pose, std::vector<Transform>& model) {
  const Stance& s = a.stance;
  pose.root_translation = s.pelvis_position + a.channels.offset(t);
  pose.rotations[0] =
      (s.pelvis_rotation * rotation_from_angles(Role::kPelvis, a.channels.angles(Role::kPelvis, t)))
          .normalized();
  for (Role role : all_roles()) {
    if (role == Role::kPelvis || is_ik_driven(role)) continue;
    pose.rotations[at(role)] =
        (s.local[at(role)] * rotation_from_angles(role, a.channels.angles(role, t))).normalized();
  }
  local_to_model(a.skeleton, pose, model);
  for (int side = 0; side < kFootCount; ++side) {
    Vec3 offset;
    FootState state;
    float yaw = 0.0f;
    a.feet[static_cast<size_t>(side)].at(t, offset, yaw, state.air);
    state.ankle_ground = s.foot_spot[static_cast<size_t>(side)] + offset;
    state.toe_out = s.foot_yaw[static_cast<size_t>(side)] + yaw;
    const Quat air_pose =
        rotation_from_angles(leg_roles(side).foot, a.channels.angles(leg_roles(side).foot, t));
    const float error = solve_leg(a.skeleton, side, state, air_pose, s.sole, pose, model);
    if (error > kMaxReachError) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    ": at %s the %s leg misses its foot target by %.1f mm (too far to reach); "
                    "lower the pelvis or bring the foot closer around then",
                    seconds(t).c_str(), foot_name(side), 1000.0 * static_cast<double>(error));
      return make_error(ErrorCode::kInvalidArgument, a.src.file + buf);
    }
  }
  return Status::success();
}

void append_frame(const Pose& pose, RawClip& clip) {
  clip.root_translations.push_back(pose.root_translation);
  clip.rotations.insert(clip.rotations.end(), pose.rotations.begin(), pose.rotations.end());
}

// ---- stance -------------------------------------------------------------------------------------

float mean_knee_flex(const Pose& pose) {
  const float l = angles_from_rotation(Role::kShinL, pose.rotations[at(Role::kShinL)]).flex;
  const float r = angles_from_rotation(Role::kShinR, pose.rotations[at(Role::kShinR)]).flex;
  return 0.5f * (l + r);
}

void stance_pose(const Skeleton& skeleton, Stance& s, float height, Pose& pose,
                 std::vector<Transform>& model) {
  s.pelvis_position = Vec3(0.0f, height, 0.0f);
  pose.root_translation = s.pelvis_position;
  pose.rotations[0] = s.pelvis_rotation;
  for (Role role : all_roles()) {
    if (role != Role::kPelvis && !is_ik_driven(role)) pose.rotations[at(role)] = s.local[at(role)];
  }
  local_to_model(skeleton, pose, model);
  for (int side = 0; side < kFootCount; ++side) {
    FootState state;
    state.ankle_ground = s.foot_spot[static_cast<size_t>(side)];
    state.toe_out = s.foot_yaw[static_cast<size_t>(side)];
    solve_leg(skeleton, side, state, Quat::Identity(), s.sole, pose, model);
  }
}

}  // namespace

Skeleton authoring_skeleton() {
  return make_canonical_skeleton(default_canonical_offsets(kAuthorHeight)).value();
}

Result<Stance> resolve_stance(const StanceSource& source, const Skeleton& skeleton) {
  if (!skeleton.is_canonical()) {
    return make_error(ErrorCode::kInvalidArgument, source.file + ": needs the canonical skeleton");
  }
  Stance s;
  s.sole = sole_model_for(skeleton);
  s.pelvis_rotation = rotation_from_angles(Role::kPelvis, JointAngles{source.pelvis_flex, 0, 0});
  for (Role role : all_roles()) {
    s.local[at(role)] = rotation_from_angles(role, source.joints[at(role)]);
  }
  const float half = 0.5f * source.foot_width;
  s.foot_spot = {Vec3(half, 0.0f, source.foot_forward), Vec3(-half, 0.0f, source.foot_forward)};
  s.foot_yaw = {source.toe_out, source.toe_out};
  // The knee bend falls as the pelvis rises; bisect for the height that gives knee_flex.
  Pose pose(skeleton.joint_count());
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  float lo = s.sole.foot_height + 0.2f;
  float hi = skeleton.bind_local(0).translation.y() + 0.2f;
  for (int i = 0; i < 60; ++i) {
    const float mid = 0.5f * (lo + hi);
    stance_pose(skeleton, s, mid, pose, model);
    (mean_knee_flex(pose) > source.knee_flex ? lo : hi) = mid;
  }
  stance_pose(skeleton, s, lo, pose, model);
  const float knee = mean_knee_flex(pose);
  if (std::abs(knee - source.knee_flex) > 0.5f) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  ": pelvis.knee_flex: no pelvis height bends the knees %.1f degrees with these "
                  "feet (closest %.1f)",
                  static_cast<double>(source.knee_flex), static_cast<double>(knee));
    return make_error(ErrorCode::kInvalidArgument, source.file + buf);
  }
  s.pose = std::move(pose);
  return s;
}

Result<RawClip> author_clip(const ClipSource& source, const Stance& stance,
                            const Skeleton& skeleton) {
  ClipTiming timing{source.duration, source.loop, source.tags.ends_at_stance};
  if (Status st = check_end_keys(source, timing); !st) return st.error();
  Authoring a{source, stance, skeleton, timing, build_channels(source, timing), {}};
  for (int side = 0; side < kFootCount; ++side) {
    auto track = FootTrack::build(source, timing, side);
    if (!track.ok()) return track.error();
    a.feet[static_cast<size_t>(side)] = std::move(track).value();
  }
  RawClip clip;
  clip.name = source.name;
  clip.frame_rate = kAuthorFrameRate;
  clip.looping = source.loop;
  clip.tags = source.tags;
  const int frames = static_cast<int>(std::lround(source.duration * kAuthorFrameRate)) + 1;
  Pose pose(skeleton.joint_count());
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  for (int f = 0; f < frames; ++f) {
    // A loop's last frame is its first, exactly.
    const int sample = source.loop && f == frames - 1 ? 0 : f;
    const float t = static_cast<float>(sample) / kAuthorFrameRate;
    if (Status st = pose_at(a, t, pose, model); !st) return st.error();
    append_frame(pose, clip);
  }
  if (Status st = clip.validate(skeleton.joint_count()); !st) {
    return make_error(st.error().code, source.file + ": " + st.error().message);
  }
  return clip;
}

Result<LibrarySources> load_library_sources(const std::filesystem::path& folder,
                                            const std::string& clips) {
  LibrarySources sources;
  auto stance = load_stance_source(folder / "stance.json", (folder / "stance.json").string());
  if (!stance.ok()) return stance.error();
  sources.stance = std::move(stance).value();
  auto idle = load_clip_source(folder / "idle.json", (folder / "idle.json").string(), true);
  if (!idle.ok()) return idle.error();
  sources.idle = std::move(idle).value();
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder / clips, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") {
      files.push_back(entry.path());
    }
  }
  if (ec) {
    return make_error(ErrorCode::kNotFound,
                      (folder / clips).string() + ": cannot list the clips: " + ec.message());
  }
  std::sort(files.begin(), files.end(), [](const auto& x, const auto& y) {
    return x.filename().string() < y.filename().string();
  });
  for (const auto& file : files) {
    auto clip = load_clip_source(file, file.string());
    if (!clip.ok()) return clip.error();
    sources.clips.push_back(std::move(clip).value());
  }
  return sources;
}

Result<AuthoredLibrary> build_library(const LibrarySources& sources,
                                      const LibraryBuildOptions& options) {
  const Skeleton skeleton = authoring_skeleton();
  auto stance = resolve_stance(sources.stance, skeleton);
  if (!stance.ok()) return stance.error();
  AuthoredLibrary out;
  out.library.skeleton = skeleton.to_raw();
  auto idle = author_clip(sources.idle, *stance, skeleton);
  if (!idle.ok()) return idle.error();
  out.library.clips.push_back(std::move(idle).value());
  out.clip_files.push_back(sources.idle.file);
  for (const ClipSource& src : sources.clips) {
    auto clip = author_clip(src, *stance, skeleton);
    if (!clip.ok()) return clip.error();
    out.library.clips.push_back(std::move(clip).value());
    out.clip_files.push_back(src.file);
    if (options.mirror && src.mirror) {
      out.library.clips.push_back(mirror_clip(out.library.clips.back()));
      out.clip_files.push_back(src.file + " (mirrored)");
    }
  }
  if (Status st = out.library.validate(); !st) return st.error();
  out.stance = std::move(stance).value();
  return out;
}

Result<AuthoredLibrary> author_library(const std::filesystem::path& folder,
                                       const LibraryBuildOptions& options) {
  auto sources = load_library_sources(folder, options.clips);
  if (!sources.ok()) return sources.error();
  return build_library(*sources, options);
}

}  // namespace flinch::tools
