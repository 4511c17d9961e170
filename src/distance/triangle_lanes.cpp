// Four point-triangle distances at once, bit-identical to closest_point_on_triangle().
//
// GCC/Clang vector extensions: the portable build lowers them to SSE2 pairs, the AVX2
// build to 256-bit instructions. Every operation below is the scalar function's, in its
// order (Ericson, Real-Time Collision Detection, 5.1.5); the branches become masks. Lanes
// of regions that are not selected may divide by zero: their values are discarded.
#include "triangle_lanes.h"

#include <algorithm>
#include <cmath>
#include <cstring>

// GCC warns that a 256-bit vector passed by value changes the ABI without AVX: every
// function that takes or returns a Lane is inlined (MEDIAL_LANES_INLINE), so none crosses
// a call between the two builds.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace medial::detail {

namespace {

typedef double Lane __attribute__((vector_size(kLanes * sizeof(double))));
typedef int64_t LaneMask __attribute__((vector_size(kLanes * sizeof(double))));

#define MEDIAL_LANES_INLINE inline __attribute__((always_inline))

MEDIAL_LANES_INLINE Lane load(const double* p) {
  Lane v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

MEDIAL_LANES_INLINE Lane broadcast(double x) { return Lane{x, x, x, x}; }

// Where `region` holds and no earlier region did, the closest point is (x, y, z). (No lambda:
// the AVX2 build must inline every function that takes a Lane.)
MEDIAL_LANES_INLINE void pick(const LaneMask region, const Lane x, const Lane y, const Lane z, LaneMask& taken,
                              Lane& qx, Lane& qy, Lane& qz) {
  const LaneMask use = region & ~taken;
  qx = use ? x : qx;
  qy = use ? y : qy;
  qz = use ? z : qz;
  taken |= region;
}

// Squared distances from (px, py, pz) to the group's 4 triangles.
MEDIAL_LANES_INLINE Lane group_squared_distances(const Lane px, const Lane py, const Lane pz, const double* g) {
  const Lane ax = load(g + 0 * kLanes), ay = load(g + 1 * kLanes), az = load(g + 2 * kLanes);
  const Lane bx = load(g + 3 * kLanes), by = load(g + 4 * kLanes), bz = load(g + 5 * kLanes);
  const Lane cx = load(g + 6 * kLanes), cy = load(g + 7 * kLanes), cz = load(g + 8 * kLanes);
  const Lane abx = bx - ax, aby = by - ay, abz = bz - az;
  const Lane acx = cx - ax, acy = cy - ay, acz = cz - az;
  const Lane apx = px - ax, apy = py - ay, apz = pz - az;
  const Lane d1 = abx * apx + aby * apy + abz * apz;
  const Lane d2 = acx * apx + acy * apy + acz * apz;
  const Lane bpx = px - bx, bpy = py - by, bpz = pz - bz;
  const Lane d3 = abx * bpx + aby * bpy + abz * bpz;
  const Lane d4 = acx * bpx + acy * bpy + acz * bpz;
  const Lane cpx = px - cx, cpy = py - cy, cpz = pz - cz;
  const Lane d5 = abx * cpx + aby * cpy + abz * cpz;
  const Lane d6 = acx * cpx + acy * cpy + acz * cpz;
  const Lane vc = d1 * d4 - d3 * d2;
  const Lane vb = d5 * d2 - d1 * d6;
  const Lane va = d3 * d6 - d5 * d4;
  const Lane zero = broadcast(0.0);

  // The scalar function's tests, in its order: the first that holds picks the region.
  const LaneMask vertex_a = (d1 <= zero) & (d2 <= zero);
  const LaneMask vertex_b = (d3 >= zero) & (d4 <= d3);
  const LaneMask edge_ab = (vc <= zero) & (d1 >= zero) & (d3 <= zero);
  const LaneMask vertex_c = (d6 >= zero) & (d5 <= d6);
  const LaneMask edge_ca = (vb <= zero) & (d2 >= zero) & (d6 <= zero);
  const LaneMask edge_bc = (va <= zero) & ((d4 - d3) >= zero) & ((d5 - d6) >= zero);

  // Face region first, then each earlier region overrides where it holds and no region
  // before it did.
  const Lane denom = broadcast(1.0) / (va + vb + vc);
  const Lane v = vb * denom;
  const Lane w = vc * denom;
  Lane qx = ax + abx * v + acx * w;
  Lane qy = ay + aby * v + acy * w;
  Lane qz = az + abz * v + acz * w;
  LaneMask taken = vertex_a;
  qx = vertex_a ? ax : qx;
  qy = vertex_a ? ay : qy;
  qz = vertex_a ? az : qz;
  pick(vertex_b, bx, by, bz, taken, qx, qy, qz);
  const Lane t_ab = d1 / (d1 - d3);
  pick(edge_ab, ax + abx * t_ab, ay + aby * t_ab, az + abz * t_ab, taken, qx, qy, qz);
  pick(vertex_c, cx, cy, cz, taken, qx, qy, qz);
  const Lane t_ca = d2 / (d2 - d6);
  pick(edge_ca, ax + acx * t_ca, ay + acy * t_ca, az + acz * t_ca, taken, qx, qy, qz);
  const Lane t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6));
  pick(edge_bc, bx + t_bc * (cx - bx), by + t_bc * (cy - by), bz + t_bc * (cz - bz), taken, qx, qy, qz);

