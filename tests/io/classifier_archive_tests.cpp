// SPDX-License-Identifier: MIT
// The classifier archive's response model (RESP, format version 3): every field round trips bit
// for bit, the retired version 1 (tests/data/golden/classifier_v1.fcls, the default classifier as
// shipped before the chunk existed) is refused with its version and the advice to re-bake,
// version 2 reads as the body held in place it was labelled on, and
// malformed or hostile model bytes give an error naming the field, never a crash.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "runtime/io/archive.h"
#include "runtime/io/classifier_archive.h"
#include "tests/support/default_library.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

using Bytes = std::vector<std::byte>;

bool contains(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

// A model in which every field differs from its default, so that a field written or read in the
// wrong place, or not at all, shows.
ResponseModel unusual_model() {
  ResponseModel m;
  RagdollDef& r = m.ragdoll;
  r.servo_time = 3.0f / 240.0f;
  r.root_servo = 0.45f;
  r.root_force = 3500.0f;
  r.root_torque = 1400.0f;
  r.impact_gain_scale = 0.2f;
  r.recovery_time = 0.4f;
  r.limit_margin_deg = 12.0f;
  r.joint_limits = false;
  for (size_t i = 0; i < r.joints.size(); ++i) {
    r.joints[i].servo = 0.3f + 0.01f * static_cast<float>(i);
    r.joints[i].strength = 100.0f + 7.0f * static_cast<float>(i);
  }
  m.vulnerability.threat_type = "snowball";
  for (size_t i = 0; i < m.vulnerability.value.size(); ++i) {
    m.vulnerability.value[i] = 0.05f * static_cast<float>(i + 1);
  }
  m.vulnerability.value[static_cast<size_t>(index_of(Segment::kHead))] = 5.0f;
  m.damage.brawn = 0.0f;
  m.damage.reference_speed = 15.0f;
  TransitionTiming& t = m.timing;
  t.balance_time = 0.12f;
  t.blend_time = 0.3f;
  t.balance_fraction = 0.8f;
  t.apex_at = 0.5f;
  t.min_time_scale = 0.7f;
  t.max_time_scale = 1.5f;
  t.step_threshold_m = 0.02f;
  t.step_lift_m = 0.05f;
  m.step = 1.0f / 120.0f;
  m.sweep_margin = 0.1f;
  m.lead_time = 0.05f;
  r.pushable = true;
  r.ground_friction = 0.7f;
  StanceDef& st = m.stance;
  st.plant_height = 0.025f;
  st.plant_speed = 0.3f;
  st.step_after_feet = 1.5f;
  st.max_step_legs = 0.8f;
  st.step_time = 0.4f;
  st.step_height = 0.1f;
  st.watch_time = 0.5f;
  st.max_steps = 3;
  return m;
}

// The smallest classifier that validates, with `model`.
ClassifierArchive tiny_archive(const ResponseModel& model) {
  ClassifierArchive a;
  a.def.feature_names = {"height", "speed"};
  a.def.scaling.lo = {0.0, 2.0};
  a.def.scaling.hi = {2.0, 30.0};
  a.def.kernel = PolyKernel{0.5, 1.0, 3};
  a.def.labels = {-1, 4};
  a.def.class_sv_counts = {1, 1};
  a.def.support_vectors = {0.1, -0.2, 0.3, 0.9};
  a.def.coefficients = {1.0, -1.0};
  a.def.rho = {0.1};
  a.class_names = {"keep_idling", "duck_head_front_mild"};
  a.library_checksum = 0x0123456789abcdefull;
  a.stats = {{"observations", 2.0}};
  a.response_model = model;
  return a;
}

uint32_t bits(float v) {
  uint32_t b = 0;
  std::memcpy(&b, &v, 4);
  return b;
}

// Bit-for-bit equality of every field (NaN-free models, so bits are the honest comparison).
void check_same_model(const ResponseModel& a, const ResponseModel& b) {
  const RagdollDef &ra = a.ragdoll, &rb = b.ragdoll;
  CHECK(bits(ra.servo_time) == bits(rb.servo_time));
  CHECK(bits(ra.root_servo) == bits(rb.root_servo));
  CHECK(bits(ra.root_force) == bits(rb.root_force));
  CHECK(bits(ra.root_torque) == bits(rb.root_torque));
  CHECK(bits(ra.impact_gain_scale) == bits(rb.impact_gain_scale));
  CHECK(bits(ra.recovery_time) == bits(rb.recovery_time));
  CHECK(bits(ra.limit_margin_deg) == bits(rb.limit_margin_deg));
  CHECK(ra.joint_limits == rb.joint_limits);
  for (size_t i = 0; i < ra.joints.size(); ++i) {
    CHECK(bits(ra.joints[i].servo) == bits(rb.joints[i].servo));
    CHECK(bits(ra.joints[i].strength) == bits(rb.joints[i].strength));
  }
  CHECK(a.vulnerability.threat_type == b.vulnerability.threat_type);
  for (size_t i = 0; i < a.vulnerability.value.size(); ++i) {
    CHECK(bits(a.vulnerability.value[i]) == bits(b.vulnerability.value[i]));
  }
  CHECK(bits(a.damage.brawn) == bits(b.damage.brawn));
  CHECK(bits(a.damage.reference_speed) == bits(b.damage.reference_speed));
  const TransitionTiming &ta = a.timing, &tb = b.timing;
  CHECK(bits(ta.balance_time) == bits(tb.balance_time));
  CHECK(bits(ta.blend_time) == bits(tb.blend_time));
  CHECK(bits(ta.balance_fraction) == bits(tb.balance_fraction));
  CHECK(bits(ta.apex_at) == bits(tb.apex_at));
  CHECK(bits(ta.min_time_scale) == bits(tb.min_time_scale));
  CHECK(bits(ta.max_time_scale) == bits(tb.max_time_scale));
  CHECK(bits(ta.step_threshold_m) == bits(tb.step_threshold_m));
  CHECK(bits(ta.step_lift_m) == bits(tb.step_lift_m));
  CHECK(bits(a.step) == bits(b.step));
  CHECK(bits(a.sweep_margin) == bits(b.sweep_margin));
  CHECK(bits(a.lead_time) == bits(b.lead_time));
  CHECK(ra.pushable == rb.pushable);
  CHECK(bits(ra.ground_friction) == bits(rb.ground_friction));
  const StanceDef &sa = a.stance, &sb = b.stance;
  for (auto field : {&StanceDef::plant_height, &StanceDef::plant_speed, &StanceDef::step_after_feet,
                     &StanceDef::max_step_legs, &StanceDef::step_time, &StanceDef::step_height,
                     &StanceDef::watch_time}) {
    CHECK(bits(sa.*field) == bits(sb.*field));
  }
  CHECK(sa.max_steps == sb.max_steps);
}

// The archive's RESP chunk.
ArchiveChunk response_chunk(const Bytes& bytes) {
  auto reader = ArchiveReader::open(bytes, "FCLS", std::array<uint32_t, 1>{3});
  REQUIRE(reader.ok());
  const ArchiveChunk* chunk = reader->find_chunk("RESP");
  REQUIRE(chunk != nullptr);
  return *chunk;
}

// Overwrites the float at `offset` and reseals, so that only the field parsers and the model's
// validation can refuse it.
Bytes with_float_at(Bytes bytes, size_t offset, float v) {
  const uint32_t b = bits(v);
  for (size_t i = 0; i < 4; ++i) bytes[offset + i] = static_cast<std::byte>((b >> (8 * i)) & 0xffu);
  reseal_archive(bytes);
  return bytes;
}

}  // namespace

