// The lattice sampler: one candidate list per block, rays from lattice points (our
// design; docs/medial-points.md, "The lattice sampler").
//
// A block is a voxel one level above the finest, flagged by the octree. Its 8 finest
// children, their 27 corners and every ray below lie in the ball (c_B, 3 rho) (rho: the
// finest circumradius; the block's corners are 2 rho from c_B, rays reach rho further), so
// one candidate list (docs/detection.md, "Candidate lists"), radius D(c_B) + 6 rho, serves every closest
// point and emptiness test of the block. Per block that is one BVH range query and a few dozen
// short list scans, where the sphere sampler pays a BVH query per voxel and 136 sphere
// samples per flagged voxel.
//
// Children are classified by the finest level's test of detect_medial_voxels()
// (classify_finest(): outside, prune, crossing, corner spread test), except that where a
// point may be salient by radius alone the spread test takes the final flux threshold's
// object angle instead of the flux; the block itself is pruned here, on its own list. Each sampled child shoots rays along
// grad D from its centre (at most 2 rho far) and its corners (rho; each lattice point once
// per batch of blocks: detect/shared_lattice.h). A ray whose far end q is past the medial
// surface by RETRACT's test is retracted onto its cut point, unless its two end spokes
// predict a non-salient point; the point is certified (certify()) and binned into the
// finest voxel holding it, wherever that is. Each voxel keeps one point (PointChoice).
// Then neighbour-guided rays (fill_holes) reach the voxels next to a sheet that no lattice
// ray did. The cut point of every ray is a true medial point within epsilon, so the
// guarantee is the sphere sampler's; only which points are found differs
// (docs/medial-points.md measures it).
#include "lattice_sampler.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "detect/candidate_cap.h"
#include "detect/classify_finest.h"
#include "detect/corner_feet.h"
#include "detect/shared_lattice.h"
#include "medial/detect/detect_medial_voxels.h"
#include "medial/errors.h"
#include "util/concurrent_key_map.h"
#include "util/morton_code.h"

namespace medial::detail {

namespace {

constexpr size_t kBatch = 1 << 15;
// Distinct lattice points per searched block in a batch's table, about: a block has 27, and
// before the sharing each point was computed 2.3 times on average (the bound stays 27).
constexpr size_t kDistinctLatticePoints = 12;
// Neighbour-guided passes after the lattice rays (fill_holes); each grows the sampled
// sheets by up to one voxel.
constexpr int kFillPasses = 2;

// A certified point with the voxel holding it and the ray it came from.
struct Hit {
  VoxelIndex voxel;
  double rank = 0.0;    // lower is preferred within the voxel: |x - c| - r or -theta (PointChoice)
  uint64_t origin = 0;  // the ray's start on the doubled lattice: tie-break and duplicate test
  Candidate cand;
  bool operator<(const Hit& o) const {
    if (voxel != o.voxel) return voxel < o.voxel;
    if (rank != o.rank) return rank < o.rank;
    return origin < o.origin;
  }
};

// A finest voxel the block flagged, for LatticeSamplerStats::finest and the voxel counts.
struct Flagged {
  VoxelIndex voxel;
  ClosestPoint centre;
  VoxelTest test = VoxelTest::Flux;
  bool sampled = false;  // not rejected by the corner spread test
};

struct BlockOutcome {
  bool block_pruned = false;  // the block itself was pruned (its level's stats change)
  DetectLevelStats stats;
  int64_t interior = 0;
  std::vector<Flagged> flagged;
};

// Doubled-lattice key (cell_key of doubled coordinates): corners have even coordinates,
// voxel centres odd ones.
uint64_t lattice_key(int64_t i2, int64_t j2, int64_t k2) { return cell_key(i2, j2, k2); }

// The finest voxel holding x, if it is in the grid.
bool voxel_of(const VoxelGrid& grid, const Vec3& x, VoxelIndex& v) {
  const int32_t n = int32_t{1} << grid.finest_level;
  for (int axis = 0; axis < 3; ++axis) {
    const auto a = static_cast<size_t>(axis);
    const double t = std::floor((x[axis] - grid.origin[axis]) / grid.voxel_size);
    if (!(t >= -1.0 && t <= n)) return false;
    v[a] = static_cast<int32_t>(t);
    // Division rounding can put x one voxel off: step to the half-open cube holding it.
    if (x[axis] < grid.origin[axis] + v[a] * grid.voxel_size) {
      --v[a];
    } else if (!(x[axis] < grid.origin[axis] + (v[a] + 1) * grid.voxel_size)) {
      ++v[a];
    }
    if (v[a] < 0 || v[a] >= n) return false;
  }
  return true;
}

// Whether the cut point between p and q is clearly not salient, judged before RETRACT from
// the spokes at its two ends (B(p) - p, and B(q) - q, which is the far spoke at the cut
// unless another sheet lies between it and q): half their angle below min_object_angle / 2
// and every point of the ray below min_radius. The factor 2 is the spread test's margin.
bool predicted_not_salient(const Vec3& p, const ClosestPoint& cp, const Vec3& q, const ClosestPoint& cq,
                           double reach, const MedialPointsOptions& options, const Tolerances& tol) {
  if (!cq.inside || !(cq.distance > 0.0)) return false;
  if (!(cp.distance + reach < tol.min_radius)) return false;
  const Vec3 ua = cp.point - p;
  const Vec3 ub = cq.point - q;
  const double theta = 0.5 * std::atan2(norm(cross(ua, ub)), dot(ua, ub));
  return theta < 0.5 * options.min_object_angle;
}

// One ray from p (foot cp) along grad D, at most `reach` far, over `list` when given (it
// must cover the ray): the certified cut point, or none with the reason counted. With
// `skip_predicted`, rays predicted_not_salient() are not retracted.
std::optional<Candidate> ray_cut_point(const DistanceQuery& query, const Vec3& p, const ClosestPoint& cp,
                                       double reach, const CandidateSet* list, bool skip_predicted,
                                       const MedialPointsOptions& options, const Tolerances& tol,
                                       SampleCounts& counts) {
  RejectionCounts& rej = counts.rejected;
  ++counts.rays;
  if (!cp.inside || !(cp.distance > 0.0)) {
    ++rej.sample_outside;
    return std::nullopt;
  }
  const Vec3 g = (p - cp.point) / cp.distance;
  const Vec3 q = p + reach * g;
  const ClosestPoint cq = list ? query.closest_point(q, *list) : query.closest_point(q, cp.triangle);
  // RETRACT's own test at the far end: q is past the medial surface as seen from p.
  if (!past_medial_surface(cq, q, cp, tol.slack)) {
    ++rej.same_gradient;
    return std::nullopt;
  }
  if (skip_predicted && predicted_not_salient(p, cp, q, cq, reach, options, tol)) {
    ++counts.predicted_not_salient;
    return std::nullopt;
  }
  const RetractResult rr = retract(query, p, cp, q, cq, tol.epsilon, tol.foot_tolerance, tol.slack, list);
  ++counts.retractions;
  return certify(rr, options, tol, rej);
}

class BlockSampler {
 public:
  // `shared`: the lattice points of the batch of blocks.
  BlockSampler(const DistanceQuery& query, const VoxelGrid& grid, const MedialPointsOptions& options,
               const Tolerances& tolerances, SharedLattice& shared)
      : query_(query),
        grid_(grid),
        options_(options),
        tol_(tolerances),
        shared_(shared),
        rho_(grid.circumradius(grid.finest_level)),
        lists_pay_(lists_pay(3.0 * rho_, query.mean_triangle_area())),
        rules_(finest_rules(options.detect, SalienceBounds{options.min_object_angle, tolerances.min_radius}, false)) {}

