// jet_curvature against closed forms: a quadratic saddle patch (reproduced exactly by both
// degrees), spheres (k1 = k2 = 1/R), the thick cylindrical wall (outer side (+1/r_out, 0),
// inner side (0, -1/r_in)), a thin wall whose two sides are closer than rho, a torus (a saddle
// on its inner half), the ellipsoid's principal curvatures and directions (oracles.h), plus
// properties (scale equivariance, the same bytes on 1 and 2 threads, undefined vertices) and
// options validation. Measured errors are printed; every bound asserted is the measured value
// with a stated margin (about 1.5x unless said otherwise).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "medial/curvature/jet_curvature.h"
#include "medial/errors.h"
#include "support/analytic_shapes.h"
#include "support/oracles.h"

namespace medial {
namespace {

const double kPi = 3.14159265358979323846;

// Angle in [0, pi/2] between two lines (direction sign ignored).
double line_angle(Vec3 a, Vec3 b) { return std::atan2(norm(cross(a, b)), std::abs(dot(a, b))); }

// The q-quantile (0 <= q <= 1, nearest rank) of x.
double quantile(std::vector<double> x, double q) {
  if (x.empty()) return 0.0;
  std::sort(x.begin(), x.end());
  const std::size_t k =
      std::min(x.size() - 1, static_cast<std::size_t>(std::floor(q * static_cast<double>(x.size()))));
  return x[k];
}

double max_of(const std::vector<double>& x) {
  return x.empty() ? 0.0 : *std::max_element(x.begin(), x.end());
}

void expect_frames_valid(const VertexCurvature& kc) {
  for (std::size_t i = 0; i < kc.size(); ++i) {
    ASSERT_FALSE(std::isnan(kc.k1[i])) << "vertex " << i;
    ASSERT_GE(kc.k1[i], kc.k2[i]);
    ASSERT_NEAR(norm(kc.d1[i]), 1.0, 1e-12);
    ASSERT_NEAR(norm(kc.d2[i]), 1.0, 1e-12);
    ASSERT_NEAR(norm(kc.normal[i]), 1.0, 1e-12);
    ASSERT_NEAR(dot(kc.d1[i], kc.d2[i]), 0.0, 1e-12);
    ASSERT_NEAR(dot(kc.d1[i], kc.normal[i]), 0.0, 1e-12);
    ASSERT_LT(norm(cross(kc.d1[i], kc.d2[i]) - kc.normal[i]), 1e-12);
  }
}

JetCurvatureOptions jet(double radius, int32_t degree) {
  JetCurvatureOptions o;
  o.radius = radius;
  o.degree = degree;
  return o;
}

// Height field z = f(x, y) over the grid [-half, half]^2 with n x n cells, each split into two
// triangles counter-clockwise seen from +z (outward = up). Node (i, j) is vertex i * (n + 1) + j.
template <class F>
TriangleMesh make_height_field(double half, int n, F f) {
  TriangleMesh m;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const double x = -half + 2.0 * half * i / n, y = -half + 2.0 * half * j / n;
      m.vertices.push_back({x, y, f(x, y)});
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int32_t a = i * (n + 1) + j, b = (i + 1) * (n + 1) + j, c = b + 1, d = a + 1;
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  }
  return m;
}

// Torus about the z axis, tube radius r around the circle of radius R in z = 0: vertex (i, j)
// at phi = 2 pi i / nu, theta = 2 pi j / nv is ((R + r cos theta) cos phi, (R + r cos theta)
// sin phi, r sin theta), exactly on the torus. Outward: d/dphi x d/dtheta is along
// (cos theta cos phi, cos theta sin phi, sin theta).
TriangleMesh make_torus(double R, double r, int nu, int nv) {
  TriangleMesh m;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const double phi = 2.0 * kPi * i / nu, th = 2.0 * kPi * j / nv;
      m.vertices.push_back(
          {(R + r * std::cos(th)) * std::cos(phi), (R + r * std::cos(th)) * std::sin(phi), r * std::sin(th)});
    }
  }
  auto id = [&](int i, int j) { return static_cast<int32_t>(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

TEST(JetCurvature, QuadraticSaddleIsReproducedExactly) {
  // z = kappa (x^2 - y^2) / 2 on a symmetric grid: the Max normal at the centre is +z exactly
  // (mirror symmetries x -> -x, y -> -y), so in the vertex's frame the surface is exactly a
  // quadratic graph and both jets reproduce it; the weights do not matter. Outward is +z, so
  // k = -z_xx: k1 = +kappa along y, k2 = -kappa along x, normal +z. Measured error <= 2e-15
  // for either degree; asserted < 1e-12.
  const double kappa = 0.8;
  const int n = 40;  // cells; the centre node is (20, 20)
  const TriangleMesh mesh =
      make_height_field(1.0, n, [&](double x, double y) { return 0.5 * kappa * (x * x - y * y); });
  const std::size_t centre = static_cast<std::size_t>(n / 2) * (n + 1) + n / 2;
  for (int degree = 2; degree <= 3; ++degree) {
    const VertexCurvature kc = jet_curvature(mesh, jet(0.3, degree));
    expect_frames_valid(kc);  // every vertex, the open border's one-sided balls included
    const double e1 = std::abs(kc.k1[centre] - kappa), e2 = std::abs(kc.k2[centre] + kappa);
    const double ad = line_angle(kc.d1[centre], {0, 1, 0}), an = line_angle(kc.normal[centre], {0, 0, 1});
    std::printf(
        "[ jet ] saddle kappa=%g degree %d: |k1 - kappa| %.1e, |k2 + kappa| %.1e, d1 angle "
        "%.1e, normal angle %.1e\n",
        kappa, degree, e1, e2, ad, an);
    EXPECT_LT(e1, 1e-12);
    EXPECT_LT(e2, 1e-12);
    EXPECT_LT(ad, 1e-12);
    EXPECT_LT(an, 1e-12);
    EXPECT_GT(dot(kc.normal[centre], {0, 0, 1}), 0.0);
  }
}

// |k R - 1| of both principal curvatures at every vertex of a sphere mesh of radius R.
std::vector<double> sphere_errors(const VertexCurvature& kc, double R) {
  std::vector<double> err;
  for (std::size_t i = 0; i < kc.size(); ++i) {
    err.push_back(std::abs(kc.k1[i] * R - 1.0));
    err.push_back(std::abs(kc.k2[i] * R - 1.0));
  }
  return err;
}

// The estimator's continuum limit on a sphere of radius 1 (infinitely fine, isotropic
// sampling) with falloff radius t: the weighted least-squares fit of c0 + a s / 2 (s = x^2 +
// y^2, the only terms left by the rotational symmetry; odd terms are orthogonal to them) to the
// sphere's height z = cos(alpha) - 1 over the tangent plane, weight (1 - d^2/t^2)^2 dA with d
// the chord (d^2 = 2 - 2 cos(alpha)) and dA = 2 pi sin(alpha) d alpha. Normal equations
// [[m0, m1/2], [m1/2, m2/4]] (c0, a) = (n0, n1/2) with m_k = int w s^k, n_k = int w s^k z,
// hence a = 2 (m0 n1 - m1 n0) / (m0 m2 - m1^2). Returns k R - 1 = -a - 1 (midpoint rule,
// 20000 steps: converged to 1e-9).
double sphere_continuum_bias(double t) {
  const int steps = 20000;
  const double amax = std::acos(1.0 - 0.5 * t * t);
  double m0 = 0, m1 = 0, m2 = 0, n0 = 0, n1 = 0;
  for (int i = 0; i < steps; ++i) {
    const double al = (i + 0.5) / steps * amax;
    const double d2 = 2.0 * (1.0 - std::cos(al));
    const double w = (1.0 - d2 / (t * t)) * (1.0 - d2 / (t * t)) * std::sin(al);
    const double sq = std::sin(al) * std::sin(al), z = std::cos(al) - 1.0;
    m0 += w;
    m1 += w * sq;
    m2 += w * sq * sq;
    n0 += w * z;
    n1 += w * sq * z;
  }
  const double a = 2.0 * (m0 * n1 - m1 * n0) / (m0 * m2 - m1 * m1);
  return -a - 1.0;
}

TEST(JetCurvature, IcosphereGivesOneOverR) {
  // Sphere R = 2, subdivisions 4 to 6, rho = 3 median edges (about 35 vertices per ball).
  // The sphere is not a polynomial graph: its quartic term leaks into the fitted quadratic,
  // a truncation bias k R - 1 = (rho/R)^2 / 6 + O((rho/R)^4) (header, "Bias"), positive, the
  // same for both degrees (the sphere is even about every vertex). rho/R = 0.236, 0.118, 0.059:
  // measured median k R - 1 = 9.54e-3, 2.37e-3, 5.89e-4 = 1.031, 1.023, 1.018 x (rho/R)^2/6,
  // the excess being the O((rho/R)^4) term (the continuum limit, sphere_continuum_bias, is
  // 1.008, 1.002, 1.0005 x) plus the tessellation's share, which stays as rho stays 3 edges.
  // Per vertex the ratio spreads by the tessellation: (k R - 1) / ((rho/R)^2/6) in [0.986,
  // 1.070], [0.979, 1.058], [0.978, 1.055] (sub 4, 5, 6; both degrees alike); asserted in
  // [0.967, 1.105] (1.5x the measured deviation from 1). At sub 6 max |k R - 1| = 6.1e-4,
  // asserted < 9e-4 (a bias below 1e-3 needs rho / R below about 0.077).
  // Normals: the fitted normal is within 4.3e-5 rad of the exact one (sub 4, degree 3; 9.3e-6
  // for degree 2); asserted < 1e-4.
  const double R = 2.0;
  for (int sub = 4; sub <= 6; ++sub) {
    const TriangleMesh mesh = test::make_icosphere(R, sub);
    const double rho = 3.0 * median_edge_length(mesh);
    const double t = rho / R, lead = t * t / 6.0;
    for (int degree = 2; degree <= 3; ++degree) {
      const VertexCurvature kc = jet_curvature(mesh, jet(rho, degree));
      expect_frames_valid(kc);
      const std::vector<double> err = sphere_errors(kc, R);
      std::vector<double> ratio, normal_angle;
      for (std::size_t i = 0; i < kc.size(); ++i) {
        ratio.push_back((kc.k1[i] * R - 1.0) / lead);
        ratio.push_back((kc.k2[i] * R - 1.0) / lead);
        normal_angle.push_back(line_angle(kc.normal[i], normalized(mesh.vertices[i])));
      }
      std::printf(
          "[ jet ] icosphere R=%g sub=%d (%zu vertices) rho=%.4f (rho/R %.4f) degree %d: |k R - "
          "1| median %.3e p90 %.3e max %.3e; (k R - 1) / ((rho/R)^2/6) in [%.4f, %.4f] "
          "(continuum %.4f); normal angle max %.1e rad\n",
          R, sub, kc.size(), rho, t, degree, quantile(err, 0.5), quantile(err, 0.9), max_of(err),
          *std::min_element(ratio.begin(), ratio.end()), max_of(ratio), sphere_continuum_bias(t) / lead,
          max_of(normal_angle));
      EXPECT_GT(*std::min_element(ratio.begin(), ratio.end()), 0.967);
      EXPECT_LT(max_of(ratio), 1.105);
      EXPECT_LT(max_of(normal_angle), 1e-4);
      if (sub == 6) {
        EXPECT_LT(max_of(err), 9e-4);
      }
    }
  }
}

TEST(JetCurvature, ResultDependsOnTheSurfaceNotTheTessellation) {
  // One sphere (R = 2) and one rho = 0.4 (rho/R = 0.2) on four tessellations: icospheres of
  // subdivisions 4 (2.5 median edges per rho) and 5 (5 edges), the latter jittered by a
  // quarter edge, and a UV sphere 128 x 64 (poles, long thin triangles). The point-area
  // weights make the fit approximate a surface integral, so every mesh gives the continuum
  // value k R - 1 = sphere_continuum_bias(0.2) = 6.706e-3 up to its tessellation's share.
  // Measured worst relative deviation from it over vertices (k1 and k2): 20.5% (sub 4, rho
  // only 2.5 edges), 1.1% (sub 5), 3.2% (jittered), 8.6% (UV, near the poles); medians
  // -5.5%, -0.05%, -0.03%, -1.5%. Asserted: 30% for sub 4, 13% for the others; medians 8%
  // and 2.5%.
  const double R = 2.0, rho = 0.4;
  const double continuum = sphere_continuum_bias(rho / R);
  const std::vector<TriangleMesh> meshes = {test::make_icosphere(R, 4), test::make_icosphere(R, 5),
                                            test::make_jittered_icosphere(R, 5, 0.25, 12345),
                                            test::make_uv_sphere(R, 128, 64)};
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const VertexCurvature kc = jet_curvature(meshes[m], jet(rho, 3));
    expect_frames_valid(kc);
    std::vector<double> dev, absdev;
    for (std::size_t i = 0; i < kc.size(); ++i) {
      for (double k : {kc.k1[i], kc.k2[i]}) {
        dev.push_back((k * R - 1.0) / continuum - 1.0);
        absdev.push_back(std::abs(dev.back()));
      }
    }
    std::printf(
        "[ jet ] sphere mesh %zu (%zu vertices, median edge %.4f) rho=%g: (k R - 1) / "
        "continuum %.4e - 1: median %+.4f, p10 %+.4f, p90 %+.4f, worst |.| %.4f\n",
        m, kc.size(), median_edge_length(meshes[m]), rho, continuum, quantile(dev, 0.5), quantile(dev, 0.1),
        quantile(dev, 0.9), max_of(absdev));
    EXPECT_LT(max_of(absdev), m == 0 ? 0.30 : 0.13) << "mesh " << m;
    EXPECT_LT(std::abs(quantile(dev, 0.5)), m == 0 ? 0.08 : 0.025) << "mesh " << m;
  }
}

TEST(JetCurvature, CylindricalWallSides) {
  // Thick wall r_in = 1, r_out = 2, height 3 (128 segments, 48 rows), rho = 0.3; vertices of
  // the outer and inner walls at least rho + 0.1 from a cap. Exact: outer (k1, k2) = (1/r_out,
  // 0), d1 around the axis; inner (0, -1/r_in), d2 around the axis. The jet's bias across a
  // cylinder is (rho/r)^2 / 8 + O((rho/r)^4) in k r (header, "Bias"), none along it. Measured
  // (every vertex alike, both degrees): outer k1 r_out - 1 = 2.517e-3 = 0.895 x (rho/r_out)^2/8
  // (with 3 arc edges per rho the tessellation takes 10%: 2.799e-3 and 2.818e-3 on the 2x and
  // 4x finer walls), k2 r_out = 6.0e-7; inner k2 r_in + 1 = -1.1287e-2 = 1.0033 x
  // -(rho/r_in)^2/8, k1 r_in = -1.2e-5; directions exact to 1.4e-15 rad. Asserted: 1.5x the
  // measured deviations (ratio within 0.16 and 0.005 of 1; |k2 r_out| < 1e-6, |k1 r_in| <
  // 2e-5; directions < 1e-12).
  const double r_in = 1.0, r_out = 2.0, height = 3.0;
  const int segments = 128, height_segments = 48;
  const TriangleMesh mesh = test::make_cylindrical_wall(r_in, r_out, height, segments, height_segments, 8);
  const double rho = 0.3;
  const double lead_out = std::pow(rho / r_out, 2) / 8.0, lead_in = std::pow(rho / r_in, 2) / 8.0;
  for (int degree = 2; degree <= 3; ++degree) {
    const VertexCurvature kc = jet_curvature(mesh, jet(rho, degree));
    expect_frames_valid(kc);
    std::vector<double> out_ratio, out_axial, in_ratio, in_axial, dir;
    for (std::size_t i = 0; i < kc.size(); ++i) {
      const Vec3& p = mesh.vertices[i];
      const double r = std::hypot(p.x, p.y);
      if (p.z < rho + 0.1 || p.z > height - rho - 0.1) continue;
      const Vec3 circle = normalized(Vec3{-p.y, p.x, 0.0});
      if (std::abs(r - r_out) < 1e-9) {
        out_ratio.push_back(std::abs((kc.k1[i] * r_out - 1.0) / lead_out - 1.0));
        out_axial.push_back(std::abs(kc.k2[i] * r_out));
        dir.push_back(line_angle(kc.d1[i], circle));
      } else if (std::abs(r - r_in) < 1e-9) {
        in_ratio.push_back(std::abs((kc.k2[i] * r_in + 1.0) / -lead_in - 1.0));
        in_axial.push_back(std::abs(kc.k1[i] * r_in));
        dir.push_back(line_angle(kc.d2[i], circle));
      }
    }
    std::printf(
        "[ jet ] wall r=%g..%g rho=%g degree %d: outer (%zu vertices) |(k1 r - 1) / "
        "((rho/r)^2/8) - 1| max %.4f, |k2 r| max %.1e; inner (%zu) |(k2 r + 1) / "
        "(-(rho/r)^2/8) - 1| max %.4f, |k1 r| max %.1e; direction max %.1e rad\n",
        r_in, r_out, rho, degree, out_ratio.size(), max_of(out_ratio), max_of(out_axial), in_ratio.size(),
        max_of(in_ratio), max_of(in_axial), max_of(dir));
    EXPECT_GT(out_ratio.size(), 4000u);
    EXPECT_GT(in_ratio.size(), 4000u);
    EXPECT_LT(max_of(out_ratio), 0.16);
    EXPECT_LT(max_of(out_axial), 1e-6);
    EXPECT_LT(max_of(in_ratio), 0.005);
    EXPECT_LT(max_of(in_axial), 2e-5);
    EXPECT_LT(max_of(dir), 1e-12);
  }
}

TEST(JetCurvature, ThinWallSidesStaySeparate) {
  // A wall 0.05 thick (r_in = 1, r_out = 1.05) with rho = 0.25: every ball holds the other
  // side's vertices (0.05 away), but only through the rim, so the search does not take them
  // and the two sides keep their own curvatures, (1/r_out, 0) biased by (rho/r_out)^2/8 and
  // (0, -1/r_in) biased by -(rho/r_in)^2/8. The normal test (min_normal_dot = 0) is not what
  // separates them: with it off (-1) these vertices get the same bytes. Measured (vertices
  // rho + 0.1 from the caps, 3456 per side): |(k1 r_out - 1) / bias - 1| <= 0.0195 outside,
  // |(k2 r_in + 1) / bias - 1| <= 0.0087 inside, |k r| <= 7.3e-6 along the axis; asserted
  // 0.03, 0.013 and 1.1e-5.
  const double r_in = 1.0, r_out = 1.05, height = 2.0;
  const TriangleMesh mesh = test::make_cylindrical_wall(r_in, r_out, height, 128, 40, 1);
  const double rho = 0.25;
  ASSERT_LT(r_out - r_in, 0.5 * rho);
  const double lead_out = std::pow(rho / r_out, 2) / 8.0, lead_in = std::pow(rho / r_in, 2) / 8.0;
  std::vector<std::size_t> sides;  // the wall vertices tested
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& p = mesh.vertices[i];
    if (p.z >= rho + 0.1 && p.z <= height - rho - 0.1) sides.push_back(i);
  }
  VertexCurvature results[2];
  for (int run = 0; run < 2; ++run) {
    JetCurvatureOptions o = jet(rho, 3);
    o.min_normal_dot = run == 0 ? 0.0 : -1.0;
    results[run] = jet_curvature(mesh, o);
    const VertexCurvature& kc = results[run];
    expect_frames_valid(kc);
    std::vector<double> e_out, e_in, axial;
    for (std::size_t i : sides) {
      const Vec3& p = mesh.vertices[i];
      const double r = std::hypot(p.x, p.y);
      if (std::abs(r - r_out) < 1e-9) {
        e_out.push_back(std::abs((kc.k1[i] * r_out - 1.0) / lead_out - 1.0));
        axial.push_back(std::abs(kc.k2[i] * r_out));
      } else if (std::abs(r - r_in) < 1e-9) {
        e_in.push_back(std::abs((kc.k2[i] * r_in + 1.0) / -lead_in - 1.0));
        axial.push_back(std::abs(kc.k1[i] * r_in));
      }
    }
    std::printf(
        "[ jet ] thin wall r=%g..%g rho=%g min_normal_dot %g: outer (%zu) |(k1 r - 1) / bias - "
        "1| max %.4f; inner (%zu) |(k2 r + 1) / bias - 1| max %.4f; axial |k r| max %.1e\n",
        r_in, r_out, rho, o.min_normal_dot, e_out.size(), max_of(e_out), e_in.size(), max_of(e_in),
        max_of(axial));
    EXPECT_EQ(e_out.size(), 3456u);
    EXPECT_EQ(e_in.size(), 3456u);
    EXPECT_LT(max_of(e_out), 0.03);
    EXPECT_LT(max_of(e_in), 0.013);
    EXPECT_LT(max_of(axial), 1.1e-5);
  }
  for (std::size_t i : sides) {
    ASSERT_EQ(std::memcmp(&results[0].k1[i], &results[1].k1[i], sizeof(double)), 0) << i;
    ASSERT_EQ(std::memcmp(&results[0].k2[i], &results[1].k2[i], sizeof(double)), 0) << i;
    ASSERT_EQ(std::memcmp(&results[0].d1[i], &results[1].d1[i], sizeof(Vec3)), 0) << i;
  }
}

