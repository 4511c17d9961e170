// Four (or eight) point-triangle distances at once, bit-identical to
// closest_point_on_triangle().
//
// GCC/Clang vector extensions: the portable build lowers them to SSE2 pairs, the AVX2
// build to 256-bit instructions; the AVX-512 build takes two groups per step in 512-bit
// registers, with intrinsics where GCC's generic code would be slow. Every operation below is the scalar
// function's, in its order (Ericson, Real-Time Collision Detection, 5.1.5); the branches become masks. Lanes
// of regions that are not selected may divide by zero: their values are discarded.
#include "triangle_lanes.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MEDIAL_X86_LANES 1
#include <immintrin.h>
#endif

// GCC warns that a 256-bit vector passed by value changes the ABI without AVX: every
// function that takes or returns a Lane is inlined (MEDIAL_LANES_INLINE), so none crosses
// a call between the two builds.
#pragma GCC diagnostic ignored "-Wpsabi"
// GCC 12's own AVX-512 headers trip -Wmaybe-uninitialized on the undefined upper half of
// _mm512_castpd256_pd512, which the insert then overwrites (a false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace medial::detail {

namespace {

// W lanes: one group (W = kLanes), or two consecutive groups side by side (W = 2 kLanes,
// for 512-bit registers). The groups keep their layout; only the loads differ.
template <size_t W>
struct Lanes;
template <>
struct Lanes<4> {
  typedef double D __attribute__((vector_size(4 * sizeof(double))));
  typedef int64_t M __attribute__((vector_size(4 * sizeof(double))));
};
template <>
struct Lanes<8> {
  typedef double D __attribute__((vector_size(8 * sizeof(double))));
  typedef int64_t M __attribute__((vector_size(8 * sizeof(double))));
};
template <size_t W>
using Lane = typename Lanes<W>::D;
template <size_t W>
using LaneMask = typename Lanes<W>::M;

#define MEDIAL_LANES_INLINE inline __attribute__((always_inline))

// Row `row` of the group at g. (Eight lanes, two groups side by side, have their own
// loads and broadcasts with intrinsics below.)
template <size_t W>
MEDIAL_LANES_INLINE Lane<W> load(const double* g, size_t row);
template <>
MEDIAL_LANES_INLINE Lane<4> load<4>(const double* g, size_t row) {
  Lane<4> v;
  std::memcpy(&v, g + row * kLanes, sizeof v);
  return v;
}

// (Not 0 + x, which would turn -0 into +0.)
template <size_t W>
MEDIAL_LANES_INLINE Lane<W> broadcast(double x);
template <>
MEDIAL_LANES_INLINE Lane<4> broadcast<4>(double x) {
  return Lane<4>{x, x, x, x};
}

template <size_t W>
MEDIAL_LANES_INLINE bool all_lanes(const LaneMask<W> m) {
  int64_t all = m[0];
  for (size_t l = 1; l < W; ++l) all &= m[l];
  return all != 0;
}

template <size_t W>
MEDIAL_LANES_INLINE bool any_lane(const LaneMask<W> m) {
  int64_t any = m[0];
  for (size_t l = 1; l < W; ++l) any |= m[l];
  return any != 0;
}

// Whether some lane of a is below b, or at most b.
template <size_t W>
MEDIAL_LANES_INLINE bool any_below(const Lane<W> a, double b) {
  return any_lane<W>(a < broadcast<W>(b));
}
template <size_t W>
MEDIAL_LANES_INLINE bool any_at_most(const Lane<W> a, double b) {
  return any_lane<W>(a <= broadcast<W>(b));
}

// Where `region` holds and no earlier region did, the closest point is (x, y, z). (No lambda:
// the vector builds must inline every function that takes a Lane.)
template <size_t W>
MEDIAL_LANES_INLINE void pick(const LaneMask<W> region, const Lane<W> x, const Lane<W> y, const Lane<W> z,
                              LaneMask<W>& taken, Lane<W>& qx, Lane<W>& qy, Lane<W>& qz) {
  const LaneMask<W> use = region & ~taken;
  qx = use ? x : qx;
  qy = use ? y : qy;
  qz = use ? z : qz;
  taken |= region;
}

// Squared distances from (px, py, pz) to the W triangles at g.
template <size_t W>
MEDIAL_LANES_INLINE Lane<W> group_squared_distances(const Lane<W> px, const Lane<W> py, const Lane<W> pz,
                                                    const double* g) {
  using L = Lane<W>;
  using Mask = LaneMask<W>;
  const L ax = load<W>(g, 0), ay = load<W>(g, 1), az = load<W>(g, 2);
  const L bx = load<W>(g, 3), by = load<W>(g, 4), bz = load<W>(g, 5);
  const L cx = load<W>(g, 6), cy = load<W>(g, 7), cz = load<W>(g, 8);
  const L abx = bx - ax, aby = by - ay, abz = bz - az;
  const L acx = cx - ax, acy = cy - ay, acz = cz - az;
  const L apx = px - ax, apy = py - ay, apz = pz - az;
  const L d1 = abx * apx + aby * apy + abz * apz;
  const L d2 = acx * apx + acy * apy + acz * apz;
  const L bpx = px - bx, bpy = py - by, bpz = pz - bz;
  const L d3 = abx * bpx + aby * bpy + abz * bpz;
  const L d4 = acx * bpx + acy * bpy + acz * bpz;
  const L cpx = px - cx, cpy = py - cy, cpz = pz - cz;
  const L d5 = abx * cpx + aby * cpy + abz * cpz;
  const L d6 = acx * cpx + acy * cpy + acz * cpz;
  const L vc = d1 * d4 - d3 * d2;
  const L vb = d5 * d2 - d1 * d6;
  const L va = d3 * d6 - d5 * d4;
  const L zero = broadcast<W>(0.0);

  // The scalar function's tests, in its order: the first that holds picks the region.
  const Mask vertex_a = (d1 <= zero) & (d2 <= zero);
  const Mask vertex_b = (d3 >= zero) & (d4 <= d3);
  const Mask edge_ab = (vc <= zero) & (d1 >= zero) & (d3 <= zero);
  const Mask vertex_c = (d6 >= zero) & (d5 <= d6);
  const Mask edge_ca = (vb <= zero) & (d2 >= zero) & (d6 <= zero);
  const Mask edge_bc = (va <= zero) & ((d4 - d3) >= zero) & ((d5 - d6) >= zero);

  // Face region first, then each earlier region overrides where it holds and no region
  // before it did.
  const L denom = broadcast<W>(1.0) / (va + vb + vc);
  const L v = vb * denom;
  const L w = vc * denom;
  L qx = ax + abx * v + acx * w;
  L qy = ay + aby * v + acy * w;
  L qz = az + abz * v + acz * w;
  Mask taken = vertex_a;
  qx = vertex_a ? ax : qx;
  qy = vertex_a ? ay : qy;
  qz = vertex_a ? az : qz;
  pick<W>(vertex_b, bx, by, bz, taken, qx, qy, qz);
  const L t_ab = d1 / (d1 - d3);
  pick<W>(edge_ab, ax + abx * t_ab, ay + aby * t_ab, az + abz * t_ab, taken, qx, qy, qz);
  pick<W>(vertex_c, cx, cy, cz, taken, qx, qy, qz);
  const L t_ca = d2 / (d2 - d6);
  pick<W>(edge_ca, ax + acx * t_ca, ay + acy * t_ca, az + acz * t_ca, taken, qx, qy, qz);
  const L t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6));
  pick<W>(edge_bc, bx + t_bc * (cx - bx), by + t_bc * (cy - by), bz + t_bc * (cz - bz), taken, qx, qy, qz);

  const L ex = qx - px, ey = qy - py, ez = qz - pz;
  return ex * ex + ey * ey + ez * ez;
}

