#include "medial/mesh/self_intersections.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "medial/mesh/shell_nesting.h"
#include "util/exact_predicates.h"
#include "util/morton_code.h"

namespace medial {

namespace {

struct Box {
  Vec3 lo{+INFINITY, +INFINITY, +INFINITY};
  Vec3 hi{-INFINITY, -INFINITY, -INFINITY};
  void extend(const Box& b) {
    lo = {std::min(lo.x, b.lo.x), std::min(lo.y, b.lo.y), std::min(lo.z, b.lo.z)};
    hi = {std::max(hi.x, b.hi.x), std::max(hi.y, b.hi.y), std::max(hi.z, b.hi.z)};
  }
};

// Closed overlap: boxes that only touch overlap, so triangles that only touch are tested.
bool overlap(const Box& a, const Box& b) {
  return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y && a.lo.z <= b.hi.z &&
         b.lo.z <= a.hi.z;
}

// A node covers prims [begin, begin + count) of the permuted list; an inner node's left
// child is the next node, its right child at `right`.
struct Node {
  Box box;
  int32_t begin = 0;
  int32_t count = 0;
  int32_t right = -1;  // -1: leaf
};

constexpr int32_t kLeafSize = 8;
constexpr int32_t kParallelBuild = 1 << 13;
constexpr int32_t kParallelJoin = 1 << 12;

// Nodes of a subtree over n prims split in halves: fixed by n, so subtrees built in
// parallel write to precomputed, disjoint node ranges.
int32_t subtree_nodes(int32_t n) {
  if (n <= kLeafSize) return 1;
  return 1 + subtree_nodes(n / 2) + subtree_nodes(n - n / 2);
}

// The broad phase: a bounding-volume hierarchy over the triangles' boxes, its prims in the
// Morton order of their boxes' centres and each node's range split in halves (a linear BVH:
// one parallel sort, then boxes bottom-up), joined with itself. Which tree it is changes no
// result: every pair of overlapping boxes is visited once, whatever the tree.
class Bvh {
 public:
  Bvh(std::vector<Box> boxes, std::vector<int32_t> prims) : boxes_(std::move(boxes)), prims_(std::move(prims)) {
    const auto n = static_cast<int32_t>(prims_.size());
    if (n == 0) return;
    sort_by_morton_code();
    nodes_.resize(static_cast<size_t>(subtree_nodes(n)));
    build(0, 0, n);
  }

  // Calls visit(s, t) once for every pair of prims s != t whose boxes overlap, on
  // several threads (visit must be thread-safe), in no particular order.
  template <typename Visit>
  void for_each_overlapping_pair(Visit&& visit) const {
    if (!nodes_.empty()) join_self(0, visit);
  }

 private:
  void sort_by_morton_code() {
    Box centres;
    for (const int32_t t : prims_) {
      const Box& b = boxes_[static_cast<size_t>(t)];
      const Vec3 c = (b.lo + b.hi) * 0.5;
      centres.extend(Box{c, c});
    }
    const Vec3 extent = centres.hi - centres.lo;
    const double scale = ((1 << 21) - 1) / std::max({extent.x, extent.y, extent.z, 1e-300});
    // (code, prim): distinct keys, so the order does not depend on the sort.
    std::vector<std::pair<uint64_t, int32_t>> keyed(prims_.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, prims_.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k != r.end(); ++k) {
        const Box& b = boxes_[static_cast<size_t>(prims_[k])];
        const Vec3 c = ((b.lo + b.hi) * 0.5 - centres.lo) * scale;
        keyed[k] = {detail::morton_code(static_cast<uint64_t>(c.x), static_cast<uint64_t>(c.y),
                                        static_cast<uint64_t>(c.z)),
                    prims_[k]};
      }
    });
    tbb::parallel_sort(keyed.begin(), keyed.end());
    for (size_t k = 0; k < keyed.size(); ++k) prims_[k] = keyed[k].second;
  }

