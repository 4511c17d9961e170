// Exact detection of triangles that intersect improperly (docs/validation.md,
// "Self-intersections").
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "medial/mesh/triangle_mesh.h"

namespace medial {

struct SelfIntersectionOptions {
  int64_t max_listed = 5;  // pairs kept in SelfIntersections::first_pairs, >= 0
};

struct SelfIntersections {
  int64_t pairs = 0;                     // triangle pairs that intersect improperly
  int64_t pairs_within_components = 0;   // of which both triangles are in one component
  int64_t pairs_between_components = 0;  // of which they are in two (components through
                                         // shared vertices, as triangle_components())
  std::vector<std::array<int32_t, 2>> first_pairs;  // the first max_listed pairs (a < b),
                                                    // in ascending (a, b) order
  int64_t untested_triangles = 0;  // an index out of range or repeated, a non-finite corner,
                                   // or exactly collinear corners: left out of every pair
  int64_t candidate_pairs = 0;     // bounding-box overlaps tested exactly (for the bench)
};

// Every pair of triangles that meet anywhere other than at what they share: nowhere when
// they share no vertex index, only at the vertex when they share one, only along the edge
// when they share two (a coplanar overlap or fold-over across it counts), always when they
// share three. Touching counts as meeting. The tests are exact for the double coordinates
// (orientation predicates with a floating-point filter and a big-integer fallback,
// src/util/exact_predicates.h); no tolerance.
//
// Broad phase: a bounding-volume hierarchy over the triangles' double-precision boxes (in
// the Morton order of their centres) joined with itself in parallel (TBB), every pair of
// overlapping closed boxes once, so touching triangles are tested. The result is sorted and
// depends neither on the tree nor on the number of threads. O(#F log #F) for meshes whose
// triangles overlap few others' boxes (docs/validation.md, "Broad phase").
// Never throws (except std::bad_alloc).
SelfIntersections find_self_intersections(const TriangleMesh& mesh, const SelfIntersectionOptions& options = {});

}  // namespace medial
