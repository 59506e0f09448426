// SPDX-License-Identifier: MIT
#include "runtime/io/classifier_archive.h"

#include <array>

#include "runtime/io/archive.h"

namespace flinch {
namespace {

constexpr FourCC kMagic("FCLS");
constexpr FourCC kSchemaTag("SCHM");
constexpr FourCC kScalingTag("SCAL");
constexpr FourCC kKernelTag("KERN");
constexpr FourCC kClassesTag("CLAS");
constexpr FourCC kVectorsTag("SVEC");
constexpr FourCC kCoefficientsTag("COEF");
constexpr FourCC kRhoTag("RHOS");
constexpr FourCC kLibraryTag("LIBR");
constexpr FourCC kStatsTag("STAT");
constexpr FourCC kResponseTag("RESP");
constexpr std::array<FourCC, 10> kTags = {kSchemaTag,  kScalingTag,      kKernelTag, kClassesTag,
                                          kVectorsTag, kCoefficientsTag, kRhoTag,    kLibraryTag,
                                          kStatsTag,   kResponseTag};

Error prefixed(const Error& e) {
  const ErrorCode code = e.code == ErrorCode::kInvalidArgument ? ErrorCode::kCorruptData : e.code;
  return Error{code, "classifier archive: " + e.message};
}

void put_doubles(ArchiveWriter& w, const std::vector<double>& v) {
  w.put_u32(static_cast<uint32_t>(v.size()));
  for (double x : v) w.put_f64(x);
}

bool get_doubles(ChunkCursor& c, std::vector<double>& out, std::string_view what) {
  uint32_t n = 0;
  if (!c.get_count(n, 8, what)) return false;
  out.resize(n);
  for (double& x : out) {
    if (!c.get_f64(x, what)) return false;
  }
  return true;
}

// The header's version field (little endian); only called once open() has read the header.
uint32_t stored_version(std::span<const std::byte> bytes) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) {
    v |= static_cast<uint32_t>(bytes[kArchiveVersionOffset + i]) << (8 * i);
  }
  return v;
}

// The RESP chunk, field by field in ResponseModel's order: the ragdoll (its scalars, the joint
// limits switch, then a count and one servo/strength pair per segment), the vulnerability table
// (threat type, a count and one value per segment), the damage settings, the transition timing,
// then step, sweep margin and lead time. Every float is stored as its bits.
void put_response_model(ArchiveWriter& w, const ResponseModel& m) {
  const RagdollDef& r = m.ragdoll;
  for (float v : {r.servo_time, r.root_servo, r.root_force, r.root_torque, r.impact_gain_scale,
                  r.recovery_time, r.limit_margin_deg}) {
    w.put_f32(v);
  }
  w.put_bool(r.joint_limits);
  w.put_u32(static_cast<uint32_t>(r.joints.size()));
  for (const JointGain& g : r.joints) {
    w.put_f32(g.servo);
    w.put_f32(g.strength);
  }
  w.put_string(m.vulnerability.threat_type);
  w.put_u32(static_cast<uint32_t>(m.vulnerability.value.size()));
  for (float v : m.vulnerability.value) w.put_f32(v);
  w.put_f32(m.damage.brawn);
  w.put_f32(m.damage.reference_speed);
  const TransitionTiming& t = m.timing;
  for (float v : {t.balance_time, t.blend_time, t.balance_fraction, t.apex_at, t.min_time_scale,
                  t.max_time_scale, t.step_threshold_m, t.step_lift_m}) {
    w.put_f32(v);
  }
  w.put_f32(m.step);
  w.put_f32(m.sweep_margin);
  w.put_f32(m.lead_time);
  w.put_bool(r.pushable);
  w.put_f32(r.ground_friction);
  const StanceDef& st = m.stance;
  for (float v : {st.plant_height, st.plant_speed, st.step_after_feet, st.max_step_legs,
                  st.step_time, st.step_height, st.watch_time}) {
    w.put_f32(v);
  }
  w.put_u32(static_cast<uint32_t>(st.max_steps));
}

// A per-segment table's count must be the body model's segment count.
bool get_segment_count(ChunkCursor& c, std::string_view what) {
  uint32_t n = 0;
  if (!c.get_u32(n, what)) return false;
  if (n != kSegmentCount) {
    return c.fail(std::string(what) + " is " + std::to_string(n) + "; it must be " +
                  std::to_string(kSegmentCount) + " (one per body segment)");
  }
  return true;
}

bool get_stance(ChunkCursor& c, StanceDef& st) {
  uint32_t max_steps = 0;
  if (!c.get_finite_f32(st.plant_height, "stance plant_height") ||
      !c.get_finite_f32(st.plant_speed, "stance plant_speed") ||
      !c.get_finite_f32(st.step_after_feet, "stance step_after_feet") ||
      !c.get_finite_f32(st.max_step_legs, "stance max_step_legs") ||
      !c.get_finite_f32(st.step_time, "stance step_time") ||
      !c.get_finite_f32(st.step_height, "stance step_height") ||
      !c.get_finite_f32(st.watch_time, "stance watch_time") ||
      !c.get_u32(max_steps, "stance max_steps")) {
    return false;
  }
  if (max_steps > 8)
    return c.fail("stance max_steps is " + std::to_string(max_steps) + "; at most 8");
  st.max_steps = static_cast<int>(max_steps);
  return true;
}

