// SPDX-License-Identifier: MIT
// Characters of any size, through the C ABI: the library's skeleton scaled by 0.6, 1.0 and 1.3,
// and CesiumMan's (tests/data/models), whose proportions are its own. For each, a ball at its own
// head is a head threat it anticipates, one passing 30 cm over its head is no threat, and a ball
// it does not dodge touches it where its own skeleton is.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "capi_fixture.h"

using namespace flinch::capi_testing;

namespace {

constexpr float kDt = 1.0f / 60.0f;

// A skeleton file of tests/data/models: "name parent tx ty tz qx qy qz qw" per joint, Flinch's
// axes and metres (tests/import checks it against the model as the importer reads it).
HostSkeleton read_skeleton_file(const std::string& path) {
  std::ifstream in(path);
  REQUIRE_MESSAGE(in.good(), path);
  HostSkeleton s;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name;
    int32_t parent = -1;
    flinch_transform t{};
    fields >> name >> parent >> t.translation[0] >> t.translation[1] >> t.translation[2] >>
        t.rotation[0] >> t.rotation[1] >> t.rotation[2] >> t.rotation[3];
    REQUIRE_MESSAGE(!fields.fail(), path << ": " << line);
    s.names.push_back(name);
    s.parents.push_back(parent);
    s.bind_pose.push_back(t);
  }
  return s;
}

std::vector<Vec3f> rest_positions(const HostSkeleton& s) {
  std::vector<Vec3f> p(s.names.size());
  std::vector<flinch::Quat> r(s.names.size());
  for (size_t j = 0; j < p.size(); ++j) {
    const flinch_transform& t = s.bind_pose[j];
    const flinch::Quat q(t.rotation[3], t.rotation[0], t.rotation[1], t.rotation[2]);
    const Vec3f local = vec(t.translation);
    const int parent = s.parents[j];
    if (parent < 0) {
      p[j] = local;
      r[j] = q;
    } else {
      p[j] = p[static_cast<size_t>(parent)] + r[static_cast<size_t>(parent)] * local;
      r[j] = r[static_cast<size_t>(parent)] * q;
    }
  }
  return p;
}

struct SizedCharacter {
  std::string name;
  HostSkeleton skeleton;
  std::string head_joint, neck_joint, chest_joint;
  float scale = 1.0f;  ///< Of the library's skeleton; 0 for a model's own.
};

struct Heights {
  float head_middle = 0.0f;  ///< Halfway up the skull. [m]
  float head_top = 0.0f;     ///< [m]
  float chest = 0.0f;        ///< A quarter of the way from the chest joint to the neck. [m]
};

// From the host skeleton alone, as a game would measure its own character: the skull stands
// about twice the neck-to-head-joint length above the head joint.
Heights heights_of(const SizedCharacter& c) {
  const std::vector<Vec3f> p = rest_positions(c.skeleton);
  const Vec3f head = p[static_cast<size_t>(c.skeleton.find(c.head_joint))];
  const Vec3f neck = p[static_cast<size_t>(c.skeleton.find(c.neck_joint))];
  const Vec3f chest = p[static_cast<size_t>(c.skeleton.find(c.chest_joint))];
  const float skull = (head - neck).norm();
  return {head.y() + skull, head.y() + 2.0f * skull, chest.y() + 0.25f * (neck.y() - chest.y())};
}

std::vector<SizedCharacter> characters(Stage& stage) {
  std::vector<SizedCharacter> out;
  for (float s : {0.6f, 1.0f, 1.3f}) {
    SizedCharacter c{
        "library x" + std::to_string(s).substr(0, 3), stage.skeleton, "head", "neck", "chest", s};
    for (flinch_transform& t : c.skeleton.bind_pose) {
      for (float& x : t.translation) x *= s;
    }
    out.push_back(std::move(c));
  }
  out.push_back({"CesiumMan",
                 read_skeleton_file(FLINCH_SOURCE_DIR "/tests/data/models/CesiumMan.skeleton.txt"),
                 "Skeleton_neck_joint_2", "Skeleton_neck_joint_1", "torso_joint_3", 0.0f});
  return out;
}

flinch_character create(Stage& stage, SizedCharacter& c, bool anticipate) {
  stage.skeleton = c.skeleton;
  flinch_character_def def = stage.character_def();
  def.anticipate = anticipate ? 1 : 0;
  flinch_character character{};
  REQUIRE_MESSAGE(flinch_character_create(stage.world, &def, &character) == FLINCH_OK,
                  stage.error());
  stage.character = character;
  return character;
}

std::unique_ptr<Stage> empty_stage() {
  StageOptions options;
  options.with_character = false;
  return make_stage(options);
}

const EventRecord* first(const std::vector<EventRecord>& events, flinch_event_type type) {
  for (const EventRecord& e : events) {
    if (e.type == type) return &e;
  }
  return nullptr;
}

// Distance from `point` to the nearest bone (a joint to its parent) of the host's pose.
float distance_to_skeleton(const std::vector<flinch_transform>& model, const HostSkeleton& s,
                           const Vec3f& point) {
  float best = INFINITY;
  for (size_t j = 0; j < model.size(); ++j) {
    const int parent = s.parents[j];
    if (parent < 0) continue;
    const Vec3f a = vec(model[static_cast<size_t>(parent)].translation);
    const Vec3f b = vec(model[j].translation);
    const Vec3f ab = b - a;
    const float t = ab.squaredNorm() > 0.0f
                        ? std::clamp((point - a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f)
                        : 0.0f;
    best = std::min(best, (a + t * ab - point).norm());
  }
  return best;
}

}  // namespace

