// SPDX-License-Identifier: MIT
// Characters the host moves and animates, through the C ABI: a CMU mocap walk (read by the
// samples' own BVH reader, as a game's animation system would hold it) drives the character's
// placement and base pose every frame. Checks the pass-through, the refusals, the teleport
// policy, and an anticipation that starts from the live walk and returns into it.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "capi_fixture.h"
#include "common/walk_cycle.h"

using namespace flinch::capi_testing;

namespace {

constexpr float kDt = 1.0f / 60.0f;
// CMU's BVH units: 0.056444 m (the take's hips stand 0.95 m high).
constexpr float kCmuMetresPerUnit = 0.056444f;

const char* walk_path() {
  return FLINCH_SOURCE_DIR "/tests/data/mocap/cmu_131_01_start_walk_stop_3dsmax.bvh";
}

flinch_transform to_c(const sample_files::Rigid& r) {
  flinch_transform t{};
  sample_files::write_transform(r, t.translation, t.rotation);
  return t;
}

// A stage whose character is the mocap take's own skeleton, walking the take's gait cycle.
struct WalkStage {
  std::unique_ptr<Stage> stage;
  sample_files::MocapClip take;
  sample_files::WalkCycle walk;
  float time = 0.0f;  // into the walk
  flinch_transform placement{};
  std::vector<flinch_transform> base;  // the last base pose handed in
  // A ball the host flies (throw_ahead_unreported): updated every frame with the state Flinch
  // gives back, its contacts never reported.
  flinch_threat hosted{};

  explicit WalkStage(bool follow_host = true) {
    StageOptions options;
    options.with_character = false;
    stage = make_stage(options);
    std::string error;
    REQUIRE_MESSAGE(sample_files::read_bvh_file(walk_path(), kCmuMetresPerUnit, take, error),
                    error);
    REQUIRE(walk.cut(take, 4.3f, 6.2f));
    HostSkeleton& s = stage->skeleton;
    s.names = take.skeleton.names;
    s.parents.assign(take.skeleton.parents.begin(), take.skeleton.parents.end());
    s.bind_pose.clear();
    for (const sample_files::Rigid& r : take.skeleton.bind_local) s.bind_pose.push_back(to_c(r));
    flinch_character_def def = stage->character_def();
    REQUIRE_MESSAGE(flinch_character_create(stage->world, &def, &stage->character) == FLINCH_OK,
                    stage->error());
    feed();
    if (follow_host) {
      REQUIRE_MESSAGE(flinch_character_set_animation_source(
                          stage->world, stage->character, FLINCH_ANIMATION_HOST_POSE) == FLINCH_OK,
                      stage->error());
    }
  }

  // Hands the walk at `time` to the character: placement and base pose.
  void feed() {
    sample_files::Rigid p;
    std::vector<sample_files::Rigid> local;
    walk.sample(time, 0.0f, p, local);
    placement = to_c(p);
    base.clear();
    for (const sample_files::Rigid& r : local) base.push_back(to_c(r));
    REQUIRE_MESSAGE(
        flinch_character_set_placement(stage->world, stage->character, &placement) == FLINCH_OK,
        stage->error());
    REQUIRE_MESSAGE(flinch_character_set_base_pose(stage->world, stage->character, base.data(),
                                                   static_cast<uint32_t>(base.size())) == FLINCH_OK,
                    stage->error());
  }

  flinch_character_state state() const {
    flinch_character_state s{};
    REQUIRE(flinch_character_get_state(stage->world, stage->character, &s) == FLINCH_OK);
    return s;
  }

