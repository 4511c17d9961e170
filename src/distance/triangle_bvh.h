// Internal: an exact-distance BVH in double precision whose leaves are groups of lanes
// (triangle_lanes.h), for DistanceQuery's closest points, emptiness tests and candidate
// lists away from any list (docs/distance.md, "The exact BVH").
//
// Why not Embree's point query: it reports triangle by triangle to a callback, in an order
// that is not nearest first, so near the medial surface, where the query ball touches the
// boundary at two or more places, its radius shrinks late and it reports many triangles it
// did not need: about 7 us a query on venus and up to 30 us on finely tessellated smooth
// solids, whose triangles crowd a ball that osculates the boundary. This tree visits
// children nearest first, prunes on exact double boxes and slabs, and tests a leaf's four
// triangles in one lane-kernel call, over corners already laid out in lanes (no gather).
//
// Every answer is exact and independent of the tree's shape: the closest point is the
// lexicographic (d^2, triangle) minimum over every triangle, the emptiness test's verdict
// and the range query's set are those of an exhaustive scan (boxes prune only with the
// rounding margin added, so a triangle that could tie is always tested).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "medial/mesh/triangle_mesh.h"
#include "medial/vec3.h"
#include "triangle_lanes.h"
#include "util/uninitialized_allocator.h"

namespace medial::detail {

class TriangleBvh {
 public:
  // Four children per node, boxes as rows (lo x of the 4 children, lo y, ...): a node's
  // four box distances are one pass over 24 contiguous doubles.
  static constexpr size_t kWidth = 4;
  struct Node {
    double lo[3][kWidth];
    double hi[3][kWidth];
    // A slab per child: its triangles' points y all have n.y in [slab_lo, slab_hi] for the
    // unit n of their summed area normals. On a smooth patch the slab is as thin as the
    // patch's sag, far thinner than its box, so it prunes the children that lie just
    // outside a ball osculating the boundary, which a box cannot (n = 0: no slab).
    double n[3][kWidth];
    double slab_lo[kWidth];
    double slab_hi[kWidth];
    // A normal cone per child: every triangle's unit normal lies within cone[k] radians of
    // the slab's n (rounded up; +inf where n = 0 or a triangle has no normal), so that a
    // cone test (normals_within_cone) accepts the whole child without visiting it.
    float cone[kWidth];
    // >= 0: an inner node; < 0: the leaf group -(child + 1); kNone: an empty slot (its
    // box is empty, lo = +inf, hi = -inf, so it is never visited).
    int32_t child[kWidth];
  };
  static constexpr int32_t kNone = INT32_MIN;

  TriangleBvh() = default;
  // Builds over the mesh's triangles, plane_normal[t] being triangle t's normal for the
  // lanes' plane bound (zero where it is not accurate enough; triangle_rows()). The lanes
  // are written once, here, in leaf order: the only copy of them (lists copy from it).
  // Deterministic: the tree depends only on the geometry, not on the thread count.
  TriangleBvh(const TriangleMesh& mesh, const std::vector<Vec3>& plane_normal);

  size_t groups() const { return triangle_of_lane_.size() / kLanes; }
  const double* group_lanes(size_t g) const { return lanes_.data() + g * kGroupDoubles; }
  const int32_t* group_triangles(size_t g) const { return triangle_of_lane_.data() + g * kLanes; }
  // Copies triangle t's column of lanes (every row) into lane `lane` of `group`.
  void copy_lane(int32_t t, double* group, size_t lane) const {
    const size_t k = static_cast<size_t>(lane_of_triangle_[static_cast<size_t>(t)]);
    const double* from = lanes_.data() + (k / kLanes) * kGroupDoubles + k % kLanes;
    for (size_t row = 0; row < kGroupRows; ++row) group[row * kLanes + lane] = from[row * kLanes];
  }

