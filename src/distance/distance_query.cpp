// DistanceQuery: exact double arithmetic over our own BVH (triangle_bvh.h) and candidate
// lists; Embree's float BVH serves only the ray-parity tests of inside().
//
// Facts this file relies on (docs/distance.md; docs/decisions/distance-backend.md):
// - Every closest point is the lexicographic (d^2, triangle) minimum over all triangles,
//   and every emptiness verdict that of an exhaustive test: bounds prune only with
//   `cull_margin` added, so a triangle that could tie is always tested.
// - The lanes' squared distances are the scalar closest_point_on_triangle's, bit for bit,
//   so the BVH, a list and a brute force give the same bytes.
#include "medial/distance/distance_query.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <mutex>  // also std::call_once
#include <string>
#include <thread>
#include <unordered_map>

#include "medial/errors.h"
#include "triangle_bvh.h"
#include "triangle_lanes.h"
#include "util/uninitialized_allocator.h"

namespace medial {

TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                        const Vec3& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5, with the Voronoi region recorded.
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const Vec3 ap = p - a;
  const double d1 = dot(ab, ap);
  const double d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, Feature::Vertex, 0};

  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp);
  const double d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, Feature::Vertex, 1};

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return {a + v * ab, Feature::Edge, 0};  // edge (a, b)
  }

  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp);
  const double d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, Feature::Vertex, 2};

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return {a + w * ac, Feature::Edge, 2};  // edge (c, a)
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), Feature::Edge, 1};  // edge (b, c)
  }

  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom;
  const double w = vc * denom;
  return {a + ab * v + ac * w, Feature::Face, -1};
}

struct DistanceQuery::Impl {
  TriangleMesh mesh;
  BoundingBox box;
  std::vector<Vec3> face_normal;      // unit outward normal per triangle
  std::vector<Vec3> plane_normal;     // face_normal where accurate enough for the plane bound, else 0
  std::vector<int32_t> neighbor;      // 3 per triangle: the triangle across edge (i, i+1)
  std::vector<Vec3> vertex_normal;    // angle-weighted pseudo-normal per vertex (unit)
  // The exact BVH: closest points, emptiness tests and candidate lists that no list
  // answers (triangle_bvh.h). Its leaves hold every triangle's column of lanes (corners,
  // plane, bounding sphere), which the lists copy. Embree's scene serves the parity rays.
  detail::TriangleBvh exact_bvh;
  double cull_margin = 0.0;           // model units added to every bound that prunes
  double mean_area = 0.0;
  // Embree's scene for the parity rays, built by the first one: most runs never ask (the
  // face normal or the pseudo-normal decides), and on a mesh of a million triangles the
  // build costs about as much as the exact BVH's.
  mutable std::once_flag parity_once;
  mutable RTCDevice device = nullptr;
  mutable RTCScene scene = nullptr;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  const Vec3& corner(int32_t t, int i) const {
    return mesh.vertices[static_cast<size_t>(mesh.triangles[static_cast<size_t>(t)][i])];
  }

  // Exact closest point of triangle t to p.
  TrianglePoint closest_on(int32_t t, const Vec3& p) const {
    return closest_point_on_triangle(p, corner(t, 0), corner(t, 1), corner(t, 2));
  }

  // Fills `feature_vertices` and `inside` of a closest point found for p.
  void finish(const Vec3& p, const TrianglePoint& tp, ClosestPoint& cp) const;

  // Construction, in this order (DistanceQuery's constructor): the per-triangle tables,
  // the adjacency (which needs the face normals), the cull margin, the BVH.
  void build_face_tables();
  void build_adjacency();
  void set_cull_margin();
  void build_bvh();
  bool parity_inside(const Vec3& p) const;
  // The parity scene, built on first use. The build runs isolated: a TBB worker waiting
  // for its tasks must not pick up an outer task that asks for the scene again (a second
  // call_once on one thread would deadlock).
  RTCScene parity_scene() const {
    std::call_once(parity_once, [this] { tbb::this_task_arena::isolate([this] { build_parity_scene(); }); });
    return scene;
  }
  void build_parity_scene() const;
};

