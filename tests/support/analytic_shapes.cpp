// Analytic test solids; see analytic_shapes.h for what each function returns.
#include "support/analytic_shapes.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace medial::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Axis node coordinates: n cells between lo and hi, with both ends exact.
std::vector<double> axis_nodes(double lo, double hi, int n) {
  std::vector<double> nodes(static_cast<size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) nodes[i] = lo + (hi - lo) * static_cast<double>(i) / n;
  nodes.front() = lo;
  nodes.back() = hi;
  return nodes;
}

// Boundary of a union of grid cells. The cells are the boxes of the tensor grid
// xs x ys x zs; `occupied(i, j, k)` selects the solid ones. Every face between an occupied
// cell and an empty cell (or the outside) becomes two triangles, counter-clockwise seen from
// the empty side. The result is watertight and consistently oriented; it is also manifold
// provided no two occupied cells meet only along an edge or at a corner, which holds for the
// box and the L used here.
TriangleMesh cell_union_boundary(const std::vector<double>& xs, const std::vector<double>& ys,
                                 const std::vector<double>& zs,
                                 const std::function<bool(int, int, int)>& occupied) {
  const int n[3] = {static_cast<int>(xs.size()) - 1, static_cast<int>(ys.size()) - 1,
                    static_cast<int>(zs.size()) - 1};
  const std::vector<double>* coords[3] = {&xs, &ys, &zs};
  auto solid = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) return false;
    return occupied(i, j, k);
  };
  TriangleMesh mesh;
  std::vector<int32_t> node_index(static_cast<size_t>(n[0] + 1) * (n[1] + 1) * (n[2] + 1), -1);
  auto node = [&](const int ijk[3]) {
    const size_t key = (static_cast<size_t>(ijk[2]) * (n[1] + 1) + ijk[1]) * (n[0] + 1) + ijk[0];
    if (node_index[key] < 0) {
      node_index[key] = static_cast<int32_t>(mesh.vertices.size());
      mesh.vertices.push_back({(*coords[0])[ijk[0]], (*coords[1])[ijk[1]], (*coords[2])[ijk[2]]});
    }
    return node_index[key];
  };
  for (int k = 0; k < n[2]; ++k) {
    for (int j = 0; j < n[1]; ++j) {
      for (int i = 0; i < n[0]; ++i) {
        if (!solid(i, j, k)) continue;
        const int cell[3] = {i, j, k};
        for (int d = 0; d < 3; ++d) {
          for (int side = 0; side < 2; ++side) {
            int nb[3] = {i, j, k};
            nb[d] += side == 0 ? -1 : 1;
            if (solid(nb[0], nb[1], nb[2])) continue;
            // Quad corners in the (d1, d2) axes; e_d1 x e_d2 = e_d (cyclic order), so this
            // corner order is counter-clockwise seen from +d.
            const int d1 = (d + 1) % 3, d2 = (d + 2) % 3;
            const int corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
            int32_t q[4];
            for (int c = 0; c < 4; ++c) {
              int ijk[3] = {cell[0], cell[1], cell[2]};
              ijk[d] += side;
              ijk[d1] += corner[c][0];
              ijk[d2] += corner[c][1];
              q[c] = node(ijk);
            }
            if (side == 0) std::swap(q[1], q[3]);  // the -d face is seen from the other side
            mesh.triangles.push_back({q[0], q[1], q[2]});
            mesh.triangles.push_back({q[0], q[2], q[3]});
          }
        }
      }
    }
  }
  return mesh;
}

int cells_for(double length, double reference, int subdivisions) {
  return std::max(1, static_cast<int>(std::lround(subdivisions * length / reference)));
}

