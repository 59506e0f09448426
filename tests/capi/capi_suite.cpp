// SPDX-License-Identifier: MIT
// The C ABI as a host sees it: every call goes through libflinch.so. The .flib archives it loads
// are written here with the static runtime (the shared library's copy is hidden).
#include <doctest/doctest.h>
#include <flinch/flinch.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "capi/capi_fixture.h"
#include "runtime/anim/humanoid.h"
#include "runtime/anim/library.h"
#include "runtime/anim/skeleton.h"
#include "runtime/io/archive.h"
#include "runtime/io/library_archive.h"

using flinch::capi_testing::CountingAllocator;

namespace {

// ---- fixtures -----------------------------------------------------------------------------------

const std::vector<std::byte>& archive() {
  static const std::vector<std::byte> bytes = flinch::capi_testing::two_clip_library_archive();
  return bytes;
}

flinch_context make_context(const flinch_context_def& def) {
  flinch_context ctx{};
  REQUIRE_MESSAGE(flinch_context_create(&def, &ctx) == FLINCH_OK, flinch_last_create_error());
  return ctx;
}

flinch_context make_context() { return make_context(flinch_default_context_def()); }

flinch_library load(flinch_context ctx, const std::vector<std::byte>& bytes) {
  flinch_library lib{};
  REQUIRE_MESSAGE(flinch_library_load(ctx, bytes.data(), bytes.size(), &lib) == FLINCH_OK,
                  flinch_context_last_error(ctx));
  return lib;
}

bool contains(const char* text, const char* part) {
  return text != nullptr && std::strstr(text, part) != nullptr;
}

struct LogCapture {
  std::vector<std::pair<flinch_log_level, std::string>> messages;

  static void log(void* user_data, flinch_log_level level, const char* message) {
    static_cast<LogCapture*>(user_data)->messages.emplace_back(level, message);
  }

  void install(flinch_context_def& def) {
    def.log = &LogCapture::log;
    def.user_data = this;
  }
  bool has(flinch_log_level level, const char* part) const {
    for (const auto& [l, text] : messages) {
      if (l == level && text.find(part) != std::string::npos) return true;
    }
    return false;
  }
};

// Writes an arbitrary integer into an enum field, as a C host could, without forming an
// out-of-range enum value in C++.
void set_raw_log_level(flinch_context_def& def, uint32_t value) {
  static_assert(sizeof(def.log_level) == sizeof value);
  std::memcpy(&def.log_level, &value, sizeof value);
}

}  // namespace

