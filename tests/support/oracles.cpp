// Independent oracles; see oracles.h for what each function returns and why it is right.
#include "support/oracles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <tuple>
#include <unordered_map>
#include <utility>

namespace medial::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 closest_on_segment(Vec3 p, Vec3 a, Vec3 b) {
  const Vec3 ab = b - a;
  const double l2 = squared_norm(ab);
  const double t = l2 > 0.0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return a + ab * t;
}

double max_abs(Vec3 v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Meshes
// ---------------------------------------------------------------------------------------------

PointTriangleClosest point_triangle_closest(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  PointTriangleClosest best{a, std::numeric_limits<double>::infinity()};
  const Vec3 n = cross(b - a, c - a);
  const double nn = squared_norm(n);
  if (nn > 0.0 && std::isfinite(nn)) {
    // Orthogonal projection onto the plane, then barycentric coordinates as signed sub-areas
    // (each relative to the full area |n|^2).
    const Vec3 q = p - n * (dot(p - a, n) / nn);
    const double wa = dot(cross(c - b, q - b), n);
    const double wb = dot(cross(a - c, q - c), n);
    const double wc = dot(cross(b - a, q - a), n);
    if (wa >= 0.0 && wb >= 0.0 && wc >= 0.0 && wa + wb + wc > 0.0) {
      // Rebuild the foot from its barycentric weights so it lies in the triangle even when a
      // sliver makes the projection ill-conditioned; for a well-shaped triangle this is q up
      // to rounding. Near-degenerate triangles still compare against their edges below.
      const double sum = wa + wb + wc;
      const Vec3 foot = a * (wa / sum) + b * (wb / sum) + c * (wc / sum);
      const double d = distance(p, foot);
      if (nn > 1e-16 * squared_norm(b - a) * squared_norm(c - a)) return {foot, d};
      best = {foot, d};
    }
  }
  const Vec3 candidates[3] = {closest_on_segment(p, a, b), closest_on_segment(p, b, c),
                              closest_on_segment(p, c, a)};
  for (const Vec3& candidate : candidates) {
    const double d = distance(p, candidate);
    if (d < best.distance) best = {candidate, d};
  }
  return best;
}

BruteForceClosest brute_force_closest(const TriangleMesh& mesh, Vec3 p) {
  BruteForceClosest best;
  best.distance = std::numeric_limits<double>::infinity();
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& f = mesh.triangles[t];
    const PointTriangleClosest r =
        point_triangle_closest(p, mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]);
    if (r.distance < best.distance) {  // strict: the lowest index wins exact ties
      best.foot = r.foot;
      best.distance = r.distance;
      best.triangle = static_cast<int32_t>(t);
    }
  }
  return best;
}

double winding_number(const TriangleMesh& mesh, Vec3 p) {
  double solid_angle = 0.0;
  for (const auto& f : mesh.triangles) {
    const Vec3 a = mesh.vertices[f[0]] - p;
    const Vec3 b = mesh.vertices[f[1]] - p;
    const Vec3 c = mesh.vertices[f[2]] - p;
    const double la = norm(a), lb = norm(b), lc = norm(c);
    const double numerator = dot(a, cross(b, c));
    const double denominator = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    solid_angle += 2.0 * std::atan2(numerator, denominator);
  }
  return solid_angle / (4.0 * kPi);
}

bool brute_force_inside(const TriangleMesh& mesh, Vec3 p) { return winding_number(mesh, p) > 0.5; }

double signed_volume(const TriangleMesh& mesh) {
  double six_v = 0.0;
  for (const auto& f : mesh.triangles)
    six_v += dot(mesh.vertices[f[0]], cross(mesh.vertices[f[1]], mesh.vertices[f[2]]));
  return six_v / 6.0;
}

