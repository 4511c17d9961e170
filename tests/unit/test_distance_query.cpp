// DistanceQuery against independent brute force on random points inside and outside, and the
// candidate lists' containment (docs/distance.md; docs/detection.md, "Candidate lists").
#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <functional>
#include <random>
#include <string>
#include <thread>

#include "medial/distance/distance_query.h"
#include "medial/sample/medial_points.h"
#include "support/analytic_shapes.h"
#include "support/oracles.h"

namespace medial::test {
namespace {

struct Shape {
  const char* name;
  TriangleMesh mesh;
};

std::vector<Shape> shapes() {
  return {{"box", make_box({1.0, 0.7, 0.4}, 6)},
          {"ellipsoid", make_ellipsoid(1.0, 0.75, 0.5, 3)},
          {"wall", make_cylindrical_wall(0.6, 1.0, 1.2, 48, 6, 3)},
          {"non_convex", make_non_convex_solid(1.0, 0.4, 0.6, 6)},
          {"icosphere", make_icosphere(0.8, 3)}};
}

std::vector<Vec3> random_points(const BoundingBox& box, size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  const Vec3 lo = box.min - box.extent() * 0.2;
  const Vec3 hi = box.max + box.extent() * 0.2;
  std::uniform_real_distribution<double> ux(lo.x, hi.x), uy(lo.y, hi.y), uz(lo.z, hi.z);
  std::vector<Vec3> pts(n);
  for (Vec3& p : pts) p = {ux(rng), uy(rng), uz(rng)};
  return pts;
}

TEST(DistanceQuery, AgreesWithBruteForceOnRandomPointsInsideAndOutside) {
  for (const Shape& shape : shapes()) {
    const DistanceQuery query(shape.mesh);
    const double scale = query.bbox().diagonal();
    const std::vector<Vec3> pts = random_points(query.bbox(), 3000, 7);
    const std::vector<ClosestPoint> batch = query.closest_points(pts);
    size_t inside = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      const BruteForceClosest bf = brute_force_closest(shape.mesh, pts[i]);
      const ClosestPoint cp = query.closest_point(pts[i]);
      ASSERT_NEAR(cp.distance, bf.distance, 1e-13 * scale) << shape.name << " point " << i;
      ASSERT_LT(distance(cp.point, bf.foot), 1e-12 * scale) << shape.name << " point " << i;
      ASSERT_EQ(cp.inside, brute_force_inside(shape.mesh, pts[i])) << shape.name << " point " << i;
      ASSERT_EQ(cp.inside, query.inside_by_parity(pts[i])) << shape.name << " point " << i;
      // The batch and the warm-started forms give the very same answer.
      ASSERT_EQ(batch[i].distance, cp.distance);
      ASSERT_EQ(batch[i].triangle, cp.triangle);
      const ClosestPoint warm = query.closest_point(pts[i], static_cast<int32_t>(i % shape.mesh.triangles.size()));
      ASSERT_EQ(warm.distance, cp.distance);
      ASSERT_EQ(warm.triangle, cp.triangle);
      inside += cp.inside ? 1 : 0;
    }
    EXPECT_GT(inside, 200u) << shape.name;
    EXPECT_LT(inside, pts.size() - 200) << shape.name;
  }
}

TEST(DistanceQuery, ReportsTheClosestFeature) {
  const TriangleMesh box = make_box({1.0, 1.0, 1.0}, 1);
  const DistanceQuery query(box);
  const ClosestPoint face = query.closest_point({0.2, 0.1, 3.0});
  EXPECT_EQ(face.feature, Feature::Face);
  EXPECT_DOUBLE_EQ(face.distance, 2.0);
  EXPECT_FALSE(face.inside);
  const ClosestPoint edge = query.closest_point({2.0, 0.3, 2.0});
  EXPECT_EQ(edge.feature, Feature::Edge);
  EXPECT_NEAR(edge.distance, std::sqrt(2.0), 1e-15);
  EXPECT_DOUBLE_EQ(edge.point.y, 0.3);
  EXPECT_LT(edge.feature_vertices[0], edge.feature_vertices[1]);
  const ClosestPoint vertex = query.closest_point({2.0, 2.0, 2.0});
  EXPECT_EQ(vertex.feature, Feature::Vertex);
  EXPECT_EQ(vertex.point, (Vec3{1.0, 1.0, 1.0}));
  EXPECT_EQ(box.vertices[static_cast<size_t>(vertex.feature_vertices[0])], (Vec3{1.0, 1.0, 1.0}));
  const ClosestPoint centre = query.closest_point({0.0, 0.0, 0.25});
  EXPECT_TRUE(centre.inside);
  EXPECT_DOUBLE_EQ(centre.distance, 0.75);
}

// closest_point_on() rebuilds a closest point from its triangle bit for bit (the lattice
// sampler shares feet between blocks that way), on random points and on points whose foot
// is an edge or a vertex, where the inside test takes the pseudo-normal path.
TEST(DistanceQuery, ClosestPointOnRebuildsTheClosestPointBitForBit) {
  for (const Shape& shape : shapes()) {
    const DistanceQuery query(shape.mesh);
    std::vector<Vec3> pts = random_points(query.bbox(), 2000, 17);
    for (const auto& tri : shape.mesh.triangles) {
      const Vec3& a = shape.mesh.vertices[static_cast<size_t>(tri[0])];
      const Vec3& b = shape.mesh.vertices[static_cast<size_t>(tri[1])];
      pts.push_back(a * 1.1);                // outside, near a vertex
      pts.push_back((a + b) * 0.5 * 0.97);   // near an edge's midpoint, mostly inside
    }
    size_t features[3] = {0, 0, 0};
    for (const Vec3& p : pts) {
      const ClosestPoint cp = query.closest_point(p);
      const ClosestPoint again = query.closest_point_on(p, cp.triangle);
      ASSERT_EQ(again.point, cp.point) << shape.name;
      ASSERT_EQ(again.distance, cp.distance) << shape.name;  // == on doubles: bit for bit
      ASSERT_EQ(again.triangle, cp.triangle) << shape.name;
      ASSERT_EQ(again.feature, cp.feature) << shape.name;
      ASSERT_EQ(again.feature_vertices, cp.feature_vertices) << shape.name;
      ASSERT_EQ(again.inside, cp.inside) << shape.name;
      ++features[static_cast<size_t>(cp.feature)];
    }
    // Every kind of foot was rebuilt (vertex, edge and face feet all occur).
    for (const size_t n : features) EXPECT_GT(n, 0u) << shape.name;
  }
}

// A candidate list is every triangle within its radius, in ascending (distance, index):
// the order the scans' early exit and the prunes' prefixes rely on. Lists from a few
// triangles to the whole mesh, including the icosphere's centre, where all 1,280 triangles
// lie within rounding of one distance (the sort's buckets then hold many keys each), and
// ties of bit-equal distances (the box's centre, the triangles around a nearest vertex).
TEST(DistanceQuery, CandidateListsHoldEveryTriangleInTheBallNearestFirst) {
  for (const Shape& shape : shapes()) {
    const DistanceQuery query(shape.mesh);
    std::vector<Vec3> centres = random_points(query.bbox(), 60, 23);
    centres.push_back(query.bbox().center());
    centres.push_back(shape.mesh.vertices[0] * 0.9);
    CandidateSet set;
    size_t long_lists = 0;
    for (const Vec3& c : centres) {
      const ClosestPoint cc = query.closest_point(c);
      for (const double reach : {0.02, 0.2, 5.0}) {
        const double radius = cc.distance + reach * query.bbox().longest_side();
        ASSERT_TRUE(query.candidates(c, radius, 1000000, set));
        std::vector<std::pair<double, int32_t>> listed;
        for (size_t k = 0; k < set.size(); ++k) listed.emplace_back(set.distances[k], set.triangles[k]);
        ASSERT_TRUE(std::adjacent_find(listed.begin(), listed.end(), [](const auto& a, const auto& b) {
                      return !(a < b);
                    }) == listed.end())
            << shape.name << ": not strictly ascending (distance, index)";
        // Brute force: each triangle's exact distance, inside the radius (the list pads it
        // by a rounding margin, so only triangles clearly outside may be missing).
        size_t inside = 0;
        for (size_t t = 0; t < shape.mesh.triangles.size(); ++t) {
          const auto& tri = shape.mesh.triangles[t];
          const TrianglePoint tp = closest_point_on_triangle(c, shape.mesh.vertices[static_cast<size_t>(tri[0])],
                                                             shape.mesh.vertices[static_cast<size_t>(tri[1])],
                                                             shape.mesh.vertices[static_cast<size_t>(tri[2])]);
          const double d = distance(tp.point, c);
          const bool in_list =
              std::binary_search(listed.begin(), listed.end(), std::make_pair(d, static_cast<int32_t>(t)));
          if (d <= radius) {
            ++inside;
            ASSERT_TRUE(in_list) << shape.name << " triangle " << t;
          } else if (d > radius * (1.0 + 1e-9)) {
            ASSERT_FALSE(in_list) << shape.name << " triangle " << t;
          }
        }
        ASSERT_GE(set.size(), inside);
        if (set.size() >= 32) ++long_lists;
      }
    }
    EXPECT_GT(long_lists, 30u) << shape.name;
  }
}

// The range query stops its walk once a list passes its cap: the verdict must still be the
// full list's (refused exactly when it holds more than max_count triangles), and an accepted
// list the full one, at caps just below, at and above each list's length.
TEST(DistanceQuery, ACandidateListIsRefusedExactlyWhenItPassesItsCap) {
  for (const Shape& shape : shapes()) {
    const DistanceQuery query(shape.mesh);
    const std::vector<Vec3> centres = random_points(query.bbox(), 40, 31);
    CandidateSet full, capped;
    size_t refused = 0, accepted = 0;
    for (const Vec3& c : centres) {
      const ClosestPoint cc = query.closest_point(c);
      for (const double reach : {0.02, 0.2, 5.0}) {
        const double radius = cc.distance + reach * query.bbox().longest_side();
        ASSERT_TRUE(query.candidates(c, radius, 1000000, full));
        const size_t n = full.size();
        for (const size_t cap : {size_t{0}, n / 2, n - 1, n, n + 1, n + 8}) {
          if (cap >= 1000000) continue;
          const bool ok = query.candidates(c, radius, cap, capped);
          ASSERT_EQ(ok, n <= cap) << shape.name << ": " << n << " triangles, cap " << cap;
          if (ok) {
            ASSERT_EQ(capped.triangles, full.triangles) << shape.name;
            ASSERT_EQ(capped.distances, full.distances) << shape.name;
            ++accepted;
          } else {
            ++refused;
          }
        }
      }
    }
    EXPECT_GT(refused, 100u) << shape.name;
    EXPECT_GT(accepted, 100u) << shape.name;
  }
}

// The prune's cone test without a list (DistanceQuery::normals_within_cone, which accepts
// whole BVH children by their normal cones) against the list it stands for: the verdict of
// testing each triangle of candidates(c, c_foot, reach) against the foot triangle's normal.
// Each ball is also tested at angles just above and below its list's widest normal, where
// a child accepted wrongly, or a margin on the wrong side, would flip the verdict.
TEST(DistanceQuery, TheConeTestWithoutAListGivesTheListsVerdict) {
  std::vector<Shape> solids = shapes();
  solids.push_back({"icosphere_6", make_icosphere(0.8, 6)});  // 81,920 triangles: deep trees, wide children
  solids.push_back({"ellipsoid_5", make_ellipsoid(1.0, 0.6, 0.35, 5)});
  for (const Shape& shape : solids) {
    const DistanceQuery query(shape.mesh);
    const std::vector<Vec3> centres = random_points(query.bbox(), 150, 41);
    const double L = query.bbox().longest_side();
    CandidateSet list;
    size_t within = 0, outside = 0, near_edge = 0;
    for (const Vec3& c : centres) {
      const ClosestPoint cc = query.closest_point(c);
      if (!cc.inside) continue;
      for (const double reach : {0.003, 0.02, 0.1}) {
        ASSERT_TRUE(query.candidates(c, cc, reach * L, 10000000, list));
        const Vec3& axis = query.face_normals()[static_cast<size_t>(cc.triangle)];
        double widest_cos = 1.0;
        for (const int32_t t : list.triangles) {
          widest_cos = std::min(widest_cos, dot(query.face_normals()[static_cast<size_t>(t)], axis));
        }
        const auto list_verdict = [&](double angle) { return widest_cos >= std::cos(angle) + 1e-12; };
        for (const double angle : {0.05, 0.3, 0.6}) {
          const bool expected = list_verdict(angle);
          ASSERT_EQ(query.normals_within_cone(c, cc, reach * L, angle), expected)
              << shape.name << " reach " << reach << " angle " << angle;
          (expected ? within : outside) += 1;
        }
        const double widest = std::acos(std::max(-1.0, std::min(1.0, widest_cos)));
        if (widest > 1e-3 && widest < 1.4) {
          for (const double angle : {widest * (1.0 + 1e-7), widest * (1.0 - 1e-7)}) {
            ASSERT_EQ(query.normals_within_cone(c, cc, reach * L, angle), list_verdict(angle))
                << shape.name << " reach " << reach << " at the list's widest normal " << widest;
          }
          ++near_edge;
        }
      }
    }
    EXPECT_GT(within, 20u) << shape.name;
    EXPECT_GT(outside, 20u) << shape.name;
    // Flat-faced solids have no widest normal strictly between 0 and 1.4 rad to probe.
    const std::string name = shape.name;
    if (name != "box" && name != "non_convex") {
      EXPECT_GT(near_edge, 20u) << name;
    }
  }
}

// Candidate lists (docs/detection.md): the candidate set of a ball holds the closest triangle of each of its
// points.
TEST(DistanceQuery, CandidateSetsOfABallGiveExactClosestPoints) {
  for (const Shape& shape : shapes()) {
    const DistanceQuery query(shape.mesh);
    const std::vector<Vec3> centres = random_points(query.bbox(), 200, 11);
    std::mt19937 rng(5);
    std::normal_distribution<double> gauss;
    CandidateSet set;
    for (const Vec3& c : centres) {
      const double rho = 0.05 * query.bbox().longest_side();
      const ClosestPoint cc = query.closest_point(c);
      if (!query.candidates(c, cc.distance + 2.0 * rho, 100000, set)) FAIL();
      ASSERT_TRUE(std::is_sorted(set.distances.begin(), set.distances.end()));
      for (int k = 0; k < 20; ++k) {
        Vec3 dir{gauss(rng), gauss(rng), gauss(rng)};
        dir = normalized(dir);
        const Vec3 p = c + dir * (rho * std::uniform_real_distribution<double>(0.0, 1.0)(rng));
        const ClosestPoint full = query.closest_point(p);
        const ClosestPoint listed = query.closest_point(p, set);
        ASSERT_EQ(listed.distance, full.distance) << shape.name;
        ASSERT_EQ(listed.triangle, full.triangle) << shape.name;
        ASSERT_EQ(listed.inside, full.inside) << shape.name;
        // The emptiness test agrees with the distance, over the set and over the BVH.
        for (const double f : {0.999, 0.999999, 1.000001, 1.001}) {
          const double r = full.distance * f;
          ASSERT_EQ(query.closer_than(p, r), full.distance < r) << shape.name;
          ASSERT_EQ(query.closer_than(p, r, &set), full.distance < r) << shape.name;
        }
      }
    }
    // A too-small cap reports the overflow.
    const Vec3 c = query.bbox().center();
    EXPECT_FALSE(query.candidates(c, 10.0 * query.bbox().diagonal(), 3, set));
  }
}

// The witness-tested set of a ball (c, reach): still exact for every point of the ball,
// boundary included, where the witness bound is tightest; never larger than the plain
// set (docs/detection.md, "Candidate lists"); and much smaller next to a flat face, where the plain radius
// keeps a cap of radius sqrt(4 D reach) around B(c) and the witness test about 2 reach plus a triangle.
TEST(DistanceQuery, WitnessCandidateSetsAreExactAndTighter) {
  for (const Shape& shape : shapes()) {
    const DistanceQuery query(shape.mesh);
    const std::vector<Vec3> centres = random_points(query.bbox(), 150, 13);
    std::mt19937 rng(9);
    std::normal_distribution<double> gauss;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    CandidateSet set;
    CandidateSet plain;
    for (const double rel : {0.01, 0.05, 0.2}) {
      const double reach = rel * query.bbox().longest_side();
      for (const Vec3& c : centres) {
        const ClosestPoint cc = query.closest_point(c);
        ASSERT_TRUE(query.candidates(c, cc, reach, 100000, set));
        ASSERT_TRUE(query.candidates(c, cc.distance + 2.0 * reach, 100000, plain));
        ASSERT_TRUE(std::is_sorted(set.distances.begin(), set.distances.end()));
        ASSERT_LE(set.size(), plain.size());
        std::vector<int32_t> a = set.triangles, b = plain.triangles;
        std::sort(a.begin(), a.end());
        std::sort(b.begin(), b.end());
        ASSERT_TRUE(std::includes(b.begin(), b.end(), a.begin(), a.end()));

        for (int k = 0; k < 12; ++k) {
          const Vec3 dir = normalized(Vec3{gauss(rng), gauss(rng), gauss(rng)});
          // Half the points on the ball's sphere, where q = c + u has |u| = reach exactly.
          const double len = k % 2 == 0 ? reach : reach * unit(rng);
          const Vec3 p = c + dir * len;
          const ClosestPoint full = query.closest_point(p);
          const ClosestPoint listed = query.closest_point(p, set);
          ASSERT_EQ(listed.distance, full.distance) << shape.name << " reach " << rel;
          ASSERT_EQ(listed.triangle, full.triangle) << shape.name << " reach " << rel;
          ASSERT_EQ(listed.inside, full.inside) << shape.name;
          for (const double f : {0.999999, 1.000001}) {
            const double r = full.distance * f;
            ASSERT_EQ(query.closer_than(p, r, &set), full.distance < r) << shape.name;
          }
        }
      }
    }
  }
  // Next to a face of a finely meshed box: the witness set is a small fraction of the plain one.
  const TriangleMesh box = make_box({1.0, 1.0, 1.0}, 40);
  const DistanceQuery query(box);
  const Vec3 c{0.0, 0.0, 0.6};  // 0.4 below the top face, 1.6 from the bottom one
  const ClosestPoint cc = query.closest_point(c);
  CandidateSet set;
  CandidateSet plain;
  ASSERT_TRUE(query.candidates(c, cc, 0.05, 1000000, set));
  ASSERT_TRUE(query.candidates(c, cc.distance + 0.1, 1000000, plain));
  // Plain: the top face within sqrt(0.5^2 - 0.4^2) = 0.3 of B(c), area 0.28; witness:
  // |y - B(c)| <= 2 reach = 0.1 plus a triangle (0.07), area 0.09 (measured: 64 of 270).
  EXPECT_LT(set.size() * 3, plain.size()) << set.size() << " of " << plain.size();
}

// QueryCounts fields as an array, in declaration order, for field-by-field comparisons.
std::array<int64_t, 5> fields(const QueryCounts& q) {
  return {q.closest_bvh, q.closest_list, q.emptiness_bvh, q.emptiness_list, q.candidate_lists};
}

// Proves each query entry point is counted exactly once, in its own field and in no other:
// closest_point over the BVH with and without a hint, over a CandidateSet, closer_than over
// the BVH and over a set, and candidates() with and without the witness.
TEST(QueryCounts, EachQueryKindCountsOnceInItsOwnField) {
  const TriangleMesh mesh = make_box({1.0, 0.7, 0.4}, 4);
  const DistanceQuery query(mesh);
  const Vec3 p{0.1, 0.05, 0.02};
  const ClosestPoint cp = query.closest_point(p);  // warm this thread's counter
  CandidateSet set;
  ASSERT_TRUE(query.candidates(p, cp.distance + 0.1, 100000, set));
  CandidateSet witnessed;
  // Field index: 0 closest_bvh, 1 closest_list, 2 emptiness_bvh, 3 emptiness_list, 4 candidate_lists.
  struct Kind {
    const char* name;
    size_t field;
    std::function<void()> call;
  };
  const std::vector<Kind> kinds = {
      {"closest_point(p)", 0, [&] { query.closest_point(p); }},
      {"closest_point(p, hint)", 0, [&] { query.closest_point(p, cp.triangle); }},
      {"closest_point(p, set)", 1, [&] { query.closest_point(p, set); }},
      {"closer_than(p, r)", 2, [&] { query.closer_than(p, 2.0 * cp.distance); }},
      {"closer_than(p, r) (empty ball)", 2, [&] { query.closer_than(p, 0.5 * cp.distance); }},
      {"closer_than(p, r, &set)", 3, [&] { query.closer_than(p, 2.0 * cp.distance, &set); }},
      {"candidates(c, r)", 4, [&] { query.candidates(p, cp.distance + 0.1, 100000, set); }},
      {"candidates(c, r) (overflow)", 4, [&] { query.candidates(p, 10.0, 3, set); }},
      {"candidates(c, B(c), reach)", 4, [&] { query.candidates(p, cp, 0.05, 100000, witnessed); }},
  };
  for (const Kind& kind : kinds) {
    const QueryCounts before = query.counts();
    kind.call();
    const QueryCounts after = query.counts();
    const std::array<int64_t, 5> d = fields(after - before);
    for (size_t f = 0; f < d.size(); ++f) {
      EXPECT_EQ(d[f], f == kind.field ? 1 : 0) << kind.name << ", field " << f;
    }
    EXPECT_EQ((after - before).total(), 1) << kind.name;
  }
  // The hint form with an invalid hint falls back to the plain BVH query: still one count.
  const QueryCounts before = query.counts();
  query.closest_point(p, -1);
  EXPECT_EQ(fields(query.counts() - before), (std::array<int64_t, 5>{1, 0, 0, 0, 0}));
}

// Proves the per-thread counters lose nothing under concurrency: N BVH queries from a
// parallel loop (2 threads, so at least one worker thread besides this one may count) add
// exactly N to closest_bvh and nothing elsewhere, whichever threads ran them; and a
// worker's counts stay in the sum (they are read while the arena's threads are alive and
// again after the arena is gone).
TEST(QueryCounts, ParallelBvhQueriesAreAllCounted) {
  const TriangleMesh mesh = make_ellipsoid(1.0, 0.75, 0.5, 2);
  const DistanceQuery query(mesh);
  const std::vector<Vec3> pts = random_points(query.bbox(), 20000, 13);
  const QueryCounts before = query.counts();
  std::atomic<int64_t> calls{0};
  {
    tbb::task_arena arena(2);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, pts.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          query.closest_point(pts[i]);
          calls.fetch_add(1, std::memory_order_relaxed);
        }
      });
    });
    const QueryCounts during = query.counts() - before;
    EXPECT_EQ(during.closest_bvh, static_cast<int64_t>(pts.size()));
  }
  const QueryCounts d = query.counts() - before;
  ASSERT_EQ(calls.load(), static_cast<int64_t>(pts.size()));
  EXPECT_EQ(d.closest_bvh, static_cast<int64_t>(pts.size()));
  EXPECT_EQ(d.total(), static_cast<int64_t>(pts.size()));
}

