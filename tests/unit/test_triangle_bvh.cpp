// The exact BVH (src/distance/triangle_bvh.h) against exhaustive scans with the scalar
// closest_point_on_triangle: the closest triangle as the lexicographic (d^2, triangle)
// minimum, ties included; the emptiness verdict; the range query's set with and without the
// witness test. Points are placed where the tree's bounds are weakest: near the medial
// surface of a finely tessellated ellipsoid, whose maximal balls osculate the boundary, and
// on a box's symmetry planes, where two or more faces tie (docs/distance.md, "The exact
// BVH").
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "distance/triangle_bvh.h"
#include "distance/triangle_lanes.h"
#include "medial/distance/distance_query.h"
#include "support/analytic_shapes.h"

namespace medial::test {
namespace {

using detail::TriangleBvh;

std::vector<Vec3> plane_normals(const TriangleMesh& mesh) {
  std::vector<Vec3> out;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[static_cast<size_t>(t[0])];
    const Vec3 n = cross(mesh.vertices[static_cast<size_t>(t[1])] - a, mesh.vertices[static_cast<size_t>(t[2])] - a);
    out.push_back(norm(n) > 0.0 ? n / norm(n) : Vec3{});
  }
  return out;
}

// Each triangle's lane column, as the tree must store it.
std::vector<detail::TriangleRows> rows_of(const TriangleMesh& mesh) {
  const std::vector<Vec3> normals = plane_normals(mesh);
  std::vector<detail::TriangleRows> rows;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    rows.push_back(detail::triangle_rows(mesh.vertices[static_cast<size_t>(tri[0])],
                                         mesh.vertices[static_cast<size_t>(tri[1])],
                                         mesh.vertices[static_cast<size_t>(tri[2])], normals[t]));
  }
  return rows;
}

double squared_distance(const TriangleMesh& mesh, size_t t, const Vec3& p) {
  const auto& tri = mesh.triangles[t];
  const TrianglePoint tp =
      closest_point_on_triangle(p, mesh.vertices[static_cast<size_t>(tri[0])], mesh.vertices[static_cast<size_t>(tri[1])],
                                mesh.vertices[static_cast<size_t>(tri[2])]);
  return squared_norm(tp.point - p);
}

// Points near the medial surface of the ellipsoid (a, b, c), a > b > c: the disc z = 0
// inside x^2 / (a^2 - c^2) + y^2 / (b^2 - c^2) < 1, nudged off it by up to 1e-3.
std::vector<Vec3> near_ellipsoid_medial_surface(double a, double b, double c, size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> pts;
  while (pts.size() < n) {
    const double x = u(rng), y = u(rng);
    if (x * x + y * y >= 0.99) continue;
    pts.push_back({x * std::sqrt(a * a - c * c), y * std::sqrt(b * b - c * c), 1e-3 * u(rng)});
  }
  return pts;
}

std::vector<Vec3> random_points(const TriangleMesh& mesh, size_t n, uint32_t seed) {
  const BoundingBox box = bounding_box(mesh);
  std::mt19937 rng(seed);
  const Vec3 lo = box.min - box.extent() * 0.3, hi = box.max + box.extent() * 0.3;
  std::uniform_real_distribution<double> ux(lo.x, hi.x), uy(lo.y, hi.y), uz(lo.z, hi.z);
  std::vector<Vec3> pts(n);
  for (Vec3& p : pts) p = {ux(rng), uy(rng), uz(rng)};
  return pts;
}

