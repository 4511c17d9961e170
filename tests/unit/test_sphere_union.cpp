// SphereUnion and measure_reconstruction against closed forms: the volume of one ball and of
// two overlapping balls, a spherical cap outside a cube, and the distances between a cube and
// its inscribed ball. Measured errors are recorded as test properties (--gtest_output=xml).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "medial/distance/distance_query.h"
#include "medial/errors.h"
#include "medial/reconstruct/sphere_union.h"
#include "support/analytic_shapes.h"
#include "support/mesh_files.h"

namespace medial {
namespace {

const double kPi = 3.14159265358979323846;

double ball_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

// Volume of a spherical cap of height t cut from a ball of radius r: pi t^2 (3 r - t) / 3.
double cap_volume(double r, double t) { return kPi * t * t * (3.0 * r - t) / 3.0; }

// Union of two balls of radii r1, r2 whose centres are d apart (|r1 - r2| < d < r1 + r2):
// V1 + V2 - lens. The lens is two caps cut by the radical plane, at x = (d^2 + r1^2 - r2^2)/(2d)
// from centre 1: heights t1 = r1 - x, t2 = r2 - (d - x). Summing the caps gives the classic
// pi (r1 + r2 - d)^2 (d^2 + 2 d (r1 + r2) - 3 (r1 - r2)^2) / (12 d); both are computed and
// compared below as a check of the formula itself.
double two_ball_union_volume(double r1, double r2, double d) {
  const double x = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
  const double lens = cap_volume(r1, r1 - x) + cap_volume(r2, r2 - (d - x));
  return ball_volume(r1) + ball_volume(r2) - lens;
}

// Every undirected edge in exactly two triangles, once in each direction (closed, manifold
// along edges, consistently oriented).
void expect_closed_and_oriented(const TriangleMesh& mesh) {
  std::map<std::pair<int32_t, int32_t>, int> directed;
  for (const auto& t : mesh.triangles) {
    for (int i = 0; i < 3; ++i) ++directed[{t[i], t[(i + 1) % 3]}];
  }
  int64_t bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto it = directed.find({edge.second, edge.first});
    if (count != 1 || it == directed.end() || it->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0) << "half-edges without exactly one opposite";
}

SphereUnion::Options options_with_voxel(double h) {
  SphereUnion::Options o;
  o.voxel_size = h;
  return o;
}

TEST(SphereUnion, OneBallVolumeAndBoundary) {
  const double R = 1.0;
  const double h = 0.05;               // 20 voxels per radius
  const Vec3 c{0.013, -0.021, 0.037};  // off the lattice
  const SphereUnion u({{c, R}}, options_with_voxel(h));
  EXPECT_EQ(u.rasterized(), 1);
  EXPECT_EQ(u.skipped(), 0);
  EXPECT_EQ(u.voxel_size(), h);
  const double exact = ball_volume(R);
  const double rel_error = std::abs(u.volume() - exact) / exact;
  RecordProperty("volume_rel_error", std::to_string(rel_error));
  // Stated tolerance 3 h / R = 15% is the brief's; the level-set measure is far better
  // (second order), so a bound 30 times tighter is asserted as well.
  EXPECT_LT(rel_error, 3.0 * h / R);
  EXPECT_LT(rel_error, 0.1 * h / R);

  const TriangleMesh mesh = u.boundary_mesh();
  ASSERT_FALSE(mesh.triangles.empty());
  expect_closed_and_oriented(mesh);
  const double mesh_volume = test::divergence_volume(test::translated(mesh, -c));
  EXPECT_GT(mesh_volume, 0.0) << "normals point inward";
  EXPECT_LT(std::abs(mesh_volume - exact) / exact, 0.1 * h / R);
  double worst = 0.0;
  for (const Vec3& v : mesh.vertices) worst = std::max(worst, std::abs(distance(v, c) - R));
  RecordProperty("vertex_max_radial_error_voxels", std::to_string(worst / h));
  EXPECT_LT(worst, h);
  // Euler characteristic 2: one sphere.
  const auto V = static_cast<int64_t>(mesh.vertices.size());
  const auto F = static_cast<int64_t>(mesh.triangles.size());
  EXPECT_EQ(V - F * 3 / 2 + F, 2);
}

TEST(SphereUnion, TwoOverlappingBallsMatchTheLensFormula) {
  const double r1 = 1.0, r2 = 0.8, d = 1.2;
  const double closed = two_ball_union_volume(r1, r2, d);
  const double lens_classic =
      kPi * std::pow(r1 + r2 - d, 2) * (d * d + 2 * d * (r1 + r2) - 3 * std::pow(r1 - r2, 2)) / (12 * d);
  ASSERT_NEAR(ball_volume(r1) + ball_volume(r2) - lens_classic, closed, 1e-12);
  const double h = 0.04;
  const Vec3 c1{0.011, 0.007, -0.019};
  const Vec3 c2 = c1 + normalized(Vec3{1.0, 0.5, -0.25}) * d;
  const SphereUnion u({{c1, r1}, {c2, r2}}, options_with_voxel(h));
  const double rel_error = std::abs(u.volume() - closed) / closed;
  RecordProperty("volume_rel_error", std::to_string(rel_error));
  // The crease where the spheres meet is rounded by about a voxel; still well under 1%.
  EXPECT_LT(rel_error, 0.01);
  const TriangleMesh mesh = u.boundary_mesh();
  expect_closed_and_oriented(mesh);
  EXPECT_NEAR(test::divergence_volume(mesh), closed, 0.01 * closed);
}

TEST(SphereUnion, SmallBallsAreSkippedAndCounted) {
  const double h = 0.05;
  SphereUnion::Options o = options_with_voxel(h);
  o.min_radius_voxels = 1.5;
  const std::vector<Sphere> big = {{{0, 0, 0}, 0.5}, {{1.5, 0, 0}, 0.3}};
  std::vector<Sphere> all = big;
  all.push_back({{3, 0, 0}, 0.05});   // 1 voxel < 1.5
  all.push_back({{0, 3, 0}, 0.074});  // 1.48 voxels
  all.push_back({{0, 0, 3}, 0.0});
  all.push_back({{0, 0, 4}, 0.076});  // 1.52 voxels: kept
  const SphereUnion u(all, o);
  EXPECT_EQ(u.skipped(), 3);
  EXPECT_EQ(u.rasterized(), 3);
  std::vector<Sphere> kept = big;
  kept.push_back(all.back());
  EXPECT_EQ(u.volume(), SphereUnion(kept, o).volume()) << "skipped balls left a trace";
  // Large balls are kept too (OpenVDB's default limit is 100 voxels).
  const SphereUnion large({{{0, 0, 0}, 105 * h}}, o);
  EXPECT_EQ(large.rasterized(), 1);
  EXPECT_NEAR(large.volume(), ball_volume(105 * h), 0.002 * ball_volume(105 * h));
}

TEST(SphereUnion, EmptyUnion) {
  const SphereUnion none({}, options_with_voxel(0.1));
  EXPECT_EQ(none.volume(), 0.0);
  EXPECT_TRUE(none.boundary_mesh().triangles.empty());
  EXPECT_EQ(none.rasterized(), 0);
  SphereUnion::Options o = options_with_voxel(0.1);
  o.min_radius_voxels = 2.0;
  const SphereUnion all_skipped({{{0, 0, 0}, 0.1}}, o);
  EXPECT_EQ(all_skipped.skipped(), 1);
  EXPECT_EQ(all_skipped.volume(), 0.0);
  EXPECT_TRUE(all_skipped.boundary_mesh().vertices.empty());

  const DistanceQuery cube(test::make_box({1, 1, 1}, 4));
  const ReconstructionQuality q = measure_reconstruction(cube, none, none.boundary_mesh());
  EXPECT_EQ(q.union_volume, 0.0);
  EXPECT_EQ(q.covered_fraction, 0.0);
  EXPECT_EQ(q.outside_fraction, 0.0);
  EXPECT_NEAR(q.solid_volume, 8.0, 0.08);
  EXPECT_EQ(q.hausdorff_surface_to_union_rel, std::numeric_limits<double>::infinity());
  EXPECT_EQ(q.hausdorff_union_to_surface_rel, 0.0);
  EXPECT_EQ(q.union_mesh_triangles, 0);
}

TEST(SphereUnion, RejectsBadInput) {
  const std::vector<Sphere> one = {{{0, 0, 0}, 1.0}};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double h : {0.0, -0.1, nan, inf})
    EXPECT_THROW(SphereUnion(one, options_with_voxel(h)), InvalidInputError) << h;
  SphereUnion::Options o = options_with_voxel(0.1);
  o.half_width_voxels = 1.5;
  EXPECT_THROW(SphereUnion(one, o), InvalidInputError);
  o = options_with_voxel(0.1);
  o.min_radius_voxels = -1.0;
  EXPECT_THROW(SphereUnion(one, o), InvalidInputError);
  o = options_with_voxel(0.1);
  EXPECT_THROW(SphereUnion({{{0, 0, 0}, -0.5}}, o), InvalidInputError);
  EXPECT_THROW(SphereUnion({{{0, 0, 0}, nan}}, o), InvalidInputError);
  EXPECT_THROW(SphereUnion({{{0, nan, 0}, 1.0}}, o), InvalidInputError);
  EXPECT_THROW(SphereUnion({{{inf, 0, 0}, 1.0}}, o), InvalidInputError);
  EXPECT_THROW(SphereUnion({{{1e12, 0, 0}, 1.0}}, o), InvalidInputError);  // voxel index overflow
  try {
    SphereUnion({{{0, 0, 0}, 1.0}, {{0, 0, 0}, 1.0}, {{1, 0, 0}, -2.0}}, o);
    ADD_FAILURE();
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("first sphere 2"), std::string::npos) << e.what();
  }
}