// Version 2 ends after the lead time: its body was held in place (RagdollDef::pushable off, the
// pushable body's other settings at their defaults, which nothing reads while it is off).
bool get_pushable_body(ChunkCursor& c, ResponseModel& m, uint32_t version) {
  if (version < static_cast<uint32_t>(ClassifierFormatVersion::kV3)) {
    m.ragdoll.pushable = false;
    return true;
  }
  return c.get_bool(m.ragdoll.pushable, "ragdoll pushable") &&
         c.get_finite_f32(m.ragdoll.ground_friction, "ragdoll ground_friction") &&
         get_stance(c, m.stance);
}

bool get_response_model(ChunkCursor& c, ResponseModel& m, uint32_t version) {
  RagdollDef& r = m.ragdoll;
  if (!c.get_finite_f32(r.servo_time, "ragdoll servo_time") ||
      !c.get_finite_f32(r.root_servo, "ragdoll root_servo") ||
      !c.get_finite_f32(r.root_force, "ragdoll root_force") ||
      !c.get_finite_f32(r.root_torque, "ragdoll root_torque") ||
      !c.get_finite_f32(r.impact_gain_scale, "ragdoll impact_gain_scale") ||
      !c.get_finite_f32(r.recovery_time, "ragdoll recovery_time") ||
      !c.get_finite_f32(r.limit_margin_deg, "ragdoll limit_margin_deg") ||
      !c.get_bool(r.joint_limits, "ragdoll joint_limits") ||
      !get_segment_count(c, "ragdoll joint gain count")) {
    return false;
  }
  for (JointGain& g : r.joints) {
    if (!c.get_finite_f32(g.servo, "ragdoll joint servo") ||
        !c.get_finite_f32(g.strength, "ragdoll joint strength")) {
      return false;
    }
  }
  if (!c.get_string(m.vulnerability.threat_type, "vulnerability threat type") ||
      !get_segment_count(c, "vulnerability value count")) {
    return false;
  }
  for (float& v : m.vulnerability.value) {
    if (!c.get_finite_f32(v, "vulnerability value")) return false;
  }
  TransitionTiming& t = m.timing;
  return c.get_finite_f32(m.damage.brawn, "brawn") &&
         c.get_finite_f32(m.damage.reference_speed, "damage reference_speed") &&
         c.get_finite_f32(t.balance_time, "timing balance_time") &&
         c.get_finite_f32(t.blend_time, "timing blend_time") &&
         c.get_finite_f32(t.balance_fraction, "timing balance_fraction") &&
         c.get_finite_f32(t.apex_at, "timing apex_at") &&
         c.get_finite_f32(t.min_time_scale, "timing min_time_scale") &&
         c.get_finite_f32(t.max_time_scale, "timing max_time_scale") &&
         c.get_finite_f32(t.step_threshold_m, "timing step_threshold_m") &&
         c.get_finite_f32(t.step_lift_m, "timing step_lift_m") &&
         c.get_finite_f32(m.step, "physics step") &&
         c.get_finite_f32(m.sweep_margin, "sweep margin") &&
         c.get_finite_f32(m.lead_time, "lead time") && get_pushable_body(c, m, version);
}

const ArchiveChunk* single(const ArchiveReader& r, FourCC tag, Error& error) {
  if (r.count_chunks(tag) != 1) {
    error = Error{ErrorCode::kCorruptData, "needs exactly one " + tag.to_string() + " chunk"};
    return nullptr;
  }
  return r.find_chunk(tag);
}

}  // namespace

std::vector<std::byte> save_classifier(const ClassifierArchive& a) {
  ArchiveWriter w(kMagic, static_cast<uint32_t>(ClassifierFormatVersion::kCurrent));
  w.begin_chunk(kSchemaTag);
  w.put_u32(static_cast<uint32_t>(a.def.feature_names.size()));
  for (const std::string& n : a.def.feature_names) w.put_string(n);
  w.end_chunk();
  w.begin_chunk(kScalingTag);
  put_doubles(w, a.def.scaling.lo);
  put_doubles(w, a.def.scaling.hi);
  w.end_chunk();
  w.begin_chunk(kKernelTag);
  w.put_f64(a.def.kernel.gamma);
  w.put_f64(a.def.kernel.coef0);
  w.put_u32(static_cast<uint32_t>(a.def.kernel.degree));
  w.end_chunk();
  w.begin_chunk(kClassesTag);
  w.put_u32(static_cast<uint32_t>(a.def.labels.size()));
  for (size_t i = 0; i < a.def.labels.size(); ++i) {
    w.put_i32(a.def.labels[i]);
    w.put_i32(a.def.class_sv_counts[i]);
    w.put_string(a.class_names[i]);
  }
  w.end_chunk();
  w.begin_chunk(kVectorsTag);
  put_doubles(w, a.def.support_vectors);
  w.end_chunk();
  w.begin_chunk(kCoefficientsTag);
  put_doubles(w, a.def.coefficients);
  w.end_chunk();
  w.begin_chunk(kRhoTag);
  put_doubles(w, a.def.rho);
  w.end_chunk();
  w.begin_chunk(kLibraryTag);
  w.put_u64(a.library_checksum);
  w.end_chunk();
  w.begin_chunk(kStatsTag);
  w.put_u32(static_cast<uint32_t>(a.stats.size()));
  for (const auto& [key, value] : a.stats) {
    w.put_string(key);
    w.put_f64(value);
  }
  w.end_chunk();
  w.begin_chunk(kResponseTag);
  put_response_model(w, a.response_model);
  w.end_chunk();
  return w.finish();
}