  // The lexicographic (d^2, triangle) minimum over every triangle, starting from (best_d2,
  // best_t), provided it lies within sqrt(bound2) (a starting bound: the hint's distance
  // plus margin, or +inf). A child whose bound exceeds min(bound2, (sqrt(best_d2) +
  // margin)^2) is pruned, so a triangle that could tie is always tested.
  void closest(const Vec3& p, double bound2, double margin, double& best_d2, int32_t& best_t) const;
  // Whether some triangle is strictly closer to p than radius (radius2 = radius^2); boxes
  // are pruned at radius + margin.
  bool any_closer(const Vec3& p, double radius, double margin, double radius2) const;
  // Calls f(group index) for every leaf group that may hold a triangle passing `test`
  // (RangeTest, from c): its box meets the ball (c, sqrt(test.radius2)) and, where
  // test.witness is set, the node passes the witness test with the box's bounds (the
  // nearest point's distance from c, the farthest corner's from s), which every triangle
  // in it that passes must. f returns true to stop the walk (a list that overflowed its
  // cap needs no more groups); a walk that is not stopped visits every such group.
  template <class F>
  void for_each_group_within(const Vec3& c, const RangeTest& test, F&& f) const {
    walk_within(c, test, f, [](const Node&, size_t) { return false; });
  }
  // Whether every triangle t that may pass `test` from c (the groups for_each_group_within
  // visits, then the lanes' range test) has face_normal[t] . axis >= cos(max_angle) + 1e-12,
  // for a unit axis and max_angle > 0. The same verdict as testing those triangles one by
  // one: a child whose cone lies a margin inside max_angle of the axis holds only triangles
  // that pass, and is accepted unvisited; the walk stops at the first that fails.
  bool normals_within_cone(const Vec3& c, const RangeTest& test, const std::vector<Vec3>& face_normal,
                           const Vec3& axis, double max_angle) const;

 private:
  std::vector<Node> nodes_;
  int32_t root_ = kNone;
  // Groups of lanes in the tree's leaf order, and the triangle of each lane (the last
  // group padded with copies of its last triangle: a copy changes no minimum, no verdict,
  // and a list drops duplicates).
  std::vector<double, UninitializedAllocator<double>> lanes_;  // written in parallel
  std::vector<int32_t> triangle_of_lane_;
  std::vector<int32_t> lane_of_triangle_;  // each triangle's first lane

  // Visits the leaf groups in order of their bound from p, nearest first, skipping every
  // child whose bound exceeds bound2; leaf(group, bound2) may shrink bound2 and returns
  // true to stop (triangle_bvh.cpp: closest() and any_closer()).
  template <class Leaf>
  void nearest_first(const Vec3& p, double bound2, Leaf&& leaf) const;
  // The walk of for_each_group_within, which also leaves out child k of a node where
  // skip(node, k) says its triangles need no visit (normals_within_cone's accepted cones).
  template <class F, class Skip>
  void walk_within(const Vec3& c, const RangeTest& test, F&& f, Skip&& skip) const;

  friend struct TriangleBvhBuilder;
};

// The per-node arithmetic, four children at once in vector registers; built portable and
// with AVX2 (triangle_bvh.cpp), the CPU picks once, as for the lanes.
struct NodeKernels {
  // Lower bounds on the squared distances from p to the four children: the larger of the
  // box's and the slab's (0 inside both, +inf for an empty slot).
  void (*bounds)(const TriangleBvh::Node& node, const Vec3& p, double* d2);
  // Bit k set where child k may hold a triangle passing `test` from c: its bound within
  // test.radius2 and, where test.witness is set, the witness inequality with the child's
  // nearest distance from c and its box's farthest corner from s (for every triangle T in
  // it d(c, T) >= that distance and max_{v of T} |v - s| <= that corner's, and the
  // inequality grows with the first and shrinks with the second).
  unsigned (*range_mask)(const TriangleBvh::Node& node, const Vec3& c, const RangeTest& test);
};
const NodeKernels& node_kernels();

template <class F, class Skip>
void TriangleBvh::walk_within(const Vec3& c, const RangeTest& test, F&& f, Skip&& skip) const {
  if (root_ == kNone) return;
  const NodeKernels& kernels = node_kernels();
  int32_t stack[256];
  size_t top = 0;
  stack[top++] = root_;
  while (top > 0) {
    const int32_t ref = stack[--top];
    if (ref < 0) {
      if (f(static_cast<size_t>(-(ref + 1)))) return;
      continue;
    }
    const Node& node = nodes_[static_cast<size_t>(ref)];
    const unsigned mask = kernels.range_mask(node, c, test);
    for (size_t k = kWidth; k-- > 0;) {
      if ((mask & (1u << k)) && !skip(node, k)) stack[top++] = node.child[k];
    }
  }
}

}  // namespace medial::detail
