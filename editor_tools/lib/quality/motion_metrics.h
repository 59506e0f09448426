// SPDX-License-Identifier: MIT
// Quality measures of a motion of the canonical skeleton, given as model-space frames at a fixed
// time step: foot contacts and planted-foot slide, ground penetration, centre of mass against the
// support polygon, flight, loop seams and motion-to-motion distance. They take a Skeleton and
// poses, not authoring data, so that the library checks, the synthesis and its tests all measure
// motion the same way. Analysis code: it allocates freely and is not meant for the game's frame,
// which is why it lives with the editor tools and a game never links it.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "runtime/anim/clip.h"
#include "runtime/anim/humanoid.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/skeleton.h"
#include "runtime/body/body_model.h"

namespace flinch::tools {

using Vec2 = Eigen::Vector2f;  ///< A point on the ground: (x, z). [Units: m]

/// Where the soles are. The foot and toe joints sit above the sole (the ankle's centre is
/// ~0.039 H above the floor, Winter 2009 Fig. 4.1; the toe joint, at the metatarsal heads, about
/// 1.5 cm), so a sole point is a joint's height minus its offset. The footprint is a rectangle
/// from the heel (behind the ankle) to the toe tip (ahead of the toe joint).
struct SoleModel {
  float foot_height = 0.0675f;  ///< Foot (ankle) joint above the sole. [Units: m]
  float toe_height = 0.015f;    ///< Toe joint above the sole. [Units: m]
  float heel_back = 0.05f;      ///< Heel behind the ankle joint. [Units: m]
  float toe_front = 0.045f;     ///< Toe tip ahead of the toe joint. [Units: m]
  float width = 0.095f;         ///< Footprint width (~0.055 H, Drillis & Contini 1966). [Units: m]
};

/// The sole of a canonical skeleton: toe joint 1.5 cm above the sole, foot joint above it by the
/// toe's rest drop below the foot (so that a level foot has both on the floor), footprint scaled
/// by the ankle-to-toe length (heel 0.29, toe tip 0.26, width 0.55 of it).
SoleModel sole_model_for(const Skeleton& skeleton);

/// The frames of a raw clip as poses.
std::vector<Pose> clip_poses(const RawClip& clip, int joint_count);

/// Model-space (character-space) transforms of every pose.
using ModelFrames = std::vector<std::vector<Transform>>;
ModelFrames model_frames(const Skeleton& skeleton, std::span<const Pose> poses);

inline constexpr int kLeftFoot = 0;
inline constexpr int kRightFoot = 1;
Role foot_role(int side);
Role toe_role(int side);

// ---- ground contact --------------------------------------------------------------------------

/// A foot is in contact on a frame when both its sole points (under the foot joint and under the
/// toe joint) are within max_sole_height of the ground (or below it). Height alone, not speed:
/// a foot that skates along the floor is still a planted foot, and its slide is measured.
struct ContactRule {
  float max_sole_height = 0.01f;  ///< [Units: m]
  int min_frames = 2;             ///< Shorter touches are not plants.
};

struct FootPlant {
  int side = kLeftFoot;
  int first = 0;  ///< First frame of the plant.
  int last = 0;   ///< Last frame, inclusive.
};

/// Per frame, whether each foot is in contact (runs shorter than min_frames removed).
std::vector<std::array<bool, 2>> contact_flags(const ModelFrames& frames, const SoleModel& sole,
                                               const ContactRule& rule = {});
std::vector<FootPlant> detect_plants(const std::vector<std::array<bool, 2>>& flags);

struct SlideMeasure {
  float max_m = 0.0f;  ///< Largest horizontal distance of the foot or toe joint from where it was
                       ///< on the plant's first frame. [Units: m]
  int side = -1;
  int first = -1, last = -1;  ///< The plant it happened in.
};
SlideMeasure planted_slide(const ModelFrames& frames, std::span<const FootPlant> plants);

struct GroundMeasure {
  float lowest_m = 0.0f;  ///< Lowest sole point over the motion; negative is below the ground.
  int frame = -1;
  int side = -1;
};
GroundMeasure lowest_sole(const ModelFrames& frames, const SoleModel& sole);

// ---- centre of mass and support --------------------------------------------------------------

/// The footprint rectangle of one foot on the ground, counter-clockwise seen from above.
std::array<Vec2, 4> footprint(std::span<const Transform> model, int side, const SoleModel& sole);
/// Convex hull (counter-clockwise seen from above, i.e. in the (x, z) plane with +Y up).
std::vector<Vec2> convex_hull(std::vector<Vec2> points);
/// Distance from p to the polygon's boundary: positive inside, negative outside.
float signed_distance_inside(std::span<const Vec2> hull, const Vec2& p);

struct SupportMeasure {
  float min_margin_m = 0.0f;  ///< Smallest signed distance of the COM to the support polygon
                              ///< over the checked frames (positive inside). [Units: m]
  int frame = -1;
  int frames_checked = 0;
};
/// Frames where both feet are in contact (or, with `single`, exactly one): COM projected on the
/// ground against the convex hull of the footprints in contact.
SupportMeasure support_margin(const BodyModel& body, const ModelFrames& frames,
                              const std::vector<std::array<bool, 2>>& contacts,
                              const SoleModel& sole, bool single = false);

/// Flight: frames where neither foot is in contact.
struct FlightMeasure {
  float longest_s = 0.0f;
  float total_s = 0.0f;
  int first = -1, last = -1;  ///< Frames of the longest flight.
};
FlightMeasure flight(const std::vector<std::array<bool, 2>>& contacts, float dt);

// ---- whole motions -----------------------------------------------------------------------------

/// Largest distance between the same joint in two poses. [Units: m]
float max_joint_distance(std::span<const Transform> a, std::span<const Transform> b);

/// Mean distance between the same joint in two motions sampled at the same normalised times
/// (`samples` times from start to end, positions interpolated between frames). [Units: m]
float mean_joint_distance(const ModelFrames& a, const ModelFrames& b, int samples = 31);

/// Seam of a loop whose last frame repeats its first: the position gap between them and the
/// jump in joint velocity across the seam, next to the largest frame-to-frame velocity change
/// anywhere else in the loop (a seam no rougher than the loop's own motion is invisible).
struct LoopSeam {
  float position_gap_m = 0.0f;
  float velocity_jump_m_s = 0.0f;
  float max_interior_jump_m_s = 0.0f;
};
LoopSeam loop_seam(const ModelFrames& frames, float dt);

}  // namespace flinch::tools