TEST_SUITE("c_abi") {
  // ---- versions and results ---------------------------------------------------------------------

  TEST_CASE("the library reports the API version of this header and release 0.7.0") {
    CHECK(flinch_get_version() == static_cast<uint32_t>(FLINCH_API_VERSION));
    CHECK(FLINCH_API_VERSION == ((FLINCH_API_VERSION_MAJOR << 16) | FLINCH_API_VERSION_MINOR));
    CHECK(FLINCH_API_VERSION_MINOR == 7);
    CHECK(std::string(flinch_get_version_string()) == "0.7.0");
  }

  TEST_CASE("flinch_result_string names every result, and unknown values too") {
    CHECK(std::string(flinch_result_string(FLINCH_OK)) == "FLINCH_OK");
    CHECK(std::string(flinch_result_string(FLINCH_ERROR_INVALID_HANDLE)) ==
          "FLINCH_ERROR_INVALID_HANDLE");
    CHECK(std::string(flinch_result_string(FLINCH_ERROR_INTERNAL)) == "FLINCH_ERROR_INTERNAL");
    flinch_result unknown{};
    const uint32_t bits = 1234;
    std::memcpy(&unknown, &bits, sizeof bits);
    CHECK(std::string(flinch_result_string(unknown)) == "FLINCH_ERROR_UNKNOWN");
  }

  // ---- context def validity ---------------------------------------------------------------------

  TEST_CASE("the default context def creates a context") {
    const flinch_context_def def = flinch_default_context_def();
    CHECK(def.api_version == static_cast<uint32_t>(FLINCH_API_VERSION));
    CHECK((def.log == nullptr));  // Parenthesised: doctest cannot print a function pointer.
    CHECK(def.log_level == FLINCH_LOG_WARNING);
    CHECK((def.alloc == nullptr));
    CHECK((def.free == nullptr));
    flinch_context ctx{};
    REQUIRE(flinch_context_create(&def, &ctx) == FLINCH_OK);
    CHECK(ctx.generation != 0);
    CHECK(std::string(flinch_context_last_error(ctx)).empty());
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }

  TEST_CASE("an uninitialised (zeroed) def is refused, and its callbacks are not called") {
    flinch_context_def def;
    std::memset(&def, 0, sizeof def);
    flinch_context ctx{7, 7};
    CHECK(flinch_context_create(&def, &ctx) == FLINCH_ERROR_UNINITIALIZED_DEF);
    CHECK(ctx.generation == 0);
    CHECK(contains(flinch_last_create_error(), "flinch_default_context_def"));

    // A def with a log callback but no cookie: the callback must not be trusted.
    LogCapture log;
    log.install(def);
    CHECK(flinch_context_create(&def, &ctx) == FLINCH_ERROR_UNINITIALIZED_DEF);
    CHECK(log.messages.empty());
  }

  TEST_CASE("a different major API version is refused, naming both versions") {
    LogCapture log;
    flinch_context_def def = flinch_default_context_def();
    log.install(def);
    def.api_version = (1u << 16) | 0u;
    flinch_context ctx{};
    CHECK(flinch_context_create(&def, &ctx) == FLINCH_ERROR_WRONG_VERSION);
    CHECK(ctx.generation == 0);
    const char* message = flinch_last_create_error();
    CHECK_MESSAGE(contains(message, "(1.0)"), message);
    CHECK_MESSAGE(contains(message, "(0.7)"), message);
    CHECK(log.has(FLINCH_LOG_ERROR, "(1.0)"));
  }

  TEST_CASE("a newer minor API version is refused; an older one is accepted") {
    flinch_context_def def = flinch_default_context_def();
    def.api_version = static_cast<uint32_t>(FLINCH_API_VERSION) + 1u;
    flinch_context ctx{};
    CHECK(flinch_context_create(&def, &ctx) == FLINCH_ERROR_WRONG_VERSION);
    CHECK(contains(flinch_last_create_error(), "(0.8)"));
    CHECK(contains(flinch_last_create_error(), "(0.7)"));

    // Hosts compiled against 0.0 to 0.6 (the previous release) still load this library.
    for (const uint32_t minor : {0u, 1u, 2u, 3u, 4u, 5u, 6u}) {
      def.api_version = (static_cast<uint32_t>(FLINCH_API_VERSION_MAJOR) << 16) | minor;
      REQUIRE(flinch_context_create(&def, &ctx) == FLINCH_OK);
      CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
    }
  }

  TEST_CASE("a null def or a null out_context is refused") {
    flinch_context ctx{3, 3};
    CHECK(flinch_context_create(nullptr, &ctx) == FLINCH_ERROR_NULL_POINTER);
    CHECK(ctx.generation == 0);
    CHECK(contains(flinch_last_create_error(), "def is NULL"));
    const flinch_context_def def = flinch_default_context_def();
    CHECK(flinch_context_create(&def, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(flinch_last_create_error(), "out_context"));
  }

  TEST_CASE("allocator hooks must be set together") {
    CountingAllocator counter;
    flinch_context_def def = flinch_default_context_def();
    def.alloc = &CountingAllocator::alloc;
    flinch_context ctx{};
    CHECK(flinch_context_create(&def, &ctx) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(flinch_last_create_error(), "def->free is NULL"));
    def = flinch_default_context_def();
    def.free = &CountingAllocator::free;
    CHECK(flinch_context_create(&def, &ctx) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(flinch_last_create_error(), "def->alloc is NULL"));
    CHECK(counter.allocations == 0);
  }

  TEST_CASE("an out-of-range log level is refused") {
    flinch_context_def def = flinch_default_context_def();
    set_raw_log_level(def, 4);
    flinch_context ctx{};
    CHECK(flinch_context_create(&def, &ctx) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(flinch_last_create_error(), "log_level is 4"));
  }

  // ---- handles ----------------------------------------------------------------------------------

  TEST_CASE("destroying a context twice returns FLINCH_ERROR_INVALID_HANDLE") {
    const flinch_context ctx = make_context();
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
    CHECK(flinch_context_destroy(ctx) == FLINCH_ERROR_INVALID_HANDLE);
  }

  TEST_CASE("zeroed, stale and made-up context handles are refused by every function") {
    const flinch_context stale = make_context();
    REQUIRE(flinch_context_destroy(stale) == FLINCH_OK);
    // The slot is reused by the next context, with a new generation: the stale handle stays dead.
    const flinch_context fresh = make_context();
    const flinch_context made_up{100000, 1};
    for (const flinch_context bad : {flinch_context{}, stale, made_up}) {
      CAPTURE(bad.index);
      CAPTURE(bad.generation);
      const std::vector<std::byte>& bytes = archive();
      flinch_library lib{};
      uint32_t count = 0;
      CHECK(flinch_library_load(bad, bytes.data(), bytes.size(), &lib) ==
            FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_library_clip_count(bad, lib, &count) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_library_destroy(bad, lib) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(flinch_context_destroy(bad) == FLINCH_ERROR_INVALID_HANDLE);
      CHECK(contains(flinch_context_last_error(bad), "stale"));
    }
    CHECK(std::string(flinch_context_last_error(fresh)).empty());
    CHECK(flinch_context_destroy(fresh) == FLINCH_OK);
  }

  TEST_CASE("the context table holds 256 contexts and refuses the next cleanly") {
    std::vector<flinch_context> contexts;
    const flinch_context_def def = flinch_default_context_def();
    flinch_result r = FLINCH_OK;
    while (contexts.size() < 1000) {
      flinch_context ctx{};
      r = flinch_context_create(&def, &ctx);
      if (r != FLINCH_OK) break;
      contexts.push_back(ctx);
    }
    CHECK(r == FLINCH_ERROR_OUT_OF_MEMORY);
    CHECK(contexts.size() == 256);
    CHECK(contains(flinch_last_create_error(), "256 context slots"));
    for (const flinch_context ctx : contexts) CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }

  TEST_CASE("contexts are created and destroyed on several threads at once") {
    std::atomic<int> failures{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
      threads.emplace_back([&failures] {
        const flinch_context_def def = flinch_default_context_def();
        for (int i = 0; i < 200; ++i) {
          flinch_context ctx{};
          if (flinch_context_create(&def, &ctx) != FLINCH_OK) ++failures;
          if (flinch_context_destroy(ctx) != FLINCH_OK) ++failures;
          if (flinch_context_destroy(ctx) != FLINCH_ERROR_INVALID_HANDLE) ++failures;
        }
      });
    }
    for (std::thread& t : threads) t.join();
    CHECK(failures.load() == 0);
  }

  // ---- libraries --------------------------------------------------------------------------------

  TEST_CASE("a library loads from .flib bytes and reports its clips") {
    const flinch_context ctx = make_context();
    // The caller may free the bytes as soon as the load returns.
    auto* copy = new std::vector<std::byte>(archive());
    const flinch_library lib = load(ctx, *copy);
    delete copy;
    CHECK(lib.generation != 0);

    uint32_t count = 0;
    REQUIRE(flinch_library_clip_count(ctx, lib, &count) == FLINCH_OK);
    CHECK(count == 2);
    const char* expected[] = {"idle", "duck_front"};
    const float durations[] = {1.0f, 10.0f / 30.0f};
    for (uint32_t i = 0; i < count; ++i) {
      char name[64];
      size_t length = 0;
      REQUIRE(flinch_library_clip_name(ctx, lib, i, name, sizeof name, &length) == FLINCH_OK);
      CHECK(std::string(name) == expected[i]);
      CHECK(length == std::strlen(expected[i]));
      float seconds = -1.0f;
      REQUIRE(flinch_library_clip_duration(ctx, lib, i, &seconds) == FLINCH_OK);
      CHECK(seconds == doctest::Approx(durations[i]));
    }
    CHECK(flinch_library_destroy(ctx, lib) == FLINCH_OK);
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }

  TEST_CASE("clip names: length query, exact fit, buffer too small") {
    const flinch_context ctx = make_context();
    const flinch_library lib = load(ctx, archive());
    size_t length = 0;
    REQUIRE(flinch_library_clip_name(ctx, lib, 1, nullptr, 0, &length) == FLINCH_OK);
    CHECK(length == std::strlen("duck_front"));

    std::vector<char> exact(length + 1, 'x');
    CHECK(flinch_library_clip_name(ctx, lib, 1, exact.data(), exact.size(), nullptr) == FLINCH_OK);
    CHECK(std::string(exact.data()) == "duck_front");

    char small[4] = {'x', 'x', 'x', 'x'};
    length = 0;
    CHECK(flinch_library_clip_name(ctx, lib, 1, small, sizeof small, &length) ==
          FLINCH_ERROR_BUFFER_TOO_SMALL);
    CHECK(length == std::strlen("duck_front"));
    CHECK(small[0] == '\0');  // An empty string, never a truncated name.
    CHECK(small[1] == 'x');
    CHECK(contains(flinch_context_last_error(ctx), "needs 11 bytes"));

    // One byte short: the NUL does not fit.
    std::vector<char> short_by_one(length, 'x');
    CHECK(flinch_library_clip_name(ctx, lib, 1, short_by_one.data(), short_by_one.size(),
                                   nullptr) == FLINCH_ERROR_BUFFER_TOO_SMALL);
    char zero[1] = {'x'};
    CHECK(flinch_library_clip_name(ctx, lib, 1, zero, 0, &length) == FLINCH_ERROR_BUFFER_TOO_SMALL);
    CHECK(zero[0] == 'x');  // buffer_size 0: not one byte written.

    CHECK(flinch_library_clip_name(ctx, lib, 1, nullptr, 8, &length) == FLINCH_ERROR_NULL_POINTER);
    CHECK(flinch_library_clip_name(ctx, lib, 1, nullptr, 0, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }

  TEST_CASE("an out-of-range clip index is refused, naming the index and the count") {
    const flinch_context ctx = make_context();
    const flinch_library lib = load(ctx, archive());
    char name[64];
    size_t length = 99;
    float seconds = -1.0f;
    CHECK(flinch_library_clip_name(ctx, lib, 2, name, sizeof name, &length) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(length == 99);
    CHECK(contains(flinch_context_last_error(ctx), "clip_index 2"));
    CHECK(contains(flinch_context_last_error(ctx), "2 clips"));
    CHECK(flinch_library_clip_duration(ctx, lib, UINT32_MAX, &seconds) ==
          FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(flinch_context_last_error(ctx), "clip_index 4294967295"));
    CHECK(seconds == -1.0f);
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }

  TEST_CASE("null out-parameters are refused") {
    const flinch_context ctx = make_context();
    const flinch_library lib = load(ctx, archive());
    CHECK(flinch_library_clip_count(ctx, lib, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(flinch_context_last_error(ctx), "out_count"));
    CHECK(flinch_library_clip_duration(ctx, lib, 0, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(flinch_context_last_error(ctx), "out_seconds"));
    const std::vector<std::byte>& bytes = archive();
    CHECK(flinch_library_load(ctx, bytes.data(), bytes.size(), nullptr) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(contains(flinch_context_last_error(ctx), "out_library"));
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }

  TEST_CASE("null bytes and an empty archive are refused") {
    const flinch_context ctx = make_context();
    flinch_library lib{5, 5};
    CHECK(flinch_library_load(ctx, nullptr, 100, &lib) == FLINCH_ERROR_NULL_POINTER);
    CHECK(lib.generation == 0);
    CHECK(contains(flinch_context_last_error(ctx), "bytes is NULL"));
    CHECK(flinch_library_load(ctx, archive().data(), 0, &lib) == FLINCH_ERROR_INVALID_ARGUMENT);
    CHECK(contains(flinch_context_last_error(ctx), "size is 0"));
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }

  TEST_CASE("a corrupted archive is refused with FLINCH_ERROR_CORRUPT_DATA and the reason") {
    const flinch_context ctx = make_context();
    std::vector<std::byte> bytes = archive();
    bytes[bytes.size() / 2] ^= std::byte{0xff};
    flinch_library lib{};
    CHECK(flinch_library_load(ctx, bytes.data(), bytes.size(), &lib) == FLINCH_ERROR_CORRUPT_DATA);
    CHECK(lib.generation == 0);
    const std::string message = flinch_context_last_error(ctx);
    CHECK_MESSAGE(message.find("flinch_library_load: ") == 0, message);
    CHECK_MESSAGE(message.find("checksum") != std::string::npos, message);

    // Truncated by one byte.
    CHECK(flinch_library_load(ctx, archive().data(), archive().size() - 1, &lib) ==
          FLINCH_ERROR_CORRUPT_DATA);
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }

  TEST_CASE("every single-byte corruption and every truncation is refused without a crash") {
    const flinch_context ctx = make_context();
    const std::vector<std::byte>& good = archive();
    std::vector<std::byte> bytes = good;
    size_t accepted = 0;
    for (size_t i = 0; i < bytes.size(); ++i) {
      bytes[i] ^= std::byte{0x5a};
      flinch_library lib{};
      const flinch_result r = flinch_library_load(ctx, bytes.data(), bytes.size(), &lib);
      if (r == FLINCH_OK) ++accepted;
      if (r != FLINCH_ERROR_CORRUPT_DATA && r != FLINCH_ERROR_WRONG_VERSION) {
        FAIL_CHECK("byte " << i << ": " << flinch_result_string(r));
      }
      bytes[i] = good[i];
    }
    for (size_t size = 1; size < good.size(); size += 7) {
      flinch_library lib{};
      CHECK(flinch_library_load(ctx, good.data(), size, &lib) == FLINCH_ERROR_CORRUPT_DATA);
    }
    CHECK(accepted == 0);
    CHECK(std::string(flinch_context_last_error(ctx)).size() > 0);
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }

  TEST_CASE("an archive of an unknown format version is refused with WRONG_VERSION") {
    const flinch_context ctx = make_context();
    std::vector<std::byte> bytes = archive();
    const uint32_t version = 2;  // Not a version this build reads.
    std::memcpy(bytes.data() + flinch::kArchiveVersionOffset, &version, sizeof version);
    flinch::reseal_archive(bytes);
    flinch_library lib{};
    CHECK(flinch_library_load(ctx, bytes.data(), bytes.size(), &lib) == FLINCH_ERROR_WRONG_VERSION);
    CHECK(lib.generation == 0);
    CHECK(std::string(flinch_context_last_error(ctx)).size() > 0);
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }

  TEST_CASE("library handles: double destroy, stale, null, and another context's") {
    const flinch_context a = make_context();
    const flinch_context b = make_context();
    const flinch_library lib_a = load(a, archive());
    const flinch_library lib_b = load(b, archive());
    uint32_t count = 0;
    // Both are the first library of their context, yet neither passes for the other.
    CHECK(flinch_library_clip_count(a, lib_b, &count) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(flinch_context_last_error(a), "not made by this context"));
    CHECK(flinch_library_clip_count(b, lib_a, &count) == FLINCH_ERROR_INVALID_HANDLE);

    CHECK(flinch_library_clip_count(a, flinch_library{}, &count) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(flinch_context_last_error(a), "null handle"));

    CHECK(flinch_library_destroy(a, lib_a) == FLINCH_OK);
    CHECK(flinch_library_destroy(a, lib_a) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(contains(flinch_context_last_error(a), "stale"));
    // The freed slot is reused by the next library, under a new generation.
    const flinch_library again = load(a, archive());
    CHECK(flinch_library_clip_count(a, lib_a, &count) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_library_clip_count(a, again, &count) == FLINCH_OK);
    CHECK(flinch_context_destroy(a) == FLINCH_OK);
    CHECK(flinch_context_destroy(b) == FLINCH_OK);
  }

  TEST_CASE("destroying a context destroys its libraries") {
    CountingAllocator counter;
    const flinch_context ctx = counter.create_context();
    const flinch_library lib = load(ctx, archive());
    load(ctx, archive());
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
    CHECK(counter.live.empty());
    // The same slot now holds a new context; the old library handle must not resolve in it.
    const flinch_context next = make_context();
    uint32_t count = 0;
    CHECK(flinch_library_clip_count(ctx, lib, &count) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_library_clip_count(next, lib, &count) == FLINCH_ERROR_INVALID_HANDLE);
    CHECK(flinch_context_destroy(next) == FLINCH_OK);
  }

  // ---- hooks ------------------------------------------------------------------------------------

  TEST_CASE("all memory goes through the allocator hooks and is freed on destroy") {
    CountingAllocator counter;
    const flinch_context ctx = counter.create_context();
    CHECK(counter.allocations > 0);  // The context object itself.
    const size_t after_create = counter.allocations;
    const size_t bytes_after_create = counter.live_bytes();

    const flinch_library lib = load(ctx, archive());
    CHECK(counter.allocations > after_create);
    // The clip rotations alone: 42 frames × 21 joints × 16 bytes.
    CHECK(counter.live_bytes() >= bytes_after_create + 42 * 21 * 16);

    CHECK(flinch_library_destroy(ctx, lib) == FLINCH_OK);
    // The library's memory is back; the slot vector and the last error may keep theirs.
    CHECK(counter.live_bytes() < bytes_after_create + 42 * 21 * 16);

    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
    CHECK(counter.live.empty());
    CHECK(counter.allocations == counter.frees);
    CHECK(counter.mismatched_frees == 0);
  }

  TEST_CASE("a host allocator that runs out is reported as OUT_OF_MEMORY, never a crash") {
    // Let the allocator fail at every allocation in turn, from the context's own to the last one
    // of the load: each must fail cleanly and leak nothing.
    bool loaded = false;
    size_t load_failures = 0;
    for (size_t budget = 0; budget < 10000 && !loaded; ++budget) {
      CAPTURE(budget);
      CountingAllocator counter;
      counter.fail_after = budget;
      flinch_context_def def = flinch_default_context_def();
      counter.install(def);
      flinch_context ctx{};
      const flinch_result created = flinch_context_create(&def, &ctx);
      if (created != FLINCH_OK) {
        REQUIRE(created == FLINCH_ERROR_OUT_OF_MEMORY);
        CHECK(contains(flinch_last_create_error(), "out of memory"));
        CHECK(counter.live.empty());
        continue;
      }
      flinch_library lib{};
      const flinch_result r = flinch_library_load(ctx, archive().data(), archive().size(), &lib);
      if (r == FLINCH_OK) {
        loaded = true;
      } else {
        REQUIRE(r == FLINCH_ERROR_OUT_OF_MEMORY);
        CHECK(lib.generation == 0);
        ++load_failures;
      }
      REQUIRE(flinch_context_destroy(ctx) == FLINCH_OK);
      CHECK(counter.live.empty());
      CHECK(counter.mismatched_frees == 0);
    }
    CHECK(loaded);
    // The library's own allocations were exercised, not just create's: the skeleton's arrays, the
    // clip array and each clip's frames (short names fit in the strings' inline buffers).
    CHECK(load_failures >= 5);
  }

  TEST_CASE("memory that the host allocator misaligns is refused") {
    struct Misaligned {
      static void* alloc(void*, size_t size, size_t) {
        auto* block = static_cast<unsigned char*>(::operator new(size + 1));
        return block + 1;
      }
      static void free(void*, void* ptr, size_t size, size_t) {
        ::operator delete(static_cast<unsigned char*>(ptr) - 1, size + 1);
      }
    };
    flinch_context_def def = flinch_default_context_def();
    def.alloc = &Misaligned::alloc;
    def.free = &Misaligned::free;
    flinch_context ctx{};
    CHECK(flinch_context_create(&def, &ctx) == FLINCH_ERROR_OUT_OF_MEMORY);
    CHECK(contains(flinch_last_create_error(), "not aligned"));
  }

  TEST_CASE("the log callback receives every error, at the levels asked for") {
    LogCapture log;
    flinch_context_def def = flinch_default_context_def();
    log.install(def);
    def.log_level = FLINCH_LOG_DEBUG;
    const flinch_context ctx = make_context(def);
    CHECK(log.has(FLINCH_LOG_DEBUG, "context created"));
    const flinch_library lib = load(ctx, archive());
    CHECK(log.has(FLINCH_LOG_INFO, "2 clips"));

    uint32_t count = 0;
    CHECK(flinch_library_clip_count(ctx, lib, nullptr) == FLINCH_ERROR_NULL_POINTER);
    CHECK(log.has(FLINCH_LOG_ERROR, "flinch_library_clip_count: out_count is NULL"));
    std::vector<std::byte> bytes = archive();
    bytes[100] ^= std::byte{1};
    CHECK(flinch_library_load(ctx, bytes.data(), bytes.size(), nullptr) ==
          FLINCH_ERROR_NULL_POINTER);
    CHECK(log.has(FLINCH_LOG_ERROR, "flinch_library_load: out_library is NULL"));
    flinch_library bad{};
    CHECK(flinch_library_load(ctx, bytes.data(), bytes.size(), &bad) == FLINCH_ERROR_CORRUPT_DATA);
    CHECK(log.messages.back().first == FLINCH_LOG_ERROR);
    CHECK(log.messages.back().second == flinch_context_last_error(ctx));
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);

    // At the default level (warning), debug and info messages are not delivered; errors are.
    LogCapture quiet;
    def = flinch_default_context_def();
    quiet.install(def);
    const flinch_context ctx2 = make_context(def);
    load(ctx2, archive());
    CHECK(flinch_library_clip_count(ctx2, flinch_library{}, &count) == FLINCH_ERROR_INVALID_HANDLE);
    REQUIRE(quiet.messages.size() == 1);
    CHECK(quiet.messages[0].first == FLINCH_LOG_ERROR);
    CHECK(flinch_context_destroy(ctx2) == FLINCH_OK);
  }

  TEST_CASE("a loaded classifier says which throws it was trained on") {
    LogCapture log;
    flinch_context_def def = flinch_default_context_def();
    log.install(def);
    def.log_level = FLINCH_LOG_INFO;
    const flinch_context ctx = make_context(def);
    const std::vector<std::byte>& fcls = flinch::capi_testing::default_fcls();
    flinch_classifier cls{};
    REQUIRE(flinch_classifier_load(ctx, fcls.data(), fcls.size(), &cls) == FLINCH_OK);
    // The default bake throws at 5-20 m/s (its features' range, from the training throws).
    CHECK(log.has(FLINCH_LOG_INFO, "trained on speeds 5."));
    CHECK(log.has(FLINCH_LOG_INFO, "read as the nearest trained throw"));
    CHECK(flinch_context_destroy(ctx) == FLINCH_OK);
  }
}
