// Coarse-to-fine detection of medial voxels by average outward flux (docs/detection.md).
//
// Paper symbols -> code: S = the sphere (c, rho) circumscribing a voxel, m =
// directions.size(), grad D(p_i) = g = (p - B(p)) / D(p) (inward, pointing away from the
// boundary), N_S(p_i) = the direction d_i itself. AOF- = -(1/m) sum g . N_S.
#include "medial/detect/detect_medial_voxels.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "detect/candidate_cap.h"
#include "detect/classify_finest.h"
#include "detect/corner_feet.h"
#include "detect/shared_lattice.h"
#include "medial/detect/sphere_directions.h"
#include "medial/distance/distance_query.h"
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
    // Ignored samples (docs/detection.md): only face-region samples inside the solid carry flux. Edge and
    // vertex regions of a polyhedron add a positive divergence that is not medial.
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
  VoxelTest test = VoxelTest::Flux;  // finest and block levels: the test that decides the voxel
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

// A family: the 8 children of a voxel subdivided at the level above, tasks [first, first + 8)
// of the level (the fold pushes them together, in child order). Their centres (rho_P / 2
// from the parent's centre c_P) and their 27 corners (at most rho_P) all lie in the parent's
// ball, so one candidate list for it answers the level's closest points there: one BVH query
// and one range query for the family, instead of a BVH query per centre and per corner.
// Exact either way (the list holds every triangle attaining D at those points), so the
// results are those of the BVH. Corners on a family's faces are shared with the
// neighbouring families of the batch (`shared`).
class FamilyFeet {
 public:
  FamilyFeet(const DistanceQuery& query, const VoxelGrid& grid, int32_t level, const DetectOptions& options,
             const SalienceBounds& salience, double spread_angle, double flux_spread_angle,
             detail::SharedLattice& shared)
      : query_(query),
        shared_(shared),
        grid_(grid),
        level_(level),
        options_(options),
        salience_(salience),
        spread_cos_(std::cos(spread_angle)),
        flux_spread_cos_(std::cos(flux_spread_angle)) {}

  // Fills centre[], tested[] (takes_spread_test) and spread[] (the corner spread test, where
  // tested) for the family's 8 tasks.
  void examine(const Task* family, ClosestPoint* centre, uint8_t* tested, uint8_t* spread) {
    const VoxelIndex& v0 = family[0].voxel;
    parent_ = {v0[0] >> 1, v0[1] >> 1, v0[2] >> 1};
    const Vec3 c_parent = grid_.center(level_ - 1, parent_);
    const ClosestPoint parent_foot = query_.closest_point(c_parent, hint_);
    hint_ = parent_foot.triangle;
    listed_ = query_.candidates(c_parent, parent_foot, grid_.circumradius(level_ - 1), detail::kMaxBlockCandidates,
                                list_);
    lattice_.begin(grid_.origin, grid_.edge(level_), parent_);
    // Only families with a list share: which family computes a shared foot then changes no
    // query count (a family whose list overflowed asks the BVH for all its own).
    auto foot_of = [this](const Vec3& p, const VoxelIndex& g) {
      if (!listed_) return closest(p);
      return shared_.foot(detail::cell_key(g[0], g[1], g[2]), p, query_, [this](const Vec3& x) { return closest(x); });
    };
    for (int child = 0; child < 8; ++child) {
      centre[child] = closest(grid_.center(level_, family[child].voxel));
      tested[child] = takes_spread_test(grid_, level_, family[child], centre[child], options_) ? 1 : 0;
      spread[child] = 0;
      if (!tested[child]) continue;
      // Where a point may be salient by radius alone, the flux threshold's object angle.
      const bool small_radius = centre[child].distance + grid_.circumradius(level_) < salience_.min_radius;
      spread[child] = lattice_.spread(child, small_radius ? spread_cos_ : flux_spread_cos_, foot_of) ? 1 : 0;
    }
  }

 private:
  ClosestPoint closest(const Vec3& p) {
    const ClosestPoint cp = listed_ ? query_.closest_point(p, list_) : query_.closest_point(p, hint_);
    hint_ = cp.triangle;
    return cp;
  }

  const DistanceQuery& query_;
  detail::SharedLattice& shared_;
  const VoxelGrid& grid_;
  const int32_t level_;
  const DetectOptions& options_;
  const SalienceBounds& salience_;
  const double spread_cos_;
  const double flux_spread_cos_;
  VoxelIndex parent_{};
  CandidateSet list_;
  bool listed_ = false;
  int32_t hint_ = -1;
  detail::FamilyLattice lattice_;
};

