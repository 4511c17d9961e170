// boundary_curvature() (stage 5: the sheets' spoke jet and the medial curves' canal surfaces)
// against closed forms on analytic solids: tori, a capsule, a pipe elbow, the ellipsoid and
// the blob; the medial curve points against the torus' closed-form axis; determinism across
// thread counts; and no curve points on shapes without tubes.
//
// The truths are tests/support's (curvature_shapes.h, oracles.h), which use only vec3.h and
// triangle_mesh.h, evaluated at the prepared mesh's vertices. The pipeline is the CLI's:
// prepare_mesh, find_medial_points (min_object_angle = kCurvatureMinObjectAngle),
// segment_sheets, boundary_curvature with default options.
//
// Error per vertex, as in bench/curvature_accuracy.cpp: max(|dk1|, |dk2|) over the case's
// scale (1/r on tubes, |k| itself on the ellipsoid, 1/R = 1 on the blob); a vertex without a
// value counts as an infinite error, so a median or p90 bound also bounds the unvalued share.
// Direction error: the angle between d1 and the true d1 (sign-free).
//
// MEASURED: see each test (Release, 2 cores).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "medial/curvature/boundary_curvature.h"
#include "medial/distance/distance_query.h"
#include "medial/mesh/validate_mesh.h"
#include "medial/sample/medial_points.h"
#include "medial/sheets/segment_sheets.h"
#include "support/analytic_shapes.h"
#include "support/curvature_shapes.h"
#include "support/oracles.h"