TEST(JetCurvature, TorusIncludingItsSaddleHalf) {
  // Torus R = 3, r = 1 (192 x 64 vertices, exactly on the surface), rho = 3 median edges. At
  // tube angle theta (cos theta = (rho_xy - R) / r): k1 = 1/r across the tube (d1 along the
  // meridian circle), k2 = cos theta / (R + r cos theta) along the parallel, negative on the
  // inner half: a saddle. Measured, degree 2 / 3: |k1 - 1/r| r max 1.096e-2 / 1.096e-2 (the
  // bias across the tube, close to the cylinder's (rho/r)^2/8 = 1.08e-2), |k2 - k2_exact| r
  // max 9.3e-4 / 6.6e-4, d1 angle max 1.9e-3 / 1.2e-5 rad (the cubic terms absorb the odd part
  // of the surface, which otherwise tilts the fitted gradient); on the saddle part
  // (cos theta < -1/2, 4032 vertices) k2 < 0 at every vertex and |k2 / k2_exact - 1| max
  // 3.0e-3 / 2.8e-3. Asserted: 1.5x these.
  const double R = 3.0, r = 1.0;
  const TriangleMesh mesh = make_torus(R, r, 192, 64);
  const double rho = 3.0 * median_edge_length(mesh);
  struct Bounds {
    double e1, e2, d1, saddle;
  };
  const Bounds bounds[2] = {{1.65e-2, 1.4e-3, 2.9e-3, 4.5e-3}, {1.65e-2, 1.0e-3, 1.8e-5, 4.3e-3}};
  for (int degree = 2; degree <= 3; ++degree) {
    const Bounds& bd = bounds[degree - 2];
    const VertexCurvature kc = jet_curvature(mesh, jet(rho, degree));
    expect_frames_valid(kc);
    std::vector<double> e1, e2, a1, e2_saddle;
    int negative = 0, saddle = 0;
    for (std::size_t i = 0; i < kc.size(); ++i) {
      const Vec3& p = mesh.vertices[i];
      const double rr = std::hypot(p.x, p.y);
      const double cos_th = (rr - R) / r;
      const double k_tube = 1.0 / r, k_par = cos_th / (R + r * cos_th);
      const Vec3 parallel = normalized(Vec3{-p.y, p.x, 0.0});
      const Vec3 outward = normalized(Vec3{(rr - R) * p.x / rr, (rr - R) * p.y / rr, p.z});
      const Vec3 meridian = cross(parallel, outward);
      e1.push_back(std::abs(kc.k1[i] - k_tube) * r);
      e2.push_back(std::abs(kc.k2[i] - k_par) * r);
      a1.push_back(line_angle(kc.d1[i], meridian));
      if (cos_th < -0.5) {
        ++saddle;
        if (kc.k2[i] < 0.0) ++negative;
        e2_saddle.push_back(std::abs(kc.k2[i] - k_par) / std::abs(k_par));
      }
    }
    std::printf(
        "[ jet ] torus R=%g r=%g (%zu vertices) rho=%.4f degree %d: |k1 - 1/r| r median %.3e "
        "p90 %.3e max %.3e; |k2 - k2_exact| r median %.3e max %.3e; d1 angle max %.1e rad; "
        "saddle (cos theta < -1/2, %d vertices): k2 < 0 at %d, |k2 / k2_exact - 1| max %.3e\n",
        R, r, kc.size(), rho, degree, quantile(e1, 0.5), quantile(e1, 0.9), max_of(e1), quantile(e2, 0.5),
        max_of(e2), max_of(a1), saddle, negative, max_of(e2_saddle));
    EXPECT_LT(max_of(e1), bd.e1);
    EXPECT_LT(max_of(e2), bd.e2);
    EXPECT_LT(max_of(a1), bd.d1);
    EXPECT_EQ(saddle, 4032);
    EXPECT_EQ(negative, saddle);
    EXPECT_LT(max_of(e2_saddle), bd.saddle);
  }
}

