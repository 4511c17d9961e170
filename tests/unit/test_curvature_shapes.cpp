// Tests of the curvature test solids (tests/support/curvature_shapes.h).
//
// Meshes: topology by the independent count of oracles.h (every edge in exactly two triangles
// with opposite orientation, vertex fans closed, no duplicates, no zero-area triangle), signed
// volume against closed forms (exact mesh volumes where the tessellation allows one), every
// vertex on the smooth surface by an implicit equation written here.
// Truth functions: closed-form values at known points, frame checks (unit, orthogonal,
// d1 x d2 = n, k1 >= k2) and the shape operator S v = D_v n recovered by central differences
// of normals: of the truth function's own normal field for the tube shapes (the nearest-point
// projection makes it the normal of the parallel surfaces, whose tangential derivative on the
// surface is S) and, for the blob, of a normal field computed here from central differences
// of F alone, so the automatic-differentiation Hessian is checked against plain F values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "support/analytic_shapes.h"
#include "support/curvature_shapes.h"
#include "support/oracles.h"

namespace medial::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

using Truth = std::function<SurfaceCurvature(Vec3)>;

void expect_closed_oriented_manifold(const TriangleMesh& mesh, int64_t euler) {
  const MeshTopology t = mesh_topology(mesh);
  EXPECT_TRUE(t.closed_oriented_manifold())
      << "boundary " << t.boundary_edges << " non-manifold " << t.non_manifold_edges << " misoriented "
      << t.misoriented_edges << " bad vertices " << t.non_manifold_vertices << " unreferenced "
      << t.unreferenced_vertices << " duplicates " << t.duplicate_vertices << " degenerate "
      << t.degenerate_triangles;
  EXPECT_EQ(t.euler_characteristic, euler);
}

double triangle_area(const TriangleMesh& mesh, const std::array<int32_t, 3>& f) {
  const Vec3 a = mesh.vertices[f[0]], b = mesh.vertices[f[1]], c = mesh.vertices[f[2]];
  return 0.5 * norm(cross(b - a, c - a));
}

// Smallest triangle area relative to the mean area.
double min_relative_area(const TriangleMesh& mesh) {
  double lo = std::numeric_limits<double>::infinity(), sum = 0.0;
  for (const auto& f : mesh.triangles) {
    const double a = triangle_area(mesh, f);
    lo = std::min(lo, a);
    sum += a;
  }
  return lo / (sum / static_cast<double>(mesh.triangles.size()));
}

// Largest and smallest interior angle over all triangles (degrees).
void angle_range(const TriangleMesh& mesh, double& min_deg, double& max_deg) {
  min_deg = 180.0, max_deg = 0.0;
  for (const auto& f : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 o = mesh.vertices[f[k]], p = mesh.vertices[f[(k + 1) % 3]],
                 q = mesh.vertices[f[(k + 2) % 3]];
      const double c = dot(normalized(p - o), normalized(q - o));
      const double deg = std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi;
      min_deg = std::min(min_deg, deg);
      max_deg = std::max(max_deg, deg);
    }
  }
}

// Every triangle seen positively from the origin: a . (b x c) > 0.
int64_t count_not_star_positive(const TriangleMesh& mesh) {
  int64_t bad = 0;
  for (const auto& f : mesh.triangles)
    if (!(dot(mesh.vertices[f[0]], cross(mesh.vertices[f[1]], mesh.vertices[f[2]])) > 0.0)) ++bad;
  return bad;
}

// Unit, tangent, orthogonal, right-handed frame with k1 >= k2.
void expect_valid_frame(const SurfaceCurvature& s) {
  ASSERT_TRUE(curvature_defined(s));
  EXPECT_NEAR(norm(s.normal), 1.0, 1e-12);
  EXPECT_NEAR(norm(s.d1), 1.0, 1e-12);
  EXPECT_NEAR(norm(s.d2), 1.0, 1e-12);
  EXPECT_NEAR(dot(s.d1, s.normal), 0.0, 1e-12);
  EXPECT_NEAR(dot(s.d2, s.normal), 0.0, 1e-12);
  EXPECT_NEAR(dot(s.d1, s.d2), 0.0, 1e-12);
  EXPECT_LT(norm(cross(s.d1, s.d2) - s.normal), 1e-12);
  EXPECT_GE(s.k1, s.k2);
}

// Shape operator from a normal field by central differences along d1 and d2:
// M_ab = d_a . (n(p + t d_b) - n(p - t d_b)) / (2 t). Expect M = diag(k1, k2).
void expect_shape_operator(const SurfaceCurvature& s, const std::function<Vec3(Vec3)>& normal_field,
                           double step, double tol) {
  const Vec3 dirs[2] = {s.d1, s.d2};
  double m[2][2];
  for (int b = 0; b < 2; ++b) {
    const Vec3 dn =
        (normal_field(s.point + dirs[b] * step) - normal_field(s.point - dirs[b] * step)) / (2.0 * step);
    for (int a = 0; a < 2; ++a) m[a][b] = dot(dirs[a], dn);
  }
  const double scale = std::max({1.0, std::abs(s.k1), std::abs(s.k2)});
  EXPECT_NEAR(m[0][0], s.k1, tol * scale) << "at " << s.point.x << " " << s.point.y << " " << s.point.z;
  EXPECT_NEAR(m[1][1], s.k2, tol * scale) << "at " << s.point.x << " " << s.point.y << " " << s.point.z;
  EXPECT_NEAR(m[0][1], 0.0, tol * scale);
  EXPECT_NEAR(m[1][0], 0.0, tol * scale);
}