// The finest level: classify_finest(), with the ball's candidate list for the prune.
Evaluation evaluate_finest(const DistanceQuery& query, const VoxelGrid& grid, const Task& task, const ClosestPoint& cc,
                           const detail::FinestRules& rules, const SalienceBounds& salience, CandidateSet& candidates) {
  const int32_t level = grid.finest_level;
  Evaluation e;
  e.interior_centre = cc.inside;
  e.centre = cc;
  if (!cc.inside) return e;  // Outside
  if (!task.search) {
    e.verdict = Verdict::CountOnly;
    e.search = false;
    return e;
  }
  const detail::FinestVoxel voxel{cc, grid.circumradius(level)};
  // Candidate lists (docs/detection.md): every point of the ball has its closest triangle within D(c) + 2 rho
  // of c. The list is built wherever the corner test does not decide, the prune's or not (its range
  // query is one of detect's reported queries).
  bool attempted = false, listed = false;
  if (!detail::takes_corner_test(voxel, rules)) {
    attempted = true;
    listed = query.candidates(grid.center(level, task.voxel), cc, voxel.rho, kMaxCandidates, candidates);
  }
  // Past the list's cap, the BVH's cone test over the same ball.
  auto prunable = [&] {
    if (listed) return normals_within_cone(query.face_normals(), candidates.triangles, salience.min_object_angle);
    return attempted && query.normals_within_cone(grid.center(level, task.voxel), cc, voxel.rho,
                                                  salience.min_object_angle);
  };
  if (detail::classify_finest(voxel, rules, prunable, e.test) == detail::FinestClass::Pruned) {
    e.verdict = Verdict::Pruned;
    e.search = false;
    return e;
  }
  // Crossing voxels are flagged conservatively; the others are tested while sampled (the
  // flux on the samples RETRACT uses too, or the corner spread).
  e.verdict = e.test == VoxelTest::Crossing ? Verdict::Crossing : Verdict::Flux;
  e.subdivide = true;
  return e;
}

// A coarse level's voxel. `cc`: B(c) of the voxel's centre. `spread`: for a voxel that
// takes_spread_test(), whether its corner gradients spread.
Evaluation evaluate_coarse(const DistanceQuery& query, const VoxelGrid& grid, int32_t level, bool block_level,
                           const Task& task, const ClosestPoint& cc, bool spread_tested, bool spread,
                           const DetectOptions& options, const SalienceBounds& salience,
                           const std::vector<Vec3>& directions, CandidateSet& candidates) {
  const Vec3 c = grid.center(level, task.voxel);
  const double rho = grid.circumradius(level);
  const double rho_test = rho * options.coarse_sphere_scale;
  Evaluation e;
  e.centre = cc;
  // The ball (c, rho) holds the voxel.
  const bool all_outside = !cc.inside && cc.distance > rho;
  const bool all_inside = cc.inside && cc.distance >= rho_test;
  if (all_outside) return e;  // Outside
  if (!task.search) {
    e.verdict = all_inside ? Verdict::Interior : Verdict::CountOnly;
    e.subdivide = !all_inside;
    e.search = false;
    return e;
  }
  if (spread_tested && !spread) {
    e.verdict = Verdict::LowSpread;
    return e;
  }
  if (block_level) {
    // The lattice sampler builds this ball's candidate list anyway (the same radius) and
    // applies the prune there: one range query per block instead of two.
    e.verdict = all_inside ? Verdict::Flux : Verdict::Crossing;
    e.test = all_inside ? VoxelTest::Flux : VoxelTest::Crossing;
    e.subdivide = true;
    return e;
  }
  // Candidate lists (docs/detection.md): every point of the ball has its closest triangle within D(c) + 2 rho
  // of c.
  // Past the list's cap (a coarse ball of a fine mesh), the BVH's cone test over the same
  // ball: the prune then holds whatever the tessellation.
  const bool listed = query.candidates(c, cc, rho_test, kMaxCandidates, candidates);
  if (options.prune_non_salient && cc.distance + rho_test < salience.min_radius &&
      (listed ? normals_within_cone(query.face_normals(), candidates.triangles, salience.min_object_angle)
              : query.normals_within_cone(c, cc, rho_test, salience.min_object_angle))) {
    e.verdict = Verdict::Pruned;
    e.search = false;
    e.subdivide = !all_inside;
    return e;
  }
  if (!all_inside) {
    // The sphere meets the boundary: the flux theory no longer holds, flag conservatively.
    e.verdict = Verdict::Crossing;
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

// Applies to `voxels` (distinct) and to each array beside it the permutation that sorts
// `voxels`.
template <typename... Arrays>
void sort_by_voxel(std::vector<VoxelIndex>& voxels, Arrays&... arrays) {
  std::vector<uint32_t> order(voxels.size());
  for (size_t n = 0; n < order.size(); ++n) order[n] = static_cast<uint32_t>(n);
  tbb::parallel_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return voxels[a] < voxels[b]; });
  auto permute = [&](auto& array) {
    std::remove_reference_t<decltype(array)> sorted(array.size());
    tbb::parallel_for(size_t{0}, order.size(), [&](size_t n) { sorted[n] = array[order[n]]; });
    array.swap(sorted);
  };
  permute(voxels);
  (permute(arrays), ...);
}