TEST(JetCurvature, EllipsoidMatchesClosedForm) {
  // Ellipsoid 3 x 2 x 1 (make_ellipsoid, subdivisions 4 and 5), rho = 3 median edges (0.46,
  // 0.23). Per vertex the relative error |k_i - k_i,exact| / k_i,exact of each principal
  // curvature (pooled), the angle between the fitted and exact normals, and the angle between
  // the estimated and exact d1 where the exact curvatures differ by at least 20% of k1 (the
  // umbilics and their neighbourhoods excluded). The error is mostly the jet's bias, which
  // grows as (rho k)^2: at sub 4 rho exceeds the smallest radius of curvature (1/3, at the
  // ends of the long axis), hence its large p90. Measured (degree 2 / degree 3):
  //   sub 4: rel err median 2.85e-2 / 2.78e-2, p90 8.48e-2 / 9.35e-2; d1 median 1.96e-2 /
  //          4.38e-3, p90 4.73e-2 / 1.89e-2 rad; normal max 7.8e-2 / 8.7e-3 rad;
  //   sub 5: rel err median 7.39e-3 / 6.87e-3, p90 2.10e-2 / 2.15e-2; d1 median 4.72e-3 /
  //          9.50e-4, p90 1.17e-2 / 4.19e-3 rad; normal max 1.9e-2 / 8.1e-4 rad.
  // The median falls 3.9x / 4.0x from sub 4 to sub 5 (rho halves). Degree 3 gets the normal
  // and the directions much better (the cubic terms absorb the odd part of the surface, which
  // tilts a quadric's gradient), the curvatures alike. Asserted: 1.5x each measured value, and
  // the median falling at least 3x.
  const double a = 3.0, b = 2.0, c = 1.0;
  struct Bounds {
    double median, p90, d1_median, d1_p90, normal_max;
  };
  const Bounds bounds[2][2] = {
      {{4.3e-2, 0.127, 2.9e-2, 7.1e-2, 0.117}, {4.2e-2, 0.140, 6.6e-3, 2.8e-2, 1.3e-2}},
      {{1.1e-2, 3.2e-2, 7.1e-3, 1.76e-2, 2.9e-2}, {1.03e-2, 3.2e-2, 1.43e-3, 6.3e-3, 1.22e-3}}};
  double previous_median[2] = {0.0, 0.0};
  for (int sub = 4; sub <= 5; ++sub) {
    const TriangleMesh mesh = test::make_ellipsoid(a, b, c, sub);
    const double rho = 3.0 * median_edge_length(mesh);
    for (int degree = 2; degree <= 3; ++degree) {
      const Bounds& bd = bounds[sub - 4][degree - 2];
      const VertexCurvature kc = jet_curvature(mesh, jet(rho, degree));
      expect_frames_valid(kc);
      std::vector<double> err, angle, normal_angle;
      for (std::size_t i = 0; i < kc.size(); ++i) {
        const test::EllipsoidCurvature ex = test::ellipsoid_principal_curvatures(a, b, c, mesh.vertices[i]);
        err.push_back(std::abs(kc.k1[i] - ex.k1) / ex.k1);
        err.push_back(std::abs(kc.k2[i] - ex.k2) / ex.k2);
        normal_angle.push_back(line_angle(kc.normal[i], ex.normal));
        if (ex.k1 - ex.k2 > 0.2 * ex.k1) angle.push_back(line_angle(kc.d1[i], ex.d1));
      }
      const double median = quantile(err, 0.5);
      std::printf(
          "[ jet ] ellipsoid %gx%gx%g sub=%d (%zu vertices) rho=%.4f degree %d: rel err median "
          "%.3e p90 %.3e max %.3e; d1 angle (%zu vertices) median %.2e p90 %.2e max %.2e rad; "
          "normal angle max %.1e rad\n",
          a, b, c, sub, kc.size(), rho, degree, median, quantile(err, 0.9), max_of(err), angle.size(),
          quantile(angle, 0.5), quantile(angle, 0.9), max_of(angle), max_of(normal_angle));
      EXPECT_LT(median, bd.median);
      EXPECT_LT(quantile(err, 0.9), bd.p90);
      EXPECT_GT(angle.size(), kc.size() / 2);
      EXPECT_LT(quantile(angle, 0.5), bd.d1_median);
      EXPECT_LT(quantile(angle, 0.9), bd.d1_p90);
      EXPECT_LT(max_of(normal_angle), bd.normal_max);
      if (sub == 5) {
        EXPECT_LT(median, previous_median[degree - 2] / 3.0);
      }
      previous_median[degree - 2] = median;
    }
  }
}