void expect_shape_operator_from_truth(const Truth& truth, Vec3 p, double step, double tol) {
  const SurfaceCurvature s = truth(p);
  expect_valid_frame(s);
  expect_shape_operator(
      s, [&](Vec3 q) { return truth(q).normal; }, step, tol);
}

// Off-surface queries: the returned point is the nearest one, i.e. |p - point| equals the
// independent distance and p - point is along the normal.
void expect_nearest_point(const Truth& truth, const std::function<double(Vec3)>& surface_distance, Vec3 p) {
  const SurfaceCurvature s = truth(p);
  const Vec3 d = p - s.point;
  EXPECT_NEAR(norm(d), surface_distance(p), 1e-12);
  EXPECT_LT(norm(cross(d, s.normal)), 1e-12);
}

// Volume of the solid swept by revolving the polygon (profile points from the axis to the axis,
// closed by the axis) about z: sum of frustums pi/3 dz (r0^2 + r0 r1 + r1^2).
struct RhoZ {
  double rho, z;
};
double revolved_volume(const std::vector<RhoZ>& profile) {
  double v = 0.0;
  for (size_t i = 0; i + 1 < profile.size(); ++i) {
    const RhoZ a = profile[i], b = profile[i + 1];
    v += kPi / 3.0 * (b.z - a.z) * (a.rho * a.rho + a.rho * b.rho + b.rho * b.rho);
  }
  return v;
}
// A mesh of revolution with n vertices per ring at the same angles and planar trapezoid quads
// encloses n sin(2 pi / n) / (2 pi) times the revolved profile's volume.
double polygonal_revolution_volume(const std::vector<RhoZ>& profile, int n) {
  return n * std::sin(2.0 * kPi / n) / (2.0 * kPi) * revolved_volume(profile);
}

std::vector<RhoZ> capsule_profile(double r, double h, int m, int c) {
  std::vector<RhoZ> p{{0.0, -h - r}};
  for (int i = 1; i < c; ++i)
    p.push_back({r * std::sin(0.5 * kPi * i / c), -h - r * std::cos(0.5 * kPi * i / c)});
  for (int k = 0; k <= m; ++k) p.push_back({r, h * (2 * k - m) / m});
  for (int i = c - 1; i >= 1; --i)
    p.push_back({r * std::sin(0.5 * kPi * i / c), h + r * std::cos(0.5 * kPi * i / c)});
  p.push_back({0.0, h + r});
  return p;
}

// Distance to the elbow centreline, written independently of the truth function: straight
// parts by projection, the bend as the torus-like hypot(planar distance to the bend axis - Rb,
// z) where the direction falls inside the quarter, end points otherwise.
double elbow_centreline_distance(double Rb, double L, Vec3 p) {
  auto segment = [&](Vec3 a, Vec3 b) {
    const Vec3 ab = b - a;
    const double t = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
    return distance(p, a + ab * t);
  };
  double d = std::min(segment({-L, 0, 0}, {0, 0, 0}), segment({Rb, Rb, 0}, {Rb, Rb + L, 0}));
  const double qx = p.x, qy = p.y - Rb;
  if (qx >= 0.0 && qy <= 0.0 && (qx != 0.0 || qy != 0.0))
    d = std::min(d, std::hypot(std::hypot(qx, qy) - Rb, p.z));
  return d;
}

// Normal of the level sets of F by central differences of F (no derivative of F is used).
Vec3 fd_blob_normal(double A, Vec3 x) {
  const double h = 2e-6;
  Vec3 g;
  for (int i = 0; i < 3; ++i) {
    Vec3 e{};
    e[i] = h;
    g[i] = (blob_implicit(A, x + e) - blob_implicit(A, x - e)) / (2.0 * h);
  }
  return normalized(g);
}

// ---------------------------------------------------------------------------------------------
// Torus
// ---------------------------------------------------------------------------------------------

TEST(CurvatureShapes, TorusMeshIsClosedOnTheSurfaceWithTheExactPolygonalVolume) {
  const double R = 1.0, r = 0.35;
  const int nu = 48, nv = 20;
  const TriangleMesh mesh = make_torus(R, r, nu, nv);
  EXPECT_EQ(mesh.vertices.size(), static_cast<size_t>(nu * nv));
  EXPECT_EQ(mesh.triangles.size(), static_cast<size_t>(2 * nu * nv));
  expect_closed_oriented_manifold(mesh, 0);
  EXPECT_GT(min_relative_area(mesh), 0.1);
  double worst = 0.0;
  for (const Vec3& v : mesh.vertices)
    worst = std::max(worst, std::abs(std::hypot(std::hypot(v.x, v.y) - R, v.z) - r));
  EXPECT_LT(worst, 1e-15 * 8);
  const double vol = signed_volume(mesh);
  EXPECT_NEAR(vol, torus_mesh_volume(R, r, nu, nv), 1e-12 * vol);
  EXPECT_NEAR(vol, torus_volume(R, r), 0.02 * torus_volume(R, r));
  EXPECT_LT(vol, torus_volume(R, r));
}