  // One host frame as a game runs it: the walk moves on while the character is idle; while
  // Flinch plays, the game pauses its locomotion and keeps the character where Flinch says.
  std::vector<EventRecord> frame() {
    if (state() == FLINCH_CHARACTER_IDLE) {
      time += kDt;
      feed();
    } else {
      REQUIRE(flinch_character_get_placement(stage->world, stage->character, &placement) ==
              FLINCH_OK);
      REQUIRE(flinch_character_set_placement(stage->world, stage->character, &placement) ==
              FLINCH_OK);
    }
    if (hosted.generation != 0) {
      flinch_threat_state ball{};
      REQUIRE(flinch_threat_get_state(stage->world, hosted, &ball) == FLINCH_OK);
      REQUIRE(flinch_threat_update(stage->world, hosted, ball.position, ball.velocity) ==
              FLINCH_OK);
    }
    REQUIRE_MESSAGE(flinch_world_step(stage->world, kDt) == FLINCH_OK, stage->error());
    return poll_all(stage->world);
  }

  // A ball at `height` from straight ahead of the walk (or from `azimuth_deg` round it, 90 the
  // character's left), aimed where the walk takes the character in `flight` seconds.
  flinch_threat throw_ahead(float height, float flight, float azimuth_deg = 0.0f) {
    const flinch_threat_def def = throw_ahead_def(height, flight, azimuth_deg);
    flinch_threat threat{};
    REQUIRE_MESSAGE(flinch_threat_spawn(stage->world, &def, &threat) == FLINCH_OK, stage->error());
    return threat;
  }

  // The same throw flown by the host, which never reports its contacts: the character sees it
  // coming and anticipates, and no physical response ever takes the body.
  void throw_ahead_unreported(float height, float flight, float azimuth_deg = 0.0f) {
    const flinch_threat_def def = throw_ahead_def(height, flight, azimuth_deg);
    REQUIRE_MESSAGE(flinch_threat_spawn_hosted(stage->world, &def, FLINCH_CONTACT_BY_HOST,
                                               &hosted) == FLINCH_OK,
                    stage->error());
  }

  flinch_threat_def throw_ahead_def(float height, float flight, float azimuth_deg) const {
    const Quatf heading = quat(placement);
    const Vec3f forward = heading * Vec3f::UnitZ();
    const float a = azimuth_deg * std::numbers::pi_v<float> / 180.0f;
    const Vec3f toward_thrower = heading * Vec3f(std::sin(a), 0.0f, std::cos(a));
    const Vec3f at = vec(placement.translation) + walk.speed() * flight * forward;
    const Vec3f target = at + Vec3f(0.0f, height, 0.0f);
    const Vec3f from = target + 5.0f * toward_thrower;
    Vec3f velocity = (target - from) / flight;
    velocity.y() = 0.5f * 9.81f * flight;
    flinch_threat_def def = flinch_default_threat_def();
    for (int i = 0; i < 3; ++i) {
      def.position[i] = from[i];
      def.velocity[i] = velocity[i];
    }
    def.radius = 0.11f;
    def.mass = 0.45f;
    return def;
  }

  std::vector<flinch_transform> pose(flinch_pose_space space) { return pose_of(*stage, space); }
};

bool same_bits(const std::vector<flinch_transform>& a, const std::vector<flinch_transform>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(flinch_transform)) == 0;
}

// The host's own composition of its local pose (parents first), to compare FLINCH_POSE_MODEL with.
std::vector<flinch_transform> compose_model(const HostSkeleton& s,
                                            const std::vector<flinch_transform>& local) {
  std::vector<flinch_transform> model(local.size());
  for (size_t j = 0; j < local.size(); ++j) {
    const int p = s.parents[j];
    if (p < 0) {
      model[j] = local[j];
      continue;
    }
    const Quatf pr = quat(model[static_cast<size_t>(p)]);
    const Vec3f t = vec(model[static_cast<size_t>(p)].translation) + pr * vec(local[j].translation);
    const Quatf r = (pr * quat(local[j])).normalized();
    for (int k = 0; k < 3; ++k) model[j].translation[k] = t[k];
    model[j].rotation[0] = r.x();
    model[j].rotation[1] = r.y();
    model[j].rotation[2] = r.z();
    model[j].rotation[3] = r.w();
  }
  return model;
}

float largest_difference(const std::vector<flinch_transform>& a,
                         const std::vector<flinch_transform>& b) {
  float worst = 0.0f;
  for (size_t j = 0; j < a.size(); ++j) {
    worst = std::max(worst, (vec(a[j].translation) - vec(b[j].translation)).norm());
    worst = std::max(worst, angle_between(quat(a[j]), quat(b[j])));
  }
  return worst;
}