  // The block's 8 children: classified (classify_finest), and the sampled ones' rays shot
  // into `hits`. `search` false: below a pruned voxel, only counted.
  BlockOutcome examine(const VoxelIndex& block, const ClosestPoint& block_foot, bool search, SampleCounts& counts,
                       std::vector<Hit>& hits) {
    listed_ = false;
    if (!search) return count_children(block, block_foot);
    block_ = block;
    hint_ = block_foot.triangle;
    const Vec3 cb = grid_.center(grid_.finest_level - 1, block);
    listed_ = lists_pay_ && query_.candidates(cb, block_foot, 3.0 * rho_, kMaxBlockCandidates, list_);
    if (lists_pay_ && !listed_) ++counts.list_overflows;
    // The octree's prune for the block's ball (c_B, 3 rho), whose list (docs/detection.md, "Candidate lists")
    // this is (detect_medial_blocks leaves it to us); without the list, the BVH's cone test
    // over the same ball, so that the prune holds whatever the tessellation.
    if (options_.detect.prune_non_salient && block_foot.distance + 3.0 * rho_ < tol_.min_radius &&
        (listed_ ? normals_within_cone(query_.face_normals(), list_.triangles, options_.min_object_angle)
                 : query_.normals_within_cone(cb, block_foot, 3.0 * rho_, options_.min_object_angle))) {
      BlockOutcome out;
      if (block_foot.distance >= 3.0 * rho_) {
        out.stats.level = grid_.finest_level;
        out.interior = 8;  // inside and without a salient point: counted whole, as the octree does
      } else {
        out = count_children(block, block_foot);  // crossing: count its children
      }
      out.block_pruned = true;
      return out;
    }
    lattice_.begin(grid_.origin, grid_.voxel_size, block_);
    shot_.fill(false);
    if (shares()) {
      for (int index = 0; index < 27; ++index) shared_.prefetch(corner_key(lattice_.point(index)));
    }
    BlockOutcome out;
    out.stats.level = grid_.finest_level;
    for (int child = 0; child < 8; ++child) examine_child(child, out, counts, hits);
    return out;
  }