  const Lane ex = qx - px, ey = qy - py, ez = qz - pz;
  return ex * ex + ey * ey + ez * ez;
}

// Whether every triangle of the group is certainly farther from p than `bound`.
MEDIAL_LANES_INLINE bool group_beyond(const Lane px, const Lane py, const Lane pz, const double* g, double bound) {
  const Lane b = broadcast(bound);
  const Lane plane = load(g + 9 * kLanes) * px + load(g + 10 * kLanes) * py + load(g + 11 * kLanes) * pz -
                     load(g + 12 * kLanes);
  const Lane sx = px - load(g + 13 * kLanes), sy = py - load(g + 14 * kLanes), sz = pz - load(g + 15 * kLanes);
  const Lane reach = b + load(g + 16 * kLanes);
  const LaneMask far = (sx * sx + sy * sy + sz * sz > reach * reach) | (plane > b) | (-plane > b);
  return (far[0] & far[1] & far[2] & far[3]) != 0;
}

// As DistanceQuery's: lexicographic (distance, triangle index), traversal-independent.
MEDIAL_LANES_INLINE bool improves(double d2, int32_t t, double best_d2, int32_t best_t) {
  return d2 < best_d2 || (d2 == best_d2 && t < best_t);
}

MEDIAL_LANES_INLINE void squared_distances_body(const Vec3& p, const double* lanes, size_t group_count,
                                                double* out) {
  const Lane px = broadcast(p.x), py = broadcast(p.y), pz = broadcast(p.z);
  for (size_t g = 0; g < group_count; ++g) {
    const Lane d2 = group_squared_distances(px, py, pz, lanes + g * kGroupDoubles);
    std::memcpy(out + g * kLanes, &d2, sizeof d2);
  }
}

MEDIAL_LANES_INLINE Lane lane_max(const Lane a, const Lane b) { return a < b ? b : a; }  // std::max(a, b)

MEDIAL_LANES_INLINE Lane lane_sqrt(const Lane x) {
  Lane r;
  for (size_t l = 0; l < kLanes; ++l) r[l] = std::sqrt(x[l]);  // vsqrtpd with AVX2: correctly rounded
  return r;
}

