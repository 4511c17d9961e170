// Internal: when a candidate list (docs/detection.md, "Candidate lists") is built, and the
// size above which it is abandoned for the BVH. For a single voxel's ball: a brute force
// over the list costs ~10 ns a triangle, a BVH query near the medial axis about a
// microsecond or more; past about 200 triangles the list stops paying for itself.
#pragma once

#include <cstddef>

namespace medial::detail {
constexpr size_t kMaxCandidates = 192;
// The lists that serve a whole family of voxels (a block's 8 finest voxels and their 27
// corners, an octree voxel's 8 children): a ball of up to 3 rho, thicker than the sphere
// sampler's per-voxel lists, so a larger cap before the BVH takes over. A scan of a list
// streams through it (a few ns an entry) where a BVH query at a dense mesh's medial surface
// costs about 3 us (venus's medial points), so a list of thousands still beats the BVH: the
// cap only stops the rare list that would not, and must stay far above a dense mesh's
// typical block list (docs/performance.md, "History"). Whether a list is built at all is
// lists_pay()'s decision, below.
constexpr size_t kMaxBlockCandidates = 16 * kMaxCandidates;

// A list that serves a family of queries within `reach` of its centre holds about
// pi (2 reach)^2 / (mean triangle area) triangles around each contact of its ball. It pays
// where that is at most kListCapTriangles: a scan costs a few ns a triangle and grows with
// the list, and so does building it, while an exact BVH query (triangle_bvh.h) costs about
// a microsecond near the medial surface whatever the tessellation. Past the cap the BVH
// answers (the same results either way; only the cost differs). Measured at resolution 256
// (docs/performance.md, "Sixth round"): venus (54 by this count for its blocks) runs 2.5x
// faster with lists, the ellipsoid of 82 k triangles (64) 1.2x and of 328 k (255) 1.5x faster
// without.
constexpr double kListCapTriangles = 128.0;
inline bool lists_pay(double reach, double mean_triangle_area) {
  return 3.141592653589793 * 4.0 * reach * reach <= kListCapTriangles * mean_triangle_area;
}
}  // namespace medial::detail