// Whether every one of the W triangles at g is certainly farther from p than `bound`.
template <size_t W>
MEDIAL_LANES_INLINE bool group_beyond(const Lane<W> px, const Lane<W> py, const Lane<W> pz, const double* g,
                                      double bound) {
  using L = Lane<W>;
  const L b = broadcast<W>(bound);
  const L plane = load<W>(g, 9) * px + load<W>(g, 10) * py + load<W>(g, 11) * pz - load<W>(g, 12);
  const L sx = px - load<W>(g, 13), sy = py - load<W>(g, 14), sz = pz - load<W>(g, 15);
  const L reach = b + load<W>(g, 16);
  return all_lanes<W>((sx * sx + sy * sy + sz * sz > reach * reach) | (plane > b) | (-plane > b));
}

template <size_t W>
MEDIAL_LANES_INLINE Lane<W> lane_max(const Lane<W> a, const Lane<W> b) {
  return a < b ? b : a;  // std::max(a, b)
}

template <size_t W>
MEDIAL_LANES_INLINE Lane<W> lane_sqrt(const Lane<W> x) {
  Lane<W> r;
  for (size_t l = 0; l < W; ++l) r[l] = std::sqrt(x[l]);  // vsqrtpd: correctly rounded
  return r;
}

#ifdef MEDIAL_X86_LANES
// Eight lanes, with AVX-512 intrinsics: GCC lowers the generic code's 512-bit comparisons
// and selects through vector masks, five times slower than AVX2 (measured). The same
// operations in the same order as the generic code, with the comparisons' masks in mask
// registers; comparisons are ordered and quiet, as C's (NaN compares false).
#define MEDIAL_AVX512_INLINE inline __attribute__((always_inline, target("avx512f")))
// The two entry points below are inlined by the kernels' flatten attribute, not forced:
// GCC refuses to force an AVX-512 function into the generic steps that call it.
#define MEDIAL_AVX512_ENTRY inline __attribute__((target("avx512f")))

