// SPDX-License-Identifier: MIT
// REQUIRE_OK(r): a Result or Status must hold no error; the failure message is the error's.
// Written out as REQUIRE_MESSAGE(r.ok(), r.error().message), the message is evaluated even when
// the check passes whenever doctest reports passing checks (-s), and error() on a value throws.
#pragma once

#include <doctest/doctest.h>

#include <string>

namespace flinch::testing {

template <class R>
std::string error_text(const R& r) {
  return r.ok() ? std::string() : r.error().message;
}

}  // namespace flinch::testing

#define REQUIRE_OK(r) REQUIRE_MESSAGE((r).ok(), ::flinch::testing::error_text(r))
