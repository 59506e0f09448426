// SPDX-License-Identifier: MIT
// The generic archive layer: byte layout, value round trips, and the reader's refusal of every
// kind of malformed header, chunk framing and field.
#include <doctest/doctest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "runtime/io/archive.h"
#include "tests/support/require_ok.h"

namespace flinch {
namespace {

using Bytes = std::vector<std::byte>;

constexpr FourCC kTestMagic("TEST");
constexpr std::array<uint32_t, 2> kTestVersions = {1, 3};

Bytes as_bytes(std::string_view s) {
  Bytes out;
  for (char c : s) out.push_back(static_cast<std::byte>(c));
  return out;
}

void patch_u32(Bytes& bytes, size_t offset, uint32_t v) {
  for (size_t i = 0; i < 4; ++i) bytes[offset + i] = static_cast<std::byte>((v >> (8 * i)) & 0xffu);
}

void patch_u64(Bytes& bytes, size_t offset, uint64_t v) {
  for (size_t i = 0; i < 8; ++i) bytes[offset + i] = static_cast<std::byte>((v >> (8 * i)) & 0xffu);
}

uint8_t byte_at(const Bytes& bytes, size_t i) { return static_cast<uint8_t>(bytes[i]); }

bool contains(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

Result<ArchiveReader> open_test(std::span<const std::byte> bytes) {
  return ArchiveReader::open(bytes, kTestMagic, kTestVersions);
}

// Why the reader refuses `bytes` once they are resealed, so that only the change under test (not
// the checksum) can be what it refuses. A failed check when it accepts them.
Error resealed_refusal(Bytes bytes) {
  reseal_archive(bytes);
  auto reader = open_test(bytes);
  REQUIRE_FALSE(reader.ok());
  return reader.error();
}

// Two chunks: "ABCD" holding a u32 and a u8 (so it needs 3 padding bytes), "EFGH" holding a
// string.
Bytes sample_archive(uint32_t version = 3) {
  ArchiveWriter w(kTestMagic, version);
  w.begin_chunk("ABCD");
  w.put_u32(0x04030201u);
  w.put_u8(0xaa);
  w.end_chunk();
  w.begin_chunk("EFGH");
  w.put_string("hi");
  w.end_chunk();
  return w.finish();
}

// An archive with one chunk "DATA" holding `payload` verbatim, for cursor tests.
Bytes one_chunk(const Bytes& payload) {
  ArchiveWriter w(kTestMagic, 1);
  w.begin_chunk("DATA");
  w.put_bytes(payload);
  w.end_chunk();
  return w.finish();
}

Bytes le32(uint32_t v) {
  Bytes b(4);
  patch_u32(b, 0, v);
  return b;
}

Bytes concat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace

TEST_SUITE("io") {
  TEST_CASE("fnv1a64 matches the published test vectors") {
    CHECK(fnv1a64({}) == 0xcbf29ce484222325ull);
    CHECK(fnv1a64(as_bytes("a")) == 0xaf63dc4c8601ec8cull);
    CHECK(fnv1a64(as_bytes("foobar")) == 0x85944171f73967e8ull);
    // Chained over pieces = over the whole.
    CHECK(fnv1a64(as_bytes("bar"), fnv1a64(as_bytes("foo"))) == 0x85944171f73967e8ull);
  }

  TEST_CASE("writer lays out the header and chunks in little endian with zero padding") {
    const Bytes b = sample_archive();
    REQUIRE(b.size() == 32 + (8 + 8) + (8 + 8));
    CHECK(std::memcmp(b.data(), "TEST", 4) == 0);
    const std::array<uint8_t, 16> header = {3, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 32, 0, 0, 0};
    for (size_t i = 0; i < header.size(); ++i) CHECK(byte_at(b, 4 + i) == header[i]);
    for (size_t i = 20; i < 24; ++i) CHECK(byte_at(b, i) == 0);  // payload size high bytes
    const std::array<uint8_t, 16> chunk = {'A', 'B', 'C', 'D', 5,    0, 0, 0,
                                           1,   2,   3,   4,   0xaa, 0, 0, 0};
    for (size_t i = 0; i < chunk.size(); ++i) CHECK(byte_at(b, 32 + i) == chunk[i]);
    const std::array<uint8_t, 16> chunk2 = {'E', 'F', 'G', 'H', 6,   0,   0, 0,
                                            2,   0,   0,   0,   'h', 'i', 0, 0};
    for (size_t i = 0; i < chunk2.size(); ++i) CHECK(byte_at(b, 48 + i) == chunk2[i]);
    uint64_t stored = 0;
    for (size_t i = 0; i < 8; ++i) stored |= static_cast<uint64_t>(byte_at(b, 24 + i)) << (8 * i);
    CHECK(stored == compute_archive_checksum(b));
    CHECK(sample_archive() == b);  // deterministic
  }

  TEST_CASE("floats are stored as their IEEE-754 bits") {
    ArchiveWriter w(kTestMagic, 1);
    w.begin_chunk("FLTS");
    w.put_f32(1.0f);
    w.put_f64(-2.0);
    w.end_chunk();
    const Bytes b = w.finish();
    const std::array<uint8_t, 12> expected = {0, 0, 0x80, 0x3f, 0, 0, 0, 0, 0, 0, 0, 0xc0};
    for (size_t i = 0; i < expected.size(); ++i) CHECK(byte_at(b, 40 + i) == expected[i]);
  }

  TEST_CASE("every value type round trips bit for bit") {
    const float denormal = std::numeric_limits<float>::denorm_min();
    const float nan = std::bit_cast<float>(0x7fc01234u);
    const std::string utf8 = "h\xc3\xa9llo \xe2\x9c\x93 \xf0\x9f\x8e\xbe";
    ArchiveWriter w(kTestMagic, 1);
    w.begin_chunk("VALS");
    w.put_u8(0xfe);
    w.put_u16(0xbeef);
    w.put_u32(0xdeadbeefu);
    w.put_u64(0x0123456789abcdefull);
    w.put_i32(-5);
    w.put_f32(-0.0f);
    w.put_f32(denormal);
    w.put_f32(nan);
    w.put_f64(3.141592653589793);
    w.put_bool(true);
    w.put_string(utf8);
    w.put_string("");
    w.put_bytes(as_bytes("xyz"));
    w.put_vec3(Vec3(1.0f, -2.0f, 3.5f));
    w.put_quat(Quat(0.5f, -0.5f, 0.5f, -0.5f));  // w, x, y, z
    w.end_chunk();
    const Bytes b = w.finish();
    auto reader = open_test(b);
    REQUIRE_OK(reader);
    REQUIRE(reader->chunks().size() == 1);
    ChunkCursor c(reader->chunks()[0]);
    uint8_t u8 = 0;
    uint16_t u16 = 0;
    uint32_t u32 = 0;
    uint64_t u64 = 0;
    int32_t i32 = 0;
    float f0 = 1, f1 = 0, f2 = 0;
    double f64 = 0;
    bool flag = false;
    std::string s1, s2;
    Bytes raw(3);
    Vec3 v;
    Quat q;
    REQUIRE(c.get_u8(u8));
    REQUIRE(c.get_u16(u16));
    REQUIRE(c.get_u32(u32));
    REQUIRE(c.get_u64(u64));
    REQUIRE(c.get_i32(i32));
    REQUIRE(c.get_f32(f0));
    REQUIRE(c.get_f32(f1));
    REQUIRE(c.get_f32(f2));
    REQUIRE(c.get_f64(f64));
    REQUIRE(c.get_bool(flag));
    REQUIRE(c.get_string(s1));
    REQUIRE(c.get_string(s2));
    REQUIRE(c.get_bytes(raw));
    REQUIRE(c.get_vec3(v));
    REQUIRE(c.get_quat(q));
    CHECK(c.expect_end());
    CHECK(u8 == 0xfe);
    CHECK(u16 == 0xbeef);
    CHECK(u32 == 0xdeadbeefu);
    CHECK(u64 == 0x0123456789abcdefull);
    CHECK(i32 == -5);
    CHECK(std::bit_cast<uint32_t>(f0) == 0x80000000u);
    CHECK(std::bit_cast<uint32_t>(f1) == std::bit_cast<uint32_t>(denormal));
    CHECK(std::bit_cast<uint32_t>(f2) == 0x7fc01234u);  // a NaN payload survives get_f32
    CHECK(f64 == 3.141592653589793);
    CHECK(flag);
    CHECK(s1 == utf8);
    CHECK(s2.empty());
    CHECK(raw == as_bytes("xyz"));
    CHECK(v == Vec3(1.0f, -2.0f, 3.5f));
    CHECK(q.coeffs() == Quat(0.5f, -0.5f, 0.5f, -0.5f).coeffs());
  }

  TEST_CASE("reader accepts a good archive and exposes its chunks") {
    const Bytes b = sample_archive();
    auto reader = open_test(b);
    REQUIRE_OK(reader);
    CHECK(reader->version() == 3);
    CHECK(reader->checksum() == compute_archive_checksum(b));
    REQUIRE(reader->chunks().size() == 2);
    CHECK(reader->chunks()[0].tag == FourCC("ABCD"));
    CHECK(reader->chunks()[0].offset == 40);
    CHECK(reader->chunks()[0].payload.size() == 5);
    CHECK(reader->chunks()[1].index == 1);
    CHECK(reader->find_chunk("EFGH") == &reader->chunks()[1]);
    CHECK(reader->find_chunk("NONE") == nullptr);
    CHECK(reader->count_chunks("ABCD") == 1);
    const std::array<FourCC, 2> both = {FourCC("ABCD"), FourCC("EFGH")};
    CHECK(reader->refuse_unknown_tags(both).ok());
    const std::array<FourCC, 1> one = {FourCC("ABCD")};
    const Status s = reader->refuse_unknown_tags(one);
    REQUIRE_FALSE(s.ok());
    CHECK(contains(s.error().message, "unknown chunk tag 'EFGH'"));
    CHECK(contains(s.error().message, "byte 48"));
  }

  TEST_CASE("an archive shorter than its header is refused") {
    const Bytes b = sample_archive();
    for (size_t n = 0; n < kArchiveHeaderSize; ++n) {
      auto reader = open_test(std::span(b).first(n));
      REQUIRE_FALSE(reader.ok());
      CHECK(reader.error().code == ErrorCode::kCorruptData);
      CHECK(contains(reader.error().message, "shorter than its 32-byte header"));
    }
  }

  TEST_CASE("wrong magic is refused and named") {
    Bytes b = sample_archive();
    b[3] = std::byte{'X'};
    const Error refused = resealed_refusal(b);
    CHECK(refused.code == ErrorCode::kCorruptData);
    CHECK(contains(refused.message, "magic 'TESX' is not 'TEST'"));
    CHECK(contains(refused.message, "byte 0 (header)"));
  }

  TEST_CASE("a version outside the accepted list is refused with kWrongVersion") {
    for (uint32_t version : {0u, 2u, 4u, 0xffffffffu}) {
      const Bytes b = sample_archive(version);
      auto reader = open_test(b);
      REQUIRE_FALSE(reader.ok());
      CHECK(reader.error().code == ErrorCode::kWrongVersion);
      CHECK(contains(reader.error().message, "format version " + std::to_string(version)));
      CHECK(contains(reader.error().message, "reads version(s) 1, 3"));
    }
    CHECK(open_test(sample_archive(1)).ok());
  }

  TEST_CASE("nonzero flags are refused") {
    for (uint32_t flags : {1u, 0x80000000u}) {
      Bytes b = sample_archive();
      patch_u32(b, kArchiveFlagsOffset, flags);
      const Error refused = resealed_refusal(b);
      CHECK(refused.code == ErrorCode::kUnsupported);
      CHECK(contains(refused.message, "unknown flags"));
    }
  }

  TEST_CASE("payload size must match the bytes: truncation and extra bytes") {
    Bytes longer = sample_archive();
    longer.push_back(std::byte{0});
    auto extra = open_test(longer);
    REQUIRE_FALSE(extra.ok());
    CHECK(contains(extra.error().message, "extra bytes"));
    CHECK(contains(extra.error().message, "byte 16 (header)"));
    const Bytes b = sample_archive();
    auto truncated = open_test(std::span(b).first(b.size() - 1));
    REQUIRE_FALSE(truncated.ok());
    CHECK(contains(truncated.error().message, "truncated"));
    Bytes huge = sample_archive();
    patch_u64(huge, kArchivePayloadSizeOffset, ~0ull);
    reseal_archive(huge);
    CHECK_FALSE(open_test(huge).ok());
  }

  TEST_CASE("a checksum mismatch is refused") {
    Bytes b = sample_archive();
    b[44] ^= std::byte{0x01};
    auto reader = open_test(b);
    REQUIRE_FALSE(reader.ok());
    CHECK(reader.error().code == ErrorCode::kCorruptData);
    CHECK(contains(reader.error().message, "checksum"));
    CHECK(contains(reader.error().message, "byte 24 (header)"));
  }

  TEST_CASE("every single-byte change of an archive is refused (the checksum argument)") {
    const Bytes good = sample_archive();
    Bytes b = good;
    int accepted = 0;
    for (size_t i = 0; i < b.size(); ++i) {
      for (int v = 0; v < 256; ++v) {
        if (static_cast<std::byte>(v) == good[i]) continue;
        b[i] = static_cast<std::byte>(v);
        if (open_test(b).ok()) {
          ++accepted;
          FAIL_CHECK("byte " << i << " set to " << v << " was accepted");
        }
      }
      b[i] = good[i];
    }
    CHECK(accepted == 0);
  }

  TEST_CASE("chunk framing: hostile sizes, counts, tags and padding are refused") {
    SUBCASE("chunk size past the end") {
      Bytes b = sample_archive();
      patch_u32(b, 36, 0x7fffffffu);
      CHECK(contains(resealed_refusal(b).message,
                     "byte 36 (chunk 'ABCD' #0): size 2147483647 runs past"));
    }
    SUBCASE("chunk size past the padding") {
      // Two bytes more, so that "EFGH" can claim 9 of the 10 bytes left and its padding overruns.
      Bytes b = sample_archive();
      b.resize(b.size() + 2);
      patch_u64(b, kArchivePayloadSizeOffset, b.size() - kArchiveHeaderSize);
      patch_u32(b, 52, 9);
      CHECK(contains(resealed_refusal(b).message,
                     "byte 65 (chunk 'EFGH' #1): padding runs past the end"));
    }
    SUBCASE("nonzero padding") {
      Bytes b = sample_archive();
      b[46] = std::byte{1};
      CHECK(contains(resealed_refusal(b).message,
                     "byte 46 (chunk 'ABCD' #0): padding byte is not zero"));
    }
    SUBCASE("a chunk count other than the chunks present") {
      // More chunks declared than present, a hostile count, fewer declared than present.
      const std::pair<uint32_t, std::string_view> counts[] = {
          {3, "chunk header needs 8 bytes"},
          {0xffffffffu, "chunk count 4294967295 cannot fit"},
          {1, "16 trailing bytes"},
      };
      for (const auto& [count, refusal] : counts) {
        Bytes b = sample_archive();
        patch_u32(b, kArchiveChunkCountOffset, count);
        CHECK(contains(resealed_refusal(b).message, refusal));
      }
    }
    SUBCASE("an unprintable tag") {
      Bytes b = sample_archive();
      b[49] = std::byte{0};
      CHECK(contains(resealed_refusal(b).message, "chunk 'E\\x00GH' #1): tag is not 4 printable"));
    }
  }

  TEST_CASE("cursor: an overrun fails, names field, offset and chunk, and sticks") {
    const Bytes b = one_chunk(Bytes{std::byte{1}, std::byte{2}});
    auto reader = open_test(b);
    REQUIRE(reader.ok());
    ChunkCursor c(reader->chunks()[0]);
    uint32_t v = 0;
    CHECK_FALSE(c.get_u32(v, "frame count"));
    CHECK_FALSE(c.ok());
    const std::string first = c.error().message;
    CHECK(
        contains(first, "byte 40 (chunk 'DATA' #0): frame count needs 4 bytes but only 2 remain"));
    CHECK(c.error().code == ErrorCode::kCorruptData);
    uint8_t u = 0;
    CHECK_FALSE(c.get_u8(u));  // sticky even though a byte is there
    CHECK(c.error().message == first);
    CHECK(c.remaining() == 2);
  }

  TEST_CASE("cursor: strings are bounded and must be printable UTF-8") {
    auto read = [](const Bytes& payload) {
      const Bytes b = one_chunk(payload);
      auto reader = open_test(b);
      REQUIRE(reader.ok());
      ChunkCursor c(reader->chunks()[0]);
      std::string s;
      const bool ok = c.get_string(s, "clip name");
      return ok ? std::string("ok:") + s : c.error().message;
    };
    CHECK(read(concat({le32(2), as_bytes("ok")})) == "ok:ok");
    CHECK(contains(read(concat({le32(0xffffffffu), as_bytes("abc")})),
                   "clip name length 4294967295 exceeds the limit of 4096 bytes"));
    CHECK(contains(read(concat({le32(4097), Bytes(4097, std::byte{'a'})})), "exceeds the limit"));
    CHECK(read(concat({le32(4096), Bytes(4096, std::byte{'a'})})).starts_with("ok:"));
    CHECK(contains(read(concat({le32(10), as_bytes("abc")})),
                   "clip name length 10 runs past the end of the chunk (3 bytes left)"));
    const std::string nul =
        read(concat({le32(3), Bytes{std::byte{'a'}, std::byte{0}, std::byte{'b'}}}));
    CHECK(contains(nul, "byte 45 (chunk 'DATA' #0): clip name is not printable UTF-8"));
    CHECK(contains(nul, "byte 1 of the string is 0x00"));
  }

  TEST_CASE("is_printable_utf8 refuses control characters and malformed UTF-8") {
    CHECK(is_printable_utf8(""));
    CHECK(is_printable_utf8("duck_left 01"));
    CHECK(is_printable_utf8("\xc3\xa9\xe2\x82\xac\xf0\x9f\x8e\xbe\xf4\x8f\xbf\xbf"));
    size_t bad = 99;
    CHECK_FALSE(is_printable_utf8(std::string_view("a\0b", 3), &bad));
    CHECK(bad == 1);
    CHECK_FALSE(is_printable_utf8("tab\there"));
    CHECK_FALSE(is_printable_utf8("del\x7f"));
    CHECK_FALSE(is_printable_utf8("\xc2\x85"));          // C1 control (NEL)
    CHECK_FALSE(is_printable_utf8("\xc0\x80"));          // overlong NUL
    CHECK_FALSE(is_printable_utf8("\xe0\x80\xaf"));      // overlong '/'
    CHECK_FALSE(is_printable_utf8("\xf0\x82\x82\xac"));  // overlong euro sign
    CHECK_FALSE(is_printable_utf8("\xed\xa0\x80"));      // surrogate
    CHECK_FALSE(is_printable_utf8("\xf4\x90\x80\x80"));  // past U+10FFFF
    CHECK_FALSE(is_printable_utf8("\xf5\x80\x80\x80"));
    CHECK_FALSE(is_printable_utf8("\xe2\x82"));  // truncated
    CHECK_FALSE(is_printable_utf8("\x80"));      // lone continuation
    CHECK_FALSE(is_printable_utf8("\xe2\x28\xa1", &bad));
    CHECK(bad == 0);
  }

  TEST_CASE("cursor: counts, enums, bools and floats are range-checked") {
    auto cursor_over = [](const Bytes& payload, auto&& read) {
      const Bytes b = one_chunk(payload);
      auto reader = open_test(b);
      REQUIRE(reader.ok());
      ChunkCursor c(reader->chunks()[0]);
      const bool ok = read(c);
      return ok ? std::string("ok") : c.error().message;
    };
    uint32_t count = 0;
    const auto get_count = [&count](ChunkCursor& c) {
      return c.get_count(count, 36, "joint count");
    };
    CHECK(contains(cursor_over(concat({le32(0x80000000u), Bytes(64)}), get_count),
                   "joint count 2147483648 cannot fit: each needs at least 36 bytes and only 64 "
                   "remain"));
    CHECK(cursor_over(concat({le32(2), Bytes(72)}), get_count) == "ok");
    CHECK(contains(cursor_over(concat({le32(3), Bytes(72)}), get_count), "cannot fit"));

    enum class Colour : uint8_t { kRed, kGreen };
    Colour colour = Colour::kRed;
    const auto get_colour = [&colour](ChunkCursor& c) { return c.get_enum(colour, 2, "colour"); };
    CHECK(cursor_over(Bytes{std::byte{1}}, get_colour) == "ok");
    CHECK(colour == Colour::kGreen);
    CHECK(contains(cursor_over(Bytes{std::byte{200}}, get_colour),
                   "colour byte 200 is out of range (0..1)"));

    bool flag = false;
    const auto get_flag = [&flag](ChunkCursor& c) { return c.get_bool(flag, "is_idle"); };
    CHECK(contains(cursor_over(Bytes{std::byte{2}}, get_flag), "is_idle byte 2 is not 0 or 1"));

    float f = 0.0f;
    const auto get_rate = [&f](ChunkCursor& c) { return c.get_finite_f32(f, "frame rate"); };
    CHECK(contains(cursor_over(le32(0x7fc00000u), get_rate), "frame rate is not finite"));
    CHECK(contains(cursor_over(le32(0xff800000u), get_rate), "frame rate is not finite"));
    Vec3 v;
    const auto get_v = [&v](ChunkCursor& c) { return c.get_vec3(v, "root translation"); };
    CHECK(contains(cursor_over(concat({le32(0), le32(0x7fc00000u), le32(0)}), get_v),
                   "byte 40 (chunk 'DATA' #0): root translation is not finite"));
    Quat q;
    const auto get_q = [&q](ChunkCursor& c) { return c.get_quat(q); };
    CHECK(cursor_over(concat({le32(0), le32(0), le32(0), le32(0x3f800000u)}), get_q) == "ok");
    CHECK(q.w() == 1.0f);  // stored x, y, z, w

    const auto read_one = [&f](ChunkCursor& c) { return c.get_f32(f) && c.expect_end(); };
    CHECK(contains(cursor_over(Bytes(8), read_one), "byte 44 (chunk 'DATA' #0): 4 unread bytes"));
    const auto custom = [&count](ChunkCursor& c) {
      return c.get_u32(count) && c.fail("bad flags");
    };
    CHECK(contains(cursor_over(le32(6), custom), "byte 40 (chunk 'DATA' #0): bad flags"));
  }
}

}  // namespace flinch