MEDIAL_AVX512_INLINE __m512d wide_row(const double* g, size_t row) {
  return _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(g + row * kLanes)),
                            _mm256_loadu_pd(g + kGroupDoubles + row * kLanes), 1);
}
MEDIAL_AVX512_INLINE __m512d wide_dot(__m512d ax, __m512d ay, __m512d az, __m512d bx, __m512d by,
                                      __m512d bz) {
  return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(ax, bx), _mm512_mul_pd(ay, by)), _mm512_mul_pd(az, bz));
}
MEDIAL_AVX512_INLINE __mmask8 wide_le(__m512d a, __m512d b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
MEDIAL_AVX512_INLINE __mmask8 wide_ge(__m512d a, __m512d b) { return _mm512_cmp_pd_mask(a, b, _CMP_GE_OQ); }
MEDIAL_AVX512_INLINE __mmask8 wide_gt(__m512d a, __m512d b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
// a < b ? b : a, as lane_max.
MEDIAL_AVX512_INLINE __m512d wide_max(__m512d a, __m512d b) {
  return _mm512_mask_blend_pd(_mm512_cmp_pd_mask(a, b, _CMP_LT_OQ), a, b);
}
MEDIAL_AVX512_INLINE void wide_pick(__mmask8 region, __m512d x, __m512d y, __m512d z, __mmask8& taken,
                                    __m512d& qx, __m512d& qy, __m512d& qz) {
  const auto use = static_cast<__mmask8>(region & ~taken);
  qx = _mm512_mask_blend_pd(use, qx, x);
  qy = _mm512_mask_blend_pd(use, qy, y);
  qz = _mm512_mask_blend_pd(use, qz, z);
  taken = static_cast<__mmask8>(taken | region);
}

template <>
MEDIAL_AVX512_ENTRY Lane<8> broadcast<8>(double x) {
  return _mm512_set1_pd(x);
}

template <>
MEDIAL_AVX512_ENTRY bool any_below<8>(const Lane<8> a, double b) {
  return _mm512_cmp_pd_mask(a, _mm512_set1_pd(b), _CMP_LT_OQ) != 0;
}
template <>
MEDIAL_AVX512_ENTRY bool any_at_most<8>(const Lane<8> a, double b) {
  return _mm512_cmp_pd_mask(a, _mm512_set1_pd(b), _CMP_LE_OQ) != 0;
}

template <>
MEDIAL_AVX512_ENTRY Lane<8> group_squared_distances<8>(const Lane<8> px, const Lane<8> py, const Lane<8> pz,
                                                       const double* g) {
  const __m512d ax = wide_row(g, 0), ay = wide_row(g, 1), az = wide_row(g, 2);
  const __m512d bx = wide_row(g, 3), by = wide_row(g, 4), bz = wide_row(g, 5);
  const __m512d cx = wide_row(g, 6), cy = wide_row(g, 7), cz = wide_row(g, 8);
  const __m512d abx = _mm512_sub_pd(bx, ax), aby = _mm512_sub_pd(by, ay), abz = _mm512_sub_pd(bz, az);
  const __m512d acx = _mm512_sub_pd(cx, ax), acy = _mm512_sub_pd(cy, ay), acz = _mm512_sub_pd(cz, az);
  const __m512d apx = _mm512_sub_pd(px, ax), apy = _mm512_sub_pd(py, ay), apz = _mm512_sub_pd(pz, az);
  const __m512d d1 = wide_dot(abx, aby, abz, apx, apy, apz);
  const __m512d d2 = wide_dot(acx, acy, acz, apx, apy, apz);
  const __m512d bpx = _mm512_sub_pd(px, bx), bpy = _mm512_sub_pd(py, by), bpz = _mm512_sub_pd(pz, bz);
  const __m512d d3 = wide_dot(abx, aby, abz, bpx, bpy, bpz);
  const __m512d d4 = wide_dot(acx, acy, acz, bpx, bpy, bpz);
  const __m512d cpx = _mm512_sub_pd(px, cx), cpy = _mm512_sub_pd(py, cy), cpz = _mm512_sub_pd(pz, cz);
  const __m512d d5 = wide_dot(abx, aby, abz, cpx, cpy, cpz);
  const __m512d d6 = wide_dot(acx, acy, acz, cpx, cpy, cpz);
  const __m512d vc = _mm512_sub_pd(_mm512_mul_pd(d1, d4), _mm512_mul_pd(d3, d2));
  const __m512d vb = _mm512_sub_pd(_mm512_mul_pd(d5, d2), _mm512_mul_pd(d1, d6));
  const __m512d va = _mm512_sub_pd(_mm512_mul_pd(d3, d6), _mm512_mul_pd(d5, d4));
  const __m512d zero = _mm512_setzero_pd();
  const __m512d d43 = _mm512_sub_pd(d4, d3), d56 = _mm512_sub_pd(d5, d6);

  const auto vertex_a = static_cast<__mmask8>(wide_le(d1, zero) & wide_le(d2, zero));
  const auto vertex_b = static_cast<__mmask8>(wide_ge(d3, zero) & wide_le(d4, d3));
  const auto edge_ab = static_cast<__mmask8>(wide_le(vc, zero) & wide_ge(d1, zero) & wide_le(d3, zero));
  const auto vertex_c = static_cast<__mmask8>(wide_ge(d6, zero) & wide_le(d5, d6));
  const auto edge_ca = static_cast<__mmask8>(wide_le(vb, zero) & wide_ge(d2, zero) & wide_le(d6, zero));
  const auto edge_bc = static_cast<__mmask8>(wide_le(va, zero) & wide_ge(d43, zero) & wide_ge(d56, zero));

  const __m512d denom = _mm512_div_pd(_mm512_set1_pd(1.0), _mm512_add_pd(_mm512_add_pd(va, vb), vc));
  const __m512d v = _mm512_mul_pd(vb, denom);
  const __m512d w = _mm512_mul_pd(vc, denom);
  __m512d qx = _mm512_add_pd(_mm512_add_pd(ax, _mm512_mul_pd(abx, v)), _mm512_mul_pd(acx, w));
  __m512d qy = _mm512_add_pd(_mm512_add_pd(ay, _mm512_mul_pd(aby, v)), _mm512_mul_pd(acy, w));
  __m512d qz = _mm512_add_pd(_mm512_add_pd(az, _mm512_mul_pd(abz, v)), _mm512_mul_pd(acz, w));
  __mmask8 taken = vertex_a;
  qx = _mm512_mask_blend_pd(vertex_a, qx, ax);
  qy = _mm512_mask_blend_pd(vertex_a, qy, ay);
  qz = _mm512_mask_blend_pd(vertex_a, qz, az);
  wide_pick(vertex_b, bx, by, bz, taken, qx, qy, qz);
  const __m512d t_ab = _mm512_div_pd(d1, _mm512_sub_pd(d1, d3));
  wide_pick(edge_ab, _mm512_add_pd(ax, _mm512_mul_pd(abx, t_ab)), _mm512_add_pd(ay, _mm512_mul_pd(aby, t_ab)),
            _mm512_add_pd(az, _mm512_mul_pd(abz, t_ab)), taken, qx, qy, qz);
  wide_pick(vertex_c, cx, cy, cz, taken, qx, qy, qz);
  const __m512d t_ca = _mm512_div_pd(d2, _mm512_sub_pd(d2, d6));
  wide_pick(edge_ca, _mm512_add_pd(ax, _mm512_mul_pd(acx, t_ca)), _mm512_add_pd(ay, _mm512_mul_pd(acy, t_ca)),
            _mm512_add_pd(az, _mm512_mul_pd(acz, t_ca)), taken, qx, qy, qz);
  const __m512d t_bc = _mm512_div_pd(d43, _mm512_add_pd(d43, d56));
  wide_pick(edge_bc, _mm512_add_pd(bx, _mm512_mul_pd(t_bc, _mm512_sub_pd(cx, bx))),
            _mm512_add_pd(by, _mm512_mul_pd(t_bc, _mm512_sub_pd(cy, by))),
            _mm512_add_pd(bz, _mm512_mul_pd(t_bc, _mm512_sub_pd(cz, bz))), taken, qx, qy, qz);

  const __m512d ex = _mm512_sub_pd(qx, px), ey = _mm512_sub_pd(qy, py), ez = _mm512_sub_pd(qz, pz);
  return wide_dot(ex, ey, ez, ex, ey, ez);
}

template <>
MEDIAL_AVX512_ENTRY bool group_beyond<8>(const Lane<8> px, const Lane<8> py, const Lane<8> pz,
                                         const double* g, double bound) {
  const __m512d b = _mm512_set1_pd(bound);
  const __m512d plane =
      _mm512_sub_pd(wide_dot(wide_row(g, 9), wide_row(g, 10), wide_row(g, 11), px, py, pz), wide_row(g, 12));
  const __m512d sx = _mm512_sub_pd(px, wide_row(g, 13)), sy = _mm512_sub_pd(py, wide_row(g, 14)),
                sz = _mm512_sub_pd(pz, wide_row(g, 15));
  const __m512d reach = _mm512_add_pd(b, wide_row(g, 16));
  const __m512d minus_plane =
      _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(plane), _mm512_set1_epi64(INT64_MIN)));
  const auto far =
      static_cast<__mmask8>(wide_gt(wide_dot(sx, sy, sz, sx, sy, sz), _mm512_mul_pd(reach, reach)) |
                            wide_gt(plane, b) | wide_gt(minus_plane, b));
  return far == 0xFF;
}
#endif

