// SPDX-License-Identifier: MIT
#include "editor_tools/lib/common/cli.h"

#include <cstdio>
#include <iostream>
#include <span>

#include "editor_tools/lib/bake/observations.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/io/library_archive.h"

#ifndef FLINCH_RELEASE_VERSION
#error "FLINCH_RELEASE_VERSION is set by editor_tools/CMakeLists.txt from the project's version"
#endif

namespace flinch::tools::cli {
namespace {

std::string versions_line(const char* extension, std::span<const uint32_t> reads, uint32_t writes) {
  std::string line = std::string(extension) + " reads version";
  line += reads.size() > 1 ? "s " : " ";
  for (size_t i = 0; i < reads.size(); ++i) {
    line += (i > 0 ? ", " : "") + std::to_string(reads[i]);
  }
  return line + ", writes version " + std::to_string(writes) + "\n";
}

}  // namespace

std::string version_text(std::string_view tool) {
  return std::string(tool) + " " FLINCH_RELEASE_VERSION "\n" +
         versions_line(".flib", kLibraryVersionsRead,
                       static_cast<uint32_t>(LibraryFormatVersion::kCurrent)) +
         versions_line(".fcls", kClassifierVersionsRead,
                       static_cast<uint32_t>(ClassifierFormatVersion::kCurrent)) +
         versions_line(".fobs", kObservationVersionsRead, kObservationVersionWritten);
}

cxxopts::Options make_options(const std::string& tool, const std::string& summary) {
  cxxopts::Options options(tool, summary);
  options.add_options("")("h,help", "show this help and exit")(
      "version", "show the version and the archive formats read and written, and exit");
  return options;
}

int run(cxxopts::Options& options, int argc, char** argv,
        const std::function<int(const cxxopts::ParseResult&)>& body) {
  const std::string tool = options.program();
  try {
    const cxxopts::ParseResult args = options.parse(argc, argv);
    if (args.count("help")) {
      std::cout << options.help() << std::flush;
      return kExitDone;
    }
    if (args.count("version")) {
      std::cout << version_text(tool) << std::flush;
      return kExitDone;
    }
    return body(args);
  } catch (const cxxopts::exceptions::exception& e) {
    std::fprintf(stderr, "%s: %s; see --help\n", tool.c_str(), e.what());
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s; see --help\n", tool.c_str(), e.what());
  }
  return kExitUsage;
}

int fail(std::string_view tool, const std::string& message) {
  std::fprintf(stderr, "%.*s: %s\n", static_cast<int>(tool.size()), tool.data(), message.c_str());
  return kExitFailed;
}

std::string required(const cxxopts::ParseResult& args, const std::string& name) {
  if (!args.count(name)) throw UsageError("--" + name + " is required");
  return args[name].as<std::string>();
}

}  // namespace flinch::tools::cli
