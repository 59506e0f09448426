// SPDX-License-Identifier: MIT
#include "runtime/anim/range_of_motion.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

namespace flinch {
namespace {

constexpr float kRadToDeg = 180.0f / 3.14159265358979f;

size_t at(Role r) { return static_cast<size_t>(index_of(r)); }

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

// ---- range of motion --------------------------------------------------------------------------
//
// Limits in anatomical_angles() terms (degrees; flex / twist / side, see joint_angles.h).
// Sources: American Academy of Orthopaedic Surgeons (1965), "Joint Motion: Method of Measuring and
// Recording" (the AAOS normal values, as reprinted by Greene & Heckman 1994, "The Clinical
// Measurement of Joint Motion"), checked against the healthy-adult means of Soucie et al. (2011),
// "Range of motion measurements: reference values and a database for comparison studies",
// Haemophilia 17:500-507:
//   shoulder flexion 180, extension 60, abduction 180, horizontal adduction past the front 45,
//   internal rotation 70, external rotation 90; elbow flexion 150 (Soucie: up to ~5 degrees of
//   hyperextension); forearm pronation 80, supination 80; wrist flexion 80, extension 70, radial
//   deviation 20, ulnar deviation 30; hip flexion 120, extension 30, abduction 45, adduction 30,
//   internal and external rotation 45; knee flexion 135; ankle plantarflexion 50, inversion 35,
//   eversion 15; first toe (MTP) extension 70, flexion 45; cervical spine flexion 45, extension
//   45, lateral bending 45, rotation 60; thoracolumbar spine flexion 80, extension 25, lateral
//   bending 35, rotation 45.
// Departures, each deliberate:
//   - Ankle dorsiflexion 40, not AAOS's 20: AAOS measures it non-weight-bearing; a loaded,
//     crouching shank reaches ~40 (weight-bearing lunge, Bennell et al. 1998, Aust. J.
//     Physiother. 44:175-180), and every duck loads it so.
//   - Per-joint spine and neck limits split the regional totals the way White & Panjabi (1990),
//     "Clinical Biomechanics of the Spine", distribute them: the lumbar segment (our spine joint)
//     does most flexion-extension and little axial rotation, the thoracic (chest) most of the
//     rotation; occiput-C1-C2 (head) most of the neck's rotation. Each joint may take a bit more
//     than its share, and the regional totals are checked on top (kRegions).
//   - The clavicle (sternoclavicular joint): elevation 40, depression 10, protraction and
//     retraction 25, axial rotation 30 (Neumann 2010, "Kinesiology of the Musculoskeletal
//     System", 2nd ed., ch. 5).
//   - Degrees of freedom a joint barely has (elbow and knee side, wrist twist) get a few degrees of
//     tolerance instead of zero, so that IK round-off is not a violation.
struct RomRow {
  Role role;
  RomLimits limits;
};
constexpr RomRow kRomTable[] = {
    //                  flex           twist          side
    {Role::kSpine, {-20.0f, 55.0f, -15.0f, 15.0f, -25.0f, 25.0f}},
    {Role::kChest, {-20.0f, 40.0f, -35.0f, 35.0f, -20.0f, 20.0f}},
    {Role::kNeck, {-35.0f, 35.0f, -30.0f, 30.0f, -35.0f, 35.0f}},
    {Role::kHead, {-25.0f, 25.0f, -45.0f, 45.0f, -15.0f, 15.0f}},
    {Role::kClavicleL, {-25.0f, 25.0f, -30.0f, 30.0f, -10.0f, 40.0f}},
    {Role::kUpperArmL, {-60.0f, 180.0f, -70.0f, 90.0f, -45.0f, 180.0f}},
    {Role::kForearmL, {-5.0f, 150.0f, -80.0f, 80.0f, -10.0f, 10.0f}},
    {Role::kHandL, {-70.0f, 80.0f, -10.0f, 10.0f, -30.0f, 20.0f}},
    {Role::kThighL, {-30.0f, 120.0f, -45.0f, 45.0f, -30.0f, 45.0f}},
    {Role::kShinL, {-5.0f, 135.0f, -30.0f, 30.0f, -5.0f, 5.0f}},
    {Role::kFootL, {-50.0f, 40.0f, -25.0f, 25.0f, -15.0f, 35.0f}},
    {Role::kToeL, {-70.0f, 45.0f, -15.0f, 15.0f, -15.0f, 15.0f}},
};
constexpr RomLimits kNoLimits{-360.0f, 360.0f, -360.0f, 360.0f, -360.0f, 360.0f};

// Regional totals (AAOS): the sum of the two joints' angles per channel.
struct RomRegion {
  const char* name;
  Role a, b;
  RomLimits limits;
};
constexpr RomRegion kRegions[] = {
    {"cervical spine (neck + head)",
     Role::kNeck,
     Role::kHead,
     {-45.0f, 45.0f, -60.0f, 60.0f, -45.0f, 45.0f}},
    {"thoracolumbar spine (spine + chest)",
     Role::kSpine,
     Role::kChest,
     {-25.0f, 80.0f, -45.0f, 45.0f, -35.0f, 35.0f}},
};

void limits_of(const RomLimits& l, AngleChannel c, float& lo, float& hi) {
  switch (c) {
    case AngleChannel::kFlex:
      lo = l.flex_min, hi = l.flex_max;
      break;
    case AngleChannel::kTwist:
      lo = l.twist_min, hi = l.twist_max;
      break;
    default:
      lo = l.side_min, hi = l.side_max;
      break;
  }
}

void check_angles(const char* name, const RomLimits& limits, const JointAngles& a, int frame,
                  RomMeasure& worst) {
  for (int ci = 0; ci < kAngleChannelCount; ++ci) {
    const AngleChannel c = static_cast<AngleChannel>(ci);
    float lo = 0.0f, hi = 0.0f;
    limits_of(limits, c, lo, hi);
    const float v = a[c];
    const float excess = std::max(lo - v, v - hi);
    if (excess > worst.worst_excess_deg) {
      worst.worst_excess_deg = excess;
      worst.frame = frame;
      worst.what = std::string(name) + " " + std::string(to_string(c)) +
                   fmt(" %.1f outside [%.0f, %.0f]", static_cast<double>(v),
                       static_cast<double>(lo), static_cast<double>(hi));
    }
  }
}

// ---- angular speed limits --------------------------------------------------------------------
//
// Fast voluntary limb movements peak at roughly 700-1000 deg/s: the speed of the fastest
// voluntary movements grows with their amplitude (Freund & Büdingen 1978, Exp. Brain Res.
// 31:1-12), and large, fast elbow and knee movements reach the high hundreds of deg/s. Ballistic
// sport (a pitcher's shoulder internal rotation, ~7000 deg/s, Fleisig et al. 1995, Am. J. Sports
// Med. 23:233-239) is far above, but a protective flinch is not a throw; 1000 deg/s keeps limbs
// inside voluntary speeds. Large, fast head turns peak around 400-600 deg/s (the head-movement
// main sequence of Zangemeister, Lehman & Stark 1981, Biol. Cybern. 41:19-32): 600 deg/s. The
// trunk and shoulder girdle move heavier segments and are slower still: 400 deg/s, twice the
// fastest trunk velocities of lifting tasks (Marras & Wongsam 1986, Arch. Phys. Med. Rehabil.
// 67:213-217) to leave room for a startled dodge.
float speed_limit_for(Role role) {
  switch (role) {
    case Role::kPelvis:
    case Role::kSpine:
    case Role::kChest:
    case Role::kClavicleL:
    case Role::kClavicleR:
      return 400.0f;
    case Role::kNeck:
    case Role::kHead:
      return 600.0f;
    default:
      return 1000.0f;
  }
}

}  // namespace

const RomLimits& rom_limits(Role role) {
  // Limits are anatomical, so the right side shares the left side's row.
  const std::string_view name = role_name(role);
  const bool right = name.size() > 2 && name.substr(name.size() - 2) == "_r";
  const Role left = right ? mirror_role(role) : role;
  for (const RomRow& row : kRomTable) {
    if (row.role == left) return row.limits;
  }
  return kNoLimits;
}

RomMeasure range_of_motion(std::span<const Pose> poses) {
  RomMeasure worst;
  for (size_t f = 0; f < poses.size(); ++f) {
    std::array<JointAngles, kRoleCount> angles{};
    for (Role role : all_roles()) {
      if (role == Role::kPelvis) continue;
      angles[at(role)] = anatomical_angles(role, poses[f].rotations[at(role)]);
      check_angles(std::string(role_name(role)).c_str(), rom_limits(role), angles[at(role)],
                   static_cast<int>(f), worst);
    }
    for (const RomRegion& region : kRegions) {
      const JointAngles& a = angles[at(region.a)];
      const JointAngles& b = angles[at(region.b)];
      check_angles(region.name, region.limits,
                   JointAngles{a.flex + b.flex, a.twist + b.twist, a.side + b.side},
                   static_cast<int>(f), worst);
    }
  }
  return worst;
}

float speed_limit(Role role) { return speed_limit_for(role); }

SpeedMeasure peak_angular_speed(std::span<const Pose> poses, float dt) {
  SpeedMeasure worst;
  for (size_t f = 1; f < poses.size(); ++f) {
    for (Role role : all_roles()) {
      const float angle =
          poses[f - 1].rotations[at(role)].angularDistance(poses[f].rotations[at(role)]);
      const float speed = angle * kRadToDeg / dt;
      const float ratio = speed / speed_limit_for(role);
      if (ratio > worst.worst_ratio) worst = {ratio, role, speed, static_cast<int>(f)};
    }
  }
  return worst;
}
}  // namespace flinch
