// The four-at-a-time point-triangle distances (src/distance/triangle_lanes.h) against the
// scalar closest_point_on_triangle(), bit for bit, on both builds of the kernels; and the
// list scans against a scalar scan of the same set.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "distance/triangle_lanes.h"
#include "medial/distance/distance_query.h"
#include "support/analytic_shapes.h"

namespace medial::test {
namespace {

using detail::kGroupDoubles;
using detail::kLanes;

struct Triangle {
  Vec3 a, b, c;
};

double scalar_squared_distance(const Vec3& p, const Triangle& t) {
  return squared_norm(closest_point_on_triangle(p, t.a, t.b, t.c).point - p);
}

bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

// Every build this CPU runs (portable, AVX2, AVX-512), each against the scalar reference.
std::vector<const detail::LaneKernels*> kernels() { return detail::supported_lane_kernels(); }

// The range test of candidate lists (RangeTest), lane by lane, against the scalar test it
// replaced, bit for bit in d and exactly in the verdict, with thresholds placed at the
// data's own values so that both verdicts occur and ties are met.
TEST(TriangleLanes, RangeTestMatchesTheScalarTest) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Triangle> triangles;
  for (int i = 0; i < 203; ++i) {  // not a multiple of 4: the padded lanes too
    triangles.push_back({Vec3{u(rng), u(rng), u(rng)}, Vec3{u(rng), u(rng), u(rng)}, Vec3{u(rng), u(rng), u(rng)}});
  }
  std::vector<double> lanes;
  for (size_t i = 0; i < triangles.size(); ++i) {
    detail::append_lane(lanes, i, detail::triangle_rows(triangles[i].a, triangles[i].b, triangles[i].c, Vec3{}));
  }
  detail::pad_lanes(lanes, triangles.size());
  const size_t groups = lanes.size() / kGroupDoubles;
  std::vector<double> d(groups * kLanes);
  std::vector<int64_t> pass(groups * kLanes);
  size_t passed = 0, failed = 0;
  for (int j = 0; j < 40; ++j) {
    const Vec3 c{2.0 * u(rng), 2.0 * u(rng), 2.0 * u(rng)};
    detail::RangeTest test;
    test.witness = j % 4 != 0;
    test.s = c + Vec3{u(rng), u(rng), u(rng)} * 0.5;
    test.margin = 1e-9;
    test.reach = 0.05 + 0.2 * (u(rng) + 1.0);
    // A threshold equal to one triangle's own squared distance: the <= must hold there.
    test.radius2 = scalar_squared_distance(c, triangles[static_cast<size_t>(j) % triangles.size()]);
    test.witness_d2 = squared_norm(c - test.s);
    for (const detail::LaneKernels* k : kernels()) {
      k->range_test(c, test, lanes.data(), groups, d.data(), pass.data());
      for (size_t i = 0; i < triangles.size(); ++i) {
        const double d2 = scalar_squared_distance(c, triangles[i]);
        const double dist = std::sqrt(d2);
        bool expected = d2 <= test.radius2;
        if (expected && test.witness) {
          double far2 = 0.0;
          for (const Vec3& v : {triangles[i].a, triangles[i].b, triangles[i].c}) {
            far2 = std::max(far2, squared_norm(v - test.s));
          }
          const double near = std::max(0.0, dist - test.margin);
          expected = near * near - test.witness_d2 <= 2.0 * test.reach * (std::sqrt(far2) + test.margin);
        }
        ASSERT_TRUE(same_bits(d[i], dist)) << k->name << " triangle " << i;
        ASSERT_EQ(pass[i] != 0, expected) << k->name << " triangle " << i << " query " << j;
        (expected ? passed : failed) += 1;
      }
    }
  }
  EXPECT_GT(passed, 1000u);
  EXPECT_GT(failed, 1000u);
}

// Random triangles at several scales and offsets, a fifth of them degenerate (a repeated
// corner, collinear corners, a sliver), with points all around them: every Voronoi
// region of Ericson's test, and the lanes' discarded divisions by zero, are exercised.
TEST(TriangleLanes, SquaredDistancesAreBitIdenticalToTheScalarFunction) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<int, 3> features{};  // Face, Edge, Vertex counts of the scalar function
  for (const double scale : {1e-3, 1.0, 250.0}) {
    const Vec3 shift{u(rng) * 100.0 * scale, u(rng) * 100.0 * scale, u(rng) * 100.0 * scale};
    std::vector<Triangle> triangles;
    for (int i = 0; i < 400; ++i) {
      Triangle t{shift + Vec3{u(rng), u(rng), u(rng)} * scale, shift + Vec3{u(rng), u(rng), u(rng)} * scale,
                 shift + Vec3{u(rng), u(rng), u(rng)} * scale};
      switch (i % 10) {
        case 0: t.c = t.a; break;                          // two corners equal
        case 1: t.c = t.a + (t.b - t.a) * 0.37; break;     // collinear
        case 2: t.c = t.a + (t.b - t.a) * 0.5 + Vec3{1e-9, 0, 0} * scale; break;  // sliver
        case 3: t.b = t.a; t.c = t.a; break;               // a point
        default: break;
      }
      triangles.push_back(t);
    }
    std::vector<double> lanes;
    for (size_t i = 0; i < triangles.size(); ++i) {
      detail::append_lane(lanes, i, detail::triangle_rows(triangles[i].a, triangles[i].b, triangles[i].c, Vec3{}));
    }
    detail::pad_lanes(lanes, triangles.size());
    const size_t groups = lanes.size() / kGroupDoubles;
    ASSERT_EQ(groups, (triangles.size() + kLanes - 1) / kLanes);
    std::vector<double> out(groups * kLanes);
    for (int j = 0; j < 60; ++j) {
      const Vec3 p = shift + Vec3{u(rng), u(rng), u(rng)} * (2.0 * scale);
      for (const detail::LaneKernels* k : kernels()) {
        k->squared_distances(p, lanes.data(), groups, out.data());
        for (size_t i = 0; i < triangles.size(); ++i) {
          const double expected = scalar_squared_distance(p, triangles[i]);
          ASSERT_TRUE(same_bits(out[i], expected))
              << k->name << " scale " << scale << " triangle " << i << ": " << out[i] << " vs " << expected;
        }
      }
      for (const Triangle& t : triangles) {
        ++features[static_cast<size_t>(closest_point_on_triangle(p, t.a, t.b, t.c).feature)];
      }
    }
  }
  // Each kind of region was reached (Face, Edge, Vertex).
  for (const int n : features) EXPECT_GT(n, 1000);
}