namespace {

// A reported triangle as one integer, (distance bits << 32) | triangle: for distances >= 0
// (square roots, never -0 or NaN) the bits of a double order as the double does, so the
// integers sort as the (distance, triangle) pairs they encode, with one comparison instead
// of the pair's two: every candidate list is sorted, so this comparison is hot.
__extension__ typedef unsigned __int128 RangeKey;
inline RangeKey range_key(double distance, int32_t triangle) {
  uint64_t bits;
  std::memcpy(&bits, &distance, sizeof bits);
  return (static_cast<RangeKey>(bits) << 32) | static_cast<uint32_t>(triangle);
}
inline double key_distance(RangeKey key) {
  const auto bits = static_cast<uint64_t>(key >> 32);
  double distance;
  std::memcpy(&distance, &bits, sizeof distance);
  return distance;
}
inline int32_t key_triangle(RangeKey key) { return static_cast<int32_t>(static_cast<uint32_t>(key)); }

// Scratch of the range queries, one per thread (a single thread_local: each costs a TLS
// lookup in a shared library).
struct RangeScratch {
  std::vector<RangeKey> found;
  std::vector<RangeKey> sorted;
  std::vector<uint32_t> bucket_of;
  std::vector<uint32_t> begin;
  std::vector<uint32_t> next;
};

// Sorts a range query's keys ascending, as std::sort would (equal keys are equal values):
// a counting sort into n buckets of equal width over [lo, hi], the keys' distance range,
// then each bucket sorted on its own. A list's distances spread over a few rho, about one
// key a bucket, so this is linear where introsort's branchy n log n took 10 % of venus's run.
// A bucket is a range of distances and the bucket of a distance never decreases as it grows,
// so no key need leave its bucket.
void sort_range_keys(RangeScratch& scratch, double lo, double hi) {
  std::vector<RangeKey>& keys = scratch.found;
  const size_t n = keys.size();
  if (n < 32 || !(hi > lo)) {
    std::sort(keys.begin(), keys.end());
    return;
  }
  std::vector<RangeKey>& sorted = scratch.sorted;
  std::vector<uint32_t>& bucket_of = scratch.bucket_of;
  std::vector<uint32_t>& begin = scratch.begin;
  const double scale = static_cast<double>(n) / (hi - lo);
  bucket_of.resize(n);
  begin.assign(n + 1, 0);
  for (size_t k = 0; k < n; ++k) {
    // (d - lo) * scale rounds monotonically in d; the cast truncates; hi itself is clamped.
    const auto b = std::min(static_cast<size_t>((key_distance(keys[k]) - lo) * scale), n - 1);
    bucket_of[k] = static_cast<uint32_t>(b);
    ++begin[b + 1];
  }
  for (size_t b = 0; b < n; ++b) begin[b + 1] += begin[b];
  sorted.resize(n);
  std::vector<uint32_t>& next = scratch.next;
  next.assign(begin.begin(), begin.end() - 1);
  for (size_t k = 0; k < n; ++k) sorted[next[bucket_of[k]]++] = keys[k];
  for (size_t b = 0; b < n; ++b) {
    const size_t first = begin[b];
    const size_t last = begin[b + 1];
    if (last - first <= 16) {
      for (size_t i = first + 1; i < last; ++i) {
        const RangeKey v = sorted[i];
        size_t j = i;
        for (; j > first && sorted[j - 1] > v; --j) sorted[j] = sorted[j - 1];
        sorted[j] = v;
      }
    } else {
      std::sort(sorted.begin() + static_cast<std::ptrdiff_t>(first),
                sorted.begin() + static_cast<std::ptrdiff_t>(last));
    }
  }
  keys.swap(sorted);
}

// One candidates() range query: the test every reported triangle must pass
// (detail::RangeTest: the radius, then the witness: triangle T at distance d from c may
// hold B(q) for some |q - c| <= delta only if, with s = B(c), |c - y|^2 - |c - s|^2 <=
// 2 u.(y - s) <= 2 delta |y - s| <= 2 delta max_vertex |v - s|, since B(q) = y needs
// |q - y| <= |q - s|, with q = c + u), and at most how many may pass.
struct RangeSearch {
  RangeSearch(const DistanceQuery::Impl* search_impl, const Vec3& centre, size_t max)
      : impl(search_impl), c(centre), max_count(max) {}
  const DistanceQuery::Impl* impl;
  Vec3 c;
  size_t max_count;
  // The radius (squared, with the rounding margin) and, for candidates(c, c_foot, reach),
  // the witness test: s = B(c), witness_d2 = (D(c) + margin)^2, reach = delta + margin.
  detail::RangeTest test;
};

// The range test of candidates(c, c_foot, reach, ...): the ball (c, D(c) + 2 reach) padded
// by the rounding margin, and the witness test with s = B(c).
detail::RangeTest witness_range_test(const DistanceQuery::Impl& m, const ClosestPoint& c_foot, double reach) {
  const double margin = m.cull_margin;
  detail::RangeTest test;
  test.witness = true;
  test.s = c_foot.point;
  test.witness_d2 = (c_foot.distance + margin) * (c_foot.distance + margin);
  test.reach = reach + margin;
  test.margin = margin;
  const double padded = c_foot.distance + 2.0 * reach + margin;
  test.radius2 = padded * padded;
  return test;
}

// Ray parity: every hit is recorded and rejected so that traversal goes on.
struct ParityContext {
  RTCIntersectContext context;  // first member: Embree hands us a pointer to it
  std::vector<float>* t;        // every hit distance
};

void parity_filter(const RTCFilterFunctionNArguments* args) {
  auto* ctx = reinterpret_cast<ParityContext*>(args->context);
  ctx->t->push_back(RTCRayN_tfar(args->ray, args->N, 0));
  args->valid[0] = 0;
}

}  // namespace