TEST(CurvatureShapes, TorusTruthClosedFormsAndSigns) {
  const double R = 1.0, r = 0.35;
  auto truth = [&](Vec3 p) { return torus_curvature(R, r, p); };
  const SurfaceCurvature outer = truth({R + r, 0, 0}), inner = truth({R - r, 0, 0}), top = truth({0, R, r});
  EXPECT_NEAR(outer.k1, 1.0 / r, 1e-12);
  EXPECT_NEAR(outer.k2, 1.0 / (R + r), 1e-12);
  EXPECT_NEAR(inner.k1, 1.0 / r, 1e-12);
  EXPECT_NEAR(inner.k2, -1.0 / (R - r), 1e-12);
  EXPECT_NEAR(top.k1, 1.0 / r, 1e-12);
  EXPECT_NEAR(top.k2, 0.0, 1e-12);
  EXPECT_LT(norm(outer.normal - Vec3{1, 0, 0}), 1e-12);
  EXPECT_LT(norm(inner.normal - Vec3{-1, 0, 0}), 1e-12);
  EXPECT_LT(norm(top.normal - Vec3{0, 0, 1}), 1e-12);
  // The parallel direction is the k2 direction, the meridian the k1 one.
  EXPECT_NEAR(std::abs(outer.d2.y), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(outer.d1.z), 1.0, 1e-12);
  // Gaussian curvature: saddle exactly on the inner half (rho < R), convex on the outer half.
  const TriangleMesh mesh = make_torus(R, r, 32, 16);
  for (const Vec3& v : mesh.vertices) {
    const SurfaceCurvature s = truth(v);
    expect_valid_frame(s);
    EXPECT_LT(distance(s.point, v), 1e-14);
    const double rho = std::hypot(v.x, v.y);
    if (rho < R - 1e-9) {
      EXPECT_LT(s.k1 * s.k2, 0.0);
    } else if (rho > R + 1e-9) {
      EXPECT_GT(s.k1 * s.k2, 0.0);
    }
    expect_shape_operator_from_truth(truth, v, 1e-5, 1e-7);
  }
  // Nearest-point projection of points off the surface, inside and outside the tube.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  auto dist = [&](Vec3 p) { return std::abs(std::hypot(std::hypot(p.x, p.y) - R, p.z) - r); };
  for (int i = 0; i < 200; ++i) expect_nearest_point(truth, dist, {U(rng), U(rng), 0.4 * U(rng)});
}

// ---------------------------------------------------------------------------------------------
// Capsule and flat-capped rod
// ---------------------------------------------------------------------------------------------

TEST(CurvatureShapes, CapsuleMeshIsClosedOnTheSurfaceWithTheExactPolygonalVolume) {
  const double r = 0.5, h = 1.0;
  const int n = 32, m = 8, c = 6;
  const TriangleMesh mesh = make_capsule(r, h, n, m, c);
  const size_t V = static_cast<size_t>(n) * (m + 1 + 2 * (c - 1)) + 2;
  EXPECT_EQ(mesh.vertices.size(), V);
  EXPECT_EQ(mesh.triangles.size(), 2 * (V - 2));
  expect_closed_oriented_manifold(mesh, 2);
  EXPECT_GT(min_relative_area(mesh), 0.01);
  double worst = 0.0;
  for (const Vec3& v : mesh.vertices) {
    const Vec3 axis{0, 0, std::clamp(v.z, -h, h)};
    worst = std::max(worst, std::abs(distance(v, axis) - r));
  }
  EXPECT_LT(worst, 1e-15 * 4);
  const double vol = signed_volume(mesh);
  EXPECT_NEAR(vol, polygonal_revolution_volume(capsule_profile(r, h, m, c), n), 1e-12 * vol);
  EXPECT_LT(vol, capsule_volume(r, h));
  EXPECT_NEAR(vol, capsule_volume(r, h), 0.02 * capsule_volume(r, h));
}

