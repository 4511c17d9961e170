// Internal: the size above which a sphere's candidate list (spec 2.3) is abandoned for the
// BVH. A brute force over the list costs ~10 ns a triangle, a BVH query near the medial
// axis several microseconds; past about 200 triangles the list stops paying for itself.
#pragma once

#include <cstddef>

namespace medial::detail {
constexpr size_t kMaxCandidates = 192;
}  // namespace medial::detail