MeshTopology mesh_topology(const TriangleMesh& mesh) {
  MeshTopology topo;
  const int64_t nv = static_cast<int64_t>(mesh.vertices.size());
  topo.vertices = nv;
  topo.triangles = static_cast<int64_t>(mesh.triangles.size());

  // Directed uses per undirected edge: uses along (min -> max) and (max -> min).
  struct EdgeUse {
    int forward = 0;
    int backward = 0;
  };
  std::unordered_map<uint64_t, EdgeUse> edges;
  std::vector<char> referenced(static_cast<size_t>(nv), 0);
  // Per vertex, the link edges (next, prev) of its incident corners.
  std::vector<std::vector<std::pair<int32_t, int32_t>>> link(static_cast<size_t>(nv));
  for (const auto& f : mesh.triangles) {
    bool in_range = true;
    for (int k = 0; k < 3; ++k) in_range = in_range && f[k] >= 0 && f[k] < nv;
    if (!in_range || f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) {
      ++topo.degenerate_triangles;
      continue;
    }
    const Vec3& a = mesh.vertices[f[0]];
    if (squared_norm(cross(mesh.vertices[f[1]] - a, mesh.vertices[f[2]] - a)) == 0.0)
      ++topo.degenerate_triangles;
    for (int k = 0; k < 3; ++k) {
      const int32_t i = f[k], j = f[(k + 1) % 3];
      referenced[i] = 1;
      const uint64_t key =
          (static_cast<uint64_t>(std::min(i, j)) << 32) | static_cast<uint32_t>(std::max(i, j));
      EdgeUse& use = edges[key];
      (i < j ? use.forward : use.backward) += 1;
      link[i].push_back({j, f[(k + 2) % 3]});
    }
  }
  topo.edges = static_cast<int64_t>(edges.size());
  for (const auto& [key, use] : edges) {
    const int total = use.forward + use.backward;
    if (total == 1)
      ++topo.boundary_edges;
    else if (total > 2)
      ++topo.non_manifold_edges;
    else if (use.forward != 1)
      ++topo.misoriented_edges;
  }

  // A vertex is manifold iff its link edges form one connected cycle: count the components
  // of the link graph with a tiny union-find over the neighbour ids.
  int64_t referenced_count = 0;
  for (int64_t v = 0; v < nv; ++v) {
    if (!referenced[v]) {
      ++topo.unreferenced_vertices;
      continue;
    }
    ++referenced_count;
    std::vector<int32_t> ids;
    for (const auto& [n0, n1] : link[v]) {
      ids.push_back(n0);
      ids.push_back(n1);
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<size_t> parent(ids.size());
    std::iota(parent.begin(), parent.end(), size_t{0});
    auto find = [&parent](size_t i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    auto local = [&ids](int32_t id) {
      return static_cast<size_t>(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin());
    };
    size_t components = ids.size();
    for (const auto& [n0, n1] : link[v]) {
      const size_t r0 = find(local(n0)), r1 = find(local(n1));
      if (r0 != r1) {
        parent[r0] = r1;
        --components;
      }
    }
    if (components != 1) ++topo.non_manifold_vertices;
  }

  std::vector<int64_t> order(static_cast<size_t>(nv));
  std::iota(order.begin(), order.end(), int64_t{0});
  auto key = [&mesh](int64_t i) {
    const Vec3& v = mesh.vertices[i];
    return std::make_tuple(v.x, v.y, v.z);
  };
  std::sort(order.begin(), order.end(), [&](int64_t i, int64_t j) { return key(i) < key(j); });
  for (size_t k = 1; k < order.size(); ++k)
    if (mesh.vertices[order[k]] == mesh.vertices[order[k - 1]]) ++topo.duplicate_vertices;

  topo.euler_characteristic = referenced_count - topo.edges + topo.triangles;
  return topo;
}

// ---------------------------------------------------------------------------------------------
// Retraction-lemma certificate
// ---------------------------------------------------------------------------------------------

RetractionCertificate certify_medial_point(const TriangleMesh& mesh, Vec3 x, double epsilon) {
  if (!(epsilon > 0.0) || !std::isfinite(epsilon))
    throw std::invalid_argument("certify_medial_point: epsilon must be finite and > 0");
  RetractionCertificate cert;
  cert.inside = brute_force_inside(mesh, x);
  const BruteForceClosest here = brute_force_closest(mesh, x);
  cert.foot = here.foot;
  cert.distance = here.distance;
  double scale = std::max(max_abs(x), here.distance + epsilon);
  for (const Vec3& v : mesh.vertices) scale = std::max(scale, max_abs(v));
  cert.tolerance = 1e-12 * scale;
  if (here.distance > 0.0) {
    cert.direction = (x - here.foot) / here.distance;
    cert.distance_ahead = brute_force_closest(mesh, x + cert.direction * epsilon).distance;
    cert.deficit = here.distance + epsilon - cert.distance_ahead;
  }
  cert.certified = cert.inside && here.distance > 0.0 && cert.deficit > cert.tolerance;
  return cert;
}

// ---------------------------------------------------------------------------------------------
// Box
// ---------------------------------------------------------------------------------------------
namespace {

// Face k: axis k/2, outward normal n_k = +-e_axis (+ for even k), d_k(x) = h_axis - n_k . x.
Vec3 face_normal(int k) {
  Vec3 n;
  n[k / 2] = (k % 2 == 0) ? 1.0 : -1.0;
  return n;
}
double face_distance(Vec3 half, int k, Vec3 x) { return half[k / 2] - dot(face_normal(k), x); }

// Affine half-space w . x + c <= 0.
struct HalfSpace {
  Vec3 w;
  double c;
};

// Sutherland-Hodgman clip of a convex polygon against one half-space (keeps orientation).
std::vector<Vec3> clip(const std::vector<Vec3>& poly, const HalfSpace& h) {
  std::vector<Vec3> out;
  for (size_t k = 0; k < poly.size(); ++k) {
    const Vec3& p = poly[k];
    const Vec3& q = poly[(k + 1) % poly.size()];
    const double fp = dot(h.w, p) + h.c, fq = dot(h.w, q) + h.c;
    if (fp <= 0.0) out.push_back(p);
    if ((fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0)) out.push_back(p + (q - p) * (fp / (fp - fq)));
  }
  return out;
}

// Orthonormal u, v with u x v = n (n unit).
void plane_basis(Vec3 n, Vec3& u, Vec3& v) {
  const Vec3 e = std::abs(n.x) <= std::abs(n.y) && std::abs(n.x) <= std::abs(n.z)
                     ? Vec3{1, 0, 0}
                     : (std::abs(n.y) <= std::abs(n.z) ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  u = normalized(cross(e, n));
  v = cross(n, u);
}

bool inside_convex_polygon(const std::vector<Vec3>& poly, Vec3 normal, Vec3 q, double slack) {
  for (size_t k = 0; k < poly.size(); ++k) {
    const Vec3& a = poly[k];
    const Vec3& b = poly[(k + 1) % poly.size()];
    const Vec3 e = b - a;
    // Signed distance of q from the edge line, positive on the inner side.
    if (dot(cross(e, q - a), normal) < -slack * norm(e)) return false;
  }
  return true;
}

double polygon_distance(const MedialPolygon& poly, Vec3 x) {
  const double s = dot(x - poly.vertices[0], poly.normal);
  const Vec3 q = x - poly.normal * s;
  if (inside_convex_polygon(poly.vertices, poly.normal, q, 0.0)) return std::abs(s);
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < poly.vertices.size(); ++k) {
    const Vec3 c = closest_on_segment(x, poly.vertices[k], poly.vertices[(k + 1) % poly.vertices.size()]);
    best = std::min(best, distance(x, c));
  }
  return best;
}

void check_box(Vec3 half) {
  if (!(half.x >= half.y && half.y >= half.z && half.z > 0.0) || !is_finite(half))
    throw std::invalid_argument("box oracle: half sizes must satisfy hx >= hy >= hz > 0");
}

// The sheets depend only on the half sizes; tests call the distance thousands of times with the
// same box, so the last polygon set is cached per thread.
const std::vector<MedialPolygon>& cached_sheets(Vec3 half) {
  thread_local Vec3 key{-1, -1, -1};
  thread_local std::vector<MedialPolygon> sheets;
  if (key != half) {
    sheets = box_medial_sheets(half);
    key = half;
  }
  return sheets;
}

}  // namespace

std::vector<MedialPolygon> box_medial_sheets(Vec3 half) {
  check_box(half);
  const double scale = half.x + half.y + half.z;
  std::vector<MedialPolygon> sheets;
  for (int i = 0; i < 6; ++i) {
    for (int j = i + 1; j < 6; ++j) {
      // Plane d_i - d_j = (h_i - h_j) - (n_i - n_j) . x = 0, gradient G = n_j - n_i.
      const Vec3 ni = face_normal(i), nj = face_normal(j);
      const Vec3 G = nj - ni;
      const double hi = half[i / 2], hj = half[j / 2];
      const Vec3 origin = G * (-(hi - hj) / squared_norm(G));
      const Vec3 N = normalized(G);
      Vec3 u, v;
      plane_basis(N, u, v);
      const double R = 4.0 * scale;
      std::vector<Vec3> poly = {origin + (-u - v) * R, origin + (u - v) * R, origin + (u + v) * R,
                                origin + (-u + v) * R};
      for (int k = 0; k < 6 && !poly.empty(); ++k) {
        poly = clip(poly, {face_normal(k), -half[k / 2]});  // d_k >= 0: inside the box
        if (k != i && k != j && !poly.empty())
          poly = clip(poly, {face_normal(k) - ni, hi - half[k / 2]});  // d_i <= d_k
      }
      // Drop the near-duplicate vertices that clipping through a vertex leaves behind.
      std::vector<Vec3> clean;
      for (const Vec3& p : poly)
        if (clean.empty() || distance(clean.back(), p) > 1e-12 * scale) clean.push_back(p);
      while (clean.size() > 1 && distance(clean.front(), clean.back()) <= 1e-12 * scale) clean.pop_back();
      if (clean.size() < 3) continue;
      Vec3 area2;
      for (size_t k = 1; k + 1 < clean.size(); ++k)
        area2 += cross(clean[k] - clean[0], clean[k + 1] - clean[0]);
      if (0.5 * norm(area2) <= 1e-12 * scale * scale) continue;
      sheets.push_back({clean, N, 0.5 * std::acos(std::clamp(dot(ni, nj), -1.0, 1.0)), i, j});
    }
  }
  return sheets;
}

double box_surface_distance(Vec3 half, Vec3 x) {
  const Vec3 excess{std::max(std::abs(x.x) - half.x, 0.0), std::max(std::abs(x.y) - half.y, 0.0),
                    std::max(std::abs(x.z) - half.z, 0.0)};
  if (excess == Vec3{}) {
    double d = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 6; ++k) d = std::min(d, face_distance(half, k, x));
    return d;
  }
  return norm(excess);
}

double box_medial_distance(Vec3 half, Vec3 x) {
  double best = std::numeric_limits<double>::infinity();
  for (const MedialPolygon& sheet : cached_sheets(half)) best = std::min(best, polygon_distance(sheet, x));
  return best;
}

double box_object_angle(Vec3 half, Vec3 x) {
  double best = std::numeric_limits<double>::infinity(), angle = 0.0;
  for (const MedialPolygon& sheet : cached_sheets(half)) {
    const double d = polygon_distance(sheet, x);
    if (d < best) {
      best = d;
      angle = sheet.object_angle;
    }
  }
  return angle;
}

std::vector<MedialSample> box_medial_samples(Vec3 half, double spacing) {
  if (!(spacing > 0.0)) throw std::invalid_argument("box_medial_samples: spacing must be > 0");
  const std::vector<MedialPolygon> sheets = box_medial_sheets(half);
  const double step = 0.8 * spacing;
  const double slack = 1e-12 * (half.x + half.y + half.z);
  std::vector<MedialSample> samples;
  for (size_t s = 0; s < sheets.size(); ++s) {
    const MedialPolygon& sheet = sheets[s];
    auto add = [&](Vec3 p) {
      samples.push_back(
          {p, sheet.object_angle, face_distance(half, sheet.face_a, p), sheet.normal, static_cast<int>(s)});
    };
    Vec3 u, v;
    plane_basis(sheet.normal, u, v);
    const Vec3 o = sheet.vertices[0];
    double umin = 0, umax = 0, vmin = 0, vmax = 0;
    for (const Vec3& p : sheet.vertices) {
      umin = std::min(umin, dot(p - o, u));
      umax = std::max(umax, dot(p - o, u));
      vmin = std::min(vmin, dot(p - o, v));
      vmax = std::max(vmax, dot(p - o, v));
    }
    const int nu = static_cast<int>(std::ceil((umax - umin) / step));
    const int nv = static_cast<int>(std::ceil((vmax - vmin) / step));
    for (int a = 0; a <= nu; ++a) {
      for (int b = 0; b <= nv; ++b) {
        const Vec3 p = o + u * (umin + a * step) + v * (vmin + b * step);
        if (inside_convex_polygon(sheet.vertices, sheet.normal, p, slack)) add(p);
      }
    }
    for (size_t k = 0; k < sheet.vertices.size(); ++k) {
      const Vec3& p0 = sheet.vertices[k];
      const Vec3& p1 = sheet.vertices[(k + 1) % sheet.vertices.size()];
      const int n = std::max(1, static_cast<int>(std::ceil(distance(p0, p1) / step)));
      for (int e = 0; e < n; ++e) add(p0 + (p1 - p0) * (static_cast<double>(e) / n));
    }
  }
  return samples;
}

// ---------------------------------------------------------------------------------------------
// Ellipsoid (Eberly 2013, "Distance from a Point to an Ellipse, an Ellipsoid, or a
// Hyperellipsoid", robust bisection versions)
// ---------------------------------------------------------------------------------------------
namespace {

// Eberly's robust bisection, in the shifted variable u = s + 1 = 1 + t / e_min^2 (t the Lagrange
// multiplier, foot x_i = y_i e_i^2 / (t + e_i^2)). Eberly bisects on s; near the medial
// surface the root approaches s = -1 and x_min = y_min / (s + 1) loses all relative precision
// (we measured distance errors of 3e-11 at 1e-6 from the sheet, enough to fool a retraction
// test). Bisecting on u keeps full relative precision in the small denominator. q_i = r_i - 1 =
// (e_i^2 - e_min^2) / e_min^2 is formed from the factored difference for the same reason.

// Root u of (n0 / (u + q0))^2 + (z1 / u)^2 = 1 for the ellipse (q0 = r0 - 1, n0 = r0 z0).
double ellipse_root(double q0, double n0, double z1, double g) {
  double u0 = z1, u1 = g < 0.0 ? 1.0 : std::hypot(n0, z1), u = 0.0;
  for (int it = 0; it < 4096; ++it) {
    u = 0.5 * (u0 + u1);
    if (u == u0 || u == u1) break;
    const double a0 = n0 / (u + q0), a1 = z1 / u;
    const double f = a0 * a0 + a1 * a1 - 1.0;
    if (f > 0.0)
      u0 = u;
    else if (f < 0.0)
      u1 = u;
    else
      break;
  }
  return u;
}

// Scale x (in the first quadrant/octant) radially onto the conic; fixes the residual normal
// offset of the bisected foot so the distance error is second order in the tangential error.
void snap_to_surface(const double* e, double* x, int n) {
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += (x[k] / e[k]) * (x[k] / e[k]);
  if (s > 0.0) {
    const double scale = 1.0 / std::sqrt(s);
    for (int k = 0; k < n; ++k) x[k] *= scale;
  }
}

// Nearest point (x0, x1) of the ellipse with semi-axes e0 >= e1 > 0 to (y0, y1), y0, y1 >= 0.
void ellipse_closest(double e0, double e1, double y0, double y1, double& x0, double& x1) {
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0, z1 = y1 / e1, g = z0 * z0 + z1 * z1 - 1.0;
      if (g != 0.0) {
        const double r0 = (e0 / e1) * (e0 / e1);
        const double q0 = (e0 - e1) * (e0 + e1) / (e1 * e1);
        const double u = ellipse_root(q0, r0 * z0, z1, g);
        double e[2] = {e0, e1}, x[2] = {r0 * y0 / (u + q0), y1 / u};
        snap_to_surface(e, x, 2);
        x0 = x[0];
        x1 = x[1];
      } else {
        x0 = y0;
        x1 = y1;
      }
    } else {
      x0 = 0.0;
      x1 = e1;
    }
  } else {
    const double numer0 = e0 * y0, denom0 = (e0 - e1) * (e0 + e1);
    if (numer0 < denom0) {
      const double xde0 = numer0 / denom0;
      x0 = e0 * xde0;
      x1 = e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0));
    } else {
      x0 = e0;
      x1 = 0.0;
    }
  }
}