// Every voxel of `level`, in (i, j, k) order.
std::vector<Task> all_voxels(int32_t level) {
  const int32_t n = 1 << level;
  std::vector<Task> tasks;
  tasks.reserve(static_cast<size_t>(n) * n * n);
  for (int32_t i = 0; i < n; ++i)
    for (int32_t j = 0; j < n; ++j)
      for (int32_t k = 0; k < n; ++k) tasks.push_back({{i, j, k}, true});
  return tasks;
}

// One octree level, evaluated a batch at a time (in parallel) and folded in task order, so
// that memory stays one batch and the result does not depend on the threads.
class LevelPass {
 public:
  LevelPass(const DistanceQuery& query, const VoxelGrid& grid, const DetectOptions& options,
            const SalienceBounds& salience, const std::vector<Vec3>& directions, detail::SharedLattice& shared)
      : query_(query),
        grid_(grid),
        options_(options),
        salience_(salience),
        directions_(directions),
        shared_corners_(shared),
        spread_angle_(options.corner_spread_rel_angle * 2.0 * salience.min_object_angle),
        flux_spread_angle_(options.corner_spread_rel_angle * 2.0 * flux_object_angle(options.final_flux_threshold)),
        finest_rules_(detail::finest_rules(options, salience, true)) {}

  // Past the first level `current` is a sequence of families of 8 (the fold pushes each
  // subdivided voxel's children together), and kBatch is a multiple of 8. A family's list
  // pays where it is short (detail::lists_pay, reach rho_P).
  void begin_level(int32_t level, int32_t first_level, int32_t last_level, double mean_area, size_t tasks) {
    level_ = level;
    finest_ = level == grid_.finest_level;
    block_level_ = level == last_level && !finest_;
    const double rho_parent = grid_.circumradius(level - 1);
    families_ = level > first_level && detail::lists_pay(rho_parent, mean_area);
    const size_t batch = std::min(tasks, kBatch);
    eval_.assign(batch, Evaluation{});
    centre_.assign(batch, ClosestPoint{});
    spread_tested_.assign(batch, 0);
    spread_.assign(batch, 0);
  }

