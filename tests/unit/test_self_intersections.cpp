// The exact predicates (src/util/exact_predicates.h), find_self_intersections() and
// shell_nesting(), and their verdicts in validate_mesh() / prepare_mesh().
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <string>
#include <vector>

#include "medial/errors.h"
#include "medial/mesh/read_mesh.h"
#include "medial/mesh/self_intersections.h"
#include "medial/mesh/shell_nesting.h"
#include "medial/mesh/validate_mesh.h"
#include "support/analytic_shapes.h"
#include "support/mesh_files.h"
#include "support/split_mix64.h"
#include "util/exact_predicates.h"

namespace medial {
namespace {

using detail::orient2d;
using detail::orient3d;
using detail::triangles_intersect_improperly;

constexpr double kUlpAtHalf = 0x1p-53;  // spacing of doubles in [0.5, 1)

int naive_sign(double x) { return (x > 0) - (x < 0); }

int naive_orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return naive_sign(dot(a - d, cross(b - d, c - d)));
}

// Shewchuk's example: (0.5 + i u, 0.5 + j u) against the line through (12, 12) and (24, 24)
// has the exact orientation sign(j - i); plain double evaluation gets many wrong.
TEST(ExactPredicates, Orient2dNearLineIsExact) {
  int naive_wrong = 0;
  const int64_t fallbacks0 = detail::exact_predicate_fallbacks();
  for (int i = 0; i < 64; ++i) {
    for (int j = 0; j < 64; ++j) {
      const double px = 0.5 + i * kUlpAtHalf, py = 0.5 + j * kUlpAtHalf;
      const int expected = (j > i) - (j < i);
      ASSERT_EQ(orient2d(px, py, 12, 12, 24, 24), expected) << i << " " << j;
      ASSERT_EQ(detail::orient2d_exact(px, py, 12, 12, 24, 24), expected);
      const double naive = (px - 24) * (12 - 24) - (py - 24) * (12 - 24);
      naive_wrong += naive_sign(-naive) != expected;  // det = -12 (px - py)
    }
  }
  EXPECT_GT(naive_wrong, 0);  // the cases need the exact path
  EXPECT_GT(detail::exact_predicate_fallbacks(), fallbacks0);
}

// The same in 3-D: the plane x = y through (12, 12, 0), (24, 24, 0), (12, 12, 1).
TEST(ExactPredicates, Orient3dNearPlaneIsExact) {
  const Vec3 a{12, 12, 0}, b{24, 24, 0}, c{12, 12, 1};
  // Orientation of a clear case fixes which side is which.
  const int left = orient3d(a, b, c, Vec3{0, 1, 7});
  ASSERT_NE(left, 0);
  int naive_wrong = 0;
  for (int i = 0; i < 48; ++i) {
    for (int j = 0; j < 48; ++j) {
      const Vec3 d{0.5 + i * kUlpAtHalf, 0.5 + j * kUlpAtHalf, 7.0};
      const int expected = left * ((j > i) - (j < i));
      ASSERT_EQ(orient3d(a, b, c, d), expected) << i << " " << j;
      ASSERT_EQ(detail::orient3d_exact(a, b, c, d), expected);
      naive_wrong += naive_orient3d(a, b, c, d) != expected;
    }
  }
  EXPECT_GT(naive_wrong, 0);
}

// Filter and exact path agree on random and on nearly coplanar inputs, and the big-integer
// path (coordinates outside the expansion range) agrees with both.
TEST(ExactPredicates, FilterAgreesWithExactOnRandomAndNearDegenerateInputs) {
  test::SplitMix64 rng{7};
  const auto u = [&rng] { return rng.uniform_pm1(); };
  for (int k = 0; k < 20000; ++k) {
    const Vec3 a{u(), u(), u()}, b{u(), u(), u()}, c{u(), u(), u()};
    // d on the plane up to rounding: exact sign unknown but decided.
    const double s = u(), t = u();
    const Vec3 d = k % 2 == 0 ? Vec3{u(), u(), u()} : a + (b - a) * s + (c - a) * t;
    const int fast = orient3d(a, b, c, d);
    ASSERT_EQ(fast, detail::orient3d_exact(a, b, c, d));
    // Scaled by 2^400 (beyond the expansion range, into the big integers): same sign.
    const double big = 0x1p400;
    ASSERT_EQ(fast, detail::orient3d_exact(a * big, b * big, c * big, d * big));
    ASSERT_EQ(fast, -orient3d(b, a, c, d));  // antisymmetric
  }
}

// Integer coordinates up to 2^40: exact differences, products beyond 53 bits, points within
// a few units of a line; the big-integer path (inputs scaled by 2^400) is the oracle.
TEST(ExactPredicates, Orient2dWithExactDifferencesAgreesWithBigIntegers) {
  test::SplitMix64 rng{11};
  const auto integer = [&rng](double scale) { return std::floor(rng.uniform01() * scale); };
  int zeros = 0, naive_wrong = 0;
  for (int k = 0; k < 20000; ++k) {
    const double bx = integer(0x1p40), by = integer(0x1p40);
    const double m = integer(64.0) + 1.0;
    const double cx = bx * m + integer(4.0) - 2.0, cy = by * m + integer(4.0) - 2.0;  // near the line 0-b
    const double ax = integer(4.0), ay = integer(4.0);
    const int fast = orient2d(ax, ay, bx, by, cx, cy);
    const double big = 0x1p400;
    ASSERT_EQ(fast, detail::orient2d_exact(ax * big, ay * big, bx * big, by * big, cx * big, cy * big)) << k;
    zeros += fast == 0;
    naive_wrong += naive_sign((ax - cx) * (by - cy) - (ay - cy) * (bx - cx)) != fast;
  }
  EXPECT_GT(naive_wrong, 0);
  EXPECT_GT(zeros, 0);
}

TEST(ExactPredicates, TinyCoordinatesUseTheExactPath) {
  // A permanent below the underflow guard: the answer is still the exact sign.
  const Vec3 a{0, 0, 0}, b{1e-290, 0, 0}, c{0, 1e-290, 0};
  EXPECT_EQ(orient3d(a, b, c, Vec3{1e-300, 1e-300, 1e-300}), -orient3d(a, b, c, Vec3{1e-300, 1e-300, -1e-300}));
  EXPECT_NE(orient3d(a, b, c, Vec3{1e-300, 1e-300, 1e-300}), 0);
  EXPECT_EQ(orient3d(a, b, c, Vec3{1e-300, 1e-300, 0}), 0);
}

// ---- triangle pairs -----------------------------------------------------------------------

struct Tri {
  Vec3 p[3];
  int32_t i[3];
};

bool improper(const Tri& s, const Tri& t) {
  const bool st = triangles_intersect_improperly(s.p, s.i, t.p, t.i);
  EXPECT_EQ(st, triangles_intersect_improperly(t.p, t.i, s.p, s.i)) << "not symmetric";
  return st;
}

const Tri kBase{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2}};