 private:
  // Below a pruned voxel: only count the interior children. The children's centres are rho
  // from c_B, so where the ball (c_B, D(c_B)) holds them they share c_B's side.
  BlockOutcome count_children(const VoxelIndex& block, const ClosestPoint& block_foot) {
    BlockOutcome out;
    out.stats.level = grid_.finest_level;
    if (block_foot.distance > rho_ * (1.0 + 1e-9)) {
      out.stats.examined = 8;
      if (!block_foot.inside) {
        out.stats.outside = 8;
        return out;
      }
      out.stats.count_only = 8;
      out.interior = 8;
      return out;
    }
    // One short list (the children's centres are rho from c_B) for the 8 centres: a range
    // query and 8 list scans cost a third of 8 BVH queries.
    const int32_t level = grid_.finest_level;
    const bool listed =
        query_.candidates(grid_.center(level - 1, block), block_foot, rho_, kMaxBlockCandidates, child_list_);
    int32_t hint = block_foot.triangle;
    for (int child = 0; child < 8; ++child) {
      const Vec3 c = grid_.center(level, child_of(block, child));
      const ClosestPoint cc = listed ? query_.closest_point(c, child_list_) : query_.closest_point(c, hint);
      hint = cc.triangle;
      ++out.stats.examined;
      if (!cc.inside) {
        ++out.stats.outside;
        continue;
      }
      ++out.stats.count_only;
      ++out.interior;
    }
    return out;
  }

  // Child `child` of the current block: the finest-level test, then its rays (the centre's,
  // and the corners' not yet shot by this block or, with a list, by another of the batch).
  void examine_child(int child, BlockOutcome& out, SampleCounts& counts, std::vector<Hit>& hits) {
    const VoxelIndex v = child_of(block_, child);
    const Vec3 c = grid_.center(grid_.finest_level, v);
    const FinestVoxel voxel{closest(c), rho_};
    ++out.stats.examined;
    Flagged f;
    auto prunable = [&] { return prunable_child(c, voxel.centre, options_.min_object_angle); };
    const FinestClass verdict = classify_finest(voxel, rules_, prunable, f.test);
    if (verdict == FinestClass::Outside) {
      ++out.stats.outside;
      return;
    }
    ++out.interior;
    if (verdict == FinestClass::Pruned) {
      ++out.stats.pruned;
      return;
    }
    if (f.test == VoxelTest::Crossing) ++out.stats.crossing;
    ++out.stats.flagged;
    f.voxel = v;
    f.centre = voxel.centre;
    // No flux here (rules_.flux_threshold is 0): the spread test stands in for it.
    auto spreads = [&](double max_cos) { return spread(child, max_cos); };
    f.sampled = passes_finest_test(voxel, f.test, rules_, spreads, [] { return 0.0; }) == FinestVerdict::Sample;
    out.flagged.push_back(f);
    if (!f.sampled) return;
    // A centre is rho from c_B: its ray may reach 2 rho and stay in the list's ball.
    shoot(c, voxel.centre, 2.0 * rho_, lattice_key(2 * v[0] + 1, 2 * v[1] + 1, 2 * v[2] + 1), counts, hits);
    for (int corner = 0; corner < 8; ++corner) {
      const int index = family_corner_index(child, corner);
      if (shot_[static_cast<size_t>(index)]) continue;
      shot_[static_cast<size_t>(index)] = true;
      const uint64_t key = corner_key(lattice_.point(index));
      if (shares() && !shared_.claim_ray(key)) continue;  // another block of the batch shot it
      shoot(lattice_.position(index), corner_foot(index), rho_, key, counts, hits);
    }
  }

  ClosestPoint closest(const Vec3& p) {
    if (listed_) return query_.closest_point(p, list_);
    const ClosestPoint cp = query_.closest_point(p, hint_);
    hint_ = cp.triangle;
    return cp;
  }

  static uint64_t corner_key(const VoxelIndex& g) {
    return lattice_key(2 * int64_t{g[0]}, 2 * int64_t{g[1]}, 2 * int64_t{g[2]});
  }

  // Whether the block shares its lattice points' feet and rays with the batch's other
  // blocks: those with a list, and every block where lists do not pay (all of them then ask
  // the BVH). Which block does the work then changes no query count; a block whose list
  // overflowed among listed ones asks the BVH for all its own.
  bool shares() const { return listed_ || !lists_pay_; }

  // B(p) at lattice point g, shared with the batch's other blocks where shares().
  ClosestPoint shared_foot(const Vec3& p, const VoxelIndex& g) {
    if (!shares()) return closest(p);
    return shared_.foot(corner_key(g), p, query_, [this](const Vec3& x) { return closest(x); });
  }

  const ClosestPoint& corner_foot(int index) {
    return lattice_.foot(index, [this](const Vec3& p, const VoxelIndex& g) { return shared_foot(p, g); });
  }

  // The corner spread test of detect_medial_voxels (DetectOptions::corner_spread_rel_angle).
  bool spread(int child, double max_cos) {
    return lattice_.spread(child, max_cos, [this](const Vec3& p, const VoxelIndex& g) { return shared_foot(p, g); });
  }