// Root u of (n0/(u+q0))^2 + (n1/(u+q1))^2 + (z2/u)^2 = 1 for the ellipsoid.
double ellipsoid_root(double q0, double q1, double n0, double n1, double z2, double g) {
  double u0 = z2, u1 = g < 0.0 ? 1.0 : std::hypot(n0, n1, z2), u = 0.0;
  for (int it = 0; it < 4096; ++it) {
    u = 0.5 * (u0 + u1);
    if (u == u0 || u == u1) break;
    const double a0 = n0 / (u + q0), a1 = n1 / (u + q1), a2 = z2 / u;
    const double f = a0 * a0 + a1 * a1 + a2 * a2 - 1.0;
    if (f > 0.0)
      u0 = u;
    else if (f < 0.0)
      u1 = u;
    else
      break;
  }
  return u;
}

// Nearest point x of the ellipsoid with semi-axes e0 >= e1 >= e2 > 0 to y >= 0 (componentwise).
void ellipsoid_closest_sorted(const double e[3], const double y[3], double x[3]) {
  if (y[2] > 0.0) {
    if (y[1] > 0.0) {
      if (y[0] > 0.0) {
        const double z0 = y[0] / e[0], z1 = y[1] / e[1], z2 = y[2] / e[2];
        const double g = z0 * z0 + z1 * z1 + z2 * z2 - 1.0;
        if (g != 0.0) {
          const double r0 = (e[0] / e[2]) * (e[0] / e[2]), r1 = (e[1] / e[2]) * (e[1] / e[2]);
          const double q0 = (e[0] - e[2]) * (e[0] + e[2]) / (e[2] * e[2]);
          const double q1 = (e[1] - e[2]) * (e[1] + e[2]) / (e[2] * e[2]);
          const double u = ellipsoid_root(q0, q1, r0 * z0, r1 * z1, z2, g);
          x[0] = r0 * y[0] / (u + q0);
          x[1] = r1 * y[1] / (u + q1);
          x[2] = y[2] / u;
          snap_to_surface(e, x, 3);
        } else {
          x[0] = y[0];
          x[1] = y[1];
          x[2] = y[2];
        }
      } else {
        x[0] = 0.0;
        ellipse_closest(e[1], e[2], y[1], y[2], x[1], x[2]);
      }
    } else {
      x[1] = 0.0;
      if (y[0] > 0.0) {
        ellipse_closest(e[0], e[2], y[0], y[2], x[0], x[2]);
      } else {
        x[0] = 0.0;
        x[2] = e[2];
      }
    }
  } else {
    // On the plane of the two largest axes: inside the medial ellipse the foot point leaves
    // the plane (this branch is the closed form of ellipsoid_object_angle), else it is planar.
    const double denom0 = (e[0] - e[2]) * (e[0] + e[2]), denom1 = (e[1] - e[2]) * (e[1] + e[2]);
    const double numer0 = e[0] * y[0], numer1 = e[1] * y[1];
    if (numer0 < denom0 && numer1 < denom1) {
      const double xde0 = numer0 / denom0, xde1 = numer1 / denom1;
      const double discr = 1.0 - xde0 * xde0 - xde1 * xde1;
      if (discr > 0.0) {
        x[0] = e[0] * xde0;
        x[1] = e[1] * xde1;
        x[2] = e[2] * std::sqrt(discr);
        return;
      }
    }
    x[2] = 0.0;
    ellipse_closest(e[0], e[1], y[0], y[1], x[0], x[1]);
  }
}