TEST(TrianglePairs, DisjointAndParallel) {
  EXPECT_FALSE(improper(kBase, Tri{{{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {3, 4, 5}}));
  EXPECT_FALSE(improper(kBase, Tri{{{2, 2, -1}, {3, 2, 1}, {2, 3, 1}}, {3, 4, 5}}));
}

TEST(TrianglePairs, PiercingAndTouching) {
  // An edge through the interior.
  EXPECT_TRUE(improper(kBase, Tri{{{0.2, 0.2, -1}, {0.2, 0.2, 1}, {2, 2, 0.5}}, {3, 4, 5}}));
  // A vertex on the face, the rest above: touching is meeting.
  EXPECT_TRUE(improper(kBase, Tri{{{0.25, 0.25, 0}, {1, 1, 1}, {0, 1, 1}}, {3, 4, 5}}));
  // The same vertex 2^-60 above the face: apart, decided exactly.
  EXPECT_FALSE(improper(kBase, Tri{{{0.25, 0.25, 0x1p-60}, {1, 1, 1}, {0, 1, 1}}, {3, 4, 5}}));
  // A vertex exactly on the hypotenuse x + y = 1 (0.5 + 0.5), and one ulp outside it.
  EXPECT_TRUE(improper(kBase, Tri{{{0.5, 0.5, 0}, {1, 1, 1}, {2, 1, 1}}, {3, 4, 5}}));
  EXPECT_FALSE(improper(kBase, Tri{{{0.5, 0.5 + kUlpAtHalf * 2, 0}, {1, 1, 1}, {2, 1, 1}}, {3, 4, 5}}));
}

TEST(TrianglePairs, CoplanarWithoutSharedVertices) {
  EXPECT_TRUE(improper(kBase, Tri{{{0.1, 0.1, 0}, {2, 0.1, 0}, {0.1, 2, 0}}, {3, 4, 5}}));     // overlap
  EXPECT_TRUE(improper(kBase, Tri{{{0.1, 0.1, 0}, {0.3, 0.1, 0}, {0.1, 0.3, 0}}, {3, 4, 5}}));  // inside
  EXPECT_TRUE(improper(kBase, Tri{{{1, 0, 0}, {2, 0, 0}, {1, 1, 0}}, {3, 4, 5}}));  // a corner at a corner
  EXPECT_FALSE(improper(kBase, Tri{{{1, 1, 0}, {2, 1, 0}, {1, 2, 0}}, {3, 4, 5}}));  // apart
}

TEST(TrianglePairs, SharedEdge) {
  // Folded out of the plane: they meet only along the edge.
  EXPECT_FALSE(improper(kBase, Tri{{{1, 0, 0}, {0, 1, 0}, {1, 1, 1}}, {1, 2, 6}}));
  // Coplanar on the other side: a flat pair.
  EXPECT_FALSE(improper(kBase, Tri{{{1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {1, 2, 6}}));
  // Coplanar on the same side: folded over onto each other.
  EXPECT_TRUE(improper(kBase, Tri{{{1, 0, 0}, {0, 1, 0}, {0.2, 0.2, 0}}, {1, 2, 6}}));
  // Nearly folded over but 2^-70 out of the plane: proper.
  EXPECT_FALSE(improper(kBase, Tri{{{1, 0, 0}, {0, 1, 0}, {0.2, 0.2, 0x1p-70}}, {1, 2, 6}}));
}

TEST(TrianglePairs, SharedVertex) {
  // Apart except the vertex.
  EXPECT_FALSE(improper(kBase, Tri{{{0, 0, 0}, {-1, 0, 1}, {0, -1, 1}}, {0, 7, 8}}));
  // Coplanar, wedges apart.
  EXPECT_FALSE(improper(kBase, Tri{{{0, 0, 0}, {-1, 0, 0}, {0, -1, 0}}, {0, 7, 8}}));
  // Coplanar, one edge along the other's: they share a segment.
  EXPECT_TRUE(improper(kBase, Tri{{{0, 0, 0}, {0.5, 0, 0}, {0, -1, 0}}, {0, 7, 8}}));
  // Coplanar, wedges overlapping.
  EXPECT_TRUE(improper(kBase, Tri{{{0, 0, 0}, {0.3, 0.1, 0}, {0.1, 0.3, 0}}, {0, 7, 8}}));
  // The opposite edge pierces the other triangle.
  EXPECT_TRUE(improper(kBase, Tri{{{0, 0, 0}, {0.3, 0.3, -1}, {0.3, 0.3, 1}}, {0, 7, 8}}));
  // Through the plane at the shared vertex only: crossing at a point is no intersection.
  EXPECT_FALSE(improper(kBase, Tri{{{0, 0, 0}, {-0.3, -0.3, -1}, {-0.3, -0.3, 1}}, {0, 7, 8}}));
}

TEST(TrianglePairs, SameIndicesIntersect) {
  EXPECT_TRUE(improper(kBase, Tri{{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}}, {0, 2, 1}}));
}

// ---- meshes -------------------------------------------------------------------------------

TriangleMesh reversed_mesh(TriangleMesh m) { return test::reversed(std::move(m)); }

TEST(SelfIntersections, CleanClosedMeshesHaveNone) {
  for (const TriangleMesh& m : {test::make_icosphere(1.0, 4), test::make_box({1, 2, 3}, 8), test::cube(),
                                test::square_torus()}) {
    const SelfIntersections x = find_self_intersections(m);
    EXPECT_EQ(x.pairs, 0);
    EXPECT_EQ(x.untested_triangles, 0);
    EXPECT_GT(x.candidate_pairs, 0);
  }
}

TEST(SelfIntersections, ShippedSpotHasNone) {
  const ReadMeshResult read = read_mesh(std::string(MEDIAL_SOURCE_DIR) + "/data/spot.obj");
  EXPECT_EQ(find_self_intersections(read.mesh).pairs, 0);
  EXPECT_EQ(validate_mesh(read.mesh).self_intersecting_pairs, 0);
}

TEST(SelfIntersections, SharedModelsHaveTheirPairs) {
  const auto dir = test::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "shared test data not found at " << MEDIAL_SHARED_DATA_DIR;
  for (const char* name : {"bunny.obj", "torus.obj", "three_hole_torus.off", "fandisk.obj"}) {
    const ReadMeshResult read = read_mesh((dir / "meshes" / name).string());
    EXPECT_EQ(find_self_intersections(read.mesh).pairs, 0) << name;
  }
  // Three have local folds (first pairs checked against an independent rational test).
  for (const auto& [name, pairs] : {std::pair<const char*, int64_t>{"dragon.obj", 20}, {"mug.off", 10},
                                    {"venus.off", 44}}) {
    const SelfIntersections x = find_self_intersections(read_mesh((dir / "meshes" / name).string()).mesh);
    EXPECT_EQ(x.pairs, pairs) << name;
    EXPECT_EQ(x.pairs_within_components, pairs) << name;
  }
}

// The pairs the BVH finds are those of all pairs tested exactly (no broad-phase miss).
std::vector<std::array<int32_t, 2>> brute_force_pairs(const TriangleMesh& m) {
  std::vector<std::array<int32_t, 2>> out;
  for (int32_t s = 0; s < static_cast<int32_t>(m.triangles.size()); ++s) {
    for (int32_t t = s + 1; t < static_cast<int32_t>(m.triangles.size()); ++t) {
      const auto& a = m.triangles[s];
      const auto& b = m.triangles[t];
      const Vec3 p[3] = {m.vertices[a[0]], m.vertices[a[1]], m.vertices[a[2]]};
      const Vec3 q[3] = {m.vertices[b[0]], m.vertices[b[1]], m.vertices[b[2]]};
      const int32_t i[3] = {a[0], a[1], a[2]}, j[3] = {b[0], b[1], b[2]};
      if (triangles_intersect_improperly(p, i, q, j)) out.push_back({s, t});
    }
  }
  return out;
}

TEST(SelfIntersections, TwoOverlappingCubesListTheirPairs) {
  const TriangleMesh m = test::concatenated(test::cube(), test::translated(test::cube(), {0.5, 0.5, 0.5}));
  SelfIntersectionOptions options;
  options.max_listed = 1000;
  const SelfIntersections x = find_self_intersections(m, options);
  const auto expected = brute_force_pairs(m);
  EXPECT_EQ(x.first_pairs, expected);
  EXPECT_EQ(x.pairs, static_cast<int64_t>(expected.size()));
  EXPECT_GT(x.pairs, 0);
  EXPECT_EQ(x.pairs_within_components, 0);
  EXPECT_EQ(x.pairs_between_components, x.pairs);
  for (const auto& p : x.first_pairs) {
    EXPECT_LT(p[0], 12);
    EXPECT_GE(p[1], 12);
  }
  // A's face x = 1, triangle (1, 6, 5), crosses B's face y = 0.5, triangle 12 + (0, 1, 5),
  // along x = 1, y = 0.5, 0.5 < z < 1.
  EXPECT_NE(std::find(expected.begin(), expected.end(), std::array<int32_t, 2>{7, 16}), expected.end());

  const MeshReport r = validate_mesh(m);
  EXPECT_EQ(r.self_intersecting_pairs, x.pairs);
  EXPECT_EQ(r.self_intersecting_pairs_between_components, x.pairs);
  ASSERT_EQ(r.first_self_intersecting_pairs.size(), static_cast<size_t>(MeshReport::kMaxListed));
  for (int k = 0; k < MeshReport::kMaxListed; ++k) EXPECT_EQ(r.first_self_intersecting_pairs[k], expected[k]);
  EXPECT_FALSE(r.usable());
  EXPECT_TRUE(r.usable(PrepareOptions{true}));
  EXPECT_FALSE(r.nesting_checked);  // components intersect: no nesting
  const auto problems = r.problems();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].rfind("self-intersecting: " + std::to_string(x.pairs) + " triangle pairs (0 within a "
                              "component, " + std::to_string(x.pairs) + " between components), first at triangles " +
                                  std::to_string(expected[0][0]) + "-" + std::to_string(expected[0][1]),
                              0),
            0u)
      << problems[0];
  EXPECT_TRUE(r.problems(PrepareOptions{true}).empty());
  EXPECT_THROW(prepare_mesh(m), InvalidInputError);
  const PreparedMesh prepared = prepare_mesh(m, PrepareOptions{true});
  EXPECT_FALSE(prepared.flipped);
}

TEST(SelfIntersections, OverlappingSpheresAgreeWithBruteForceAndThreads) {
  const TriangleMesh a = test::make_jittered_icosphere(1.0, 2, 0.2, 3);
  const TriangleMesh m = test::concatenated(a, test::translated(test::make_icosphere(0.8, 2), {0.9, 0.3, 0.1}));
  SelfIntersectionOptions options;
  options.max_listed = 1 << 20;
  SelfIntersections one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = find_self_intersections(m, options);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = find_self_intersections(m, options);
  }
  EXPECT_EQ(one.first_pairs, brute_force_pairs(m));
  EXPECT_EQ(one.first_pairs, two.first_pairs);
  EXPECT_GT(one.pairs, 0);
  // The broad phase visits every pair of overlapping (closed) boxes once: as many as a
  // brute force over all pairs counts, on one thread and on two.
  int64_t overlapping = 0;
  for (size_t s = 0; s < m.triangles.size(); ++s) {
    for (size_t t = s + 1; t < m.triangles.size(); ++t) {
      bool apart = false;
      for (int axis = 0; axis < 3 && !apart; ++axis) {
        double lo_s = INFINITY, hi_s = -INFINITY, lo_t = INFINITY, hi_t = -INFINITY;
        for (int k = 0; k < 3; ++k) {
          lo_s = std::min(lo_s, m.vertices[m.triangles[s][k]][axis]);
          hi_s = std::max(hi_s, m.vertices[m.triangles[s][k]][axis]);
          lo_t = std::min(lo_t, m.vertices[m.triangles[t][k]][axis]);
          hi_t = std::max(hi_t, m.vertices[m.triangles[t][k]][axis]);
        }
        apart = hi_s < lo_t || hi_t < lo_s;
      }
      overlapping += apart ? 0 : 1;
    }
  }
  EXPECT_EQ(one.candidate_pairs, overlapping);
  EXPECT_EQ(two.candidate_pairs, overlapping);
}

