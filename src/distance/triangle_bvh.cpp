// TriangleBvh: build by median splits, query nearest child first.
#include "triangle_bvh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>

// Vectors of four doubles pass by value only between always-inline functions, which never
// cross a call between the portable and the AVX2 builds.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace medial::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The parts a node of `groups` leaf groups splits into: halves of ceil(groups / 2) and the
// rest, each halved the same way. Every part but the last of a range holds whole groups,
// so a part's first triangle is a multiple of kLanes from its range's start.
std::array<size_t, TriangleBvh::kWidth> split_groups(size_t groups) {
  const size_t left = (groups + 1) / 2, right = groups - left;
  return {(left + 1) / 2, left / 2, (right + 1) / 2, right / 2};
}

// Inner nodes of a subtree of `groups` leaf groups (0 for a leaf or nothing).
size_t inner_nodes(size_t groups) {
  if (groups <= 1) return 0;
  size_t n = 1;
  for (const size_t g : split_groups(groups)) n += inner_nodes(g);
  return n;
}

// The angle between two unit vectors, accurate near 0 (atan2 of the cross and dot
// products, where acos of the dot loses half the digits): the normal cones' arithmetic,
// when they are built and when a cone test reads them.
double angle_between(const Vec3& a, const Vec3& b) { return std::atan2(norm(cross(a, b)), dot(a, b)); }

}  // namespace

struct TriangleBvhBuilder {
  TriangleBvh& bvh;
  const TriangleMesh& mesh;
  std::vector<int32_t>& order;      // triangles, permuted into leaf order
  std::vector<double, UninitializedAllocator<double>> centroid;  // 3 per triangle, written in parallel

  const Vec3& corner(int32_t t, size_t v) const {
    return mesh.vertices[static_cast<size_t>(mesh.triangles[static_cast<size_t>(t)][v])];
  }