// The bodies below step W lanes at a time: W = 8 takes two groups per step, and the last
// group of an odd count alone (the steps are templates, not lambdas: a lambda would not
// inherit the kernel's target and stay out of line in portable code).

template <size_t V>
MEDIAL_LANES_INLINE void squared_distances_step(const Vec3& p, const double* group, double* out) {
  const Lane<V> d2 =
      group_squared_distances<V>(broadcast<V>(p.x), broadcast<V>(p.y), broadcast<V>(p.z), group);
  std::memcpy(out, &d2, sizeof d2);
}

template <size_t W>
MEDIAL_LANES_INLINE void squared_distances_body(const Vec3& p, const double* lanes, size_t group_count,
                                                double* out) {
  constexpr size_t per = W / kLanes;
  size_t g = 0;
  for (; g + per <= group_count; g += per)
    squared_distances_step<W>(p, lanes + g * kGroupDoubles, out + g * kLanes);
  if (g < group_count) squared_distances_step<kLanes>(p, lanes + g * kGroupDoubles, out + g * kLanes);
}

// The scalar test was: d2 <= radius2, d = sqrt(d2), and for the witness far2 = the largest
// squared_norm(v - s) over the corners, near = max(0, d - margin), near^2 - witness_d2 <=
// (2 reach) (sqrt(far2) + margin): the same operations in the same order, lane by lane.
template <size_t V>
MEDIAL_LANES_INLINE void range_test_step(const Vec3& c, const RangeTest& test, const double* group,
                                         double* out_d, int64_t* out_pass) {
  using L = Lane<V>;
  const L d2 = group_squared_distances<V>(broadcast<V>(c.x), broadcast<V>(c.y), broadcast<V>(c.z), group);
  const L d = lane_sqrt<V>(d2);
  LaneMask<V> pass = d2 <= broadcast<V>(test.radius2);
  if (test.witness) {
    const L zero = broadcast<V>(0.0);
    L far2 = zero;
    for (size_t corner = 0; corner < 3; ++corner) {
      const L dx = load<V>(group, 3 * corner) - broadcast<V>(test.s.x);
      const L dy = load<V>(group, 3 * corner + 1) - broadcast<V>(test.s.y);
      const L dz = load<V>(group, 3 * corner + 2) - broadcast<V>(test.s.z);
      far2 = lane_max<V>(far2, dx * dx + dy * dy + dz * dz);
    }
    const L margin = broadcast<V>(test.margin);
    const L near = lane_max<V>(zero, d - margin);
    pass &= near * near - broadcast<V>(test.witness_d2) <=
            broadcast<V>(2.0 * test.reach) * (lane_sqrt<V>(far2) + margin);
  }
  std::memcpy(out_d, &d, sizeof d);
  std::memcpy(out_pass, &pass, sizeof pass);
}