// One frame of a recorded anticipation: the state, the feet in the world, the local rotations.
struct RecordedFrame {
  flinch_character_state state;
  std::array<Vec3f, 2> foot;     // middle of ankle and toe, world
  std::array<float, 2> low;      // lower of ankle and toe heights
  std::array<Vec3f, 4> joints;   // left ankle, left toe, right ankle, right toe, world
  std::vector<Quatf> rotations;  // local
};

struct Recording {
  std::vector<RecordedFrame> frames;
  std::vector<EventRecord> events;
  int recovered_at = -1;  // the frame the character was idle again, -1 if it never was
};

// Frames of the walking stage from now until 30 frames after it recovers (at most 240).
Recording record_until_recovered(WalkStage& w) {
  const HostSkeleton& s = w.stage->skeleton;
  const int feet[2][2] = {{s.find("LeftAnkle"), s.find("LeftToe")},
                          {s.find("RightAnkle"), s.find("RightToe")}};
  Recording r;
  for (int f = 0; f < 240 && (r.recovered_at < 0 || f < r.recovered_at + 30); ++f) {
    for (EventRecord& e : w.frame()) {
      if (e.type == FLINCH_EVENT_RECOVERED) r.recovered_at = f;
      r.events.push_back(e);
    }
    RecordedFrame fr;
    fr.state = w.state();
    flinch_transform placement{};
    REQUIRE(flinch_character_get_placement(w.stage->world, w.stage->character, &placement) ==
            FLINCH_OK);
    const std::vector<flinch_transform> model = w.pose(FLINCH_POSE_MODEL);
    const std::vector<flinch_transform> local = w.pose(FLINCH_POSE_LOCAL);
    for (int side = 0; side < 2; ++side) {
      const Vec3f a =
          vec(placement.translation) + quat(placement) * vec(model[feet[side][0]].translation);
      const Vec3f t =
          vec(placement.translation) + quat(placement) * vec(model[feet[side][1]].translation);
      fr.foot[side] = 0.5f * (a + t);
      fr.low[side] = std::min(a.y(), t.y());
      fr.joints[static_cast<size_t>(2 * side)] = a;
      fr.joints[static_cast<size_t>(2 * side + 1)] = t;
    }
    for (const flinch_transform& l : local) fr.rotations.push_back(quat(l));
    r.frames.push_back(fr);
  }
  return r;
}

// How far each foot's joints slide on the floor from frame `from` to `to`: per side, the largest
// horizontal move of its ankle or toe while that joint is within 1 cm of where it started in
// height; and whether the side stayed down throughout.
struct FootSlide {
  std::array<float, 2> slide{};
  std::array<bool, 2> stays_down{true, true};
};
// `lift`: how far above where it started a joint may rise and still count as on the floor.
FootSlide foot_slide(const std::vector<RecordedFrame>& frames, size_t from, size_t to,
                     float lift = 0.01f) {
  FootSlide out;
  for (size_t j = 0; j < 4; ++j) {
    const size_t side = j / 2;
    const Vec3f start = frames[from].joints[j];
    for (size_t f = from; f <= to; ++f) {
      const Vec3f now = frames[f].joints[j];
      if (now.y() > start.y() + lift) {  // off the floor
        out.stays_down[side] = false;
        break;
      }
      out.slide[side] =
          std::max(out.slide[side], Vec3f(now.x() - start.x(), 0.0f, now.z() - start.z()).norm());
    }
  }
  return out;
}

}  // namespace