  // Evaluates tasks [begin, end) of `current`: B(c) of every centre and the corner spread
  // test where it applies (shared corners), then the rest of the evaluation.
  void evaluate(const std::vector<Task>& current, size_t begin, size_t end) {
    if (families_) {
      centres_by_family(current, begin, end);
    } else {
      centres_with_lattice_feet(current, begin, end);
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 16), [&](const tbb::blocked_range<size_t>& r) {
      CandidateSet candidates;
      for (size_t n = r.begin(); n != r.end(); ++n) {
        const size_t b = n - begin;
        eval_[b] = finest_ ? evaluate_finest(query_, grid_, current[n], centre_[b], finest_rules_, salience_, candidates)
                           : evaluate_coarse(query_, grid_, level_, block_level_, current[n], centre_[b],
                                             spread_tested_[b] != 0, spread_[b] != 0, options_, salience_,
                                             directions_, candidates);
      }
    });
  }

  // Folds tasks [begin, end) in order into `stats` and `result`, and pushes the children of
  // subdivided coarse voxels to `next`.
  void fold(const std::vector<Task>& current, size_t begin, size_t end, DetectLevelStats& stats,
            DetectResult& result, std::vector<Task>& next) const {
    const int64_t finest_per_voxel = int64_t{1} << (3 * (grid_.finest_level - level_));
    for (size_t n = begin; n < end; ++n) {
      const Evaluation& e = eval_[n - begin];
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
      if (e.verdict == Verdict::Pruned && !finest_ && !e.subdivide) result.interior_voxels += finest_per_voxel;
      if (finest_ && e.interior_centre) ++result.interior_voxels;
      if (!e.subdivide) continue;
      if (e.search) ++stats.flagged;
      const VoxelIndex& v = current[n].voxel;
      if (finest_ || block_level_) {
        CandidateVoxels& out = result.candidates;
        out.voxel.push_back(v);
        out.centre_foot.push_back(e.centre);
        out.test.push_back(e.search ? e.test : VoxelTest::CountOnly);
      } else {
        for (int child = 0; child < 8; ++child) next.push_back({detail::child_of(v, child), e.search});
      }
    }
  }

 private:
  void centres_by_family(const std::vector<Task>& current, size_t begin, size_t end) {
    shared_corners_.reset(27 * (end - begin) / 8, 12 * (end - begin) / 8);  // bound; expected
    tbb::parallel_for(tbb::blocked_range<size_t>(begin / 8, end / 8, 2), [&](const tbb::blocked_range<size_t>& r) {
      FamilyFeet feet(query_, grid_, level_, options_, salience_, spread_angle_, flux_spread_angle_, shared_corners_);
      for (size_t f = r.begin(); f != r.end(); ++f) {
        const size_t n = 8 * f - begin;
        feet.examine(&current[8 * f], &centre_[n], &spread_tested_[n], &spread_[n]);
      }
    });
  }

  // The first level: the shared corners of the batch, computed once each (LatticeFeet).
  void centres_with_lattice_feet(const std::vector<Task>& current, size_t begin, size_t end) {
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 16), [&](const tbb::blocked_range<size_t>& r) {
      int32_t hint = -1;
      for (size_t n = r.begin(); n != r.end(); ++n) {
        centre_[n - begin] = query_.closest_point(grid_.center(level_, current[n].voxel), hint);
        hint = centre_[n - begin].triangle;
        spread_tested_[n - begin] = takes_spread_test(grid_, level_, current[n], centre_[n - begin], options_) ? 1 : 0;
      }
    });
    batch_voxels_.clear();
    for (size_t n = begin; n < end; ++n) batch_voxels_.push_back(current[n].voxel);
    const detail::LatticeFeet corners(query_, grid_, level_, batch_voxels_, spread_tested_);
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 16), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t n = r.begin(); n != r.end(); ++n) {
        // Where a point may be salient by radius alone, the flux threshold's object angle.
        const bool small_radius = centre_[n - begin].distance + grid_.circumradius(level_) < salience_.min_radius;
        spread_[n - begin] = spread_tested_[n - begin] != 0 &&
                                     corners.spread(current[n].voxel, small_radius ? spread_angle_ : flux_spread_angle_)
                                 ? 1
                                 : 0;
      }
    });
  }

  const DistanceQuery& query_;
  const VoxelGrid& grid_;
  const DetectOptions& options_;
  const SalienceBounds& salience_;
  const std::vector<Vec3>& directions_;
  detail::SharedLattice& shared_corners_;  // the families' corners, per batch
  const double spread_angle_;
  const double flux_spread_angle_;
  const detail::FinestRules finest_rules_;
  int32_t level_ = 0;
  bool finest_ = false;
  bool block_level_ = false;
  bool families_ = false;
  std::vector<Evaluation> eval_;
  std::vector<ClosestPoint> centre_;
  std::vector<uint8_t> spread_tested_;
  std::vector<uint8_t> spread_;
  std::vector<VoxelIndex> batch_voxels_;
};

DetectResult detect_to_level(const DistanceQuery& query, const VoxelGrid& grid, const DetectOptions& options,
                             const SalienceBounds& salience, const ProgressCallback& progress, int32_t last_level) {
  options.validate();
  const std::vector<Vec3> directions = sphere_directions(options.samples_per_sphere);
  const double mean_area = query.mean_triangle_area();
  DetectResult result;
  result.grid = grid;
  detail::SharedLattice shared_corners;
  LevelPass pass(query, grid, options, salience, directions, shared_corners);
  const int32_t first_level = std::min(options.start_level, grid.finest_level);
  std::vector<Task> current = all_voxels(first_level);
  for (int32_t level = first_level; level <= last_level; ++level) {
    const bool last = level == grid.finest_level || level == last_level;
    const std::string stage = "detect level " + std::to_string(level) + "/" + std::to_string(grid.finest_level);
    DetectLevelStats stats;
    stats.level = level;
    stats.examined = static_cast<int64_t>(current.size());
    std::vector<Task> next;
    pass.begin_level(level, first_level, last_level, mean_area, current.size());
    for (size_t begin = 0; begin < current.size(); begin += kBatch) {
      const size_t end = std::min(current.size(), begin + kBatch);
      pass.evaluate(current, begin, end);
      pass.fold(current, begin, end, stats, result, next);
      if (progress) progress(stage, static_cast<int64_t>(end), static_cast<int64_t>(current.size()));
    }
    result.levels.push_back(stats);
    if (last) {
      result.candidates.level = level;
      break;
    }
    current = std::move(next);  // in families, not sorted (FamilyFeet)
  }
  // The families' order is not voxel order: sort the candidates.
  CandidateVoxels& c = result.candidates;
  sort_by_voxel(c.voxel, c.centre_foot, c.test);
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
