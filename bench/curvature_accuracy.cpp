// The curvature bench: medial curvature, Rusinkiewicz and the jet baseline against closed
// forms on analytic solids (docs/curvature.md, "Accuracy on analytic solids").
//
//   medial_curvature_bench [--quick] [--resolutions 128,256] [--convergence] [--threads N]
//
// Every vertex counts; a vertex without a value counts as a failure (an infinite error).
// Per vertex the error is the larger of the two principal curvatures' errors, each relative
// to the case's scale: |k| itself on the ellipsoid (all its curvatures are >= 0.5), 1/r on
// tubes, 1/R = 1 on the blob. The direction error is the angle between d1 and the true d1
// where the true k1 - k2 exceeds a tenth of the scale (elsewhere d1 is not defined).
// The truths (tests/support) use only vec3.h and triangle_mesh.h, not the library.
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "medial/curvature/boundary_curvature.h"
#include "medial/curvature/jet_curvature.h"
#include "medial/curvature/rusinkiewicz_curvature.h"
#include "medial/distance/distance_query.h"
#include "medial/mesh/validate_mesh.h"
#include "medial/sample/medial_points.h"
#include "medial/sheets/segment_sheets.h"
#include "support/analytic_shapes.h"
#include "support/curvature_shapes.h"
#include "support/oracles.h"