TEST(JetCurvature, GrownNeighbourhoodsOnACoarseMesh) {
  // rho = 1e-3 on unit icospheres of median edge 0.31 (sub 2) and 0.16 (sub 3): each ball
  // holds only its vertex, so every neighbourhood grows to the min_neighbours nearest vertices
  // through the edges, with the falloff radius 1.5x the farthest of them. The result is still
  // the sphere's curvature, biased like a ball of that falloff radius (header, "Bias").
  // Measured max |k R - 1| for min_neighbours auto / 40: degree 2 9.2e-2 / 0.309 (sub 2),
  // 2.23e-2 / 6.57e-2 (sub 3); degree 3 0.155 / 0.303 (sub 2), 3.06e-2 / 6.48e-2 (sub 3).
  // Asserted: 1.5x these.
  const double R = 1.0;
  const double bounds[2][2][2] = {{{0.138, 0.46}, {0.23, 0.45}}, {{3.3e-2, 9.9e-2}, {4.6e-2, 9.7e-2}}};
  for (int sub = 2; sub <= 3; ++sub) {
    const TriangleMesh mesh = test::make_icosphere(R, sub);
    for (int degree = 2; degree <= 3; ++degree) {
      for (int32_t mn : {0, 40}) {
        JetCurvatureOptions o = jet(1e-3, degree);
        o.min_neighbours = mn;
        const VertexCurvature kc = jet_curvature(mesh, o);
        expect_frames_valid(kc);
        const std::vector<double> err = sphere_errors(kc, R);
        std::printf(
            "[ jet ] grown: icosphere sub=%d (%zu vertices, edge %.3f) degree %d min_neighbours "
            "%d: |k R - 1| median %.3e max %.3e\n",
            sub, kc.size(), median_edge_length(mesh), degree, o.effective_min_neighbours(),
            quantile(err, 0.5), max_of(err));
        EXPECT_LT(max_of(err), bounds[sub - 2][degree - 2][mn == 0 ? 0 : 1]);
      }
    }
  }
}

