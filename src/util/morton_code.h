// Internal: Morton (Z-order) codes of 21-bit cells. Sorting by the code keeps cells that are
// near each other in space near each other in the order, at every scale: what a tree built
// over the order (mesh/self_intersections.cpp) and a sweep whose consecutive queries should
// touch the same part of the BVH (sample/lattice_sampler.cpp) both want.
#pragma once

#include <cstdint>

namespace medial::detail {

// The low 21 bits of x spread to every third bit (bit b to bit 3b).
inline uint64_t spread_bits(uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

// The cell's 21 bits a coordinate interleaved, x lowest.
inline uint64_t morton_code(uint64_t x, uint64_t y, uint64_t z) {
  return spread_bits(x) | spread_bits(y) << 1 | spread_bits(z) << 2;
}

}  // namespace medial::detail