TEST(SelfIntersections, FoldWithinOneComponent) {
  // A vertex of the cube pushed through the opposite face: one shell crossing itself.
  TriangleMesh m = test::cube();
  m.vertices[6] = {-0.5, 0.5, 0.5};
  const SelfIntersections x = find_self_intersections(m);
  EXPECT_GT(x.pairs, 0);
  EXPECT_EQ(x.pairs_within_components, x.pairs);
}

// ---- shells and nesting -------------------------------------------------------------------

TEST(ShellNesting, SphereInSphereBothOutwardIsRefused) {
  const TriangleMesh m = test::concatenated(test::make_icosphere(2.0, 2), test::make_icosphere(1.0, 2));
  const MeshReport r = validate_mesh(m);
  EXPECT_EQ(r.self_intersecting_pairs, 0);
  EXPECT_TRUE(r.nesting_checked);
  EXPECT_EQ(r.max_nesting_depth, 1);
  EXPECT_EQ(r.cavities, 1);
  EXPECT_EQ(r.wrongly_facing_shells, 1);
  EXPECT_EQ(r.first_wrongly_facing_shells, std::vector<int32_t>{320});
  EXPECT_EQ(r.first_wrongly_facing_depths, std::vector<int32_t>{1});
  EXPECT_FALSE(r.usable());
  EXPECT_FALSE(r.usable(PrepareOptions{true}));
  const auto problems = r.problems();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0],
            "wrongly facing: 1 shell faces against its nesting (outermost shells outward, cavities inward), "
            "first: the shell of triangle 320 (depth 1, should face inward)");
  EXPECT_THROW(prepare_mesh(m), InvalidInputError);
  EXPECT_THROW(prepare_mesh(m, PrepareOptions{true}), InvalidInputError);
}