void DistanceQuery::Impl::finish(const Vec3& p, const TrianglePoint& tp, ClosestPoint& cp) const {
  const auto& tri = mesh.triangles[static_cast<size_t>(cp.triangle)];
  cp.feature = tp.feature;
  if (tp.feature == Feature::Vertex) {
    cp.feature_vertices = {tri[tp.local], -1};
  } else if (tp.feature == Feature::Edge) {
    const int32_t u = tri[tp.local];
    const int32_t v = tri[(tp.local + 1) % 3];
    cp.feature_vertices = {std::min(u, v), std::max(u, v)};
  } else {
    cp.feature_vertices = {-1, -1};
  }
  if (cp.distance == 0.0) {
    cp.inside = false;
  } else if (tp.feature == Feature::Face) {
    // Foot point interior to a face: p lies on the face's normal line, and the face
    // normal's side is exact for a closed manifold mesh.
    cp.inside = dot(p - cp.point, face_normal[static_cast<size_t>(cp.triangle)]) < 0.0;
  } else {
    // Edge and vertex foot points: the angle-weighted pseudo-normal decides (Baerentzen
    // and Aanaes 2005: exact for a closed manifold mesh). Where the decision is close to
    // a tie, as where one-rings fold on scanned meshes (0.004-0.08 % of points there),
    // ray parity decides instead.
    Vec3 n;
    if (tp.feature == Feature::Edge) {
      const size_t t = static_cast<size_t>(cp.triangle);
      n = face_normal[t] + face_normal[static_cast<size_t>(neighbor[3 * t + static_cast<size_t>(tp.local)])];
    } else {
      n = vertex_normal[static_cast<size_t>(cp.feature_vertices[0])];
    }
    const Vec3 v = p - cp.point;
    const double s = dot(v, n);
    if (std::abs(s) > 0.05 * cp.distance * norm(n)) {
      cp.inside = s < 0.0;
    } else {
      cp.inside = parity_inside(p);
    }
  }
}

