// Exact closest-point queries against a closed triangle mesh.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "medial/mesh/triangle_mesh.h"
#include "medial/vec3.h"

namespace medial {

// Where on its triangle a closest point lies.
enum class Feature : uint8_t {
  Face = 0,    // interior of the triangle
  Edge = 1,    // on an edge, excluding its end vertices
  Vertex = 2,  // on a vertex
};

// The closest point B(p) of the mesh to a query point p (docs/distance.md, "Closest point and distance").
struct ClosestPoint {
  Vec3 point;                       // B(p), the foot point, model units
  double distance = 0.0;            // D(p) = |p - B(p)|, model units
  int32_t triangle = -1;            // a triangle attaining the distance (lowest index among
                                    // bit-equal distances: deterministic, traversal-independent)
  Feature feature = Feature::Face;  // the feature of `triangle` that holds B(p)
  // The feature's mesh vertices: for Edge the sorted pair, for Vertex {v, -1}, for Face {-1, -1}.
  std::array<int32_t, 2> feature_vertices{-1, -1};
  bool inside = false;              // p lies strictly inside the solid
};

// Triangles that may hold the closest point of any point of a ball (docs/detection.md, "Candidate lists"),
// nearest first, with their distances to the ball's centre. Filled by DistanceQuery::candidates().
struct CandidateSet {
  Vec3 center;
  std::vector<int32_t> triangles;  // ascending distance to `center` (ties: ascending index)
  std::vector<double> distances;   // d(center, triangle), model units
  // Per triangle, its corners and two lower bounds on d(p, triangle) (its plane, its
  // bounding sphere), in groups of 4 triangles stored row by row (the first row holds the
  // a.x of all 4): the scans read them four at a time, streaming through memory instead of
  // chasing the mesh's index and vertex arrays. The last group is padded with copies of the
  // last triangle. Layout: src/distance/triangle_lanes.h.
  std::vector<double> lanes;
  size_t size() const { return triangles.size(); }
};

// How many queries of each kind one DistanceQuery has answered (DistanceQuery::counts()),
// for the cost figures of the report and the bench (queries per medial point).
struct QueryCounts {
  int64_t closest_bvh = 0;       // closest_point() over the BVH (with or without a hint)
  int64_t closest_list = 0;      // closest_point() over a candidate list
  int64_t emptiness_bvh = 0;     // closer_than() over the BVH
  int64_t emptiness_list = 0;    // closer_than() over a candidate list
  int64_t candidate_lists = 0;   // candidates(): BVH range queries
  int64_t total() const { return closest_bvh + closest_list + emptiness_bvh + emptiness_list + candidate_lists; }
  QueryCounts operator-(const QueryCounts& o) const {
    return {closest_bvh - o.closest_bvh, closest_list - o.closest_list, emptiness_bvh - o.emptiness_bvh,
            emptiness_list - o.emptiness_list, candidate_lists - o.candidate_lists};
  }
};

// Closest points, distances and inside/outside for a closed, outward-oriented mesh
// (one that prepare_mesh() accepted), in double precision.
//
// Built once per mesh (an exact double-precision BVH whose bounds only prune with a
// rounding margin, docs/distance.md "The exact BVH"; every distance is computed exactly in
// double on the mesh's own vertices, so results equal a brute force over all triangles;
// Embree's float BVH serves the parity rays). All query methods are const and thread-safe.
//
// Inside/outside: from the closest triangle's normal when B(p) is interior to it (exact
// for a closed manifold mesh); at edges and vertices from the angle-weighted pseudo-normal
// when its verdict is clear (|cos| > 0.05), otherwise by ray parity, the majority of three
// rays. A point on the surface (D = 0) is outside.
class DistanceQuery {
 public:
  explicit DistanceQuery(const TriangleMesh& mesh);
  ~DistanceQuery();
  DistanceQuery(DistanceQuery&&) noexcept;
  DistanceQuery& operator=(DistanceQuery&&) noexcept;
  DistanceQuery(const DistanceQuery&) = delete;
  DistanceQuery& operator=(const DistanceQuery&) = delete;

  const TriangleMesh& mesh() const;
  const BoundingBox& bbox() const;
  // Unit outward normal of every triangle (zero for a degenerate one), #F.
  const std::vector<Vec3>& face_normals() const;
  // The mean area of the triangles (model units squared): how many a ball's cap holds.
  double mean_triangle_area() const;

  // B(p) over the whole mesh.
  ClosestPoint closest_point(const Vec3& p) const;

  // B(p) over the whole mesh, given a triangle that is probably close (the previous
  // query's, the paper's "temporal coherence"): its distance starts the search radius.
  ClosestPoint closest_point(const Vec3& p, int32_t hint_triangle) const;