#ifdef MEDIAL_X86_LANES
template <>
MEDIAL_AVX512_ENTRY void range_test_step<8>(const Vec3& c, const RangeTest& test, const double* group,
                                            double* out_d, int64_t* out_pass) {
  const __m512d d2 =
      group_squared_distances<8>(_mm512_set1_pd(c.x), _mm512_set1_pd(c.y), _mm512_set1_pd(c.z), group);
  const __m512d d = _mm512_sqrt_pd(d2);
  __mmask8 pass = wide_le(d2, _mm512_set1_pd(test.radius2));
  if (test.witness) {
    const __m512d zero = _mm512_setzero_pd();
    __m512d far2 = zero;
    for (size_t corner = 0; corner < 3; ++corner) {
      const __m512d dx = _mm512_sub_pd(wide_row(group, 3 * corner), _mm512_set1_pd(test.s.x));
      const __m512d dy = _mm512_sub_pd(wide_row(group, 3 * corner + 1), _mm512_set1_pd(test.s.y));
      const __m512d dz = _mm512_sub_pd(wide_row(group, 3 * corner + 2), _mm512_set1_pd(test.s.z));
      far2 = wide_max(far2, wide_dot(dx, dy, dz, dx, dy, dz));
    }
    const __m512d margin = _mm512_set1_pd(test.margin);
    const __m512d near = wide_max(zero, _mm512_sub_pd(d, margin));
    pass = static_cast<__mmask8>(
        pass & wide_le(_mm512_sub_pd(_mm512_mul_pd(near, near), _mm512_set1_pd(test.witness_d2)),
                       _mm512_mul_pd(_mm512_set1_pd(2.0 * test.reach),
                                     _mm512_add_pd(_mm512_sqrt_pd(far2), margin))));
  }
  _mm512_storeu_pd(out_d, d);
  _mm512_storeu_si512(out_pass, _mm512_maskz_set1_epi64(pass, -1));
}
#endif

