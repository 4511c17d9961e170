// Test solids with closed-form boundary curvature; see curvature_shapes.h.
#include "support/curvature_shapes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "support/analytic_shapes.h"
#include "support/split_mix64.h"

namespace medial::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument(what); }

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }

// Unit tangent basis (t1, t2) at unit normal n with t1 x t2 = n (as in oracles.cpp).
void tangent_basis(Vec3 n, Vec3& t1, Vec3& t2) {
  const Vec3 axis = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  t1 = normalized(cross(axis, n));
  t2 = cross(n, t1);
}

// d1 = the given direction made unit (or a tangent basis vector if it is ~zero), d2 = n x d1.
SurfaceCurvature make_curvature(Vec3 point, Vec3 n, double k1, double k2, Vec3 d1_hint) {
  SurfaceCurvature s;
  s.point = point;
  s.normal = n;
  s.k1 = k1;
  s.k2 = k2;
  if (norm(d1_hint) > 1e-9) {
    s.d1 = normalized(d1_hint);
  } else {
    Vec3 t2;
    tangent_basis(n, s.d1, t2);
  }
  s.d2 = cross(n, s.d1);
  return s;
}

void require_finite(Vec3 p, const char* who) {
  if (!is_finite(p)) invalid(std::string(who) + ": query point must be finite");
}

// Tube-like meshes: vertex 0 is the start pole, ring k (k = 0 .. rings - 1) vertex j is
// 1 + k n + j, the end pole is 1 + rings n. Consecutive rings are ordered along the forward
// direction t and the ring vertices go counter-clockwise about t, so (k, j), (k, j+1),
// (k+1, j+1), (k+1, j) is counter-clockwise seen from outside.
void stitch_rings_with_poles(TriangleMesh& mesh, int n, int rings) {
  auto id = [n](int k, int j) { return static_cast<int32_t>(1 + k * n + (j % n)); };
  const auto end_pole = static_cast<int32_t>(1 + rings * n);
  for (int j = 0; j < n; ++j) mesh.triangles.push_back({0, id(0, j + 1), id(0, j)});
  for (int k = 0; k + 1 < rings; ++k) {
    for (int j = 0; j < n; ++j) {
      mesh.triangles.push_back({id(k, j), id(k, j + 1), id(k + 1, j + 1)});
      mesh.triangles.push_back({id(k, j), id(k + 1, j + 1), id(k + 1, j)});
    }
  }
  for (int j = 0; j < n; ++j) mesh.triangles.push_back({id(rings - 1, j), id(rings - 1, j + 1), end_pole});
}

struct RhoZ {
  double rho, z;
};

// Solid of revolution about z: poles at (0, 0, z_start) and (0, 0, z_end), rings given by the
// profile (bottom to top), n vertices per ring at angles 2 pi j / n.
TriangleMesh revolve_profile(double z_start, const std::vector<RhoZ>& rings, double z_end, int n) {
  TriangleMesh mesh;
  std::vector<double> c(n), s(n);
  for (int j = 0; j < n; ++j) {
    c[j] = std::cos(2.0 * kPi * j / n);
    s[j] = std::sin(2.0 * kPi * j / n);
  }
  mesh.vertices.push_back({0.0, 0.0, z_start});
  for (const RhoZ& ring : rings)
    for (int j = 0; j < n; ++j) mesh.vertices.push_back({ring.rho * c[j], ring.rho * s[j], ring.z});
  mesh.vertices.push_back({0.0, 0.0, z_end});
  stitch_rings_with_poles(mesh, n, static_cast<int>(rings.size()));
  return mesh;
}

// z of side ring k of m bands on [-h, h]; the end rings exactly at -h and h (the rims must be
// coplanar with the flat caps).
double side_ring_z(double h, int k, int m) {
  if (k == 0) return -h;
  if (k == m) return h;
  return h * (2 * k - m) / m;
}

void check_rod_parameters(double r, double half_length, int segments_around, int segments_along,
                          int cap_rings, const char* who) {
  if (!finite_positive(r) || !finite_positive(half_length))
    invalid(std::string(who) + ": need r > 0 and half_length > 0");
  if (segments_around < 3 || segments_along < 1 || cap_rings < 1)
    invalid(std::string(who) + ": need segments_around >= 3, segments_along >= 1, cap_rings >= 1");
}