struct Case {
  const char* name;
  TriangleMesh mesh;
  std::vector<Vec3> points;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  TriangleMesh ellipsoid = make_ellipsoid(0.5, 0.35, 0.25, 5);  // 20,480 triangles
  std::vector<Vec3> pts = near_ellipsoid_medial_surface(0.5, 0.35, 0.25, 400, 3);
  for (const Vec3& p : random_points(ellipsoid, 200, 4)) pts.push_back(p);
  out.push_back({"dense ellipsoid", std::move(ellipsoid), std::move(pts)});
  // Symmetry planes of the box: equal distances to two or three faces.
  TriangleMesh box = make_box({1.0, 0.7, 0.4}, 6);
  std::vector<Vec3> ties;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  for (int k = 0; k < 300; ++k) {
    const double s = u(rng), t = u(rng);
    if (k % 3 == 0) ties.push_back({s * 0.6, t * 0.3, 0.0});
    if (k % 3 == 1) ties.push_back({0.0, s * 0.3, t * 0.3});
    if (k % 3 == 2) ties.push_back({s * 0.6, 0.0, 0.0});
  }
  for (const Vec3& p : random_points(box, 200, 6)) ties.push_back(p);
  out.push_back({"box ties", std::move(box), std::move(ties)});
  return out;
}

TEST(TriangleBvh, ClosestIsTheExhaustiveLexicographicMinimumTiesIncluded) {
  for (const Case& cs : cases()) {
    const TriangleBvh bvh(cs.mesh, plane_normals(cs.mesh));
    size_t ties = 0;
    for (size_t i = 0; i < cs.points.size(); ++i) {
      const Vec3& p = cs.points[i];
      double best = std::numeric_limits<double>::infinity();
      int32_t best_t = -1;
      size_t attaining = 0;
      for (size_t t = 0; t < cs.mesh.triangles.size(); ++t) {
        const double d2 = squared_distance(cs.mesh, t, p);
        if (d2 < best) best = d2, best_t = static_cast<int32_t>(t), attaining = 1;
        else if (d2 == best) ++attaining;
      }
      ties += attaining > 1 ? 1 : 0;
      double got = std::numeric_limits<double>::infinity();
      int32_t got_t = -1;
      bvh.closest(p, std::numeric_limits<double>::infinity(), 1e-9, got, got_t);
      ASSERT_EQ(got_t, best_t) << cs.name << " point " << i;
      ASSERT_EQ(got, best) << cs.name << " point " << i;
      // A starting bound just above the answer finds the same; one below finds nothing.
      double warm = std::numeric_limits<double>::infinity();
      int32_t warm_t = -1;
      bvh.closest(p, best * (1 + 1e-9) + 1e-300, 1e-9, warm, warm_t);
      ASSERT_EQ(warm_t, best_t) << cs.name << " point " << i;
    }
    if (std::string(cs.name) == "box ties") {
      EXPECT_GT(ties, 200u) << "the tie points must tie";
    }
  }
}

TEST(TriangleBvh, EmptinessVerdictIsTheExhaustiveOne) {
  for (const Case& cs : cases()) {
    const TriangleBvh bvh(cs.mesh, plane_normals(cs.mesh));
    size_t yes = 0, no = 0;
    for (size_t i = 0; i < cs.points.size(); ++i) {
      const Vec3& p = cs.points[i];
      double best = std::numeric_limits<double>::infinity();
      for (size_t t = 0; t < cs.mesh.triangles.size(); ++t) best = std::min(best, squared_distance(cs.mesh, t, p));
      // Radii at, just above and just below the distance: the strict test must flip there.
      for (const double r : {std::sqrt(best), std::sqrt(best) * (1 + 1e-7), std::sqrt(best) * (1 - 1e-7)}) {
        const double r2 = r * r;
        bool exhaustive = false;
        for (size_t t = 0; t < cs.mesh.triangles.size() && !exhaustive; ++t) {
          exhaustive = squared_distance(cs.mesh, t, p) < r2;
        }
        ASSERT_EQ(bvh.any_closer(p, r, 1e-9, r2), exhaustive) << cs.name << " point " << i << " radius " << r;
        (exhaustive ? yes : no) += 1;
      }
    }
    EXPECT_GT(yes, cs.points.size() / 2) << cs.name;
    EXPECT_GT(no, cs.points.size()) << cs.name;
  }
}