template <size_t W>
MEDIAL_LANES_INLINE void range_test_body(const Vec3& c, const RangeTest& test, const double* lanes,
                                         size_t group_count, double* out_d, int64_t* out_pass) {
  constexpr size_t per = W / kLanes;
  size_t g = 0;
  for (; g + per <= group_count; g += per) {
    range_test_step<W>(c, test, lanes + g * kGroupDoubles, out_d + g * kLanes, out_pass + g * kLanes);
  }
  if (g < group_count) {
    range_test_step<kLanes>(c, test, lanes + g * kGroupDoubles, out_d + g * kLanes, out_pass + g * kLanes);
  }
}

// The entries [k, k + V) of the set at group g, into the lexicographic minimum.
template <size_t V>
MEDIAL_LANES_INLINE void closest_step(const Vec3& p, const CandidateSet& set, size_t k, double margin,
                                      double& best_d2, int32_t& best_t, double& best_d) {
  const Lane<V> px = broadcast<V>(p.x), py = broadcast<V>(p.y), pz = broadcast<V>(p.z);
  const double* g = set.lanes.data() + (k / kLanes) * kGroupDoubles;
  if (group_beyond<V>(px, py, pz, g, best_d + margin)) return;
  const Lane<V> d2 = group_squared_distances<V>(px, py, pz, g);
  // Only a lane at most the best can improve it (ties go to the lower index).
  if (V > kLanes && !any_at_most<V>(d2, best_d2)) return;
  const size_t m = std::min(V, set.triangles.size() - k);
  for (size_t l = 0; l < m; ++l) {
    const int32_t t = set.triangles[k + l];
    if (improves(d2[l], t, best_d2, best_t)) {
      best_d2 = d2[l];
      best_t = t;
      best_d = std::sqrt(best_d2);
    }
  }
}

