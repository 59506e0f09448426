// SPDX-License-Identifier: MIT
// The .flib clip library archive: a committed golden file that must keep loading and re-save
// byte for byte, and the refusal of every truncation, bit flip and hostile field.
//
// The golden file is written by the first test case below when FLINCH_REGENERATE_GOLDEN=1 is set
// (do that only for a deliberate format change, together with a new LibraryFormatVersion);
// otherwise the committed file is read and checked.
#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory_resource>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "runtime/anim/humanoid.h"
#include "runtime/anim/library.h"
#include "runtime/io/archive.h"
#include "runtime/io/library_archive.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

using Bytes = std::vector<std::byte>;

const char* const kGoldenPath = FLINCH_TEST_DATA_DIR "/golden/library_v1.flib";

// ---- the golden library -------------------------------------------------------------------------

bool bits_equal(const Quat& a, const Quat& b) {
  return std::memcmp(a.coeffs().data(), b.coeffs().data(), 4 * sizeof(float)) == 0;
}

// Clip::build renormalises every rotation, and float normalisation is not idempotent: for about a
// third of unit quaternions the recomputed norm rounds to 1 ± 1 ulp and the result moves by an
// ulp. For the load -> save round trip to be byte-identical, every golden rotation is a fixed
// point of normalisation: the square root of its squared norm is exactly 1.0f in each order the
// four squares may be summed (scalar, or Eigen's 4-wide SIMD reduction), so normalized() returns
// it unchanged on any x86-64 build.
bool is_normalisation_fixed_point(const Quat& q) {
  const float x2 = q.x() * q.x(), y2 = q.y() * q.y(), z2 = q.z() * q.z(), w2 = q.w() * q.w();
  const float sums[3] = {((x2 + y2) + z2) + w2, (x2 + z2) + (y2 + w2), (x2 + y2) + (z2 + w2)};
  for (float s : sums) {
    if (std::sqrt(s) != 1.0f) return false;
  }
  return bits_equal(q.normalized(), q);
}

// A rotation of about `angle` rad about `axis`, nudged by 1e-6 rad steps to a normalisation fixed
// point (see above). Rotations about a coordinate axis have proved to be fixed points already, so
// the nudge is a safety net. Deterministic: fixed formulas, no randomness.
Quat stable_rotation(const Vec3& axis, float angle) {
  for (int step = 0; step < 1000; ++step) {
    const Quat q =
        Quat(Eigen::AngleAxisf(angle + 1e-6f * static_cast<float>(step), axis)).normalized();
    if (is_normalisation_fixed_point(q)) return q;
  }
  FAIL_CHECK("no normalisation fixed point near angle " << angle);
  return Quat::Identity();
}

size_t at(Role r) { return static_cast<size_t>(index_of(r)); }

void set_rotation(RawClip& clip, int frame, Role role, const Quat& q) {
  clip.rotations[static_cast<size_t>(frame) * kRoleCount + at(role)] = q;
}

RawClip still_clip(std::string name, float rate, int frames, const Vec3& root) {
  RawClip c;
  c.name = std::move(name);
  c.frame_rate = rate;
  c.root_translations.assign(static_cast<size_t>(frames), root);
  c.rotations.assign(static_cast<size_t>(frames) * kRoleCount, Quat::Identity());
  return c;
}

RawClip idle_clip(const Vec3& pelvis) {
  RawClip c = still_clip("idle", 15.0f, 10, pelvis);
  c.looping = true;
  c.tags.action = "idle";
  c.tags.is_idle = true;
  for (int f = 0; f < c.frame_count(); ++f) {
    // Frame 9 repeats frame 0: a loop's last frame equals its first.
    const float phase = 2.0f * std::numbers::pi_v<float> * static_cast<float>(f % 9) / 9.0f;
    set_rotation(c, f, Role::kSpine, stable_rotation(kAxisLeft, 0.03f * std::sin(phase)));
    set_rotation(c, f, Role::kHead, stable_rotation(kUp, 0.05f * std::sin(phase + 1.0f)));
    c.root_translations[static_cast<size_t>(f)].y() += 0.005f * std::cos(phase);
  }
  return c;
}