// Proves a counting copy shares the mesh and answers bit for bit the same, while each object
// counts only its own queries: what lets two runs on one mesh report their own costs.
TEST(QueryCounts, ACountingCopyCountsApartAndAnswersTheSame) {
  const TriangleMesh mesh = make_ellipsoid(1.0, 0.75, 0.5, 2);
  const DistanceQuery query(mesh);
  const DistanceQuery copy = query.counting_copy();
  EXPECT_EQ(&copy.mesh(), &query.mesh());  // shared, not copied
  const std::vector<Vec3> pts = random_points(query.bbox(), 200, 5);
  for (const Vec3& p : pts) {
    const ClosestPoint a = query.closest_point(p);
    const ClosestPoint b = copy.closest_point(p);
    EXPECT_EQ(a.point, b.point);
    EXPECT_EQ(a.distance, b.distance);
    EXPECT_EQ(a.triangle, b.triangle);
    EXPECT_EQ(a.inside, b.inside);
  }
  copy.closer_than(pts[0], 0.1);
  EXPECT_EQ(fields(query.counts()), (std::array<int64_t, 5>{200, 0, 0, 0, 0}));
  EXPECT_EQ(fields(copy.counts()), (std::array<int64_t, 5>{200, 0, 1, 0, 0}));
}

