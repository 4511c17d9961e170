// Internal: the lattice sampler (Sampler::LatticeRays), which examines the finest voxels
// of each block that detect_medial_blocks() flagged and finds their medial points.
#pragma once

#include <tbb/enumerable_thread_specific.h>

#include "medial/distance/distance_query.h"
#include "medial/sample/medial_points.h"
#include "medial_candidate.h"

namespace medial::detail {

// Reads result.detect.blocks (from detect_medial_blocks) and fills result.points, the
// finest level's entry of result.detect.levels, result.detect.finest (with crossing,
// corner_test, centre_feet), result.detect.interior_voxels' finest part,
// result.low_spread_voxels and result.voxels_without_point. Counts go to `counts`.
void sample_lattice_blocks(const DistanceQuery& query, const MedialPointsOptions& options,
                           const Tolerances& tolerances, const ProgressCallback& progress,
                           MedialPointsResult& result, tbb::enumerable_thread_specific<SampleCounts>& counts);

}  // namespace medial::detail