  // SalienceBounds' prune for the child's ball (c, rho): its list (docs/detection.md, "Candidate lists") is
  // within the block's list, as the prefix up to D(c) + 2 rho + |c - c_B| (a superset, which only
  // makes the cone test stricter). Without the block's list, the child's own; past its cap
  // (or where lists do not pay) the BVH's cone test over the same ball.
  bool prunable_child(const Vec3& c, const ClosestPoint& c_foot, double min_object_angle) {
    const double dc = c_foot.distance;
    if (listed_) {
      const double radius = dc + 2.0 * rho_ + distance(c, list_.center);
      const double padded = radius * (1.0 + 1e-12) + 1e-300;
      const auto end = std::upper_bound(list_.distances.begin(), list_.distances.end(), padded);
      child_triangles_.assign(list_.triangles.begin(), list_.triangles.begin() + (end - list_.distances.begin()));
      return normals_within_cone(query_.face_normals(), child_triangles_, min_object_angle);
    }
    if (lists_pay_ && query_.candidates(c, dc + 2.0 * rho_, kMaxCandidates, child_list_)) {
      return normals_within_cone(query_.face_normals(), child_list_.triangles, min_object_angle);
    }
    return query_.normals_within_cone(c, c_foot, rho_, min_object_angle);
  }

  // One ray from p (foot cp), its cut point binned into the voxel that holds it.
  void shoot(const Vec3& p, const ClosestPoint& cp, double reach, uint64_t origin, SampleCounts& counts,
             std::vector<Hit>& hits) {
    const std::optional<Candidate> cand =
        ray_cut_point(query_, p, cp, reach, listed_ ? &list_ : nullptr, true, options_, tol_, counts);
    if (!cand) return;
    Hit hit;
    if (!voxel_of(grid_, cand->x, hit.voxel)) {
      ++counts.rejected.outside_voxel;
      return;
    }
    hit.origin = origin;
    hit.cand = *cand;
    // No ray order within a voxel here. "first" keeps the ball that holds the largest ball
    // around the voxel's centre, radius r - |x - c|: large balls, and among balls of nearly
    // one radius (a sheet of constant r, where facets make r wiggle) the point nearest the
    // centre, a regular sampling for the curvature's finite differences.
    hit.rank = options_.choice == PointChoice::LargestObjectAngle
                   ? -cand->theta
                   : distance(cand->x, grid_.center(grid_.finest_level, hit.voxel)) - cand->r;
    hits.push_back(hit);
  }

  const DistanceQuery& query_;
  const VoxelGrid& grid_;
  const MedialPointsOptions& options_;
  const Tolerances& tol_;
  SharedLattice& shared_;
  const double rho_;
  const bool lists_pay_;  // whether block lists pay (lists_pay, reach 3 rho)
  const FinestRules rules_;  // the finest-level test's, without a flux
  VoxelIndex block_{};
  CandidateSet list_;
  CandidateSet child_list_;
  std::vector<int32_t> child_triangles_;
  bool listed_ = false;
  int32_t hint_ = -1;
  FamilyLattice lattice_;       // the block's 27 lattice points and their feet
  std::array<bool, 27> shot_{};
};

// Neighbour-guided rays: a voxel next to a point x whose tangent plane (normal N from the
// spokes) crosses it, but that holds no point, probably holds a piece of x's sheet that no
// lattice ray's cut point reached. From y, the voxel centre projected on that plane, a ray
// from y + (rho / 2) U^ (U^ a unit spoke of x) follows grad D back to the sheet near y; it
// is retracted and certified like any other and kept only if it lands in that voxel.
class HoleFiller {
 public:
  HoleFiller(const DistanceQuery& query, const VoxelGrid& grid, const MedialPointsOptions& options,
             const Tolerances& tolerances)
      : query_(query),
        grid_(grid),
        options_(options),
        tol_(tolerances),
        rho_(grid.circumradius(grid.finest_level)),
        lists_pay_(lists_pay(3.5 * rho_, query.mean_triangle_area())) {}

  // Takes the candidate list for the targets in block b (a voxel one level above the
  // finest). Every point fill() queries for a target v in b is within 3.5 rho of c_B:
  // |c_v - c_B| = rho, |y - c_v| <= rho (the plane meets the cube), the start rho / 2
  // further, and the ray at most rho long.
  // `foot`: B(c_B), the octree's (DetectResult::block_feet).
  void begin_block(const VoxelIndex& b, const ClosestPoint& foot, SampleCounts& counts) {
    const Vec3 cb = grid_.center(grid_.finest_level - 1, b);
    hint_ = foot.triangle;
    listed_ = lists_pay_ && query_.candidates(cb, foot, 3.5 * rho_, kMaxBlockCandidates, list_);
    if (lists_pay_ && !listed_) ++counts.list_overflows;
  }