std::vector<Sphere> random_balls(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-1.0, 1.0);
  std::uniform_real_distribution<double> rad(0.02, 0.3);
  std::vector<Sphere> balls;
  for (int i = 0; i < n; ++i) balls.push_back({{pos(rng), pos(rng), pos(rng)}, rad(rng)});
  return balls;
}

// Same input, same bytes out, on 1 thread and on all of them.
TEST(SphereUnion, ResultsDoNotDependOnThreads) {
  const std::vector<Sphere> balls = random_balls(300, 7);
  SphereUnion::Options o = options_with_voxel(0.03);
  auto run = [&] {
    const SphereUnion u(balls, o);
    return std::make_tuple(u.volume(), u.skipped(), u.boundary_mesh());
  };
  const auto parallel = run();
  decltype(run()) serial;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = run();
  }
  EXPECT_EQ(std::get<0>(parallel), std::get<0>(serial));
  EXPECT_EQ(std::get<1>(parallel), std::get<1>(serial));
  EXPECT_EQ(std::get<2>(parallel).vertices, std::get<2>(serial).vertices);
  EXPECT_EQ(std::get<2>(parallel).triangles, std::get<2>(serial).triangles);
  expect_closed_and_oriented(std::get<2>(parallel));
}

// Cube [-a, a]^3 and its inscribed ball (centre 0, radius a), by closed forms:
//  - covered fraction |B| / |C| = (4/3 pi a^3) / (2a)^3 = pi / 6; nothing outside.
//  - surface -> union: the cube point farthest from the ball is a corner, at |corner| - a =
//    a sqrt(3) - a.
//  - union -> surface: a sphere point p is inside the cube, at distance a - |p|_inf from its
//    surface; on the sphere |p|_inf is smallest toward a corner, p = a (1,1,1)/sqrt(3), so the
//    largest distance is a - a / sqrt(3).
//  - means: surface -> union is the face average of sqrt(x^2 + y^2 + a^2) - a; union ->
//    surface is a - E|p|_inf over the uniform sphere. Both by a fine midpoint rule here,
//    independent of the meshes.
// All relative to the cube's bbox diagonal 2 a sqrt(3).
TEST(SphereUnion, MeasureInscribedBallOfACube) {
  const double a = 1.0;
  const double h = 0.04;
  const TriangleMesh box = test::make_box({a, a, a}, 16);
  const DistanceQuery cube(box);
  const SphereUnion u({{{0, 0, 0}, a}}, options_with_voxel(h));
  const TriangleMesh union_mesh = u.boundary_mesh();
  const ReconstructionQuality q = measure_reconstruction(cube, u, union_mesh);
  const double diag = 2.0 * a * std::sqrt(3.0);

  const int n = 1000;
  double face_mean = 0.0;  // mean over the face z = a of sqrt(x^2 + y^2 + a^2)
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = a * (-1.0 + (2.0 * i + 1.0) / n);
      const double y = a * (-1.0 + (2.0 * j + 1.0) / n);
      face_mean += std::sqrt(x * x + y * y + a * a);
    }
  }
  face_mean /= double(n) * n;
  // On the unit sphere z = cos(theta) is uniform on [-1, 1] (Archimedes), so the midpoint rule
  // in (z, phi) is area-weighted.
  double inf_norm_mean = 0.0;
  for (int i = 0; i < n; ++i) {
    const double z = -1.0 + (2.0 * i + 1.0) / n;
    const double s = std::sqrt(1.0 - z * z);
    for (int j = 0; j < n; ++j) {
      const double phi = 2.0 * kPi * (j + 0.5) / n;
      inf_norm_mean += std::max({std::abs(s * std::cos(phi)), std::abs(s * std::sin(phi)), std::abs(z)});
    }
  }
  inf_norm_mean = a * inf_norm_mean / (double(n) * n);

  const double covered = kPi / 6.0;
  const double h_s2u = (a * std::sqrt(3.0) - a) / diag;
  const double h_u2s = (a - a / std::sqrt(3.0)) / diag;
  const double m_s2u = (face_mean - a) / diag;
  const double m_u2s = (a - inf_norm_mean) / diag;
  RecordProperty("covered_error", std::to_string(q.covered_fraction - covered));
  RecordProperty("outside_fraction", std::to_string(q.outside_fraction));
  RecordProperty("hausdorff_s2u_error_voxels",
                 std::to_string((q.hausdorff_surface_to_union_rel - h_s2u) * diag / h));
  RecordProperty("hausdorff_u2s_error_voxels",
                 std::to_string((q.hausdorff_union_to_surface_rel - h_u2s) * diag / h));
  RecordProperty("mean_s2u_error_voxels", std::to_string((q.mean_surface_to_union_rel - m_s2u) * diag / h));
  RecordProperty("mean_u2s_error_voxels", std::to_string((q.mean_union_to_surface_rel - m_u2s) * diag / h));

  EXPECT_EQ(q.voxel_size, h);
  EXPECT_NEAR(q.solid_volume, 8.0 * a * a * a, 0.005 * 8.0);
  EXPECT_NEAR(q.union_volume, ball_volume(a), 0.005 * ball_volume(a));
  EXPECT_NEAR(q.covered_fraction, covered, 0.01);
  // The ball touches the six faces; the level sets round that contact by about a voxel.
  EXPECT_GE(q.outside_fraction, 0.0);
  EXPECT_LT(q.outside_fraction, 0.002);
  const double tol = 0.25 * h / diag;  // the union mesh is within a small fraction of a voxel
  EXPECT_NEAR(q.hausdorff_surface_to_union_rel, h_s2u, tol);
  EXPECT_NEAR(q.hausdorff_union_to_surface_rel, h_u2s, tol);
  EXPECT_EQ(q.hausdorff_rel, std::max(q.hausdorff_surface_to_union_rel, q.hausdorff_union_to_surface_rel));
  EXPECT_NEAR(q.mean_surface_to_union_rel, m_s2u, tol);
  EXPECT_NEAR(q.mean_union_to_surface_rel, m_u2s, tol);
  EXPECT_DOUBLE_EQ(q.mean_rel, 0.5 * (q.mean_surface_to_union_rel + q.mean_union_to_surface_rel));
  EXPECT_EQ(q.union_mesh_triangles, static_cast<int64_t>(union_mesh.triangles.size()));
}

