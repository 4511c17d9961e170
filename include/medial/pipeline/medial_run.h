// Stages 1-3 on a loaded mesh, as every front end runs them (the CLI's commands, the Python
// module, batch runs): resolve the options, check the memory estimate and that epsilon can
// be certified, find the certified medial points in the model frame, segment them into
// sheets, and map them back to model units (docs/medial-points.md, "Units and precision").
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "medial/distance/distance_query.h"
#include "medial/mesh/model_frame.h"
#include "medial/pipeline/load_mesh.h"
#include "medial/progress.h"
#include "medial/sample/medial_points.h"
#include "medial/sample/memory_estimate.h"
#include "medial/sheets/segment_sheets.h"

namespace medial {

namespace detail {
struct LazyQuery;
}

// The library's version, "MAJOR.MINOR.PATCH".
const char* version();

struct MedialRunOptions {
  MedialPointsOptions points;  // lengths (voxel_size, epsilon, min_radius) in model units
  SheetOptions sheets;
  // No medial point is an error (InvalidInputError saying why, with a suggested voxel size)
  // unless this is set; then the reason is a warning of the result.
  bool allow_empty = false;
  // Refuse (InvalidInputError) a run whose estimated peak memory exceeds this many bytes.
  // Unset: available_memory_bytes(); 0 or less: not checked.
  std::optional<int64_t> max_memory_bytes;
  // What the estimate is for; a command that takes the union of spheres passes its grid.
  MemoryCommand memory_command = MemoryCommand::Points;
  std::optional<double> union_voxel_size;  // model units
  std::optional<int32_t> union_resolution;  // voxels along the longest bounding-box side

  // Throws InvalidInputError naming the first field out of range.
  void validate() const;
};

struct MedialRun {
  std::shared_ptr<const LoadedMesh> loaded;
  ModelFrame frame;  // the coordinates stages 1-3 ran in; `result` is mapped back to model units
  // The DistanceQuery of the model-unit mesh, for the later stages (curvature, the union of
  // spheres): built on the first call, so that a run that only wants points never builds a
  // second BVH (0.9 s on 2 threads at 1.3 M triangles). Thread-safe.
  const DistanceQuery& query() const;
  double query_s() const;  // seconds query() took to build; 0 until it is called
  MedialPointsOptions options;  // as given, model units
  MedialPointsResult result;    // result.points segmented into sheets, model units
  SheetSummary sheets;
  double bvh_s = 0.0;
  double sheets_s = 0.0;
  int threads = 0;           // the parallelism the run had (TBB arena and global limit)
  MemoryEstimate memory;     // estimated before the BVH
  int64_t memory_limit = 0;  // bytes (0: unknown, not checked)
  std::vector<std::string> warnings;  // the empty result's explanation, with allow_empty

  std::shared_ptr<detail::LazyQuery> lazy_query_;  // set by run_medial
};

// Runs stages 1-3 (see the header comment) in the caller's TBB arena. `progress` is called
// on the calling thread between chunks of work; an exception it throws ends the run.
// Throws InvalidInputError for bad options, a run over the memory limit, an epsilon below
// what double precision can certify, or (unless allow_empty) no medial point.
MedialRun run_medial(std::shared_ptr<const LoadedMesh> loaded, const MedialRunOptions& options,
                     const ProgressCallback& progress = {});

// The JSON report of the run (docs/file-formats.md, "Run report"): medial_version, command, mesh, input,
// parameters, octree, points, sheets, memory, times_s (read .. sheets; bvh includes query()'s
// build when it has been called), queries. `mesh_path`
// and `command` label it.
std::string medial_report_json(const MedialRun& run, const MedialRunOptions& options, const std::string& mesh_path,
                               const std::string& command);

}  // namespace medial