// Unit icosphere: icosahedron refined by 1-to-4 splits with arc-midpoint projection.
TriangleMesh unit_icosphere(int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh mesh;
  const Vec3 base[12] = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (const Vec3& v : base) mesh.vertices.push_back(normalized(v));
  mesh.triangles = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                    {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  // Orient every face outward explicitly (the icosahedron is convex and centred), so the
  // result does not hinge on the hand-typed face list.
  for (auto& f : mesh.triangles) {
    const Vec3& a = mesh.vertices[f[0]];
    const Vec3& b = mesh.vertices[f[1]];
    const Vec3& c = mesh.vertices[f[2]];
    if (dot(cross(b - a, c - a), a + b + c) < 0.0) std::swap(f[1], f[2]);
  }
  for (int level = 0; level < subdivisions; ++level) {
    std::unordered_map<uint64_t, int32_t> midpoint;
    auto mid = [&](int32_t i, int32_t j) {
      const uint64_t key =
          (static_cast<uint64_t>(std::min(i, j)) << 32) | static_cast<uint32_t>(std::max(i, j));
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      const int32_t index = static_cast<int32_t>(mesh.vertices.size());
      mesh.vertices.push_back(normalized((mesh.vertices[i] + mesh.vertices[j]) * 0.5));
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<std::array<int32_t, 3>> refined;
    refined.reserve(mesh.triangles.size() * 4);
    for (const auto& f : mesh.triangles) {
      const int32_t ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      refined.push_back({f[0], ab, ca});
      refined.push_back({f[1], bc, ab});
      refined.push_back({f[2], ca, bc});
      refined.push_back({ab, bc, ca});
    }
    mesh.triangles.swap(refined);
  }
  return mesh;
}

[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument(what); }

}  // namespace

TriangleMesh make_box(Vec3 half_sizes, int subdivisions) {
  if (!(half_sizes.x > 0.0 && half_sizes.y > 0.0 && half_sizes.z > 0.0) || !is_finite(half_sizes))
    invalid("make_box: half_sizes must be finite and positive");
  if (subdivisions < 1) invalid("make_box: subdivisions must be >= 1");
  const double longest = std::max({half_sizes.x, half_sizes.y, half_sizes.z});
  std::vector<double> nodes[3];
  for (int d = 0; d < 3; ++d) {
    const double h = half_sizes[d];
    const int n = cells_for(h, longest, subdivisions);
    nodes[d].resize(static_cast<size_t>(n) + 1);
    // h * (2i - n) / n is exactly -h at i = 0, exactly +h at i = n, and odd-symmetric.
    for (int i = 0; i <= n; ++i) nodes[d][i] = h * static_cast<double>(2 * i - n) / n;
  }
  return cell_union_boundary(nodes[0], nodes[1], nodes[2], [](int, int, int) { return true; });
}

double box_volume(Vec3 half_sizes) { return 8.0 * half_sizes.x * half_sizes.y * half_sizes.z; }

TriangleMesh make_icosphere(double radius, int subdivisions) {
  if (!(radius > 0.0) || !std::isfinite(radius)) invalid("make_icosphere: radius must be > 0");
  if (subdivisions < 0 || subdivisions > 8) invalid("make_icosphere: subdivisions must be 0..8");
  TriangleMesh mesh = unit_icosphere(subdivisions);
  for (Vec3& v : mesh.vertices) v = v * radius;
  return mesh;
}

double icosphere_deviation_bound(double radius, int subdivisions) {
  const TriangleMesh mesh = make_icosphere(radius, subdivisions);
  double worst = 0.0;
  for (const auto& f : mesh.triangles) {
    const Vec3& a = mesh.vertices[f[0]];
    const Vec3 n = normalized(cross(mesh.vertices[f[1]] - a, mesh.vertices[f[2]] - a));
    worst = std::max(worst, radius - std::abs(dot(n, a)));
  }
  // The vertices sit on the sphere only up to rounding (~1e-16 R) and the plane distance is
  // computed in floating point; 1e-14 R covers both with a wide margin.
  return worst + 1e-14 * radius;
}

TriangleMesh make_ellipsoid(double a, double b, double c, int subdivisions) {
  if (!(a >= b && b > c && c > 0.0) || !std::isfinite(a))
    invalid("make_ellipsoid: semi-axes must satisfy a >= b > c > 0");
  if (subdivisions < 0 || subdivisions > 8) invalid("make_ellipsoid: subdivisions must be 0..8");
  TriangleMesh mesh = unit_icosphere(subdivisions);
  for (Vec3& v : mesh.vertices) v = {a * v.x, b * v.y, c * v.z};
  return mesh;
}

double ellipsoid_volume(double a, double b, double c) { return 4.0 / 3.0 * kPi * a * b * c; }

double ellipsoid_deviation_bound(double a, double b, double c, int subdivisions) {
  return std::max({a, b, c}) * icosphere_deviation_bound(1.0, subdivisions);
}

TriangleMesh make_cylindrical_wall(double r_in, double r_out, double height, int segments,
                                   int height_segments, int radial_segments) {
  if (!(r_in > 0.0 && r_out > r_in && height > 0.0) || !std::isfinite(r_out) || !std::isfinite(height))
    invalid("make_cylindrical_wall: need 0 < r_in < r_out and height > 0");
  if (segments < 3 || height_segments < 1 || radial_segments < 1)
    invalid(
        "make_cylindrical_wall: need segments >= 3, height_segments >= 1, "
        "radial_segments >= 1");
  // The rectangle's boundary in the (rho, z) half-plane as a counter-clockwise loop (rho to the
  // right, z up): bottom cap outward, outer wall up, top cap inward, inner wall down.
  struct RhoZ {
    double rho, z;
  };
  std::vector<RhoZ> loop;
  const std::vector<double> rho_nodes = axis_nodes(r_in, r_out, radial_segments);
  const std::vector<double> z_nodes = axis_nodes(0.0, height, height_segments);
  for (int k = 0; k < radial_segments; ++k) loop.push_back({rho_nodes[k], 0.0});
  for (int k = 0; k < height_segments; ++k) loop.push_back({r_out, z_nodes[k]});
  for (int k = radial_segments; k > 0; --k) loop.push_back({rho_nodes[k], height});
  for (int k = height_segments; k > 0; --k) loop.push_back({r_in, z_nodes[k]});

  TriangleMesh mesh;
  const int loop_size = static_cast<int>(loop.size());
  mesh.vertices.reserve(static_cast<size_t>(loop_size) * segments);
  for (int p = 0; p < loop_size; ++p) {
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * kPi * j / segments;
      mesh.vertices.push_back({loop[p].rho * std::cos(phi), loop[p].rho * std::sin(phi), loop[p].z});
    }
  }
  // Surface of revolution: with T the loop tangent and Phi the d/dphi tangent, Phi x T is the
  // outward normal of a counter-clockwise loop, so (p, j) -> (p, j+1) -> (p+1, j+1) is
  // counter-clockwise seen from outside.
  auto index = [segments](int p, int j) { return static_cast<int32_t>(p * segments + j); };
  for (int p = 0; p < loop_size; ++p) {
    const int p1 = (p + 1) % loop_size;
    for (int j = 0; j < segments; ++j) {
      const int j1 = (j + 1) % segments;
      mesh.triangles.push_back({index(p, j), index(p, j1), index(p1, j1)});
      mesh.triangles.push_back({index(p, j), index(p1, j1), index(p1, j)});
    }
  }
  return mesh;
}

