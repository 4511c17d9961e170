// The medial curvature pipeline on a test mesh, and the statistics the curvature tests print.
#pragma once

#include <optional>
#include <vector>

#include "medial/curvature/medial_curvature.h"
#include "medial/mesh/triangle_mesh.h"
#include "medial/sample/medial_points.h"
#include "medial/sheets/segment_sheets.h"

namespace medial::test {

struct CurvatureRun {
  MedialPoints points;
  SheetSummary sheets;
  MedialCurvature curvature;
  double h = 0;
};

// Points at `resolution`, sheets, and medial_curvature with `options`. sigma's edge term uses
// `median_edge` (default: the mesh's median edge length; 0 leaves sigma = h alone, the
// paper's "fixed spatial resolution"). Prints the point count and time.
CurvatureRun run_curvature(const TriangleMesh& mesh, int resolution, const MedialCurvatureOptions& options = {},
                           std::optional<double> median_edge = std::nullopt);

struct Stats {
  double mean = 0, stddev = 0, p90 = 0;  // population standard deviation
  size_t n = 0;
};
Stats stats(std::vector<double> values);

}  // namespace medial::test