Result<ClassifierArchive> load_classifier(std::span<const std::byte> bytes) {
  auto reader = ArchiveReader::open(bytes, kMagic, kClassifierVersionsRead);
  if (!reader.ok()) {
    if (reader.error().code == ErrorCode::kWrongVersion &&
        stored_version(bytes) == static_cast<uint32_t>(ClassifierFormatVersion::kV1)) {
      // The reader's message names the version; say what the retired version lacks.
      return prefixed(Error{reader.error().code,
                            reader.error().message +
                                "; a version 1 classifier carries no response model (the physics "
                                "and damage it was labelled with): re-bake it with flinch-bake "
                                "from its config"});
    }
    return prefixed(reader.error());
  }
  if (Status s = reader->refuse_unknown_tags(kTags); !s.ok()) return prefixed(s.error());
  ClassifierArchive a;
  Error error;
  auto read = [&](FourCC tag, auto parse) -> bool {
    const ArchiveChunk* chunk = single(*reader, tag, error);
    if (chunk == nullptr) return false;
    ChunkCursor c(*chunk);
    if (!parse(c) || !c.expect_end()) {
      if (!c.ok()) error = c.error();
      return false;
    }
    return true;
  };
  const bool ok =
      read(kSchemaTag,
           [&](ChunkCursor& c) {
             uint32_t n = 0;
             if (!c.get_count(n, 4, "feature count")) return false;
             a.def.feature_names.resize(n);
             for (std::string& name : a.def.feature_names) {
               if (!c.get_string(name, "feature name")) return false;
             }
             return true;
           }) &&
      read(kScalingTag,
           [&](ChunkCursor& c) {
             return get_doubles(c, a.def.scaling.lo, "scaling low") &&
                    get_doubles(c, a.def.scaling.hi, "scaling high");
           }) &&
      read(kKernelTag,
           [&](ChunkCursor& c) {
             uint32_t degree = 0;
             if (!c.get_f64(a.def.kernel.gamma, "gamma") ||
                 !c.get_f64(a.def.kernel.coef0, "coef0") || !c.get_u32(degree, "degree")) {
               return false;
             }
             if (degree < 1 || degree > 10) return c.fail("degree must be within [1, 10]");
             a.def.kernel.degree = static_cast<int>(degree);
             return true;
           }) &&
      read(kClassesTag,
           [&](ChunkCursor& c) {
             uint32_t k = 0;
             if (!c.get_count(k, 12, "class count")) return false;
             for (uint32_t i = 0; i < k; ++i) {
               int32_t label = 0, count = 0;
               std::string name;
               if (!c.get_i32(label, "class label") || !c.get_i32(count, "support-vector count") ||
                   !c.get_string(name, "class name")) {
                 return false;
               }
               a.def.labels.push_back(label);
               a.def.class_sv_counts.push_back(count);
               a.class_names.push_back(std::move(name));
             }
             return true;
           }) &&
      read(kVectorsTag,
           [&](ChunkCursor& c) {
             return get_doubles(c, a.def.support_vectors, "support vectors");
           }) &&
      read(kCoefficientsTag,
           [&](ChunkCursor& c) { return get_doubles(c, a.def.coefficients, "coefficients"); }) &&
      read(kRhoTag, [&](ChunkCursor& c) { return get_doubles(c, a.def.rho, "rho"); }) &&
      read(kLibraryTag,
           [&](ChunkCursor& c) { return c.get_u64(a.library_checksum, "library checksum"); }) &&
      read(kStatsTag,
           [&](ChunkCursor& c) {
             uint32_t n = 0;
             if (!c.get_count(n, 12, "statistics count")) return false;
             for (uint32_t i = 0; i < n; ++i) {
               std::string key;
               double value = 0.0;
               if (!c.get_string(key, "statistic name") || !c.get_f64(value, "statistic value"))
                 return false;
               a.stats.emplace_back(std::move(key), value);
             }
             return true;
           }) &&
      read(kResponseTag, [&](ChunkCursor& c) {
        return get_response_model(c, a.response_model, reader->version());
      });
  if (!ok) return prefixed(error);
  if (Status s = a.def.validate(); !s.ok()) return prefixed(s.error());
  if (Status s = a.response_model.validate(); !s.ok()) return prefixed(s.error());
  return a;
}

}  // namespace flinch