bool DistanceQuery::Impl::parity_inside(const Vec3& p) const {
  // Three fixed, irrational-looking directions: a ray along an axis or a diagonal would
  // run along edges of axis-aligned meshes.
  static const Vec3 kDirections[3] = {normalized(Vec3{0.5773, 0.3161, 0.7527}),
                                      normalized(Vec3{-0.6211, 0.7394, -0.2593}),
                                      normalized(Vec3{0.1487, -0.8369, -0.5268})};
  int votes = 0;
  std::vector<float> hits;
  for (const Vec3& d : kDirections) {
    ParityContext ctx;
    rtcInitIntersectContext(&ctx.context);
    hits.clear();
    ctx.t = &hits;
    RTCRayHit rh{};
    rh.ray.org_x = static_cast<float>(p.x);
    rh.ray.org_y = static_cast<float>(p.y);
    rh.ray.org_z = static_cast<float>(p.z);
    rh.ray.dir_x = static_cast<float>(d.x);
    rh.ray.dir_y = static_cast<float>(d.y);
    rh.ray.dir_z = static_cast<float>(d.z);
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = INFINITY;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(parity_scene(), &ctx.context, &rh);
    // A ray through a shared edge or vertex reports each incident triangle: count hits
    // at (almost) the same distance once.
    std::sort(hits.begin(), hits.end());
    int crossings = 0;
    const float merge = 1e-6f * static_cast<float>(box.diagonal());
    for (size_t i = 0; i < hits.size(); ++i) {
      if (i == 0 || hits[i] - hits[i - 1] > merge) ++crossings;
    }
    if (crossings % 2 == 1) ++votes;
  }
  return votes >= 2;
}

// Face normals, the plane normals of the plane bound and the mean area.
void DistanceQuery::Impl::build_face_tables() {
  Impl& m = *this;
  const size_t nt = m.mesh.triangles.size();
  m.face_normal.resize(nt);
  m.plane_normal.resize(nt);
  std::vector<double> area(nt);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nt, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const auto ti = static_cast<int32_t>(t);
      const Vec3 n = cross(m.corner(ti, 1) - m.corner(ti, 0), m.corner(ti, 2) - m.corner(ti, 0));
      const double len = norm(n);
      area[t] = 0.5 * len;
      m.face_normal[t] = len > 0.0 ? n / len : Vec3{};
      // The plane bound needs a normal whose direction is accurate: the cross product of two
      // edges loses about eps x |e1| |e2| / |n| of it, so slivers (|n| < 1e-6 |e1| |e2|, a
      // direction error above 1e-10) get none and are always tested exactly.
      const double e1 = norm(m.corner(ti, 1) - m.corner(ti, 0)), e2 = norm(m.corner(ti, 2) - m.corner(ti, 0));
      m.plane_normal[t] = len > 1e-6 * e1 * e2 ? m.face_normal[t] : Vec3{};
    }
  });
  for (size_t t = 0; t < nt; ++t) m.mean_area += area[t];  // in triangle order, as a serial sum
  m.mean_area /= static_cast<double>(m.mesh.triangles.size());
}

