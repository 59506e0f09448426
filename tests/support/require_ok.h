// SPDX-License-Identifier: MIT
// REQUIRE_OK(r): a Result or Status must hold no error; the failure message is the error's.
// Written out as REQUIRE_MESSAGE(r.ok(), r.error().message), the message is evaluated even when
// the check passes whenever doctest reports passing checks (-s), and error() on a value throws.
// `r` is evaluated once: REQUIRE_OK(scene.step(dt)) steps once, with -s or without.
#pragma once

#include <doctest/doctest.h>

#include <string>

namespace flinch::testing {

template <class R>
std::string error_text(const R& r) {
  return r.ok() ? std::string() : r.error().message;
}

}  // namespace flinch::testing

#define REQUIRE_OK(r)                                                                            \
  do {                                                                                           \
    const auto& flinch_require_ok_ = (r);                                                        \
    REQUIRE_MESSAGE(flinch_require_ok_.ok(), ::flinch::testing::error_text(flinch_require_ok_)); \
  } while (false)