  // B(p) again, from the triangle an earlier closest_point(p) returned: bit for bit that
  // result, for the price of one point-triangle test (and the inside test). Unchecked
  // precondition: `triangle` attains D(p) with the lowest index, as closest_point's does.
  ClosestPoint closest_point_on(const Vec3& p, int32_t triangle) const;

  // B(p) over the candidate set only, nearest candidates first, stopping once
  // d(c, f) - |p - c| exceeds the best distance (no later triangle can be closer).
  // Unchecked precondition: the set contains a closest triangle of p, which holds for every p in
  // the ball (c, rho) when the set's radius is D(c) + 2 rho (docs/detection.md, "Candidate lists").
  ClosestPoint closest_point(const Vec3& p, const CandidateSet& candidates) const;

  // Whether some triangle is strictly closer to p than `radius`: an early-exit emptiness
  // test of the ball (p, radius), which stops at the first triangle inside it. Over the
  // candidate set when given (same precondition as above), else over the whole mesh.
  bool closer_than(const Vec3& p, double radius, const CandidateSet* candidates = nullptr) const;

  // Batch form, parallel over points; out[i] = closest_point(points[i]).
  std::vector<ClosestPoint> closest_points(const std::vector<Vec3>& points) const;

  // The triangles whose distance to c is at most `radius`, nearest first. Candidate lists
  // (docs/detection.md): with radius = D(c) + 2 rho they contain the closest triangle of every point of the
  // ball (c, rho). Returns false (leaving `out` empty) when more than `max_count` match.
  bool candidates(const Vec3& c, double radius, size_t max_count, CandidateSet& out) const;

  // The triangles that may hold B(q) for some q with |q - c| <= reach, given B(c) = c_foot:
  // those within D(c) + 2 reach of c (docs/detection.md, "Candidate lists") that also pass the witness test
  // d(c, T)^2 - D(c)^2 <= 2 reach max_{v of T} |v - B(c)|. (B(q) = y on T needs
  // |q - y| <= |q - B(c)|; with q = c + u that is |c - y|^2 - D(c)^2 <= 2 u.(y - B(c)).)
  // The test drops most of the cap around B(c) that the plain radius keeps: on a flat
  // stretch of boundary, triangles within about 2 reach of B(c) instead of sqrt(4 D reach).
  // Every triangle that attains D(q) passes, so closest points and emptiness tests over
  // the set are exact (ties included) for every such q. False as above when over max_count.
  bool candidates(const Vec3& c, const ClosestPoint& c_foot, double reach, size_t max_count,
                  CandidateSet& out) const;

  // The prune's cone test (docs/detection.md, "Prune") without a list, so without a cap:
  // whether every triangle that candidates(c, c_foot, reach, ...) would list has its unit
  // normal within max_angle of the normal of c_foot's triangle (cos at least cos(max_angle)
  // + 1e-12, the list test's margin); that range always holds c_foot's triangle. The walk
  // stops at the first triangle outside the cone. Any axis proves the bound; this one needs no first
  // pass, so where a list exists its own test (about its normals' mean) is the one used.
  // Counted as a candidate list.
  bool normals_within_cone(const Vec3& c, const ClosestPoint& c_foot, double reach, double max_angle) const;

  // Ray parity, majority of three fixed directions. Exact up to float ray casting.
  bool inside_by_parity(const Vec3& p) const;

  // The queries this object has answered, by kind, summed over the threads that asked
  // (each counts into a slot of its own, without a lock on the query path): exact when read
  // between parallel stages. closest_point_on() and inside_by_parity() are not counted.
  QueryCounts counts() const;

  // The same mesh and BVH (shared, not rebuilt or copied) with counts of its own: a
  // pipeline run queries through its own copy, so that two runs at once on one mesh (threads
  // of a Python program, a batch) each report their own queries.
  DistanceQuery counting_copy() const;

  struct Impl;      // opaque: holds the BVHs
  struct Counters;  // opaque: the per-thread slots behind counts()

 private:
  DistanceQuery(std::shared_ptr<const Impl> impl);
  std::shared_ptr<const Impl> impl_;
  std::shared_ptr<Counters> counters_;
};


// Exact closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision
// Detection, 5.1.5), with the feature that holds it: `local` is the triangle corner
// (0..2) for Vertex, the edge (i, i+1 mod 3) index for Edge, -1 for Face.
struct TrianglePoint {
  Vec3 point;
  Feature feature = Feature::Face;
  int8_t local = -1;
};
TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                        const Vec3& c);

}  // namespace medial