TEST_SUITE("c_abi_host_driven") {
  TEST_CASE("with nothing threatening, a walking character's pose out is the host's pose in") {
    WalkStage w;
    CHECK(w.walk.speed() > 1.1f);
    for (int f = 0; f < 240; ++f) {
      REQUIRE(w.frame().empty());
      REQUIRE(w.state() == FLINCH_CHARACTER_IDLE);
      // Bit for bit, in the host's local frames.
      const std::vector<flinch_transform> local = w.pose(FLINCH_POSE_LOCAL);
      REQUIRE_MESSAGE(same_bits(local, w.base), "frame " << f);
      // In the character's frame, what the host's own composition gives.
      const std::vector<flinch_transform> model = w.pose(FLINCH_POSE_MODEL);
      REQUIRE(largest_difference(model, compose_model(w.stage->skeleton, w.base)) < 1e-6f);
      // The placement it reports is the host's.
      flinch_transform placement{};
      REQUIRE(flinch_character_get_placement(w.stage->world, w.stage->character, &placement) ==
              FLINCH_OK);
      REQUIRE(largest_difference({placement}, {w.placement}) < 1e-6f);
    }
  }

  TEST_CASE("a bad placement or base pose is refused, named, and changes nothing") {
    WalkStage w;
    for (int f = 0; f < 10; ++f) w.frame();
    flinch_world world = w.stage->world;
    flinch_character ch = w.stage->character;
    const std::vector<flinch_transform> before = w.pose(FLINCH_POSE_LOCAL);
    flinch_transform placement_before{};
    REQUIRE(flinch_character_get_placement(world, ch, &placement_before) == FLINCH_OK);
    auto unchanged = [&] {
      CHECK(same_bits(w.pose(FLINCH_POSE_LOCAL), before));
      flinch_transform now{};
      REQUIRE(flinch_character_get_placement(world, ch, &now) == FLINCH_OK);
      CHECK(std::memcmp(&now, &placement_before, sizeof now) == 0);
    };
    const std::string bad_joint = w.stage->skeleton.names[5];

    SUBCASE("a base pose of the wrong joint count") {
      std::vector<flinch_transform> pose = w.base;
      pose.pop_back();
      CHECK(flinch_character_set_base_pose(world, ch, pose.data(),
                                           static_cast<uint32_t>(pose.size())) ==
            FLINCH_ERROR_INVALID_ARGUMENT);
      CHECK_MESSAGE(contains(w.stage->error(), "joint_count is 30"), w.stage->error());
      CHECK_MESSAGE(contains(w.stage->error(), "31 joints"), w.stage->error());
    }
    SUBCASE("a NaN in a base pose") {
      std::vector<flinch_transform> pose = w.base;
      pose[5].translation[1] = std::nanf("");
      CHECK(flinch_character_set_base_pose(world, ch, pose.data(),
                                           static_cast<uint32_t>(pose.size())) ==
            FLINCH_ERROR_INVALID_ARGUMENT);
      CHECK_MESSAGE(contains(w.stage->error(), "joints[5]"), w.stage->error());
      CHECK_MESSAGE(contains(w.stage->error(), bad_joint.c_str()), w.stage->error());
    }
    SUBCASE("a rotation that is not unit length") {
      std::vector<flinch_transform> pose = w.base;
      for (float& c : pose[5].rotation) c *= 1.1f;
      CHECK(flinch_character_set_base_pose(world, ch, pose.data(),
                                           static_cast<uint32_t>(pose.size())) ==
            FLINCH_ERROR_INVALID_ARGUMENT);
      CHECK_MESSAGE(contains(w.stage->error(), "unit quaternion"), w.stage->error());
      CHECK_MESSAGE(contains(w.stage->error(), bad_joint.c_str()), w.stage->error());
    }
    SUBCASE("a NULL pose or placement") {
      CHECK(flinch_character_set_base_pose(world, ch, nullptr, 31) == FLINCH_ERROR_NULL_POINTER);
      CHECK(flinch_character_set_placement(world, ch, nullptr) == FLINCH_ERROR_NULL_POINTER);
    }
    SUBCASE("a placement off the ground") {
      flinch_transform p = placement_before;
      p.translation[1] = 0.5f;
      CHECK(flinch_character_set_placement(world, ch, &p) == FLINCH_ERROR_INVALID_ARGUMENT);
      CHECK_MESSAGE(contains(w.stage->error(), "0.5 (host units) off the ground"),
                    w.stage->error());
    }
    SUBCASE("a placement that tilts the character") {
      flinch_transform p = placement_before;
      const Quatf tilt = Quatf(Eigen::AngleAxisf(0.3f, Vec3f::UnitX())) * quat(p);
      p.rotation[0] = tilt.x();
      p.rotation[1] = tilt.y();
      p.rotation[2] = tilt.z();
      p.rotation[3] = tilt.w();
      CHECK(flinch_character_set_placement(world, ch, &p) == FLINCH_ERROR_INVALID_ARGUMENT);
      CHECK_MESSAGE(contains(w.stage->error(), "about the up axis"), w.stage->error());
    }
    SUBCASE("a NaN placement") {
      flinch_transform p = placement_before;
      p.rotation[2] = std::nanf("");
      CHECK(flinch_character_set_placement(world, ch, &p) == FLINCH_ERROR_INVALID_ARGUMENT);
      CHECK_MESSAGE(contains(w.stage->error(), "placement->rotation[2]"), w.stage->error());
    }
    SUBCASE("a destroyed character") {
      REQUIRE(flinch_character_destroy(world, ch) == FLINCH_OK);
      CHECK(flinch_character_set_placement(world, ch, &placement_before) ==
            FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_character_set_base_pose(world, ch, w.base.data(), 31) ==
            FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_character_set_animation_source(world, ch, FLINCH_ANIMATION_HOST_POSE) ==
            FLINCH_ERROR_INVALID_HANDLE);
      return;
    }
    unchanged();
  }

  TEST_CASE("the host's pose is followed only once there is one, and the source is an enum") {
    WalkStage w(/*follow_host=*/false);
    flinch_character_def def = w.stage->character_def();
    flinch_character fresh{};
    REQUIRE(flinch_character_create(w.stage->world, &def, &fresh) == FLINCH_OK);
    CHECK(flinch_character_set_animation_source(
              w.stage->world, fresh, FLINCH_ANIMATION_HOST_POSE) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK_MESSAGE(contains(w.stage->error(), "no base pose yet"), w.stage->error());
    flinch_animation_source seven{};
    const int32_t value = 7;
    std::memcpy(&seven, &value, sizeof seven);
    CHECK(flinch_character_set_animation_source(w.stage->world, fresh, seven) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK_MESSAGE(contains(w.stage->error(), "source is 7"), w.stage->error());
    // Flinch's idle is what a character plays until told otherwise: not the host's pose.
    for (int f = 0; f < 5; ++f) w.frame();
    CHECK_FALSE(same_bits(w.pose(FLINCH_POSE_LOCAL), w.base));
  }

  TEST_CASE("a teleport drops the anticipation at once and stands the character at the new place") {
    WalkStage w;
    for (int f = 0; f < 30; ++f) w.frame();
    w.throw_ahead(1.36f, 0.6f);  // at the head of CMU's skeleton (1.45 m tall)
    std::vector<EventRecord> events;
    for (int f = 0; f < 60 && w.state() == FLINCH_CHARACTER_IDLE; ++f) {
      for (EventRecord& e : w.frame()) events.push_back(e);
    }
    REQUIRE(w.state() == FLINCH_CHARACTER_ANTICIPATING);
    flinch_transform far = w.placement;
    far.translation[0] += 2000.0f;
    REQUIRE(flinch_character_set_placement(w.stage->world, w.stage->character, &far) == FLINCH_OK);
    CHECK(w.state() == FLINCH_CHARACTER_IDLE);
    const std::vector<EventRecord> after = poll_all(w.stage->world);
    CHECK(std::any_of(after.begin(), after.end(),
                      [](const EventRecord& e) { return e.type == FLINCH_EVENT_RECOVERED; }));
    flinch_transform placement{};
    REQUIRE(flinch_character_get_placement(w.stage->world, w.stage->character, &placement) ==
            FLINCH_OK);
    CHECK(placement.translation[0] == doctest::Approx(far.translation[0]));
    // The pose is the host's again, there.
    REQUIRE(flinch_character_set_base_pose(w.stage->world, w.stage->character, w.base.data(),
                                           static_cast<uint32_t>(w.base.size())) == FLINCH_OK);
    CHECK(same_bits(w.pose(FLINCH_POSE_LOCAL), w.base));
  }

  TEST_CASE("an anticipation from a walk stands on the planted foot and returns into the walk") {
    WalkStage w;
    for (int f = 0; f < 40; ++f) w.frame();
    // From the character's right, at its neck, aimed where the walk takes it: the anticipation
    // stops the walk, the ball passes in front, and the character returns into its walk. The
    // default classifier meets it with a clip that holds the walk's planted foot; with some
    // clips (a chest-height throw from -90 or -70 degrees) that foot slides up to 1 cm instead:
    // open, see docs/decisions.md, "A walk's planted foot under some examples".
    w.throw_ahead(1.45f, 0.6f, -90.0f);
    const Recording recording = record_until_recovered(w);
    const std::vector<RecordedFrame>& frames = recording.frames;
    const std::vector<EventRecord>& events = recording.events;
    const int recovered_at = recording.recovered_at;
    // The anticipation started from the walk and came back into it.
    const auto started = std::find_if(events.begin(), events.end(), [](const EventRecord& e) {
      return e.type == FLINCH_EVENT_ANTICIPATION_STARTED;
    });
    REQUIRE(started != events.end());
    REQUIRE(recovered_at > 0);
    size_t first = 0;
    while (first < frames.size() && frames[first].state == FLINCH_CHARACTER_IDLE) ++first;
    REQUIRE(first >= 2);
    const size_t last = static_cast<size_t>(recovered_at);  // the first frame idle again
    REQUIRE(frames[last].state == FLINCH_CHARACTER_IDLE);

    // Largest change of any joint's angular velocity from frame f-1 to frame f. [rad/s]
    auto velocity_jump = [&](size_t f) {
      float jump = 0.0f;
      for (size_t j = 0; j < frames[f].rotations.size(); ++j) {
        auto velocity = [&](size_t k) {
          Quatf d = frames[k].rotations[j] * frames[k - 1].rotations[j].conjugate();
          if (d.w() < 0.0f) d.coeffs() = -d.coeffs();
          const Eigen::AngleAxisf a(d);
          return Vec3f(a.angle() * a.axis() / kDt);
        };
        jump = std::max(jump, (velocity(f) - velocity(f - 1)).norm());
      }
      return jump;
    };
    // The walk's own: mocap changes its joints' angular velocities by up to about 5 rad/s from one
    // 60 Hz frame to the next. The boundaries may add to that by half, no more.
    float walk_jump = 0.0f;
    for (size_t f = 2; f < first; ++f) walk_jump = std::max(walk_jump, velocity_jump(f));
    REQUIRE(walk_jump > 1.0f);
    const float bound = 1.5f * walk_jump;
    MESSAGE("walk's own largest velocity change " << walk_jump << " rad/s");
    // Into the anticipation: its first frames coast on from the walk.
    for (size_t f = first; f < first + 3; ++f) {
      CHECK_MESSAGE(velocity_jump(f) <= bound, "frame " << f << ": " << velocity_jump(f));
    }
    // Back into the host's pose (held still while Flinch played, as the host paused its walk):
    // the return's last frames and the first one passing through again.
    for (size_t f = last - 3; f <= last; ++f) {
      CHECK_MESSAGE(velocity_jump(f) <= bound, "frame " << f << ": " << velocity_jump(f));
    }
    // Once idle, the pose is the host's again, bit for bit.
    w.frame();
    CHECK(same_bits(w.pose(FLINCH_POSE_LOCAL), w.base));

    // The planted foot: the foot lower at the start does not slide while it stays down, through
    // the blend in (the weight shift and the blend, until the ball arrives).
    const int planted = frames[first].low[0] < frames[first].low[1] ? 0 : 1;
    float drift = 0.0f;
    for (size_t f = first; f < frames.size() && frames[f].state == FLINCH_CHARACTER_ANTICIPATING;
         ++f) {
      Vec3f moved = frames[f].foot[planted] - frames[first].foot[planted];
      moved.y() = 0.0f;
      drift = std::max(drift, moved.norm());
    }
    MESSAGE("planted foot drift through the blend in: " << 1000.0f * drift << " mm");
    // The character has the host's own proportions (CMU's legs), so the foot Flinch pins is the
    // host's foot.
    CHECK(drift < 0.002f);

    // And through the blend back. The foot that stays down (no joint of it more than 2 cm off
    // the floor) does not slide; the other steps, and its joints' slide while they are still
    // on the floor is its lift-off. 2 cm, not 1: the anticipation ends with the feet in the
    // example's stance (the walk's swinging foot finished its step there), and the standing foot
    // raises its heel 1.2 cm as it turns onto the walk's late-stance pitch.
    size_t back = first;
    while (back < last && frames[back].state != FLINCH_CHARACTER_RECOVERING) ++back;
    REQUIRE(back < last);
    const FootSlide back_slide = foot_slide(frames, back, last, 0.02f);
    const std::array<float, 2>& slide = back_slide.slide;
    const std::array<bool, 2>& stays_down = back_slide.stays_down;
    REQUIRE(stays_down[0] != stays_down[1]);  // one foot stands, the other steps
    const size_t standing = stays_down[0] ? 0 : 1;
    MESSAGE("blend back: the standing foot slides " << 1000.0f * slide[standing]
                                                    << " mm, the stepping foot's lift-off "
                                                    << 1000.0f * slide[1 - standing] << " mm");
    // Measured 2.4 mm: the standing foot turns about its middle onto the stance's angle. The
    // other's toe slides 1.8 mm before it lifts (43 mm when the walk's swinging foot landed a
    // stride away and slid under the ragdoll's body; see docs/decisions.md, "a walk's swinging
    // foot"). This holds the standing foot; the return itself is measured without a response
    // below.
    CHECK(slide[standing] < 0.0035f);
  }

  TEST_CASE("a return into the walk that no response interrupts keeps the feet put") {
    // Throws the walker anticipates whose contacts the host never reports, so that no physical
    // response takes the body and the return into the walk is the synthesis alone. (With
    // Flinch's own contacts every one of these throws touches the body or passes within the
    // sweep margin, and the ragdoll's feet slide: issue 19's.)
    int measured = 0;
    for (const float azimuth : {-90.0f, 90.0f, 0.0f, -45.0f, 45.0f}) {
      for (const float height : {1.45f, 1.6f, 1.0f}) {
        WalkStage w;
        for (int f = 0; f < 40; ++f) w.frame();
        w.throw_ahead_unreported(height, 0.6f, azimuth);
        const Recording r = record_until_recovered(w);
        const bool anticipated = std::any_of(
            r.events.begin(), r.events.end(),
            [](const EventRecord& e) { return e.type == FLINCH_EVENT_ANTICIPATION_STARTED; });
        const bool responded = std::any_of(
            r.frames.begin(), r.frames.end(),
            [](const RecordedFrame& f) { return f.state == FLINCH_CHARACTER_RESPONDING; });
        if (!anticipated || responded || r.recovered_at < 0) continue;
        size_t back = 0;
        while (back < r.frames.size() && r.frames[back].state != FLINCH_CHARACTER_RECOVERING) {
          ++back;
        }
        const auto last = static_cast<size_t>(r.recovered_at);
        REQUIRE(back < last);
        const FootSlide slide = foot_slide(r.frames, back, last);
        CAPTURE(azimuth);
        CAPTURE(height);
        for (size_t side = 0; side < 2; ++side) {
          const std::string foot = side == 0 ? "left" : "right";
          const std::string does = slide.stays_down[side] ? "stands" : "steps";
          MESSAGE("from " << azimuth << " deg at " << height << " m: the " << foot << " foot "
                          << does << ", sliding " << 1000.0f * slide.slide[side]
                          << " mm on the floor");
          // Standing or stepping, a foot does not slide while it is on the floor.
          CHECK(slide.slide[side] <= 0.002f);
        }
        ++measured;
      }
    }
    CHECK(measured >= 3);
  }
}
