// A small deterministic random number generator for the scene generator.
//
// std::uniform_*_distribution differ between standard libraries, so the
// generator does its own mapping from 64 random bits: a scene is a function of
// (family, parameters, seed) alone, on every platform.  xoshiro256** seeded
// through splitmix64; Rng::for_item gives an independent stream per object, so
// objects can be generated in any order (or in parallel) with the same result.
#pragma once

#include <cstdint>

#include "tiled_ecm/src/geometry.h"

namespace tecm::gen {

inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    for (auto& word : s_) word = splitmix64(seed);
  }
  /// An independent stream for object `index` of stream `tag` under `seed`.
  static Rng for_item(std::uint64_t seed, std::uint64_t tag, std::uint64_t index) {
    std::uint64_t mix = seed ^ (tag * 0xd1b54a32d192ed03ULL);
    const std::uint64_t a = splitmix64(mix);
    std::uint64_t mix2 = a ^ (index * 0x9e3779b97f4a7c15ULL);
    return Rng(splitmix64(mix2));
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0.
  std::uint64_t below(std::uint64_t n) {
    return static_cast<std::uint64_t>((static_cast<UInt128>(next()) * n) >> 64);
  }
  /// Uniform integer in [lo, hi].
  std::int64_t between(std::int64_t lo, std::int64_t hi) {
    return lo + static_cast<std::int64_t>(below(static_cast<std::uint64_t>(hi - lo) + 1));
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace tecm::gen