TEST(CurvatureShapes, CapsuleTruth) {
  const double r = 0.5, h = 1.0;
  auto truth = [&](Vec3 p) { return capsule_curvature(r, h, p); };
  const SurfaceCurvature side = truth({0, 0.3, 0.2}), cap = truth({0.1, 0.1, 1.3}), pole = truth({0, 0, -3});
  EXPECT_NEAR(side.k1, 1.0 / r, 1e-14);
  EXPECT_NEAR(side.k2, 0.0, 1e-14);
  EXPECT_LT(norm(side.point - Vec3{0, r, 0.2}), 1e-14);
  EXPECT_LT(norm(cross(side.d2, Vec3{0, 0, 1})), 1e-14);  // along the axis
  EXPECT_NEAR(cap.k1, 1.0 / r, 1e-14);
  EXPECT_NEAR(cap.k2, 1.0 / r, 1e-14);
  EXPECT_LT(norm(pole.point - Vec3{0, 0, -h - r}), 1e-14);
  expect_valid_frame(pole);
  const TriangleMesh mesh = make_capsule(r, h, 16, 4, 4);
  for (const Vec3& v : mesh.vertices) {
    const SurfaceCurvature s = truth(v);
    expect_valid_frame(s);
    EXPECT_LT(distance(s.point, v), 1e-14);
    EXPECT_NEAR(s.k2, std::abs(v.z) > h ? 1.0 / r : 0.0, 1e-14);
    if (std::abs(std::abs(v.z) - h) > 1e-3) expect_shape_operator_from_truth(truth, v, 1e-5, 1e-7);
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto dist = [&](Vec3 p) { return std::abs(distance(p, Vec3{0, 0, std::clamp(p.z, -h, h)}) - r); };
  for (int i = 0; i < 200; ++i) expect_nearest_point(truth, dist, {U(rng), U(rng), 2.0 * U(rng)});
}

TEST(CurvatureShapes, FlatCappedRodMeshAndTruthWithUndefinedRim) {
  const double r = 0.5, h = 0.8;
  const int n = 32, m = 6, c = 4;
  const TriangleMesh mesh = make_flat_capped_rod(r, h, n, m, c);
  const size_t V = static_cast<size_t>(n) * (m + 1 + 2 * (c - 1)) + 2;
  EXPECT_EQ(mesh.vertices.size(), V);
  EXPECT_EQ(mesh.triangles.size(), 2 * (V - 2));
  expect_closed_oriented_manifold(mesh, 2);
  EXPECT_GT(min_relative_area(mesh), 0.01);
  const double vol = signed_volume(mesh);
  EXPECT_NEAR(vol, n * std::sin(2.0 * kPi / n) / (2.0 * kPi) * flat_capped_rod_volume(r, h), 1e-12 * vol);
  EXPECT_NEAR(vol, flat_capped_rod_volume(r, h), 0.01 * flat_capped_rod_volume(r, h));
  const double tol = 1e-12 * (r + h);
  int rim = 0;
  for (const Vec3& v : mesh.vertices) {
    const double rho = std::hypot(v.x, v.y);
    const bool on_side = std::abs(rho - r) < 1e-14 && std::abs(v.z) <= h;
    const bool on_cap = std::abs(std::abs(v.z) - h) == 0.0 && rho <= r + 1e-14;
    EXPECT_TRUE(on_side || on_cap);
    const SurfaceCurvature s = flat_capped_rod_curvature(r, h, v, tol);
    EXPECT_LT(distance(s.point, v), 1e-14);
    if (on_side && on_cap) {
      ++rim;
      EXPECT_FALSE(curvature_defined(s));
      EXPECT_TRUE(std::isnan(s.k1) && std::isnan(s.k2) && std::isnan(s.normal.x) && std::isnan(s.d1.x));
      continue;
    }
    expect_valid_frame(s);
    if (on_side) {
      EXPECT_NEAR(s.k1, 1.0 / r, 1e-14);
      EXPECT_EQ(s.k2, 0.0);
    } else {
      EXPECT_EQ(s.k1, 0.0);
      EXPECT_EQ(s.k2, 0.0);
      EXPECT_EQ(s.normal.z, v.z > 0 ? 1.0 : -1.0);
    }
  }
  EXPECT_EQ(rim, 2 * n);
  // A band: a point 0.01 from the rim is undefined with tolerance 0.02, defined with 0.005.
  EXPECT_FALSE(curvature_defined(flat_capped_rod_curvature(r, h, {r - 0.01, 0, h}, 0.02)));
  EXPECT_TRUE(curvature_defined(flat_capped_rod_curvature(r, h, {r - 0.01, 0, h}, 0.005)));
  // Nearest points, away from the rim.
  auto truth = [&](Vec3 p) { return flat_capped_rod_curvature(r, h, p, 0.0); };
  auto dist = [&](Vec3 p) {
    const double rho = std::hypot(p.x, p.y);
    const double dr = rho - r, dz = std::abs(p.z) - h;
    if (dr <= 0 && dz <= 0) return std::min(-dr, -dz);
    return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
  };
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int corner = 0;
  for (int i = 0; i < 200; ++i) {
    const Vec3 p{U(rng), U(rng), 1.5 * U(rng)};
    const SurfaceCurvature s = truth(p);
    if (curvature_defined(s)) {
      expect_nearest_point(truth, dist, p);
    } else {  // outside, beyond both the side and a cap: the nearest point is on the rim
      ++corner;
      EXPECT_NEAR(distance(p, s.point), dist(p), 1e-12);
      EXPECT_NEAR(std::hypot(s.point.x, s.point.y), r, 1e-14);
      EXPECT_EQ(std::abs(s.point.z), h);
    }
  }
  EXPECT_GT(corner, 0);
}

// ---------------------------------------------------------------------------------------------
// Pipe elbow
// ---------------------------------------------------------------------------------------------

TEST(CurvatureShapes, PipeElbowMeshIsClosedOnTheSurfaceWithTheExactPolygonalVolume) {
  const double r = 0.3, Rb = 1.0, L = 1.5;
  const int n = 24, S = 6, B = 10, C = 4;
  const TriangleMesh mesh = make_pipe_elbow(r, Rb, L, n, S, B, C);
  const size_t V = static_cast<size_t>(n) * (2 * S + B + 1 + 2 * (C - 1)) + 2;
  EXPECT_EQ(mesh.vertices.size(), V);
  EXPECT_EQ(mesh.triangles.size(), 2 * (V - 2));
  expect_closed_oriented_manifold(mesh, 2);
  EXPECT_GT(min_relative_area(mesh), 0.01);
  double worst = 0.0;
  for (const Vec3& v : mesh.vertices)
    worst = std::max(worst, std::abs(elbow_centreline_distance(Rb, L, v) - r));
  EXPECT_LT(worst, 1e-15 * 8);
  // Exact volume: prisms of the regular n-gon on the straights, the n-gon revolved in B chords
  // about the bend axis (sin(Delta) area Rb per wedge), two polygonal hemispheres.
  const double ngon = 0.5 * n * r * r * std::sin(2.0 * kPi / n);
  std::vector<RhoZ> hemisphere{{0.0, r}};
  for (int i = 1; i < C; ++i)
    hemisphere.push_back({r * std::sin(0.5 * kPi * i / C), r * std::cos(0.5 * kPi * i / C)});
  hemisphere.push_back({r, 0.0});
  const double caps = 2.0 * std::abs(polygonal_revolution_volume(hemisphere, n));
  const double exact = ngon * (2.0 * L + B * std::sin(0.5 * kPi / B) * Rb) + caps;
  const double vol = signed_volume(mesh);
  EXPECT_NEAR(vol, exact, 1e-12 * vol);
  EXPECT_NEAR(vol, pipe_elbow_volume(r, Rb, L), 0.03 * pipe_elbow_volume(r, Rb, L));
  EXPECT_LT(vol, pipe_elbow_volume(r, Rb, L));
}

TEST(CurvatureShapes, PipeElbowTruth) {
  const double r = 0.3, Rb = 1.0, L = 1.5;
  auto truth = [&](Vec3 p) { return pipe_elbow_curvature(r, Rb, L, p); };
  const double s = std::sin(kPi / 4), c = std::cos(kPi / 4);
  const Vec3 mid{Rb * s, Rb - Rb * c, 0};  // centreline at psi = pi/4
  const Vec3 away = Vec3{s, -c, 0};        // away from the bend centre (outer side)
  const SurfaceCurvature outer = truth(mid + away * (r + 0.05)), inner = truth(mid - away * (r - 0.1)),
                         top = truth(mid + Vec3{0, 0, r}), straight = truth({-0.7, 0.0, -0.2}),
                         cap = truth({-L - 0.2, 0.1, 0.1}), cap2 = truth({Rb, Rb + L + 1, 0});
  EXPECT_NEAR(outer.k2, 1.0 / (Rb + r), 1e-12);
  EXPECT_NEAR(inner.k2, -1.0 / (Rb - r), 1e-12);
  EXPECT_NEAR(top.k2, 0.0, 1e-12);
  for (const auto& t : {outer, inner, top, straight, cap}) EXPECT_NEAR(t.k1, 1.0 / r, 1e-12);
  EXPECT_LT(norm(outer.point - (mid + away * r)), 1e-12);
  EXPECT_LT(norm(inner.point - (mid - away * r)), 1e-12);
  EXPECT_NEAR(straight.k2, 0.0, 1e-14);
  EXPECT_LT(norm(straight.point - Vec3{-0.7, 0, -r}), 1e-14);
  EXPECT_NEAR(cap.k2, 1.0 / r, 1e-14);
  EXPECT_LT(norm(cap2.point - Vec3{Rb, Rb + L + r, 0}), 1e-14);
  EXPECT_NEAR(cap2.k2, 1.0 / r, 1e-14);
  const TriangleMesh mesh = make_pipe_elbow(r, Rb, L, 16, 3, 8, 3);
  int saddles = 0;
  for (const Vec3& v : mesh.vertices) {
    const SurfaceCurvature t = truth(v);
    expect_valid_frame(t);
    EXPECT_LT(distance(t.point, v), 1e-14);
    if (t.k2 < -1e-9) ++saddles;
    // Away from the four seams (x = 0, y = Rb, x = -L, y = Rb + L), where k2 jumps.
    const bool near_seam = std::abs(v.x) < 1e-3 || std::abs(v.y - Rb) < 1e-3 || std::abs(v.x + L) < 1e-3 ||
                           std::abs(v.y - Rb - L) < 1e-3;
    if (!near_seam) expect_shape_operator_from_truth(truth, v, 1e-5, 1e-7);
  }
  EXPECT_GT(saddles, 0);  // the inner side of the bend
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto dist = [&](Vec3 p) { return std::abs(elbow_centreline_distance(Rb, L, p) - r); };
  for (int i = 0; i < 300; ++i) {
    // Points within 0.25 of the centreline (inside the reach Rb = 1), anywhere along it.
    const double u = 0.5 * (U(rng) + 1.0) * (2 * L + 0.5 * kPi * Rb) - L;
    Vec3 cpt;
    if (u < 0)
      cpt = {u, 0, 0};
    else if (u < 0.5 * kPi * Rb)
      cpt = {Rb * std::sin(u / Rb), Rb - Rb * std::cos(u / Rb), 0};
    else
      cpt = {Rb, Rb + (u - 0.5 * kPi * Rb), 0};
    expect_nearest_point(truth, dist, cpt + Vec3{U(rng), U(rng), U(rng)} * 0.35);
  }
}

// ---------------------------------------------------------------------------------------------
// Blob
// ---------------------------------------------------------------------------------------------

TEST(CurvatureShapes, BlobMeshOnTheSurfaceWithTheQuadratureVolume) {
  const double A = 0.12;
  const TriangleMesh mesh = make_blob(A, 4);
  EXPECT_EQ(mesh.vertices.size(), static_cast<size_t>(10 * 256 + 2));
  EXPECT_EQ(mesh.triangles.size(), static_cast<size_t>(20 * 256));
  expect_closed_oriented_manifold(mesh, 2);
  EXPECT_EQ(count_not_star_positive(mesh), 0);
  EXPECT_GT(min_relative_area(mesh), 0.1);
  double worst = 0.0;
  for (const Vec3& v : mesh.vertices) worst = std::max(worst, std::abs(blob_implicit(A, v)));
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(blob_volume(0.0), 4.0 / 3.0 * kPi, 1e-13);
  const double vol = signed_volume(mesh), exact = blob_volume(A);
  EXPECT_NEAR(vol, exact, 5e-3 * exact);
  // Refining converges to the quadrature volume (second order).
  const double fine = signed_volume(make_blob(A, 5));
  EXPECT_LT(std::abs(fine - exact), 0.4 * std::abs(vol - exact));
}

TEST(CurvatureShapes, BlobAtZeroAmplitudeIsTheUnitSphere) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> N;
  for (int i = 0; i < 100; ++i) {
    const Vec3 p{N(rng), N(rng), N(rng)};
    const SurfaceCurvature s = blob_curvature(0.0, p);
    expect_valid_frame(s);
    EXPECT_LT(norm(s.point - normalized(p)), 1e-15 * 4);
    EXPECT_LT(norm(s.normal - normalized(p)), 1e-14);
    EXPECT_NEAR(s.k1, 1.0, 1e-14);
    EXPECT_NEAR(s.k2, 1.0, 1e-14);
  }
}