  // A point for voxel v (in the block of the last begin_block()) from the point
  // (x, ua, ub), or none.
  std::optional<Candidate> fill(const VoxelIndex& v, const Vec3& x, const Vec3& normal, const Vec3& ua,
                                const Vec3& ub, SampleCounts& counts) {
    const Vec3 c = grid_.center(grid_.finest_level, v);
    const Vec3 y = c - dot(c - x, normal) * normal;
    const CandidateSet* list = listed_ ? &list_ : nullptr;
    for (const Vec3& spoke : {ua, ub}) {
      const double len = norm(spoke);
      if (!(len > 0.0)) continue;
      const Vec3 p = y + (0.5 * rho_ / len) * spoke;
      const ClosestPoint cp = list ? query_.closest_point(p, *list) : query_.closest_point(p, hint_);
      if (!list) hint_ = cp.triangle;
      const std::optional<Candidate> cand = ray_cut_point(query_, p, cp, rho_, list, false, options_, tol_, counts);
      if (!cand) continue;
      if (!grid_.contains(v, cand->x)) {
        ++counts.rejected.outside_voxel;
        continue;
      }
      return cand;
    }
    return std::nullopt;
  }

 private:
  const DistanceQuery& query_;
  const VoxelGrid& grid_;
  const MedialPointsOptions& options_;
  const Tolerances& tol_;
  const double rho_;
  const bool lists_pay_;  // whether block lists pay (lists_pay, reach 3.5 rho)
  CandidateSet list_;
  bool listed_ = false;
  int32_t hint_ = -1;
};

// A set of voxels for the fill's neighbour tests: one hashed probe where a binary search
// over the sorted voxels takes about 17, for every neighbour of every point the fill
// examines (docs/performance.md, "History").
class VoxelSet {
 public:
  explicit VoxelSet(const std::vector<VoxelIndex>& voxels) {
    map_.reset(voxels.size(), voxels.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, voxels.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t n = r.begin(); n != r.end(); ++n) map_[key(voxels[n])];
    });
  }
  bool contains(const VoxelIndex& v) const { return map_.find(key(v)) != nullptr; }

 private:
  struct Member {
    void clear() {}
  };
  static uint64_t key(const VoxelIndex& v) { return cell_key(v[0], v[1], v[2]); }
  ConcurrentKeyMap<Member> map_;
};

// a += b for the counts a block gives its finest level.
void add_finest(DetectLevelStats& a, const DetectLevelStats& b) {
  a.examined += b.examined;
  a.outside += b.outside;
  a.crossing += b.crossing;
  a.flagged += b.flagged;
  a.pruned += b.pruned;
  a.count_only += b.count_only;
}

// Unit medial normal (U^a - U^b) / |U^a - U^b|, or zero where the spokes nearly agree.
Vec3 spoke_normal(const Vec3& ua, const Vec3& ub) {
  const Vec3 d = ua / norm(ua) - ub / norm(ub);
  const double len = norm(d);
  return len > 0.05 ? d / len : Vec3{};
}

using FillTarget = std::pair<VoxelIndex, uint32_t>;  // (empty voxel, the point whose plane crosses it)

// The fill's targets: each sampled voxel without a point that the tangent plane of a point in
// a neighbouring voxel crosses, once, from its first such neighbour in voxel order.
std::vector<FillTarget> fill_targets(const VoxelGrid& grid, const VoxelSet& sampled_set, const MedialPoints& pts) {
  const int32_t n_side = int32_t{1} << grid.finest_level;
  const double half = 0.5 * grid.voxel_size;
  const VoxelSet with_point(pts.voxel);
  tbb::enumerable_thread_specific<std::vector<FillTarget>> local_targets;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pts.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<FillTarget>& mine = local_targets.local();
    for (size_t n = r.begin(); n != r.end(); ++n) {
      const Vec3 normal = spoke_normal(pts.spoke_a[n], pts.spoke_b[n]);
      if (squared_norm(normal) == 0.0) continue;
      const double reach = half * (std::abs(normal.x) + std::abs(normal.y) + std::abs(normal.z));
      const VoxelIndex& v0 = pts.voxel[n];
      for (int di = -1; di <= 1; ++di)
        for (int dj = -1; dj <= 1; ++dj)
          for (int dk = -1; dk <= 1; ++dk) {
            const VoxelIndex v{v0[0] + di, v0[1] + dj, v0[2] + dk};
            if (v == v0 || v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= n_side || v[1] >= n_side || v[2] >= n_side) {
              continue;
            }
            // The tangent plane at x meets the cube v (|offset| <= half its extent along N).
            if (std::abs(dot(grid.center(grid.finest_level, v) - pts.position[n], normal)) > reach) continue;
            if (with_point.contains(v) || !sampled_set.contains(v)) continue;
            mine.emplace_back(v, static_cast<uint32_t>(n));
          }
    }
  });
  std::vector<FillTarget> targets;
  for (const auto& mine : local_targets) targets.insert(targets.end(), mine.begin(), mine.end());
  tbb::parallel_sort(targets.begin(), targets.end());
  targets.erase(std::unique(targets.begin(), targets.end(), [](const auto& a, const auto& b) { return a.first == b.first; }),
                targets.end());
  return targets;
}