void check_elbow_parameters(double r, double bend_radius, double straight_length, const char* who) {
  if (!finite_positive(r) || !std::isfinite(bend_radius) || !(bend_radius > r) ||
      !finite_positive(straight_length))
    invalid(std::string(who) + ": need r > 0, bend_radius > r and straight_length > 0");
}

void check_amplitude(double amplitude, const char* who) {
  if (!std::isfinite(amplitude) || !(std::abs(amplitude) <= 0.4))
    invalid(std::string(who) + ": need |amplitude| <= 0.4");
}

// --- Second-order forward-mode automatic differentiation in three variables ---------------
// A jet carries a value, its gradient and its (symmetric) Hessian with respect to (x, y, z).
struct Jet {
  double v = 0.0;
  std::array<double, 3> g{};
  std::array<double, 9> h{};  // row-major 3 x 3
};

Jet operator+(const Jet& a, const Jet& b) {
  Jet r;
  r.v = a.v + b.v;
  for (int i = 0; i < 3; ++i) r.g[i] = a.g[i] + b.g[i];
  for (int i = 0; i < 9; ++i) r.h[i] = a.h[i] + b.h[i];
  return r;
}
Jet operator-(const Jet& a, const Jet& b) {
  Jet r;
  r.v = a.v - b.v;
  for (int i = 0; i < 3; ++i) r.g[i] = a.g[i] - b.g[i];
  for (int i = 0; i < 9; ++i) r.h[i] = a.h[i] - b.h[i];
  return r;
}
Jet operator*(const Jet& a, const Jet& b) {  // (ab)'' = a b'' + b a'' + a' b'^T + b' a'^T
  Jet r;
  r.v = a.v * b.v;
  for (int i = 0; i < 3; ++i) r.g[i] = a.v * b.g[i] + b.v * a.g[i];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.h[3 * i + j] = a.v * b.h[3 * i + j] + b.v * a.h[3 * i + j] + a.g[i] * b.g[j] + b.g[i] * a.g[j];
  return r;
}
Jet operator*(double s, const Jet& a) {
  Jet r = a;
  r.v *= s;
  for (double& x : r.g) x *= s;
  for (double& x : r.h) x *= s;
  return r;
}
Jet operator+(const Jet& a, double c) {
  Jet r = a;
  r.v += c;
  return r;
}
// phi(a) for a scalar function with phi(a.v) = f0, phi' = f1, phi'' = f2.
Jet chain(const Jet& a, double f0, double f1, double f2) {
  Jet r;
  r.v = f0;
  for (int i = 0; i < 3; ++i) r.g[i] = f1 * a.g[i];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.h[3 * i + j] = f1 * a.h[3 * i + j] + f2 * a.g[i] * a.g[j];
  return r;
}
Jet sqrt(const Jet& a) {
  const double s = std::sqrt(a.v);
  return chain(a, s, 0.5 / s, -0.25 / (s * a.v));
}
Jet reciprocal(const Jet& a) {
  const double i = 1.0 / a.v;
  return chain(a, i, -i * i, 2.0 * i * i * i);
}
Jet variable(double value, int axis) {
  Jet r;
  r.v = value;
  r.g[axis] = 1.0;
  return r;
}

// f(u) of the header for T = double or Jet (written with T * T, double * T and T + double
// only).
template <typename T>
T blob_f(const T& x, const T& y, const T& z) {
  const T x2 = x * x, y2 = y * y, z2 = z * z;
  const T sextic = x2 * x2 * x2 + y2 * y2 * y2 + z2 * z2 * z2;
  return 3.0 * (x * y * z) + (-2.5) * (sextic + (-3.0 / 7.0)) + 0.3 * (x2 - z2);
}

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n from the Chebyshev guesses).
void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  nodes.assign(n, 0.0);
  weights.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    nodes[i] = x;
    weights[i] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
}

// The triangle faces away from the origin: a . (b x c) > 0.
bool star_positive(const TriangleMesh& mesh, const std::array<int32_t, 3>& t) {
  return dot(mesh.vertices[t[0]], cross(mesh.vertices[t[1]], mesh.vertices[t[2]])) > 0.0;
}

// Rings of make_poor_sphere_mesh are drawn at most this many times.
constexpr int kPoorSphereAttempts = 32;