double cylindrical_wall_volume(double r_in, double r_out, double height) {
  return kPi * (r_out * r_out - r_in * r_in) * height;
}

double cylindrical_wall_mesh_volume(double r_in, double r_out, double height, int segments) {
  return 0.5 * segments * std::sin(2.0 * kPi / segments) * (r_out * r_out - r_in * r_in) * height;
}

double cylindrical_wall_deviation_bound(double /*r_in*/, double r_out, double /*height*/, int segments) {
  // + 1e-14 r_out covers the rounding of the vertex coordinates: a chord midpoint is exactly at
  // the sagitta, so without it a sampled mesh point can exceed the exact bound by an ulp.
  return r_out * (1.0 - std::cos(kPi / segments)) + 1e-14 * r_out;
}

TriangleMesh make_non_convex_solid(double arm, double thickness, double height, int subdivisions) {
  if (!(thickness > 0.0 && arm > thickness && height > 0.0) || !std::isfinite(arm) || !std::isfinite(height))
    invalid("make_non_convex_solid: need 0 < thickness < arm and height > 0");
  if (subdivisions < 1) invalid("make_non_convex_solid: subdivisions must be >= 1");
  const int n_thick = cells_for(thickness, arm, subdivisions);
  const int n_rest = cells_for(arm - thickness, arm, subdivisions);
  std::vector<double> xy = axis_nodes(0.0, thickness, n_thick);
  const std::vector<double> rest = axis_nodes(thickness, arm, n_rest);
  xy.insert(xy.end(), rest.begin() + 1, rest.end());
  const std::vector<double> zs = axis_nodes(0.0, height, cells_for(height, arm, subdivisions));
  return cell_union_boundary(xy, xy, zs, [n_thick](int i, int j, int) { return i < n_thick || j < n_thick; });
}

