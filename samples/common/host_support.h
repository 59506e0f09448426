// SPDX-License-Identifier: MIT
// What every sample host does around Flinch's calls: stop with a message, check a result, read an
// asset, load the committed library and classifier, draw seeded random numbers, format a number,
// write a file. Header-only and on flinch.h alone, so each program keeps to the C ABI.
#pragma once

#include <flinch/flinch.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "common/bvh_writer.h"
#include "common/file_output.h"
#include "common/filmstrip.h"
#include "common/gltf_writer.h"
#include "common/png_image.h"
#include "common/take.h"

namespace sample_files {

/// The program's name, for its messages (set once in main).
inline const char*& program_name() {
  static const char* name = "sample";
  return name;
}

[[noreturn]] inline void die(const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", program_name(), message.c_str());
  std::exit(1);
}

/// Stops with Flinch's own message when `r` is not FLINCH_OK.
inline void check(flinch_context ctx, flinch_result r, const std::string& what) {
  if (r != FLINCH_OK) {
    die(what + ": " + flinch_result_string(r) + ": " + flinch_context_last_error(ctx));
  }
}

inline std::vector<char> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) die("cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A context with `assets`/default.flib and `assets`/default.fcls loaded into it.
struct LoadedAssets {
  flinch_context ctx{};
  flinch_library lib{};
  flinch_classifier cls{};
};
inline LoadedAssets load_assets(const std::filesystem::path& assets) {
  LoadedAssets out;
  flinch_context_def context_def = flinch_default_context_def();
  if (flinch_context_create(&context_def, &out.ctx) != FLINCH_OK) die(flinch_last_create_error());
  const std::vector<char> lib_bytes = read_bytes(assets / "default.flib");
  const std::vector<char> cls_bytes = read_bytes(assets / "default.fcls");
  check(out.ctx, flinch_library_load(out.ctx, lib_bytes.data(), lib_bytes.size(), &out.lib),
        (assets / "default.flib").string());
  check(out.ctx, flinch_classifier_load(out.ctx, cls_bytes.data(), cls_bytes.size(), &out.cls),
        (assets / "default.fcls").string());
  return out;
}

/// The host's own random numbers (SplitMix64): a sequence that depends on the seed alone.
struct SplitMix {
  uint64_t state;
  double uniform(double lo, double hi) {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return lo + (hi - lo) * static_cast<double>(z >> 11) / static_cast<double>(1ull << 53);
  }
};

inline std::string fixed(float v, int decimals) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, static_cast<double>(v));
  return buffer;
}

inline void write_output(const std::filesystem::path& path, const std::string& bytes) {
  if (const std::string problem = write_file(path, bytes); !problem.empty()) die(problem);
}

/// What every sample takes on its command line: the assets, the output folder, how many throws
/// and their seed. A program sets its own defaults and adds flags of its own.
struct CommonOptions {
  std::filesystem::path assets = "assets";
  std::filesystem::path out;
  int throws = 1;
  uint64_t seed = 1;
};

/// Reads --headless (ignored: the output is files), --throws (1..99), --seed, --assets and --out
/// into `o`; every other flag goes to `extra(flag, value)`, where value() takes the argument after
/// it, and `extra` returns false for a flag it does not know either.
template <typename Extra>
void parse_arguments(int argc, char** argv, CommonOptions& o, Extra extra) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) die(flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--headless") continue;
    if (flag == "--throws") {
      o.throws = std::stoi(value());
    } else if (flag == "--seed") {
      o.seed = std::stoull(value());
    } else if (flag == "--assets") {
      o.assets = value();
    } else if (flag == "--out") {
      o.out = value();
    } else if (!extra(flag, value)) {
      die("unknown argument " + flag + " (see the comment at the top of samples/" + program_name() +
          ")");
    }
  }
  if (o.throws < 1 || o.throws > 99) die("--throws must be within 1..99");
}

/// Writes `take` as `stem`.gltf and `stem`.bvh into `out`, which is made if missing.
inline void write_take(const std::filesystem::path& out, const Take& take,
                       const std::string& stem) {
  if (const std::string problem = take_problem(take); !problem.empty()) {
    die("the recorded take cannot be written: " + problem);
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) die("cannot create " + out.string() + ": " + ec.message());
  write_output(out / (stem + ".gltf"), gltf_document(take));
  write_output(out / (stem + ".bvh"), bvh_document(take));
}

/// Throw `index` (from 1)'s filmstrip, throw_NN.png in `out`, of the take's frames first..last.
inline void write_throw_filmstrip(const std::filesystem::path& out, size_t index, const Take& take,
                                  size_t first, size_t last, const FilmstripStyle& style) {
  char name[32];
  std::snprintf(name, sizeof name, "throw_%02zu.png", index);
  write_output(out / name, png_bytes(render_filmstrip(take, first, last, style)));
}

/// The recorded frames from a throw at `time` to `seconds` later: [first, last], with frame f
/// holding the state after the step that ends at times[f] (the ball is spawned before the step
/// that starts at `time`, so the first frame with it ends a frame later). last <= first: none.
inline std::pair<size_t, size_t> frames_after(const std::vector<float>& times, float time,
                                              float seconds, float frame) {
  size_t first = 0, last = 0;
  for (size_t f = 0; f < times.size(); ++f) {
    if (times[f] < time + 0.5f * frame) first = f + 1;
    if (times[f] <= time + seconds) last = f;
  }
  return {first, last};
}

}  // namespace sample_files
