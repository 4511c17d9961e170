// Stage 2: certified, salient medial points, at most one per finest voxel (spec 3-4).
//
// Paper -> code, per flagged voxel u with sphere S = (c, rho):
//   p_i = c + rho d_i                       the sphere samples: the cube's 8 corners, then
//                                           sphere_directions() in its order
//   g = grad D(p) = (p - B(p)) / D(p)       points away from the boundary
//   q = p + gamma g, gamma = -2 (p - c).g   the ray's second intersection with S
//   RETRACT(p, q, epsilon)                  retract(), bracketing the first cut point
//   U_a = B(x) - x, U_b ~ B(q) - q          the spokes, both of length r = D(x)
//   theta = (1/2) angle(U_a, U_b)           the object angle
#include "medial/sample/medial_points.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "detail/candidate_cap.h"
#include "medial/detect/sphere_directions.h"
#include "medial/distance/distance_query.h"
#include "medial/errors.h"
#include "medial/sample/retract.h"

namespace medial {

namespace {
using detail::kMaxCandidates;
constexpr size_t kBatch = 1 << 13;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Candidate {
  Vec3 x;
  double r = 0.0;
  double theta = 0.0;
  Vec3 ua;
  Vec3 ub;
};

struct Resolved {
  double epsilon;
  double min_radius;
  double foot_tolerance;
  double slack;
};

struct VoxelCounts {
  RejectionCounts rejected;
  int64_t retractions = 0;
};

struct VoxelOutcome {
  std::optional<Candidate> point;
  bool low_flux = false;
  bool low_spread = false;
};

// The cube's 8 corners lie on its circumscribed sphere: they come first among the sphere
// samples, because a sheet that separates two corners (what the corner spread test looks
// for) is crossed by the rays leaving them, often inside the voxel.
constexpr size_t kCorners = 8;

std::vector<Vec3> sample_directions(const std::vector<Vec3>& flux_directions) {
  std::vector<Vec3> dirs;
  const double s = 1.0 / std::sqrt(3.0);
  for (int corner = 0; corner < 8; ++corner) {
    dirs.push_back({(corner & 4) ? s : -s, (corner & 2) ? s : -s, (corner & 1) ? s : -s});
  }
  dirs.insert(dirs.end(), flux_directions.begin(), flux_directions.end());
  return dirs;
}

// grad D at the finest grid's corners, computed once for all the voxels that share them
// (8 voxels per corner), in a fixed order: the corner spread test costs one closest point
// per voxel instead of eight.
class CornerGradients {
 public:
  CornerGradients(const DistanceQuery& query, const VoxelGrid& grid, const std::vector<VoxelIndex>& voxels,
                  const std::vector<uint8_t>& use) {
    for (size_t n = 0; n < voxels.size(); ++n) {
      if (!use[n]) continue;
      for (int corner = 0; corner < 8; ++corner) keys_.push_back(key(voxels[n], corner));
    }
    std::sort(keys_.begin(), keys_.end());
    keys_.erase(std::unique(keys_.begin(), keys_.end()), keys_.end());
    gradient_.resize(keys_.size());
    valid_.resize(keys_.size());
    const double s = 1.0 / std::sqrt(3.0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, keys_.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      int32_t hint = -1;
      for (size_t n = r.begin(); n != r.end(); ++n) {
        const uint64_t k = keys_[n];
        const VoxelIndex v{static_cast<int32_t>(k >> 42), static_cast<int32_t>((k >> 21) & kMask),
                           static_cast<int32_t>(k & kMask)};
        // The corner as the sphere sample of the voxel below-left of it.
        const Vec3 p = grid.center(grid.finest_level, {v[0] - 1, v[1] - 1, v[2] - 1}) +
                       grid.circumradius(grid.finest_level) * Vec3{s, s, s};
        const ClosestPoint cp = query.closest_point(p, hint);
        hint = cp.triangle;
        valid_[n] = cp.inside && cp.distance > 0.0;
        gradient_[n] = valid_[n] ? (p - cp.point) / cp.distance : Vec3{};
      }
    });
  }

  size_t size() const { return keys_.size(); }

