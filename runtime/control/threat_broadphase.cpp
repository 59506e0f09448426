// SPDX-License-Identifier: MIT
#include "runtime/control/threat_broadphase.h"

#include <algorithm>
#include <cmath>

namespace flinch {

uint64_t ThreatBroadphase::cell_key(int64_t x, int64_t z) {
  // Two 32-bit cell coordinates (a world of 17 million km is plenty).
  return (static_cast<uint64_t>(static_cast<uint32_t>(x)) << 32) |
         static_cast<uint64_t>(static_cast<uint32_t>(z));
}

void ThreatBroadphase::build(const ThreatMap& threats, std::span<const Vec3> pelvis, float horizon,
                             float reach) {
  const size_t n = pelvis.size();
  begin_.assign(n + 1, 0);
  pairs_.clear();
  pair_char_.clear();
  pair_threat_.clear();
  if (n == 0 || threats.size() == 0) return;
  if (n * threats.size() <= kDirectPairs) {
    test_every_pair(threats, pelvis, horizon, reach);
  } else {
    walk_grid(threats, pelvis, horizon, reach);
  }
  // Per-character lists (a counting sort keeps each list in threat slot order).
  for (uint32_t c : pair_char_) ++begin_[c + 1];
  for (size_t i = 0; i < n; ++i) begin_[i + 1] += begin_[i];
  pairs_.resize(pair_char_.size());
  std::vector<size_t>& next = fill_;
  next.assign(begin_.begin(), begin_.end() - 1);
  for (size_t k = 0; k < pair_char_.size(); ++k) pairs_[next[pair_char_[k]]++] = pair_threat_[k];
}

namespace {
size_t cell_hash(uint64_t cell) {
  return static_cast<size_t>((cell * 0x9E3779B97F4A7C15ull) >> 32);
}
}  // namespace

void ThreatBroadphase::index_cells() {
  size_t capacity = 16;
  while (capacity < 2 * binned_.size()) capacity *= 2;  // at most half full: short probes
  cells_.assign(capacity, CellRun{});
  const size_t mask = capacity - 1;
  for (size_t begin = 0; begin < binned_.size();) {
    size_t end = begin + 1;
    while (end < binned_.size() && binned_[end].cell == binned_[begin].cell) ++end;
    size_t slot = cell_hash(binned_[begin].cell) & mask;
    while (cells_[slot].begin != cells_[slot].end) slot = (slot + 1) & mask;
    cells_[slot] = {binned_[begin].cell, static_cast<uint32_t>(begin), static_cast<uint32_t>(end)};
    begin = end;
  }
}

std::span<const ThreatBroadphase::Binned> ThreatBroadphase::characters_in(uint64_t cell) const {
  const size_t mask = cells_.size() - 1;
  for (size_t slot = cell_hash(cell) & mask;; slot = (slot + 1) & mask) {
    const CellRun& run = cells_[slot];
    if (run.begin == run.end) return {};
    if (run.cell == cell) return {binned_.data() + run.begin, run.end - run.begin};
  }
}

ThreatBroadphase::Path ThreatBroadphase::path_of(const SceneThreat& t, float horizon, float reach) {
  Path p;
  // A millimetre more than asked: a pair at the very edge must not fall to rounding.
  const float r = reach + t.ball.radius + 1e-3f;
  p.r2 = r * r;
  p.r = r;
  p.x0 = t.ball.position.x();
  p.z0 = t.ball.position.z();
  p.dx = t.ball.velocity.x() * horizon;
  p.dz = t.ball.velocity.z() * horizon;
  return p;
}

// Distance from the pelvis to the segment, seen from above, against the reach.
bool ThreatBroadphase::Path::passes_near(const Vec3& pelvis) const {
  const float px = pelvis.x() - x0, pz = pelvis.z() - z0;
  const float l2 = dx * dx + dz * dz;
  const float s = l2 > 0.0f ? std::clamp((px * dx + pz * dz) / l2, 0.0f, 1.0f) : 0.0f;
  const float ex = px - s * dx, ez = pz - s * dz;
  return ex * ex + ez * ez <= r2;
}

// A few pairs: testing them all costs less than binning the characters.
void ThreatBroadphase::test_every_pair(const ThreatMap& threats, std::span<const Vec3> pelvis,
                                       float horizon, float reach) {
  threats.for_each([&](SlotId id, const SceneThreat& t) {
    if (t.holder != 0) return;
    const Path path = path_of(t, horizon, reach);
    for (size_t c = 0; c < pelvis.size(); ++c) {
      if (!path.passes_near(pelvis[c])) continue;
      pair_char_.push_back(static_cast<uint32_t>(c));
      pair_threat_.push_back(id);
    }
  });
}

void ThreatBroadphase::walk_grid(const ThreatMap& threats, std::span<const Vec3> pelvis,
                                 float horizon, float reach) {
  const size_t n = pelvis.size();
  auto cell_of = [](float v) { return static_cast<int64_t>(std::floor(v / kCellSize)); };
  binned_.clear();
  for (size_t i = 0; i < n; ++i) {
    binned_.push_back(
        {cell_key(cell_of(pelvis[i].x()), cell_of(pelvis[i].z())), static_cast<uint32_t>(i)});
  }
  std::sort(binned_.begin(), binned_.end());
  index_cells();
  seen_by_.assign(n, 0);

  uint32_t ordinal = 0;
  threats.for_each([&](SlotId id, const SceneThreat& t) {
    ++ordinal;
    if (t.holder != 0) return;
    const Path path = path_of(t, horizon, reach);
    const float r = path.r, x0 = path.x0, z0 = path.z0, dx = path.dx, dz = path.dz;
    const float length = std::sqrt(dx * dx + dz * dz);
    // Walk the segment in pieces no longer than a cell; each piece's box, grown by the reach,
    // covers a few cells. A character met twice is taken once.
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / kCellSize)));
    for (int p = 0; p < pieces; ++p) {
      const float a = static_cast<float>(p) / static_cast<float>(pieces);
      const float b = static_cast<float>(p + 1) / static_cast<float>(pieces);
      const float ax = x0 + a * dx, az = z0 + a * dz, bx = x0 + b * dx, bz = z0 + b * dz;
      const int64_t cx0 = cell_of(std::min(ax, bx) - r), cx1 = cell_of(std::max(ax, bx) + r);
      const int64_t cz0 = cell_of(std::min(az, bz) - r), cz1 = cell_of(std::max(az, bz) + r);
      for (int64_t cx = cx0; cx <= cx1; ++cx) {
        for (int64_t cz = cz0; cz <= cz1; ++cz) {
          for (const Binned& binned : characters_in(cell_key(cx, cz))) {
            const uint32_t c = binned.character;
            if (seen_by_[c] == ordinal || !path.passes_near(pelvis[c])) continue;
            seen_by_[c] = ordinal;
            pair_char_.push_back(c);
            pair_threat_.push_back(id);
          }
        }
      }
    }
  });
}

}  // namespace flinch