TEST(ShellNesting, CavityFacingInwardIsAccepted) {
  const TriangleMesh m =
      test::concatenated(test::make_icosphere(2.0, 2), reversed_mesh(test::make_icosphere(1.0, 2)));
  const MeshReport r = validate_mesh(m);
  EXPECT_TRUE(r.nesting_checked);
  EXPECT_EQ(r.cavities, 1);
  EXPECT_EQ(r.wrongly_facing_shells, 0);
  EXPECT_TRUE(r.usable());
  EXPECT_FALSE(prepare_mesh(m).flipped);
  // The whole thing inside-out is an inverted mesh: flipped, not refused.
  const TriangleMesh inverted = reversed_mesh(m);
  const MeshReport ri = validate_mesh(inverted);
  EXPECT_EQ(ri.wrongly_facing_shells, 0);
  EXPECT_TRUE(ri.usable());
  EXPECT_TRUE(prepare_mesh(inverted).flipped);
}

TEST(ShellNesting, IslandInCavityAndSideBySide) {
  // Shells at depths 0, 1, 2 (outward, inward, outward), and a separate ball beside them.
  TriangleMesh m = test::concatenated(test::make_icosphere(3.0, 2), reversed_mesh(test::make_icosphere(2.0, 2)));
  m = test::concatenated(m, test::make_icosphere(1.0, 2));
  m = test::concatenated(m, test::translated(test::make_box({1, 1, 1}, 2), {10, 0, 0}));
  const TriangleComponents c = triangle_components(m);
  ASSERT_EQ(c.count, 4);
  const ShellNesting n = shell_nesting(m, c);
  EXPECT_TRUE(n.defined);
  EXPECT_EQ(n.depth, (std::vector<int32_t>{0, 1, 2, 0}));
  EXPECT_TRUE(n.wrongly_facing.empty());
  EXPECT_EQ(n.max_depth, 2);
  EXPECT_TRUE(validate_mesh(m).usable());
  // The island facing inward is wrong.
  TriangleMesh bad = test::concatenated(test::make_icosphere(3.0, 2), reversed_mesh(test::make_icosphere(2.0, 2)));
  bad = test::concatenated(bad, reversed_mesh(test::make_icosphere(1.0, 2)));
  const ShellNesting nb = shell_nesting(bad, triangle_components(bad));
  EXPECT_EQ(nb.wrongly_facing, std::vector<int32_t>{2});
  EXPECT_FALSE(nb.inside_out);
}

TEST(ShellNesting, AxisAlignedBoxesNestThroughDegenerateRays) {
  // Box faces are axis-aligned grids: the parity rays must not be fooled by edges in them.
  const TriangleMesh m =
      test::concatenated(test::make_box({2, 2, 2}, 4), reversed_mesh(test::make_box({1, 1, 1}, 2)));
  const MeshReport r = validate_mesh(m);
  EXPECT_TRUE(r.nesting_checked);
  EXPECT_EQ(r.cavities, 1);
  EXPECT_TRUE(r.usable());
}

}  // namespace
}  // namespace medial