void check_ellipsoid(double a, double b, double c) {
  if (!(a >= b && b > c && c > 0.0) || !std::isfinite(a))
    throw std::invalid_argument("ellipsoid oracle: semi-axes must satisfy a >= b > c > 0");
}

// Nearest point of the filled medial ellipse (z = 0, x^2/A^2 + y^2/B^2 <= 1) to x.
Vec3 nearest_medial_point_ellipsoid(double a, double b, double c, Vec3 x) {
  check_ellipsoid(a, b, c);
  const double A = (a * a - c * c) / a, B = (b * b - c * c) / b;
  if ((x.x / A) * (x.x / A) + (x.y / B) * (x.y / B) <= 1.0) return {x.x, x.y, 0.0};
  double m0 = 0.0, m1 = 0.0;
  ellipse_closest(A, B, std::abs(x.x), std::abs(x.y), m0, m1);
  return {std::copysign(m0, x.x), std::copysign(m1, x.y), 0.0};
}

// Horizontal spoke length and fz at a medial point m of the ellipsoid (see the header).
void ellipsoid_spoke(double a, double b, double c, Vec3 m, double& horizontal, double& fz) {
  const double A = (a * a - c * c) / a, B = (b * b - c * c) / b;
  const double u = (m.x / A) * (m.x / A) + (m.y / B) * (m.y / B);
  fz = c * std::sqrt(std::max(0.0, 1.0 - u));
  horizontal = std::hypot(m.x * c * c / (a * a - c * c), m.y * c * c / (b * b - c * c));
}

}  // namespace

