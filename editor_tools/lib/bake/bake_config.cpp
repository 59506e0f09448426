// SPDX-License-Identifier: MIT
#include "editor_tools/lib/bake/bake_config.h"

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <numbers>
#include <utility>

#include "editor_tools/lib/common/file_io.h"
#include "runtime/core/random.h"
#include "runtime/response/threat_sweep.h"
#include "runtime/selection/features.h"

namespace flinch::tools {
namespace {

Error config_error(const std::string& where, const std::string& what) {
  return Error{ErrorCode::kInvalidArgument, where + ": " + what};
}

Status read_range(const nlohmann::json& j, const char* key, double min, double max, Range& out,
                  const std::string& where) {
  if (!j.contains(key)) return {};
  const auto& v = j.at(key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    return config_error(where, std::string(key) + " must be [lo, hi]");
  }
  const double lo = v[0].get<double>(), hi = v[1].get<double>();
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi || lo < min || hi > max) {
    return config_error(where, std::string(key) + " must satisfy " + std::to_string(min) +
                                   " <= lo <= hi <= " + std::to_string(max));
  }
  out = Range{lo, hi};
  return {};
}

// An angle's range in degrees, which may wrap through 0: [-90, 90] and [270, 90] are both the
// front half (a range whose lo is above its hi goes up from lo through 360). Kept as lo <= hi,
// at most a full turn apart, so that drawing from it is drawing from any other range;
// [0, 360] draws exactly as before.
Status read_angle_range(const nlohmann::json& j, const char* key, Range& out,
                        const std::string& where) {
  if (!j.contains(key)) return {};
  const auto& v = j.at(key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    return config_error(where, std::string(key) + " must be [lo, hi] in degrees");
  }
  const double lo = v[0].get<double>();
  double hi = v[1].get<double>();
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo < -360.0 || lo > 360.0 || hi < -360.0 ||
      hi > 720.0) {
    return config_error(where, std::string(key) + ": lo must lie within [-360, 360] and hi " +
                                   "within [-360, 720] degrees");
  }
  if (lo > hi) hi += 360.0;  // wraps through 360
  if (hi - lo > 360.0) {
    return config_error(where, std::string(key) + ": [" + v[0].dump() + ", " + v[1].dump() +
                                   "] spans more than a full turn (360 degrees)");
  }
  out = Range{lo, hi};
  return {};
}

// A share (a number within [0, 1]), left as it is when the key is absent.
Status read_share(const nlohmann::json& j, const char* key, double& out, const std::string& where) {
  if (!j.contains(key)) return {};
  const auto& v = j.at(key);
  if (!v.is_number() || v.get<double>() < 0.0 || v.get<double>() > 1.0) {
    return config_error(where, std::string(key) + " must be within [0, 1]");
  }
  out = v.get<double>();
  return {};
}

double draw(SplitMix64& rng, const Range& r) { return rng.uniform(r.lo, r.hi); }

}  // namespace