// The three centreline parts of the elbow, for the nearest-point search.
enum class ElbowPart { kCapStart, kStraight1, kBend, kStraight2, kCapEnd };

}  // namespace

bool curvature_defined(const SurfaceCurvature& c) {
  return std::isfinite(c.k1) && std::isfinite(c.k2) && is_finite(c.normal);
}

// ---------------------------------------------------------------------------------------------
// Torus
// ---------------------------------------------------------------------------------------------

TriangleMesh make_torus(double R, double r, int major_segments, int minor_segments) {
  if (!finite_positive(r) || !std::isfinite(R) || !(r < R)) invalid("make_torus: need 0 < r < R");
  if (major_segments < 3 || minor_segments < 3) invalid("make_torus: need segment counts >= 3");
  const int nu = major_segments, nv = minor_segments;
  TriangleMesh mesh;
  mesh.vertices.reserve(static_cast<size_t>(nu) * nv);
  for (int i = 0; i < nu; ++i) {
    const double th = 2.0 * kPi * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double ph = 2.0 * kPi * j / nv;
      const double rho = R + r * std::cos(ph);
      mesh.vertices.push_back({rho * std::cos(th), rho * std::sin(th), r * std::sin(ph)});
    }
  }
  auto id = [nu, nv](int i, int j) { return static_cast<int32_t>((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return mesh;
}

double torus_volume(double R, double r) { return 2.0 * kPi * kPi * R * r * r; }

double torus_mesh_volume(double R, double r, int major_segments, int minor_segments) {
  const double nu = major_segments, nv = minor_segments;
  return nu * std::sin(2.0 * kPi / nu) * R * 0.5 * nv * std::sin(2.0 * kPi / nv) * r * r;
}

SurfaceCurvature torus_curvature(double R, double r, Vec3 p) {
  if (!finite_positive(r) || !std::isfinite(R) || !(r < R)) invalid("torus_curvature: need 0 < r < R");
  require_finite(p, "torus_curvature");
  const double rho = std::hypot(p.x, p.y);
  const double th = rho > 0.0 ? std::atan2(p.y, p.x) : 0.0;
  const double ph = (rho - R != 0.0 || p.z != 0.0) ? std::atan2(p.z, rho - R) : 0.0;
  const double ct = std::cos(th), st = std::sin(th), cp = std::cos(ph), sp = std::sin(ph);
  const Vec3 n{cp * ct, cp * st, sp};
  const Vec3 point{(R + r * cp) * ct, (R + r * cp) * st, r * sp};
  const Vec3 meridian{-sp * ct, -sp * st, cp};
  return make_curvature(point, n, 1.0 / r, cp / (R + r * cp), meridian);
}

// ---------------------------------------------------------------------------------------------
// Capsule and flat-capped rod
// ---------------------------------------------------------------------------------------------

TriangleMesh make_capsule(double r, double half_length, int segments_around, int segments_along,
                          int cap_rings) {
  check_rod_parameters(r, half_length, segments_around, segments_along, cap_rings, "make_capsule");
  const double h = half_length;
  const int m = segments_along, c = cap_rings;
  std::vector<RhoZ> rings;
  for (int i = 1; i < c; ++i) {
    const double beta = 0.5 * kPi * i / c;
    rings.push_back({r * std::sin(beta), -(h + r * std::cos(beta))});
  }
  for (int k = 0; k <= m; ++k) rings.push_back({r, side_ring_z(h, k, m)});
  for (int i = c - 1; i >= 1; --i) {
    const double beta = 0.5 * kPi * i / c;
    rings.push_back({r * std::sin(beta), h + r * std::cos(beta)});
  }
  return revolve_profile(-(h + r), rings, h + r, segments_around);
}

double capsule_volume(double r, double half_length) {
  return 2.0 * kPi * r * r * half_length + 4.0 / 3.0 * kPi * r * r * r;
}

SurfaceCurvature capsule_curvature(double r, double half_length, Vec3 p) {
  if (!finite_positive(r) || !finite_positive(half_length))
    invalid("capsule_curvature: need r > 0 and half_length > 0");
  require_finite(p, "capsule_curvature");
  const double h = half_length;
  const Vec3 c{0.0, 0.0, std::clamp(p.z, -h, h)};
  const Vec3 w = p == c ? Vec3{1, 0, 0} : normalized(p - c);
  const Vec3 around{-w.y, w.x, 0.0};  // (-sin theta, cos theta, 0) times sin of the polar angle
  const bool cap = std::abs(p.z) > h;
  return make_curvature(c + w * r, w, 1.0 / r, cap ? 1.0 / r : 0.0, around);
}

TriangleMesh make_flat_capped_rod(double r, double half_length, int segments_around, int segments_along,
                                  int cap_rings) {
  check_rod_parameters(r, half_length, segments_around, segments_along, cap_rings, "make_flat_capped_rod");
  const double h = half_length;
  const int m = segments_along, c = cap_rings;
  std::vector<RhoZ> rings;
  for (int i = 1; i < c; ++i) rings.push_back({r * i / c, -h});
  for (int k = 0; k <= m; ++k) rings.push_back({r, side_ring_z(h, k, m)});
  for (int i = c - 1; i >= 1; --i) rings.push_back({r * i / c, h});
  return revolve_profile(-h, rings, h, segments_around);
}

double flat_capped_rod_volume(double r, double half_length) { return 2.0 * kPi * r * r * half_length; }

SurfaceCurvature flat_capped_rod_curvature(double r, double half_length, Vec3 p, double rim_tolerance) {
  if (!finite_positive(r) || !finite_positive(half_length))
    invalid("flat_capped_rod_curvature: need r > 0 and half_length > 0");
  if (!std::isfinite(rim_tolerance) || !(rim_tolerance >= 0.0))
    invalid("flat_capped_rod_curvature: need rim_tolerance >= 0");
  require_finite(p, "flat_capped_rod_curvature");
  const double h = half_length;
  const double rho = std::hypot(p.x, p.y);
  const double ct = rho > 0.0 ? p.x / rho : 1.0, st = rho > 0.0 ? p.y / rho : 0.0;
  // Nearest point of the profile's three segments; ties: side, top, bottom.
  const RhoZ side{r, std::clamp(p.z, -h, h)};
  const RhoZ top{std::min(rho, r), h};
  const RhoZ bottom{std::min(rho, r), -h};
  auto d2 = [&](RhoZ q) { return (q.rho - rho) * (q.rho - rho) + (q.z - p.z) * (q.z - p.z); };
  int part = 0;
  RhoZ best = side;
  if (d2(top) < d2(best)) part = 1, best = top;
  if (d2(bottom) < d2(best)) part = 2, best = bottom;
  const Vec3 point{best.rho * ct, best.rho * st, best.z};
  const double rim_distance = std::hypot(best.rho - r, std::abs(best.z) - h);
  if (rim_distance <= rim_tolerance) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    SurfaceCurvature s;
    s.point = point;
    s.normal = s.d1 = s.d2 = {nan, nan, nan};
    s.k1 = s.k2 = nan;
    return s;
  }
  if (part == 0) return make_curvature(point, {ct, st, 0.0}, 1.0 / r, 0.0, {-st, ct, 0.0});
  return make_curvature(point, {0.0, 0.0, part == 1 ? 1.0 : -1.0}, 0.0, 0.0, {1.0, 0.0, 0.0});
}

// ---------------------------------------------------------------------------------------------
// Pipe elbow
// ---------------------------------------------------------------------------------------------

TriangleMesh make_pipe_elbow(double r, double bend_radius, double straight_length, int segments_around,
                             int straight_segments, int bend_segments, int cap_rings) {
  check_elbow_parameters(r, bend_radius, straight_length, "make_pipe_elbow");
  if (segments_around < 3 || straight_segments < 1 || bend_segments < 1 || cap_rings < 1)
    invalid(
        "make_pipe_elbow: need segments_around >= 3, straight_segments >= 1, bend_segments >= 1, "
        "cap_rings >= 1");
  const double Rb = bend_radius, L = straight_length;
  const int n = segments_around, S = straight_segments, B = bend_segments, C = cap_rings;
  std::vector<double> ca(n), sa(n);
  for (int j = 0; j < n; ++j) {
    ca[j] = std::cos(2.0 * kPi * j / n);
    sa[j] = std::sin(2.0 * kPi * j / n);
  }
  const Vec3 v{0.0, 0.0, 1.0};
  TriangleMesh mesh;
  // A ring about `centre` with unit tangent t (u = (-t.y, t.x, 0), u x v = t).
  auto ring = [&](Vec3 centre, Vec3 t, double radius) {
    const Vec3 u{-t.y, t.x, 0.0};
    for (int j = 0; j < n; ++j) mesh.vertices.push_back(centre + (u * ca[j] + v * sa[j]) * radius);
  };
  const Vec3 t1{1.0, 0.0, 0.0}, t2{0.0, 1.0, 0.0};
  const Vec3 start{-L, 0.0, 0.0}, end{Rb, Rb + L, 0.0};
  int rings = 0;
  mesh.vertices.push_back(start - t1 * r);
  for (int i = 1; i < C; ++i, ++rings) {  // start cap, polar angle beta from the tip
    const double beta = 0.5 * kPi * i / C;
    ring(start - t1 * (r * std::cos(beta)), t1, r * std::sin(beta));
  }
  for (int k = 0; k <= S; ++k, ++rings) ring({L * (k - S) / S, 0.0, 0.0}, t1, r);  // straight 1
  for (int l = 1; l < B; ++l, ++rings) {                                           // bend interior
    const double psi = 0.5 * kPi * l / B;
    const double c = std::cos(psi), s = std::sin(psi);
    ring({Rb * s, Rb - Rb * c, 0.0}, {c, s, 0.0}, r);
  }
  for (int k = 0; k <= S; ++k, ++rings) ring({Rb, Rb + L * k / S, 0.0}, t2, r);  // straight 2
  for (int i = C - 1; i >= 1; --i, ++rings) {                                    // end cap
    const double beta = 0.5 * kPi * i / C;
    ring(end + t2 * (r * std::cos(beta)), t2, r * std::sin(beta));
  }
  mesh.vertices.push_back(end + t2 * r);
  stitch_rings_with_poles(mesh, n, rings);
  return mesh;
}

double pipe_elbow_volume(double r, double bend_radius, double straight_length) {
  return kPi * r * r * (2.0 * straight_length + 0.5 * kPi * bend_radius) + 4.0 / 3.0 * kPi * r * r * r;
}

SurfaceCurvature pipe_elbow_curvature(double r, double bend_radius, double straight_length, Vec3 p) {
  check_elbow_parameters(r, bend_radius, straight_length, "pipe_elbow_curvature");
  require_finite(p, "pipe_elbow_curvature");
  const double Rb = bend_radius, L = straight_length;
  // Candidates in the order straight 1, bend, straight 2; a later one must be strictly nearer.
  ElbowPart part = p.x < -L ? ElbowPart::kCapStart : ElbowPart::kStraight1;
  Vec3 c{std::clamp(p.x, -L, 0.0), 0.0, 0.0};
  Vec3 t{1.0, 0.0, 0.0};
  double best = squared_norm(p - c);
  const double qx = p.x, qy = p.y - Rb;  // relative to the bend centre (0, Rb, 0)
  if (qx != 0.0 || qy != 0.0) {
    const double psi = std::atan2(qx, -qy);
    if (psi >= 0.0 && psi <= 0.5 * kPi) {
      const double s = std::sin(psi), co = std::cos(psi);
      const Vec3 cb{Rb * s, Rb - Rb * co, 0.0};
      const double d = squared_norm(p - cb);
      if (d < best) best = d, c = cb, t = {co, s, 0.0}, part = ElbowPart::kBend;
    }
  }
  {
    const Vec3 c2{Rb, std::clamp(p.y, Rb, Rb + L), 0.0};
    const double d = squared_norm(p - c2);
    if (d < best) {
      best = d, c = c2, t = {0.0, 1.0, 0.0};
      part = p.y > Rb + L ? ElbowPart::kCapEnd : ElbowPart::kStraight2;
    }
  }
  const Vec3 u{-t.y, t.x, 0.0};
  const Vec3 w = best > 0.0 ? normalized(p - c) : u;
  const Vec3 point = c + w * r;
  const Vec3 around = cross(t, w);
  switch (part) {
    case ElbowPart::kCapStart:
    case ElbowPart::kCapEnd:
      return make_curvature(point, w, 1.0 / r, 1.0 / r, around);
    case ElbowPart::kBend: {
      const double cos_phi = -dot(w, u);
      return make_curvature(point, w, 1.0 / r, cos_phi / (Rb + r * cos_phi), around);
    }
    default:
      return make_curvature(point, w, 1.0 / r, 0.0, around);
  }
}

// ---------------------------------------------------------------------------------------------
// Blob
// ---------------------------------------------------------------------------------------------

double blob_function(Vec3 u) { return blob_f(u.x, u.y, u.z); }

double blob_radius(double amplitude, Vec3 u) {
  const Vec3 d = normalized(u);
  return 1.0 + amplitude * blob_function(d);
}

double blob_implicit(double amplitude, Vec3 x) {
  const double len = norm(x);
  return len - 1.0 - amplitude * blob_function(x / len);
}

TriangleMesh make_blob(double amplitude, int icosphere_subdivisions) {
  check_amplitude(amplitude, "make_blob");
  if (icosphere_subdivisions < 0 || icosphere_subdivisions > 8)
    invalid("make_blob: icosphere_subdivisions must be 0..8");
  return map_directions_to_blob(make_icosphere(1.0, icosphere_subdivisions), amplitude);
}

double blob_volume(double amplitude) {
  check_amplitude(amplitude, "blob_volume");
  std::vector<double> z, w;
  gauss_legendre(64, z, w);
  const int nphi = 128;
  double sum = 0.0;
  for (size_t i = 0; i < z.size(); ++i) {
    const double s = std::sqrt(1.0 - z[i] * z[i]);
    double ring = 0.0;
    for (int j = 0; j < nphi; ++j) {
      const double phi = 2.0 * kPi * j / nphi;
      const double rho = 1.0 + amplitude * blob_function({s * std::cos(phi), s * std::sin(phi), z[i]});
      ring += rho * rho * rho;
    }
    sum += w[i] * ring * (2.0 * kPi / nphi);
  }
  return sum / 3.0;
}

SurfaceCurvature blob_curvature(double amplitude, Vec3 p) {
  check_amplitude(amplitude, "blob_curvature");
  require_finite(p, "blob_curvature");
  const Vec3 u = p == Vec3{} ? Vec3{0, 0, 1} : normalized(p);
  const Vec3 point = u * (1.0 + amplitude * blob_function(u));
  // F(x) = |x| - 1 - A f(x / |x|) as a jet at `point`.
  const Jet X = variable(point.x, 0), Y = variable(point.y, 1), Z = variable(point.z, 2);
  const Jet len = sqrt(X * X + Y * Y + Z * Z);
  const Jet inv = reciprocal(len);
  const Jet F = len + (-1.0) - amplitude * blob_f(X * inv, Y * inv, Z * inv);
  const Vec3 g{F.g[0], F.g[1], F.g[2]};
  const double glen = norm(g);
  const Vec3 n = g / glen;
  Vec3 t1, t2;
  tangent_basis(n, t1, t2);
  auto form = [&](Vec3 a, Vec3 b) {
    double s = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s += a[i] * F.h[3 * i + j] * b[j];
    return s / glen;
  };
  const double m11 = form(t1, t1), m22 = form(t2, t2), m12 = 0.5 * (form(t1, t2) + form(t2, t1));
  const double mean = 0.5 * (m11 + m22);
  const double disc = std::hypot(0.5 * (m11 - m22), m12);
  const double th = 0.5 * std::atan2(2.0 * m12, m11 - m22);
  return make_curvature(point, n, mean + disc, mean - disc, t1 * std::cos(th) + t2 * std::sin(th));
}

// ---------------------------------------------------------------------------------------------
// Poor tessellations
// ---------------------------------------------------------------------------------------------

TriangleMesh make_poor_sphere_mesh(int longitude_segments, int latitude_bands, double jitter, uint64_t seed) {
  if (longitude_segments < 6 || latitude_bands < 3 || latitude_bands > longitude_segments)
    invalid("make_poor_sphere_mesh: need 3 <= latitude_bands <= longitude_segments, longitude_segments >= 6");
  if (!std::isfinite(jitter) || !(jitter >= 0.0 && jitter <= 0.45))
    invalid("make_poor_sphere_mesh: need 0 <= jitter <= 0.45");
  SplitMix64 rng{seed};
  const int n = longitude_segments, m = latitude_bands;
  const double band = kPi / m, step = 2.0 * kPi / n;
  TriangleMesh mesh;
  mesh.vertices.push_back({0.0, 0.0, 1.0});
  // Ring i vertex j is 1 + (i - 1) n + j; going south (increasing i) the outward orientation is
  // (south j, south j+1, north j+1, north j).
  auto id = [n](int i, int j) { return static_cast<int32_t>(1 + (i - 1) * n + (j % n)); };
  for (int j = 0; j < n; ++j) mesh.triangles.push_back({id(1, j), id(1, j + 1), 0});
  double previous_theta = 0.0;
  for (int i = 1; i < m; ++i) {
    // Draw ring i until every quad to ring i-1 has a diagonal whose two triangles face away
    // from the origin; later attempts drop the slivers, then the rotation, then the jitter.
    bool accepted = false;
    for (int attempt = 0; attempt < kPoorSphereAttempts && !accepted; ++attempt) {
      const bool slivers = attempt < 8;
      const double rotation = attempt < 16 ? 0.5 : 0.0;
      const double jit = attempt < 24 ? jitter : 0.0;
      double theta = band * (i + jit * rng.uniform_pm1());
      if (slivers && i >= 2 && rng.uniform01() < 0.25) theta = previous_theta + 0.05 * band;
      const double offset = rotation * rng.uniform_pm1();
      const double st = std::sin(theta), ct = std::cos(theta);
      mesh.vertices.resize(1 + static_cast<size_t>(i - 1) * n);
      double previous = 0.0;
      bool previous_moved = false;
      for (int j = 0; j < n; ++j) {
        double phi = step * (j + offset + jit * rng.uniform_pm1());
        const bool move = slivers && j >= 1 && !previous_moved && rng.uniform01() < 0.125;
        if (move) phi = previous + 0.03 * step;
        previous = phi;
        previous_moved = move;
        mesh.vertices.push_back({st * std::cos(phi), st * std::sin(phi), ct});
      }
      if (i == 1) {  // the north pole fan: every longitude gap is below pi
        accepted = true;
        previous_theta = theta;
        continue;
      }
      std::vector<std::array<int32_t, 3>> band_triangles;
      accepted = true;
      for (int j = 0; j < n && accepted; ++j) {
        const int32_t a = id(i, j), b = id(i, j + 1), c = id(i - 1, j + 1), d = id(i - 1, j);
        const std::array<int32_t, 3> split[2][2] = {{{a, b, c}, {a, c, d}}, {{a, b, d}, {b, c, d}}};
        int pick = static_cast<int>(rng.next() & 1u);  // the random diagonal, else the other one
        if (!(star_positive(mesh, split[pick][0]) && star_positive(mesh, split[pick][1]))) pick = 1 - pick;
        accepted = star_positive(mesh, split[pick][0]) && star_positive(mesh, split[pick][1]);
        band_triangles.push_back(split[pick][0]);
        band_triangles.push_back(split[pick][1]);
      }
      if (accepted) {
        mesh.triangles.insert(mesh.triangles.end(), band_triangles.begin(), band_triangles.end());
        previous_theta = theta;
      }
    }
    if (!accepted) invalid("make_poor_sphere_mesh: no valid ring found (mesh too coarse)");
  }
  mesh.vertices.push_back({0.0, 0.0, -1.0});
  const auto south = static_cast<int32_t>(mesh.vertices.size() - 1);
  for (int j = 0; j < n; ++j) mesh.triangles.push_back({south, id(m - 1, j + 1), id(m - 1, j)});
  return mesh;
}

TriangleMesh make_anisotropic_sphere_mesh(int cells_x, int cells_y, int cells_z, double jitter,
                                          uint64_t seed) {
  if (cells_x < 1 || cells_y < 1 || cells_z < 1)
    invalid("make_anisotropic_sphere_mesh: need every cell count >= 1");
  if (!std::isfinite(jitter) || !(jitter >= 0.0 && jitter <= 0.45))
    invalid("make_anisotropic_sphere_mesh: need 0 <= jitter <= 0.45");
  SplitMix64 rng{seed};
  const int N[3] = {cells_x, cells_y, cells_z};
  std::vector<double> coord[3];
  for (int a = 0; a < 3; ++a) {
    coord[a].resize(static_cast<size_t>(N[a]) + 1);
    for (int k = 0; k <= N[a]; ++k) {
      double t = -1.0 + 2.0 * k / N[a];
      if (k > 0 && k < N[a]) t += jitter * (2.0 / N[a]) * rng.uniform_pm1();
      coord[a][k] = std::tan(0.25 * kPi * t);
    }
    coord[a].front() = -1.0;
    coord[a].back() = 1.0;
  }
  TriangleMesh mesh;
  std::vector<int32_t> index(static_cast<size_t>(N[0] + 1) * (N[1] + 1) * (N[2] + 1), -1);
  auto node = [&](const int ijk[3]) {
    const size_t key = (static_cast<size_t>(ijk[2]) * (N[1] + 1) + ijk[1]) * (N[0] + 1) + ijk[0];
    if (index[key] < 0) {
      index[key] = static_cast<int32_t>(mesh.vertices.size());
      mesh.vertices.push_back(normalized(Vec3{coord[0][ijk[0]], coord[1][ijk[1]], coord[2][ijk[2]]}));
    }
    return index[key];
  };
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;  // e_b x e_c = e_a
    for (int side = 0; side < 2; ++side) {
      for (int q = 0; q < N[c]; ++q) {
        for (int p = 0; p < N[b]; ++p) {
          const int corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
          int32_t v[4];
          for (int k = 0; k < 4; ++k) {
            int ijk[3];
            ijk[a] = side == 0 ? 0 : N[a];
            ijk[b] = p + corner[k][0];
            ijk[c] = q + corner[k][1];
            v[k] = node(ijk);
          }
          if (side == 0) std::swap(v[1], v[3]);  // the -a face is seen from the other side
          if (rng.next() & 1u) {
            mesh.triangles.push_back({v[0], v[1], v[2]});
            mesh.triangles.push_back({v[0], v[2], v[3]});
          } else {
            mesh.triangles.push_back({v[0], v[1], v[3]});
            mesh.triangles.push_back({v[1], v[2], v[3]});
          }
        }
      }
    }
  }
  return mesh;
}

