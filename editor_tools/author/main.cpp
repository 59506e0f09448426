// SPDX-License-Identifier: MIT
// flinch-author: builds the default clip library from its JSON sources.
//
//   flinch-author --library assets/library -o assets/default.flib [--no-mirror] [--report]
//   flinch-author --base built.flib --idle-from own_idle.flib -o character.flib
//
// Reads <library>/stance.json, <library>/idle.json and every <library>/clips/*.json (in file-name
// order), authors the idle and every clip (plus its mirror), checks each against the library's
// acceptance limits (editor_tools/lib/author/motion_checks.h) and writes the archive atomically.
// Any error, in a source or in a check, names the file and nothing is written. The output is a
// pure function of the sources: rerunning gives the same bytes.
//
// --idle-from puts a character's own idle in the library in place of the authored one (the idle
// clip of a library flinch-import made from the character's idle animation; see
// editor_tools/lib/author/library_idle.h); --base starts from a built library instead of the
// sources (its clips were checked when it was authored, and are not checked again).
#include <cstdio>
#include <string>
#include <vector>

#include "editor_tools/lib/author/clip_author.h"
#include "editor_tools/lib/author/library_idle.h"
#include "editor_tools/lib/author/motion_checks.h"
#include "editor_tools/lib/common/file_io.h"
#include "runtime/io/library_archive.h"

namespace {

using namespace flinch;
using namespace flinch::tools;

int fail(const std::string& message) {
  std::fprintf(stderr, "flinch-author: %s\n", message.c_str());
  return 1;
}

double mm(float m) { return 1000.0 * static_cast<double>(m); }
double cm(float m) { return 100.0 * static_cast<double>(m); }

void print_stance(const Skeleton& skeleton, const Stance& stance) {
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  local_to_model(skeleton, stance.pose, model);
  const Vec3 com = center_of_mass(BodyModel::build(skeleton).value(), model);
  const float knee =
      angles_from_rotation(Role::kShinL, stance.pose.rotations[index_of(Role::kShinL)]).flex;
  std::printf(
      "stance: pelvis height %.3f m, knees %.1f deg, COM (%.3f, %.3f, %.3f) m, "
      "ankles at z %.3f m\n",
      static_cast<double>(stance.pelvis_position.y()), static_cast<double>(knee),
      static_cast<double>(com.x()), static_cast<double>(com.y()), static_cast<double>(com.z()),
      static_cast<double>(stance.foot_spot[0].z()));
}

void print_report(const ClipReport& r) {
  const double t_single =
      r.single_support.frames_checked > 0 ? cm(r.single_support.min_margin_m) : 0.0;
  std::printf(
      "  %-42s slide %4.1f mm  sole %+5.1f mm  COM2 %+5.1f cm  COM1 %+5.1f cm  "
      "flight %.2f s  ROM %4.1f  speed %3.0f%% %-11s  start %4.1f mm  end %5.1f mm\n",
      r.name.c_str(), mm(r.slide.max_m), mm(r.ground.lowest_m), cm(r.double_support.min_margin_m),
      t_single, static_cast<double>(r.flight.longest_s),
      static_cast<double>(r.rom.worst_excess_deg), 100.0 * static_cast<double>(r.speed.worst_ratio),
      std::string(role_name(r.speed.role)).c_str(), mm(r.start_distance_m), mm(r.end_distance_m));
  if (!r.rom.what.empty()) std::printf("      worst angle: %s\n", r.rom.what.c_str());
}

// Every acceptance failure of every clip, each naming its source file.
std::vector<std::string> check_library(const AuthoredLibrary& lib, bool report) {
  const Skeleton skeleton = authoring_skeleton();
  std::vector<std::string> failures;
  if (report) print_stance(skeleton, lib.stance);
  for (size_t i = 0; i < lib.library.clips.size(); ++i) {
    const RawClip& clip = lib.library.clips[i];
    const ClipReport r = measure_clip(skeleton, clip, lib.stance.pose);
    if (report) print_report(r);
    for (const std::string& f : acceptance_failures(r, clip)) {
      failures.push_back(lib.clip_files[i] + ": clip '" + clip.name + "': " + f);
    }
  }
  for (const std::string& d : near_duplicates(skeleton, lib.library.clips)) {
    failures.push_back("near-duplicate clips: " + d);
  }
  return failures;
}

constexpr const char* kUsage =
    "usage: flinch-author (--library <folder> | --base <file.flib>) -o <file.flib>\n"
    "                     [--clips <name>] [--idle-from <file.flib>] [--no-mirror] [--report]\n"
    "  --library <folder>  folder with stance.json, idle.json and clips/*.json\n"
    "  --clips <name>      read the clips from <folder>/<name>/ instead of clips/ (reactions:\n"
    "                      the hit reactions)\n"
    "  --base <file.flib>  a built library to start from instead of sources\n"
    "  --idle-from <file>  a library whose idle clip (flinch-import, \"idle\": true) replaces the\n"
    "                      library's idle: a character's own idle\n"
    "  -o, --output <file> archive to write\n"
    "  --no-mirror         do not add the mirrored clips\n"
    "  --report            print the quality measures of every clip\n";

struct Args {
  std::string library;
  std::string base;
  std::string idle_from;
  std::string output;
  std::string clips = "clips";
  bool mirror = true;
  bool report = false;
  bool help = false;
};

// Seven flags: parsed by hand, which keeps the tool free of an option library.
Result<Args> parse_args(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--library" && has_value) {
      a.library = argv[++i];
    } else if (arg == "--base" && has_value) {
      a.base = argv[++i];
    } else if (arg == "--clips" && has_value) {
      a.clips = argv[++i];
    } else if (arg == "--idle-from" && has_value) {
      a.idle_from = argv[++i];
    } else if ((arg == "-o" || arg == "--output") && has_value) {
      a.output = argv[++i];
    } else if (arg == "--no-mirror") {
      a.mirror = false;
    } else if (arg == "--report") {
      a.report = true;
    } else if (arg == "-h" || arg == "--help") {
      a.help = true;
    } else {
      return make_error(ErrorCode::kInvalidArgument,
                        "unknown or incomplete argument '" + arg + "'\n" + kUsage);
    }
  }
  if (!a.help && (a.library.empty() == a.base.empty() || a.output.empty())) {
    return make_error(ErrorCode::kInvalidArgument,
                      std::string("needs --library or --base, and -o\n") + kUsage);
  }
  return a;
}