// Neighbours across edges and vertex pseudo-normals; throws when the mesh is not closed.
void DistanceQuery::Impl::build_adjacency() {
  Impl& m = *this;
  const size_t nt = m.mesh.triangles.size();
  // Neighbours across edges (the mesh is closed and manifold: exactly one per edge): every
  // directed edge (u, v) of triangle t as (min, max, 3 t + i), sorted, so that the two
  // halves of an edge lie side by side (a sort instead of a hash map: 0.5 s serial on
  // 328 k triangles before).
  struct HalfEdge {
    uint64_t key;   // (min << 32) | max
    int64_t slot;   // 3 t + i
    bool operator<(const HalfEdge& o) const { return key < o.key || (key == o.key && slot < o.slot); }
  };
  std::vector<HalfEdge, detail::UninitializedAllocator<HalfEdge>> half(3 * nt);  // filled in parallel
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nt, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const auto& tri = m.mesh.triangles[t];
      for (int i = 0; i < 3; ++i) {
        const auto u = static_cast<uint32_t>(tri[i]), v = static_cast<uint32_t>(tri[(i + 1) % 3]);
        half[3 * t + static_cast<size_t>(i)] = {(static_cast<uint64_t>(std::min(u, v)) << 32) | std::max(u, v),
                                                static_cast<int64_t>(3 * t) + i};
      }
    }
  });
  tbb::parallel_sort(half.begin(), half.end());
  m.neighbor.assign(3 * nt, -1);
  const auto from = [&](int64_t slot) {  // the vertex a half-edge starts at
    return m.mesh.triangles[static_cast<size_t>(slot / 3)][static_cast<size_t>(slot % 3)];
  };
  for (size_t k = 0; k + 1 < half.size();) {
    // A closed, consistently oriented manifold edge has exactly two halves, in opposite
    // directions; anything else keeps its -1s.
    size_t e = k + 1;
    while (e < half.size() && half[e].key == half[k].key) ++e;
    if (e - k == 2 && from(half[k].slot) != from(half[k + 1].slot)) {  // opposite directions
      m.neighbor[static_cast<size_t>(half[k].slot)] = static_cast<int32_t>(half[k + 1].slot / 3);
      m.neighbor[static_cast<size_t>(half[k + 1].slot)] = static_cast<int32_t>(half[k].slot / 3);
    }
    k = e;
  }
  for (size_t t = 0; t < m.neighbor.size(); ++t) {
    if (m.neighbor[t] < 0) throw InvalidInputError("DistanceQuery: the mesh is not closed (prepare_mesh() it first)");
  }
  // Angle-weighted vertex pseudo-normals, summed in triangle order: each vertex's corners
  // listed in triangle order (a counting sort), then summed per vertex in parallel.
  const size_t nv = m.mesh.vertices.size();
  std::vector<int64_t> first(nv + 1, 0);
  for (const auto& tri : m.mesh.triangles) {
    for (int32_t v : tri) ++first[static_cast<size_t>(v) + 1];
  }
  for (size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  std::vector<int64_t> next(first.begin(), first.end() - 1);
  std::vector<int64_t> corners(3 * nt);  // 3 t + i, grouped by vertex
  for (size_t t = 0; t < nt; ++t) {
    for (size_t i = 0; i < 3; ++i) {
      corners[static_cast<size_t>(next[static_cast<size_t>(m.mesh.triangles[t][i])]++)] = static_cast<int64_t>(3 * t + i);
    }
  }
  m.vertex_normal.resize(nv);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      Vec3 n{};
      for (int64_t k = first[v]; k < first[v + 1]; ++k) {
        const auto ti = static_cast<int32_t>(corners[static_cast<size_t>(k)] / 3);
        const auto i = static_cast<int>(corners[static_cast<size_t>(k)] % 3);
        const Vec3 e1 = m.corner(ti, (i + 1) % 3) - m.corner(ti, i);
        const Vec3 e2 = m.corner(ti, (i + 2) % 3) - m.corner(ti, i);
        const double l1 = norm(e1);
        const double l2 = norm(e2);
        if (!(l1 > 0.0 && l2 > 0.0)) continue;
        const double angle = std::acos(std::clamp(dot(e1, e2) / (l1 * l2), -1.0, 1.0));
        n += angle * m.face_normal[static_cast<size_t>(ti)];
      }
      const double len = norm(n);
      m.vertex_normal[v] = len > 0.0 ? n / len : n;
    }
  });
}

void DistanceQuery::Impl::set_cull_margin() {
  Impl& m = *this;
  double max_abs = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    max_abs = std::max({max_abs, std::abs(m.box.min[axis]), std::abs(m.box.max[axis])});
  }
  // The bounds that prune (boxes, slabs, planes, bounding spheres, list distances) are
  // computed in double, off by a few ulps of max_abs; 1e-6 * (max_abs + diag) covers them
  // with room (it was sized for Embree's float bounds, 2^-24 * max_abs, and kept: a larger
  // margin only costs a few extra exact tests, never a result).
  m.cull_margin = 1e-6 * (max_abs + m.box.diagonal());
}

void DistanceQuery::Impl::build_bvh() { exact_bvh = detail::TriangleBvh(mesh, plane_normal); }

// The Embree device and scene over float copies of the vertices, for the parity rays.
void DistanceQuery::Impl::build_parity_scene() const {
  const Impl& m = *this;
  // No "threads=N": with TBB tasking Embree turns it into a process-wide
  // tbb::global_control for the device's lifetime, and "threads=1" made every parallel
  // loop of the pipeline run on one thread.
  m.device = rtcNewDevice("set_affinity=0");
  if (!m.device) throw NumericalError("Embree: could not create a device");
  m.scene = rtcNewScene(m.device);
  // Parity rays only (the exact BVH answers every distance query): the default quality.
  // Watertight ray traversal: a parity ray through a shared edge must not slip between
  // its two triangles.
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.mesh.vertices.size()));
  for (size_t i = 0; i < m.mesh.vertices.size(); ++i) {
    vb[3 * i + 0] = static_cast<float>(m.mesh.vertices[i].x);
    vb[3 * i + 1] = static_cast<float>(m.mesh.vertices[i].y);
    vb[3 * i + 2] = static_cast<float>(m.mesh.vertices[i].z);
  }
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.mesh.triangles.size()));
  for (size_t t = 0; t < m.mesh.triangles.size(); ++t) {
    for (int i = 0; i < 3; ++i) ib[3 * t + static_cast<size_t>(i)] = static_cast<unsigned>(m.mesh.triangles[t][i]);
  }
  rtcSetGeometryIntersectFilterFunction(geom, parity_filter);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(m.scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(m.scene);
  if (rtcGetDeviceError(m.device) != RTC_ERROR_NONE) {
    throw NumericalError("Embree: building the BVH failed");
  }
}