  // Whether grad D at the voxel's inside corners spreads by more than `min_angle`.
  bool spread(const VoxelIndex& v, double min_angle) const {
    Vec3 g[8];
    int n = 0;
    for (int corner = 0; corner < 8; ++corner) {
      const auto it = std::lower_bound(keys_.begin(), keys_.end(), key(v, corner));
      if (it == keys_.end() || *it != key(v, corner)) throw NumericalError("corner gradient missing (a bug)");
      const auto at = static_cast<size_t>(it - keys_.begin());
      if (valid_[at]) g[n++] = gradient_[at];
    }
    const double max_cos = std::cos(min_angle);
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (dot(g[i], g[j]) < max_cos) return true;
    return false;
  }

 private:
  static constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
  static uint64_t key(const VoxelIndex& v, int corner) {
    const auto i = static_cast<uint64_t>(v[0] + (corner >> 2));
    const auto j = static_cast<uint64_t>(v[1] + ((corner >> 1) & 1));
    const auto k = static_cast<uint64_t>(v[2] + (corner & 1));
    return (i << 42) | (j << 21) | k;
  }
  std::vector<uint64_t> keys_;
  std::vector<Vec3> gradient_;
  std::vector<uint8_t> valid_;
};

// `directions`: sample_directions(), the 8 corners then the m flux directions.
VoxelOutcome sample_voxel(const DistanceQuery& query, const VoxelGrid& grid, const VoxelIndex& v,
                          const ClosestPoint& cc, bool crossing, bool spread_applies, const CornerGradients& corners,
                          const std::vector<Vec3>& directions, const MedialPointsOptions& options,
                          const Resolved& resolved, CandidateSet& candidates, std::vector<Vec3>& samples,
                          std::vector<ClosestPoint>& feet, VoxelCounts& counts) {
  VoxelOutcome outcome;
  if (spread_applies && !corners.spread(v, options.detect.corner_spread_rel_angle * 2.0 * options.min_object_angle)) {
    outcome.low_spread = true;
    return outcome;
  }
  const int32_t level = grid.finest_level;
  const Vec3 c = grid.center(level, v);
  const double rho = grid.circumradius(level);
  const bool listed = query.candidates(c, cc.distance + 2.0 * rho, kMaxCandidates, candidates);
  const CandidateSet* list = listed ? &candidates : nullptr;
  int32_t hint = cc.triangle;
  auto closest = [&](const Vec3& p) { return list ? query.closest_point(p, *list) : query.closest_point(p, hint); };

  const size_t m = directions.size();
  samples.resize(m);
  feet.resize(m);
  for (size_t i = 0; i < m; ++i) samples[i] = c + rho * directions[i];
  size_t known = 0;  // feet[0, known) are computed
  auto compute_until = [&](size_t n) {
    for (; known < n; ++known) {
      feet[known] = closest(samples[known]);
      hint = feet[known].triangle;
    }
  };
  if (!spread_applies && !crossing && options.detect.final_flux_threshold > 0.0) {
    // Spec 2.4.3: the finest level's flux test, on the samples RETRACT starts from.
    compute_until(m);
    const std::vector<Vec3> flux_dirs(directions.begin() + kCorners, directions.end());
    const std::vector<Vec3> flux_samples(samples.begin() + kCorners, samples.end());
    const std::vector<ClosestPoint> flux_feet(feet.begin() + kCorners, feet.end());
    if (!(inward_flux(flux_dirs, flux_samples, flux_feet) > options.detect.final_flux_threshold)) {
      outcome.low_flux = true;
      return outcome;
    }
  }

  std::optional<Candidate>& best = outcome.point;
  RejectionCounts& rej = counts.rejected;
  for (size_t i = 0; i < m; ++i) {
    const Vec3& d = directions[i];
    const Vec3& p = samples[i];
    compute_until(i + 1);
    const ClosestPoint& cp = feet[i];
    if (!cp.inside || !(cp.distance > 0.0)) {
      ++rej.sample_outside;
      continue;
    }
    const Vec3 g = (p - cp.point) / cp.distance;
    const double gamma = -2.0 * rho * dot(d, g);
    if (!(gamma > 0.0)) {
      // By the lemma nothing lies behind p: the ray leaves S at once.
      ++rej.no_reentry;
      continue;
    }
    const Vec3 q = p + gamma * g;
    const ClosestPoint cq = closest(q);
    if (!cq.inside) {
      ++rej.far_end_outside;
      continue;
    }
    // The lemma's grad D(p) != grad D(q), by the same test RETRACT bisects with.
    if (!past_medial_surface(cq, q, cp, resolved.slack)) {
      ++rej.same_gradient;
      continue;
    }
    const RetractResult rr =
        retract(query, p, cp, q, cq, resolved.epsilon, resolved.foot_tolerance, resolved.slack, list);
    ++counts.retractions;
    if (!rr.far_end_inside) {
      ++rej.far_end_outside;
      continue;
    }
    const double r = rr.near_foot.distance;
    if (r < 2.0 * resolved.epsilon) {
      ++rej.too_close_to_boundary;
      continue;
    }
    if (!grid.contains(v, rr.point)) {
      ++rej.outside_voxel;
      continue;
    }
    Candidate cand;
    cand.x = rr.point;
    cand.r = r;
    cand.ua = rr.near_foot.point - rr.point;
    // The second spoke is the paper's grad D(q) direction, -(B(q) - q)/|B(q) - q| reversed,
    // given length r and based at x (spec 3.3; q is within epsilon past the sheet). Both
    // spokes are then true spokes of points of the ball, so the prune's bound on theta
    // (SalienceBounds) covers the theta computed here.
    const Vec3 far_spoke = rr.far_foot.point - rr.far_point;
    const double far_len = norm(far_spoke);
    if (!(far_len > 0.0)) {
      ++rej.too_close_to_boundary;
      continue;
    }
    cand.ub = far_spoke * (r / far_len);
    // atan2 of |sin| and cos keeps full precision near theta = 0 and pi/2.
    cand.theta = 0.5 * std::atan2(norm(cross(cand.ua, cand.ub)), dot(cand.ua, cand.ub));
    if (!(cand.theta >= options.min_object_angle || r >= resolved.min_radius)) {
      ++rej.not_salient;
      continue;
    }
    // RETRACT's test flips slack / (2 sin^2 theta) past the sheet: keep that well inside
    // epsilon, or the point is not certified (only near-flat sheets, accepted by radius).
    const double sin_theta = std::sin(cand.theta);
    if (!(resolved.slack < 0.02 * resolved.epsilon * sin_theta * sin_theta)) {
      ++rej.below_precision;
      continue;
    }
    if (options.choice == PointChoice::FirstAccepted) {
      best = cand;
      return outcome;
    }
    if (!best || cand.theta > best->theta) best = cand;
  }
  return outcome;
}

}  // namespace

