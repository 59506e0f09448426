// SPDX-License-Identifier: MIT
// flinch-inspect: prints what a clip library archive (.flib) holds: the skeleton, every clip with
// its tags and duration, and the mechanical work each clip costs each body segment. On request it
// also draws the clips as PNG contact sheets (--filmstrip DIR, --overview FILE.png).
#include <cstdio>
#include <cxxopts.hpp>
#include <filesystem>
#include <iostream>
#include <set>
#include <string>

#include "editor_tools/lib/common/cli.h"
#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/render/filmstrip.h"
#include "runtime/anim/humanoid.h"
#include "runtime/body/body_model.h"
#include "runtime/io/library_archive.h"

namespace {

using flinch::Library;

void print_skeleton(const flinch::Skeleton& s) {
  std::printf("skeleton: %d joints\n", s.joint_count());
  for (int j = 0; j < s.joint_count(); ++j) {
    const flinch::Vec3& o = s.bind_local(j).translation;
    const int p = s.parent(j);
    std::printf("  %2d %-12s parent %-12s offset (%7.3f %7.3f %7.3f) m\n", j,
                std::string(s.name(j)).c_str(), p < 0 ? "-" : std::string(s.name(p)).c_str(), o.x(),
                o.y(), o.z());
  }
}

std::string tag_text(const flinch::ClipTags& t) {
  if (t.is_idle) return "idle";
  std::string s = std::string(to_string(t.region)) + "/" + std::string(to_string(t.direction)) +
                  "/" + std::string(to_string(t.intensity));
  if (!t.action.empty()) s += " " + t.action;
  if (t.apex_time >= 0.0f) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " apex %.2fs", static_cast<double>(t.apex_time));
    s += buf;
  }
  s += t.ends_at_stance ? " ends-at-stance" : " holds";
  return s;
}

void print_clips(const Library& lib) {
  std::printf("clips: %d\n", lib.clip_count());
  for (const flinch::Clip& c : lib.clips()) {
    std::printf("  %-32s %5d frames %6.1f Hz %7.3f s%s  %s\n", std::string(c.name()).c_str(),
                c.frame_count(), static_cast<double>(c.frame_rate()),
                static_cast<double>(c.duration()), c.looping() ? " loop" : "",
                tag_text(c.tags()).c_str());
  }
}

int print_work(const Library& lib) {
  auto body = flinch::BodyModel::build(lib.skeleton(), flinch::BodyModelDef{});
  if (!body.ok()) {
    std::fprintf(stderr, "flinch-inspect: body model: %s\n", body.error().message.c_str());
    return 1;
  }
  std::printf("work per segment [J] (body model %.0f kg):\n",
              static_cast<double>(flinch::BodyModelDef{}.total_mass));
  std::printf("  %-32s %9s", "clip", "total");
  for (int s = 0; s < flinch::kSegmentCount; ++s) {
    std::printf(" %9s", std::string(segment_name(static_cast<flinch::Segment>(s))).c_str());
  }
  std::printf("\n");
  for (const flinch::Clip& c : lib.clips()) {
    const auto work = flinch::clip_work(*body, lib.skeleton(), c);
    float total = 0.0f;
    for (float w : work) total += w;
    std::printf("  %-32s %9.2f", std::string(c.name()).c_str(), static_cast<double>(total));
    for (float w : work) std::printf(" %9.2f", static_cast<double>(w));
    std::printf("\n");
  }
  return 0;
}

// One sheet per clip, named after the clip; a name that sanitises to one already taken gets a
// "-2", "-3"... suffix so that no sheet overwrites another.
int write_filmstrips(const Library& lib, const std::filesystem::path& dir) {
  std::set<std::string> used;
  for (const flinch::Clip& c : lib.clips()) {
    const std::string base = flinch::tools::sanitize_file_name(c.name());
    std::string name = base;
    for (int n = 2; !used.insert(name).second; ++n) name = base + "-" + std::to_string(n);
    const std::filesystem::path png = dir / (name + ".png");
    const flinch::Status st = flinch::tools::render_clip_filmstrip(lib.skeleton(), c, {}, png);
    if (!st.ok()) {
      std::fprintf(stderr, "flinch-inspect: %s\n", st.error().message.c_str());
      return 1;
    }
    std::printf("wrote %s\n", png.string().c_str());
  }
  return 0;
}

int write_overview(const Library& lib, const std::filesystem::path& png) {
  const flinch::Status st = flinch::tools::render_library_overview(lib, png);
  if (!st.ok()) {
    std::fprintf(stderr, "flinch-inspect: %s\n", st.error().message.c_str());
    return 1;
  }
  std::printf("wrote %s\n", png.string().c_str());
  return 0;
}

int write_sheets(const Library& lib, const cxxopts::ParseResult& args) {
  int rc = 0;
  if (args.count("filmstrip")) rc = write_filmstrips(lib, args["filmstrip"].as<std::string>());
  if (rc == 0 && args.count("overview")) {
    rc = write_overview(lib, args["overview"].as<std::string>());
  }
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = flinch::tools::cli;
  cxxopts::Options options =
      cli::make_options("flinch-inspect", "Print a Flinch clip library (.flib)");
  options.add_options()("library", "the .flib file", cxxopts::value<std::string>())(
      "no-work", "skip the per-segment work table");
  options.add_options("Contact sheets")("filmstrip", "write a PNG filmstrip of each clip into DIR",
                                        cxxopts::value<std::string>(),
                                        "DIR")("overview", "write a PNG sheet of all clips to FILE",
                                               cxxopts::value<std::string>(), "FILE.png");
  options.parse_positional({"library"});
  options.positional_help("library.flib");
  return cli::run(options, argc, argv, [](const cxxopts::ParseResult& args) {
    if (!args.count("library")) throw cli::UsageError("give the library (.flib) to inspect");
    const std::string path = args["library"].as<std::string>();
    auto bytes = flinch::tools::read_file_bytes(path);
    if (!bytes.ok()) return cli::fail("flinch-inspect", bytes.error().message);
    auto lib = flinch::load_library(*bytes);
    if (!lib.ok()) return cli::fail("flinch-inspect", path + ": " + lib.error().message);
    std::printf("library: %s (%zu bytes, checksum %016llx)\n", path.c_str(), bytes->size(),
                static_cast<unsigned long long>(flinch::library_checksum(*bytes).value()));
    print_skeleton(lib->skeleton());
    print_clips(*lib);
    if (!args.count("no-work")) {
      if (const int rc = print_work(*lib); rc != 0) return rc;
    }
    return write_sheets(*lib, args);
  });
}