RawClip duck_clip(const Vec3& pelvis) {
  RawClip c = still_clip("duck", 10.0f, 5, pelvis);
  c.tags = {Region::kHead, Direction::kFront, Intensity::kMild, "duck", 0.3f, true, false};
  for (int f = 0; f < c.frame_count(); ++f) {
    const float u = std::sin(std::numbers::pi_v<float> * static_cast<float>(f) / 6.0f);
    set_rotation(c, f, Role::kSpine, stable_rotation(kAxisLeft, 0.35f * u));
    set_rotation(c, f, Role::kChest, stable_rotation(kAxisLeft, 0.25f * u));
    set_rotation(c, f, Role::kNeck, stable_rotation(kAxisLeft, 0.30f * u));
    set_rotation(c, f, Role::kThighL, stable_rotation(kAxisLeft, -0.40f * u));
    set_rotation(c, f, Role::kThighR, stable_rotation(kAxisLeft, -0.40f * u));
    set_rotation(c, f, Role::kShinL, stable_rotation(kAxisLeft, 0.80f * u));
    set_rotation(c, f, Role::kShinR, stable_rotation(kAxisLeft, 0.80f * u));
    c.root_translations[static_cast<size_t>(f)] += Vec3(0.0f, -0.12f * u, -0.03f * u);
  }
  return c;
}

RawClip leg_lift_clip(const Vec3& pelvis) {
  RawClip c = still_clip("leg_lift_l", 12.0f, 4, pelvis);
  c.tags = {Region::kLegs, Direction::kFrontLeft, Intensity::kExaggerated, "leg_lift", 0.2f, false,
            false};
  for (int f = 0; f < c.frame_count(); ++f) {
    const float u = static_cast<float>(f) / 3.0f;
    set_rotation(c, f, Role::kThighL, stable_rotation(kAxisLeft, -1.0f * u));
    set_rotation(c, f, Role::kShinL, stable_rotation(kAxisLeft, 1.3f * u));
    set_rotation(c, f, Role::kFootL, stable_rotation(kAxisLeft, -0.3f * u));
    c.root_translations[static_cast<size_t>(f)].x() -= 0.02f * u;
  }
  return c;
}

RawLibrary golden_raw() {
  RawLibrary raw;
  raw.skeleton = make_canonical_skeleton(default_canonical_offsets(1.75f)).value().to_raw();
  const Vec3 pelvis = raw.skeleton.bind_local[0].translation;
  raw.clips = {idle_clip(pelvis), duck_clip(pelvis), leg_lift_clip(pelvis)};
  return raw;
}

Library golden_library() {
  auto library = Library::build(golden_raw());
  REQUIRE_OK(library);
  return std::move(library).value();
}

std::optional<Bytes> read_file(const char* path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  Bytes bytes;
  char c = 0;
  while (in.get(c)) bytes.push_back(static_cast<std::byte>(c));
  return bytes;
}

Bytes golden_bytes() {
  auto bytes = read_file(kGoldenPath);
  REQUIRE_MESSAGE(bytes.has_value(),
                  "cannot read " << kGoldenPath << " (regenerate: FLINCH_REGENERATE_GOLDEN=1)");
  return *bytes;
}

// ---- an independent encoder ---------------------------------------------------------------------
// Writes the .flib v1 layout field by field from raw data, straight from the format comment in
// library_archive.cpp and without any validation. It pins the layout (it must agree with
// save_library byte for byte) and crafts hostile archives whose checksum is right, so that each
// test reaches the check it aims at.

struct ClipTweaks {
  uint32_t extra_flags = 0;
  std::optional<uint32_t> frame_count;
  std::optional<uint8_t> is_idle_byte;
  bool trailing_byte = false;
};

