#include "analytic/curvature_fixture.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

#include "medial/distance/distance_query.h"

namespace medial::test {

CurvatureRun run_curvature(const TriangleMesh& mesh, int resolution, const MedialCurvatureOptions& options,
                           std::optional<double> median_edge) {
  const auto start = std::chrono::steady_clock::now();
  CurvatureRun run;
  const DistanceQuery query(mesh);
  MedialPointsOptions points_options;
  points_options.resolution = resolution;
  MedialPointsResult result = find_medial_points(query, points_options);
  run.h = result.voxel_size;
  run.points = std::move(result.points);
  run.sheets = segment_sheets(run.points);
  run.curvature = medial_curvature(run.points, run.sheets, run.h, options,
                                   median_edge ? *median_edge : median_edge_length(mesh));
  std::printf("[run] %zu triangles, resolution %d: %zu points in %.1f s\n", mesh.triangles.size(), resolution,
              run.points.size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return run;
}

Stats stats(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.stddev = std::sqrt(ss / static_cast<double>(v.size()));
  std::sort(v.begin(), v.end());
  s.p90 = v[std::min(v.size() - 1, static_cast<size_t>(0.9 * static_cast<double>(v.size())))];
  return s;
}

}  // namespace medial::test