EllipsoidClosest ellipsoid_closest(double a, double b, double c, Vec3 p) {
  if (!(a > 0.0 && b > 0.0 && c > 0.0))
    throw std::invalid_argument("ellipsoid_closest: semi-axes must be > 0");
  // Sort the axes in decreasing semi-axis order (stable, so equal axes keep their order).
  const double axes[3] = {a, b, c};
  int perm[3] = {0, 1, 2};
  std::stable_sort(perm, perm + 3, [&axes](int i, int j) { return axes[i] > axes[j]; });
  double e[3], y[3], x[3];
  for (int k = 0; k < 3; ++k) {
    e[k] = axes[perm[k]];
    y[k] = std::abs(p[perm[k]]);
  }
  ellipsoid_closest_sorted(e, y, x);
  Vec3 foot;
  for (int k = 0; k < 3; ++k) foot[perm[k]] = std::copysign(x[k], p[perm[k]]);
  return {foot, distance(p, foot)};
}

double ellipsoid_medial_distance(double a, double b, double c, Vec3 x) {
  return distance(x, nearest_medial_point_ellipsoid(a, b, c, x));
}

double ellipsoid_object_angle(double a, double b, double c, Vec3 x) {
  const Vec3 m = nearest_medial_point_ellipsoid(a, b, c, x);
  double horizontal = 0.0, fz = 0.0;
  ellipsoid_spoke(a, b, c, m, horizontal, fz);
  return std::atan2(fz, horizontal);
}

