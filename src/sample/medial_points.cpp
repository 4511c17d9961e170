// Stage 2: certified, salient medial points, at most one per finest voxel (spec 3-4).
//
// Paper -> code, per flagged voxel u with sphere S = (c, rho):
//   p_i = c + rho d_i                       the sphere samples, in sphere_directions order
//   g = grad D(p) = (p - B(p)) / D(p)       points away from the boundary
//   q = p + gamma g, gamma = -2 (p - c).g   the ray's second intersection with S
//   RETRACT(p, q, epsilon)                  retract(), bracketing the first cut point
//   theta = (1/2) acos(U_a . U_b / r^2)     the object angle, r = |U_a| = D(x)
#include "medial/sample/medial_points.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "medial/detect/sphere_directions.h"
#include "medial/distance/distance_query.h"
#include "medial/errors.h"
#include "medial/sample/retract.h"

namespace medial {

namespace {
constexpr size_t kMaxCandidates = 192;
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
// samples. The corner spread test needs their closest points anyway, and a sheet that
// separates two corners is crossed by the rays leaving them, often inside the voxel.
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

// Whether grad D at the inside samples [0, n) spreads by more than `min_angle`.
bool gradients_spread(const std::vector<Vec3>& samples, const std::vector<ClosestPoint>& feet, size_t n,
                      double min_angle) {
  Vec3 g[kCorners];
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!feet[i].inside || !(feet[i].distance > 0.0)) continue;
    g[k++] = (samples[i] - feet[i].point) / feet[i].distance;
  }
  const double max_cos = std::cos(min_angle);
  for (size_t i = 0; i < k; ++i)
    for (size_t j = i + 1; j < k; ++j)
      if (dot(g[i], g[j]) < max_cos) return true;
  return false;
}

// `directions`: sample_directions(), the 8 corners then the m flux directions.
VoxelOutcome sample_voxel(const DistanceQuery& query, const VoxelGrid& grid, const VoxelIndex& v, bool crossing,
                          const std::vector<Vec3>& directions, const MedialPointsOptions& options,
                          const Resolved& resolved, CandidateSet& candidates, std::vector<Vec3>& samples,
                          std::vector<ClosestPoint>& feet, VoxelCounts& counts) {
  const int32_t level = grid.finest_level;
  const Vec3 c = grid.center(level, v);
  const double rho = grid.circumradius(level);
  const ClosestPoint cc = query.closest_point(c);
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
  VoxelOutcome outcome;
  const bool spread_applies =
      !crossing && options.detect.corner_spread_rel_angle > 0.0 && cc.distance + rho < resolved.min_radius;
  if (spread_applies) {
    compute_until(kCorners);
    const double min_angle = options.detect.corner_spread_rel_angle * 2.0 * options.min_object_angle;
    if (!gradients_spread(samples, feet, kCorners, min_angle)) {
      outcome.low_spread = true;
      return outcome;
    }
  } else if (!crossing) {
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
    if (distance(cp.point, cq.point) <= resolved.foot_tolerance) {
      ++rej.same_gradient;
      continue;
    }
    const RetractResult rr = retract(query, p, cp, q, cq, resolved.epsilon, resolved.foot_tolerance, list);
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
    // Spec 3.3: base the second spoke at x with length r; B(q) is within epsilon.
    const Vec3 to_far = rr.far_foot.point - rr.point;
    const double far_len = norm(to_far);
    if (!(far_len > 0.0)) {
      ++rej.too_close_to_boundary;
      continue;
    }
    cand.ub = to_far * (r / far_len);
    const double cosine = std::clamp(dot(cand.ua, cand.ub) / (r * r), -1.0, 1.0);
    cand.theta = 0.5 * std::acos(cosine);
    if (!(cand.theta >= options.min_object_angle || r >= resolved.min_radius)) {
      ++rej.not_salient;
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
  const Resolved resolved{result.epsilon, result.min_radius, result.foot_tolerance};

  auto t0 = std::chrono::steady_clock::now();
  const SalienceBounds salience{options.min_object_angle, result.min_radius};
  result.detect = detect_medial_voxels(query, grid, options.detect, salience, progress);
  result.times.detect_s = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  const std::vector<Vec3> directions = sample_directions(sphere_directions(options.detect.samples_per_sphere));
  const std::vector<VoxelIndex>& voxels = result.detect.finest;
  std::vector<VoxelOutcome> found(voxels.size());
  tbb::enumerable_thread_specific<VoxelCounts> counts;
  for (size_t begin = 0; begin < voxels.size(); begin += kBatch) {
    const size_t end = std::min(voxels.size(), begin + kBatch);
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 8), [&](const tbb::blocked_range<size_t>& r) {
      CandidateSet candidates;
      std::vector<Vec3> samples;
      std::vector<ClosestPoint> feet;
      VoxelCounts& local = counts.local();
      for (size_t n = r.begin(); n != r.end(); ++n) {
        found[n] = sample_voxel(query, grid, voxels[n], result.detect.crossing[n] != 0, directions, options,
                                resolved, candidates, samples, feet, local);
      }
    });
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
    result.retractions += c.retractions;
  }

  MedialPoints& pts = result.points;
  for (size_t n = 0; n < voxels.size(); ++n) {
    if (found[n].low_flux) {
      ++result.low_flux_voxels;
      continue;
    }
    if (found[n].low_spread) {
      ++result.low_spread_voxels;
      continue;
    }
    if (!found[n].point) {
      ++result.voxels_without_point;
      continue;
    }
    const Candidate& cand = *found[n].point;
    pts.position.push_back(cand.x);
    pts.radius.push_back(cand.r);
    pts.object_angle.push_back(cand.theta);
    pts.spoke_a.push_back(cand.ua);
    pts.spoke_b.push_back(cand.ub);
    pts.voxel.push_back(voxels[n]);
  }
  result.times.retract_s = seconds_since(t0);
  return result;
}

}  // namespace medial