double non_convex_solid_volume(double arm, double thickness, double height) {
  return (2.0 * arm * thickness - thickness * thickness) * height;
}

TriangleMesh make_jittered_icosphere(double radius, int subdivisions, double jitter_rel_edge,
                                     uint64_t seed) {
  if (!(jitter_rel_edge >= 0.0 && jitter_rel_edge <= 0.25))
    invalid("make_jittered_icosphere: jitter_rel_edge must be in [0, 0.25]");
  TriangleMesh mesh = make_icosphere(radius, subdivisions);
  double edge_sum = 0.0;
  for (const auto& f : mesh.triangles)
    for (int j = 0; j < 3; ++j) edge_sum += distance(mesh.vertices[f[j]], mesh.vertices[f[(j + 1) % 3]]);
  const double amplitude = jitter_rel_edge * edge_sum / (3.0 * static_cast<double>(mesh.triangles.size()));
  uint64_t state = seed;
  auto uniform_pm1 = [&state]() {  // SplitMix64 -> [-1, 1]
    state += 0x9E3779B97F4A7C15ull;
    uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return 2.0 * static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0) - 1.0;
  };
  for (Vec3& p : mesh.vertices) {
    const Vec3 n = normalized(p);
    const Vec3 axis = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 t1 = normalized(cross(axis, n));
    const Vec3 t2 = cross(n, t1);
    const double s = uniform_pm1();
    const double w = uniform_pm1();
    p = normalized(p + (t1 * s + t2 * w) * amplitude) * radius;
  }
  return mesh;
}

TriangleMesh make_uv_sphere(double radius, int longitude_segments, int latitude_bands) {
  if (!(radius > 0.0) || !std::isfinite(radius)) invalid("make_uv_sphere: radius must be > 0");
  if (longitude_segments < 3 || latitude_bands < 2)
    invalid("make_uv_sphere: need longitude_segments >= 3 and latitude_bands >= 2");
  const int n = longitude_segments;
  const int rings = latitude_bands - 1;
  TriangleMesh mesh;
  mesh.vertices.push_back({0.0, 0.0, radius});
  for (int i = 1; i <= rings; ++i) {
    const double theta = kPi * i / latitude_bands;
    for (int j = 0; j < n; ++j) {
      const double phi = 2.0 * kPi * j / n;
      mesh.vertices.push_back({radius * std::sin(theta) * std::cos(phi),
                               radius * std::sin(theta) * std::sin(phi), radius * std::cos(theta)});
    }
  }
  mesh.vertices.push_back({0.0, 0.0, -radius});
  const auto south = static_cast<int32_t>(mesh.vertices.size() - 1);
  auto ring = [n](int i, int j) { return static_cast<int32_t>(1 + (i - 1) * n + (j % n)); };
  for (int j = 0; j < n; ++j) mesh.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i < rings; ++i) {
    for (int j = 0; j < n; ++j) {
      mesh.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      mesh.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  for (int j = 0; j < n; ++j) mesh.triangles.push_back({ring(rings, j), south, ring(rings, j + 1)});
  return mesh;
}

}  // namespace medial::test
