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
#include "editor_tools/lib/common/cli.h"
#include "editor_tools/lib/common/file_io.h"
#include "runtime/io/library_archive.h"

namespace {

using namespace flinch;
using namespace flinch::tools;
namespace cli = flinch::tools::cli;

int fail(const std::string& message) { return cli::fail("flinch-author", message); }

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

struct Args {
  std::string library;
  std::string base;
  std::string idle_from;
  std::string output;
  std::string clips = "clips";
  bool mirror = true;
  bool report = false;
};

Args parse_args(const cxxopts::ParseResult& parsed) {
  Args a;
  if (parsed.count("library")) a.library = parsed["library"].as<std::string>();
  if (parsed.count("base")) a.base = parsed["base"].as<std::string>();
  if (a.library.empty() == a.base.empty()) {
    throw cli::UsageError("give --library (sources) or --base (a built library), one of them");
  }
  a.output = cli::required(parsed, "output");
  a.clips = parsed["clips"].as<std::string>();
  if (parsed.count("idle-from")) a.idle_from = parsed["idle-from"].as<std::string>();
  a.mirror = parsed.count("no-mirror") == 0;
  a.report = parsed.count("report") > 0;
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

int run(const Args& args) {
  auto raw = args.base.empty() ? authored(args) : built_library(args.base);
  if (!raw.ok()) return fail(raw.error().message);
  if (!args.idle_from.empty()) {
    auto idle = built_library_archive(args.idle_from);
    if (!idle.ok()) return fail(idle.error().message);
    if (Status s = replace_idle(*raw, *idle); !s) {
      return fail(args.idle_from + ": " + s.error().message);
    }
  }
  auto built = Library::build(*raw);
  if (!built.ok()) return fail(built.error().message);
  const std::vector<std::byte> bytes = save_library(*built);
  if (Status s = write_file_bytes(args.output, bytes); !s) return fail(s.error().message);
  std::printf("flinch-author: wrote %s: %d clips, %zu bytes\n", args.output.c_str(),
              built->clip_count(), bytes.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  cxxopts::Options options = cli::make_options(
      "flinch-author", "Build a clip library (.flib) from key-posed clip sources, checked");
  // clang-format off
  options.add_options()
      ("library", "folder with stance.json, idle.json and clips/*.json",
       cxxopts::value<std::string>(), "FOLDER")
      ("clips", "read the clips from FOLDER/NAME/ instead of clips/ (reactions: the hit "
       "reactions)", cxxopts::value<std::string>()->default_value("clips"), "NAME")
      ("base", "a built library to start from instead of sources",
       cxxopts::value<std::string>(), "FILE.flib")
      ("idle-from", "a library whose idle clip (flinch-import, \"idle\": true) replaces the "
       "library's idle: a character's own idle", cxxopts::value<std::string>(), "FILE.flib")
      ("o,output", "archive to write", cxxopts::value<std::string>(), "FILE.flib")
      ("no-mirror", "do not add the mirrored clips")
      ("report", "print the quality measures of every clip");
  // clang-format on
  return cli::run(options, argc, argv,
                  [](const cxxopts::ParseResult& parsed) { return run(parse_args(parsed)); });
}