// A point for each target (or none), the targets taken by block, each block's in voxel
// order: one candidate list per block. `detect`: the blocks (sorted).
std::vector<std::optional<Candidate>> fill_targets_by_block(const DistanceQuery& query, const DetectResult& detect,
                                                            const MedialPointsOptions& options,
                                                            const Tolerances& tolerances,
                                                            const std::vector<FillTarget>& targets,
                                                            const MedialPoints& pts, SampleCounts& counts) {
  const CandidateVoxels& blocks = detect.candidates;
  auto block_of = [](const VoxelIndex& v) { return VoxelIndex{v[0] >> 1, v[1] >> 1, v[2] >> 1}; };
  std::vector<uint32_t> order(targets.size());
  for (size_t t = 0; t < order.size(); ++t) order[t] = static_cast<uint32_t>(t);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return block_of(targets[a].first) < block_of(targets[b].first); });
  std::vector<size_t> group_begin;
  for (size_t k = 0; k < order.size(); ++k) {
    if (k == 0 || block_of(targets[order[k]].first) != block_of(targets[order[k - 1]].first)) group_begin.push_back(k);
  }
  group_begin.push_back(order.size());
  std::vector<std::optional<Candidate>> found(targets.size());
  tbb::enumerable_thread_specific<SampleCounts> local_counts;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, group_begin.size() - 1, 8), [&](const tbb::blocked_range<size_t>& r) {
    HoleFiller filler(query, detect.grid, options, tolerances);
    SampleCounts& local = local_counts.local();
    for (size_t g = r.begin(); g != r.end(); ++g) {
      // A sampled voxel's block is one of the candidate blocks.
      const VoxelIndex block = block_of(targets[order[group_begin[g]]].first);
      const auto at = std::lower_bound(blocks.voxel.begin(), blocks.voxel.end(), block);
      if (at == blocks.voxel.end() || *at != block) throw NumericalError("fill target outside the blocks (a bug)");
      filler.begin_block(block, blocks.centre_foot[static_cast<size_t>(at - blocks.voxel.begin())], local);
      for (size_t k = group_begin[g]; k < group_begin[g + 1]; ++k) {
        const size_t t = order[k];
        const uint32_t n = targets[t].second;
        found[t] = filler.fill(targets[t].first, pts.position[n], spoke_normal(pts.spoke_a[n], pts.spoke_b[n]),
                               pts.spoke_a[n], pts.spoke_b[n], local);
      }
    }
  });
  for (const SampleCounts& c : local_counts) add(counts, c);
  return found;
}

// Adds points to empty voxels next to existing ones (HoleFiller), kFillPasses times.
// `sampled`: the voxels the blocks sampled (sorted); only they are filled, since a voxel that
// the spread test rejected holds no salient sheet by the same test. `detect`: the blocks
// (sorted), whose centres' feet start the fill's lists.
void fill_holes(const DistanceQuery& query, const DetectResult& detect, const MedialPointsOptions& options,
                const Tolerances& tolerances, const std::vector<VoxelIndex>& sampled, MedialPoints& pts,
                SampleCounts& counts, int64_t& filled) {
  const VoxelSet sampled_set(sampled);
  for (int pass = 0; pass < kFillPasses; ++pass) {
    const std::vector<FillTarget> targets = fill_targets(detect.grid, sampled_set, pts);
    if (targets.empty()) break;
    const std::vector<std::optional<Candidate>> found =
        fill_targets_by_block(query, detect, options, tolerances, targets, pts, counts);
    // Merge the new points in voxel order.
    MedialPoints merged;
    size_t a = 0;
    int64_t added = 0;
    auto push_old = [&](size_t n) {
      append(merged, {pts.position[n], pts.radius[n], pts.object_angle[n], pts.spoke_a[n], pts.spoke_b[n]},
             pts.voxel[n]);
    };
    for (size_t t = 0; t < targets.size(); ++t) {
      if (!found[t]) continue;
      while (a < pts.size() && pts.voxel[a] < targets[t].first) push_old(a++);
      append(merged, *found[t], targets[t].first);
      ++added;
    }
    while (a < pts.size()) push_old(a++);
    pts = std::move(merged);
    filled += added;
    if (added == 0) break;
  }
}

}  // namespace

// v.resize(n), with the pages of new storage first touched by every thread: fresh memory
// faults in (and is zeroed by the kernel) at its first write, which a serial resize does on
// one core while the others wait (docs/performance.md, "History"). The storage is the
// allocator's before resize() constructs the elements in it.
template <typename T>
void resize_touched(std::vector<T>& v, size_t n) {
  if (n <= v.size()) {
    v.resize(n);
    return;
  }
  v.reserve(n);
  auto* bytes = reinterpret_cast<volatile unsigned char*>(v.data());
  const size_t used = v.size() * sizeof(T), end = n * sizeof(T);
  constexpr size_t kPage = 4096;
  tbb::parallel_for(tbb::blocked_range<size_t>(used / kPage, (end + kPage - 1) / kPage, 64),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t page = r.begin(); page != r.end(); ++page) {
                        const size_t at = std::max(page * kPage, used);
                        if (at < end) bytes[at] = 0;
                      }
                    });
  v.resize(n);
}