void encode_skeleton(ArchiveWriter& w, const RawSkeleton& s) {
  w.begin_chunk("SKEL");
  w.put_u32(static_cast<uint32_t>(s.names.size()));
  for (size_t j = 0; j < s.names.size(); ++j) {
    w.put_string(s.names[j]);
    w.put_i32(s.parents[j]);
    w.put_quat(s.bind_local[j].rotation);
    w.put_vec3(s.bind_local[j].translation);
  }
  w.end_chunk();
}

void encode_clip(ArchiveWriter& w, const RawClip& c, const ClipTweaks& tweaks = {}) {
  w.begin_chunk("CLIP");
  w.put_string(c.name);
  w.put_f32(c.frame_rate);
  w.put_u32((c.looping ? 1u : 0u) | tweaks.extra_flags);
  w.put_u32(tweaks.frame_count.value_or(static_cast<uint32_t>(c.root_translations.size())));
  w.put_u8(static_cast<uint8_t>(c.tags.region));
  w.put_u8(static_cast<uint8_t>(c.tags.direction));
  w.put_u8(static_cast<uint8_t>(c.tags.intensity));
  w.put_string(c.tags.action);
  w.put_f32(c.tags.apex_time);
  w.put_u8(c.tags.ends_at_stance ? 1 : 0);
  w.put_u8(tweaks.is_idle_byte.value_or(c.tags.is_idle ? 1 : 0));
  for (const Vec3& p : c.root_translations) w.put_vec3(p);
  for (const Quat& q : c.rotations) w.put_quat(q);
  if (tweaks.trailing_byte) w.put_u8(0);
  w.end_chunk();
}

Bytes encode(const RawLibrary& raw, uint32_t version = 1) {
  ArchiveWriter w("FLIB", version);
  encode_skeleton(w, raw.skeleton);
  for (const RawClip& c : raw.clips) encode_clip(w, c);
  return w.finish();
}

// ---- helpers ------------------------------------------------------------------------------------

void patch_u32(Bytes& bytes, size_t offset, uint32_t v) {
  for (size_t i = 0; i < 4; ++i) bytes[offset + i] = static_cast<std::byte>((v >> (8 * i)) & 0xffu);
}

bool contains(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

// Loads `bytes`, requires a refusal with `code`, and returns the message.
std::string refusal(const Bytes& bytes, ErrorCode code = ErrorCode::kCorruptData) {
  auto library = load_library(bytes);
  REQUIRE_FALSE(library.ok());
  CHECK(library.error().code == code);
  CHECK(library.error().message.starts_with("library archive: "));
  return library.error().message;
}

// Counts the bytes allocated through it, so a test can see where a library's memory comes from.
class CountingResource : public std::pmr::memory_resource {
 public:
  size_t allocated = 0;

 private:
  void* do_allocate(size_t bytes, size_t align) override {
    allocated += bytes;
    return std::pmr::new_delete_resource()->allocate(bytes, align);
  }
  void do_deallocate(void* p, size_t bytes, size_t align) override {
    std::pmr::new_delete_resource()->deallocate(p, bytes, align);
  }
  bool do_is_equal(const memory_resource& other) const noexcept override { return this == &other; }
};

}  // namespace

