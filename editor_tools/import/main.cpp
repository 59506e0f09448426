// SPDX-License-Identifier: MIT
// flinch-import: mocap / model files (BVH, FBX, glTF, COLLADA) or a manifest of tagged clips to a
// clip library archive (.flib). Prints one report line per clip: file, take, unit, axes, frames,
// duration and the naming convention the skeleton was mapped with.
#include <cstdio>
#include <cxxopts.hpp>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "editor_tools/lib/common/cli.h"
#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/import/importer.h"
#include "runtime/io/library_archive.h"

namespace {

namespace fs = std::filesystem;
using flinch::tools::ImportedClipReport;
using flinch::tools::ImportOptions;
using flinch::tools::UpAxis;

int fail(const std::string& message) { return flinch::tools::cli::fail("flinch-import", message); }

/// Which roles the names gave, which geometry decided and which were derived; and translation
/// channels the clips do not carry.
void print_roles(const flinch::tools::FileReport& f) {
  int by_name = 0;
  std::string others;
  for (const flinch::tools::RoleReport& role : f.roles) {
    if (role.matched_by == flinch::RoleMatch::kName) {
      ++by_name;
      continue;
    }
    others += (others.empty() ? "" : ", ") + std::string(flinch::role_name(role.role)) + " " +
              std::string(flinch::tools::role_match_label(role.matched_by)) +
              (role.joint.empty() ? "" : " (" + role.joint + ")");
  }
  std::printf("  roles: %d by name%s%s\n", by_name, others.empty() ? "" : "; ", others.c_str());
  const flinch::tools::TranslationReport& t = f.translations;
  if (t.animated_joints > 0) {
    std::printf(
        "  translation channels: %d joint(s) below the root move off their rest offsets, '%s' "
        "by up to %.1f mm; Flinch keeps bone lengths, so the clips do not carry these moves\n",
        t.animated_joints, t.worst_joint.c_str(), 1000.0 * t.worst_m);
  }
}

void print_report(const std::vector<ImportedClipReport>& reports) {
  for (const ImportedClipReport& r : reports) {
    const auto& f = r.file;
    std::printf(
        "%-36s file %s take '%s': unit %s (%s, %.5g m) up %s forward %s (%s), %d frames at %.4g "
        "Hz, %.3f s, %s%s\n",
        r.clip.c_str(), f.file.filename().string().c_str(), r.take.c_str(), f.unit.c_str(),
        f.unit_source.c_str(), f.metres_per_unit, f.up_axis.c_str(), f.forward_axis.c_str(),
        f.axes_source.c_str(), r.frames, static_cast<double>(r.frame_rate),
        static_cast<double>(r.duration),
        std::string(flinch::naming_convention_label(f.convention)).c_str(),
        r.mirrored ? ", mirrored" : "");
    if (&r == &reports.front() || (&r - 1)->file.file != f.file) print_roles(f);
  }
}

/// Command-line flags to import options; errors name the flag.
flinch::Result<ImportOptions> options_from(const cxxopts::ParseResult& args) {
  ImportOptions o;
  o.unit = args["unit"].as<std::string>();
  if (auto u = flinch::tools::parse_unit(o.unit); !u.ok()) {
    return flinch::make_error(u.error().code, "--unit: " + u.error().message);
  }
  const std::string up = args["up"].as<std::string>();
  if (up == "y") {
    o.up = UpAxis::kY;
  } else if (up == "z") {
    o.up = UpAxis::kZ;
  } else if (up != "auto") {
    return flinch::make_error(flinch::ErrorCode::kInvalidArgument,
                              "--up: '" + up + "' is not auto, y or z");
  }
  o.forward = args["forward"].as<std::string>();
  o.fps = args["fps"].as<double>();
  if (!(o.fps >= 0.0 && o.fps <= 1000.0)) {
    return flinch::make_error(flinch::ErrorCode::kInvalidArgument, "--fps: must be in [0, 1000]");
  }
  if (args.count("role-map")) o.role_map_file = args["role-map"].as<std::string>();
  o.mirror = args.count("mirror") > 0;
  return o;
}

int run(const cxxopts::ParseResult& args) {
  const fs::path output = args["output"].as<std::string>();
  std::vector<fs::path> files;
  if (args.count("files")) {
    for (const std::string& f : args["files"].as<std::vector<std::string>>()) files.emplace_back(f);
  }
  const bool manifest = args.count("manifest") > 0;
  if (manifest == !files.empty()) {
    throw flinch::tools::cli::UsageError(
        "give either --manifest or input files (not both, not neither)");
  }
  std::vector<ImportedClipReport> reports;
  flinch::Result<flinch::RawLibrary> raw = flinch::make_error(flinch::ErrorCode::kInternal, "");
  if (manifest) {
    raw = flinch::tools::import_manifest(args["manifest"].as<std::string>(), &reports,
                                         args.count("mirror") > 0);
  } else {
    auto options = options_from(args);
    if (!options.ok()) throw flinch::tools::cli::UsageError(options.error().message);
    raw = flinch::tools::import_files(files, *options, &reports);
  }
  if (!raw.ok()) return fail(raw.error().message);
  auto library = flinch::Library::build(*raw);
  if (!library.ok()) return fail(output.string() + ": " + library.error().message);
  const std::vector<std::byte> bytes = flinch::save_library(*library);
  if (auto s = flinch::tools::write_file_bytes(output, bytes); !s) return fail(s.error().message);
  print_report(reports);
  std::printf("wrote %s: %d clips, %zu bytes\n", output.string().c_str(), library->clip_count(),
              bytes.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = flinch::tools::cli;
  cxxopts::Options options = cli::make_options(
      "flinch-import", "Import mocap/model files or a manifest into a clip library (.flib)");
  // clang-format off
  options.add_options()
      ("o,output", "output library (.flib)", cxxopts::value<std::string>())
      ("manifest", "manifest (JSON) of tagged clips; it carries its own unit/up/role map",
       cxxopts::value<std::string>())
      ("mirror", "add a mirrored copy of every non-idle clip")
      ("unit", "auto | m | cm | mm | inch | cmu | <metres per unit>",
       cxxopts::value<std::string>()->default_value("auto"))
      ("up", "auto | y | z", cxxopts::value<std::string>()->default_value("auto"))
      ("forward", "auto | +x | -x | +y | -y | +z | -z (the file's forward axis)",
       cxxopts::value<std::string>()->default_value("auto"))
      ("fps", "resample rate in Hz (0 = the file's own)",
       cxxopts::value<double>()->default_value("0"))
      ("role-map", "JSON role map {\"pelvis\": \"Hips\", ...}", cxxopts::value<std::string>())
      ("files", "input files", cxxopts::value<std::vector<std::string>>());
  // clang-format on
  options.parse_positional({"files"});
  options.positional_help("[files...]");
  return cli::run(options, argc, argv, [](const cxxopts::ParseResult& args) {
    cli::required(args, "output");
    return run(args);
  });
}
