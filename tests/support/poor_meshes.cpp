// See poor_meshes.h.
#include "support/poor_meshes.h"

#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "support/split_mix64.h"

namespace medial::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

TriangleMesh make_irregular_cylindrical_wall(double r_in, double r_out, double height, int segments,
                                             int height_segments, double angle_jitter_rel_step,
                                             double z_jitter_rel_step, uint64_t seed) {
  if (!(r_in > 0 && r_in < r_out && height > 0 && segments >= 8 && height_segments >= 1 &&
        angle_jitter_rel_step >= 0 && angle_jitter_rel_step <= 0.45 && z_jitter_rel_step >= 0 &&
        z_jitter_rel_step <= 0.45)) {
    throw std::invalid_argument("make_irregular_cylindrical_wall: invalid arguments");
  }
  SplitMix64 rng{seed};
  const int n = segments, H = height_segments;
  const double step = 2.0 * kPi / n;
  std::vector<double> z(H + 1);
  for (int k = 0; k <= H; ++k) {
    z[k] = height * k / H;
    if (k > 0 && k < H) z[k] += z_jitter_rel_step * (height / H) * rng.uniform_pm1();
  }
  z[H] = height;
  TriangleMesh mesh;
  // angle[w][k][j]: w = 0 outer, 1 inner. Unwrapped: angle[j] in (step (j - 0.45), step (j + 0.45)).
  std::vector<std::vector<std::vector<double>>> angle(2, std::vector<std::vector<double>>(H + 1, std::vector<double>(n)));
  auto vid = [&](int w, int k, int j) { return static_cast<int32_t>((w * (H + 1) + k) * n + ((j % n) + n) % n); };
  for (int w = 0; w < 2; ++w) {
    const double r = w == 0 ? r_out : r_in;
    for (int k = 0; k <= H; ++k) {
      for (int j = 0; j < n; ++j) {
        const double t = step * (j + angle_jitter_rel_step * rng.uniform_pm1());
        angle[w][k][j] = t;
        mesh.vertices.push_back({r * std::cos(t), r * std::sin(t), z[k]});
      }
    }
  }
  // Walls: quad (k, j), (k, j+1), (k+1, j+1), (k+1, j); outward for the outer wall, reversed
  // for the inner one.
  for (int w = 0; w < 2; ++w) {
    for (int k = 0; k < H; ++k) {
      for (int j = 0; j < n; ++j) {
        const int32_t a = vid(w, k, j), b = vid(w, k, j + 1), c = vid(w, k + 1, j + 1), d = vid(w, k + 1, j);
        std::array<int32_t, 3> t1, t2;
        if (rng.next() & 1u) {
          t1 = {a, b, c}, t2 = {a, c, d};
        } else {
          t1 = {a, b, d}, t2 = {b, c, d};
        }
        if (w == 1) std::swap(t1[1], t1[2]), std::swap(t2[1], t2[2]);
        mesh.triangles.push_back(t1);
        mesh.triangles.push_back(t2);
      }
    }
  }
  // Caps: zip the inner ring I and the outer ring O of level k by angle. Top (k = H, normal +z):
  // advancing O gives (I_i, O_j, O_j+1), advancing I gives (I_i, O_j, I_i+1); bottom reversed.
  for (int k : {0, H}) {
    const auto& ao = angle[0][k];
    const auto& ai = angle[1][k];
    auto unwrapped = [&](const std::vector<double>& a, int j) { return a[j % n] + (j >= n ? 2.0 * kPi : 0.0); };
    int i = 0, j = 0;
    while (i < n || j < n) {
      const bool advance_outer = i >= n || (j < n && unwrapped(ao, j + 1) < unwrapped(ai, i + 1));
      std::array<int32_t, 3> t;
      if (advance_outer) {
        t = {vid(1, k, i), vid(0, k, j), vid(0, k, j + 1)};
        ++j;
      } else {
        t = {vid(1, k, i), vid(0, k, j), vid(1, k, i + 1)};
        ++i;
      }
      if (k == 0) std::swap(t[1], t[2]);
      mesh.triangles.push_back(t);
    }
  }
  return mesh;
}

}  // namespace medial::test