  // Node k over prims [begin, begin + n): its subtree, its box from its children's.
  void build(int32_t k, int32_t begin, int32_t n) {
    Node& node = nodes_[static_cast<size_t>(k)];
    node.begin = begin;
    node.count = n;
    if (n <= kLeafSize) {
      for (int32_t p = begin; p < begin + n; ++p) {
        node.box.extend(boxes_[static_cast<size_t>(prims_[static_cast<size_t>(p)])]);
      }
      return;
    }
    const int32_t half = n / 2;
    const int32_t left = k + 1;
    const int32_t right = left + subtree_nodes(half);
    node.right = right;
    if (n > kParallelBuild) {
      tbb::parallel_invoke([&] { build(left, begin, half); }, [&] { build(right, begin + half, n - half); });
    } else {
      build(left, begin, half);
      build(right, begin + half, n - half);
    }
    node.box = nodes_[static_cast<size_t>(left)].box;
    node.box.extend(nodes_[static_cast<size_t>(right)].box);
  }

  // The pairs within node k's subtree: those within each child and those across them.
  template <typename Visit>
  void join_self(int32_t k, Visit& visit) const {
    const Node& node = nodes_[static_cast<size_t>(k)];
    if (node.right < 0) {
      for (int32_t p = node.begin; p < node.begin + node.count; ++p) {
        for (int32_t q = p + 1; q < node.begin + node.count; ++q) visit_if_overlapping(p, q, visit);
      }
      return;
    }
    const int32_t left = k + 1;
    if (node.count > kParallelJoin) {
      tbb::parallel_invoke([&] { join_self(left, visit); }, [&] { join_self(node.right, visit); },
                           [&] { join(left, node.right, visit); });
    } else {
      join_self(left, visit);
      join_self(node.right, visit);
      join(left, node.right, visit);
    }
  }

  // The pairs with one prim in node a's subtree and one in node b's (disjoint subtrees).
  template <typename Visit>
  void join(int32_t a, int32_t b, Visit& visit) const {
    const Node& na = nodes_[static_cast<size_t>(a)];
    const Node& nb = nodes_[static_cast<size_t>(b)];
    if (!overlap(na.box, nb.box)) return;
    if (na.right < 0 && nb.right < 0) {
      for (int32_t p = na.begin; p < na.begin + na.count; ++p) {
        for (int32_t q = nb.begin; q < nb.begin + nb.count; ++q) visit_if_overlapping(p, q, visit);
      }
      return;
    }
    // Open the node with more prims (a leaf never).
    const bool open_a = nb.right < 0 || (na.right >= 0 && na.count >= nb.count);
    if (open_a) {
      if (na.count > kParallelJoin) {
        tbb::parallel_invoke([&] { join(a + 1, b, visit); }, [&] { join(na.right, b, visit); });
      } else {
        join(a + 1, b, visit);
        join(na.right, b, visit);
      }
    } else {
      if (nb.count > kParallelJoin) {
        tbb::parallel_invoke([&] { join(a, b + 1, visit); }, [&] { join(a, nb.right, visit); });
      } else {
        join(a, b + 1, visit);
        join(a, nb.right, visit);
      }
    }
  }

  template <typename Visit>
  void visit_if_overlapping(int32_t p, int32_t q, Visit& visit) const {
    const int32_t s = prims_[static_cast<size_t>(p)];
    const int32_t t = prims_[static_cast<size_t>(q)];
    if (overlap(boxes_[static_cast<size_t>(s)], boxes_[static_cast<size_t>(t)])) visit(s, t);
  }

  std::vector<Box> boxes_;  // #F, empty for untested triangles
  std::vector<int32_t> prims_;
  std::vector<Node> nodes_;
};

}  // namespace

