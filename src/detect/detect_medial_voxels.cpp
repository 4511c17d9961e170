// Coarse-to-fine detection of medial voxels by average outward flux (spec section 2).
//
// Paper symbols -> code: S = the sphere (c, rho) circumscribing a voxel, m =
// directions.size(), grad D(p_i) = g = (p - B(p)) / D(p) (inward, pointing away from the
// boundary), N_S(p_i) = the direction d_i itself. AOF- = -(1/m) sum g . N_S.
#include "medial/detect/detect_medial_voxels.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "medial/detect/sphere_directions.h"
#include "medial/distance/distance_query.h"
#include "medial/errors.h"

namespace medial {

namespace {
// Above this many candidate triangles a sphere queries the BVH instead of a brute force
// over its list.
constexpr size_t kMaxCandidates = 192;
// Voxels per progress report and per parallel batch.
constexpr size_t kBatch = 1 << 14;
}  // namespace

void DetectOptions::validate() const {
  if (start_level < 1 || start_level > 13) {
    throw InvalidInputError("detect.start_level must be in [1, 13], got " + std::to_string(start_level));
  }
  if (samples_per_sphere < 2 || samples_per_sphere > 4096 || samples_per_sphere % 2 != 0) {
    throw InvalidInputError("detect.samples_per_sphere must be even and in [2, 4096], got " +
                            std::to_string(samples_per_sphere));
  }
  if (!(coarse_flux_threshold >= 0.0 && coarse_flux_threshold < 0.5)) {
    throw InvalidInputError("detect.coarse_flux_threshold must be in [0, 0.5)");
  }
  if (!(final_flux_threshold >= 0.0 && final_flux_threshold < 0.5)) {
    throw InvalidInputError("detect.final_flux_threshold must be in [0, 0.5)");
  }
  if (!(coarse_sphere_scale >= 1.0 && coarse_sphere_scale <= 2.0)) {
    throw InvalidInputError("detect.coarse_sphere_scale must be in [1, 2]");
  }
}

double inward_flux(const DistanceQuery& query, const Vec3& c, double rho,
                   const std::vector<Vec3>& directions, const std::vector<int32_t>* candidates) {
  double sum = 0.0;
  int32_t hint = -1;
  for (const Vec3& d : directions) {
    const Vec3 p = c + rho * d;
    const ClosestPoint cp = candidates ? query.closest_point(p, *candidates) : query.closest_point(p, hint);
    hint = cp.triangle;
    // Spec 2.1: only face-region samples inside the solid carry flux. Edge and vertex
    // regions of a polyhedron add a positive divergence that is not medial.
    if (!cp.inside || cp.feature != Feature::Face || !(cp.distance > 0.0)) continue;
    const Vec3 g = (p - cp.point) / cp.distance;
    sum += dot(g, d);
  }
  return -sum / static_cast<double>(directions.size());
}

namespace {

enum class Verdict : uint8_t { Outside, Interior, Crossing, Flux };

struct Evaluation {
  Verdict verdict = Verdict::Outside;
  bool flagged = false;
  double flux = std::numeric_limits<double>::quiet_NaN();
};

Evaluation evaluate(const DistanceQuery& query, const VoxelGrid& grid, int32_t level,
                    const VoxelIndex& v, const DetectOptions& options,
                    const std::vector<Vec3>& directions, std::vector<int32_t>& candidates) {
  const bool finest = level == grid.finest_level;
  const Vec3 c = grid.center(level, v);
  const double rho = grid.circumradius(level);
  const double rho_test = finest ? rho : rho * options.coarse_sphere_scale;
  const ClosestPoint cc = query.closest_point(c);
  Evaluation e;
  if (finest) {
    // The paper's "final voxel resolution" counts finest voxels whose centre is inside.
    if (!cc.inside) return e;
  } else if (!cc.inside) {
    // The ball (c, rho) holds the voxel; if it misses the surface and c is outside,
    // the whole voxel is outside.
    if (cc.distance > rho) return e;
    e.verdict = Verdict::Crossing;
    e.flagged = true;
    return e;
  }
  if (cc.distance < rho_test) {
    // The sphere meets the boundary: the flux theory no longer holds, flag conservatively.
    e.verdict = Verdict::Crossing;
    e.flagged = true;
    return e;
  }
  // Spec 2.3: every point of the ball has its closest triangle within D(c) + 2 rho of c.
  const bool listed = query.triangles_within(c, cc.distance + 2.0 * rho_test, kMaxCandidates, candidates);
  e.flux = inward_flux(query, c, rho_test, directions, listed ? &candidates : nullptr);
  e.verdict = Verdict::Flux;
  e.flagged = e.flux > (finest ? options.final_flux_threshold : options.coarse_flux_threshold);
  if (!e.flagged && !finest) e.verdict = Verdict::Interior;
  return e;
}

}  // namespace

DetectResult detect_medial_voxels(const DistanceQuery& query, const VoxelGrid& grid,
                                  const DetectOptions& options, const ProgressCallback& progress) {
  options.validate();
  const std::vector<Vec3> directions = sphere_directions(options.samples_per_sphere);
  DetectResult result;
  result.grid = grid;

  const int32_t first_level = std::min(options.start_level, grid.finest_level);
  std::vector<VoxelIndex> current;
  {
    const int32_t n = 1 << first_level;
    current.reserve(static_cast<size_t>(n) * n * n);
    for (int32_t i = 0; i < n; ++i)
      for (int32_t j = 0; j < n; ++j)
        for (int32_t k = 0; k < n; ++k) current.push_back({i, j, k});
  }

  for (int32_t level = first_level; level <= grid.finest_level; ++level) {
    const bool finest = level == grid.finest_level;
    std::vector<Evaluation> eval(current.size());
    const std::string stage = "detect level " + std::to_string(level) + "/" + std::to_string(grid.finest_level);
    for (size_t begin = 0; begin < current.size(); begin += kBatch) {
      const size_t end = std::min(current.size(), begin + kBatch);
      tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 16), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<int32_t> candidates;
        for (size_t n = r.begin(); n != r.end(); ++n) {
          eval[n] = evaluate(query, grid, level, current[n], options, directions, candidates);
        }
      });
      if (progress) progress(stage, static_cast<int64_t>(end), static_cast<int64_t>(current.size()));
    }

    DetectLevelStats stats;
    stats.level = level;
    stats.examined = static_cast<int64_t>(current.size());
    const int64_t finest_per_voxel = int64_t{1} << (3 * (grid.finest_level - level));
    std::vector<VoxelIndex> next;
    for (size_t n = 0; n < current.size(); ++n) {
      const Evaluation& e = eval[n];
      switch (e.verdict) {
        case Verdict::Outside:
          ++stats.outside;
          break;
        case Verdict::Interior:
          result.interior_voxels += finest_per_voxel;
          ++stats.flux_tested;
          break;
        case Verdict::Crossing:
          ++stats.crossing;
          break;
        case Verdict::Flux:
          ++stats.flux_tested;
          break;
      }
      if (finest && e.verdict != Verdict::Outside) ++result.interior_voxels;
      if (!e.flagged) continue;
      ++stats.flagged;
      if (finest) {
        result.flagged.push_back(current[n]);
        result.flagged_flux.push_back(e.flux);
      } else {
        const VoxelIndex& v = current[n];
        for (int32_t child = 0; child < 8; ++child) {
          next.push_back({2 * v[0] + (child >> 2), 2 * v[1] + ((child >> 1) & 1), 2 * v[2] + (child & 1)});
        }
      }
    }
    result.levels.push_back(stats);
    if (finest) break;
    std::sort(next.begin(), next.end());
    current = std::move(next);
  }
  return result;
}

}  // namespace medial
