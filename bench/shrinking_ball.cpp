// The shrinking-ball peer of issue 19's target 4 (docs/performance.md, "Against the shrinking
// ball"): Ma, Bae and Choi's algorithm (The Visual Computer 28, 2012), run the way masbcpp
// runs it, written here from the published description because masbcpp is not packaged for
// Debian. One interior ball per oriented surface sample s with outward normal n: start from
// the ball (s - R0 n, R0); at each step take the sample q nearest the centre (not s itself),
// and shrink to the ball through s and q tangent at s,
//
//     r = |s - q| / (2 cos phi),   cos phi = n . (s - q) / |s - q|,   centre s - r n,
//
// until r moves by less than delta. As in masbcpp: float coordinates, a k-d tree over the
// samples (nanoflann, leaves of 10), two nearest neighbours a step, at most 30 steps, the
// "preserve" denoising (stop when the separation angle of s and q seen from the centre drops
// below 20 degrees after the first step) and the "planar" one (no ball when it is below
// 32 degrees at the first step), no ball when r would exceed R0. Differences, all stated in
// the docs: R0 is the bounding box's diagonal (masbcpp's 200 is for metre-scale scans), delta
// is 1e-5 of the longest side (masbcpp's 1e-5 is absolute), and the normals come from the
// mesh (masbcpp's compute_normals fits them to 10 neighbours, a separate program not timed).
//
// The samples are the mesh's vertices with area-weighted normals, or --samples N points
// spread over the triangles by area with their face normals (a point set as dense as the
// medial points being compared). Timed as masbcpp times itself: the tree's build and the
// balls, not reading or the normals. The balls are then checked against the exact distance
// to the triangles (DistanceQuery), untimed: a ball is certified by nothing but the samples,
// so it may cross the surface between them.
//
//   medial_shrinking_ball_bench MESH [--samples N] [--threads N] [--repeat 3]
//                               [--allow-self-intersections]
//
// Prints one JSON object on stdout (bench/shrinking_ball.py reads it).
#include <nanoflann.hpp>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "medial/distance/distance_query.h"
#include "medial/pipeline/load_mesh.h"

namespace medial {
namespace {

constexpr float kPi = 3.14159265358979f;

struct Samples {
  std::vector<std::array<float, 3>> point;
  std::vector<std::array<float, 3>> normal;  // outward, unit
};

// nanoflann's dataset interface over the samples.
struct SampleCloud {
  const std::vector<std::array<float, 3>>& point;
  size_t kdtree_get_point_count() const { return point.size(); }
  float kdtree_get_pt(size_t i, size_t d) const { return point[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, SampleCloud>, SampleCloud, 3,
                                                   uint32_t>;

std::array<float, 3> to_float(const Vec3& v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}

Samples vertex_samples(const TriangleMesh& mesh) {
  std::vector<Vec3> sum(mesh.vertices.size(), Vec3{0.0, 0.0, 0.0});
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[static_cast<size_t>(t[0])];
    const Vec3 w = cross(mesh.vertices[static_cast<size_t>(t[1])] - a, mesh.vertices[static_cast<size_t>(t[2])] - a);
    for (const int32_t v : t) sum[static_cast<size_t>(v)] = sum[static_cast<size_t>(v)] + w;
  }
  Samples s;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    s.point.push_back(to_float(mesh.vertices[v]));
    s.normal.push_back(to_float(normalized(sum[v])));
  }
  return s;
}

// A fixed stream of uniforms in [0, 1), so that the samples are the same on every run.
double uniform(uint64_t& state) {
  state += 0x9E3779B97F4A7C15ull;
  uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

// n points spread over the triangles by area: the k-th at the cumulative area (k + u) A / n,
// u uniform, at uniform barycentric coordinates in its triangle.
Samples area_samples(const TriangleMesh& mesh, size_t n) {
  std::vector<double> cumulative;
  double total = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[static_cast<size_t>(t[0])];
    total += norm(cross(mesh.vertices[static_cast<size_t>(t[1])] - a, mesh.vertices[static_cast<size_t>(t[2])] - a));
    cumulative.push_back(total);
  }
  Samples s;
  uint64_t state = 1;
  for (size_t k = 0; k < n; ++k) {
    const double at = (static_cast<double>(k) + uniform(state)) * total / static_cast<double>(n);
    const size_t i = std::min(static_cast<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), at) -
                                                  cumulative.begin()),
                              mesh.triangles.size() - 1);
    const auto& t = mesh.triangles[i];
    const Vec3& a = mesh.vertices[static_cast<size_t>(t[0])];
    const Vec3& b = mesh.vertices[static_cast<size_t>(t[1])];
    const Vec3& c = mesh.vertices[static_cast<size_t>(t[2])];
    double u = uniform(state), v = uniform(state);
    if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
    s.point.push_back(to_float(a + (b - a) * u + (c - a) * v));
    s.normal.push_back(to_float(normalized(cross(b - a, c - a))));
  }
  return s;
}