// The scalar test was: d2 <= radius2, d = sqrt(d2), and for the witness far2 = the largest
// squared_norm(v - s) over the corners, near = max(0, d - margin), near^2 - witness_d2 <=
// (2 reach) (sqrt(far2) + margin): the same operations in the same order, lane by lane.
MEDIAL_LANES_INLINE void range_test_body(const Vec3& c, const RangeTest& test, const double* lanes,
                                         size_t group_count, double* out_d, int64_t* out_pass) {
  const Lane px = broadcast(c.x), py = broadcast(c.y), pz = broadcast(c.z);
  const Lane sx = broadcast(test.s.x), sy = broadcast(test.s.y), sz = broadcast(test.s.z);
  const Lane zero = broadcast(0.0);
  for (size_t g = 0; g < group_count; ++g) {
    const double* group = lanes + g * kGroupDoubles;
    const Lane d2 = group_squared_distances(px, py, pz, group);
    const Lane d = lane_sqrt(d2);
    LaneMask pass = d2 <= broadcast(test.radius2);
    if (test.witness) {
      Lane far2 = zero;
      for (size_t corner = 0; corner < 3; ++corner) {
        const Lane dx = load(group + (3 * corner) * kLanes) - sx;
        const Lane dy = load(group + (3 * corner + 1) * kLanes) - sy;
        const Lane dz = load(group + (3 * corner + 2) * kLanes) - sz;
        far2 = lane_max(far2, dx * dx + dy * dy + dz * dz);
      }
      const Lane margin = broadcast(test.margin);
      const Lane near = lane_max(zero, d - margin);
      pass &= near * near - broadcast(test.witness_d2) <= broadcast(2.0 * test.reach) * (lane_sqrt(far2) + margin);
    }
    std::memcpy(out_d + g * kLanes, &d, sizeof d);
    std::memcpy(out_pass + g * kLanes, &pass, sizeof pass);
  }
}

MEDIAL_LANES_INLINE void closest_body(const Vec3& p, const CandidateSet& set, double offset, double margin,
                                      double& best_d2, int32_t& best_t) {
  const Lane px = broadcast(p.x), py = broadcast(p.y), pz = broadcast(p.z);
  const size_t n = set.triangles.size();
  double best_d = std::sqrt(best_d2);
  for (size_t k = 0; k < n; k += kLanes) {
    // d(p, f) >= d(c, f) - |p - c| (offset = |p - c| + rounding margin), and the group's
    // first entry is its nearest to c.
    if (set.distances[k] - offset > best_d) break;
    const double* g = set.lanes.data() + (k / kLanes) * kGroupDoubles;
    if (group_beyond(px, py, pz, g, best_d + margin)) continue;
    const Lane d2 = group_squared_distances(px, py, pz, g);
    const size_t m = std::min(kLanes, n - k);
    for (size_t l = 0; l < m; ++l) {
      const int32_t t = set.triangles[k + l];
      if (improves(d2[l], t, best_d2, best_t)) {
        best_d2 = d2[l];
        best_t = t;
        best_d = std::sqrt(best_d2);
      }
    }
  }
}

MEDIAL_LANES_INLINE bool any_closer_body(const Vec3& p, const CandidateSet& set, double offset, double margin,
                                         double radius, double radius2) {
  const Lane px = broadcast(p.x), py = broadcast(p.y), pz = broadcast(p.z);
  const Lane r2 = broadcast(radius2);
  const size_t n = set.triangles.size();
  for (size_t k = 0; k < n; k += kLanes) {
    if (set.distances[k] - offset > radius) break;
    const double* g = set.lanes.data() + (k / kLanes) * kGroupDoubles;
    if (group_beyond(px, py, pz, g, radius + margin)) continue;
    const Lane d2 = group_squared_distances(px, py, pz, g);
    // Padding lanes copy a real entry: they change no verdict.
    const LaneMask closer = d2 < r2;
    if (closer[0] | closer[1] | closer[2] | closer[3]) return true;
  }
  return false;
}

