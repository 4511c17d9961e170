// Coarse-to-fine detection of medial voxels by average outward flux (spec section 2).
//
// Paper symbols -> code: S = the sphere (c, rho) circumscribing a voxel, m =
// directions.size(), grad D(p_i) = g = (p - B(p)) / D(p) (inward, pointing away from the
// boundary), N_S(p_i) = the direction d_i itself. AOF- = -(1/m) sum g . N_S.
#include "medial/detect/detect_medial_voxels.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "medial/detect/sphere_directions.h"
#include "medial/distance/distance_query.h"
#include "detail/candidate_cap.h"
#include "detail/lattice_feet.h"
#include "medial/errors.h"

namespace medial {

namespace {
using detail::kMaxCandidates;
// Voxels per progress report and per parallel batch.
constexpr size_t kBatch = 1 << 14;
}  // namespace

void DetectOptions::validate() const {
  // 2^(3 k) voxels are examined at the start level: 8 keeps that at 16 M.
  if (start_level < 1 || start_level > 8) {
    throw InvalidInputError("detect.start_level must be in [1, 8], got " + std::to_string(start_level));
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
  if (!(corner_spread_rel_angle >= 0.0 && corner_spread_rel_angle <= 1.0)) {
    throw InvalidInputError("detect.corner_spread_rel_angle must be in [0, 1]");
  }
  if (coarse_spread_levels < 0 || coarse_spread_levels > 8) {
    throw InvalidInputError("detect.coarse_spread_levels must be in [0, 8]");
  }
  if (!(coarse_sphere_scale >= 1.0 && coarse_sphere_scale <= 2.0)) {
    throw InvalidInputError("detect.coarse_sphere_scale must be in [1, 2]");
  }
}

double inward_flux(const std::vector<Vec3>& directions, const std::vector<Vec3>& samples,
                   const std::vector<ClosestPoint>& feet) {
  double sum = 0.0;
  for (size_t i = 0; i < directions.size(); ++i) {
    const ClosestPoint& cp = feet[i];
    // Spec 2.1: only face-region samples inside the solid carry flux. Edge and vertex
    // regions of a polyhedron add a positive divergence that is not medial.
    if (!cp.inside || cp.feature != Feature::Face || !(cp.distance > 0.0)) continue;
    const Vec3 g = (samples[i] - cp.point) / cp.distance;
    sum += dot(g, directions[i]);
  }
  return -sum / static_cast<double>(directions.size());
}

double inward_flux(const DistanceQuery& query, const Vec3& c, double rho, const std::vector<Vec3>& directions,
                   const CandidateSet* candidates) {
  std::vector<Vec3> samples(directions.size());
  std::vector<ClosestPoint> feet(directions.size());
  int32_t hint = -1;
  for (size_t i = 0; i < directions.size(); ++i) {
    samples[i] = c + rho * directions[i];
    feet[i] = candidates ? query.closest_point(samples[i], *candidates) : query.closest_point(samples[i], hint);
    hint = feet[i].triangle;
  }
  return inward_flux(directions, samples, feet);
}

double flux_object_angle(double flux_threshold) { return std::asin(std::min(1.0, 2.0 * flux_threshold)); }

bool normals_within_cone(const std::vector<Vec3>& face_normals, const std::vector<int32_t>& triangles,
                         double max_angle) {
  if (triangles.empty() || !(max_angle > 0.0)) return false;
  Vec3 axis;
  for (const int32_t t : triangles) axis += face_normals[static_cast<size_t>(t)];
  const double len = norm(axis);
  if (!(len > 0.0)) return false;
  axis = axis / len;
  // A hair stricter than cos(max_angle) so that rounding never admits a wider cone.
  const double min_cos = std::cos(max_angle) + 1e-12;
  for (const int32_t t : triangles) {
    if (dot(face_normals[static_cast<size_t>(t)], axis) < min_cos) return false;
  }
  return true;
}

namespace {

enum class Verdict : uint8_t {
  Outside,    // dropped: no part of the voxel is inside
  Interior,   // the whole voxel is inside and needs no subdivision: counted, dropped
  Crossing,   // the sphere meets the boundary: flagged conservatively
  Flux,       // flux computed; flagged when above the threshold
  Pruned,     // provably no salient point; still subdivided when crossing, to count
  CountOnly,  // under a pruned voxel: only counted
  LowSpread,  // the corner gradients agree: no salient sheet expected, counted, dropped
};

// A voxel to examine and whether it still searches for medial points.
struct Task {
  VoxelIndex voxel;
  bool search = true;
  bool operator<(const Task& o) const { return voxel < o.voxel; }
};

struct Evaluation {
  Verdict verdict = Verdict::Outside;
  bool subdivide = false;  // coarse: examine the 8 children; finest: hand to RETRACT
  bool search = true;      // the children still search (false: count only)
  bool interior_centre = false;  // finest level: the centre is inside
  ClosestPoint centre;           // B(c)
  double flux = std::numeric_limits<double>::quiet_NaN();  // NaN when not computed
  bool corner_test = false;      // finest level: the corner spread test decides
};

// Whether a coarse voxel takes the corner spread test in place of the flux: its ball is
// inside the solid and it is one of the DetectOptions::coarse_spread_levels levels above
// the finest.
bool takes_spread_test(const VoxelGrid& grid, int32_t level, const Task& task, const ClosestPoint& cc,
                       const DetectOptions& options) {
  const double rho = grid.circumradius(level);
  return task.search && level < grid.finest_level && level >= grid.finest_level - options.coarse_spread_levels &&
         options.corner_spread_rel_angle > 0.0 && cc.inside && cc.distance >= rho;
}

// `cc`: B(c) of the voxel's centre. `spread`: for a voxel that takes_spread_test(), whether
// its corner gradients spread.
Evaluation evaluate(const DistanceQuery& query, const VoxelGrid& grid, int32_t level, bool block_level,
                    const Task& task, const ClosestPoint& cc, bool spread_tested, bool spread,
                    const DetectOptions& options, const SalienceBounds& salience,
                    const std::vector<Vec3>& directions, CandidateSet& candidates) {
  const bool finest = level == grid.finest_level;
  const Vec3 c = grid.center(level, task.voxel);
  const double rho = grid.circumradius(level);
  const double rho_test = finest ? rho : rho * options.coarse_sphere_scale;
  Evaluation e;
  e.interior_centre = finest && cc.inside;
  e.centre = cc;
  // The ball (c, rho) holds the voxel.
  const bool all_outside = !cc.inside && cc.distance > rho;
  const bool all_inside = cc.inside && cc.distance >= rho_test;
  if (finest ? !cc.inside : all_outside) return e;  // Outside
  if (!task.search) {
    e.verdict = Verdict::CountOnly;
    e.subdivide = !finest && !all_inside && !all_outside;
    e.search = false;
    if (!finest && all_inside) e.verdict = Verdict::Interior;
    return e;
  }
  if (spread_tested && !spread) {
    e.verdict = Verdict::LowSpread;
    return e;
  }
  if (finest && all_inside && options.corner_spread_rel_angle > 0.0 && cc.distance + rho < salience.min_radius) {
    // The corner spread test, cheaper than a candidate list, decides while sampling.
    e.verdict = Verdict::Flux;
    e.subdivide = true;
    e.corner_test = true;
    return e;
  }
  if (block_level) {
    // The lattice sampler builds this ball's candidate list anyway (the same radius) and
    // applies the prune there: one range query per block instead of two.
    e.verdict = all_inside ? Verdict::Flux : Verdict::Crossing;
    e.subdivide = true;
    return e;
  }
  // Spec 2.3: every point of the ball has its closest triangle within D(c) + 2 rho of c.
  const bool listed = query.candidates(c, cc, rho_test, kMaxCandidates, candidates);
  if (options.prune_non_salient && listed && cc.distance + rho_test < salience.min_radius &&
      normals_within_cone(query.face_normals(), candidates.triangles, salience.min_object_angle)) {
    e.verdict = Verdict::Pruned;
    e.search = false;
    e.subdivide = !finest && !all_inside;
    return e;
  }
  if (!all_inside) {
    // The sphere meets the boundary: the flux theory no longer holds, flag conservatively.
    e.verdict = Verdict::Crossing;
    e.subdivide = true;
    return e;
  }
  if (finest) {
    // Flux tested later, on the samples RETRACT uses too.
    e.verdict = Verdict::Flux;
    e.subdivide = true;
    return e;
  }
  if (spread_tested) {
    // Decided by the corner gradients: 8 shared corners cost less than the flux's 128
    // samples.
    e.verdict = Verdict::Flux;
    e.subdivide = true;
    return e;
  }
  e.flux = inward_flux(query, c, rho_test, directions, listed ? &candidates : nullptr);
  e.verdict = Verdict::Flux;
  e.subdivide = e.flux > options.coarse_flux_threshold;
  if (!e.subdivide) e.verdict = Verdict::Interior;
  return e;
}

}  // namespace

namespace {
DetectResult detect_to_level(const DistanceQuery& query, const VoxelGrid& grid, const DetectOptions& options,
                             const SalienceBounds& salience, const ProgressCallback& progress, int32_t last_level) {
  options.validate();
  const std::vector<Vec3> directions = sphere_directions(options.samples_per_sphere);
  const double spread_angle = options.corner_spread_rel_angle * 2.0 * salience.min_object_angle;
  const double flux_spread_angle =
      options.corner_spread_rel_angle * 2.0 * flux_object_angle(options.final_flux_threshold);
  DetectResult result;
  result.grid = grid;

  const int32_t first_level = std::min(options.start_level, grid.finest_level);
  std::vector<Task> current;
  {
    const int32_t n = 1 << first_level;
    current.reserve(static_cast<size_t>(n) * n * n);
    for (int32_t i = 0; i < n; ++i)
      for (int32_t j = 0; j < n; ++j)
        for (int32_t k = 0; k < n; ++k) current.push_back({{i, j, k}, true});
  }

  for (int32_t level = first_level; level <= last_level; ++level) {
    const bool finest = level == grid.finest_level;
    const bool block_level = level == last_level && !finest;
    const std::string stage = "detect level " + std::to_string(level) + "/" + std::to_string(grid.finest_level);
    DetectLevelStats stats;
    stats.level = level;
    stats.examined = static_cast<int64_t>(current.size());
    const int64_t finest_per_voxel = int64_t{1} << (3 * (grid.finest_level - level));
    std::vector<Task> next;
    // Evaluate a batch in parallel, then fold it in voxel order: memory stays one batch.
    std::vector<Evaluation> eval(std::min(current.size(), kBatch));
    std::vector<ClosestPoint> centre(eval.size());
    std::vector<uint8_t> spread_tested(eval.size());
    std::vector<VoxelIndex> batch_voxels;
    for (size_t begin = 0; begin < current.size(); begin += kBatch) {
      const size_t end = std::min(current.size(), begin + kBatch);
      // B(c) of every centre, then the shared corners of the voxels that take the spread
      // test, then the rest of the evaluation.
      tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 16), [&](const tbb::blocked_range<size_t>& r) {
        int32_t hint = -1;
        for (size_t n = r.begin(); n != r.end(); ++n) {
          centre[n - begin] = query.closest_point(grid.center(level, current[n].voxel), hint);
          hint = centre[n - begin].triangle;
          spread_tested[n - begin] =
              takes_spread_test(grid, level, current[n], centre[n - begin], options) ? 1 : 0;
        }
      });
      batch_voxels.clear();
      for (size_t n = begin; n < end; ++n) batch_voxels.push_back(current[n].voxel);
      const detail::LatticeFeet corners(query, grid, level, batch_voxels, spread_tested);
      tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 16), [&](const tbb::blocked_range<size_t>& r) {
        CandidateSet candidates;
        for (size_t n = r.begin(); n != r.end(); ++n) {
          const bool tested = spread_tested[n - begin] != 0;
          // Where a point may be salient by radius alone, the flux threshold's object angle.
          const bool small_radius = centre[n - begin].distance + grid.circumradius(level) < salience.min_radius;
          const bool spread =
              tested && corners.spread(current[n].voxel, small_radius ? spread_angle : flux_spread_angle);
          eval[n - begin] = evaluate(query, grid, level, block_level, current[n], centre[n - begin], tested, spread,
                                     options, salience, directions, candidates);
        }
      });
      for (size_t n = begin; n < end; ++n) {
        const Evaluation& e = eval[n - begin];
        switch (e.verdict) {
          case Verdict::Outside: ++stats.outside; break;
          case Verdict::Interior: result.interior_voxels += finest_per_voxel; break;
          case Verdict::Crossing: ++stats.crossing; break;
          case Verdict::Flux: break;
          case Verdict::Pruned: ++stats.pruned; break;
          case Verdict::CountOnly: ++stats.count_only; break;
          case Verdict::LowSpread:
            ++stats.low_spread;
            result.interior_voxels += finest_per_voxel;
            break;
        }
        if (!std::isnan(e.flux)) ++stats.flux_tested;
        if (e.verdict == Verdict::Pruned && !finest && !e.subdivide) result.interior_voxels += finest_per_voxel;
        if (finest && e.interior_centre) ++result.interior_voxels;
        if (!e.subdivide) continue;
        if (e.search) ++stats.flagged;
        if (finest) {
          result.finest.push_back(current[n].voxel);
          result.crossing.push_back(e.verdict == Verdict::Crossing ? 1 : 0);
          result.centre_feet.push_back(e.centre);
          result.corner_test.push_back(e.corner_test ? 1 : 0);
        } else if (block_level) {
          result.blocks.push_back(current[n].voxel);
          result.block_feet.push_back(e.centre);
          result.block_search.push_back(e.search ? 1 : 0);
        } else {
          const VoxelIndex& v = current[n].voxel;
          for (int32_t child = 0; child < 8; ++child) {
            next.push_back({{2 * v[0] + (child >> 2), 2 * v[1] + ((child >> 1) & 1), 2 * v[2] + (child & 1)}, e.search});
          }
        }
      }
      if (progress) progress(stage, static_cast<int64_t>(end), static_cast<int64_t>(current.size()));
    }
    result.levels.push_back(stats);
    if (finest || block_level) break;
    tbb::parallel_sort(next.begin(), next.end());
    current = std::move(next);
  }
  return result;
}
}  // namespace

DetectResult detect_medial_voxels(const DistanceQuery& query, const VoxelGrid& grid, const DetectOptions& options,
                                  const SalienceBounds& salience, const ProgressCallback& progress) {
  return detect_to_level(query, grid, options, salience, progress, grid.finest_level);
}

DetectResult detect_medial_blocks(const DistanceQuery& query, const VoxelGrid& grid, const DetectOptions& options,
                                  const SalienceBounds& salience, const ProgressCallback& progress) {
  if (grid.finest_level - 1 < std::min(options.start_level, grid.finest_level)) {
    throw InvalidInputError("detect.start_level must be below the finest level for block detection");
  }
  return detect_to_level(query, grid, options, salience, progress, grid.finest_level - 1);
}

}  // namespace medial