DistanceQuery::DistanceQuery(const TriangleMesh& mesh) : counters_(std::make_shared<Counters>()) {
  const auto impl = std::make_shared<Impl>();
  impl_ = impl;
  Impl& m = *impl;
  m.mesh = mesh;
  if (m.mesh.triangles.empty()) throw InvalidInputError("DistanceQuery: the mesh has no triangles");
  m.box = bounding_box(m.mesh);
  m.build_face_tables();
  m.build_adjacency();
  m.set_cull_margin();
  m.build_bvh();
}

DistanceQuery::~DistanceQuery() = default;
DistanceQuery::DistanceQuery(DistanceQuery&&) noexcept = default;
DistanceQuery& DistanceQuery::operator=(DistanceQuery&&) noexcept = default;

const TriangleMesh& DistanceQuery::mesh() const { return impl_->mesh; }
const BoundingBox& DistanceQuery::bbox() const { return impl_->box; }
const std::vector<Vec3>& DistanceQuery::face_normals() const { return impl_->face_normal; }
double DistanceQuery::mean_triangle_area() const { return impl_->mean_area; }

// Query counters of one DistanceQuery (and not its counting copies). Each thread that
// queries counts into a slot of its own: relaxed atomics written only by that thread (plain
// moves on x86, no lock), found through a small thread-local cache of (counters id, slot).
// Ids are never reused, so a cache entry left by a destroyed object never matches again.
struct DistanceQuery::Counters {
  enum Kind { kClosestBvh, kClosestList, kEmptinessBvh, kEmptinessList, kCandidateLists, kKinds };
  struct Slot {
    std::array<std::atomic<int64_t>, kKinds> value{};
  };

  const uint64_t id = next_id();
  std::mutex mutex;  // guards the maps below, taken once per thread and object
  std::deque<Slot> slots;  // stable addresses: the caches point into it
  std::unordered_map<std::thread::id, Slot*> slot_of_thread;

  static uint64_t next_id() {
    static std::atomic<uint64_t> last{0};
    return ++last;  // from 1: 0 marks an empty cache entry
  }

