// SPDX-License-Identifier: MIT
// One command-line convention for every flinch-* tool, for the build farm's scripts as much as for
// a person: -h/--help prints the usage on stdout and exits 0; --version prints Flinch's release
// and the archive format versions this build reads and writes, on stdout, and exits 0; the exit
// code is 0 when done, 1 when the work failed (the message, on stderr, names the file and the
// field), 2 on bad usage (an unknown option, a missing or malformed value: the message says so
// and points at --help). Options are cxxopts', in every tool.
#pragma once

#include <cxxopts.hpp>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace flinch::tools::cli {

inline constexpr int kExitDone = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitUsage = 2;

/// A usage error that a tool's run finds after parsing (a required option left out, a value out
/// of range): cli::run() exits 2 with its message.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "<tool> <release>" and, a line each, the format versions of .flib, .fcls and .fobs that this
/// build reads and the one it writes.
std::string version_text(std::string_view tool);

/// A tool's options, with -h/--help and --version already there. `tool` is the command as typed
/// ("flinch-bake", "flinch-bake merge").
cxxopts::Options make_options(const std::string& tool, const std::string& summary);

/// Parses argv with `options` and answers --help and --version; otherwise returns what `run`
/// returns for the parsed arguments. A parse error or a UsageError exits kExitUsage, with
/// "<tool>: <message>; see --help" on stderr.
int run(cxxopts::Options& options, int argc, char** argv,
        const std::function<int(const cxxopts::ParseResult&)>& body);

/// Prints "<tool>: <message>" on stderr; returns kExitFailed.
int fail(std::string_view tool, const std::string& message);

/// The value of option `name`, which the tool requires: a UsageError naming it when absent.
std::string required(const cxxopts::ParseResult& args, const std::string& name);

}  // namespace flinch::tools::cli
