// SPDX-License-Identifier: MIT
// Counter-based random numbers: SplitMix64 (Steele, Lea & Flood 2014), a stream that is a pure
// function of its seed, so that item k of a bake or of a randomised test is the same on every
// machine, in every shard and on every thread. Not for cryptography.
#pragma once

#include <cstdint>

namespace flinch {

class SplitMix64 {
 public:
  explicit constexpr SplitMix64(uint64_t seed) : state_(seed) {}
  /// The stream for item `index` of a run seeded `seed`: independent of every other item's.
  static constexpr SplitMix64 for_item(uint64_t seed, uint64_t index) {
    SplitMix64 mix(seed ^ (index * 0xD1B54A32D192ED03ull));
    mix.next();
    return mix;
  }

  constexpr uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [lo, hi) from the top 24 bits (exact in float).
  float uniform(float lo, float hi) {
    return lo + (hi - lo) * static_cast<float>(next() >> 40) / static_cast<float>(1ull << 24);
  }
  /// Uniform in [lo, hi) from the top 53 bits (exact in double).
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) / static_cast<double>(1ull << 53);
  }

 private:
  uint64_t state_;
};

}  // namespace flinch