  void bump(Kind k) {
    std::atomic<int64_t>& v = slot().value[k];
    v.store(v.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }

  Slot& slot() {
    // Four entries: a thread serves a few runs at once at most (nested TBB arenas, Python
    // threads); a miss only costs the lock below, never a second slot for the same thread.
    struct Cache {
      std::array<uint64_t, 4> id{};
      std::array<Slot*, 4> slot{};
      uint32_t next = 0;
    };
    thread_local Cache cache;
    for (size_t k = 0; k < cache.id.size(); ++k) {
      if (cache.id[k] == id) return *cache.slot[k];
    }
    Slot* s = nullptr;
    {
      std::lock_guard<std::mutex> lock(mutex);
      Slot*& found = slot_of_thread[std::this_thread::get_id()];
      if (!found) found = &slots.emplace_back();
      s = found;
    }
    const size_t k = cache.next++ % cache.id.size();
    cache.id[k] = id;
    cache.slot[k] = s;
    return *s;
  }

  QueryCounts sum() {
    std::array<int64_t, kKinds> total{};
    std::lock_guard<std::mutex> lock(mutex);
    for (const Slot& s : slots) {
      for (size_t k = 0; k < total.size(); ++k) total[k] += s.value[k].load(std::memory_order_relaxed);
    }
    return {total[kClosestBvh], total[kClosestList], total[kEmptinessBvh], total[kEmptinessList],
            total[kCandidateLists]};
  }
};

DistanceQuery::DistanceQuery(std::shared_ptr<const Impl> impl)
    : impl_(std::move(impl)), counters_(std::make_shared<Counters>()) {}

DistanceQuery DistanceQuery::counting_copy() const { return DistanceQuery(impl_); }

QueryCounts DistanceQuery::counts() const { return counters_->sum(); }

namespace {

// The candidates() range query, with or without the witness test.
bool range_candidates(RangeSearch& search, double radius, CandidateSet& out) {
  const DistanceQuery::Impl& m = *search.impl;
  const Vec3& c = search.c;
  out.center = c;
  out.triangles.clear();
  out.distances.clear();
  out.lanes.clear();
  thread_local RangeScratch scratch;  // no allocation per list
  std::vector<RangeKey>& found = scratch.found;
  found.clear();
  // Padded so that points a few ulps outside the ball still find their triangle.
  const double padded = radius + m.cull_margin;
  search.test.radius2 = padded * padded;
  // The exact BVH's leaf groups are tested whole: its last group repeats a triangle, and
  // the duplicates go below.
  bool overflow = false;
  double lo = std::numeric_limits<double>::infinity();
  double hi = 0.0;
  m.exact_bvh.for_each_group_within(c, search.test, [&](size_t g) {
    double d[detail::kLanes];
    int64_t pass[detail::kLanes];
    detail::lane_kernels().range_test(c, search.test, m.exact_bvh.group_lanes(g), 1, d, pass);
    const int32_t* tri = m.exact_bvh.group_triangles(g);
    for (size_t k = 0; k < detail::kLanes; ++k) {
      if (!pass[k]) continue;
      found.push_back(range_key(d[k], tri[k]));
      lo = std::min(lo, d[k]);
      hi = std::max(hi, d[k]);
      overflow = found.size() > search.max_count + detail::kLanes;
    }
    // Past the cap (with room for a group's duplicates) the list is refused whatever the
    // rest of the ball holds: stop the walk rather than visit it all.
    return overflow;
  });
  if (overflow) return false;
  sort_range_keys(scratch, lo, hi);
  found.erase(std::unique(found.begin(), found.end()), found.end());
  if (found.size() > search.max_count) return false;
  const size_t count = found.size();
  out.triangles.resize(count);
  out.distances.resize(count);
  out.lanes.resize((count + detail::kLanes - 1) / detail::kLanes * detail::kGroupDoubles);
  for (size_t k = 0; k < count; ++k) {
    out.distances[k] = key_distance(found[k]);
    out.triangles[k] = key_triangle(found[k]);
    m.exact_bvh.copy_lane(out.triangles[k], out.lanes.data() + (k / detail::kLanes) * detail::kGroupDoubles,
                          k % detail::kLanes);
  }
  detail::pad_lanes(out.lanes, count);
  return true;
}

}  // namespace

namespace {
ClosestPoint run_closest(const DistanceQuery::Impl& impl, const Vec3& p, double initial_radius) {
  double best_d2 = std::numeric_limits<double>::infinity();
  int32_t best_t = -1;
  const double bound2 = std::isfinite(initial_radius) ? initial_radius * initial_radius : initial_radius;
  impl.exact_bvh.closest(p, bound2, impl.cull_margin, best_d2, best_t);
  ClosestPoint cp;
  if (best_t < 0) return cp;
  // The lanes' squared distance is the scalar function's, bit for bit.
  const TrianglePoint best = impl.closest_on(best_t, p);
  cp.point = best.point;
  cp.distance = std::sqrt(best_d2);
  cp.triangle = best_t;
  impl.finish(p, best, cp);
  return cp;
}
}  // namespace

ClosestPoint DistanceQuery::closest_point(const Vec3& p) const {
  counters_->bump(Counters::kClosestBvh);
  return run_closest(*impl_, p, std::numeric_limits<double>::infinity());
}

ClosestPoint DistanceQuery::closest_point(const Vec3& p, int32_t hint_triangle) const {
  const Impl& m = *impl_;
  if (hint_triangle < 0 || static_cast<size_t>(hint_triangle) >= m.mesh.triangles.size()) {
    return closest_point(p);
  }
  const TrianglePoint tp = m.closest_on(hint_triangle, p);
  // The hint's distance bounds D(p) from above; the callback still sees the hint
  // triangle again, so ties keep the lowest index.
  counters_->bump(Counters::kClosestBvh);
  return run_closest(m, p, distance(tp.point, p) + m.cull_margin);
}

ClosestPoint DistanceQuery::closest_point(const Vec3& p, const CandidateSet& candidates) const {
  counters_->bump(Counters::kClosestList);
  const Impl& m = *impl_;
  // d(p, f) >= d(c, f) - |p - c|: once that bound passes the best distance (padded for
  // rounding), no later candidate can be closer or tie.
  const double offset = distance(p, candidates.center) + m.cull_margin;
  double best_d2 = std::numeric_limits<double>::infinity();
  int32_t best_t = -1;
  detail::lane_kernels().closest(p, candidates, offset, m.cull_margin, best_d2, best_t);
  ClosestPoint cp;
  if (best_t < 0) return cp;
  // The lanes' squared distance is the scalar function's, bit for bit.
  const TrianglePoint best = m.closest_on(best_t, p);
  cp.point = best.point;
  cp.distance = std::sqrt(best_d2);
  cp.triangle = best_t;
  m.finish(p, best, cp);
  return cp;
}

ClosestPoint DistanceQuery::closest_point_on(const Vec3& p, int32_t triangle) const {
  ClosestPoint cp;
  if (triangle < 0) return cp;
  const Impl& m = *impl_;
  const TrianglePoint tp = m.closest_on(triangle, p);
  cp.point = tp.point;
  // The scans' sqrt of the lanes' squared distance, which is this one bit for bit.
  cp.distance = std::sqrt(squared_norm(tp.point - p));
  cp.triangle = triangle;
  m.finish(p, tp, cp);
  return cp;
}

std::vector<ClosestPoint> DistanceQuery::closest_points(const std::vector<Vec3>& points) const {
  std::vector<ClosestPoint> out(points.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 256),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i) out[i] = closest_point(points[i]);
                    });
  return out;
}

