// SPDX-License-Identifier: MIT
// must(r): the value of a benchmark's setup step, or an abort that says which step failed. A
// benchmark has no test framework to report to, and timing a half-built setup would mislead.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <source_location>
#include <utility>

#include "runtime/core/result.h"

namespace flinch::bench {

template <typename T>
T must(Result<T> r, std::source_location where = std::source_location::current()) {
  if (!r.ok()) {
    std::fprintf(stderr, "%s:%u: benchmark setup failed: %s\n", where.file_name(),
                 static_cast<unsigned>(where.line()), r.error().message.c_str());
    std::abort();
  }
  return std::move(r).value();
}

}  // namespace flinch::bench
