// SPDX-License-Identifier: MIT
#include "editor_tools/lib/author/motion_checks.h"

#include <algorithm>
#include <cassert>
#include <cstdio>
#include <map>
#include <tuple>

namespace flinch::tools {
namespace {

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

const char* side_name(int side) { return side == kLeftFoot ? "left" : "right"; }

}  // namespace

ClipReport measure_clip(const Skeleton& skeleton, const RawClip& clip, const Pose& stance) {
  ClipReport r;
  r.name = clip.name;
  r.frame_count = clip.frame_count();
  r.dt = 1.0f / clip.frame_rate;
  const std::vector<Pose> poses = clip_poses(clip, skeleton.joint_count());
  const size_t n = static_cast<size_t>(skeleton.joint_count());
  const SoleModel sole = sole_model_for(skeleton);
  // A library clip animates the canonical skeleton; a body model of anything else is a bug.
  auto body = BodyModel::build(skeleton);
  assert(body.ok());
  const ModelFrames frames = model_frames(skeleton, poses);
  const auto contacts = contact_flags(frames, sole);
  r.plants = detect_plants(contacts);
  r.slide = planted_slide(frames, r.plants);
  r.ground = lowest_sole(frames, sole);
  r.double_support = support_margin(*body, frames, contacts, sole);
  r.single_support = support_margin(*body, frames, contacts, sole, true);
  r.flight = flight(contacts, r.dt);
  r.rom = range_of_motion(poses);
  r.speed = peak_angular_speed(poses, r.dt);
  std::vector<Transform> rest(n);
  local_to_model(skeleton, stance, rest);
  if (!frames.empty()) {
    r.start_distance_m = max_joint_distance(frames.front(), rest);
    r.end_distance_m = max_joint_distance(frames.back(), rest);
  }
  if (clip.looping) r.seam = loop_seam(frames, r.dt);
  return r;
}

std::vector<std::string> acceptance_failures(const ClipReport& r, const RawClip& clip,
                                             const AcceptanceLimits& limits) {
  std::vector<std::string> out;
  const auto time = [&](int frame) {
    return static_cast<double>(static_cast<float>(frame) * r.dt);
  };
  if (r.slide.max_m > limits.max_slide_m) {
    out.push_back(std::string(side_name(r.slide.side)) +
                  fmt(" foot slides %.1f mm while planted (%.2f-%.2f s); limit %.0f mm",
                      1000.0 * static_cast<double>(r.slide.max_m), time(r.slide.first),
                      time(r.slide.last), 1000.0 * static_cast<double>(limits.max_slide_m)));
  }
  if (-r.ground.lowest_m > limits.max_penetration_m) {
    out.push_back(std::string(side_name(r.ground.side)) +
                  fmt(" sole is %.1f mm below the ground at %.2f s; limit %.0f mm",
                      -1000.0 * static_cast<double>(r.ground.lowest_m), time(r.ground.frame),
                      1000.0 * static_cast<double>(limits.max_penetration_m)));
  }
  if (r.double_support.frames_checked > 0 &&
      r.double_support.min_margin_m < -limits.support_growth_m) {
    out.push_back(
        fmt("centre of mass %.1f cm outside the feet at %.2f s (both planted); "
            "allowed %.0f cm",
            -100.0 * static_cast<double>(r.double_support.min_margin_m),
            time(r.double_support.frame), 100.0 * static_cast<double>(limits.support_growth_m)));
  }
  if (r.flight.longest_s > limits.max_flight_s) {
    out.push_back(fmt("both feet off the ground for %.2f s from %.2f s; limit %.2f s",
                      static_cast<double>(r.flight.longest_s), time(r.flight.first),
                      static_cast<double>(limits.max_flight_s)));
  }
  if (r.rom.worst_excess_deg > limits.rom_tolerance_deg) {
    out.push_back("range of motion: " + r.rom.what + fmt(" at %.2f s", time(r.rom.frame)));
  }
  if (r.speed.worst_ratio > 1.0f) {
    out.push_back(std::string(role_name(r.speed.role)) +
                  fmt(" turns at %.0f deg/s at %.2f s; limit %.0f deg/s",
                      static_cast<double>(r.speed.peak_deg_s), time(r.speed.frame),
                      static_cast<double>(speed_limit(r.speed.role))));
  }
  if (r.start_distance_m > limits.max_start_distance_m) {
    out.push_back(fmt("starts %.1f cm from the neutral stance; limit %.0f cm",
                      100.0 * static_cast<double>(r.start_distance_m),
                      100.0 * static_cast<double>(limits.max_start_distance_m)));
  }
  if (clip.tags.ends_at_stance && !clip.looping && r.end_distance_m > limits.max_end_distance_m) {
    out.push_back(fmt("is tagged ends_at_stance but ends %.1f cm from the stance; limit %.0f cm",
                      100.0 * static_cast<double>(r.end_distance_m),
                      100.0 * static_cast<double>(limits.max_end_distance_m)));
  }
  if (clip.tags.is_idle) {
    if (!clip.looping) out.push_back("the idle does not loop");
  } else {
    const double d = static_cast<double>(clip.duration());
    if (clip.duration() < limits.min_duration_s - 1e-4f ||
        clip.duration() > limits.max_duration_s + 1e-4f) {
      out.push_back(fmt("lasts %.2f s; clips last %.1f-%.1f s", d,
                        static_cast<double>(limits.min_duration_s),
                        static_cast<double>(limits.max_duration_s)));
    }
    if (clip.tags.apex_time < 0.0f || clip.tags.apex_time > clip.duration() + 1e-4f) {
      out.push_back(fmt("apex time %.2f s is not within the clip (0-%.2f s)",
                        static_cast<double>(clip.tags.apex_time), d));
    }
  }
  if (clip.looping) {
    const LoopSeam& s = r.seam;
    if (s.position_gap_m > limits.max_seam_gap_m) {
      out.push_back(fmt("loop seam: last frame is %.1f mm from the first",
                        1000.0 * static_cast<double>(s.position_gap_m)));
    }
    const float allowed = std::max(limits.seam_jump_factor * s.max_interior_jump_m_s, 1e-3f);
    if (s.velocity_jump_m_s > allowed) {
      out.push_back(fmt(
          "loop seam: velocity jumps %.3f m/s (the loop's largest frame-to-frame "
          "change elsewhere is %.3f m/s)",
          static_cast<double>(s.velocity_jump_m_s), static_cast<double>(s.max_interior_jump_m_s)));
    }
  }
  return out;
}

std::vector<std::string> near_duplicates(const Skeleton& skeleton, std::span<const RawClip> clips,
                                         const AcceptanceLimits& limits) {
  std::map<std::tuple<Region, Direction, Intensity>, std::vector<size_t>> cells;
  for (size_t i = 0; i < clips.size(); ++i) {
    const ClipTags& t = clips[i].tags;
    if (!t.is_idle) cells[{t.region, t.direction, t.intensity}].push_back(i);
  }
  std::vector<ModelFrames> frames(clips.size());
  for (const auto& [cell, members] : cells) {
    for (size_t i : members) {
      frames[i] = model_frames(skeleton, clip_poses(clips[i], skeleton.joint_count()));
    }
  }
  std::vector<std::string> out;
  for (const auto& [cell, members] : cells) {
    for (size_t a = 0; a < members.size(); ++a) {
      for (size_t b = a + 1; b < members.size(); ++b) {
        const float d = mean_joint_distance(frames[members[a]], frames[members[b]]);
        if (d < limits.min_duplicate_distance_m) {
          out.push_back(clips[members[a]].name + " and " + clips[members[b]].name +
                        fmt(" are near-duplicates: mean joint distance %.1f cm < %.0f cm",
                            100.0 * static_cast<double>(d),
                            100.0 * static_cast<double>(limits.min_duplicate_distance_m)));
        }
      }
    }
  }
  return out;
}

}  // namespace flinch::tools
