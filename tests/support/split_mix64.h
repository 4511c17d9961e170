// SplitMix64 (Steele, Lea and Flood 2014): the test solids' deterministic random numbers, the
// same on every platform. Header-only, no dependency.
#pragma once

#include <cstdint>

namespace medial::test {

struct SplitMix64 {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform01() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform_pm1() { return 2.0 * uniform01() - 1.0; }
};

}  // namespace medial::test