  // Sorts order[begin, end) so that its first `count` triangles are those with the lowest
  // centroids along the centroids' longest axis (ties by triangle index: a total order,
  // so the split does not depend on the order it starts from).
  void split(size_t begin, size_t end, size_t count) {
    if (count == 0 || begin + count >= end) return;
    double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    for (size_t i = begin; i < end; ++i) {
      const double* c = &centroid[3 * static_cast<size_t>(order[i])];
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
    }
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    }
    std::nth_element(order.begin() + static_cast<std::ptrdiff_t>(begin),
                     order.begin() + static_cast<std::ptrdiff_t>(begin + count),
                     order.begin() + static_cast<std::ptrdiff_t>(end), [&](int32_t a, int32_t b) {
                       const double ca = centroid[3 * static_cast<size_t>(a) + static_cast<size_t>(axis)];
                       const double cb = centroid[3 * static_cast<size_t>(b) + static_cast<size_t>(axis)];
                       return ca < cb || (ca == cb && a < b);
                     });
  }

  // A subtree's box and its summed area normal (cross products, twice the areas), built
  // bottom-up so that no level rescans its triangles for them.
  struct Summary {
    Vec3 lo{kInf, kInf, kInf};
    Vec3 hi{-kInf, -kInf, -kInf};
    Vec3 area{};
    void add(const Summary& o) {
      lo = {std::min(lo.x, o.lo.x), std::min(lo.y, o.lo.y), std::min(lo.z, o.lo.z)};
      hi = {std::max(hi.x, o.hi.x), std::max(hi.y, o.hi.y), std::max(hi.z, o.hi.z)};
      area += o.area;
    }
  };

  Summary leaf_summary(size_t begin, size_t end) const {
    Summary s;
    for (size_t i = begin; i < end; ++i) {
      const Vec3 &a = corner(order[i], 0), &b = corner(order[i], 1), &c = corner(order[i], 2);
      for (const Vec3* v : {&a, &b, &c}) s.add(Summary{*v, *v, {}});
      s.area += cross(b - a, c - a);
    }
    return s;
  }

  // Children of at most this many triangles get their slab from their corners; larger ones
  // from their own children's boxes (a looser range, still a bound), so that only the
  // bottom levels scan triangles.
  static constexpr size_t kSlabScan = 1024;

  // The slab of child k with summed area normal `area` (see Node): the range along its
  // unit normal of the corners of triangles order[begin, end), or of the boxes of its own
  // children. Rounding in n.y moves the bounds by ulps of |y|, far inside the margin every
  // prune adds.
  void set_slab(TriangleBvh::Node& node, size_t k, const Vec3& area, size_t begin, size_t end) const {
    const double len = norm(area);
    const Vec3 unit = len > 0.0 ? area / len : Vec3{};
    double lo = kInf, hi = -kInf;
    const auto extend = [&](const Vec3& y) {
      const double along = unit.x * y.x + unit.y * y.y + unit.z * y.z;
      lo = std::min(lo, along);
      hi = std::max(hi, along);
    };
    const int32_t ref = node.child[k];
    if (end - begin > kSlabScan && ref >= 0) {
      const TriangleBvh::Node& c = bvh.nodes_[static_cast<size_t>(ref)];
      for (size_t j = 0; j < TriangleBvh::kWidth; ++j) {
        if (!(c.lo[0][j] <= c.hi[0][j])) continue;  // an empty slot
        for (int m = 0; m < 8; ++m) {
          extend({(m & 1) ? c.hi[0][j] : c.lo[0][j], (m & 2) ? c.hi[1][j] : c.lo[1][j],
                  (m & 4) ? c.hi[2][j] : c.lo[2][j]});
        }
      }
    } else {
      for (size_t i = begin; i < end; ++i) {
        for (size_t v = 0; v < 3; ++v) extend(corner(order[i], v));
      }
    }
    node.n[0][k] = unit.x, node.n[1][k] = unit.y, node.n[2][k] = unit.z;
    node.slab_lo[k] = begin < end ? lo : 0.0;
    node.slab_hi[k] = begin < end ? hi : 0.0;
  }

  // Child k's normal cone about its slab's unit n (set_slab first): from its triangles'
  // unit normals up to kSlabScan of them, else from its own children's cones (angle(n,
  // n_j) + cone_j, a looser bound, still a bound). Rounded up to float with a margin far
  // above the rounding of the angles.
  void set_cone(TriangleBvh::Node& node, size_t k, size_t begin, size_t end) const {
    const Vec3 n{node.n[0][k], node.n[1][k], node.n[2][k]};
    double widest = 0.0;
    const int32_t ref = node.child[k];
    if (begin >= end || !(squared_norm(n) > 0.0)) {
      widest = kInf;
    } else if (end - begin > kSlabScan && ref >= 0) {
      const TriangleBvh::Node& c = bvh.nodes_[static_cast<size_t>(ref)];
      for (size_t j = 0; j < TriangleBvh::kWidth && widest < kInf; ++j) {
        if (!(c.lo[0][j] <= c.hi[0][j])) continue;  // an empty slot
        const Vec3 nj{c.n[0][j], c.n[1][j], c.n[2][j]};
        widest = squared_norm(nj) > 0.0 ? std::max(widest, angle_between(n, nj) + static_cast<double>(c.cone[j])) : kInf;
      }
    } else {
      for (size_t i = begin; i < end && widest < kInf; ++i) {
        const Vec3 &a = corner(order[i], 0), &b = corner(order[i], 1), &c = corner(order[i], 2);
        const Vec3 normal = cross(b - a, c - a);
        const double len = norm(normal);
        widest = len > 0.0 ? std::max(widest, angle_between(n, normal / len)) : kInf;
      }
    }
    const double bound = widest + 1e-9;
    node.cone[k] = bound < 4.0 ? std::nextafter(static_cast<float>(bound), 4.0f) : std::numeric_limits<float>::infinity();
  }

  // Builds the subtree of order[begin, end) (its `groups` leaf groups start at group
  // begin / kLanes) with its inner nodes from `node` on, in depth-first order; returns
  // its reference (a node, a leaf or kNone) and its Summary in `out`.
  int32_t build(size_t begin, size_t end, size_t groups, int32_t node, Summary& out) {
    if (groups == 0) return TriangleBvh::kNone;
    if (groups == 1) {
      out = leaf_summary(begin, end);
      return -static_cast<int32_t>(begin / kLanes) - 1;
    }
    const auto parts = split_groups(groups);
    // Two levels of median splits: the halves, then each half's halves.
    const size_t half = std::min(end, begin + (parts[0] + parts[1]) * kLanes);
    split(begin, end, half - begin);
    const size_t quarter1 = std::min(half, begin + parts[0] * kLanes);
    const size_t quarter3 = std::min(end, half + parts[2] * kLanes);
    const auto sub = [&](size_t b, size_t e, size_t count) { split(b, e, count); };
    if (end - begin > 16384) {
      tbb::parallel_invoke([&] { sub(begin, half, quarter1 - begin); }, [&] { sub(half, end, quarter3 - half); });
    } else {
      sub(begin, half, quarter1 - begin);
      sub(half, end, quarter3 - half);
    }
    const size_t bounds[5] = {begin, quarter1, half, quarter3, end};
    int32_t next = node + 1;
    int32_t first_child[TriangleBvh::kWidth];
    for (size_t k = 0; k < TriangleBvh::kWidth; ++k) {
      first_child[k] = next;
      next += static_cast<int32_t>(inner_nodes(parts[k]));
    }
    TriangleBvh::Node& n = bvh.nodes_[static_cast<size_t>(node)];
    Summary summary[TriangleBvh::kWidth];
    const auto child = [&](size_t k) {
      n.child[k] = build(bounds[k], bounds[k + 1], parts[k], first_child[k], summary[k]);
      n.lo[0][k] = summary[k].lo.x, n.lo[1][k] = summary[k].lo.y, n.lo[2][k] = summary[k].lo.z;
      n.hi[0][k] = summary[k].hi.x, n.hi[1][k] = summary[k].hi.y, n.hi[2][k] = summary[k].hi.z;
      set_slab(n, k, summary[k].area, bounds[k], bounds[k + 1]);
      set_cone(n, k, bounds[k], bounds[k + 1]);
    };
    if (end - begin > 16384) {
      tbb::parallel_invoke([&] { child(0); }, [&] { child(1); }, [&] { child(2); }, [&] { child(3); });
    } else {
      for (size_t k = 0; k < TriangleBvh::kWidth; ++k) child(k);
    }
    for (const Summary& sk : summary) out.add(sk);
    return node;
  }
};

