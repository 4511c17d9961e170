#include "medial/mesh/self_intersections.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cstdint>

#include "medial/mesh/shell_nesting.h"
#include "util/exact_predicates.h"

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

constexpr int32_t kLeafSize = 4;
constexpr int32_t kParallelBuild = 1 << 13;

// Nodes of a subtree over n prims with median splits: fixed by n, so subtrees built in
// parallel write to precomputed, disjoint node ranges.
int32_t subtree_nodes(int32_t n) {
  if (n <= kLeafSize) return 1;
  return 1 + subtree_nodes(n / 2) + subtree_nodes(n - n / 2);
}

class Bvh {
 public:
  Bvh(std::vector<Box> boxes, std::vector<int32_t> prims) : boxes_(std::move(boxes)), prims_(std::move(prims)) {
    centroid_.resize(boxes_.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, boxes_.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t t = r.begin(); t != r.end(); ++t) centroid_[t] = (boxes_[t].lo + boxes_[t].hi) * 0.5;
    });
    const auto n = static_cast<int32_t>(prims_.size());
    if (n == 0) return;
    nodes_.resize(static_cast<size_t>(subtree_nodes(n)));
    build(0, 0, n);
  }

  // Calls visit(j) for every prim j whose box overlaps `query`.
  template <typename Visit>
  void query(const Box& query, Visit&& visit) const {
    if (nodes_.empty()) return;
    int32_t stack[64];
    int depth = 0;
    stack[depth++] = 0;
    while (depth > 0) {
      const int32_t k = stack[--depth];
      const Node& node = nodes_[static_cast<size_t>(k)];
      if (!overlap(node.box, query)) continue;
      if (node.right < 0) {
        for (int32_t p = node.begin; p < node.begin + node.count; ++p) {
          const int32_t t = prims_[static_cast<size_t>(p)];
          if (overlap(boxes_[static_cast<size_t>(t)], query)) visit(t);
        }
      } else {
        stack[depth++] = node.right;
        stack[depth++] = k + 1;
      }
    }
  }

  const std::vector<int32_t>& prims() const { return prims_; }
  const Box& box(int32_t t) const { return boxes_[static_cast<size_t>(t)]; }

 private:
  void build(int32_t k, int32_t begin, int32_t n) {
    Node& node = nodes_[static_cast<size_t>(k)];
    node.begin = begin;
    node.count = n;
    for (int32_t p = begin; p < begin + n; ++p) node.box.extend(boxes_[static_cast<size_t>(prims_[static_cast<size_t>(p)])]);
    if (n <= kLeafSize) return;
    // Split at the median centroid along the box's longest side (ties by index: the same
    // tree on every run).
    const Vec3 e = node.box.hi - node.box.lo;
    const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    const auto key = [this, axis](int32_t t) {
      const Vec3& c = centroid_[static_cast<size_t>(t)];
      return axis == 0 ? c.x : (axis == 1 ? c.y : c.z);
    };
    const int32_t half = n / 2;
    auto first = prims_.begin() + begin;
    std::nth_element(first, first + half, first + n,
                     [&key](int32_t a, int32_t b) { return key(a) < key(b) || (key(a) == key(b) && a < b); });
    const int32_t left = k + 1;
    const int32_t right = left + subtree_nodes(half);
    node.right = right;
    if (n > kParallelBuild) {
      tbb::parallel_invoke([&] { build(left, begin, half); }, [&] { build(right, begin + half, n - half); });
    } else {
      build(left, begin, half);
      build(right, begin + half, n - half);
    }
  }

  std::vector<Box> boxes_;  // #F, empty for untested triangles
  std::vector<Vec3> centroid_;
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
  // Queries in the tree's leaf order: consecutive triangles are neighbours, so consecutive
  // queries walk the same nodes while they are in cache (the pairs are sorted at the end).
  const std::vector<int32_t>& tested = bvh.prims();

  using Pair = std::array<int32_t, 2>;
  struct Local {
    std::vector<Pair> pairs;
    int64_t candidates = 0;
  };
  tbb::combinable<Local> locals;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tested.size(), 512), [&](const tbb::blocked_range<size_t>& range) {
    Local& local = locals.local();
    for (size_t k = range.begin(); k < range.end(); ++k) {
      const int32_t s = tested[k];
      const auto& ts = mesh.triangles[static_cast<size_t>(s)];
      const Vec3 p[3] = {mesh.vertices[static_cast<size_t>(ts[0])], mesh.vertices[static_cast<size_t>(ts[1])],
                         mesh.vertices[static_cast<size_t>(ts[2])]};
      const int32_t i[3] = {ts[0], ts[1], ts[2]};
      bvh.query(bvh.box(s), [&](int32_t t) {
        if (t <= s) return;
        ++local.candidates;
        const auto& tt = mesh.triangles[static_cast<size_t>(t)];
        const Vec3 q[3] = {mesh.vertices[static_cast<size_t>(tt[0])], mesh.vertices[static_cast<size_t>(tt[1])],
                           mesh.vertices[static_cast<size_t>(tt[2])]};
        const int32_t j[3] = {tt[0], tt[1], tt[2]};
        if (detail::triangles_intersect_improperly(p, i, q, j)) local.pairs.push_back({s, t});
      });
    }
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
