// SPDX-License-Identifier: MIT
// The acceptance of issue 3, applied to every clip of the default library built from
// assets/library (mirrored clips included), so that every clip added later is held to it too;
// plus determinism and the check that the committed assets/default.flib is not stale.
#if FLINCH_HAVE_TOOLS
#include <doctest/doctest.h>

#include <optional>
#include <set>
#include <string>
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
    std::filesystem::path(FLINCH_SOURCE_DIR) / "assets/default.flib";

// Built once: every test case below reads the same library.
const AuthoredLibrary& library() {
  static const AuthoredLibrary lib = [] {
    auto built = author_library(kLibraryDir);
    REQUIRE_OK(built);
    return std::move(built).value();
  }();
  return lib;
}

const Skeleton& skeleton() {
  static const Skeleton s = authoring_skeleton();
  return s;
}

const std::vector<ClipReport>& reports() {
  static const std::vector<ClipReport> r = [] {
    std::vector<ClipReport> out;
    for (const RawClip& c : library().library.clips) {
      out.push_back(measure_clip(skeleton(), c, library().stance.pose));
    }
    return out;
  }();
  return r;
}

using testing::archive_bytes;

const AcceptanceLimits kLimits;

}  // namespace

TEST_SUITE("author") {
  TEST_CASE("the default library holds the idle, every clip and every mirror") {
    const RawLibrary& raw = library().library;
    CHECK(raw.validate().ok());
    REQUIRE(!raw.clips.empty());
    CHECK(raw.clips.front().tags.is_idle);
    CHECK(raw.clips.front().looping);
    std::set<std::string> names;
    for (const RawClip& c : raw.clips) names.insert(c.name);
    int sources = 0;
    for (const RawClip& c : raw.clips) {
      if (c.tags.is_idle || c.name.ends_with("_mirror")) continue;
      ++sources;
      CHECK_MESSAGE(names.count(c.name + "_mirror") == 1, c.name << " has no mirror");
    }
    CHECK(sources >= 60);
    CHECK(raw.clips.size() >= 121);  // 60 sources, 60 mirrors and the idle
  }

  TEST_CASE(
      "coverage: every direction x region cell, both intensities per region, the vocabulary") {
    std::set<std::pair<Region, Direction>> cells;
    std::set<std::pair<Region, Intensity>> intensities;
    std::set<std::pair<std::string, Region>> actions;
    std::set<std::pair<Region, Direction>> source_cells;
    for (const RawClip& c : library().library.clips) {
      if (c.tags.is_idle) continue;
      cells.insert({c.tags.region, c.tags.direction});
      intensities.insert({c.tags.region, c.tags.intensity});
      actions.insert({c.tags.action, c.tags.region});
      if (!c.name.ends_with("_mirror")) source_cells.insert({c.tags.region, c.tags.direction});
    }
    constexpr Region kRegions[] = {Region::kHead, Region::kTrunk, Region::kPelvis, Region::kLegs};
    constexpr Direction kDirections[] = {
        Direction::kFront, Direction::kFrontLeft, Direction::kLeft,  Direction::kBackLeft,
        Direction::kBack,  Direction::kBackRight, Direction::kRight, Direction::kFrontRight};
    for (Region r : kRegions) {
      for (Direction d : kDirections) {
        CAPTURE(static_cast<int>(r));
        CAPTURE(static_cast<int>(d));
        CHECK(cells.count({r, d}) == 1);
      }
      CHECK(intensities.count({r, Intensity::kMild}) == 1);
      CHECK(intensities.count({r, Intensity::kExaggerated}) == 1);
    }
    // The sources alone already come from the front, the back and both sides of every region,
    // so no cell depends on mirrors only for its front-back coverage.
    for (Region r : kRegions) {
      CHECK(source_cells.count({r, Direction::kFront}) == 1);
      CHECK(source_cells.count({r, Direction::kBack}) == 1);
    }
    auto has = [&](const std::string& action, std::optional<Region> region = std::nullopt) {
      for (const auto& [a, r] : actions) {
        if (a == action && (!region || r == *region)) return true;
      }
      return false;
    };
    for (const char* action :
         {"duck", "lean", "twist", "side_step", "back_step", "hip_shift", "leg_lift", "hop"}) {
      CHECK_MESSAGE(has(action), "no clip of action " << action);
    }
    CHECK_MESSAGE(has("arm_block", Region::kHead), "no arm block for the face");
    CHECK_MESSAGE(has("arm_block", Region::kTrunk), "no arm block for the chest");
  }

  TEST_CASE("every clip: planted feet slide at most 5 mm, no sole more than 1 cm underground") {
    for (const ClipReport& r : reports()) {
      CAPTURE(r.name);
      CHECK(r.slide.max_m <= kLimits.max_slide_m);
      CHECK(-r.ground.lowest_m <= kLimits.max_penetration_m);
    }
  }

  TEST_CASE("every clip: joint angles within the range-of-motion table") {
    for (const ClipReport& r : reports()) {
      CAPTURE(r.name);
      CAPTURE(r.rom.what);
      CHECK(r.rom.worst_excess_deg <= kLimits.rom_tolerance_deg);
    }
  }

  TEST_CASE("every clip: peak joint angular speeds within human limits") {
    for (const ClipReport& r : reports()) {
      CAPTURE(r.name);
      CAPTURE(role_name(r.speed.role));
      CAPTURE(r.speed.peak_deg_s);
      CHECK(r.speed.worst_ratio <= 1.0f);
    }
  }

  TEST_CASE("every clip: with both feet planted the COM stays over the feet (grown by 3 cm)") {
    for (const ClipReport& r : reports()) {
      CAPTURE(r.name);
      CHECK(r.double_support.frames_checked > 0);
      CHECK(r.double_support.min_margin_m >= -kLimits.support_growth_m);
    }
  }

  TEST_CASE("every clip: flight (no foot planted) is brief") {
    for (const ClipReport& r : reports()) {
      CAPTURE(r.name);
      CHECK(r.flight.longest_s <= kLimits.max_flight_s);
    }
  }

  TEST_CASE("every clip: 0.5-1.5 s, starts at the stance, has an apex, ends where it says") {
    const auto& clips = library().library.clips;
    for (size_t i = 0; i < clips.size(); ++i) {
      const RawClip& c = clips[i];
      const ClipReport& r = reports()[i];
      CAPTURE(c.name);
      CHECK(r.start_distance_m <= kLimits.max_start_distance_m);
      if (c.tags.is_idle) continue;
      CHECK(c.duration() >= kLimits.min_duration_s - 1e-4f);
      CHECK(c.duration() <= kLimits.max_duration_s + 1e-4f);
      CHECK(c.tags.apex_time >= 0.0f);
      CHECK(c.tags.apex_time <= c.duration());
      CHECK(c.tags.region != Region::kNone);
      CHECK(c.tags.direction != Direction::kNone);
      CHECK(c.tags.intensity != Intensity::kNone);
      if (c.tags.ends_at_stance) CHECK(r.end_distance_m <= kLimits.max_end_distance_m);
    }
  }

  TEST_CASE("the idle loops without a seam") {
    const RawClip& idle = library().library.clips.front();
    const ClipReport& r = reports().front();
    REQUIRE(idle.tags.is_idle);
    CHECK(r.seam.position_gap_m <= kLimits.max_seam_gap_m);
    CHECK(r.seam.velocity_jump_m_s <=
          std::max(kLimits.seam_jump_factor * r.seam.max_interior_jump_m_s, 1e-3f));
    // It breathes and shifts its weight: it is not a still pose.
    CHECK(r.seam.max_interior_jump_m_s > 0.0f);
    CHECK(r.double_support.min_margin_m > 0.0f);
  }

  TEST_CASE("no two clips of one (region, direction, intensity) cell are near-duplicates") {
    const std::vector<std::string> d = near_duplicates(skeleton(), library().library.clips);
    for (const std::string& m : d) FAIL_CHECK(m);
  }

  TEST_CASE("every acceptance rule at once, as flinch-author applies it") {
    const auto& clips = library().library.clips;
    for (size_t i = 0; i < clips.size(); ++i) {
      for (const std::string& f : acceptance_failures(reports()[i], clips[i])) {
        FAIL_CHECK(library().clip_files[i] << ": " << f);
      }
    }
  }

  TEST_CASE("authoring the library is deterministic") {
    auto again = author_library(kLibraryDir);
    REQUIRE_OK(again);
    CHECK(archive_bytes(again->library) == archive_bytes(library().library));
  }

  TEST_CASE("the committed assets/default.flib is the library its sources build") {
    auto committed = read_file_bytes(kArchive);
    REQUIRE_OK(committed);
    const bool same = *committed == archive_bytes(library().library);
    CHECK_MESSAGE(same,
                  "assets/default.flib is stale: build the flinch_default_library target "
                  "(it runs flinch-author) and commit the regenerated file");
    auto loaded = load_library(*committed);
    REQUIRE_OK(loaded);
    CHECK(loaded->idle_index() == 0);
  }
}

}  // namespace flinch::tools
#endif