void squared_distances_portable(const Vec3& p, const double* lanes, size_t group_count, double* out) {
  squared_distances_body(p, lanes, group_count, out);
}
void closest_portable(const Vec3& p, const CandidateSet& set, double offset, double margin, double& best_d2,
                      int32_t& best_t) {
  closest_body(p, set, offset, margin, best_d2, best_t);
}
bool any_closer_portable(const Vec3& p, const CandidateSet& set, double offset, double margin, double radius,
                         double radius2) {
  return any_closer_body(p, set, offset, margin, radius, radius2);
}

void range_test_portable(const Vec3& c, const RangeTest& test, const double* lanes, size_t group_count, double* out_d,
                         int64_t* out_pass) {
  range_test_body(c, test, lanes, group_count, out_d, out_pass);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MEDIAL_AVX2_LANES 1
// "avx2" alone: with "fma" the compiler would fuse multiply-adds and round differently.
__attribute__((target("avx2"))) void squared_distances_avx2(const Vec3& p, const double* lanes, size_t group_count,
                                                             double* out) {
  squared_distances_body(p, lanes, group_count, out);
}
__attribute__((target("avx2"))) void closest_avx2(const Vec3& p, const CandidateSet& set, double offset,
                                                   double margin, double& best_d2, int32_t& best_t) {
  closest_body(p, set, offset, margin, best_d2, best_t);
}
__attribute__((target("avx2"))) bool any_closer_avx2(const Vec3& p, const CandidateSet& set, double offset,
                                                      double margin, double radius, double radius2) {
  return any_closer_body(p, set, offset, margin, radius, radius2);
}
__attribute__((target("avx2"))) void range_test_avx2(const Vec3& c, const RangeTest& test, const double* lanes,
                                                      size_t group_count, double* out_d, int64_t* out_pass) {
  range_test_body(c, test, lanes, group_count, out_d, out_pass);
}
#endif

const LaneKernels kPortable{squared_distances_portable, closest_portable, any_closer_portable, range_test_portable,
                            "portable"};

}  // namespace

TriangleRows triangle_rows(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n) {
  const Vec3 centre = (a + b + c) / 3.0;
  const double radius = std::max({distance(a, centre), distance(b, centre), distance(c, centre)});
  return {a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z, n.x, n.y, n.z, dot(n, a), centre.x, centre.y, centre.z, radius};
}

void set_lane_corners(double* group, size_t lane, const TriangleRows& rows) {
  for (size_t row = 0; row < 9; ++row) group[row * kLanes + lane] = rows[row];
}

void set_lane(double* group, size_t lane, const TriangleRows& rows) {
  for (size_t row = 0; row < kGroupRows; ++row) group[row * kLanes + lane] = rows[row];
}

void append_lane(std::vector<double>& lanes, size_t entry, const TriangleRows& rows) {
  if (entry % kLanes == 0) lanes.resize(lanes.size() + kGroupDoubles, 0.0);
  set_lane(lanes.data() + (entry / kLanes) * kGroupDoubles, entry % kLanes, rows);
}

void pad_lanes(std::vector<double>& lanes, size_t count) {
  if (count == 0 || count % kLanes == 0) return;
  double* g = lanes.data() + ((count - 1) / kLanes) * kGroupDoubles;
  const size_t last = (count - 1) % kLanes;
  for (size_t row = 0; row < kGroupRows; ++row) {
    for (size_t lane = last + 1; lane < kLanes; ++lane) g[row * kLanes + lane] = g[row * kLanes + last];
  }
}

const LaneKernels& portable_lane_kernels() { return kPortable; }

const LaneKernels& lane_kernels() {
#ifdef MEDIAL_AVX2_LANES
  static const LaneKernels kAvx2{squared_distances_avx2, closest_avx2, any_closer_avx2, range_test_avx2, "avx2"};
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return kAvx2;
#endif
  return kPortable;
}

}  // namespace medial::detail