double ellipsoid_medial_radius(double a, double b, double c, Vec3 x) {
  const Vec3 m = nearest_medial_point_ellipsoid(a, b, c, x);
  double horizontal = 0.0, fz = 0.0;
  ellipsoid_spoke(a, b, c, m, horizontal, fz);
  return std::hypot(horizontal, fz);
}

std::vector<MedialSample> ellipsoid_medial_samples(double a, double b, double c, double spacing) {
  check_ellipsoid(a, b, c);
  if (!(spacing > 0.0)) throw std::invalid_argument("ellipsoid_medial_samples: spacing must be > 0");
  const double A = (a * a - c * c) / a, B = (b * b - c * c) / b;
  const double step = 0.8 * spacing;
  std::vector<MedialSample> samples;
  auto add = [&](Vec3 m) {
    double horizontal = 0.0, fz = 0.0;
    ellipsoid_spoke(a, b, c, m, horizontal, fz);
    samples.push_back({m, std::atan2(fz, horizontal), std::hypot(horizontal, fz), {0, 0, 1}, 0});
  };
  const int nx = static_cast<int>(std::ceil(A / step)), ny = static_cast<int>(std::ceil(B / step));
  for (int i = -nx; i <= nx; ++i) {
    for (int j = -ny; j <= ny; ++j) {
      const Vec3 m{i * step, j * step, 0.0};
      if ((m.x / A) * (m.x / A) + (m.y / B) * (m.y / B) < 1.0) add(m);
    }
  }
  // Arc length between rim samples <= A * dt = 2 pi A / n <= step.
  const int n = std::max(8, static_cast<int>(std::ceil(2.0 * kPi * A / step)));
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * kPi * k / n;
    add({A * std::cos(t), B * std::sin(t), 0.0});
  }
  return samples;
}

