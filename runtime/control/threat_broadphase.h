// SPDX-License-Identifier: MIT
// The scene's broadphase: which free threats each character needs to look at this step. Seen
// from above a ball flies a straight line (gravity and bounces change only its height), so over
// a look-ahead its path is a segment; a character needs the threats whose segment passes within
// reach of its pelvis. Characters are binned in a uniform grid, each threat walks the cells along
// its segment, and the pairs it meets become per-character candidate lists, in the threats' slot
// order (the order a character looked at them in before, so choices do not depend on the grid).
// The characters' own culls stay exact; this only spares each character the threats far away,
// so a scene's cost grows with the pairs that are near, not with characters × threats.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "runtime/anim/math.h"
#include "runtime/control/scene_records.h"

namespace flinch {

class ThreatBroadphase {
 public:
  /// Side of a grid cell. [Units: m]
  static constexpr float kCellSize = 4.0f;

  /// Finds, for character i at `pelvis[i]` (scene frame), the free threats whose horizontal path
  /// over `horizon` seconds comes within `reach` plus the ball's radius of it. Allocates only
  /// while its buffers grow.
  void build(const ThreatMap& threats, std::span<const Vec3> pelvis, float horizon, float reach);

  /// No candidates for any of `characters` characters (a scene with no threats).
  void clear(size_t characters) {
    begin_.assign(characters + 1, 0);
    pairs_.clear();
  }

  /// Character i's candidates, in slot order.
  std::span<const SlotId> candidates(size_t character) const {
    return {pairs_.data() + begin_[character], begin_[character + 1] - begin_[character]};
  }

 private:
  struct Binned {
    uint64_t cell;
    uint32_t character;
    bool operator<(const Binned& o) const {
      return cell != o.cell ? cell < o.cell : character < o.character;
    }
  };
  static uint64_t cell_key(int64_t x, int64_t z);
  // An occupied cell's characters: binned_[begin, end). A slot with begin == end is empty.
  struct CellRun {
    uint64_t cell = 0;
    uint32_t begin = 0, end = 0;
  };
  // The occupied cells in an open-addressed hash table: a threat's walk looks up a dozen cells
  // or more, most of them empty, and a binary search over 1,000 characters per lookup was a
  // quarter of the frame at 1,000 characters (BM_FrameAnticipating/1000).
  void index_cells();
  std::span<const Binned> characters_in(uint64_t cell) const;

  /// Up to this many character-threat pairs are tested directly, without the grid.
  static constexpr size_t kDirectPairs = 64;
  /// A threat's path from above over the horizon, and the reach around it.
  struct Path {
    float x0 = 0.0f, z0 = 0.0f, dx = 0.0f, dz = 0.0f, r = 0.0f, r2 = 0.0f;
    bool passes_near(const Vec3& pelvis) const;
  };
  static Path path_of(const SceneThreat& t, float horizon, float reach);
  void test_every_pair(const ThreatMap& threats, std::span<const Vec3> pelvis, float horizon,
                       float reach);
  void walk_grid(const ThreatMap& threats, std::span<const Vec3> pelvis, float horizon,
                 float reach);

  std::vector<Binned> binned_;       // characters by cell, sorted
  std::vector<CellRun> cells_;       // hash table of binned_'s runs, a power of two in size
  std::vector<uint32_t> seen_by_;    // per character: the last threat ordinal that met it, + 1
  std::vector<uint32_t> pair_char_;  // pairs as found: character ...
  std::vector<SlotId> pair_threat_;  // ... and threat, in threat slot order
  std::vector<size_t> begin_;        // per character, into pairs_ (CSR)
  std::vector<SlotId> pairs_;
  std::vector<size_t> fill_;  // scratch of the counting sort
};

}  // namespace flinch