namespace {

// Per thread: the finest level's counts (integer sums, the same in any order), the blocks
// pruned here, and the flagged voxels, sorted into voxel order afterwards. Nothing is
// folded serially per block.
struct BlockTotals {
  DetectLevelStats stats;
  int64_t interior = 0;
  int64_t blocks_pruned = 0;
  std::vector<Flagged> flagged;
};

// The blocks' indices, each batch of kBatch (in voxel order) sorted by the Morton codes of
// its voxels (distinct voxels: distinct codes). Consecutive blocks then lie near each other
// in every direction, so that a thread's next queries walk BVH nodes and leaves it has just
// read. The batches keep their blocks, so the same lattice points are shared; the order
// only changes which block of a batch computes a shared point first, never the point's
// result, so no output depends on it.
std::vector<uint32_t> morton_order(const std::vector<VoxelIndex>& voxels) {
  std::vector<std::pair<uint64_t, uint32_t>> keyed(voxels.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, voxels.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t n = r.begin(); n != r.end(); ++n) {
      const VoxelIndex& v = voxels[n];
      keyed[n] = {detail::morton_code(static_cast<uint64_t>(v[0]), static_cast<uint64_t>(v[1]),
                                      static_cast<uint64_t>(v[2])),
                  static_cast<uint32_t>(n)};
    }
  });
  for (size_t begin = 0; begin < keyed.size(); begin += kBatch) {
    const auto first = keyed.begin() + static_cast<std::ptrdiff_t>(begin);
    tbb::parallel_sort(first, first + static_cast<std::ptrdiff_t>(std::min(kBatch, keyed.size() - begin)));
  }
  std::vector<uint32_t> order(voxels.size());
  for (size_t n = 0; n < order.size(); ++n) order[n] = keyed[n].second;
  return order;
}

// Every block examined (BlockSampler), in batches for the progress line and the sharing.
void examine_blocks(const DistanceQuery& query, const MedialPointsOptions& options, const Tolerances& tolerances,
                    const ProgressCallback& progress, const DetectResult& detect,
                    tbb::enumerable_thread_specific<SampleCounts>& counts,
                    tbb::enumerable_thread_specific<BlockTotals>& totals,
                    tbb::enumerable_thread_specific<std::vector<Hit>>& local_hits) {
  const CandidateVoxels& blocks = detect.candidates;
  const size_t n_blocks = blocks.size();
  const std::vector<uint32_t> order = morton_order(blocks.voxel);
  // Shared per batch: a point shared with a block of the next batch is done twice, the same
  // in every run, and the table stays small.
  SharedLattice shared;
  for (size_t begin = 0; begin < n_blocks; begin += kBatch) {
    const size_t end = std::min(n_blocks, begin + kBatch);
    const size_t searched = static_cast<size_t>(
        std::count_if(order.begin() + static_cast<std::ptrdiff_t>(begin), order.begin() + static_cast<std::ptrdiff_t>(end),
                      [&](uint32_t b) { return blocks.test[b] != VoxelTest::CountOnly; }));
    shared.reset(27 * searched, kDistinctLatticePoints * searched);
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 4), [&](const tbb::blocked_range<size_t>& r) {
      BlockSampler sampler(query, detect.grid, options, tolerances, shared);
      SampleCounts& local = counts.local();
      BlockTotals& t = totals.local();
      std::vector<Hit>& hits = local_hits.local();
      for (size_t i = r.begin(); i != r.end(); ++i) {
        const size_t n = order[i];
        const BlockOutcome o = sampler.examine(blocks.voxel[n], blocks.centre_foot[n],
                                               blocks.test[n] != VoxelTest::CountOnly, local, hits);
        t.blocks_pruned += o.block_pruned ? 1 : 0;
        add_finest(t.stats, o.stats);
        t.interior += o.interior;
        t.flagged.insert(t.flagged.end(), o.flagged.begin(), o.flagged.end());
      }
    });
    if (progress) progress("sample blocks", static_cast<int64_t>(end), static_cast<int64_t>(n_blocks));
  }
}

