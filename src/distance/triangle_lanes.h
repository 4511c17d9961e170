// Internal: exact point-triangle distances, four triangles at a time, for the scans of
// candidate lists (DistanceQuery::closest_point and closer_than over a CandidateSet).
//
// Each lane evaluates closest_point_on_triangle()'s arithmetic for every Voronoi region and
// keeps the region that its tests, in its order, pick: the same operations on the same
// doubles, so every lane's squared distance is bit-identical to the scalar function's, and
// a scan's winner and verdict are too. Branch-free, it runs at about 5.5 ns a triangle with
// AVX2 against 36 ns for the scalar function's mispredicted branches (measured on 2 M
// (point, triangle) pairs recorded from a max_planck_head run; docs/performance.md).
//
// The kernels are compiled three times, portable, with AVX2 and with AVX-512 (two groups per
// step; never FMA: a fused multiply-add rounds differently), and the CPU picks once. With
// AVX-512 the scans run 1.7-1.9x faster than with AVX2 on this project's Zen 5 machine
// (bench: TriangleTest/lanes, closest_point_candidates).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "medial/distance/distance_query.h"
#include "medial/vec3.h"

namespace medial::detail {

constexpr size_t kLanes = 4;
// One group, row by row, each row one double per triangle: the corners a.x, a.y, a.z,
// b.x, ..., c.z (rows 0-8); two lower bounds on d(p, triangle): the plane's unit normal
// n (9-11, zero where it is not accurate enough) and offset n.a (12), |n.p - offset|; the
// bounding sphere's centre (13-15) and radius (16), |p - centre| - radius.
constexpr size_t kGroupRows = 17;
constexpr size_t kGroupDoubles = kGroupRows * kLanes;

// The order every closest-point search keeps (lists, the BVH, brute force): (d^2, triangle
// index) lexicographically, so the winner does not depend on the order triangles are tested
// in, and so not on threads or the tree's shape.
inline __attribute__((always_inline)) bool improves(double d2, int32_t t, double best_d2, int32_t best_t) {
  return d2 < best_d2 || (d2 == best_d2 && t < best_t);
}

// One triangle's column of a group: triangle (a, b, c) with plane normal n.
using TriangleRows = std::array<double, kGroupRows>;
TriangleRows triangle_rows(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n);

// Appends entry `entry` to `lanes`, opening a group when needed.
void append_lane(std::vector<double>& lanes, size_t entry, const TriangleRows& rows);
// Writes every row into lane `lane` of the group at `group`.
void set_lane(double* group, size_t lane, const TriangleRows& rows);
// Writes the corners (rows 0-8) into lane `lane` of the group at `group`.
void set_lane_corners(double* group, size_t lane, const TriangleRows& rows);
// Fills the last group's unused lanes with copies of entry `count - 1` (a copy changes no
// minimum and no verdict).
void pad_lanes(std::vector<double>& lanes, size_t count);

// The candidate-list test of one reported triangle T, at exact distance d from the list's
// centre c: d^2 <= radius2, and where `witness` is set the witness test of
// DistanceQuery::candidates(c, c_foot, reach), max(0, d - margin)^2 - witness_d2 <=
// 2 reach (max_{v of T} |v - s| + margin) with s = B(c).
struct RangeTest {
  double radius2 = 0.0;
  bool witness = false;
  Vec3 s;
  double witness_d2 = 0.0;
  double reach = 0.0;
  double margin = 0.0;
};

struct LaneKernels {
  // Squared distances from p to the 4 * group_count triangles of `lanes`, into out.
  void (*squared_distances)(const Vec3& p, const double* lanes, size_t group_count, double* out);
  // The lexicographic (d^2, triangle) minimum over the set, starting from (best_d2,
  // best_t), group by group in the set's order, stopping before a group whose first entry
  // has distances[k] - offset > sqrt(best_d2): DistanceQuery::closest_point's scan. A
  // group whose 4 bounds all exceed sqrt(best_d2) + margin is skipped.
  void (*closest)(const Vec3& p, const CandidateSet& set, double offset, double margin, double& best_d2,
                  int32_t& best_t);
  // Whether some entry is strictly closer to p than radius (radius2 = radius^2), stopping
  // before a group whose first entry has distances[k] - offset > radius, skipping groups
  // whose bounds all exceed radius + margin: closer_than's scan.
  bool (*any_closer)(const Vec3& p, const CandidateSet& set, double offset, double margin, double radius,
                     double radius2);
  // RangeTest for the 4 * group_count triangles of `lanes` (corner rows only) from c: out_d
  // gets sqrt(d^2), out_pass non-zero (all bits set) where the test holds, else 0.
  void (*range_test)(const Vec3& c, const RangeTest& test, const double* lanes, size_t group_count,
                     double* out_d, int64_t* out_pass);
  const char* name;  // "avx512", "avx2" or "portable"
};

// The kernels this CPU runs fastest: AVX-512, else AVX2, else portable; the environment
// variable MEDIAL_LANES (avx512, avx2, portable) picks another the CPU supports. All give
// the same bits.
const LaneKernels& lane_kernels();
// Every build this CPU can run, portable first (tests compare them all).
std::vector<const LaneKernels*> supported_lane_kernels();
// The portable ones, whatever the CPU (tests compare the two).
const LaneKernels& portable_lane_kernels();

}  // namespace medial::detail
