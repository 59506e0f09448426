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
#include "common/gltf_model.h"
#include "common/gltf_writer.h"
#include "common/png_image.h"
#include "common/rigid_math.h"
#include "common/skinned_gltf.h"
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
  flinch_library reactions{};  ///< The hit reactions (reactions.flib).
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
  const std::vector<char> reaction_bytes = read_bytes(assets / "reactions.flib");
  check(out.ctx,
        flinch_library_load(out.ctx, reaction_bytes.data(), reaction_bytes.size(), &out.reactions),
        (assets / "reactions.flib").string());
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

inline flinch_transform to_flinch(const Rigid& r) {
  flinch_transform t{};
  write_transform(r, t.translation, t.rotation);
  return t;
}
inline Rigid from_flinch(const flinch_transform& t) {
  return {normalized({t.rotation[0], t.rotation[1], t.rotation[2], t.rotation[3]}),
          {t.translation[0], t.translation[1], t.translation[2]}};
}

/// A host's skeleton in the arrays flinch_character_def points at.
struct HostSkeleton {
  std::vector<std::string> names;
  std::vector<int32_t> parents;
  std::vector<flinch_transform> bind_pose;
  std::vector<const char*> name_pointers() const {
    std::vector<const char*> out;
    for (const std::string& n : names) out.push_back(n.c_str());
    return out;
  }
};
inline HostSkeleton host_skeleton(const TakeSkeleton& s) {
  HostSkeleton out{s.names, s.parents, {}};
  for (const Rigid& b : s.bind_local) out.bind_pose.push_back(to_flinch(b));
  return out;
}

/// A def for a character on `skeleton`, driven by the loaded library and classifier. It points
/// into `skeleton` and `names` (skeleton.name_pointers()), which must outlive the create call.
inline flinch_character_def character_def(const LoadedAssets& assets, const HostSkeleton& skeleton,
                                          const std::vector<const char*>& names) {
  flinch_character_def def = flinch_default_character_def();
  def.library = assets.lib;
  def.classifier = assets.cls;
  def.joint_count = static_cast<uint32_t>(names.size());
  def.joint_names = names.data();
  def.joint_parents = skeleton.parents.data();
  def.bind_pose = skeleton.bind_pose.data();
  return def;
}

/// A skinned model and its first skin as a host skeleton (the rig a game would hand Flinch).
struct SkinnedModel {
  GltfModel model;
  SkinRig rig;
};
inline SkinnedModel load_skinned_model(const std::filesystem::path& path) {
  SkinnedModel out;
  if (std::string e = read_gltf_file(path, out.model); !e.empty()) die(e);
  if (std::string e = skin_rig(out.model, 0, out.rig); !e.empty()) die(path.string() + ": " + e);
  return out;
}

/// The character's FLINCH_POSE_LOCAL pose with its placement applied to the root, so that the
/// root sits in the scene: a take's frame, a PosedAnimation's key.
inline std::vector<Rigid> scene_pose(flinch_context ctx, flinch_world world,
                                     flinch_character character, size_t joints) {
  std::vector<flinch_transform> local(joints);
  check(ctx,
        flinch_character_get_pose(world, character, FLINCH_POSE_LOCAL, local.data(),
                                  static_cast<uint32_t>(joints), nullptr),
        "pose");
  flinch_transform placement;
  check(ctx, flinch_character_get_placement(world, character, &placement), "placement");
  std::vector<Rigid> pose;
  for (const flinch_transform& t : local) pose.push_back(from_flinch(t));
  pose[0] = compose(from_flinch(placement), pose[0]);
  return pose;
}

/// Writes `model` with `animations` to `path` (.glb for a .glb name, else .gltf).
inline void write_skinned_model(const std::filesystem::path& path, const SkinnedModel& model,
                                const std::vector<PosedAnimation>& animations,
                                const SkinnedExport& options) {
  std::string bytes;
  const bool glb = path.extension() == ".glb";
  if (std::string e = write_skinned_gltf(model.model, model.rig, animations, options, glb, bytes);
      !e.empty()) {
    die("cannot write " + path.string() + ": " + e);
  }
  write_output(path, bytes);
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

/// Writes `take` as `gltf_stem`.gltf (the skeleton's mannequin; `stem` when empty) and
/// `stem`.bvh into `out`, which is made if missing.
inline void write_take(const std::filesystem::path& out, const Take& take, const std::string& stem,
                       const std::string& gltf_stem = {}) {
  if (const std::string problem = take_problem(take); !problem.empty()) {
    die("the recorded take cannot be written: " + problem);
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) die("cannot create " + out.string() + ": " + ec.message());
  write_output(out / ((gltf_stem.empty() ? stem : gltf_stem) + ".gltf"), gltf_document(take));
  write_output(out / (stem + ".bvh"), bvh_document(take));
}

/// Throw `index` (from 1)'s filmstrip, throw_NN.png in `out`, of the take's frames first..last.
inline void write_throw_filmstrip(const std::filesystem::path& out, size_t index, const Take& take,
                                  size_t first, size_t last, const FilmstripStyle& style,
                                  const char* prefix = "throw") {
  char name[48];
  std::snprintf(name, sizeof name, "%s_%02zu.png", prefix, index);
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