Result<BakeConfig> parse_bake_config(const std::string& text, const std::string& where) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return config_error(where, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) return config_error(where, "must be a JSON object");
  static const char* kKeys[] = {
      "seed",    "count",         "azimuth_deg", "distance_m",       "height_m",   "speed_m_s",
      "mass_kg", "radius_m",      "restitution", "aim_offset_m",     "miss_share", "note",
      "brawn",   "vulnerability", "target",      "time_to_impact_s", "character"};
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (const char* k : kKeys) known = known || key == k;
    if (!known) return config_error(where, "unknown key '" + key + "'");
  }
  BakeConfig c;
  if (j.contains("seed")) {
    if (!j["seed"].is_number_unsigned())
      return config_error(where, "seed must be an unsigned integer");
    c.seed = j["seed"].get<uint64_t>();
  }
  if (j.contains("count")) {
    if (!j["count"].is_number_integer() || j["count"].get<int64_t>() < 1 ||
        j["count"].get<int64_t>() > 100000000) {
      return config_error(where, "count must be an integer within [1, 1e8]");
    }
    c.count = j["count"].get<int64_t>();
  }
  if (Status s = read_angle_range(j, "azimuth_deg", c.azimuth_deg, where); !s.ok()) {
    return s.error();
  }
  for (auto [key, min, max, out] : {std::tuple{"distance_m", 0.5, 30.0, &c.distance_m},
                                    std::tuple{"height_m", 0.0, 2.5, &c.height_m},
                                    std::tuple{"speed_m_s", 1.0, 80.0, &c.speed_m_s},
                                    std::tuple{"mass_kg", 0.01, 20.0, &c.mass_kg},
                                    std::tuple{"radius_m", 0.01, 0.5, &c.radius_m},
                                    std::tuple{"restitution", 0.0, 1.0, &c.restitution},
                                    std::tuple{"aim_offset_m", 0.0, 2.0, &c.aim_offset_m}}) {
    if (Status s = read_range(j, key, min, max, *out, where); !s.ok()) return s.error();
  }
  if (j.contains("time_to_impact_s")) {
    if (j.contains("speed_m_s")) {
      return config_error(where, "give speed_m_s or time_to_impact_s, not both");
    }
    if (Status s = read_range(j, "time_to_impact_s", 0.05, 5.0, c.time_to_impact_s, where);
        !s.ok()) {
      return s.error();
    }
    c.use_time_to_impact = true;
  }
  if (j.contains("target")) {
    if (j.contains("height_m")) return config_error(where, "give height_m or target, not both");
    const auto& t = j["target"];
    if (!t.is_array() || t.empty()) {
      return config_error(where, "target must be a non-empty list of head, trunk, pelvis, legs");
    }
    for (const auto& name : t) {
      const auto region =
          name.is_string() ? region_from_string(name.get<std::string>()) : std::optional<Region>{};
      if (!region || *region == Region::kNone) {
        return config_error(
            where, "target: '" + name.dump() + "' is not one of head, trunk, pelvis, legs");
      }
      c.target.push_back(*region);
    }
  }
  for (auto [key, out] : {std::pair{"miss_share", &c.miss_share}, std::pair{"brawn", &c.brawn}}) {
    if (Status s = read_share(j, key, *out, where); !s.ok()) return s.error();
  }
  if (j.contains("vulnerability")) {
    const auto& v = j["vulnerability"];
    if (!v.is_object()) return config_error(where, "vulnerability must be an object");
    for (const auto& [key, value] : v.items()) {
      if (key == "threat_type") {
        if (!value.is_string())
          return config_error(where, "vulnerability.threat_type must be a string");
        c.vulnerability.threat_type = value.get<std::string>();
        continue;
      }
      const std::optional<Segment> segment = segment_from_name(key);
      if (!segment) return config_error(where, "vulnerability: unknown body part '" + key + "'");
      if (!value.is_number())
        return config_error(where, "vulnerability." + key + " must be a number");
      c.vulnerability.value[static_cast<size_t>(index_of(*segment))] = value.get<float>();
    }
    if (Status s = c.vulnerability.validate(); !s.ok())
      return config_error(where, s.error().message);
  }
  if (j.contains("character")) {
    const auto& ch = j["character"];
    if (!ch.is_object() || ch.size() != 1 || !(ch.contains("scale") || ch.contains("skeleton"))) {
      return config_error(where,
                          "character must be {\"scale\": s} or {\"skeleton\": \"model file\"}");
    }
    if (ch.contains("scale")) {
      if (!ch["scale"].is_number() || !(ch["scale"].get<double>() >= 0.3) ||
          !(ch["scale"].get<double>() <= 3.0)) {
        return config_error(where, "character.scale must be a number within [0.3, 3]");
      }
      c.character_scale = ch["scale"].get<double>();
    } else {
      if (!ch["skeleton"].is_string() || ch["skeleton"].get<std::string>().empty()) {
        return config_error(where, "character.skeleton must be a model file's path");
      }
      c.character_skeleton = ch["skeleton"].get<std::string>();
    }
  }
  return c;
}

Result<BakeConfig> load_bake_config(const std::filesystem::path& file) {
  auto bytes = read_file_bytes(file);
  if (!bytes.ok()) return bytes.error();
  std::string text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  return parse_bake_config(text, file.string());
}