// The scans over a real candidate set: the closest entry (lexicographic, ties to the lower
// index) and the emptiness verdict equal a scalar scan over every entry, from both builds,
// with and without a starting bound.
TEST(TriangleLanes, ScansEqualAScalarScanOfTheWholeSet) {
  const TriangleMesh mesh = make_ellipsoid(1.0, 0.75, 0.5, 3);
  const DistanceQuery query(mesh);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  CandidateSet set;
  int scanned = 0;
  for (int i = 0; i < 60; ++i) {
    const Vec3 c{u(rng), u(rng), u(rng)};
    const ClosestPoint cc = query.closest_point(c);
    const double reach = 0.05;
    ASSERT_TRUE(query.candidates(c, cc.distance + 2.0 * reach, 100000, set));
    for (int j = 0; j < 20; ++j) {
      const Vec3 p = c + Vec3{u(rng), u(rng), u(rng)} * (reach / 0.7);
      if (distance(p, c) > reach) continue;
      double best_d2 = std::numeric_limits<double>::infinity();
      int32_t best_t = -1;
      for (size_t k = 0; k < set.size(); ++k) {
        const int32_t t = set.triangles[k];
        const auto& f = mesh.triangles[static_cast<size_t>(t)];
        const double d2 = scalar_squared_distance(p, {mesh.vertices[static_cast<size_t>(f[0])],
                                                      mesh.vertices[static_cast<size_t>(f[1])],
                                                      mesh.vertices[static_cast<size_t>(f[2])]});
        if (d2 < best_d2 || (d2 == best_d2 && t < best_t)) {
          best_d2 = d2;
          best_t = t;
        }
      }
      const double offset = distance(p, set.center) + 1e-9;
      for (const detail::LaneKernels* k : kernels()) {
        for (const int32_t start : {-1, set.triangles.back()}) {
          double d2 = std::numeric_limits<double>::infinity();
          int32_t t = -1;
          if (start >= 0) {
            const auto& f = mesh.triangles[static_cast<size_t>(start)];
            d2 = scalar_squared_distance(p, {mesh.vertices[static_cast<size_t>(f[0])],
                                             mesh.vertices[static_cast<size_t>(f[1])],
                                             mesh.vertices[static_cast<size_t>(f[2])]});
            t = start;
          }
          k->closest(p, set, offset, 1e-9, d2, t);
          ASSERT_TRUE(same_bits(d2, best_d2)) << k->name;
          ASSERT_EQ(t, best_t) << k->name;
        }
        const double d = std::sqrt(best_d2);
        for (const double f : {0.999, 0.999999, 1.000001, 1.001}) {
          const double r = d * f;
          ASSERT_EQ(k->any_closer(p, set, offset, 1e-9, r, r * r), best_d2 < r * r) << k->name << " " << f;
        }
      }
      ++scanned;
    }
  }
  EXPECT_GT(scanned, 300);
}

}  // namespace
}  // namespace medial::test