TEST(TriangleBvh, RangeQueryVisitsEveryTriangleThatPassesTheWitnessTest) {
  for (const Case& cs : cases()) {
    const TriangleBvh bvh(cs.mesh, plane_normals(cs.mesh));
    const DistanceQuery query(cs.mesh);
    for (size_t i = 0; i < cs.points.size(); i += 3) {
      const Vec3& c = cs.points[i];
      const ClosestPoint foot = query.closest_point(c);
      const double reach = 0.02;
      detail::RangeTest test;
      const double radius = foot.distance + 2.0 * reach + 1e-9;
      test.radius2 = radius * radius;
      test.witness = i % 2 == 0;
      test.s = foot.point;
      test.witness_d2 = (foot.distance + 1e-9) * (foot.distance + 1e-9);
      test.reach = reach + 1e-9;
      test.margin = 1e-9;
      // The exhaustive set: every triangle through the lane test, four at a time.
      std::set<int32_t> expected;
      const auto rows = rows_of(cs.mesh);
      for (size_t t = 0; t < rows.size(); ++t) {
        std::vector<double> lanes;
        detail::append_lane(lanes, 0, rows[t]);
        detail::pad_lanes(lanes, 1);
        double d[detail::kLanes];
        int64_t pass[detail::kLanes];
        detail::lane_kernels().range_test(c, test, lanes.data(), 1, d, pass);
        if (pass[0]) expected.insert(static_cast<int32_t>(t));
      }
      std::set<int32_t> got;
      bvh.for_each_group_within(c, test, [&](size_t g) {
        double d[detail::kLanes];
        int64_t pass[detail::kLanes];
        detail::lane_kernels().range_test(c, test, bvh.group_lanes(g), 1, d, pass);
        for (size_t k = 0; k < detail::kLanes; ++k) {
          if (pass[k]) got.insert(bvh.group_triangles(g)[k]);
        }
        return false;
      });
      ASSERT_EQ(got, expected) << cs.name << " point " << i;
      ASSERT_FALSE(expected.empty()) << cs.name << " point " << i;
    }
  }
}

TEST(TriangleBvh, TheTreeDoesNotDependOnTheThreadCount) {
  // Above the builder's parallel threshold (16,384 triangles): the same leaf order either way.
  const TriangleMesh mesh = make_ellipsoid(0.5, 0.35, 0.25, 6);
  const std::vector<Vec3> normals = plane_normals(mesh);
  std::vector<int32_t> one, two;
  tbb::task_arena(1).execute([&] {
    const TriangleBvh bvh(mesh, normals);
    one.assign(bvh.group_triangles(0), bvh.group_triangles(0) + bvh.groups() * detail::kLanes);
  });
  tbb::task_arena(2).execute([&] {
    const TriangleBvh bvh(mesh, normals);
    two.assign(bvh.group_triangles(0), bvh.group_triangles(0) + bvh.groups() * detail::kLanes);
  });
  EXPECT_EQ(one, two);
  EXPECT_EQ(one.size(), (mesh.triangles.size() + 3) / 4 * 4);
}

TEST(TriangleBvh, EveryTrianglesLaneColumnIsItsOwn) {
  // copy_lane() gives back triangle_rows() of the triangle, bit for bit, for every triangle.
  const TriangleMesh mesh = make_box({1.0, 0.7, 0.4}, 3);
  const std::vector<Vec3> normals = plane_normals(mesh);
  const auto rows = rows_of(mesh);
  const TriangleBvh bvh(mesh, normals);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    double group[detail::kGroupDoubles] = {};
    bvh.copy_lane(static_cast<int32_t>(t), group, 2);
    for (size_t row = 0; row < detail::kGroupRows; ++row) {
      ASSERT_EQ(group[row * detail::kLanes + 2], rows[t][row]) << "triangle " << t << " row " << row;
    }
  }
}

}  // namespace
}  // namespace medial::test