namespace medial {
namespace {

using test::SurfaceCurvature;
using Truth = std::function<SurfaceCurvature(const Vec3&)>;

struct Case {
  std::string name;
  TriangleMesh mesh;
  Truth truth;
  // Error scale at a point: |k| (relative) when `relative`, else this constant.
  bool relative = false;
  double scale = 1.0;
};

SurfaceCurvature ellipsoid_truth(double a, double b, double c, const Vec3& p) {
  const test::EllipsoidClosest foot = test::ellipsoid_closest(a, b, c, p);
  const test::EllipsoidCurvature k = test::ellipsoid_principal_curvatures(a, b, c, foot.foot);
  SurfaceCurvature s;
  s.point = foot.foot;
  s.k1 = k.k1;
  s.k2 = k.k2;
  s.d1 = k.d1;
  s.d2 = k.d2;
  s.normal = k.normal;
  return s;
}

std::vector<Case> analytic_cases(bool quick) {
  std::vector<Case> cases;
  const double a = 1.0, b = 0.75, c = 0.5;
  cases.push_back({"ellipsoid 1 x 0.75 x 0.5 (icosphere)", test::make_ellipsoid(a, b, c, 5),
                   [=](const Vec3& p) { return ellipsoid_truth(a, b, c, p); }, true, 1.0});
  for (double r : quick ? std::vector<double>{0.35} : std::vector<double>{0.25, 0.35, 0.45}) {
    char name[64];
    std::snprintf(name, sizeof name, "torus R 1, r %.2f", r);
    cases.push_back({name, test::make_torus(1.0, r, 192, 80), [=](const Vec3& p) { return test::torus_curvature(1.0, r, p); },
                     false, 1.0 / r});
  }
  cases.push_back({"capsule r 0.5, length 3", test::make_capsule(0.5, 1.0, 128, 64, 32),
                   [](const Vec3& p) { return test::capsule_curvature(0.5, 1.0, p); }, false, 2.0});
  if (!quick) {
    cases.push_back({"pipe elbow r 0.3, bend 1", test::make_pipe_elbow(0.3, 1.0, 1.5, 64, 48, 64, 16),
                     [](const Vec3& p) { return test::pipe_elbow_curvature(0.3, 1.0, 1.5, p); }, false, 1.0 / 0.3});
  }
  const double A = 0.12;
  cases.push_back({"blob A 0.12 (icosphere)", test::make_blob(A, 5), [=](const Vec3& p) { return test::blob_curvature(A, p); },
                   false, 1.0});
  cases.push_back({"blob, poor UV mesh", test::make_poor_blob(A, 192, 96, 0.4, 7),
                   [=](const Vec3& p) { return test::blob_curvature(A, p); }, false, 1.0});
  cases.push_back({"ellipsoid, poor UV mesh", test::make_poor_ellipsoid(a, b, c, 192, 96, 0.4, 7),
                   [=](const Vec3& p) { return ellipsoid_truth(a, b, c, p); }, true, 1.0});
  if (!quick) {
    cases.push_back({"blob, anisotropic mesh", test::make_anisotropic_blob(A, 128, 16, 40, 0.3, 7),
                     [=](const Vec3& p) { return test::blob_curvature(A, p); }, false, 1.0});
    cases.push_back({"ellipsoid, anisotropic mesh", test::make_anisotropic_ellipsoid(a, b, c, 128, 16, 40, 0.3, 7),
                     [=](const Vec3& p) { return ellipsoid_truth(a, b, c, p); }, true, 1.0});
  }
  return cases;
}

struct Errors {
  double median = 0, p90 = 0, failed_fraction = 0;
  double direction_median = 0;  // radians
  size_t vertices = 0;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

Errors errors_of(const Case& cs, const VertexCurvature& k, const std::vector<SurfaceCurvature>& truth) {
  std::vector<double> err, angle;
  size_t failed = 0;
  for (size_t v = 0; v < k.size(); ++v) {
    const SurfaceCurvature& t = truth[v];
    if (!test::curvature_defined(t)) continue;
    if (!std::isfinite(k.k1[v]) || !std::isfinite(k.k2[v])) {
      ++failed;
      err.push_back(std::numeric_limits<double>::infinity());
      continue;
    }
    const double s1 = cs.relative ? std::abs(t.k1) : cs.scale, s2 = cs.relative ? std::abs(t.k2) : cs.scale;
    err.push_back(std::max(std::abs(k.k1[v] - t.k1) / s1, std::abs(k.k2[v] - t.k2) / s2));
    const double sc = cs.relative ? std::max(std::abs(t.k1), std::abs(t.k2)) : cs.scale;
    if (t.k1 - t.k2 > 0.1 * sc) angle.push_back(std::acos(std::min(1.0, std::abs(dot(k.d1[v], t.d1)))));
  }
  Errors e;
  e.vertices = err.size();
  e.median = percentile(err, 0.5);
  e.p90 = percentile(err, 0.9);
  e.failed_fraction = err.empty() ? 0.0 : static_cast<double>(failed) / static_cast<double>(err.size());
  e.direction_median = percentile(angle, 0.5);
  return e;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct MedialRunResult {
  VertexCurvature curvature;
  double rho = 0;  // the spoke jet's radius, model units
  double h = 0;    // the voxel size, model units
  double points_s = 0, curvature_s = 0;
  size_t points = 0, curve_points = 0;
  int64_t propagated = 0, none = 0;
};

MedialRunResult run_medial(const TriangleMesh& mesh, int resolution) {
  MedialRunResult r;
  const DistanceQuery query(mesh);
  MedialPointsOptions options;
  options.resolution = resolution;
  options.min_object_angle = kCurvatureMinObjectAngle;  // as `medial curvature` does
  auto t0 = std::chrono::steady_clock::now();
  MedialPointsResult points = find_medial_points(query, options);
  const SheetSummary sheets = segment_sheets(points.points);
  r.points_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const BoundaryCurvature bc = boundary_curvature(query, points, sheets);
  r.curvature_s = seconds_since(t0);
  std::fprintf(stderr, "  [%zu points, %zu curve points] medial %.2f s, curves %.2f s, map %.2f s (rho %.4g)\n",
               points.points.size(), bc.curves.size(), bc.medial_s, bc.curves_s, bc.map_s, bc.mapped.jet_radius);
  r.curvature = bc.mapped.curvature;
  r.rho = bc.mapped.jet_radius;
  r.h = points.voxel_size;
  r.points = points.points.size();
  r.curve_points = bc.curves.size();
  r.propagated = bc.mapped.propagated;
  r.none = bc.mapped.unreached;
  return r;
}

std::string pct(double x) {
  char buf[32];
  if (!std::isfinite(x)) return "inf";
  std::snprintf(buf, sizeof buf, "%.2f %%", 100.0 * x);
  return buf;
}

void print_row(const std::string& model, size_t triangles, int resolution, const char* method, const Errors& e,
               double seconds) {
  std::printf("| %s | %zu | %d | %s | %s | %s | %.1f | %s | %.2f |\n", model.c_str(), triangles, resolution, method,
              pct(e.median).c_str(), pct(e.p90).c_str(), e.direction_median * 180.0 / M_PI,
              pct(e.failed_fraction).c_str(), seconds);
}

}  // namespace
}  // namespace medial

int main(int argc, char** argv) {
  using namespace medial;
  bool quick = false, convergence = false;
  std::vector<int> resolutions{128, 256};
  int threads = 2;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else if (!std::strcmp(argv[i], "--convergence")) {
      convergence = true;
    } else if (!std::strcmp(argv[i], "--resolutions") && i + 1 < argc) {
      resolutions.clear();
      std::stringstream ss(argv[++i]);
      std::string item;
      while (std::getline(ss, item, ',')) resolutions.push_back(std::stoi(item));
    } else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      threads = std::stoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) {
      only = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--quick] [--convergence] [--resolutions 128,256] [--threads N] [--only NAME]\n",
                   argv[0]);
      return 1;
    }
  }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  std::printf("# medial curvature bench: %d threads, %u hardware threads\n\n", threads,
              std::thread::hardware_concurrency());
  std::printf("Error per vertex: the larger of |dk1| and |dk2| over the scale (|k| on ellipsoids, 1/r on tubes, "
              "1/R = 1 on the blob); every vertex counts, one without a value as a failure. Direction: median "
              "angle of d1 where k1 - k2 > scale / 10. Time: the method's own stage (medial: curvature, curves "
              "and mapping after the points).\n\n");
  const std::vector<Case> cases = analytic_cases(quick);
  if (!convergence) {
    std::printf("| model | triangles | resolution | method | median | p90 | d1 error (deg) | no value | time (s) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
  } else {
    std::printf("| model | resolution | points | median | p90 | d1 error (deg) | rho / h | points (s) | curvature (s) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
  }
  for (const Case& cs : cases) {
    if (!only.empty() && cs.name.find(only) == std::string::npos) continue;
    const PreparedMesh prepared = prepare_mesh(cs.mesh);
    const TriangleMesh& mesh = prepared.mesh;
    std::vector<SurfaceCurvature> truth(mesh.vertices.size());
    for (size_t v = 0; v < truth.size(); ++v) truth[v] = cs.truth(mesh.vertices[v]);
    if (!convergence) {
      auto t0 = std::chrono::steady_clock::now();
      const VertexCurvature rus = rusinkiewicz_curvature(mesh);
      print_row(cs.name, mesh.triangles.size(), 0, "Rusinkiewicz", errors_of(cs, rus, truth), seconds_since(t0));
    }
    for (int resolution : resolutions) {
      const MedialRunResult m = run_medial(mesh, resolution);
      const Errors e = errors_of(cs, m.curvature, truth);
      if (convergence) {
        std::printf("| %s | %d | %zu | %s | %s | %.1f | %.1f | %.2f | %.2f |\n", cs.name.c_str(), resolution, m.points,
                    pct(e.median).c_str(), pct(e.p90).c_str(), e.direction_median * 180.0 / M_PI,
                    m.rho / m.h,
                    m.points_s, m.curvature_s);
        std::fflush(stdout);
        continue;
      }
      print_row(cs.name, mesh.triangles.size(), resolution, "medial", e, m.curvature_s);
      JetCurvatureOptions jet;
      jet.radius = m.rho;
      auto t0 = std::chrono::steady_clock::now();
      const VertexCurvature j = jet_curvature(mesh, jet);
      print_row(cs.name, mesh.triangles.size(), resolution, "jet (same rho)", errors_of(cs, j, truth), seconds_since(t0));
      std::fflush(stdout);
    }
  }
  return 0;
}