TriangleMesh map_directions_to_blob(const TriangleMesh& directions, double amplitude) {
  check_amplitude(amplitude, "map_directions_to_blob");
  TriangleMesh mesh = directions;
  for (Vec3& v : mesh.vertices) {
    const Vec3 u = normalized(v);
    v = u * (1.0 + amplitude * blob_function(u));
  }
  return mesh;
}

TriangleMesh map_directions_to_ellipsoid(const TriangleMesh& directions, double a, double b, double c) {
  if (!finite_positive(a) || !finite_positive(b) || !finite_positive(c))
    invalid("map_directions_to_ellipsoid: need a, b, c > 0");
  TriangleMesh mesh = directions;
  for (Vec3& v : mesh.vertices) {
    const Vec3 u = normalized(v);
    v = {a * u.x, b * u.y, c * u.z};
  }
  return mesh;
}

TriangleMesh make_poor_blob(double amplitude, int longitude_segments, int latitude_bands, double jitter,
                            uint64_t seed) {
  check_amplitude(amplitude, "make_poor_blob");
  return map_directions_to_blob(make_poor_sphere_mesh(longitude_segments, latitude_bands, jitter, seed),
                                amplitude);
}

TriangleMesh make_poor_ellipsoid(double a, double b, double c, int longitude_segments, int latitude_bands,
                                 double jitter, uint64_t seed) {
  if (!finite_positive(a) || !finite_positive(b) || !finite_positive(c))
    invalid("make_poor_ellipsoid: need a, b, c > 0");
  return map_directions_to_ellipsoid(make_poor_sphere_mesh(longitude_segments, latitude_bands, jitter, seed),
                                     a, b, c);
}

TriangleMesh make_anisotropic_blob(double amplitude, int cells_x, int cells_y, int cells_z, double jitter,
                                   uint64_t seed) {
  check_amplitude(amplitude, "make_anisotropic_blob");
  return map_directions_to_blob(make_anisotropic_sphere_mesh(cells_x, cells_y, cells_z, jitter, seed),
                                amplitude);
}

TriangleMesh make_anisotropic_ellipsoid(double a, double b, double c, int cells_x, int cells_y, int cells_z,
                                        double jitter, uint64_t seed) {
  if (!finite_positive(a) || !finite_positive(b) || !finite_positive(c))
    invalid("make_anisotropic_ellipsoid: need a, b, c > 0");
  return map_directions_to_ellipsoid(make_anisotropic_sphere_mesh(cells_x, cells_y, cells_z, jitter, seed), a,
                                     b, c);
}

}  // namespace medial::test