// The threads' totals summed into `stats`, and their flagged voxels in voxel order (through
// 16-byte keys, cell_key: every voxel is flagged by one block at most), gathered in parallel
// into `finest`, with each one's `sampled` flag.
void gather_finest(tbb::enumerable_thread_specific<BlockTotals>& totals, int32_t finest_level,
                   LatticeSamplerStats& stats, std::vector<uint8_t>& sampled) {
  stats.finest_level = DetectLevelStats{};
  stats.finest_level.level = finest_level;
  std::vector<const Flagged*> sources;
  for (const BlockTotals& t : totals) {
    stats.blocks_pruned += t.blocks_pruned;
    add_finest(stats.finest_level, t.stats);
    stats.finest_interior_voxels += t.interior;
    for (const Flagged& f : t.flagged) sources.push_back(&f);
  }
  const size_t n_flagged = sources.size();
  std::vector<std::pair<uint64_t, const Flagged*>> order(n_flagged);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n_flagged, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) {
      const VoxelIndex& v = sources[k]->voxel;
      order[k] = {cell_key(v[0], v[1], v[2]), sources[k]};
    }
  });
  std::vector<const Flagged*>().swap(sources);
  tbb::parallel_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  CandidateVoxels& finest = stats.finest;
  finest.level = finest_level;
  resize_touched(finest.voxel, n_flagged);
  resize_touched(finest.centre_foot, n_flagged);
  resize_touched(finest.test, n_flagged);
  sampled.assign(n_flagged, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n_flagged, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) {
      const Flagged& f = *order[k].second;
      finest.voxel[k] = f.voxel;
      finest.centre_foot[k] = f.centre;
      finest.test[k] = f.test;
      sampled[k] = f.sampled ? 1 : 0;
    }
  });
  std::vector<std::pair<uint64_t, const Flagged*>>().swap(order);
  totals.clear();
}

// One point per voxel from the threads' hits, sorted by voxel, preference and origin: the
// same whatever the threads did. A lattice point on a face shared by two blocks is shot by
// both, with identical results. Pointers are sorted, not the 120-byte hits: no serial copy
// of every hit.
void keep_points(tbb::enumerable_thread_specific<std::vector<Hit>>& local_hits, MedialPoints& pts,
                 int64_t& not_kept) {
  std::vector<const Hit*> hits;
  for (const std::vector<Hit>& h : local_hits) {
    for (const Hit& hit : h) hits.push_back(&hit);
  }
  tbb::parallel_sort(hits.begin(), hits.end(), [](const Hit* a, const Hit* b) { return *a < *b; });
  for (size_t e = 0; e < hits.size(); ++e) {
    if (e > 0 && hits[e]->voxel == hits[e - 1]->voxel) {
      if (hits[e]->origin != hits[e - 1]->origin) ++not_kept;
      continue;
    }
    append(pts, hits[e]->cand, hits[e]->voxel);
  }
  std::vector<const Hit*>().swap(hits);
  local_hits.clear();
}

}  // namespace

void sample_lattice_blocks(const DistanceQuery& query, const MedialPointsOptions& options,
                           const Tolerances& tolerances, const ProgressCallback& progress,
                           MedialPointsResult& result, tbb::enumerable_thread_specific<SampleCounts>& counts) {
  const DetectResult& detect = result.detect;
  LatticeSamplerStats& stats = result.lattice;
  tbb::enumerable_thread_specific<BlockTotals> totals;
  tbb::enumerable_thread_specific<std::vector<Hit>> local_hits;
  examine_blocks(query, options, tolerances, progress, detect, counts, totals, local_hits);
  std::vector<uint8_t> sampled_flag;
  gather_finest(totals, detect.grid.finest_level, stats, sampled_flag);
  MedialPoints& pts = result.points;
  keep_points(local_hits, pts, stats.not_kept);

  const CandidateVoxels& finest = stats.finest;
  const auto t_fill = std::chrono::steady_clock::now();
  const QueryCounts q_fill = query.counts();
  std::vector<VoxelIndex> sampled;
  for (size_t k = 0; k < finest.size(); ++k) {
    if (sampled_flag[k]) sampled.push_back(finest.voxel[k]);
  }
  fill_holes(query, detect, options, tolerances, sampled, pts, counts.local(), stats.filled_voxels);
  stats.fill_queries = query.counts() - q_fill;
  stats.fill_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_fill).count();
  // Sampled voxels that kept no point (a point may also land in a voxel not flagged).
  size_t next = 0;
  for (size_t k = 0; k < finest.size(); ++k) {
    if (!sampled_flag[k]) {
      ++result.low_spread_voxels;
      continue;
    }
    const VoxelIndex& v = finest.voxel[k];
    while (next < pts.voxel.size() && pts.voxel[next] < v) ++next;
    if (next == pts.voxel.size() || pts.voxel[next] != v) ++result.voxels_without_point;
  }
}

namespace {

class LatticeSampler final : public PointSampler {
 public:
  DetectResult detect(const DistanceQuery& query, const VoxelGrid& grid, const MedialPointsOptions& options,
                      const SalienceBounds& salience, const ProgressCallback& progress) const override {
    DetectOptions detect = options.detect;
    detect.start_level = std::min(detect.start_level, grid.finest_level - 1);
    return detect_medial_blocks(query, grid, detect, salience, progress);
  }
  void sample(const DistanceQuery& query, const MedialPointsOptions& options, const Tolerances& tolerances,
              const ProgressCallback& progress, MedialPointsResult& result,
              tbb::enumerable_thread_specific<SampleCounts>& counts) const override {
    sample_lattice_blocks(query, options, tolerances, progress, result, counts);
  }
};

}  // namespace

const PointSampler& lattice_sampler() {
  static const LatticeSampler sampler;
  return sampler;
}

}  // namespace medial::detail