TEST_SUITE("character sizes") {
  TEST_CASE("a ball at a character's own head is a head threat it anticipates, at any size") {
    std::unique_ptr<Stage> stage = empty_stage();
    for (SizedCharacter& c : characters(*stage)) {
      const Heights h = heights_of(c);
      for (float azimuth : {0.0f, 90.0f, -135.0f}) {
        CAPTURE(c.name);
        CAPTURE(azimuth);
        std::unique_ptr<Stage> s = empty_stage();
        create(*s, c, true);
        ThrowSpec t;
        t.height = h.head_middle;
        t.azimuth_deg = azimuth;
        const std::vector<EventRecord> events =
            throw_and_step(*s, t, FLINCH_EVENT_ANTICIPATION_STARTED, 1.5f);
        const EventRecord* seen = first(events, FLINCH_EVENT_THREAT_RECOGNISED);
        REQUIRE(seen != nullptr);
        CHECK(seen->segment_name == "head");
        CHECK(seen->clip_index >= 0);
        CHECK(first(events, FLINCH_EVENT_ANTICIPATION_STARTED) != nullptr);
        // The predicted contact is at the character's own head.
        CHECK(std::abs(seen->point.y() - h.head_middle) < 0.25f * (h.head_top - h.chest) + 0.1f);
      }
    }
  }

  TEST_CASE("a ball passing 30 cm over a character's head is not a threat, at any size") {
    std::unique_ptr<Stage> stage = empty_stage();
    for (SizedCharacter& c : characters(*stage)) {
      const Heights h = heights_of(c);
      for (float azimuth : {0.0f, 90.0f}) {
        CAPTURE(c.name);
        CAPTURE(azimuth);
        std::unique_ptr<Stage> s = empty_stage();
        create(*s, c, true);
        ThrowSpec t;
        t.height = h.head_top + 0.30f + t.radius;
        t.azimuth_deg = azimuth;
        const std::vector<EventRecord> events = throw_and_step(*s, t, FLINCH_EVENT_NONE, 1.5f);
        CHECK(first(events, FLINCH_EVENT_THREAT_RECOGNISED) == nullptr);
        CHECK(first(events, FLINCH_EVENT_ANTICIPATION_STARTED) == nullptr);
        CHECK(first(events, FLINCH_EVENT_CONTACT) == nullptr);
      }
    }
  }

  TEST_CASE("a skeleton whose bones make no body gets the library's proportions, and says so") {
    struct Log {
      std::vector<std::string> warnings;
      static void hook(void* user, flinch_log_level level, const char* message) {
        if (level == FLINCH_LOG_WARNING) static_cast<Log*>(user)->warnings.emplace_back(message);
      }
    } log;
    StageOptions options;
    options.with_character = false;
    options.context_tweak = [&log](flinch_context_def& def) {
      def.log = &Log::hook;
      def.user_data = &log;
    };
    std::unique_ptr<Stage> s = make_stage(options);
    // The toes on the ankles: the body model cannot measure a foot.
    HostSkeleton skeleton = s->skeleton;
    for (const char* toe : {"toe_l", "toe_r"}) {
      flinch_transform& t = skeleton.bind_pose[static_cast<size_t>(skeleton.find(toe))];
      for (float& x : t.translation) x *= 1e-4f;
    }
    s->skeleton = skeleton;
    flinch_character_def def = s->character_def();
    flinch_character character{};
    CHECK_MESSAGE(flinch_character_create(s->world, &def, &character) == FLINCH_OK, s->error());
    REQUIRE(log.warnings.size() == 1);
    CHECK(log.warnings[0].find("foot_l") != std::string::npos);
    CHECK(log.warnings[0].find("library's") != std::string::npos);
  }

  TEST_CASE("a ball that is not dodged touches the character where its own skeleton is") {
    std::unique_ptr<Stage> stage = empty_stage();
    for (SizedCharacter& c : characters(*stage)) {
      const Heights h = heights_of(c);
      for (float height : {h.chest, h.head_middle}) {
        CAPTURE(c.name);
        CAPTURE(height);
        std::unique_ptr<Stage> s = empty_stage();
        create(*s, c, false);
        ThrowSpec t;
        t.height = height;
        throw_ball(*s, t);
        std::optional<EventRecord> contact;
        std::vector<flinch_transform> pose;
        for (int i = 0; i < 90 && !contact; ++i) {
          REQUIRE(flinch_world_step(s->world, kDt) == FLINCH_OK);
          for (const EventRecord& e : poll_all(s->world)) {
            if (e.type == FLINCH_EVENT_CONTACT && !contact) contact = e;
          }
          if (contact) pose = pose_of(*s, FLINCH_POSE_MODEL);
        }
        REQUIRE(contact.has_value());
        const bool at_head = height == h.head_middle;
        if (at_head) {
          CHECK(contact->segment_name == "head");
        } else {
          const std::string& part = contact->segment_name;
          CHECK_MESSAGE((part == "chest" || part == "abdomen" || part.starts_with("upper_arm")),
                        part);
        }
        // The character stands at the origin facing +Z: its model frame is the world's. The
        // contact is on the surface of the body, within a capsule radius of a bone.
        const float size = h.head_top;
        CHECK(distance_to_skeleton(pose, c.skeleton, contact->point) < 0.09f * size);
        CHECK(std::abs(contact->point.y() - height) < 0.07f * size);
      }
    }
  }
}