TEST(CurvatureShapes, BlobTruthMatchesFiniteDifferencesOfTheImplicitFunction) {
  const double A = 0.12;
  const TriangleMesh mesh = make_blob(A, 3);
  double worst_normal = 0.0;
  for (const Vec3& v : mesh.vertices) {
    const SurfaceCurvature s = blob_curvature(A, v);
    expect_valid_frame(s);
    EXPECT_LT(distance(s.point, v), 1e-14);
    EXPECT_LT(std::abs(blob_implicit(A, s.point)), 1e-14);
    worst_normal = std::max(worst_normal, norm(s.normal - fd_blob_normal(A, s.point)));
    expect_shape_operator(
        s, [&](Vec3 q) { return fd_blob_normal(A, q); }, 1e-4, 5e-6);  // errors <= 4e-7
  }
  EXPECT_LT(worst_normal, 1e-8);
  // The radial projection of an off-surface point.
  const SurfaceCurvature s = blob_curvature(A, {2.0, -1.0, 0.5});
  EXPECT_LT(norm(cross(s.point, Vec3{2.0, -1.0, 0.5})), 1e-14);
  EXPECT_GT(dot(s.point, Vec3{2.0, -1.0, 0.5}), 0.0);
  EXPECT_NEAR(norm(s.point), blob_radius(A, {2.0, -1.0, 0.5}), 1e-15 * 4);
}