// Proves two pipeline runs at once on one DistanceQuery each report their own queries: run
// side by side (two threads, each run single-threaded in an arena of its own, so that its
// counts are its alone to decide), each run's counts equal those of the same run alone.
// A process-wide counter would give each run the sum of both.
TEST(QueryCounts, ConcurrentRunsOnOneMeshCountTheirOwnQueries) {
  const TriangleMesh mesh = make_box({1.0, 0.7, 0.4}, 2);
  const DistanceQuery query(mesh);
  auto run = [&](int32_t resolution) {
    MedialPointsOptions options;
    options.resolution = resolution;
    tbb::task_arena arena(1);
    return arena.execute([&] { return find_medial_points(query, options); });
  };
  auto total = [](const MedialPointsResult& r) { return r.queries.detect.total() + r.queries.retract.total(); };
  const int64_t alone_a = total(run(24));
  const int64_t alone_b = total(run(32));
  ASSERT_GT(alone_a, 0);
  ASSERT_NE(alone_a, alone_b);
  MedialPointsResult a, b;
  std::thread other([&] { b = run(32); });
  a = run(24);
  other.join();
  EXPECT_EQ(total(a), alone_a);
  EXPECT_EQ(total(b), alone_b);
  EXPECT_EQ(fields(query.counts()), (std::array<int64_t, 5>{0, 0, 0, 0, 0}));  // the runs count on copies
}

TEST(ClosestPointOnTriangle, MatchesTheIndependentOracle) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 20000; ++i) {
    const Vec3 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)}, c{u(rng), u(rng), u(rng)};
    const Vec3 p{u(rng), u(rng), u(rng)};
    const TrianglePoint tp = closest_point_on_triangle(p, a, b, c);
    const PointTriangleClosest oracle = point_triangle_closest(p, a, b, c);
    ASSERT_NEAR(distance(tp.point, p), oracle.distance, 1e-12);
  }
}

}  // namespace
}  // namespace medial::test