// W = 8 takes two groups at once where both are before the stop. The stop and the skips are
// exact bounds (no entry past the stop can beat or tie the best; a skipped group holds no
// entry within the bound), so testing a group they would have passed over changes no
// result: every width returns the same minimum.
template <size_t W>
MEDIAL_LANES_INLINE void closest_body(const Vec3& p, const CandidateSet& set, double offset, double margin,
                                      double& best_d2, int32_t& best_t) {
  const size_t n = set.triangles.size();
  double best_d = std::sqrt(best_d2);
  for (size_t k = 0; k < n;) {
    // d(p, f) >= d(c, f) - |p - c| (offset = |p - c| + rounding margin), and the group's
    // first entry is its nearest to c.
    if (set.distances[k] - offset > best_d) break;
    if (W > kLanes && k + kLanes < n && !(set.distances[k + kLanes] - offset > best_d)) {
      closest_step<W>(p, set, k, margin, best_d2, best_t, best_d);
      k += W;
    } else {
      closest_step<kLanes>(p, set, k, margin, best_d2, best_t, best_d);
      k += kLanes;
    }
  }
}

// Whether an entry of [k, k + V) is strictly closer to p than radius.
template <size_t V>
MEDIAL_LANES_INLINE bool any_closer_step(const Vec3& p, const CandidateSet& set, size_t k, double margin,
                                         double radius, double radius2) {
  const Lane<V> px = broadcast<V>(p.x), py = broadcast<V>(p.y), pz = broadcast<V>(p.z);
  const double* g = set.lanes.data() + (k / kLanes) * kGroupDoubles;
  if (group_beyond<V>(px, py, pz, g, radius + margin)) return false;
  // Padding lanes copy a real entry: they change no verdict.
  return any_below<V>(group_squared_distances<V>(px, py, pz, g), radius2);
}

template <size_t W>
MEDIAL_LANES_INLINE bool any_closer_body(const Vec3& p, const CandidateSet& set, double offset, double margin,
                                         double radius, double radius2) {
  const size_t n = set.triangles.size();
  for (size_t k = 0; k < n;) {
    if (set.distances[k] - offset > radius) break;
    if (W > kLanes && k + kLanes < n && !(set.distances[k + kLanes] - offset > radius)) {
      if (any_closer_step<W>(p, set, k, margin, radius, radius2)) return true;
      k += W;
    } else {
      if (any_closer_step<kLanes>(p, set, k, margin, radius, radius2)) return true;
      k += kLanes;
    }
  }
  return false;
}

void squared_distances_portable(const Vec3& p, const double* lanes, size_t group_count, double* out) {
  squared_distances_body<4>(p, lanes, group_count, out);
}
void closest_portable(const Vec3& p, const CandidateSet& set, double offset, double margin, double& best_d2,
                      int32_t& best_t) {
  closest_body<4>(p, set, offset, margin, best_d2, best_t);
}
bool any_closer_portable(const Vec3& p, const CandidateSet& set, double offset, double margin, double radius,
                         double radius2) {
  return any_closer_body<4>(p, set, offset, margin, radius, radius2);
}

void range_test_portable(const Vec3& c, const RangeTest& test, const double* lanes, size_t group_count,
                         double* out_d, int64_t* out_pass) {
  range_test_body<4>(c, test, lanes, group_count, out_d, out_pass);
}