TEST(CurvatureShapes, BlobHasSaddlesAndConcaveDents) {
  const double A = 0.12;
  const TriangleMesh mesh = make_blob(A, 5);
  int saddle = 0, concave = 0, convex = 0;
  double lo = 1e300, hi = -1e300;
  for (const Vec3& v : mesh.vertices) {
    const SurfaceCurvature s = blob_curvature(A, v);
    if (s.k1 > 0 && s.k2 < 0) ++saddle;
    if (s.k1 < 0) ++concave;
    if (s.k2 > 0) ++convex;
    lo = std::min(lo, s.k2);
    hi = std::max(hi, s.k1);
  }
  const double nv = static_cast<double>(mesh.vertices.size());
  std::printf(
      "[ blob A=0.12 ] %zu vertices: saddle (k1 > 0 > k2) %.1f%%, concave (k1 < 0) %.1f%%, "
      "convex (k2 > 0) %.1f%%; k in [%.3f, %.3f]\n",
      mesh.vertices.size(), 100 * saddle / nv, 100 * concave / nv, 100 * convex / nv, lo, hi);
  EXPECT_GT(saddle / nv, 0.15);
  EXPECT_GT(concave / nv, 0.04);
  EXPECT_GT(convex / nv, 0.5);
  // The dent floors are concave: the +z direction (a sextic dent).
  EXPECT_LT(blob_curvature(A, {0, 0, 1}).k1, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Poor tessellations
// ---------------------------------------------------------------------------------------------

void expect_good_direction_mesh(const TriangleMesh& mesh) {
  expect_closed_oriented_manifold(mesh, 2);
  EXPECT_EQ(count_not_star_positive(mesh), 0);
  double worst = 0.0;
  for (const Vec3& v : mesh.vertices) worst = std::max(worst, std::abs(norm(v) - 1.0));
  EXPECT_LT(worst, 1e-15 * 4);
  for (const auto& f : mesh.triangles) ASSERT_GT(triangle_area(mesh, f), 0.0);
  const double vol = signed_volume(mesh);
  EXPECT_GT(vol, 0.5 * 4.0 / 3.0 * kPi);
  EXPECT_LT(vol, 4.0 / 3.0 * kPi);
}

void expect_mapped_meshes(const TriangleMesh& directions, const TriangleMesh& blob, const TriangleMesh& ell,
                          double A, double a, double b, double c, double volume_tol) {
  for (const TriangleMesh* m : {&blob, &ell}) {
    ASSERT_EQ(m->triangles, directions.triangles);
    expect_closed_oriented_manifold(*m, 2);
    EXPECT_EQ(count_not_star_positive(*m), 0);
  }
  double worst_blob = 0.0, worst_ell = 0.0;
  for (size_t i = 0; i < directions.vertices.size(); ++i) {
    worst_blob = std::max(worst_blob, std::abs(blob_implicit(A, blob.vertices[i])));
    const Vec3 e = ell.vertices[i];
    worst_ell =
        std::max(worst_ell, std::abs(e.x * e.x / (a * a) + e.y * e.y / (b * b) + e.z * e.z / (c * c) - 1.0));
  }
  EXPECT_LT(worst_blob, 1e-12);
  EXPECT_LT(worst_ell, 1e-14);
  EXPECT_NEAR(signed_volume(blob), blob_volume(A), volume_tol * blob_volume(A));
  EXPECT_NEAR(signed_volume(ell), ellipsoid_volume(a, b, c), volume_tol * ellipsoid_volume(a, b, c));
  EXPECT_LT(signed_volume(ell), ellipsoid_volume(a, b, c));
}

TEST(CurvatureShapes, PoorSphereMeshesAreValidAndPoor) {
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    const TriangleMesh mesh =
        make_poor_sphere_mesh(24 + 3 * static_cast<int>(seed), 5 + static_cast<int>(seed), 0.45, seed);
    expect_good_direction_mesh(mesh);
  }
  const int n = 96, m = 48;
  const TriangleMesh d = make_poor_sphere_mesh(n, m, 0.4, 42);
  EXPECT_EQ(d.vertices.size(), static_cast<size_t>(2 + (m - 1) * n));
  EXPECT_EQ(d.triangles.size(), static_cast<size_t>(2 * n * (m - 1)));
  expect_good_direction_mesh(d);
  EXPECT_NEAR(signed_volume(d), 4.0 / 3.0 * kPi, 0.01 * 4.0 / 3.0 * kPi);
  double min_deg, max_deg;
  angle_range(d, min_deg, max_deg);
  const double min_area = min_relative_area(d);
  std::printf("[ poor sphere %dx%d ] angles in [%.2f, %.2f] deg, min area / mean %.2e\n", n, m, min_deg,
              max_deg, min_area);
  EXPECT_LT(min_deg, 2.0);                                               // needles
  EXPECT_GT(max_deg, 160.0);                                             // flat slivers
  EXPECT_EQ(make_poor_sphere_mesh(n, m, 0.4, 42).vertices, d.vertices);  // deterministic
  EXPECT_NE(make_poor_sphere_mesh(n, m, 0.4, 43).vertices, d.vertices);
  const double A = 0.12, a = 1.5, b = 1.0, c = 0.6;
  expect_mapped_meshes(d, make_poor_blob(A, n, m, 0.4, 42), make_poor_ellipsoid(a, b, c, n, m, 0.4, 42), A, a,
                       b, c, 0.01);
}

TEST(CurvatureShapes, AnisotropicSphereMeshesAreValidAndStretched) {
  for (uint64_t seed = 1; seed <= 6; ++seed)
    expect_good_direction_mesh(make_anisotropic_sphere_mesh(4 + 5 * static_cast<int>(seed),
                                                            2 + static_cast<int>(seed), 3, 0.45, seed));
  const int cx = 64, cy = 8, cz = 20;
  const TriangleMesh d = make_anisotropic_sphere_mesh(cx, cy, cz, 0.3, 9);
  const int64_t sum = cx * cy + cy * cz + cz * cx;
  EXPECT_EQ(static_cast<int64_t>(d.vertices.size()), 2 * sum + 2);
  EXPECT_EQ(static_cast<int64_t>(d.triangles.size()), 4 * sum);
  expect_good_direction_mesh(d);
  // Anisotropy: longest edge over the altitude onto it, per triangle.
  std::vector<double> aspect;
  for (const auto& f : d.triangles) {
    double longest = 0.0;
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, distance(d.vertices[f[k]], d.vertices[f[(k + 1) % 3]]));
    aspect.push_back(longest * longest / (2.0 * triangle_area(d, f)));
  }
  std::sort(aspect.begin(), aspect.end());
  const double median = aspect[aspect.size() / 2], p90 = aspect[aspect.size() * 9 / 10];
  std::printf("[ anisotropic sphere %d/%d/%d ] aspect (longest edge / its altitude) median %.1f, 90%% %.1f\n",
              cx, cy, cz, median, p90);
  EXPECT_GT(median, 3.0);
  EXPECT_EQ(make_anisotropic_sphere_mesh(cx, cy, cz, 0.3, 9).vertices, d.vertices);
  const double A = 0.12, a = 1.5, b = 1.0, c = 0.6;
  expect_mapped_meshes(d, make_anisotropic_blob(A, cx, cy, cz, 0.3, 9),
                       make_anisotropic_ellipsoid(a, b, c, cx, cy, cz, 0.3, 9), A, a, b, c, 0.02);
}