// The library from its sources, authored and checked.
Result<RawLibrary> authored(const Args& args) {
  LibraryBuildOptions build;
  build.mirror = args.mirror;
  build.clips = args.clips;
  auto lib = author_library(args.library, build);
  if (!lib.ok()) return lib.error();
  const std::vector<std::string> failures = check_library(*lib, args.report);
  for (const std::string& f : failures) std::fprintf(stderr, "flinch-author: %s\n", f.c_str());
  if (!failures.empty()) {
    return make_error(ErrorCode::kInvalidArgument,
                      std::to_string(failures.size()) + " check(s) failed; nothing written");
  }
  return std::move(lib->library);
}

Result<Library> built_library_archive(const std::string& path) {
  auto bytes = read_file_bytes(path);
  if (!bytes.ok()) return bytes.error();
  auto library = load_library(*bytes);
  if (!library.ok()) return make_error(library.error().code, path + ": " + library.error().message);
  return library;
}

// A built library's clips and skeleton, to change and build again.
Result<RawLibrary> built_library(const std::string& path) {
  auto library = built_library_archive(path);
  if (!library.ok()) return library.error();
  RawLibrary raw;
  raw.skeleton = library->skeleton().to_raw();
  for (const Clip& clip : library->clips()) raw.clips.push_back(clip.to_raw());
  return raw;
}

}  // namespace

int main(int argc, char** argv) {
  auto args = parse_args(argc, argv);
  if (!args.ok()) return fail(args.error().message);
  if (args->help) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  auto raw = args->base.empty() ? authored(*args) : built_library(args->base);
  if (!raw.ok()) return fail(raw.error().message);
  if (!args->idle_from.empty()) {
    auto idle = built_library_archive(args->idle_from);
    if (!idle.ok()) return fail(idle.error().message);
    if (Status s = replace_idle(*raw, *idle); !s) {
      return fail(args->idle_from + ": " + s.error().message);
    }
  }
  auto built = Library::build(*raw);
  if (!built.ok()) return fail(built.error().message);
  const std::vector<std::byte> bytes = save_library(*built);
  if (Status s = write_file_bytes(args->output, bytes); !s) return fail(s.error().message);
  std::printf("flinch-author: wrote %s: %d clips, %zu bytes\n", args->output.c_str(),
              built->clip_count(), bytes.size());
  return 0;
}