struct Ball {
  std::array<float, 3> centre{};
  float radius = 0.0f;
  bool found = false;  // false: no ball (r would exceed R0, or the planar denoising)
  int steps = 0;
};

float dot3(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
std::array<float, 3> sub(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
std::array<float, 3> along(const std::array<float, 3>& s, const std::array<float, 3>& n, float r) {
  return {s[0] - n[0] * r, s[1] - n[1] * r, s[2] - n[2] * r};
}

struct Parameters {
  float initial_radius = 0.0f;  // R0
  float delta = 0.0f;           // convergence, model units
  float preserve = 20.0f * kPi / 180.0f;
  float planar = 32.0f * kPi / 180.0f;
  int max_steps = 30;
};

// The interior ball of sample i.
Ball shrink(const Samples& samples, const KdTree& tree, size_t i, const Parameters& par) {
  const auto& s = samples.point[i];
  const auto& n = samples.normal[i];
  Ball ball;
  float r_previous = 0.0f;
  std::array<float, 3> c = along(s, n, par.initial_radius);
  for (int step = 0;; ++step) {
    uint32_t index[2] = {0, 0};
    float d2[2] = {0.0f, 0.0f};
    const size_t found = tree.knnSearch(c.data(), 2, index, d2);
    size_t q = index[0];
    if (q == i) {
      if (r_previous == par.initial_radius || found < 2) return ball;  // nothing on the inner side
      q = index[1];
    }
    const auto sq = sub(s, samples.point[q]);
    const float d = std::sqrt(dot3(sq, sq));
    float r = d / (2.0f * (dot3(n, sq) / d));
    if (r < 0.0f) {
      r = par.initial_radius;  // q behind the tangent plane: start again from R0
    } else if (!(r <= par.initial_radius)) {
      return ball;
    }
    const auto c_next = along(s, n, r);
    const auto a = sub(s, c_next), b = sub(samples.point[q], c_next);
    const float cos_sep = std::clamp(dot3(a, b) / std::sqrt(dot3(a, a) * dot3(b, b)), -1.0f, 1.0f);
    const float separation = std::acos(cos_sep);
    ball.steps = step + 1;
    if (step > 0 && separation < par.preserve && r > d) {
      ball = {c, r_previous, true, step + 1};
      return ball;
    }
    if (step == 0 && separation < par.planar) return ball;
    if (std::abs(r_previous - r) < par.delta || step >= par.max_steps) {
      ball = {c, r_previous, true, step + 1};
      return ball;
    }
    r_previous = r;
    c = c_next;
  }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int run(int argc, char** argv) {
  std::string path;
  size_t n_samples = 0;
  int threads = 2, repeat = 3;
  PrepareOptions prepare;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--samples") && i + 1 < argc) {
      n_samples = static_cast<size_t>(std::atoll(argv[++i]));
    } else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--allow-self-intersections")) {
      prepare.allow_self_intersections = true;
    } else if (argv[i][0] != '-' && path.empty()) {
      path = argv[i];
    } else {
      std::fprintf(stderr, "usage: %s MESH [--samples N] [--threads N] [--repeat N] [--allow-self-intersections]\n",
                   argv[0]);
      return 2;
    }
  }
  if (path.empty() || threads < 1) {
    std::fprintf(stderr, "medial_shrinking_ball_bench: a mesh path and --threads >= 1 are needed\n");
    return 2;
  }
  const LoadedMesh loaded = load_mesh(path, prepare);
  const TriangleMesh& mesh = loaded.prepared.mesh;
  const Samples samples = n_samples == 0 ? vertex_samples(mesh) : area_samples(mesh, n_samples);
  const BoundingBox box = loaded.prepared.report.bbox;
  Parameters par;
  par.initial_radius = static_cast<float>(box.diagonal());
  par.delta = static_cast<float>(1e-5 * box.longest_side());

  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  std::vector<double> tree_s, balls_s;
  std::vector<Ball> balls(samples.point.size());
  for (int k = 0; k < repeat; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const SampleCloud cloud{samples.point};
    const KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree_s.push_back(seconds_since(t0));
    const auto t1 = std::chrono::steady_clock::now();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, balls.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) balls[i] = shrink(samples, tree, i, par);
    });
    balls_s.push_back(seconds_since(t1));
  }

  // Untimed: each ball against the exact distance to the triangles. A ball of the medial
  // axis touches the boundary and contains none of it: D(c) = r. overshoot = (r - D(c)) / r
  // > 0 where the ball crosses the surface between the samples.
  const DistanceQuery query(mesh);
  std::vector<double> overshoot;
  int64_t found = 0, steps = 0, outside = 0, over_1pc = 0;
  for (const Ball& b : balls) {
    steps += b.steps;
    if (!b.found) continue;
    ++found;
    const Vec3 c{b.centre[0], b.centre[1], b.centre[2]};
    const ClosestPoint foot = query.closest_point(c);
    if (!foot.inside) ++outside;
    const double o = (static_cast<double>(b.radius) - foot.distance) / static_cast<double>(b.radius);
    overshoot.push_back(o);
    if (o > 0.01) ++over_1pc;
  }
  std::sort(overshoot.begin(), overshoot.end());
  const auto quantile = [&](double q) {
    return overshoot.empty() ? 0.0 : overshoot[static_cast<size_t>(q * static_cast<double>(overshoot.size() - 1))];
  };
  const double tree_med = median(tree_s), balls_med = median(balls_s);
  std::printf(
      "{\"mesh\": \"%s\", \"triangles\": %zu, \"samples\": %zu, \"sample_kind\": \"%s\", \"threads\": %d, "
      "\"repeat\": %d, \"balls\": %lld, \"steps_per_sample\": %.2f, \"tree_s\": %.6f, \"balls_s\": %.6f, "
      "\"seconds\": %.6f, \"balls_per_s\": %.1f, \"centres_outside\": %lld, \"overshoot_median\": %.3e, "
      "\"overshoot_p95\": %.3e, \"crossing_over_1pc\": %lld}\n",
      path.c_str(), mesh.triangles.size(), samples.point.size(), n_samples == 0 ? "vertices" : "area", threads, repeat,
      static_cast<long long>(found), static_cast<double>(steps) / static_cast<double>(std::max<size_t>(1, balls.size())),
      tree_med, balls_med, tree_med + balls_med, static_cast<double>(found) / (tree_med + balls_med),
      static_cast<long long>(outside), quantile(0.5), quantile(0.95), static_cast<long long>(over_1pc));
  return 0;
}

}  // namespace
}  // namespace medial

int main(int argc, char** argv) {
  try {
    return medial::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "medial_shrinking_ball_bench: %s\n", e.what());
    return 1;
  }
}