#ifdef MEDIAL_X86_LANES
// "avx2" alone: with "fma" the compiler could fuse multiply-adds and round differently
// (the library is also built with -ffp-contract=off, which forbids it anyway).
__attribute__((target("avx2"))) void squared_distances_avx2(const Vec3& p, const double* lanes,
                                                            size_t group_count, double* out) {
  squared_distances_body<4>(p, lanes, group_count, out);
}
__attribute__((target("avx2"))) void closest_avx2(const Vec3& p, const CandidateSet& set, double offset,
                                                  double margin, double& best_d2, int32_t& best_t) {
  closest_body<4>(p, set, offset, margin, best_d2, best_t);
}
__attribute__((target("avx2"))) bool any_closer_avx2(const Vec3& p, const CandidateSet& set, double offset,
                                                     double margin, double radius, double radius2) {
  return any_closer_body<4>(p, set, offset, margin, radius, radius2);
}
__attribute__((target("avx2"))) void range_test_avx2(const Vec3& c, const RangeTest& test,
                                                     const double* lanes, size_t group_count, double* out_d,
                                                     int64_t* out_pass) {
  range_test_body<4>(c, test, lanes, group_count, out_d, out_pass);
}
// Eight lanes in 512-bit registers: two groups per step.
__attribute__((target("avx512f"), flatten)) void squared_distances_avx512(const Vec3& p, const double* lanes,
                                                                          size_t group_count, double* out) {
  squared_distances_body<8>(p, lanes, group_count, out);
}
__attribute__((target("avx512f"), flatten)) void closest_avx512(const Vec3& p, const CandidateSet& set,
                                                                double offset, double margin, double& best_d2,
                                                                int32_t& best_t) {
  closest_body<8>(p, set, offset, margin, best_d2, best_t);
}
__attribute__((target("avx512f"), flatten)) bool any_closer_avx512(const Vec3& p, const CandidateSet& set,
                                                                   double offset, double margin,
                                                                   double radius, double radius2) {
  return any_closer_body<8>(p, set, offset, margin, radius, radius2);
}
__attribute__((target("avx512f"), flatten)) void range_test_avx512(const Vec3& c, const RangeTest& test,
                                                                   const double* lanes, size_t group_count,
                                                                   double* out_d, int64_t* out_pass) {
  range_test_body<8>(c, test, lanes, group_count, out_d, out_pass);
}
#endif

const LaneKernels kPortable{squared_distances_portable, closest_portable, any_closer_portable,
                            range_test_portable, "portable"};
#ifdef MEDIAL_X86_LANES
const LaneKernels kAvx2{squared_distances_avx2, closest_avx2, any_closer_avx2, range_test_avx2, "avx2"};
const LaneKernels kAvx512{squared_distances_avx512, closest_avx512, any_closer_avx512, range_test_avx512,
                          "avx512"};
#endif

}  // namespace

TriangleRows triangle_rows(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n) {
  const Vec3 centre = (a + b + c) / 3.0;
  const double radius = std::max({distance(a, centre), distance(b, centre), distance(c, centre)});
  return {a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z,  // rows 0-8: the corners
          n.x, n.y, n.z, dot(n, a),                     // 9-12: the plane
          centre.x, centre.y, centre.z, radius};        // 13-16: the bounding sphere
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

std::vector<const LaneKernels*> supported_lane_kernels() {
  std::vector<const LaneKernels*> kernels{&kPortable};
#ifdef MEDIAL_X86_LANES
  if (__builtin_cpu_supports("avx2")) kernels.push_back(&kAvx2);
  if (__builtin_cpu_supports("avx512f")) kernels.push_back(&kAvx512);
#endif
  return kernels;
}

const LaneKernels& lane_kernels() {
  static const LaneKernels& chosen = []() -> const LaneKernels& {
    const std::vector<const LaneKernels*> supported = supported_lane_kernels();
    // MEDIAL_LANES names a build to use instead of the fastest (to compare them on a CPU
    // where 512-bit registers run at half rate); one this CPU lacks is ignored.
    if (const char* name = std::getenv("MEDIAL_LANES"); name != nullptr) {
      for (const LaneKernels* k : supported) {
        if (std::strcmp(k->name, name) == 0) return *k;
      }
    }
    return *supported.back();
  }();
  return chosen;
}

}  // namespace medial::detail