// ---------------------------------------------------------------------------------------------
// Thick cylindrical wall
// ---------------------------------------------------------------------------------------------
namespace {

struct Segment2 {
  double rho0, z0, rho1, z1;
  double object_angle;
};

std::vector<Segment2> wall_segments(double r_in, double r_out, double height) {
  if (!(r_in > 0.0 && r_out > r_in && r_out - r_in < height) || !std::isfinite(height))
    throw std::invalid_argument("wall oracle: need 0 < r_in < r_out and r_out - r_in < height");
  const double w = r_out - r_in, r_mid = 0.5 * (r_in + r_out);
  return {{r_mid, 0.5 * w, r_mid, height - 0.5 * w, 0.5 * kPi},
          {r_in, 0.0, r_mid, 0.5 * w, 0.25 * kPi},
          {r_out, 0.0, r_mid, 0.5 * w, 0.25 * kPi},
          {r_in, height, r_mid, height - 0.5 * w, 0.25 * kPi},
          {r_out, height, r_mid, height - 0.5 * w, 0.25 * kPi}};
}

double segment2_distance(const Segment2& s, double rho, double z) {
  const Vec3 c = closest_on_segment({rho, z, 0}, {s.rho0, s.z0, 0}, {s.rho1, s.z1, 0});
  return std::hypot(c.x - rho, c.y - z);
}

}  // namespace

double wall_surface_distance(double r_in, double r_out, double height, Vec3 x) {
  const double rho = std::hypot(x.x, x.y);
  const double dr = std::max({r_in - rho, rho - r_out, 0.0});
  const double dz = std::max({-x.z, x.z - height, 0.0});
  if (dr == 0.0 && dz == 0.0) return std::min({rho - r_in, r_out - rho, x.z, height - x.z});
  return std::hypot(dr, dz);
}