namespace medial::test {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct PipelineRun {
  TriangleMesh mesh;  // prepared
  BoundaryCurvature bc;
  double h = 0;
  size_t points = 0;
  double seconds = 0;
};

PipelineRun run_pipeline(const TriangleMesh& input, int resolution, const std::string& name) {
  const auto t0 = std::chrono::steady_clock::now();
  PipelineRun run;
  run.mesh = prepare_mesh(input).mesh;
  const DistanceQuery query(run.mesh);
  MedialPointsOptions o;
  o.resolution = resolution;
  o.min_object_angle = kCurvatureMinObjectAngle;
  MedialPointsResult points = find_medial_points(query, o);
  const SheetSummary sheets = segment_sheets(points.points);
  run.bc = boundary_curvature(query, points, sheets);
  run.h = points.voxel_size;
  run.points = points.points.size();
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const MappedCurvature& m = run.bc.mapped;
  std::printf("[%s @%d] %zu vertices, h %.4f, %zu points, %zu curve points (%lld fan voxels); %lld curve (%lld "
              "caps), %lld measured, %lld propagated, %lld none; rho %.4f; %.1f s\n",
              name.c_str(), resolution, run.mesh.vertices.size(), run.h, run.points, run.bc.curves.size(),
              static_cast<long long>(run.bc.curves.fan_voxels), static_cast<long long>(m.curve),
              static_cast<long long>(run.bc.canal.cap_vertices), static_cast<long long>(m.measured),
              static_cast<long long>(m.propagated), static_cast<long long>(m.unreached), m.jet_radius, run.seconds);
  return run;
}

// Runs that serve several tests, computed once per process.
const PipelineRun& cached(const std::string& key, const std::function<TriangleMesh()>& make, int resolution) {
  static std::map<std::string, std::unique_ptr<PipelineRun>> runs;
  std::unique_ptr<PipelineRun>& slot = runs[key];
  if (!slot) slot = std::make_unique<PipelineRun>(run_pipeline(make(), resolution, key));
  return *slot;
}

// The bench's tessellation for r 0.35 (make_torus(1, 0.35, 192, 80)), a smaller one otherwise.
const PipelineRun& torus_run(double r, int resolution) {
  const int major = r == 0.35 ? 192 : 160, minor = r == 0.35 ? 80 : 64;
  char key[64];
  std::snprintf(key, sizeof key, "torus r %.2f, %d x %d", r, major, minor);
  return cached(key, [=] { return make_torus(1.0, r, major, minor); }, resolution);
}

const PipelineRun& ellipsoid_run() {
  return cached("ellipsoid", [] { return make_ellipsoid(1.0, 0.75, 0.5, 5); }, 128);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}
double median(const std::vector<double>& v) { return percentile(v, 0.5); }
double p90(const std::vector<double>& v) { return percentile(v, 0.9); }
double worst(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(v.begin(), v.end());
}

bool valued(const VertexCurvature& k, size_t v) { return std::isfinite(k.k1[v]) && std::isfinite(k.k2[v]); }

int64_t unvalued(const PipelineRun& run) {
  int64_t n = 0;
  for (size_t v = 0; v < run.mesh.vertices.size(); ++v) n += valued(run.bc.mapped.curvature, v) ? 0 : 1;
  return n;
}

// max(|dk1 - k1| / scale1, |dk2 - k2| / scale2), infinite without a value.
double vertex_error(const VertexCurvature& k, size_t v, double k1, double k2, double scale1, double scale2) {
  if (!valued(k, v)) return kInf;
  return std::max(std::abs(k.k1[v] - k1) / scale1, std::abs(k.k2[v] - k2) / scale2);
}

double direction_error(Vec3 d, Vec3 truth) { return std::acos(std::min(1.0, std::abs(dot(d, truth)))); }

int64_t count_source(const MappedCurvature& m, CurvatureSource s) {
  return static_cast<int64_t>(std::count(m.source.begin(), m.source.end(), s));
}

// ---------------------------------------------------------------------------------------------
// 1. Tori R 1: the medial locus is the core circle, every vertex is on a canal surface.
// ---------------------------------------------------------------------------------------------

struct TorusErrors {
  std::vector<double> err, angle;
  int64_t none = 0, not_curve = 0, inner = 0, inner_not_saddle = 0;
};

TorusErrors torus_errors(const PipelineRun& run, double R, double r) {
  const VertexCurvature& k = run.bc.mapped.curvature;
  TorusErrors e;
  for (size_t v = 0; v < run.mesh.vertices.size(); ++v) {
    const SurfaceCurvature t = torus_curvature(R, r, run.mesh.vertices[v]);
    e.none += valued(k, v) ? 0 : 1;
    e.not_curve += run.bc.mapped.source[v] == CurvatureSource::Curve ? 0 : 1;
    e.err.push_back(vertex_error(k, v, t.k1, t.k2, 1.0 / r, 1.0 / r));
    // The inner half, cos phi < 0: a saddle. The parallel curvature there is
    // cos(phi) / (R + r cos phi) < 0; vertices with it within 0.05 / r of 0 are left out.
    if (t.k2 < -0.05 / r) {
      ++e.inner;
      e.inner_not_saddle += valued(k, v) && k.k2[v] < 0.0 && k.k1[v] > 0.0 ? 0 : 1;
    }
    // d1 where k1 - k2 is large (at least half of 1/r: every vertex but the outer band).
    if (t.k1 - t.k2 > 0.5 / r && valued(k, v)) e.angle.push_back(direction_error(k.d1[v], t.d1));
  }
  return e;
}

void print_torus(double r, const TorusErrors& e) {
  std::printf("[torus r %.2f] error x r: median %.5f p90 %.5f max %.5f; d1 median %.5f p90 %.5f rad; %lld not "
              "Curve, %lld none; inner %lld, %lld not a saddle\n",
              r, median(e.err), p90(e.err), worst(e.err), median(e.angle), p90(e.angle),
              static_cast<long long>(e.not_curve), static_cast<long long>(e.none), static_cast<long long>(e.inner),
              static_cast<long long>(e.inner_not_saddle));
}

// Measured, make_torus(1, 0.35, 192, 80) (V 15360; the bench's) at 128 (h 0.0211, 648 curve
// points, no sheet point): every vertex from the curve; error x r median 0.00107 p90 0.00387
// max 0.00549 (bench: 0.10 % / 0.35 %); d1 median 2e-5 p90 5e-5 rad; all 7104 inner vertices
// (k2 < -0.05 / r) saddles. The worst tenth is the inner equator: the canal fit's quadratic
// axis model over its reach W = max(8 h, r / 2) underestimates the circle's curvature by about
// (W / R)^2, which k_across = -kappa cos(phi) / (1 - r kappa cos(phi)) amplifies there
// (tests/unit/test_canal_curvature.cpp: 0.44 % on exact samples at r 0.35).
// Bounds about 1.4x; d1 at 1e-3 rad (20x: it is a sanity bound, the measured is tiny).
TEST(BoundaryCurvature, TorusAgainstClosedForm) {
  const double r = 0.35;
  const PipelineRun& run = torus_run(r, 128);
  const TorusErrors e = torus_errors(run, 1.0, r);
  print_torus(r, e);
  EXPECT_EQ(e.none, 0);
  EXPECT_EQ(e.not_curve, 0);
  EXPECT_EQ(e.inner_not_saddle, 0);
  EXPECT_GT(e.inner, 7000);
  EXPECT_LT(median(e.err), 0.0015);  // 0.00107
  EXPECT_LT(p90(e.err), 0.0055);     // 0.00387
  EXPECT_LT(worst(e.err), 0.008);    // 0.00549
  EXPECT_LT(p90(e.angle), 1e-3);     // 5e-5 rad
}

// Measured at 96, make_torus(1, r, 160, 64) (V 10240), every vertex from the curve, all inner
// vertices saddles:
//   r 0.25 (h 0.0260, 552 curve points): error x r median 0.00130 p90 0.00290 max 0.00431,
//     d1 median 3e-5 p90 1.1e-4 rad;
//   r 0.45 (h 0.0302, 472 curve points): median 0.00232 p90 0.01317 max 0.01797, d1 p90
//     1.4e-4 rad. The inner equator again (R - r = 0.55, k2 = -1.82): 1.4 % there against
//     0.13-0.25 % elsewhere.
TEST(BoundaryCurvature, ThinAndThickToriAgainstClosedForm) {
  const struct {
    double r, median, p90;
  } cases[] = {{0.25, 0.002, 0.0045}, {0.45, 0.0035, 0.02}};
  for (const auto& [r, median_bound, p90_bound] : cases) {
    const PipelineRun& run = torus_run(r, 96);
    const TorusErrors e = torus_errors(run, 1.0, r);
    print_torus(r, e);
    EXPECT_EQ(e.none, 0) << r;
    EXPECT_EQ(e.not_curve, 0) << r;
    EXPECT_EQ(e.inner_not_saddle, 0) << r;
    EXPECT_LT(median(e.err), median_bound) << r;
    EXPECT_LT(p90(e.err), p90_bound) << r;
    EXPECT_LT(p90(e.angle), 1e-3) << r;
  }
}

// ---------------------------------------------------------------------------------------------
// 2. The torus' curve points against its closed-form axis: the circle rho = R in z = 0,
//    cross-section radius r, tangent along the circle (orthogonal to the radial direction
//    and to z).
// ---------------------------------------------------------------------------------------------

// Measured on make_torus(1, 0.35, 192, 80) at 128 (h 0.0211): 648 points (2.2 per voxel of
// axis length); distance to the axis median 0.0048 h, max 0.0065 h; |r - 0.35| / 0.35 median
// 0.00084, max 0.00089 (the facets' sag, 1 - cos(pi / 80) = 0.00077, is about that); |t . radial|
// max 0.0065, |t . z| max 0.005; the largest gap between consecutive points around the circle
// 0.030 rad = 1.41 h. Bounds about 1.5x.
TEST(MedialCurvePoints, TorusPointsLieOnTheAxis) {
  const double R = 1.0, r = 0.35;
  const PipelineRun& run = torus_run(r, 128);
  const MedialCurvePoints& c = run.bc.curves;
  ASSERT_GT(c.size(), 0u);
  std::vector<double> off_axis, radius_error, tangent_radial, tangent_z;
  for (size_t n = 0; n < c.size(); ++n) {
    const Vec3 x = c.position[n];
    const double rho = std::hypot(x.x, x.y);
    off_axis.push_back(std::hypot(rho - R, x.z) / run.h);
    radius_error.push_back(std::abs(c.radius[n] - r) / r);
    const Vec3 radial{x.x / rho, x.y / rho, 0.0};
    tangent_radial.push_back(std::abs(dot(c.tangent[n], radial)));
    tangent_z.push_back(std::abs(c.tangent[n].z));
  }
  // Coverage: the points go round the circle without a gap wider than a few voxels.
  std::vector<double> angles;
  for (const Vec3& x : c.position) angles.push_back(std::atan2(x.y, x.x));
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2 * 3.14159265358979323846 - angles.back();
  for (size_t i = 1; i < angles.size(); ++i) gap = std::max(gap, angles[i] - angles[i - 1]);
  std::printf("[torus curve points] %zu points, h %.4f: distance to the axis / h median %.4f max %.4f; |r - r0| / r0 "
              "median %.5f max %.5f; |t . radial| max %.2g, |t . z| max %.2g; largest angular gap %.4f rad "
              "(%.2f h)\n",
              c.size(), run.h, median(off_axis), worst(off_axis), median(radius_error), worst(radius_error),
              worst(tangent_radial), worst(tangent_z), gap, gap * R / run.h);
  EXPECT_GT(c.size(), static_cast<size_t>(2 * 3.14159265358979323846 * R / run.h));  // at least one per voxel
  EXPECT_LT(worst(off_axis), 0.01);         // 0.0065 (in h)
  EXPECT_LT(worst(radius_error), 0.0015);   // 0.00089
  EXPECT_LT(worst(tangent_radial), 0.01);   // 0.0065
  EXPECT_LT(worst(tangent_z), 0.0075);      // 0.005
  EXPECT_LT(gap * R, 2.1 * run.h);          // 1.41 h
}

// ---------------------------------------------------------------------------------------------
// 3. Capsule r 0.5, half length 1: a straight axis with hemispherical end balls.
// ---------------------------------------------------------------------------------------------

// Measured, make_capsule(0.5, 1, 96, 48, 24) (V 9122) at 128 (h 0.0234; 322 curve points):
// every vertex from the curve (4418 of them on the end balls' caps);
//   side, |z| < 1 - 8 h (3744 vertices, all Tube): |k1 r - 1| median 0.00053 p90 0.00053 (the
//     curve points' r is 0.49973), |k2 r| p90 4.5e-6; mean k1 r 1.00053;
//   side, 1 - 8 h <= |z| < 1 - 2 h (576): error x r median 0.0195 p90 0.0581 max 0.0855: the
//     last curve points, in the voxels across the seams, are off (r 0.4972-0.4979 against
//     0.4997, tangent 9 degrees from the axis, 0.0016 off it) and bend the fitted axis within
//     the fit's reach of the ends;
//   caps, |z| > 1 + 2 h (4226): all Cap, |k r - 1| 0.00287 everywhere (1 / r at the fit's end).
// Bounds about 1.5x (the middle's k2 at 0.003, still a twentieth of what the ends have).
TEST(BoundaryCurvature, CapsuleSideAndCaps) {
  const double r = 0.5, half = 1.0;
  const PipelineRun run = run_pipeline(make_capsule(r, half, 96, 48, 24), 128, "capsule");
  const VertexCurvature& k = run.bc.mapped.curvature;
  const double seam = 2 * run.h, window = 8 * run.h;
  std::vector<double> mid_k1, mid_k2, end_k2, cap_err;
  double mid_k1_sum = 0;
  int64_t mid = 0, mid_tube = 0, cap = 0, cap_part = 0;
  for (size_t v = 0; v < run.mesh.vertices.size(); ++v) {
    const Vec3 p = run.mesh.vertices[v];
    const SurfaceCurvature t = capsule_curvature(r, half, p);
    const double z = std::abs(p.z);
    if (z < half - window) {
      ++mid;
      mid_tube += run.bc.canal.part[v] == CanalPart::Tube ? 1 : 0;
      mid_k1.push_back(valued(k, v) ? std::abs(k.k1[v] * r - 1) : kInf);
      mid_k2.push_back(valued(k, v) ? std::abs(k.k2[v] * r) : kInf);
      if (valued(k, v)) mid_k1_sum += k.k1[v] * r;
    } else if (z < half - seam) {
      end_k2.push_back(vertex_error(k, v, t.k1, t.k2, 1 / r, 1 / r));
    } else if (z > half + seam) {
      ++cap;
      cap_part += run.bc.canal.part[v] == CanalPart::Cap ? 1 : 0;
      cap_err.push_back(vertex_error(k, v, t.k1, t.k2, 1 / r, 1 / r));
    }
  }
  const double mid_k1_mean = mid_k1_sum / static_cast<double>(mid);
  std::printf("[capsule] side middle (%lld, %lld Tube): mean k1 r %.5f, |k1 r - 1| median %.5f p90 %.5f, |k2 r| "
              "median %.2g p90 %.2g; side ends (%zu): error x r median %.4f p90 %.4f max %.4f; caps (%lld, %lld "
              "Cap): error x r median %.5f p90 %.5f max %.5f; none %lld\n",
              static_cast<long long>(mid), static_cast<long long>(mid_tube), mid_k1_mean, median(mid_k1), p90(mid_k1),
              median(mid_k2), p90(mid_k2), end_k2.size(), median(end_k2), p90(end_k2), worst(end_k2),
              static_cast<long long>(cap), static_cast<long long>(cap_part), median(cap_err), p90(cap_err),
              worst(cap_err), static_cast<long long>(unvalued(run)));
  EXPECT_EQ(unvalued(run), 0);
  EXPECT_EQ(count_source(run.bc.mapped, CurvatureSource::Curve), static_cast<int64_t>(run.mesh.vertices.size()));
  EXPECT_EQ(mid_tube, mid);
  EXPECT_NEAR(mid_k1_mean, 1.0, 0.01);  // 1.00053
  EXPECT_LT(p90(mid_k1), 0.01);         // 0.00053
  EXPECT_LT(worst(mid_k1), 0.01);
  EXPECT_LT(p90(mid_k2), 0.003);        // 4.5e-6
  EXPECT_LT(p90(end_k2), 0.085);        // 0.0581
  EXPECT_LT(worst(end_k2), 0.13);       // 0.0855
  EXPECT_GT(cap_part, cap * 95 / 100);  // all
  EXPECT_LT(p90(cap_err), 0.0043);      // 0.00287
}

// ---------------------------------------------------------------------------------------------
// 4. Pipe elbow r 0.3, bend radius 1, straights 1.5: a curved and straight axis, caps.
// ---------------------------------------------------------------------------------------------

// Measured, make_pipe_elbow(0.3, 1, 1.5, 48, 36, 48, 12) (V 6866) at 128 (h 0.0242; 389 curve
// points): every vertex from the curve (1058 on caps). Error x r, vertices 2 h or more from
// the seams: bend (2142) median 0.00221 p90 0.00519; straights (3168) median 0.00213 p90
// 0.00795; caps (962) 0.00586; bend d1 median 2e-5 rad. Bounds about 1.5x.
TEST(BoundaryCurvature, PipeElbowAgainstClosedForm) {
  const double r = 0.3, Rb = 1.0, L = 1.5;
  const PipelineRun run = run_pipeline(make_pipe_elbow(r, Rb, L, 48, 36, 48, 12), 128, "pipe elbow");
  const VertexCurvature& k = run.bc.mapped.curvature;
  std::vector<double> bend, straight, caps, bend_angle;
  const double band = 2 * run.h;  // away from the seams
  for (size_t v = 0; v < run.mesh.vertices.size(); ++v) {
    const Vec3 p = run.mesh.vertices[v];
    const SurfaceCurvature t = pipe_elbow_curvature(r, Rb, L, p);
    const double e = vertex_error(k, v, t.k1, t.k2, 1 / r, 1 / r);
    if (p.x < -L - band || p.y > Rb + L + band) {
      caps.push_back(e);
    } else if ((p.x < -band && p.x > -L + band) || (p.y > Rb + band && p.y < Rb + L - band)) {
      straight.push_back(e);
    } else if (p.x > band && p.y < Rb - band) {
      bend.push_back(e);
      if (t.k1 - t.k2 > 0.5 / r && valued(k, v)) bend_angle.push_back(direction_error(k.d1[v], t.d1));
    }
  }
  std::printf("[pipe elbow] error x r: bend (%zu) median %.5f p90 %.5f; straights (%zu) median %.5f p90 %.5f; caps "
              "(%zu) median %.5f p90 %.5f; bend d1 median %.5f rad; none %lld, not Curve %lld\n",
              bend.size(), median(bend), p90(bend), straight.size(), median(straight), p90(straight), caps.size(),
              median(caps), p90(caps), median(bend_angle), static_cast<long long>(unvalued(run)),
              static_cast<long long>(run.mesh.vertices.size()) - count_source(run.bc.mapped, CurvatureSource::Curve));
  EXPECT_EQ(unvalued(run), 0);
  EXPECT_EQ(count_source(run.bc.mapped, CurvatureSource::Curve), static_cast<int64_t>(run.mesh.vertices.size()));
  EXPECT_LT(median(bend), 0.0033);      // 0.00221
  EXPECT_LT(p90(bend), 0.0078);         // 0.00519
  EXPECT_LT(median(straight), 0.0032);  // 0.00213
  EXPECT_LT(p90(straight), 0.012);      // 0.00795
  EXPECT_LT(p90(caps), 0.009);          // 0.00586
  EXPECT_LT(median(bend_angle), 1e-3);  // 2e-5 rad
}

// ---------------------------------------------------------------------------------------------
// 5. Ellipsoid 1 x 0.75 x 0.5: one sheet, no tube.
// ---------------------------------------------------------------------------------------------

// Measured, make_ellipsoid(1, 0.75, 0.5, 5) (V 10242) at 128 (h 0.0156, 8008 points): all
// measured by the spoke jet; relative error median 0.00299 p90 0.00722 max 0.0422 (bench:
// 0.30 % / 0.72 %); d1 median 0.0011 p90 0.0038 rad. Bounds as asked for this case (1 %, 4 %),
// looser than 1.5x: the estimator is still being tuned.
TEST(BoundaryCurvature, EllipsoidAgainstClosedForm) {
  const double a = 1.0, b = 0.75, c = 0.5;
  const PipelineRun& run = ellipsoid_run();
  const VertexCurvature& k = run.bc.mapped.curvature;
  std::vector<double> err, angle;
  for (size_t v = 0; v < run.mesh.vertices.size(); ++v) {
    const EllipsoidCurvature t = ellipsoid_principal_curvatures(a, b, c, run.mesh.vertices[v]);
    err.push_back(vertex_error(k, v, t.k1, t.k2, std::abs(t.k1), std::abs(t.k2)));
    if (t.k1 - t.k2 > 0.1 * t.k1 && valued(k, v)) angle.push_back(direction_error(k.d1[v], t.d1));
  }
  std::printf("[ellipsoid] relative error: median %.5f p90 %.5f max %.4f; d1 median %.4f p90 %.4f rad; none %lld\n",
              median(err), p90(err), worst(err), median(angle), p90(angle), static_cast<long long>(unvalued(run)));
  EXPECT_EQ(unvalued(run), 0);
  EXPECT_EQ(count_source(run.bc.mapped, CurvatureSource::Measured), static_cast<int64_t>(run.mesh.vertices.size()));
  EXPECT_LT(median(err), 0.01);  // 0.00299
  EXPECT_LT(p90(err), 0.04);     // 0.00722
  EXPECT_LT(p90(angle), 0.01);   // 0.0038 rad
}

// ---------------------------------------------------------------------------------------------
// 6. Blob A 0.12: saddles, concave dents, convex bumps; sheets only.
// ---------------------------------------------------------------------------------------------

// Measured, make_blob(0.12, 5) (V 10242) at 128 (h 0.0144, 22978 points): 9754 measured,
// 488 propagated; error x R median 0.00796 p90 0.02685 max 0.465 (bench: 0.69 % / 2.10 %; so
// did this test, with every vertex measured, before the map_curvature_to_mesh.cpp change of
// 2026-12-17 09:42);
// of the 2288 true saddles (k1 > 0 > k2) 2278 have k1 > 0 > k2 (99.6 %), and all 1852 with
// both |k| > 0.1. Bounds as asked (2 %, 6 %) for the errors; saddles at 97 %.
TEST(BoundaryCurvature, BlobAgainstClosedForm) {
  const double A = 0.12;
  const PipelineRun run = run_pipeline(make_blob(A, 5), 128, "blob");
  const VertexCurvature& k = run.bc.mapped.curvature;
  std::vector<double> err;
  int64_t saddles = 0, saddles_found = 0, clear_saddles = 0, clear_found = 0;
  for (size_t v = 0; v < run.mesh.vertices.size(); ++v) {
    const SurfaceCurvature t = blob_curvature(A, run.mesh.vertices[v]);
    err.push_back(vertex_error(k, v, t.k1, t.k2, 1 / kBlobReferenceRadius, 1 / kBlobReferenceRadius));
    if (t.k1 > 0 && t.k2 < 0) {
      const bool found = valued(k, v) && k.k1[v] > 0 && k.k2[v] < 0;
      ++saddles, saddles_found += found ? 1 : 0;
      // Clearly a saddle: both curvatures at least 0.1 / R from 0.
      if (t.k1 > 0.1 && t.k2 < -0.1) ++clear_saddles, clear_found += found ? 1 : 0;
    }
  }
  std::printf("[blob] error x R: median %.5f p90 %.5f max %.4f; saddles %lld, %lld found by sign (%.1f %%); clear "
              "saddles %lld, %lld found; none %lld\n",
              median(err), p90(err), worst(err), static_cast<long long>(saddles), static_cast<long long>(saddles_found),
              100.0 * static_cast<double>(saddles_found) / static_cast<double>(saddles),
              static_cast<long long>(clear_saddles), static_cast<long long>(clear_found),
              static_cast<long long>(unvalued(run)));
  EXPECT_EQ(unvalued(run), 0);
  EXPECT_LT(median(err), 0.02);  // 0.00796
  EXPECT_LT(p90(err), 0.06);     // 0.02685
  EXPECT_GT(saddles_found, saddles * 97 / 100);
  EXPECT_EQ(clear_found, clear_saddles);
}

// ---------------------------------------------------------------------------------------------
// 7. Determinism: bitwise the same with 1 and 2 threads.
// ---------------------------------------------------------------------------------------------

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_bitwise_equal(const PipelineRun& one, const PipelineRun& two, const char* name) {
  const VertexCurvature &a = one.bc.mapped.curvature, &b = two.bc.mapped.curvature;
  ASSERT_EQ(a.size(), b.size()) << name;
  int64_t differ = 0;
  for (size_t v = 0; v < a.size(); ++v) {
    differ += same_bits(a.k1[v], b.k1[v]) && same_bits(a.k2[v], b.k2[v]) && same_bits(a.d1[v], b.d1[v]) &&
                      same_bits(a.d2[v], b.d2[v]) && same_bits(a.normal[v], b.normal[v]) &&
                      one.bc.mapped.source[v] == two.bc.mapped.source[v]
                  ? 0
                  : 1;
  }
  EXPECT_EQ(differ, 0) << name;
  ASSERT_EQ(one.bc.curves.size(), two.bc.curves.size()) << name;
  int64_t curve_differ = 0;
  for (size_t n = 0; n < one.bc.curves.size(); ++n) {
    curve_differ += same_bits(one.bc.curves.position[n], two.bc.curves.position[n]) &&
                            same_bits(one.bc.curves.radius[n], two.bc.curves.radius[n]) &&
                            same_bits(one.bc.curves.tangent[n], two.bc.curves.tangent[n])
                        ? 0
                        : 1;
  }
  EXPECT_EQ(curve_differ, 0) << name;
  std::printf("[determinism %s] %zu vertices, %zu curve points: %lld vertices and %lld curve points differ\n", name,
              a.size(), one.bc.curves.size(), static_cast<long long>(differ), static_cast<long long>(curve_differ));
}

TEST(BoundaryCurvature, DeterministicAcrossThreadCounts) {
  struct Case {
    const char* name;
    std::function<TriangleMesh()> make;
  };
  const std::vector<Case> cases = {{"torus", [] { return make_torus(1.0, 0.35, 96, 40); }},
                                   {"blob", [] { return make_blob(0.12, 4); }}};
  for (const Case& cs : cases) {
    const TriangleMesh mesh = cs.make();
    PipelineRun one, two;
    {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
      one = run_pipeline(mesh, 64, std::string(cs.name) + ", 1 thread");
    }
    {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
      two = run_pipeline(mesh, 64, std::string(cs.name) + ", 2 threads");
    }
    expect_bitwise_equal(one, two, cs.name);
  }
}

// ---------------------------------------------------------------------------------------------
// 8. Shapes without tubes have no curve points.
// ---------------------------------------------------------------------------------------------

// Measured: the ellipsoid at 128, the box 2 x 1 x 0.6 and the square prism 2 x 0.8 x 0.8 at 96
// (make_box(.., 32)): no curve point and no fan voxel either: every flagged voxel there is
// within 2 voxels of a sheet's point, so the curve search never starts (for the prism's
// centre line, where its four edge sheets meet, see AngularGapRefusesSquarePrismAxis).
TEST(MedialCurvePoints, NoneWithoutTubes) {
  const PipelineRun& ellipsoid = ellipsoid_run();
  EXPECT_EQ(ellipsoid.bc.curves.size(), 0u);
  EXPECT_EQ(ellipsoid.bc.curves.fan_voxels, 0);
  EXPECT_EQ(ellipsoid.bc.canal.tube_vertices + ellipsoid.bc.canal.cap_vertices, 0);
  EXPECT_EQ(count_source(ellipsoid.bc.mapped, CurvatureSource::Curve), 0);

  // A box 2 x 1 x 0.6 (no two sides equal): its medial surface has a centre sheet and the
  // 45-degree edge sheets; nothing there is a tube. Also a square prism 2 x 0.8 x 0.8, whose
  // centre line is where four edge sheets meet: a square is not a circle.
  for (const Vec3 half : {Vec3{1.0, 0.5, 0.3}, Vec3{1.0, 0.4, 0.4}}) {
    char name[64];
    std::snprintf(name, sizeof name, "box %.1f x %.1f x %.1f", 2 * half.x, 2 * half.y, 2 * half.z);
    const PipelineRun box = run_pipeline(make_box(half, 32), 96, name);
    EXPECT_EQ(box.bc.curves.size(), 0u) << name;
    EXPECT_EQ(count_source(box.bc.mapped, CurvatureSource::Curve), 0) << name;
  }
}

// The angular gap test on its own: the square prism's centre line with the sheets withheld
// (SheetSummary{}: no point counts as a sheet's, so the search reaches the axis). The ring's
// feet there lie on the four faces, a circle fits them within 0.2-0.35 % of r (a = 0.4,
// h = 0.021: residual about h^2 / a^2), and only their grouping in four directions tells a
// square from a circle: the largest gap seen from the fitted centre is 1.46-1.51 rad (worked
// out by hand for centres up to h / 2 off the axis), above max_angular_gap 1.2.
// Measured at 96: 0 curve points (16492 fan voxels); with max_angular_gap 1.6, 232 points,
// all on the axis (the test can fail).
TEST(MedialCurvePoints, AngularGapRefusesSquarePrismAxis) {
  const TriangleMesh mesh = prepare_mesh(make_box(Vec3{1.0, 0.4, 0.4}, 32)).mesh;
  const DistanceQuery query(mesh);
  MedialPointsOptions o;
  o.resolution = 96;
  o.min_object_angle = kCurvatureMinObjectAngle;
  MedialPointsResult points = find_medial_points(query, o);
  segment_sheets(points.points);
  const SheetSummary no_sheets{};
  const MedialCurvePoints refused = find_medial_curve_points(query, points, no_sheets);
  MedialCurveOptions wide;
  wide.max_angular_gap = 1.6;
  const MedialCurvePoints accepted = find_medial_curve_points(query, points, no_sheets, wide);
  double off_axis = 0;
  for (const Vec3& x : accepted.position) off_axis = std::max(off_axis, std::hypot(x.y, x.z));
  std::printf("[square prism, no sheets] max_angular_gap 1.2: %zu curve points (%lld fan voxels); 1.6: %zu, within "
              "%.2g of the axis\n",
              refused.size(), static_cast<long long>(refused.fan_voxels), accepted.size(), off_axis);
  EXPECT_GT(refused.fan_voxels, 0);  // the search did reach the axis
  EXPECT_EQ(refused.size(), 0u);
  EXPECT_GT(accepted.size(), 100u);
  EXPECT_LT(off_axis, 0.1 * points.voxel_size);
}

}  // namespace
}  // namespace medial::test