void MedialPointsOptions::validate() const {
  if (!voxel_size && (resolution < 4 || resolution > 8192)) {
    throw InvalidInputError("resolution must be in [4, 8192], got " + std::to_string(resolution));
  }
  if (voxel_size && !(*voxel_size > 0.0 && std::isfinite(*voxel_size))) {
    throw InvalidInputError("voxel_size must be a positive number of model units");
  }
  if (epsilon && !(*epsilon > 0.0 && std::isfinite(*epsilon))) {
    throw InvalidInputError("epsilon must be a positive number of model units");
  }
  if (!(epsilon_rel_voxel > 0.0 && epsilon_rel_voxel <= 1.0)) {
    throw InvalidInputError("epsilon_rel_voxel must be in (0, 1]");
  }
  if (!(min_object_angle >= 0.0 && min_object_angle <= M_PI / 2)) {
    throw InvalidInputError("min_object_angle must be in [0, pi/2] radians");
  }
  if (min_radius && !(*min_radius >= 0.0)) throw InvalidInputError("min_radius must be >= 0 model units");
  if (!(min_radius_rel_bbox >= 0.0)) throw InvalidInputError("min_radius_rel_bbox must be >= 0");
  if (rays_per_voxel < 2 || rays_per_voxel > 4096 || rays_per_voxel % 2 != 0) {
    throw InvalidInputError("rays_per_voxel must be even and in [2, 4096], got " + std::to_string(rays_per_voxel));
  }
  detect.validate();
}