// ---------------------------------------------------------------------------------------------
// Suggested sizes and bad parameters
// ---------------------------------------------------------------------------------------------

TEST(CurvatureShapes, SuggestedSizesGiveTwentyToFortyThousandTriangles) {
  const std::vector<std::pair<const char*, TriangleMesh>> meshes = {
      {"torus(1, 0.35, 192, 80)", make_torus(1.0, 0.35, 192, 80)},
      {"capsule(0.5, 1, 128, 64, 32)", make_capsule(0.5, 1.0, 128, 64, 32)},
      {"flat_capped_rod(0.5, 1, 128, 64, 32)", make_flat_capped_rod(0.5, 1.0, 128, 64, 32)},
      {"pipe_elbow(0.3, 1, 1.5, 64, 48, 64, 16)", make_pipe_elbow(0.3, 1.0, 1.5, 64, 48, 64, 16)},
      {"blob(0.12, 5)", make_blob(0.12, 5)},
      {"poor_sphere(192, 96, 0.4, 1)", make_poor_sphere_mesh(192, 96, 0.4, 1)},
      {"anisotropic_sphere(128, 16, 40, 0.3, 1)", make_anisotropic_sphere_mesh(128, 16, 40, 0.3, 1)},
      {"ellipsoid(1.5, 1, 0.6, 5) [analytic_shapes.h]", make_ellipsoid(1.5, 1.0, 0.6, 5)},
  };
  for (const auto& [name, mesh] : meshes) {
    std::printf("[ size ] %-48s V %6zu  T %6zu\n", name, mesh.vertices.size(), mesh.triangles.size());
    EXPECT_GE(mesh.triangles.size(), 20000u) << name;
    EXPECT_LE(mesh.triangles.size(), 40000u) << name;
    const MeshTopology t = mesh_topology(mesh);
    EXPECT_TRUE(t.closed_oriented_manifold()) << name;
  }
}

