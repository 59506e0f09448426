// SPDX-License-Identifier: MIT
// replace_idle: a character's own idle in place of the library's (flinch-author --idle-from).
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "editor_tools/lib/author/library_idle.h"
#include "editor_tools/lib/common/file_io.h"
#include "runtime/io/library_archive.h"
#include "tests/support/require_ok.h"

namespace flinch::tools {
namespace {

Library default_library() {
  auto bytes = read_file_bytes(std::filesystem::path(FLINCH_SOURCE_DIR) / "assets/default.flib");
  REQUIRE_OK(bytes);
  auto library = load_library(*bytes);
  REQUIRE_OK(library);
  return std::move(*library);
}

RawLibrary raw_of(const Library& library) {
  RawLibrary raw;
  raw.skeleton = library.skeleton().to_raw();
  for (const Clip& clip : library.clips()) raw.clips.push_back(clip.to_raw());
  return raw;
}

// A library of one clip, the default idle on a skeleton of half the size, lifted 3 cm and
// moved off the origin: what flinch-import makes of a small character's idle.
Library small_idle_library(const Library& base) {
  RawLibrary raw = raw_of(base);
  for (Transform& bind : raw.skeleton.bind_local) bind.translation *= 0.5f;
  RawClip idle = base.clip(base.idle_index()).to_raw();
  for (Vec3& t : idle.root_translations) t = 0.5f * t + Vec3(0.4f, 0.0f, -0.2f);
  idle.name = "own_idle";
  raw.clips = {idle};
  auto built = Library::build(raw);
  REQUIRE_OK(built);
  return std::move(*built);
}

}  // namespace

TEST_SUITE("library_idle") {
  TEST_CASE("a library's own idle put back in changes nothing") {
    const Library base = default_library();
    RawLibrary raw = raw_of(base);
    REQUIRE_OK(replace_idle(raw, base));
    auto built = Library::build(raw);
    REQUIRE_OK(built);
    CHECK(save_library(*built) == save_library(base));
  }

  TEST_CASE("another size's idle is scaled by the pelvis heights and starts where the idle did") {
    const Library base = default_library();
    const Library small = small_idle_library(base);
    RawLibrary raw = raw_of(base);
    const RawClip before = raw.clips[static_cast<size_t>(base.idle_index())];
    REQUIRE_OK(replace_idle(raw, small));
    auto built = Library::build(raw);
    REQUIRE_OK(built);
    REQUIRE(built->clip_count() == base.clip_count());
    REQUIRE(built->idle_index() == base.idle_index());
    const Clip& idle = built->clip(built->idle_index());
    CHECK(idle.name() == "idle");
    CHECK(idle.looping());
    // Rotations as they were; the root back at full size, from where the old idle started.
    for (int f = 0; f < idle.frame_count(); f += 37) {
      CAPTURE(f);
      const Vec3 expected = before.root_translations[static_cast<size_t>(f)];
      CHECK((idle.root_translation(f) - expected).norm() < 1e-4f);
      const Quat q = idle.frame_rotations(f)[3];
      const Quat r = before.rotations[static_cast<size_t>(f) *
                                          static_cast<size_t>(built->skeleton().joint_count()) +
                                      3];
      CHECK(q.angularDistance(r) < 1e-5f);
    }
    // Every other clip is untouched.
    CHECK(built->clip(built->idle_index() + 1).name() == base.clip(base.idle_index() + 1).name());
  }

  TEST_CASE("a library with no idle clip is refused, naming why") {
    const Library base = default_library();
    RawLibrary two = raw_of(base);
    two.clips = {base.clip(1).to_raw(), base.clip(2).to_raw()};
    auto no_idle = Library::build(two);
    REQUIRE_OK(no_idle);
    RawLibrary raw = raw_of(base);
    const Status s = replace_idle(raw, *no_idle);
    REQUIRE(!s);
    CHECK(s.error().message.find("no idle clip") != std::string::npos);
  }
}

}  // namespace flinch::tools
#endif