MedialPointsResult find_medial_points(const DistanceQuery& query, const MedialPointsOptions& options,
                                      const ProgressCallback& progress) {
  options.validate();
  const BoundingBox& box = query.bbox();
  const VoxelGrid grid = options.voxel_size ? make_voxel_grid_with_size(box, *options.voxel_size)
                                            : make_voxel_grid(box, options.resolution);
  if (grid.finest_level < 2) throw InvalidInputError("the voxel size leaves fewer than 4 voxels per side");

  MedialPointsResult result;
  result.voxel_size = grid.voxel_size;
  result.epsilon = options.epsilon ? *options.epsilon : options.epsilon_rel_voxel * grid.voxel_size;
  result.min_radius = options.min_radius ? *options.min_radius : options.min_radius_rel_bbox * box.longest_side();
  result.foot_tolerance = foot_point_tolerance(query);
  if (result.epsilon > grid.voxel_size) {
    throw InvalidInputError("epsilon (" + std::to_string(result.epsilon) +
                            ") must not exceed the voxel size (" + std::to_string(grid.voxel_size) + ")");
  }
  const Resolved resolved{result.epsilon, result.min_radius, result.foot_tolerance, retract_slack(query)};

  auto t0 = std::chrono::steady_clock::now();
  const SalienceBounds salience{options.min_object_angle, result.min_radius};
  result.detect = detect_medial_voxels(query, grid, options.detect, salience, progress);
  result.times.detect_s = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  const std::vector<Vec3> directions = sample_directions(sphere_directions(options.rays_per_voxel));
  const std::vector<VoxelIndex>& voxels = result.detect.finest;
  const std::vector<uint8_t>& spread_applies = result.detect.corner_test;
  const CornerGradients corners(query, grid, voxels, spread_applies);
  tbb::enumerable_thread_specific<VoxelCounts> counts;
  MedialPoints& pts = result.points;
  // Sample a batch in parallel, then append its points in voxel order.
  std::vector<VoxelOutcome> found(std::min(voxels.size(), kBatch));
  for (size_t begin = 0; begin < voxels.size(); begin += kBatch) {
    const size_t end = std::min(voxels.size(), begin + kBatch);
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 8), [&](const tbb::blocked_range<size_t>& r) {
      CandidateSet candidates;
      std::vector<Vec3> samples;
      std::vector<ClosestPoint> feet;
      VoxelCounts& local = counts.local();
      for (size_t n = r.begin(); n != r.end(); ++n) {
        found[n - begin] = sample_voxel(query, grid, voxels[n], result.detect.centre_feet[n],
                                        result.detect.crossing[n] != 0, spread_applies[n] != 0, corners, directions,
                                        options, resolved, candidates, samples, feet, local);
      }
    });
    for (size_t n = begin; n < end; ++n) {
      const VoxelOutcome& outcome = found[n - begin];
      if (outcome.low_flux) {
        ++result.low_flux_voxels;
      } else if (outcome.low_spread) {
        ++result.low_spread_voxels;
      } else if (!outcome.point) {
        ++result.voxels_without_point;
      } else {
        const Candidate& cand = *outcome.point;
        pts.position.push_back(cand.x);
        pts.radius.push_back(cand.r);
        pts.object_angle.push_back(cand.theta);
        pts.spoke_a.push_back(cand.ua);
        pts.spoke_b.push_back(cand.ub);
        pts.voxel.push_back(voxels[n]);
      }
    }
    if (progress) progress("retract", static_cast<int64_t>(end), static_cast<int64_t>(voxels.size()));
  }
  // Integer sums: the same whatever the split between threads.
  for (const VoxelCounts& c : counts) {
    RejectionCounts& r = result.rejected;
    r.sample_outside += c.rejected.sample_outside;
    r.no_reentry += c.rejected.no_reentry;
    r.far_end_outside += c.rejected.far_end_outside;
    r.same_gradient += c.rejected.same_gradient;
    r.too_close_to_boundary += c.rejected.too_close_to_boundary;
    r.outside_voxel += c.rejected.outside_voxel;
    r.not_salient += c.rejected.not_salient;
    r.below_precision += c.rejected.below_precision;
    result.retractions += c.retractions;
  }
  result.times.retract_s = seconds_since(t0);
  return result;
}

}  // namespace medial