double wall_medial_distance(double r_in, double r_out, double height, Vec3 x) {
  const double rho = std::hypot(x.x, x.y);
  double best = std::numeric_limits<double>::infinity();
  for (const Segment2& s : wall_segments(r_in, r_out, height))
    best = std::min(best, segment2_distance(s, rho, x.z));
  return best;
}

double wall_object_angle(double r_in, double r_out, double height, Vec3 x) {
  const double rho = std::hypot(x.x, x.y);
  double best = std::numeric_limits<double>::infinity(), angle = 0.0;
  for (const Segment2& s : wall_segments(r_in, r_out, height)) {
    const double d = segment2_distance(s, rho, x.z);
    if (d < best) {
      best = d;
      angle = s.object_angle;
    }
  }
  return angle;
}

std::vector<MedialSample> wall_medial_samples(double r_in, double r_out, double height, double spacing) {
  const std::vector<Segment2> segments = wall_segments(r_in, r_out, height);
  if (!(spacing > 0.0)) throw std::invalid_argument("wall_medial_samples: spacing must be > 0");
  const double step = 0.9 * spacing;
  std::vector<MedialSample> samples;
  for (size_t s = 0; s < segments.size(); ++s) {
    const Segment2& seg = segments[s];
    const double len = std::hypot(seg.rho1 - seg.rho0, seg.z1 - seg.z0);
    // In-plane normal of the generating segment, (-dz, drho) / len.
    const double n_rho = -(seg.z1 - seg.z0) / len, n_z = (seg.rho1 - seg.rho0) / len;
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    // The corner segments end where the middle one (sheet 0, both ends included) begins.
    const int last = s == 0 ? n : n - 1;
    for (int k = 0; k <= last; ++k) {
      const double t = static_cast<double>(k) / n;
      const double rho = seg.rho0 + (seg.rho1 - seg.rho0) * t;
      const double z = seg.z0 + (seg.z1 - seg.z0) * t;
      const double radius = std::min({rho - r_in, r_out - rho, z, height - z});
      const int n_phi = std::max(3, static_cast<int>(std::ceil(2.0 * kPi * rho / step)));
      for (int j = 0; j < n_phi; ++j) {
        const double phi = 2.0 * kPi * j / n_phi;
        const double cp = std::cos(phi), sp = std::sin(phi);
        samples.push_back({{rho * cp, rho * sp, z},
                           seg.object_angle,
                           std::max(0.0, radius),
                           {n_rho * cp, n_rho * sp, n_z},
                           static_cast<int>(s)});
      }
    }
  }
  return samples;
}

EllipsoidCurvature ellipsoid_principal_curvatures(double a, double b, double c, Vec3 p) {
  const Vec3 A{1.0 / (a * a), 1.0 / (b * b), 1.0 / (c * c)};
  const Vec3 q{A.x * p.x, A.y * p.y, A.z * p.z};
  const double lq = norm(q);
  EllipsoidCurvature out;
  out.normal = q / lq;
  const double abc2 = a * a * b * b * c * c;
  out.gaussian = 1.0 / (abc2 * lq * lq * lq * lq);
  out.mean = (a * a + b * b + c * c - squared_norm(p)) / (2.0 * abc2 * lq * lq * lq);
  const Vec3& N = out.normal;
  const double nAn = A.x * N.x * N.x + A.y * N.y * N.y + A.z * N.z * N.z;
  out.mean_trace = (A.x + A.y + A.z - nAn) / (2.0 * lq);
  const double disc = std::sqrt(std::max(0.0, out.mean * out.mean - out.gaussian));
  out.k1 = out.mean + disc;
  out.k2 = out.mean - disc;
  const Vec3 axis = std::abs(N.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 t1 = normalized(cross(axis, N));
  const Vec3 t2 = cross(N, t1);
  auto form = [&](Vec3 v, Vec3 w) { return (A.x * v.x * w.x + A.y * v.y * w.y + A.z * v.z * w.z) / lq; };
  const double th = 0.5 * std::atan2(2.0 * form(t1, t2), form(t1, t1) - form(t2, t2));
  out.d1 = t1 * std::cos(th) + t2 * std::sin(th);
  out.d2 = cross(N, out.d1);
  return out;
}

}  // namespace medial::test
