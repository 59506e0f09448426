// SPDX-License-Identifier: MIT
// The FBX curve screen (editor_tools/lib/import/fbx_screen.h): corrupt curve values are refused
// before Assimp's converter allocates for them; every real file passes.
#include <doctest/doctest.h>

#if FLINCH_HAVE_TOOLS

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "editor_tools/lib/import/fbx_screen.h"
#include "editor_tools/lib/import/source_scene.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using flinch::tools::screen_fbx_curves;

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

flinch::Status screen(const std::string& bytes) {
  return screen_fbx_curves(std::as_bytes(std::span(bytes.data(), bytes.size())));
}

void put_u32(std::string& out, uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); }

// A binary FBX 7400 holding Objects > AnimationCurve > KeyValueFloat with one 'f' array: the
// values raw, or zlib-compressed, or with a declared count of the caller's.
struct CurveFile {
  std::vector<float> values;
  bool compress = false;
  std::optional<uint32_t> declared_count;

  std::string array_property() const {
    std::string raw(reinterpret_cast<const char*>(values.data()), values.size() * 4);
    std::string stored = raw;
    if (compress) {
      uLongf length = compressBound(static_cast<uLong>(raw.size()));
      stored.assign(length, '\0');
      REQUIRE(compress2(reinterpret_cast<Bytef*>(stored.data()), &length,
                        reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                        6) == Z_OK);
      stored.resize(length);
    }
    std::string p = "f";
    put_u32(p, declared_count.value_or(static_cast<uint32_t>(values.size())));
    put_u32(p, compress ? 1 : 0);
    put_u32(p, static_cast<uint32_t>(stored.size()));
    return p + stored;
  }

  // One node record at `offset` with these properties and children, then its null record.
  static std::string node(size_t offset, const std::string& name, uint32_t property_count,
                          const std::string& properties, const std::string& children_at_end) {
    const size_t header = 13 + name.size();
    std::string children = children_at_end;
    if (!children.empty()) children += std::string(13, '\0');
    const size_t end = offset + header + properties.size() + children.size();
    std::string out;
    put_u32(out, static_cast<uint32_t>(end));
    put_u32(out, property_count);
    put_u32(out, static_cast<uint32_t>(properties.size()));
    out += static_cast<char>(name.size());
    out += name;
    return out + properties + children;
  }

  std::string bytes() const {
    std::string out("Kaydara FBX Binary  \0\x1a\0", 23);
    put_u32(out, 7400);
    // Sizes first (offsets depend on them), then the records from the innermost out.
    const std::string key_values = array_property();
    const size_t objects_at = out.size();
    const size_t curve_at = objects_at + 13 + std::string("Objects").size();
    const size_t values_at = curve_at + 13 + std::string("AnimationCurve").size();
    const std::string values_node = node(values_at, "KeyValueFloat", 1, key_values, "");
    const std::string curve = node(curve_at, "AnimationCurve", 0, "", values_node);
    out += node(objects_at, "Objects", 0, "", curve);
    return out + std::string(13, '\0');
  }
};

}  // namespace

TEST_SUITE("import") {
  TEST_CASE("fbx screen: the real FBX files pass; the fuzzer's corrupt rotation is refused") {
    const fs::path data(FLINCH_TEST_DATA_DIR);
    for (const char* name : {"mocap/pab_idle_fidget.fbx", "mocap/pab_idle_crossarms.fbx",
                             "mocap/pab_locomotions_walk_jog_run.fbx"}) {
      CAPTURE(name);
      const flinch::Status s = screen(read_bytes(data / name));
      CHECK_MESSAGE(s.ok(), (s.ok() ? std::string() : s.error().message));
    }
    // fuzz_import's input: two floats of a rotation curve overwritten with "<collada" (1.2e27
    // degrees). Assimp took 6 GB and half a minute on it before failing; now it is refused
    // before Assimp runs, with the curve's place and the value.
    std::string input = read_bytes(fs::path(FLINCH_SOURCE_DIR) /
                                   "tests/fuzz/regressions/fuzz_import/fbx_rotation_key_oom");
    REQUIRE(input.size() > 1);
    input.erase(0, 1);  // the format selector byte of fuzz_import
    const flinch::Status s = screen(input);
    REQUIRE_FALSE(s.ok());
    CHECK(s.error().code == flinch::ErrorCode::kCorruptData);
    CHECK(s.error().message.find("KeyValueFloat at byte") != std::string::npos);
    CHECK(s.error().message.find("e+27") != std::string::npos);
    // The same through the importer: the error names the file.
    flinch::testing::TempDir dir("flinch_fbx_screen");
    const fs::path file = dir.write("corrupt.fbx", input);
    auto loaded = flinch::tools::load_source_scene(file, {});
    REQUIRE_FALSE(loaded.ok());
    CHECK(loaded.error().message.find(file.string()) != std::string::npos);
    CHECK(loaded.error().message.find("not a motion") != std::string::npos);
  }

  TEST_CASE("fbx screen: values, travel and compressed arrays of a binary curve") {
    CurveFile f;
    f.values = {0.0f, 10.0f, 20.0f, 15.0f};
    CHECK(screen(f.bytes()).ok());
    f.compress = true;
    CHECK(screen(f.bytes()).ok());  // inflated, then judged
    f.values[2] = std::numeric_limits<float>::quiet_NaN();
    CHECK_FALSE(screen(f.bytes()).ok());
    f.compress = false;
    CHECK_FALSE(screen(f.bytes()).ok());
    // Every value within the bound, but swinging so far from key to key that Assimp's added
    // keys would run to gigabytes.
    f.values.assign(40, 0.0f);
    for (size_t i = 0; i < f.values.size(); ++i) f.values[i] = i % 2 == 0 ? 1.5e7f : -1.5e7f;
    const flinch::Status swinging = screen(f.bytes());
    REQUIRE_FALSE(swinging.ok());
    CHECK(swinging.error().message.find("change by") != std::string::npos);
    // A compressed array that declares more values than its bytes can inflate to.
    f.values = {1.0f, 2.0f};
    f.compress = true;
    f.declared_count = 100'000'000;
    const flinch::Status declared = screen(f.bytes());
    REQUIRE_FALSE(declared.ok());
    CHECK(declared.error().message.find("more than zlib can inflate") != std::string::npos);
  }

  TEST_CASE("fbx screen: ASCII curves, and structures it cannot follow are left to Assimp") {
    CHECK(screen("; FBX 7.4.0 project file\nKeyValueFloat: *3 {\n a: 1,2.5,-3\n}\n").ok());
    CHECK_FALSE(screen("KeyValueFloat: *2 {\n a: 1,nan\n}\n").ok());
    CHECK_FALSE(screen("KeyValueFloat: *2 {\n a: 0,1e30\n}\n").ok());
    CurveFile f;
    f.values = {1.0f, 2.0f};
    std::string cut = f.bytes();
    for (size_t keep = 0; keep < cut.size(); ++keep) {
      CAPTURE(keep);
      CHECK(screen(cut.substr(0, keep)).ok());  // truncated: Assimp will say it is
    }
  }
}

#endif  // FLINCH_HAVE_TOOLS