TEST(CurvatureShapes, BadParametersThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(make_torus(1.0, 1.0, 8, 8), std::invalid_argument);
  EXPECT_THROW(make_torus(1.0, 0.5, 2, 8), std::invalid_argument);
  EXPECT_THROW(make_torus(nan, 0.5, 8, 8), std::invalid_argument);
  EXPECT_THROW(torus_curvature(1.0, 0.0, {1, 0, 0}), std::invalid_argument);
  EXPECT_THROW(torus_curvature(1.0, 0.5, {nan, 0, 0}), std::invalid_argument);
  EXPECT_THROW(make_capsule(0.5, 0.0, 8, 1, 1), std::invalid_argument);
  EXPECT_THROW(make_capsule(0.5, 1.0, 8, 0, 1), std::invalid_argument);
  EXPECT_THROW(make_capsule(0.5, 1.0, 8, 1, 0), std::invalid_argument);
  EXPECT_THROW(capsule_curvature(-1.0, 1.0, {1, 0, 0}), std::invalid_argument);
  EXPECT_THROW(make_flat_capped_rod(0.5, 1.0, 2, 1, 1), std::invalid_argument);
  EXPECT_THROW(flat_capped_rod_curvature(0.5, 1.0, {1, 0, 0}, -1.0), std::invalid_argument);
  EXPECT_THROW(make_pipe_elbow(0.5, 0.5, 1.0, 8, 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(make_pipe_elbow(0.5, 1.0, 0.0, 8, 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(make_pipe_elbow(0.5, 1.0, 1.0, 8, 1, 0, 1), std::invalid_argument);
  EXPECT_THROW(pipe_elbow_curvature(0.5, 0.4, 1.0, {0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(make_blob(0.5, 3), std::invalid_argument);
  EXPECT_THROW(make_blob(0.1, 9), std::invalid_argument);
  EXPECT_THROW(blob_curvature(nan, {1, 0, 0}), std::invalid_argument);
  EXPECT_THROW(blob_volume(-0.41), std::invalid_argument);
  EXPECT_THROW(make_poor_sphere_mesh(5, 4, 0.1, 1), std::invalid_argument);
  EXPECT_THROW(make_poor_sphere_mesh(8, 2, 0.1, 1), std::invalid_argument);
  EXPECT_THROW(make_poor_sphere_mesh(8, 4, 0.5, 1), std::invalid_argument);
  EXPECT_THROW(make_anisotropic_sphere_mesh(0, 4, 4, 0.1, 1), std::invalid_argument);
  EXPECT_THROW(make_anisotropic_sphere_mesh(4, 4, 4, -0.1, 1), std::invalid_argument);
  EXPECT_THROW(make_poor_ellipsoid(1.0, 0.0, 1.0, 8, 4, 0.1, 1), std::invalid_argument);
  EXPECT_THROW(make_anisotropic_blob(0.45, 4, 4, 4, 0.1, 1), std::invalid_argument);
}

}  // namespace
}  // namespace medial::test
