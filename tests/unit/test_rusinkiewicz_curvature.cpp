// rusinkiewicz_curvature against closed forms: spheres (k1 = k2 = 1/R, exact on any inscribed
// polyhedron), the ellipsoid's principal curvatures and directions (oracles.h), the thick
// cylindrical wall (outer side (+1/r_out, 0), inner side (0, -1/r_in)), plus properties (scale
// equivariance, the same bytes on 1 and N threads) and the estimator's dependence on mesh
// quality (jittered and long-thin tessellations of the ellipsoid). Measured errors are printed and recorded as test properties; every
// bound asserted is the measured value with a stated margin.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "medial/curvature/rusinkiewicz_curvature.h"
#include "medial/errors.h"
#include "support/analytic_shapes.h"
#include "support/oracles.h"

namespace medial {
namespace {

const double kPi = 3.14159265358979323846;

struct Stats {
  double mean = 0.0, stddev = 0.0, max = 0.0;
  std::size_t n = 0;
};

Stats stats_of(const std::vector<double>& x) {
  Stats s;
  s.n = x.size();
  if (x.empty()) return s;
  for (double v : x) {
    s.mean += v;
    s.max = std::max(s.max, v);
  }
  s.mean /= static_cast<double>(x.size());
  for (double v : x) s.stddev += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(s.stddev / static_cast<double>(x.size()));
  return s;
}

void record(const std::string& key, const Stats& s) {
  ::testing::Test::RecordProperty(key + "_mean", std::to_string(s.mean));
  ::testing::Test::RecordProperty(key + "_std", std::to_string(s.stddev));
  ::testing::Test::RecordProperty(key + "_max", std::to_string(s.max));
}

// Angle in [0, pi/2] between two lines (direction sign ignored).
double line_angle(Vec3 a, Vec3 b) {
  return std::atan2(norm(cross(a, b)), std::abs(dot(a, b)));
}

void expect_frames_valid(const VertexCurvature& kc) {
  for (std::size_t i = 0; i < kc.size(); ++i) {
    ASSERT_GE(kc.k1[i], kc.k2[i]);
    ASSERT_NEAR(norm(kc.d1[i]), 1.0, 1e-12);
    ASSERT_NEAR(norm(kc.d2[i]), 1.0, 1e-12);
    ASSERT_NEAR(norm(kc.normal[i]), 1.0, 1e-12);
    ASSERT_NEAR(dot(kc.d1[i], kc.d2[i]), 0.0, 1e-12);
    ASSERT_NEAR(dot(kc.d1[i], kc.normal[i]), 0.0, 1e-12);
    ASSERT_LT(norm(cross(kc.d1[i], kc.d2[i]) - kc.normal[i]), 1e-12);
  }
}

// Relative errors |k - 1/R| R of both principal curvatures at every vertex of a sphere mesh.
std::vector<double> sphere_errors(const VertexCurvature& kc, double R) {
  std::vector<double> err;
  for (std::size_t i = 0; i < kc.size(); ++i) {
    err.push_back(std::abs(kc.k1[i] * R - 1.0));
    err.push_back(std::abs(kc.k2[i] * R - 1.0));
  }
  return err;
}

// Relative errors |k_i - k_i,exact| / k_i,exact against the smooth ellipsoid at each vertex,
// k1 and k2 pooled (mesh vertices must lie on the ellipsoid).
std::vector<double> ellipsoid_errors(const VertexCurvature& kc, const TriangleMesh& mesh, double a,
                                     double b, double c) {
  std::vector<double> err;
  for (std::size_t i = 0; i < kc.size(); ++i) {
    const test::EllipsoidCurvature ex = test::ellipsoid_principal_curvatures(a, b, c, mesh.vertices[i]);
    err.push_back(std::abs(kc.k1[i] - ex.k1) / ex.k1);
    err.push_back(std::abs(kc.k2[i] - ex.k2) / ex.k2);
  }
  return err;
}

TriangleMesh scaled(TriangleMesh mesh, double a, double b, double c) {
  for (Vec3& v : mesh.vertices) v = {a * v.x, b * v.y, c * v.z};  // sphere -> ellipsoid
  return mesh;
}

TEST(RusinkiewiczCurvature, IcosphereGivesOneOverR) {
  // Exact up to rounding, at every resolution: Max's normals are exact on a polyhedron
  // inscribed in a sphere (n_i = p_i / R), so every normal difference is dn = e_j / R and the
  // least-squares fit is exactly II = I / R in every face. Measured max |k R - 1|: 4e-15
  // (subdivision 3), 2e-14 (subdivision 4); asserted < 1e-12.
  const double R = 2.0;
  for (int sub = 3; sub <= 4; ++sub) {
    const VertexCurvature kc = rusinkiewicz_curvature(test::make_icosphere(R, sub));
    expect_frames_valid(kc);
    const Stats s = stats_of(sphere_errors(kc, R));
    std::printf("[ rusinkiewicz ] icosphere R=%g sub=%d (%zu vertices): |k R - 1| mean %.2e std %.2e max %.2e\n",
                R, sub, kc.size(), s.mean, s.stddev, s.max);
    record("icosphere_sub" + std::to_string(sub) + "_rel_err", s);
    EXPECT_LT(s.max, 1e-12);
  }
}

TEST(RusinkiewiczCurvature, ExactOnAnyPolyhedronInscribedInASphere) {
  // The same argument holds for any tessellation with its vertices on the sphere, however
  // irregular: a jittered icosphere and UV spheres with slivers and aspect-8 triangles. So a
  // sphere cannot show the estimator's dependence on mesh quality (the ellipsoid tests below
  // do). Measured max |k R - 1| <= 1.5e-13; asserted < 1e-11.
  const double R = 1.0;
  const std::vector<TriangleMesh> meshes = {test::make_jittered_icosphere(R, 3, 0.25, 12345),
                                            test::make_uv_sphere(R, 32, 16), test::make_uv_sphere(R, 256, 16)};
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const VertexCurvature kc = rusinkiewicz_curvature(meshes[m]);
    expect_frames_valid(kc);
    const Stats s = stats_of(sphere_errors(kc, R));
    std::printf("[ rusinkiewicz ] inscribed sphere mesh %zu (%zu vertices): |k R - 1| max %.2e\n", m, kc.size(), s.max);
    EXPECT_LT(s.max, 1e-11) << "mesh " << m;
  }
}

TEST(RusinkiewiczCurvature, EllipsoidMatchesClosedForm) {
  // Ellipsoid 3 x 2 x 1 (make_ellipsoid, subdivisions 3 and 4). Per-vertex relative error
  // |k_i - k_i,exact| / k_i,exact of each principal curvature, the angle of the Max normal to
  // the exact normal, and the angle between the estimated and exact d1 where the exact
  // curvatures differ by at least 20% of k1 (the four umbilics, where d1 is undefined, and
  // their neighbourhoods are excluded).
  const double a = 3.0, b = 2.0, c = 1.0;
  struct Bounds {
    double k1_mean, k1_max, k2_mean, k2_max, d1_mean, d1_max, normal_max;
  };
  // Measured (printed below) for sub 3 / sub 4:
  //   k1 mean 3.8e-2 / 1.3e-2, max 0.16 / 0.13;  k2 mean 2.3e-2 / 6.6e-3, max 5.2e-2 / 2.3e-2;
  //   d1 mean 1.5e-2 / 5.5e-3, max 5.2e-2 / 2.8e-2 rad;  normal max 4.6e-2 / 2.2e-2 rad.
  // Asserted with a margin of 1.5x. The mean errors converge (about 3x per subdivision) but
  // the max k1 error does not (0.16, 0.13, and 0.12 at subdivisions 5 and 6, measured
  // separately): it sits on the z = 0 belt, where the Max normals are only first-order
  // accurate (their error halves per subdivision) and a first-order normal error over an edge
  // of length h is an O(1) curvature error. With exact normals the same fit converges (max
  // 3.4e-3 at subdivision 6, measured with a patched copy).
  const Bounds bounds[2] = {{5.7e-2, 0.24, 3.5e-2, 7.8e-2, 2.3e-2, 7.7e-2, 6.9e-2},
                            {1.9e-2, 0.19, 1.0e-2, 3.5e-2, 8.3e-3, 4.2e-2, 3.3e-2}};
  double previous_mean = 0.0;
  for (int sub = 3; sub <= 4; ++sub) {
    const Bounds& bd = bounds[sub - 3];
    const TriangleMesh mesh = test::make_ellipsoid(a, b, c, sub);
    const VertexCurvature kc = rusinkiewicz_curvature(mesh);
    expect_frames_valid(kc);
    std::vector<double> err1, err2, angle, normal_angle;
    for (std::size_t i = 0; i < kc.size(); ++i) {
      const test::EllipsoidCurvature ex = test::ellipsoid_principal_curvatures(a, b, c, mesh.vertices[i]);
      ASSERT_NEAR(ex.mean, ex.mean_trace, 1e-12 * ex.mean);  // the oracle's two forms agree
      ASSERT_NEAR(ex.k1 * ex.k2, ex.gaussian, 1e-12 * ex.gaussian);
      err1.push_back(std::abs(kc.k1[i] - ex.k1) / ex.k1);
      err2.push_back(std::abs(kc.k2[i] - ex.k2) / ex.k2);
      normal_angle.push_back(line_angle(kc.normal[i], ex.normal));
      if (ex.k1 - ex.k2 > 0.2 * ex.k1) angle.push_back(line_angle(kc.d1[i], ex.d1));
    }
    const Stats s1 = stats_of(err1), s2 = stats_of(err2), sa = stats_of(angle), sn = stats_of(normal_angle);
    std::printf("[ rusinkiewicz ] ellipsoid %gx%gx%g sub=%d (%zu vertices): k1 rel err mean %.2e std %.2e max %.2e; "
                "k2 rel err mean %.2e std %.2e max %.2e\n",
                a, b, c, sub, kc.size(), s1.mean, s1.stddev, s1.max, s2.mean, s2.stddev, s2.max);
    std::printf("[ rusinkiewicz ]   d1 angle (%zu non-umbilic vertices) mean %.2e std %.2e max %.2e rad; "
                "normal angle mean %.2e max %.2e rad\n",
                sa.n, sa.mean, sa.stddev, sa.max, sn.mean, sn.max);
    const std::string key = "ellipsoid_sub" + std::to_string(sub);
    record(key + "_k1_rel_err", s1);
    record(key + "_k2_rel_err", s2);
    record(key + "_d1_angle_rad", sa);
    EXPECT_LT(s1.mean, bd.k1_mean);
    EXPECT_LT(s1.max, bd.k1_max);
    EXPECT_LT(s2.mean, bd.k2_mean);
    EXPECT_LT(s2.max, bd.k2_max);
    EXPECT_GT(sa.n, kc.size() / 2);
    EXPECT_LT(sa.mean, bd.d1_mean);
    EXPECT_LT(sa.max, bd.d1_max);
    EXPECT_LT(sn.max, bd.normal_max);
    const double mean = 0.5 * (s1.mean + s2.mean);
    if (sub == 4) {
      EXPECT_LT(mean, previous_mean / 2.0);  // converges in the mean
    }
    previous_mean = mean;
  }
}

TEST(RusinkiewiczCurvature, CylindricalWallSides) {
  // Vertices of the outer and inner walls at least two edge rows from a rim: their faces touch
  // only vertices whose Max normals are exactly radial (the wall is symmetric under the
  // half-turn about each vertex's radial line), and the normal differences along every edge are
  // exactly (horizontal chord) / r, so the fit is exact up to rounding:
  //   outer: k1 = +1/r_out along the circle, k2 = 0 along z;
  //   inner: k1 = 0 along z, k2 = -1/r_in along the circle.
  const double r_in = 1.0, r_out = 2.0, height = 3.0;
  const int segments = 64, height_segments = 12;
  const TriangleMesh mesh = test::make_cylindrical_wall(r_in, r_out, height, segments, height_segments, 3);
  const VertexCurvature kc = rusinkiewicz_curvature(mesh);
  expect_frames_valid(kc);
  const double dz = height / height_segments;
  double worst_outer = 0.0, worst_inner = 0.0, worst_dir = 0.0;
  int n_outer = 0, n_inner = 0;
  for (std::size_t i = 0; i < kc.size(); ++i) {
    const Vec3& p = mesh.vertices[i];
    const double rho = std::hypot(p.x, p.y);
    if (p.z < 2 * dz - 1e-9 || p.z > height - 2 * dz + 1e-9) continue;
    const Vec3 circle = normalized(Vec3{-p.y, p.x, 0.0});
    if (std::abs(rho - r_out) < 1e-9) {
      ++n_outer;
      worst_outer = std::max({worst_outer, std::abs(kc.k1[i] * r_out - 1.0), std::abs(kc.k2[i] * r_out)});
      worst_dir = std::max(worst_dir, line_angle(kc.d1[i], circle));
    } else if (std::abs(rho - r_in) < 1e-9) {
      ++n_inner;
      worst_inner = std::max({worst_inner, std::abs(kc.k1[i] * r_in), std::abs(kc.k2[i] * r_in + 1.0)});
      worst_dir = std::max(worst_dir, line_angle(kc.d2[i], circle));
    }
  }
  std::printf("[ rusinkiewicz ] wall r=%g..%g: outer (%d vertices) max |k r_out - (1, 0)| %.1e, "
              "inner (%d) max |k r_in - (0, -1)| %.1e, direction max %.1e rad\n",
              r_in, r_out, n_outer, worst_outer, n_inner, worst_inner, worst_dir);
  EXPECT_EQ(n_outer, segments * (height_segments - 3));
  EXPECT_EQ(n_inner, segments * (height_segments - 3));
  EXPECT_LT(worst_outer, 1e-12);
  EXPECT_LT(worst_inner, 1e-12);
  EXPECT_LT(worst_dir, 1e-10);
}

TEST(RusinkiewiczCurvature, ScaleEquivariantAndThreadIndependent) {
  const TriangleMesh mesh = test::make_ellipsoid(2.0, 1.5, 0.7, 3);
  TriangleMesh scaled = mesh;
  const double s = 8.0;  // a power of two: the scaled mesh is exact
  for (Vec3& v : scaled.vertices) v = v * s;
  const VertexCurvature k = rusinkiewicz_curvature(mesh);
  const VertexCurvature ks = rusinkiewicz_curvature(scaled);
  for (std::size_t i = 0; i < k.size(); ++i) {
    EXPECT_NEAR(ks.k1[i] * s, k.k1[i], 1e-12 * std::abs(k.k1[i]));
    EXPECT_NEAR(ks.k2[i] * s, k.k2[i], 1e-12 * std::abs(k.k2[i]));
  }
  VertexCurvature k_one;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    k_one = rusinkiewicz_curvature(mesh);
  }
  ASSERT_EQ(k_one.size(), k.size());
  EXPECT_EQ(std::memcmp(k_one.k1.data(), k.k1.data(), k.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(k_one.k2.data(), k.k2.data(), k.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(k_one.d1.data(), k.d1.data(), k.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(k_one.d2.data(), k.d2.data(), k.size() * sizeof(Vec3)), 0);
}

TEST(RusinkiewiczCurvature, ErrorGrowsWithTangentialJitter) {
  // Ellipsoid 3 x 2 x 1 from the unit icosphere (subdivision 4) with every vertex moved
  // tangentially by up to `jitter` mean edges in each of two tangent directions and put back
  // on the sphere (make_jittered_icosphere), then scaled: every vertex lies on the ellipsoid,
  // only the tessellation gets worse. Reported: mean and standard deviation over vertices of
  // the relative error of k1 and k2 (pooled).
  const double a = 3.0, b = 2.0, c = 1.0;
  const double jitters[] = {0.0, 0.05, 0.1, 0.15, 0.2, 0.25};
  std::vector<Stats> rows;
  for (double j : jitters) {
    const TriangleMesh mesh = scaled(test::make_jittered_icosphere(1.0, 4, j, 12345), a, b, c);
    for (const auto& f : mesh.triangles) {  // still a valid outward mesh
      const Vec3& p = mesh.vertices[f[0]];
      const Vec3 n = cross(mesh.vertices[f[1]] - p, mesh.vertices[f[2]] - p);
      ASSERT_GT(dot(n, Vec3{p.x / (a * a), p.y / (b * b), p.z / (c * c)}), 0.0);
    }
    const VertexCurvature kc = rusinkiewicz_curvature(mesh);
    expect_frames_valid(kc);
    rows.push_back(stats_of(ellipsoid_errors(kc, mesh, a, b, c)));
    const Stats& s = rows.back();
    std::printf("[ rusinkiewicz ] jittered ellipsoid 3x2x1 sub=4 jitter=%.2f edge: rel err mean %.2e std %.2e max %.2e\n",
                j, s.mean, s.stddev, s.max);
    char key[64];
    std::snprintf(key, sizeof key, "jitter_%03d_rel_err", static_cast<int>(std::lround(j * 100)));
    record(key, s);
  }
  // Measured: mean 9.7e-3 (std 9.9e-3) on the regular mesh, 1.09e-2, 1.39e-2, 1.80e-2, 2.25e-2
  // and 2.74e-2 (std 2.68e-2) at jitter 0.25. Asserted: the mean grows monotonically with the
  // jitter, and the worst mesh's mean and std are at least 2x the regular mesh's (2.8x and
  // 2.7x measured).
  for (std::size_t r = 1; r < rows.size(); ++r) EXPECT_GT(rows[r].mean, rows[r - 1].mean) << "row " << r;
  EXPECT_GT(rows.back().mean, 2.0 * rows.front().mean);
  EXPECT_GT(rows.back().stddev, 2.0 * rows.front().stddev);
}

TEST(RusinkiewiczCurvature, ErrorFollowsTheLongestEdgeOfThinTriangles) {
  // Ellipsoid 3 x 2 x 1 from UV spheres (make_uv_sphere, scaled): with 16 latitude bands,
  // going from 32 to 256 longitude segments makes the triangles 8x thinner (aspect about 1 to
  // 8 at the sphere's equator) and the mesh 8x denser, yet the error does not drop: it is set
  // by the long edges. Doubling the latitude bands instead halves the long edges and cuts it.
  const double a = 3.0, b = 2.0, c = 1.0;
  auto measure = [&](int n, int bands) {
    const TriangleMesh mesh = scaled(test::make_uv_sphere(1.0, n, bands), a, b, c);
    const VertexCurvature kc = rusinkiewicz_curvature(mesh);
    expect_frames_valid(kc);
    const Stats s = stats_of(ellipsoid_errors(kc, mesh, a, b, c));
    std::printf("[ rusinkiewicz ] uv ellipsoid 3x2x1 %dx%d (sphere equator aspect %.1f): rel err mean %.2e std %.2e max %.2e\n",
                n, bands, (kPi / bands) / (2 * kPi / n), s.mean, s.stddev, s.max);
    record("uv_ellipsoid_" + std::to_string(n) + "x" + std::to_string(bands) + "_rel_err", s);
    return s;
  };
  const Stats s32 = measure(32, 16);
  measure(64, 16);
  measure(128, 16);
  const Stats s256 = measure(256, 16);
  const Stats s32x32 = measure(32, 32);
  // Measured means: 5.40e-2, 4.96e-2, 4.89e-2, 4.86e-2 for 32..256 x 16; 1.85e-2 for 32 x 32.
  EXPECT_GT(s256.mean, 0.8 * s32.mean);   // 8x thinner and denser: less than 20% better
  EXPECT_LT(s32x32.mean, 0.5 * s32.mean);  // 2x shorter long edges: more than 2x better
}

TEST(RusinkiewiczCurvature, IsolatedVertexIsNaNAndBadInputThrows) {
  TriangleMesh mesh = test::make_icosphere(1.0, 2);
  mesh.vertices.push_back({3, 0, 0});
  const VertexCurvature kc = rusinkiewicz_curvature(mesh);
  const std::size_t iso = mesh.vertices.size() - 1;
  EXPECT_TRUE(std::isnan(kc.k1[iso]));
  EXPECT_TRUE(std::isnan(kc.k2[iso]));
  EXPECT_EQ(kc.normal[iso], Vec3{});
  for (std::size_t i = 0; i < iso; ++i) EXPECT_FALSE(std::isnan(kc.k1[i]));

  TriangleMesh no_faces;
  no_faces.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(rusinkiewicz_curvature(no_faces), InvalidInputError);
  TriangleMesh bad = test::make_icosphere(1.0, 1);
  bad.triangles[5][1] = 1000;
  EXPECT_THROW(rusinkiewicz_curvature(bad), InvalidInputError);
}

}  // namespace
}  // namespace medial