TEST_SUITE("io") {
  TEST_CASE("classifier archive v3: every field of the response model round trips bit for bit") {
    const ResponseModel model = unusual_model();
    REQUIRE_OK(model.validate());
    const Bytes bytes = save_classifier(tiny_archive(model));
    auto loaded = load_classifier(bytes);
    REQUIRE_OK(loaded);
    check_same_model(loaded->response_model, model);
    CHECK(save_classifier(*loaded) == bytes);
    // And the default model too (what a classifier of the default config carries).
    auto defaults = load_classifier(save_classifier(tiny_archive(ResponseModel{})));
    REQUIRE_OK(defaults);
    check_same_model(defaults->response_model, ResponseModel{});
  }

  TEST_CASE("golden classifier_v1.fcls (no response model) is refused with its version") {
    const Bytes v1 = testing::read_source_file("tests/data/golden/classifier_v1.fcls");
    REQUIRE(v1.size() > kArchiveHeaderSize);
    // It is a sound archive of its version: only the version makes it unreadable.
    REQUIRE(ArchiveReader::open(v1, "FCLS", std::array<uint32_t, 1>{1}).ok());
    auto r = load_classifier(v1);
    REQUIRE(!r.ok());
    CHECK(r.error().code == ErrorCode::kWrongVersion);
    const std::string& m = r.error().message;
    INFO(m);
    CHECK(m.rfind("classifier archive: ", 0) == 0);
    CHECK(contains(m, "format version 1 is not accepted"));
    CHECK(contains(m, "reads version(s) 2, 3"));
    CHECK(contains(m, "re-bake"));
    CHECK(contains(m, "response model"));
  }

  TEST_CASE("a version 2 classifier reads as the body held in place it was labelled on") {
    // Version 2's RESP chunk is version 3's without its tail (the pushable body's settings:
    // a bool, the ground friction, seven stance floats and a count: 37 bytes).
    ResponseModel model = unusual_model();
    const Bytes v3 = save_classifier(tiny_archive(model));
    auto reader = ArchiveReader::open(v3, "FCLS", std::array<uint32_t, 1>{3});
    REQUIRE(reader.ok());
    ArchiveWriter w("FCLS", 2);
    for (const ArchiveChunk& c : reader->chunks()) {
      w.begin_chunk(c.tag);
      w.put_bytes(c.tag == FourCC("RESP") ? c.payload.first(c.payload.size() - 37) : c.payload);
      w.end_chunk();
    }
    auto v2 = load_classifier(w.finish());
    REQUIRE_OK(v2);
    model.ragdoll.pushable = false;
    model.ragdoll.ground_friction = RagdollDef{}.ground_friction;
    model.stance = StanceDef{};
    check_same_model(v2->response_model, model);
  }

  TEST_CASE("classifier archive v3: every truncation and bit flip of the model is refused") {
    const Bytes bytes = save_classifier(tiny_archive(unusual_model()));
    const ArchiveChunk chunk = response_chunk(bytes);
    for (size_t n = 0; n < bytes.size(); ++n) {
      const auto r = load_classifier(std::span<const std::byte>(bytes).first(n));
      REQUIRE(!r.ok());
      CHECK(r.error().message.rfind("classifier archive: ", 0) == 0);
    }
    // A truncated RESP chunk with a consistent frame and checksum: the chunk is rebuilt shorter.
    for (size_t keep = 0; keep < chunk.payload.size(); keep += 3) {
      ArchiveWriter w("FCLS", 3);
      auto reader = ArchiveReader::open(bytes, "FCLS", std::array<uint32_t, 1>{3});
      REQUIRE(reader.ok());
      for (const ArchiveChunk& c : reader->chunks()) {
        w.begin_chunk(c.tag);
        w.put_bytes(c.tag == FourCC("RESP") ? c.payload.first(keep) : c.payload);
        w.end_chunk();
      }
      const auto r = load_classifier(w.finish());
      REQUIRE(!r.ok());
      INFO(r.error().message);
      CHECK(contains(r.error().message, "classifier archive: "));
      CHECK(contains(r.error().message, "RESP"));
    }
    for (size_t i = chunk.offset; i < chunk.offset + chunk.payload.size(); ++i) {
      for (int bit = 0; bit < 8; ++bit) {
        Bytes flipped = bytes;
        flipped[i] ^= std::byte{static_cast<uint8_t>(1u << bit)};
        CHECK(!load_classifier(flipped).ok());  // the checksum
      }
    }
  }

  TEST_CASE("classifier archive v3: resealed model bytes load valid or fail with a message") {
    // With the checksum recomputed, every bit of the RESP chunk reaches the field parsers and
    // ResponseModel::validate: the result is a valid model or an error, never a crash.
    const Bytes bytes = save_classifier(tiny_archive(ResponseModel{}));
    const ArchiveChunk chunk = response_chunk(bytes);
    int refused = 0, loaded_count = 0;
    for (size_t i = chunk.offset; i < chunk.offset + chunk.payload.size(); ++i) {
      for (int bit = 0; bit < 8; ++bit) {
        Bytes b = bytes;
        b[i] ^= std::byte{static_cast<uint8_t>(1u << bit)};
        reseal_archive(b);
        auto loaded = load_classifier(b);
        if (loaded.ok()) {
          ++loaded_count;
          CHECK(loaded->response_model.validate().ok());
        } else {
          ++refused;
          CHECK(loaded.error().message.rfind("classifier archive: ", 0) == 0);
        }
      }
    }
    CHECK(refused > 0);
    MESSAGE(refused << " resealed model flips refused, " << loaded_count << " loaded");
  }

  TEST_CASE("classifier archive v3: hostile model values with a valid checksum name the field") {
    const Bytes bytes = save_classifier(tiny_archive(ResponseModel{}));
    const ArchiveChunk chunk = response_chunk(bytes);
    // Offsets in the RESP payload (see put_response_model): 7 ragdoll floats, the joint-limits
    // byte, the joint count, 16 servo/strength pairs, the threat type "ball" (4 + 4 bytes), the
    // value count, 16 values, brawn, reference speed, 8 timing floats, step, margin, lead.
    const size_t joints = 7 * 4 + 1 + 4;
    const size_t threat = joints + kSegmentCount * 8;
    const size_t values = threat + 8 + 4;
    const size_t brawn = values + kSegmentCount * 4;
    const size_t step = brawn + 8 + 8 * 4;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    struct Case {
      size_t at;
      float value;
      const char* expected;
    };
    const Case cases[] = {
        {0, 0.0f, "ragdoll servo_time"},
        {0, nan, "ragdoll servo_time"},
        {5 * 4, -1.0f, "ragdoll recovery_time"},
        {joints, 2.0f, "ragdoll joint gain of"},
        {values + 4 * static_cast<size_t>(index_of(Segment::kHead)), 11.0f, "head"},
        {values, std::numeric_limits<float>::infinity(), "vulnerability value"},
        {brawn, 1.5f, "brawn"},
        {brawn + 4, 0.0f, "reference_speed"},
        {brawn + 8 + 4, 5.0f, "blend_time"},
        {step, 1.0f / 10.0f, "step must be within"},
        {step + 4, 0.9f, "sweep_margin"},
        {step + 8, -0.1f, "lead_time"},
    };
    for (const Case& c : cases) {
      auto r = load_classifier(with_float_at(bytes, chunk.offset + c.at, c.value));
      REQUIRE(!r.ok());
      INFO(r.error().message);
      CHECK(r.error().code == ErrorCode::kCorruptData);
      CHECK(contains(r.error().message, "classifier archive: "));
      CHECK(contains(r.error().message, c.expected));
    }
    // A joint count that is not one per segment.
    Bytes count = bytes;
    count[chunk.offset + 7 * 4 + 1] = std::byte{15};
    reseal_archive(count);
    auto r = load_classifier(count);
    REQUIRE(!r.ok());
    CHECK(contains(r.error().message, "ragdoll joint gain count is 15; it must be 16"));
  }

  TEST_CASE("classifier archive v3: a missing or doubled RESP chunk is refused") {
    const Bytes bytes = save_classifier(tiny_archive(ResponseModel{}));
    auto reader = ArchiveReader::open(bytes, "FCLS", std::array<uint32_t, 1>{3});
    REQUIRE(reader.ok());
    for (int resp_copies : {0, 2}) {
      ArchiveWriter w("FCLS", 3);
      for (const ArchiveChunk& c : reader->chunks()) {
        const int copies = c.tag == FourCC("RESP") ? resp_copies : 1;
        for (int k = 0; k < copies; ++k) {
          w.begin_chunk(c.tag);
          w.put_bytes(c.payload);
          w.end_chunk();
        }
      }
      auto r = load_classifier(w.finish());
      REQUIRE(!r.ok());
      INFO(r.error().message);
      CHECK(contains(r.error().message, "needs exactly one 'RESP' chunk"));
    }
  }
}

}  // namespace flinch