// The medial case: the union's boundary coincides with the surface over a large area, not
// at a few points. The icosphere of radius 1 (subdivided 3 times) encloses the ball of radius
// r_in = min over triangles of the distance from the centre to the triangle's plane, which
// touches every face at its circumcentre and is within 1 - r_in (< a tenth of a voxel here)
// of the surface everywhere. Exact: outside 0, covered |B(r_in)| / |mesh|; the farthest mesh
// points from the ball are the vertices (|p| = 1), at 1 - r_in.
TEST(SphereUnion, MeasureBallTangentToAnIcosphereEverywhere) {
  const TriangleMesh sphere = test::make_icosphere(1.0, 3);
  double r_in = 1.0;
  for (const auto& t : sphere.triangles) {
    const Vec3& a = sphere.vertices[t[0]];
    const Vec3 n = normalized(cross(sphere.vertices[t[1]] - a, sphere.vertices[t[2]] - a));
    r_in = std::min(r_in, std::abs(dot(n, a)));
  }
  const double h = 0.05;
  ASSERT_LT(1.0 - r_in, 0.1 * h);
  const DistanceQuery query(sphere);
  const SphereUnion u({{{0, 0, 0}, r_in}}, options_with_voxel(h));
  const ReconstructionQuality q = measure_reconstruction(query, u, u.boundary_mesh());
  const double covered = ball_volume(r_in) / test::divergence_volume(sphere);
  RecordProperty("outside_fraction", std::to_string(q.outside_fraction));
  RecordProperty("covered_error", std::to_string(q.covered_fraction - covered));
  // The measure of csgDifference(U, Omega) reports 5.9% here (a phantom shell; see the .cpp).
  EXPECT_LT(q.outside_fraction, 0.002);
  EXPECT_NEAR(q.covered_fraction, covered, 0.005);
  const double diag = query.bbox().diagonal();
  EXPECT_NEAR(q.hausdorff_surface_to_union_rel, (1.0 - r_in) / diag, 0.05 * h / diag);
  // Every point of the sphere r_in is within 1 - r_in of the mesh (which lies between the
  // spheres r_in and 1, and is star-shaped about the centre), plus the union mesh's own error.
  EXPECT_LT(q.hausdorff_union_to_surface_rel, (1.0 - r_in + 0.05 * h) / diag);
}