TriangleBvh::TriangleBvh(const TriangleMesh& mesh, const std::vector<Vec3>& plane_normal) {
  const size_t n = mesh.triangles.size();
  if (n == 0) return;
  std::vector<int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  TriangleBvhBuilder builder{*this, mesh, order, std::vector<double, UninitializedAllocator<double>>(3 * n)};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const auto ti = static_cast<int32_t>(t);
      const Vec3 c = (builder.corner(ti, 0) + builder.corner(ti, 1) + builder.corner(ti, 2)) / 3.0;
      builder.centroid[3 * t] = c.x, builder.centroid[3 * t + 1] = c.y, builder.centroid[3 * t + 2] = c.z;
    }
  });
  const size_t groups = (n + kLanes - 1) / kLanes;
  nodes_.resize(inner_nodes(groups));
  TriangleBvhBuilder::Summary whole;
  root_ = builder.build(0, n, groups, 0, whole);
  lanes_.resize(groups * kGroupDoubles);
  triangle_of_lane_.resize(groups * kLanes);
  lane_of_triangle_.resize(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, groups * kLanes, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) {
      const int32_t t = order[std::min(k, n - 1)];
      triangle_of_lane_[k] = t;
      if (k < n) lane_of_triangle_[static_cast<size_t>(t)] = static_cast<int32_t>(k);
      set_lane(lanes_.data() + (k / kLanes) * kGroupDoubles, k % kLanes,
               triangle_rows(builder.corner(t, 0), builder.corner(t, 1), builder.corner(t, 2),
                             plane_normal[static_cast<size_t>(t)]));
    }
  });
}