TEST(JetCurvature, UndefinedVerticesGetNaN) {
  // A lone triangle (3 < 6 unknowns) plus an unreferenced vertex; and a strip one quad wide,
  // whose vertices lie on two lines (y^2 = y on them: the quadratic columns are dependent).
  TriangleMesh tri;
  tri.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}};
  tri.triangles = {{0, 1, 2}};
  const VertexCurvature kt = jet_curvature(tri, jet(10.0, 2));
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::isnan(kt.k1[i]) && std::isnan(kt.k2[i])) << i;
    EXPECT_EQ(kt.d1[i], Vec3{});
    EXPECT_EQ(kt.d2[i], Vec3{});
    EXPECT_NEAR(norm(kt.normal[i] - Vec3{0, 0, 1}), 0.0, 1e-15) << "the Max normal is kept";
  }
  EXPECT_TRUE(std::isnan(kt.k1[3]) && std::isnan(kt.k2[3]));
  EXPECT_EQ(kt.normal[3], Vec3{});
  TriangleMesh strip;
  const int n = 30;
  for (int i = 0; i <= n; ++i) {
    strip.vertices.push_back({0.1 * i, 0.0, 0.0});
    strip.vertices.push_back({0.1 * i, 0.1, 0.0});
  }
  for (int32_t i = 0; i < n; ++i) {
    strip.triangles.push_back({2 * i, 2 * i + 2, 2 * i + 3});
    strip.triangles.push_back({2 * i, 2 * i + 3, 2 * i + 1});
  }
  for (int degree = 2; degree <= 3; ++degree) {
    const VertexCurvature ks = jet_curvature(strip, jet(1.0, degree));
    for (std::size_t i = 0; i < ks.size(); ++i) {
      EXPECT_TRUE(std::isnan(ks.k1[i])) << "degree " << degree << " vertex " << i;
      EXPECT_EQ(ks.d1[i], Vec3{});
      EXPECT_NEAR(norm(ks.normal[i]), 1.0, 1e-12);
    }
  }
}