TEST_SUITE("io") {
  TEST_CASE("golden library_v1.flib: regenerate when FLINCH_REGENERATE_GOLDEN=1") {
    const char* regenerate = std::getenv("FLINCH_REGENERATE_GOLDEN");
    if (regenerate == nullptr || std::string_view(regenerate) != "1") return;
    const Bytes bytes = save_library(golden_library());
    std::filesystem::create_directories(std::filesystem::path(kGoldenPath).parent_path());
    std::ofstream out(kGoldenPath, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    REQUIRE(out.good());
    MESSAGE("wrote " << bytes.size() << " bytes to " << std::string(kGoldenPath));
  }

  TEST_CASE("golden library_v1.flib loads with the generated contents") {
    const Bytes golden = golden_bytes();
    CHECK(golden.size() < 8192);  // keeps the every-bit-flip test fast
    auto loaded = load_library(golden);
    REQUIRE_OK(loaded);
    const Library expected = golden_library();
    REQUIRE(loaded->clip_count() == 3);
    CHECK(loaded->skeleton().is_canonical());
    CHECK(loaded->idle_index() == 0);
    CHECK(loaded->clip(0).name() == "idle");
    CHECK(loaded->clip(0).looping());
    CHECK(loaded->clip(0).frame_count() == 10);
    CHECK(loaded->clip(0).tags().is_idle);
    const Clip& duck = loaded->clip(1);
    CHECK(duck.name() == "duck");
    CHECK(duck.frame_count() == 5);
    CHECK(duck.frame_rate() == 10.0f);
    CHECK(duck.tags().region == Region::kHead);
    CHECK(duck.tags().direction == Direction::kFront);
    CHECK(duck.tags().intensity == Intensity::kMild);
    CHECK(duck.tags().action == "duck");
    CHECK(duck.tags().apex_time == 0.3f);
    CHECK(duck.tags().ends_at_stance);
    CHECK_FALSE(duck.looping());
    const Clip& lift = loaded->clip(2);
    CHECK(lift.name() == "leg_lift_l");
    CHECK(lift.frame_count() == 4);
    CHECK(lift.tags().region == Region::kLegs);
    CHECK(lift.tags().direction == Direction::kFrontLeft);
    CHECK(lift.tags().intensity == Intensity::kExaggerated);
    CHECK_FALSE(lift.tags().ends_at_stance);
    // Sample values, against the formulas (approximately: another libm may round sin/cos apart).
    const float pelvis_y = loaded->skeleton().bind_local(0).translation.y();
    CHECK(pelvis_y == doctest::Approx(0.55f * 1.75f).epsilon(1e-6));
    CHECK(duck.root_translation(3).y() == doctest::Approx(pelvis_y - 0.12f).epsilon(1e-6));
    const Quat spine = duck.frame_rotations(3)[at(Role::kSpine)];
    CHECK(spine.angularDistance(Quat(Eigen::AngleAxisf(0.35f, kAxisLeft))) < 1e-4f);
    const Quat thigh = lift.frame_rotations(3)[at(Role::kThighL)];
    CHECK(thigh.angularDistance(Quat(Eigen::AngleAxisf(-1.0f, kAxisLeft))) < 1e-4f);
    // And every value against the generator.
    for (int i = 0; i < 3; ++i) {
      const Clip& a = loaded->clip(i);
      const Clip& b = expected.clip(i);
      for (int f = 0; f < a.frame_count(); ++f) {
        CHECK((a.root_translation(f) - b.root_translation(f)).norm() < 1e-5f);
        for (int j = 0; j < kRoleCount; ++j) {
          CHECK(a.frame_rotations(f)[static_cast<size_t>(j)].angularDistance(
                    b.frame_rotations(f)[static_cast<size_t>(j)]) < 1e-4f);
        }
      }
    }
  }

  TEST_CASE("golden library_v1.flib re-saves byte for byte") {
    const Bytes golden = golden_bytes();
    auto loaded = load_library(golden);
    REQUIRE_OK(loaded);
    CHECK(save_library(*loaded) == golden);
  }

  TEST_CASE("save is deterministic and save(load(save(lib))) == save(lib)") {
    const Library library = golden_library();
    const Bytes saved = save_library(library);
    CHECK(save_library(library) == saved);
    CHECK(save_library(golden_library()) == saved);
    auto loaded = load_library(saved);
    REQUIRE_OK(loaded);
    CHECK(save_library(*loaded) == saved);
  }

  TEST_CASE("a library with arbitrary rotations round-trips to within float rounding") {
    // Clip::build renormalises, so rotations that are not normalisation fixed points may move by
    // an ulp on load (see is_normalisation_fixed_point); everything else is exact.
    RawLibrary raw = golden_raw();
    RawClip& wavy = raw.clips[1];
    for (size_t i = 0; i < wavy.rotations.size(); ++i) {
      const float a = static_cast<float>(i);
      const Vec3 axis = Vec3(std::sin(a), 0.5f, std::cos(2.0f * a)).normalized();
      wavy.rotations[i] = Quat(Eigen::AngleAxisf(0.3f * std::sin(0.7f * a), axis));
    }
    auto library = Library::build(raw);
    REQUIRE(library.ok());
    auto loaded = load_library(save_library(*library));
    REQUIRE_OK(loaded);
    const Clip& a = library->clip(1);
    const Clip& b = loaded->clip(1);
    REQUIRE(a.frame_count() == b.frame_count());
    for (int f = 0; f < a.frame_count(); ++f) {
      CHECK(a.root_translation(f) == b.root_translation(f));
      for (int j = 0; j < kRoleCount; ++j) {
        const Quat& qa = a.frame_rotations(f)[static_cast<size_t>(j)];
        const Quat& qb = b.frame_rotations(f)[static_cast<size_t>(j)];
        CHECK((qa.coeffs() - qb.coeffs()).cwiseAbs().maxCoeff() <= 2e-7f);
      }
    }
  }

  TEST_CASE("save_library writes exactly the documented layout") {
    const Library library = golden_library();
    CHECK(encode(library.to_raw()) == save_library(library));
  }

  TEST_CASE("library_checksum is the header's checksum and fails like load_library") {
    const Bytes golden = golden_bytes();
    auto checksum = library_checksum(golden);
    REQUIRE_OK(checksum);
    uint64_t stored = 0;
    for (size_t i = 0; i < 8; ++i) {
      stored |= static_cast<uint64_t>(golden[kArchiveChecksumOffset + i]) << (8 * i);
    }
    CHECK(*checksum == stored);
    CHECK(*checksum == compute_archive_checksum(golden));
    const Bytes truncated(golden.begin(), golden.end() - 1);
    auto bad = library_checksum(truncated);
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.error().message == load_library(truncated).error().message);
  }

  TEST_CASE("load_library allocates the library through the given memory resource") {
    const Bytes golden = golden_bytes();
    CountingResource memory;
    {
      auto loaded = load_library(golden, &memory);
      REQUIRE(loaded.ok());
      CHECK(memory.allocated >= size_t{19} * kRoleCount * sizeof(Quat));  // at least the rotations
    }
  }

  TEST_CASE("every truncation of the golden file is refused") {
    const Bytes golden = golden_bytes();
    int accepted = 0;
    for (size_t n = 0; n < golden.size(); ++n) {
      auto loaded = load_library(std::span(golden).first(n));
      if (loaded.ok() || loaded.error().message.empty()) {
        ++accepted;
        FAIL_CHECK("truncation to " << n << " bytes was accepted");
      }
    }
    CHECK(accepted == 0);
  }

  TEST_CASE("every truncation with a consistent header and checksum is refused") {
    // Reaches the chunk walk and the parsers instead of stopping at the payload size.
    const Bytes golden = golden_bytes();
    int accepted = 0;
    for (size_t n = kArchiveHeaderSize; n < golden.size(); ++n) {
      Bytes b(golden.begin(), golden.begin() + static_cast<std::ptrdiff_t>(n));
      const uint64_t payload = n - kArchiveHeaderSize;
      patch_u32(b, kArchivePayloadSizeOffset, static_cast<uint32_t>(payload));
      patch_u32(b, kArchivePayloadSizeOffset + 4, 0);
      reseal_archive(b);
      if (load_library(b).ok()) {
        ++accepted;
        FAIL_CHECK("resealed truncation to " << n << " bytes was accepted");
      }
    }
    CHECK(accepted == 0);
  }

  TEST_CASE("every single-bit flip of the golden file is refused") {
    Bytes b = golden_bytes();
    int accepted = 0;
    for (size_t i = 0; i < b.size(); ++i) {
      for (int bit = 0; bit < 8; ++bit) {
        b[i] ^= std::byte{static_cast<uint8_t>(1u << bit)};
        auto loaded = load_library(b);
        if (loaded.ok() || loaded.error().message.empty()) {
          ++accepted;
          FAIL_CHECK("flip of bit " << bit << " of byte " << i << " was accepted");
        }
        b[i] ^= std::byte{static_cast<uint8_t>(1u << bit)};
      }
    }
    CHECK(accepted == 0);
  }

  TEST_CASE("resealed bit flips never crash the parser") {
    // With the checksum recomputed, a flip reaches the chunk walk, the field parsers and the
    // library validation. Many such flips are legal (a mantissa bit of a rotation), so the test
    // asks only for a clean answer: a library or an error with a message. Every bit of the header
    // and chunk headers is flipped; elsewhere one bit per byte, rotating through the bits.
    const Bytes golden = golden_bytes();
    auto reader = ArchiveReader::open(golden, "FLIB", std::array<uint32_t, 1>{1});
    REQUIRE(reader.ok());
    std::vector<bool> framing(golden.size(), false);
    for (size_t i = 0; i < kArchiveHeaderSize; ++i) framing[i] = true;
    for (const ArchiveChunk& chunk : reader->chunks()) {
      for (size_t i = chunk.offset - kChunkHeaderSize; i < chunk.offset; ++i) framing[i] = true;
    }
    int refused = 0, loaded_count = 0;
    Bytes b = golden;
    for (size_t i = 0; i < golden.size(); ++i) {
      for (int bit = 0; bit < 8; ++bit) {
        if (!framing[i] && bit != static_cast<int>(i % 8)) continue;
        b[i] ^= std::byte{static_cast<uint8_t>(1u << bit)};
        reseal_archive(b);
        auto loaded = load_library(b);
        if (loaded.ok()) {
          ++loaded_count;
        } else {
          ++refused;
          if (loaded.error().message.empty()) FAIL_CHECK("empty error for byte " << i);
        }
        b = golden;
      }
    }
    CHECK(refused > 0);
    MESSAGE(refused << " resealed flips refused, " << loaded_count << " loaded");
  }

  TEST_CASE("wrong magic, versions 0 and 2 and nonzero flags are refused") {
    const Bytes golden = golden_bytes();
    Bytes magic = golden;
    magic[3] = std::byte{'X'};
    reseal_archive(magic);
    CHECK(contains(refusal(magic), "magic 'FLIX' is not 'FLIB'"));

    for (uint32_t version : {0u, 2u}) {
      Bytes b = golden;
      patch_u32(b, kArchiveVersionOffset, version);
      reseal_archive(b);
      const std::string m = refusal(b, ErrorCode::kWrongVersion);
      CHECK(contains(m, "format version " + std::to_string(version) + " is not accepted"));
      CHECK(contains(m, "this build reads version(s) 1"));
      CHECK(refusal(encode(golden_raw(), version), ErrorCode::kWrongVersion) == m);
    }

    Bytes flags = golden;
    patch_u32(flags, kArchiveFlagsOffset, 4);
    reseal_archive(flags);
    CHECK(contains(refusal(flags, ErrorCode::kUnsupported), "unknown flags 0x00000004"));
  }

  TEST_CASE(
      "hostile archives with a correct checksum are refused with a message naming the problem") {
    const RawLibrary good = golden_raw();

    SUBCASE("chunk size past the end") {
      Bytes b = golden_bytes();
      auto reader = ArchiveReader::open(b, "FLIB", std::array<uint32_t, 1>{1});
      REQUIRE(reader.ok());
      const size_t size_field = reader->chunks().back().offset - 4;
      patch_u32(b, size_field, 0x10000000u);
      reseal_archive(b);
      const std::string m = refusal(b);
      CHECK(contains(m, "byte " + std::to_string(size_field) + " (chunk 'CLIP' #3)"));
      CHECK(contains(m, "size 268435456 runs past the end of the archive"));
    }
    SUBCASE("joint count 2^31") {
      ArchiveWriter w("FLIB", 1);
      w.begin_chunk("SKEL");
      w.put_u32(0x80000000u);
      w.put_bytes(Bytes(100));
      w.end_chunk();
      const std::string m = refusal(w.finish());
      CHECK(contains(m, "byte 40 (chunk 'SKEL' #0): joint count 2147483648 cannot fit"));
    }
    SUBCASE("string length 2^32-1") {
      ArchiveWriter w("FLIB", 1);
      w.begin_chunk("SKEL");
      w.put_u32(21);
      w.put_u32(0xffffffffu);
      w.put_bytes(Bytes(21 * 36));
      w.end_chunk();
      const std::string m = refusal(w.finish());
      CHECK(
          contains(m, "byte 44 (chunk 'SKEL' #0): joint name length 4294967295 exceeds the limit"));
    }
    SUBCASE("enum bytes out of range") {
      RawLibrary raw = good;
      raw.clips[1].tags.region = static_cast<Region>(200);
      CHECK(contains(refusal(encode(raw)),
                     "(chunk 'CLIP' #2): region byte 200 is out of range (0..4)"));
      raw = good;
      raw.clips[1].tags.direction = static_cast<Direction>(9);
      CHECK(contains(refusal(encode(raw)), "direction byte 9 is out of range (0..8)"));
      raw = good;
      raw.clips[2].tags.intensity = static_cast<Intensity>(3);
      CHECK(contains(refusal(encode(raw)), "(chunk 'CLIP' #3): intensity byte 3 is out of range"));
    }
    SUBCASE("NaN and infinite floats") {
      const float nan = std::numeric_limits<float>::quiet_NaN();
      RawLibrary raw = good;
      raw.clips[1].root_translations[2].y() = nan;
      CHECK(contains(refusal(encode(raw)), "(chunk 'CLIP' #2): root translation is not finite"));
      raw = good;
      raw.clips[1].tags.apex_time = nan;  // RawClip::validate would let a NaN apex through
      CHECK(contains(refusal(encode(raw)), "apex time is not finite"));
      raw = good;
      raw.clips[0].rotations[7] = Quat(nan, 0.0f, 0.0f, 0.0f);
      CHECK(contains(refusal(encode(raw)), "(chunk 'CLIP' #1): rotation is not finite"));
      raw = good;
      raw.clips[0].frame_rate = std::numeric_limits<float>::infinity();
      CHECK(contains(refusal(encode(raw)), "clip frame rate is not finite"));
      raw = good;
      raw.skeleton.bind_local[4].translation.x() = nan;
      CHECK(contains(refusal(encode(raw)),
                     "(chunk 'SKEL' #0): joint bind translation is not finite"));
    }
    SUBCASE("a non-canonical skeleton") {
      RawLibrary raw = good;
      raw.skeleton.names[3] = "neck_2";
      CHECK(
          contains(refusal(encode(raw)), "library archive: library skeleton is not the canonical"));
      raw = good;
      raw.skeleton.parents[5] = 4;  // a valid tree, but not the humanoid
      CHECK(contains(refusal(encode(raw)), "not the canonical humanoid"));
      raw = RawLibrary{};
      raw.skeleton.names = {"root", "tip"};
      raw.skeleton.parents = {-1, 0};
      raw.skeleton.bind_local = {Transform{}, Transform{}};
      CHECK(contains(refusal(encode(raw)), "not the canonical humanoid"));
      raw.skeleton.parents = {-1, 1};
      CHECK(contains(refusal(encode(raw)), "joint 1 'tip': parent 1 must be an earlier joint"));
    }
    SUBCASE("duplicate clip names") {
      RawLibrary raw = good;
      raw.clips[2].name = "duck";
      CHECK(contains(refusal(encode(raw)), "library archive: duplicate clip name 'duck'"));
    }
    SUBCASE("other library rules: two idle clips, a non-unit rotation") {
      RawLibrary raw = good;
      raw.clips.push_back(raw.clips[0]);
      raw.clips.back().name = "idle_2";
      CHECK(contains(refusal(encode(raw)), "2 idle clips"));
      raw = good;
      raw.clips[1].rotations[3] = Quat(2.0f, 0.0f, 0.0f, 0.0f);
      CHECK(contains(refusal(encode(raw)),
                     "clip 'duck': frame 0 joint 3: rotation is not unit length"));
    }
    SUBCASE("bad strings") {
      RawLibrary raw = good;
      raw.clips[1].name =
          "du\x01"
          "ck";
      CHECK(contains(refusal(encode(raw)), "(chunk 'CLIP' #2): clip name is not printable UTF-8"));
      raw = good;
      raw.clips[1].tags.action = std::string("du\0ck", 5);
      CHECK(contains(refusal(encode(raw)), "action is not printable UTF-8"));
      raw = good;
      raw.skeleton.names[0] = "\xc0\xafpelvis";
      CHECK(contains(refusal(encode(raw)), "joint name is not printable UTF-8"));
    }
    SUBCASE("clip flags, counts, bools and trailing bytes") {
      // Encodes the library's first two clips, the second with `tweak` applied to its encoding.
      auto with_tweak = [&good](auto&& tweak) {
        ClipTweaks tweaks;
        tweak(tweaks);
        ArchiveWriter w("FLIB", 1);
        encode_skeleton(w, good.skeleton);
        encode_clip(w, good.clips[0]);
        encode_clip(w, good.clips[1], tweaks);
        return w.finish();
      };
      CHECK(contains(refusal(with_tweak([](ClipTweaks& t) { t.extra_flags = 2; })),
                     "unknown clip flags 0x00000002"));
      CHECK(contains(refusal(with_tweak([](ClipTweaks& t) { t.frame_count = 0xffffffffu; })),
                     "clip frame count 4294967295 cannot fit"));
      CHECK(contains(refusal(with_tweak([](ClipTweaks& t) { t.frame_count = 6; })), "cannot fit"));
      CHECK(contains(refusal(with_tweak([](ClipTweaks& t) { t.frame_count = 4; })),
                     "unread bytes at the end of the chunk"));
      CHECK(contains(refusal(with_tweak([](ClipTweaks& t) { t.is_idle_byte = 2; })),
                     "is_idle byte 2 is not 0 or 1"));
      CHECK(contains(refusal(with_tweak([](ClipTweaks& t) { t.trailing_byte = true; })),
                     "(chunk 'CLIP' #2): 1 unread bytes at the end of the chunk"));
      CHECK(load_library(with_tweak([](ClipTweaks&) {})).ok());
    }
    SUBCASE("chunk order and unknown chunks") {
      ArchiveWriter extra("FLIB", 1);
      encode_skeleton(extra, good.skeleton);
      extra.begin_chunk("XTRA");
      extra.put_u32(0);
      extra.end_chunk();
      const std::string m = refusal(extra.finish());
      CHECK(contains(m, "(chunk 'XTRA' #1): unknown chunk tag 'XTRA'"));

      ArchiveWriter clip_first("FLIB", 1);
      encode_clip(clip_first, good.clips[0]);
      encode_skeleton(clip_first, good.skeleton);
      CHECK(contains(refusal(clip_first.finish()), "the first chunk must be 'SKEL', found 'CLIP'"));

      ArchiveWriter two("FLIB", 1);
      encode_skeleton(two, good.skeleton);
      encode_skeleton(two, good.skeleton);
      CHECK(contains(refusal(two.finish()), "(chunk 'SKEL' #1): a second 'SKEL' chunk"));

      CHECK(contains(refusal(ArchiveWriter("FLIB", 1).finish()), "archive has no chunks"));

      RawLibrary no_clips = good;
      no_clips.clips.clear();
      auto empty = load_library(encode(no_clips));
      REQUIRE_OK(empty);
      CHECK(empty->clip_count() == 0);
      CHECK(empty->idle_index() == -1);
    }
  }
}

}  // namespace flinch