bool DistanceQuery::candidates(const Vec3& c, double radius, size_t max_count, CandidateSet& out) const {
  counters_->bump(Counters::kCandidateLists);
  RangeSearch search(impl_.get(), c, max_count);
  return range_candidates(search, radius, out);
}

bool DistanceQuery::candidates(const Vec3& c, const ClosestPoint& c_foot, double reach, size_t max_count,
                               CandidateSet& out) const {
  counters_->bump(Counters::kCandidateLists);
  RangeSearch search(impl_.get(), c, max_count);
  search.test = witness_range_test(*impl_, c_foot, reach);
  return range_candidates(search, c_foot.distance + 2.0 * reach, out);
}

bool DistanceQuery::normals_within_cone(const Vec3& c, const ClosestPoint& c_foot, double reach,
                                        double max_angle) const {
  counters_->bump(Counters::kCandidateLists);
  const Impl& m = *impl_;
  if (!(max_angle > 0.0) || c_foot.triangle < 0) return false;
  const Vec3& axis = m.face_normal[static_cast<size_t>(c_foot.triangle)];
  if (!(squared_norm(axis) > 0.0)) return false;
  // The range of candidates(c, c_foot, reach, ...), triangle for triangle. It is never
  // empty: c_foot's triangle is in it.
  return m.exact_bvh.normals_within_cone(c, witness_range_test(m, c_foot, reach), m.face_normal, axis, max_angle);
}

bool DistanceQuery::closer_than(const Vec3& p, double radius, const CandidateSet* candidates) const {
  const Impl& m = *impl_;
  if (!(radius > 0.0)) return false;
  const double radius2 = radius * radius;
  counters_->bump(candidates ? Counters::kEmptinessList : Counters::kEmptinessBvh);
  if (candidates) {
    const double offset = distance(p, candidates->center) + m.cull_margin;
    return detail::lane_kernels().any_closer(p, *candidates, offset, m.cull_margin, radius, radius2);
  }
  return m.exact_bvh.any_closer(p, radius, m.cull_margin, radius2);
}

bool DistanceQuery::inside_by_parity(const Vec3& p) const { return impl_->parity_inside(p); }

}  // namespace medial