// A ball of radius r centred at (c, 0, 0) in the cube [-a, a]^3 pokes through the face x = a
// only (c + r > a, c - r > -a, r < a): the part outside is the cap of height t = c + r - a.
TEST(SphereUnion, MeasureCapOutsideACube) {
  const double a = 1.0, r = 0.6, c = 0.7;
  const double t = c + r - a;
  const double cube_volume = 8.0 * a * a * a;
  const double outside = cap_volume(r, t) / cube_volume;
  const double covered = (ball_volume(r) - cap_volume(r, t)) / cube_volume;
  const double diag = 2.0 * a * std::sqrt(3.0);
  const DistanceQuery cube(test::make_box({a, a, a}, 8));
  auto measure = [&](double h) {
    const SphereUnion u({{{c, 0, 0}, r}}, options_with_voxel(h));
    return measure_reconstruction(cube, u, u.boundary_mesh());
  };
  const double h = 0.04;
  const ReconstructionQuality q = measure(h);
  const double outside_error = std::abs(q.outside_fraction / outside - 1.0);
  RecordProperty("outside_rel_error", std::to_string(outside_error));
  RecordProperty("covered_rel_error", std::to_string(q.covered_fraction / covered - 1.0));
  // The level sets round the crease circle where the sphere crosses the face: measured 0.4%
  // of the cap at 15 voxels per radius, shrinking with h (checked below).
  EXPECT_NEAR(q.outside_fraction, outside, 0.015 * outside);
  EXPECT_NEAR(q.covered_fraction, covered, 0.02 * covered);
  EXPECT_NEAR(q.covered_fraction + q.outside_fraction, q.union_volume / q.solid_volume, 0.005);
  // Union -> surface: a sphere point p = (c + r u_x, r u_y, r u_z) inside the cube is
  // a - |p|_inf from the surface, and |p|_inf >= |p_x| >= c - r, with equality at u = (-1, 0, 0):
  // a - (c - r) = 0.9; outside the cube, the apex is only t = 0.3 from the face. Surface ->
  // union: the farthest cube points are the corners (-a, +-a, +-a), at sqrt((a + c)^2 + 2 a^2) - r.
  const double tol = 0.25 * h / diag;
  EXPECT_NEAR(q.hausdorff_union_to_surface_rel, (a - (c - r)) / diag, tol);
  EXPECT_NEAR(q.hausdorff_surface_to_union_rel, (std::sqrt((a + c) * (a + c) + 2 * a * a) - r) / diag, tol);

  // Convergence: halving the voxel at least halves the error (second order gives 4x).
  const ReconstructionQuality fine = measure(h / 2);
  const double fine_error = std::abs(fine.outside_fraction / outside - 1.0);
  RecordProperty("outside_rel_error_half_voxel", std::to_string(fine_error));
  EXPECT_LT(fine_error, 0.5 * outside_error);
}

// A grid so fine that rasterizing would take hours is refused with a clear error, not run.
TEST(SphereUnion, RefusesAGridTooFineForItsBalls) {
  SphereUnion::Options options;
  options.voxel_size = 1e-4;
  EXPECT_THROW(SphereUnion({{Vec3{0, 0, 0}, 1.0}}, options), InvalidInputError);
}

}  // namespace
}  // namespace medial