namespace {

// Four children's values in one vector (GCC's vector extensions: two SSE2 registers in the
// portable build, one AVX2 register in the other).
typedef double Four __attribute__((vector_size(4 * sizeof(double))));
typedef int64_t FourMask __attribute__((vector_size(4 * sizeof(double))));
#define MEDIAL_NODE_INLINE inline __attribute__((always_inline))

MEDIAL_NODE_INLINE Four load(const double* x) {
  Four r;
  std::memcpy(&r, x, sizeof r);
  return r;
}
MEDIAL_NODE_INLINE Four all(double x) { return Four{x, x, x, x}; }
MEDIAL_NODE_INLINE Four larger(Four a, Four b) { return a > b ? a : b; }
MEDIAL_NODE_INLINE Four roots(Four x) {
  Four r;
  for (size_t k = 0; k < 4; ++k) r[k] = std::sqrt(x[k]);  // vsqrtpd (built with -fno-math-errno)
  return r;
}

MEDIAL_NODE_INLINE Four bounds_body(const TriangleBvh::Node& n, const Vec3& p) {
  const Four zero = all(0.0), px = all(p.x), py = all(p.y), pz = all(p.z);
  const Four gx = larger(larger(load(n.lo[0]) - px, px - load(n.hi[0])), zero);
  const Four gy = larger(larger(load(n.lo[1]) - py, py - load(n.hi[1])), zero);
  const Four gz = larger(larger(load(n.lo[2]) - pz, pz - load(n.hi[2])), zero);
  const Four box = gx * gx + gy * gy + gz * gz;
  const Four along = load(n.n[0]) * px + load(n.n[1]) * py + load(n.n[2]) * pz;
  const Four gap = larger(larger(load(n.slab_lo) - along, along - load(n.slab_hi)), zero);
  return larger(box, gap * gap);
}

MEDIAL_NODE_INLINE unsigned range_mask_body(const TriangleBvh::Node& n, const Vec3& c, const RangeTest& test) {
  const Four d2 = bounds_body(n, c);
  FourMask pass = d2 <= all(test.radius2);
  if (test.witness) {
    const Four sx = all(test.s.x), sy = all(test.s.y), sz = all(test.s.z);
    const Four fx = larger(sx - load(n.lo[0]), load(n.hi[0]) - sx);
    const Four fy = larger(sy - load(n.lo[1]), load(n.hi[1]) - sy);
    const Four fz = larger(sz - load(n.lo[2]), load(n.hi[2]) - sz);
    const Four far = roots(fx * fx + fy * fy + fz * fz);
    const Four near = larger(roots(d2) - all(test.margin), all(0.0));
    pass &= near * near - all(test.witness_d2) <= all(2.0 * test.reach) * (far + all(test.margin));
  }
  unsigned mask = 0;
  for (unsigned k = 0; k < 4; ++k) mask |= pass[k] ? 1u << k : 0u;
  return mask;
}

void bounds_portable(const TriangleBvh::Node& n, const Vec3& p, double* d2) {
  const Four b = bounds_body(n, p);
  std::memcpy(d2, &b, sizeof b);
}
unsigned range_mask_portable(const TriangleBvh::Node& n, const Vec3& c, const RangeTest& test) {
  return range_mask_body(n, c, test);
}
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MEDIAL_X86_NODES 1
__attribute__((target("avx2"))) void bounds_avx2(const TriangleBvh::Node& n, const Vec3& p, double* d2) {
  const Four b = bounds_body(n, p);
  std::memcpy(d2, &b, sizeof b);
}
__attribute__((target("avx2"))) unsigned range_mask_avx2(const TriangleBvh::Node& n, const Vec3& c,
                                                         const RangeTest& test) {
  return range_mask_body(n, c, test);
}
#endif

struct Pending {
  int32_t ref;
  double d2;
};

// Pushes the children of `node` with bound <= bound2, nearest on top.
inline void push_children(const NodeKernels& kernels, const TriangleBvh::Node& node, const Vec3& p,
                          double bound2, Pending* stack, size_t& top) {
  double d2[TriangleBvh::kWidth];
  kernels.bounds(node, p, d2);
  Pending kept[TriangleBvh::kWidth];
  size_t n = 0;
  for (size_t k = 0; k < TriangleBvh::kWidth; ++k) {
    if (d2[k] <= bound2) kept[n++] = {node.child[k], d2[k]};
  }
  // Insertion sort, farthest first, so that the nearest is popped next.
  for (size_t i = 1; i < n; ++i) {
    const Pending x = kept[i];
    size_t j = i;
    for (; j > 0 && kept[j - 1].d2 < x.d2; --j) kept[j] = kept[j - 1];
    kept[j] = x;
  }
  for (size_t i = 0; i < n; ++i) stack[top++] = kept[i];
}

}  // namespace

