// The narrow band of the union of balls, computed where it is needed
// (docs/sheets-and-spheres.md, "Union of medial spheres").
//
// The values are those of OpenVDB's ParticlesToLevelSet, voxel for voxel (the module's
// reference rasterizer is this code's test oracle): in voxel units, ball n has centre
// P_n = x_n / h and radius R_n = r_n / h, and a voxel c (integer index, world position c h) is
//   - inside (inactive, -background) when some ball has |c - P_n|^2 <= max(0, R_n - w)^2;
//   - else active with min_n float(h (|c - P_n| - R_n)) over the balls with
//     |c - P_n|^2 < (R_n + w)^2, when that minimum is below the background;
//   - else outside (inactive, +background).
// w = background / h is the half width in voxels.
//
// Why not ParticlesToLevelSet itself: it visits every voxel of every ball's bounding cube,
// sum (2 (R_n + w))^3 visits, though medial balls overlap so much that nearly all of those
// voxels are deep inside other balls (pear at union resolution 128: 4.7e9 visits for about
// 3e5 band voxels). Here aligned cubes are refined top-down (branch and bound on
// phi(c) = min_n |c - P_n| - R_n, which is 1-Lipschitz), so the work follows the band.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "medial/reconstruct/sphere_union.h"

namespace medial::detail {

// One 8^3 block of voxels (an OpenVDB leaf) with at least one active voxel.
struct BandLeaf {
  std::array<int32_t, 3> origin{};  // index of its first voxel; multiples of 8
  // Voxel (x, y, z) of the block at offset 64 x + 8 y + z (OpenVDB's leaf order).
  std::array<float, 512> value{};
  std::array<uint64_t, 8> active{};  // bit (offset % 64) of word offset / 64
};

// An aligned cube of voxels wholly inside the union: edge a power of 2 from 8 up, origin a
// multiple of min(edge, 128) (so it is made of OpenVDB tiles: 8^3 below 128, 128^3 above).
struct InsideCube {
  std::array<int32_t, 3> origin{};
  int32_t edge = 0;
  bool operator<(const InsideCube& o) const { return origin < o.origin; }
  bool operator==(const InsideCube& o) const { return origin == o.origin && edge == o.edge; }
};

struct BallUnionBand {
  std::vector<BandLeaf> leaves;     // sorted by origin (x, then y, then z)
  std::vector<InsideCube> inside;   // disjoint, sorted by origin
};

struct BallUnionBandOptions {
  double voxel_size = 0.0;  // h, model units (> 0)
  float background = 0.0f;  // the level set's background, model units: float(half width x h)
  // Refuse (InvalidInputError) a band of more leaves than this (a leaf is about 2.2 KB, held
  // twice while the grid is built: 2^19 leaves take about 2.3 GB), or an inside of more
  // OpenVDB tiles (each costs about 50 ns to write).
  int64_t max_leaves = int64_t{1} << 19;
  int64_t max_tiles = int64_t{1} << 24;
};

// The band of the union of `balls` (model units; radii > 0), in parallel; the result does
// not depend on the thread count. `progress`, when set, hears (blocks done, blocks) from worker
// threads, a block being a cube of 32^3 voxels of the cube that holds every ball's band.
BallUnionBand ball_union_band(const std::vector<Sphere>& balls, const BallUnionBandOptions& options,
                              const std::function<void(int64_t, int64_t)>& progress = {});

}  // namespace medial::detail