TargetBands target_bands(const Library& library, const BodyModel& body) {
  const Skeleton& skeleton = library.skeleton();
  Pose pose(skeleton.joint_count());
  library.clip(library.idle_index()).sample(0.0f, pose);
  std::vector<Transform> joints(static_cast<size_t>(skeleton.joint_count()));
  local_to_model(skeleton, pose, joints);
  std::array<Transform, kSegmentCount> segments;
  segment_transforms(body, joints, segments);
  TargetBands bands;
  for (Range& r : bands.region) r = {1e9, -1e9};
  for (size_t i = 0; i < kSegmentCount; ++i) {
    const Segment segment = static_cast<Segment>(i);
    const Capsule& capsule = body.segment(segment).capsule;
    Range& r = bands.region[static_cast<size_t>(region_of(segment)) - 1];
    for (float end : {-capsule.half_length, capsule.half_length}) {
      const double y = segments[i].apply(Vec3(0.0f, end, 0.0f)).y();
      r.lo = std::min(r.lo, y - capsule.radius);
      r.hi = std::max(r.hi, y + capsule.radius);
    }
  }
  for (Range& r : bands.region) r.lo = std::max(r.lo, 0.0);
  return bands;
}

Scenario sample_scenario(const BakeConfig& c, int64_t index, float idle_duration,
                         const TargetBands* bands, float size_scale) {
  SplitMix64 rng = SplitMix64::for_item(c.seed, static_cast<uint64_t>(index));
  const double azimuth = draw(rng, c.azimuth_deg) * std::numbers::pi / 180.0;
  const double distance = draw(rng, c.distance_m);
  double height = 0.0;
  if (c.target.empty() || bands == nullptr) {
    height = draw(rng, c.height_m);
  } else {
    const Region region = c.target[rng.next() % c.target.size()];
    height = draw(rng, bands->region[static_cast<size_t>(region) - 1]);
  }
  // One draw either way, so that a config without the key samples what it always did.
  const double speed =
      c.use_time_to_impact ? distance / draw(rng, c.time_to_impact_s) : draw(rng, c.speed_m_s);
  const bool wide = rng.uniform(0.0, 1.0) < c.miss_share;
  const double offset = wide ? rng.uniform(0.4, 1.2) * (rng.uniform(0.0, 1.0) < 0.5 ? -1 : 1)
                             : draw(rng, c.aim_offset_m) * (rng.uniform(0.0, 1.0) < 0.5 ? -1 : 1);
  Scenario s;
  s.ball.mass = static_cast<float>(draw(rng, c.mass_kg));
  s.ball.radius = static_cast<float>(draw(rng, c.radius_m));
  s.ball.restitution = static_cast<float>(draw(rng, c.restitution));
  s.start_phase = static_cast<float>(rng.uniform(0.0, 1.0)) * idle_duration;
  const Vec3 dir(static_cast<float>(std::sin(azimuth)), 0.0f,
                 static_cast<float>(std::cos(azimuth)));
  const Vec3 side(dir.z(), 0.0f, -dir.x());
  // Heights and aim errors are the full-size character's (bands are the body's own already):
  // a child is thrown at its own head, as closely as a man is.
  const float body_scale = bands != nullptr && !c.target.empty() ? 1.0f : size_scale;
  const Vec3 aim(0.0f, static_cast<float>(height) * body_scale, 0.0f);
  const Vec3 target = aim + static_cast<float>(offset) * size_scale * side;
  // Thrown from about shoulder height of a thrower, aimed with gravity.
  const Vec3 from = Vec3(0.0f, 1.5f, 0.0f) + static_cast<float>(distance) * dir;
  const float t = static_cast<float>(distance / speed);
  s.ball.position = from;
  s.ball.velocity = (target - from) / t + Vec3(0.0f, 0.5f * kGravity * t, 0.0f);
  s.impact_time = t;
  s.duration = std::min(t + 0.6f, 3.0f);
  return s;
}

}  // namespace flinch::tools
