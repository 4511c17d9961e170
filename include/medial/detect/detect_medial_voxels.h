// Stage 1: finest voxels that the medial surface may pass through (spec section 2).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "medial/detect/voxel_grid.h"

namespace medial {

class DistanceQuery;

// Called from the calling thread between batches: (stage, done, total).
using ProgressCallback = std::function<void(const std::string& stage, int64_t done, int64_t total)>;

struct DetectOptions {
  // First octree level tested: 2^start_level voxels per side. Range [1, finest level].
  int32_t start_level = 4;
  // m, samples per sphere for the average outward flux. Even, range [2, 4096].
  int32_t samples_per_sphere = 128;
  // Coarse levels: subdivide a voxel whose sphere lies inside the solid when its
  // inward flux AOF- exceeds this. Permissive: a false positive only costs time.
  double coarse_flux_threshold = 0.01;
  // Finest level: hand a voxel to RETRACT when AOF- exceeds this.
  // 0.03 ~ (1/2) sin(0.3) * 0.2: a sheet of object angle 0.3 within 0.9 rho of the
  // centre. 0 is the "safe" mode: every interior finest voxel goes to RETRACT.
  double final_flux_threshold = 0.03;
  // Coarse levels evaluate the flux on a sphere this many times the voxel's
  // circumsphere, so that a sheet clipping a voxel's corner still carries flux
  // ((1 - d^2/rho^2) >= 0.55 at 1.5). Nested spheres keep spec 2.3's candidate
  // containment. Range [1, 2].
  double coarse_sphere_scale = 1.5;

  // Throws InvalidInputError naming the first field out of range.
  void validate() const;
};

// Counts for one octree level.
struct DetectLevelStats {
  int32_t level = 0;
  int64_t examined = 0;         // voxels whose centre was evaluated
  int64_t outside = 0;          // dropped: the voxel lies outside the solid
  int64_t crossing = 0;         // flagged conservatively: the sphere meets the boundary
  int64_t flux_tested = 0;      // spheres inside the solid whose flux was computed
  int64_t flagged = 0;          // subdivided (coarse) or handed to RETRACT (finest)
};

struct DetectResult {
  VoxelGrid grid;
  std::vector<VoxelIndex> flagged;       // finest-level voxels for RETRACT, sorted (i, j, k)
  std::vector<double> flagged_flux;      // AOF- of each flagged voxel; NaN when crossing
  std::vector<DetectLevelStats> levels;  // start_level .. finest_level
  int64_t interior_voxels = 0;           // finest voxels whose centre is inside the solid
};

// Coarse-to-fine octree over `grid`. Parallel over voxels (TBB); the result does not
// depend on the thread count. Precondition: grid.finest_level >= options.start_level.
DetectResult detect_medial_voxels(const DistanceQuery& query, const VoxelGrid& grid,
                                  const DetectOptions& options,
                                  const ProgressCallback& progress = {});

// AOF- = -(1/m) sum_i g(p_i) . N_S(p_i) over the sphere (c, rho), where samples whose
// closest feature is an edge or vertex, or that are outside the solid, count as zero
// (spec 2.1). >= 0; about (1/2) sin(theta) for a sheet through the centre.
double inward_flux(const DistanceQuery& query, const Vec3& c, double rho,
                   const std::vector<Vec3>& directions,
                   const std::vector<int32_t>* candidates = nullptr);

}  // namespace medial
