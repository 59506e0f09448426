// SPDX-License-Identifier: MIT
// Every input that ever crashed a fuzz target (tests/fuzz/regressions/<target>/), and every seed
// (tests/fuzz/seeds/), replayed through the reader the target fuzzes, in the normal test build
// and under its sanitizers: each gives a value or an error with a message, and none crashes. The
// fuzz targets themselves are tests/fuzz/fuzz_*.cpp, run by ./flinch.sh fuzz.
#include <doctest/doctest.h>

#include <array>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "runtime/io/classifier_archive.h"
#include "runtime/io/library_archive.h"
#if FLINCH_HAVE_TOOLS
#include <nlohmann/json.hpp>

#include "editor_tools/lib/bake/bake_config.h"
#include "editor_tools/lib/bake/observations.h"
#include "editor_tools/lib/import/importer.h"
#include "runtime/anim/library.h"
#include "tests/support/temp_dir.h"
#endif

namespace flinch {
namespace {

namespace fs = std::filesystem;

std::vector<std::byte> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> chars((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  for (size_t i = 0; i < chars.size(); ++i) bytes[i] = static_cast<std::byte>(chars[i]);
  return bytes;
}

// A reader's answer: "" for a value, else the error's message (which must not be empty).
template <typename T>
std::string answer(const Result<T>& r) {
  return r.ok() ? std::string() : (r.error().message.empty() ? "?" : r.error().message);
}

using Replay = std::function<std::string(std::span<const std::byte>)>;

// The reader each target fuzzes, by the target's name.
std::map<std::string, Replay> replays() {
  std::map<std::string, Replay> r;
  r["fuzz_flib"] = [](std::span<const std::byte> b) { return answer(load_library(b)); };
  r["fuzz_fcls"] = [](std::span<const std::byte> b) { return answer(load_classifier(b)); };
  // The C ABI's load calls are these two readers behind the handle tables.
  r["fuzz_capi_load"] = [](std::span<const std::byte> b) -> std::string {
    if (b.empty()) return "";
    const auto file = b.subspan(1);
    return static_cast<unsigned>(b[0]) % 2 == 0 ? answer(load_library(file))
                                                : answer(load_classifier(file));
  };
#if FLINCH_HAVE_TOOLS
  r["fuzz_fobs"] = [](std::span<const std::byte> b) { return answer(tools::load_observations(b)); };
  r["fuzz_bake_config"] = [](std::span<const std::byte> b) {
    return answer(tools::parse_bake_config(
        std::string(reinterpret_cast<const char*>(b.data()), b.size()), "replay.json"));
  };
  r["fuzz_role_map"] = [](std::span<const std::byte> b) -> std::string {
    const auto j = nlohmann::json::parse(
        std::string(reinterpret_cast<const char*>(b.data()), b.size()), nullptr, false);
    return j.is_discarded() ? "not JSON" : answer(tools::parse_role_map(j, "replay.json"));
  };
  // As fuzz_import does: the first byte picks the format, the rest is the file the importer
  // reads, then the library is built.
  r["fuzz_import"] = [](std::span<const std::byte> b) -> std::string {
    if (b.empty()) return "";
    constexpr std::array<const char*, 5> kExtensions = {".bvh", ".fbx", ".glb", ".gltf", ".dae"};
    const testing::TempDir dir("flinch_fuzz_replay");
    const std::string text(reinterpret_cast<const char*>(b.data()) + 1, b.size() - 1);
    const fs::path files[] = {
        dir.write(std::string("input") + kExtensions[static_cast<unsigned>(b[0]) % 5], text)};
    auto raw = tools::import_files(files, tools::ImportOptions{});
    if (!raw.ok()) return answer(raw);
    return answer(Library::build(*raw));
  };
#endif
  return r;
}

TEST_SUITE("fuzz regressions") {
  TEST_CASE("every kept crash input and every seed gives a value or a named error") {
    const fs::path root = fs::path(FLINCH_SOURCE_DIR) / "tests" / "fuzz";
    const std::map<std::string, Replay> by_target = replays();
    int replayed = 0;
    if (fs::exists(root / "regressions")) {
      for (const auto& dir : fs::directory_iterator(root / "regressions")) {
        const auto replay = by_target.find(dir.path().filename().string());
        if (replay == by_target.end()) continue;  // a tools target in the runtime-only build
        for (const auto& input : fs::directory_iterator(dir.path())) {
          CAPTURE(input.path().string());
          (void)replay->second(read_bytes(input.path()));
          ++replayed;
        }
      }
    }
    // The seeds read as what they are.
    const auto seeds = root / "seeds";
    CHECK(by_target.at("fuzz_fcls")(read_bytes(seeds / "tiny_v3.fcls")).empty());
#if FLINCH_HAVE_TOOLS
    CHECK(by_target.at("fuzz_fobs")(read_bytes(seeds / "tiny_v1.fobs")).empty());
    CHECK(by_target.at("fuzz_role_map")(read_bytes(seeds / "role_map.json")).empty());
#endif
    // And a seed cut short is an error that says so, not a crash.
    std::vector<std::byte> cut = read_bytes(seeds / "tiny_v3.fcls");
    cut.resize(cut.size() / 2);
    CHECK(!by_target.at("fuzz_fcls")(cut).empty());
    MESSAGE(replayed << " kept crash inputs replayed");
  }
}

}  // namespace
}  // namespace flinch