TEST(JetCurvature, ScaleEquivariantAndThreadIndependent) {
  const TriangleMesh mesh = test::make_ellipsoid(3.0, 2.0, 1.0, 4);
  const double rho = 3.0 * median_edge_length(mesh);
  TriangleMesh big = mesh;
  const double s = 8.0;  // a power of two: the scaled mesh is exact
  for (Vec3& v : big.vertices) v = v * s;
  const VertexCurvature k = jet_curvature(mesh, jet(rho, 3));
  const VertexCurvature ks = jet_curvature(big, jet(rho * s, 3));
  for (std::size_t i = 0; i < k.size(); ++i) {
    EXPECT_NEAR(ks.k1[i] * s, k.k1[i], 1e-12 * std::abs(k.k1[i]));
    EXPECT_NEAR(ks.k2[i] * s, k.k2[i], 1e-12 * std::abs(k.k2[i]));
    EXPECT_LT(norm(ks.d1[i] - k.d1[i]), 1e-12);
  }
  for (int degree = 2; degree <= 3; ++degree) {
    VertexCurvature runs[2];
    for (int threads = 1; threads <= 2; ++threads) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                static_cast<std::size_t>(threads));
      runs[threads - 1] = jet_curvature(mesh, jet(rho, degree));
    }
    const VertexCurvature& a = runs[0];
    const VertexCurvature& b = runs[1];
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.k1.data(), b.k1.data(), a.size() * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(a.k2.data(), b.k2.data(), a.size() * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(a.d1.data(), b.d1.data(), a.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(std::memcmp(a.d2.data(), b.d2.data(), a.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(std::memcmp(a.normal.data(), b.normal.data(), a.size() * sizeof(Vec3)), 0);
  }
}

TEST(JetCurvature, OptionsValidation) {
  const TriangleMesh mesh = test::make_icosphere(1.0, 1);
  auto expect_throws = [&](const JetCurvatureOptions& o, const std::string& field) {
    try {
      o.validate();
      ADD_FAILURE() << "validate() accepted a bad " << field;
    } catch (const InvalidInputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    EXPECT_THROW(jet_curvature(mesh, o), InvalidInputError);
  };
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (double r : {0.0, -1.0, nan, inf}) expect_throws(jet(r, 3), "radius");
  expect_throws(JetCurvatureOptions{}, "radius");  // the default radius 0 must be set
  for (int32_t d : {0, 1, 4}) expect_throws(jet(0.5, d), "degree");
  for (auto [degree, mn] : {std::pair<int32_t, int32_t>{2, 5}, {3, 9}, {3, -1}, {2, 1000001}}) {
    JetCurvatureOptions o = jet(0.5, degree);
    o.min_neighbours = mn;
    expect_throws(o, "min_neighbours");
  }
  for (double dmin : {-1.5, 1.01, nan}) {
    JetCurvatureOptions o = jet(0.5, 3);
    o.min_normal_dot = dmin;
    expect_throws(o, "min_normal_dot");
  }
  JetCurvatureOptions ok = jet(0.5, 2);
  ok.min_neighbours = 6;
  ok.min_normal_dot = -1.0;
  EXPECT_NO_THROW(ok.validate());
  EXPECT_EQ(jet(0.5, 2).effective_min_neighbours(), 12);
  EXPECT_EQ(jet(0.5, 3).effective_min_neighbours(), 20);
  EXPECT_EQ(ok.effective_min_neighbours(), 6);
  EXPECT_THROW(jet_curvature(TriangleMesh{}, jet(0.5, 3)), InvalidInputError);  // no triangle
}

}  // namespace
}  // namespace medial