const NodeKernels& node_kernels() {
  static const NodeKernels portable{bounds_portable, range_mask_portable};
#ifdef MEDIAL_X86_NODES
  static const NodeKernels avx2{bounds_avx2, range_mask_avx2};
  // The lanes' choice decides (MEDIAL_LANES=portable runs both portable).
  static const bool use_avx2 = std::string(lane_kernels().name) != "portable";
  return use_avx2 ? avx2 : portable;
#else
  return portable;
#endif
}

template <class Leaf>
void TriangleBvh::nearest_first(const Vec3& p, double bound2, Leaf&& leaf) const {
  if (root_ == kNone) return;
  const NodeKernels& nodes = node_kernels();
  Pending stack[256];
  size_t top = 0;
  stack[top++] = {root_, 0.0};
  while (top > 0) {
    const Pending e = stack[--top];
    if (e.d2 > bound2) continue;  // the bound shrank since it was pushed
    if (e.ref >= 0) {
      push_children(nodes, nodes_[static_cast<size_t>(e.ref)], p, bound2, stack, top);
    } else if (leaf(static_cast<size_t>(-(e.ref + 1)), bound2)) {
      return;
    }
  }
}

void TriangleBvh::closest(const Vec3& p, double bound2, double margin, double& best_d2, int32_t& best_t) const {
  const LaneKernels& kernels = lane_kernels();
  nearest_first(p, bound2, [&](size_t g, double& bound) {
    double d2[kLanes];
    kernels.squared_distances(p, group_lanes(g), 1, d2);
    const int32_t* tri = group_triangles(g);
    bool improved = false;
    for (size_t k = 0; k < kLanes; ++k) {
      if (!improves(d2[k], tri[k], best_d2, best_t)) continue;
      best_d2 = d2[k];
      best_t = tri[k];
      improved = true;
    }
    if (improved) {
      const double b = std::sqrt(best_d2) + margin;
      bound = std::min(bound, b * b);
    }
    return false;
  });
}

bool TriangleBvh::normals_within_cone(const Vec3& c, const RangeTest& test, const std::vector<Vec3>& face_normal,
                                      const Vec3& axis, double max_angle) const {
  const LaneKernels& lanes = lane_kernels();
  const double min_cos = std::cos(max_angle) + 1e-12;
  // A child within this angle of the axis, cone included, holds only normals whose
  // cosines exceed cos(max_angle) by about (max_angle - accept) sin(max_angle), here at
  // least 1e-11: far above min_cos's 1e-12 and the dot products' rounding.
  const double accept = max_angle - 1e-9 - 1e-11 / std::max(std::sin(std::min(max_angle, 1.5)), 1e-300);
  const auto inside_cone = [&](const Node& node, size_t k) {
    const double spread = static_cast<double>(node.cone[k]);
    const Vec3 n{node.n[0][k], node.n[1][k], node.n[2][k]};
    return spread < accept && angle_between(n, axis) + spread < accept;
  };
  bool within = true;
  walk_within(
      c, test,
      [&](size_t g) {
        double d[kLanes];
        int64_t pass[kLanes];
        lanes.range_test(c, test, group_lanes(g), 1, d, pass);
        const int32_t* tri = group_triangles(g);
        for (size_t k = 0; k < kLanes; ++k) {
          if (pass[k] && dot(face_normal[static_cast<size_t>(tri[k])], axis) < min_cos) within = false;
        }
        return !within;
      },
      inside_cone);
  return within;
}

bool TriangleBvh::any_closer(const Vec3& p, double radius, double margin, double radius2) const {
  if (!(radius > 0.0)) return false;
  const LaneKernels& kernels = lane_kernels();
  const double bound = radius + margin;
  bool found = false;
  nearest_first(p, bound * bound, [&](size_t g, double&) {
    double d2[kLanes];
    kernels.squared_distances(p, group_lanes(g), 1, d2);
    for (size_t k = 0; k < kLanes; ++k) found = found || d2[k] < radius2;
    return found;
  });
  return found;
}

}  // namespace medial::detail
