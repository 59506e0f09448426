// SPDX-License-Identifier: MIT
// The hit reactions (issue 19), authored from assets/library/reactions/ into
// assets/reactions.flib: the same acceptance as the anticipation clips, every region hit from the
// front, the back and either side at both intensities, and the committed archive not stale.
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>

#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "editor_tools/lib/author/clip_author.h"
#include "editor_tools/lib/author/motion_checks.h"
#include "editor_tools/lib/common/file_io.h"
#include "runtime/io/library_archive.h"
#include "tests/support/library_sources.h"
#include "tests/support/require_ok.h"

namespace flinch::tools {
namespace {

const std::filesystem::path kLibraryDir = testing::library_source_dir();
const std::filesystem::path kArchive =
    std::filesystem::path(FLINCH_SOURCE_DIR) / "assets/reactions.flib";

LibraryBuildOptions reactions() {
  LibraryBuildOptions options;
  options.clips = "reactions";
  return options;
}

const AuthoredLibrary& library() {
  static const AuthoredLibrary lib = [] {
    auto built = author_library(kLibraryDir, reactions());
    REQUIRE_OK(built);
    return std::move(built).value();
  }();
  return lib;
}

using testing::archive_bytes;

}  // namespace

TEST_SUITE("author") {
  TEST_CASE("reactions: every clip meets the anticipation clips' acceptance") {
    const Skeleton skeleton = authoring_skeleton();
    const auto& clips = library().library.clips;
    REQUIRE(clips.size() >= 33);  // the idle, 24 sources, 8 mirrors
    for (size_t i = 0; i < clips.size(); ++i) {
      const ClipReport r = measure_clip(skeleton, clips[i], library().stance.pose);
      for (const std::string& f : acceptance_failures(r, clips[i])) {
        FAIL_CHECK(library().clip_files[i] << ": " << f);
      }
    }
    for (const std::string& d : near_duplicates(skeleton, clips)) FAIL_CHECK(d);
  }

  TEST_CASE("reactions: each region hit from the front, back, left and right, mild and strong") {
    std::set<std::tuple<Region, Direction, Intensity>> cells;
    std::set<std::pair<std::string, Region>> actions;
    for (const RawClip& c : library().library.clips) {
      if (c.tags.is_idle) continue;
      cells.insert({c.tags.region, c.tags.direction, c.tags.intensity});
      actions.insert({c.tags.action, c.tags.region});
      // A reaction peaks soon after the contact: it answers a hit, it does not wait for one.
      CHECK_MESSAGE(c.tags.apex_time <= 0.4f, c.name);
      CHECK_MESSAGE(c.tags.ends_at_stance, c.name);
    }
    for (Region r : {Region::kHead, Region::kTrunk, Region::kPelvis, Region::kLegs}) {
      for (Direction d :
           {Direction::kFront, Direction::kBack, Direction::kLeft, Direction::kRight}) {
        for (Intensity i : {Intensity::kMild, Intensity::kExaggerated}) {
          CAPTURE(to_string(r));
          CAPTURE(to_string(d));
          CAPTURE(to_string(i));
          CHECK(cells.count({r, d, i}) == 1);
        }
      }
    }
    CHECK(actions.count({"recoil", Region::kHead}) == 1);
    CHECK(actions.count({"flinch", Region::kTrunk}) == 1);
    CHECK(actions.count({"flinch", Region::kPelvis}) == 1);
    CHECK(actions.count({"limp", Region::kLegs}) == 1);
  }

  TEST_CASE("the committed assets/reactions.flib is the library its sources build") {
    auto again = author_library(kLibraryDir, reactions());
    REQUIRE_OK(again);
    CHECK(archive_bytes(again->library) == archive_bytes(library().library));
    auto committed = read_file_bytes(kArchive);
    REQUIRE_OK(committed);
    CHECK_MESSAGE(*committed == archive_bytes(library().library),
                  "assets/reactions.flib is stale: build the flinch_reaction_library target (it "
                  "runs flinch-author --clips reactions) and commit the regenerated file");
    auto loaded = load_library(*committed);
    REQUIRE_OK(loaded);
    CHECK(loaded->idle_index() == 0);
  }
}

}  // namespace flinch::tools
#endif