SelfIntersections find_self_intersections(const TriangleMesh& mesh, const SelfIntersectionOptions& options) {
  SelfIntersections out;
  const auto nv = static_cast<int64_t>(mesh.vertices.size());
  const size_t nf = mesh.triangles.size();

  // Which triangles take part: valid indices, three distinct ones, finite corners, and
  // corners not exactly collinear (a segment has no proper "shared edge" geometry; the
  // validation reports those as degenerate).
  // The exact collinearity test is most of this loop: in parallel, then the tested
  // triangles in index order.
  std::vector<Box> boxes(nf);
  std::vector<uint8_t> tested_triangle(nf, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nf, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const auto& tri = mesh.triangles[t];
      const bool in_range = std::all_of(tri.begin(), tri.end(), [nv](int32_t v) { return v >= 0 && v < nv; });
      if (!in_range || tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
      const Vec3& a = mesh.vertices[static_cast<size_t>(tri[0])];
      const Vec3& b = mesh.vertices[static_cast<size_t>(tri[1])];
      const Vec3& c = mesh.vertices[static_cast<size_t>(tri[2])];
      if (!is_finite(a) || !is_finite(b) || !is_finite(c) || detail::collinear(a, b, c)) continue;
      Box& box = boxes[t];
      for (const Vec3* p : {&a, &b, &c}) box.extend(Box{*p, *p});
      tested_triangle[t] = 1;
    }
  });
  std::vector<int32_t> prims;
  prims.reserve(nf);
  for (size_t t = 0; t < nf; ++t) {
    if (tested_triangle[t]) prims.push_back(static_cast<int32_t>(t));
  }
  out.untested_triangles = static_cast<int64_t>(nf - prims.size());
  const Bvh bvh(std::move(boxes), std::move(prims));

  using Pair = std::array<int32_t, 2>;
  struct Local {
    std::vector<Pair> pairs;
    int64_t candidates = 0;
  };
  tbb::combinable<Local> locals;
  bvh.for_each_overlapping_pair([&](int32_t a, int32_t b) {
    Local& local = locals.local();
    const int32_t s = std::min(a, b);
    const int32_t t = std::max(a, b);
    ++local.candidates;
    const auto& ts = mesh.triangles[static_cast<size_t>(s)];
    const auto& tt = mesh.triangles[static_cast<size_t>(t)];
    const Vec3 p[3] = {mesh.vertices[static_cast<size_t>(ts[0])], mesh.vertices[static_cast<size_t>(ts[1])],
                       mesh.vertices[static_cast<size_t>(ts[2])]};
    const Vec3 q[3] = {mesh.vertices[static_cast<size_t>(tt[0])], mesh.vertices[static_cast<size_t>(tt[1])],
                       mesh.vertices[static_cast<size_t>(tt[2])]};
    const int32_t i[3] = {ts[0], ts[1], ts[2]};
    const int32_t j[3] = {tt[0], tt[1], tt[2]};
    if (detail::triangles_intersect_improperly(p, i, q, j)) local.pairs.push_back({s, t});
  });

  std::vector<Pair> pairs;
  locals.combine_each([&](const Local& local) {
    pairs.insert(pairs.end(), local.pairs.begin(), local.pairs.end());
    out.candidate_pairs += local.candidates;
  });
  std::sort(pairs.begin(), pairs.end());
  out.pairs = static_cast<int64_t>(pairs.size());
  if (!pairs.empty()) {
    const TriangleComponents components = triangle_components(mesh);
    for (const Pair& pr : pairs) {
      const bool same = components.of_triangle[static_cast<size_t>(pr[0])] ==
                        components.of_triangle[static_cast<size_t>(pr[1])];
      ++(same ? out.pairs_within_components : out.pairs_between_components);
    }
  }
  const auto listed = static_cast<size_t>(std::max<int64_t>(0, options.max_listed));
  out.first_pairs.assign(pairs.begin(), pairs.begin() + static_cast<std::ptrdiff_t>(std::min(listed, pairs.size())));
  return out;
}

}  // namespace medial
