#include "medial/curvature/boundary_curvature.h"

#include <chrono>

namespace medial {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void BoundaryCurvatureOptions::validate() const {
  medial.validate();
  curves.validate();
  canal.validate();
  map.validate();
}

BoundaryCurvature boundary_curvature(const DistanceQuery& query, const MedialPointsResult& points,
                                     const SheetSummary& sheets, const BoundaryCurvatureOptions& options) {
  options.validate();
  const TriangleMesh& mesh = query.mesh();
  BoundaryCurvature out;
  auto t0 = std::chrono::steady_clock::now();
  const double edge = median_edge_length(mesh);
  out.medial = options.per_point || options.map.estimator == CurvatureMapEstimator::SideAverage
                   ? medial_curvature(points.points, sheets, points.voxel_size, options.medial, edge)
                   : medial_spokes(points.points, points.voxel_size, options.medial, edge);
  out.medial_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  out.curves = find_medial_curve_points(query, points, sheets, options.curves);
  out.canal = canal_curvature(mesh, out.curves, points.voxel_size, options.canal);
  out.curves_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  out.mapped = map_curvature_to_mesh(mesh, out.medial, options.map, &out.canal);
  out.map_s = seconds_since(t0);
  return out;
}

}  // namespace medial
