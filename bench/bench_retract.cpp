// Microbenchmark of RETRACT: ns per call on the pairs the pipeline would bisect.
//
// For each medial point of bench_distance_query.cpp's medial set, the resolution-256 voxel
// holding it gives the sphere S = (c, rho); its samples p = c + rho d (the 8 corners, then
// 128 spherical-Fibonacci directions, as in src/sample/medial_points.cpp) are tried in
// order and the first with p and q = p + gamma grad D(p) inside and past the medial
// surface (grad D differs) is kept: one pair per voxel, epsilon = 0.01 h (the default).
//   bvh         retract() without a candidate set: every step queries the whole mesh.
//   candidates  with the voxel's candidate set (radius D(c) + 2 rho) when it has at most
//               192 triangles, else the BVH, as the pipeline does.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "medial/detect/sphere_directions.h"
#include "medial/distance/distance_query.h"
#include "medial/grid/voxel_grid.h"
#include "medial/sample/retract.h"
#include "medial/vec3.h"
#include "bench_fixtures.h"

namespace medial_bench {

namespace {

using medial::CandidateSet;
using medial::ClosestPoint;
using medial::DistanceQuery;
using medial::Vec3;

const int32_t kResolution = kPipelineDefaults.resolution;
const int32_t kRays = kPipelineDefaults.rays_per_voxel;
const double kEpsilonRelVoxel = kPipelineDefaults.epsilon_rel_voxel;

struct Pair {
  Vec3 p;
  ClosestPoint p_foot;
  Vec3 q;
  ClosestPoint q_foot;
  int32_t candidate_set = -1;  // into RetractCase::sets, -1: over the cap
};

struct RetractCase {
  std::vector<Pair> pairs;
  std::vector<CandidateSet> sets;
  double epsilon = 0.0;
  double foot_tolerance = 0.0;
  double slack = 0.0;
};

std::vector<Vec3> sample_directions() {
  std::vector<Vec3> dirs;
  const double s = 1.0 / std::sqrt(3.0);
  for (int corner = 0; corner < 8; ++corner) {
    dirs.push_back({(corner & 4) ? s : -s, (corner & 2) ? s : -s, (corner & 1) ? s : -s});
  }
  const std::vector<Vec3> fib = medial::sphere_directions(kRays);
  dirs.insert(dirs.end(), fib.begin(), fib.end());
  return dirs;
}

RetractCase make_case(const DistanceQuery& query, const std::vector<Vec3>& medial_points) {
  RetractCase rc;
  const medial::VoxelGrid grid = medial::make_voxel_grid(query.bbox(), kResolution);
  rc.epsilon = kEpsilonRelVoxel * grid.voxel_size;
  rc.foot_tolerance = medial::foot_point_tolerance(query);
  rc.slack = medial::retract_slack(query);
  const double rho = grid.circumradius(grid.finest_level);
  const std::vector<Vec3> dirs = sample_directions();
  medial::VoxelIndex previous{-1, -1, -1};
  for (const Vec3& x : medial_points) {
    medial::VoxelIndex v{};
    for (int axis = 0; axis < 3; ++axis) {
      v[axis] = static_cast<int32_t>(std::floor((x[axis] - grid.origin[axis]) / grid.voxel_size));
    }
    if (v == previous) continue;  // one pair per voxel (the points are sorted by voxel)
    previous = v;
    const Vec3 c = grid.center(grid.finest_level, v);
    CandidateSet cs;
    const bool listed = query.candidates(c, query.closest_point(c).distance + 2.0 * rho, kMaxCandidates, cs);
    for (const Vec3& d : dirs) {
      const Vec3 p = c + rho * d;
      const ClosestPoint cp = listed ? query.closest_point(p, cs) : query.closest_point(p);
      if (!cp.inside || !(cp.distance > 0.0)) continue;
      const Vec3 g = (p - cp.point) / cp.distance;
      const double gamma = -2.0 * rho * dot(d, g);
      if (!(gamma > 0.0)) continue;
      const Vec3 q = p + gamma * g;
      const ClosestPoint cq = listed ? query.closest_point(q, cs) : query.closest_point(q);
      if (!cq.inside || !medial::past_medial_surface(cq, q, cp, rc.slack)) continue;
      Pair pair{p, cp, q, cq, -1};
      if (listed) {
        pair.candidate_set = static_cast<int32_t>(rc.sets.size());
        rc.sets.push_back(std::move(cs));
      }
      rc.pairs.push_back(pair);
      break;
    }
  }
  return rc;
}

void retract(benchmark::State& state, const std::string& name, bool use_candidates, bool replayed) {
  const DistanceQuery* query = bench_query(name, state);
  if (!query) return;
  // The harness calls this several times while it sizes the run: build the pairs once.
  static std::map<std::string, RetractCase> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, make_case(*query, *bench_medial_points(name, state))).first;
  const RetractCase& rc = it->second;
  if (rc.pairs.empty()) {
    state.SkipWithError("no RETRACT pair found");
    return;
  }
  const size_t n = rc.pairs.size();
  size_t i = 0;
  double iterations = 0.0;
  int64_t listed = 0;
  const medial::DistanceQuery counted = query->counting_copy();  // its own query counts
  for (auto _ : state) {
    const Pair& pr = rc.pairs[i];
    const CandidateSet* cs =
        use_candidates && pr.candidate_set >= 0 ? &rc.sets[static_cast<size_t>(pr.candidate_set)] : nullptr;
    medial::RetractResult rr =
        replayed ? medial::retract(counted, pr.p, pr.p_foot, pr.q, pr.q_foot, rc.epsilon, rc.foot_tolerance,
                                   rc.slack, cs)
                 : medial::retract_by_bisection(counted, pr.p, pr.p_foot, pr.q, pr.q_foot, rc.epsilon,
                                                rc.foot_tolerance, rc.slack, cs);
    benchmark::DoNotOptimize(rr);
    iterations += rr.iterations;
    listed += cs ? 1 : 0;
    if (++i == n) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["pairs"] = static_cast<double>(n);
  state.counters["bisections"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  const medial::QueryCounts qc = counted.counts();
  state.counters["emptiness_tests"] = benchmark::Counter(static_cast<double>(qc.emptiness_bvh + qc.emptiness_list),
                                                         benchmark::Counter::kAvgIterations);
  state.counters["listed_fraction"] =
      benchmark::Counter(static_cast<double>(listed), benchmark::Counter::kAvgIterations);
}

bool register_all() {
  for (const std::string& name : bench_mesh_names()) {
    // The replayed bisection (retract()) and the plain one (retract_by_bisection()), over
    // the BVH and over the candidate set.
    for (const bool replayed : {true, false}) {
      const std::string kind = replayed ? "" : "_bisection";
      benchmark::RegisterBenchmark(("Retract/" + name + "/bvh" + kind).c_str(), retract, name, false, replayed);
      benchmark::RegisterBenchmark(("Retract/" + name + "/candidates" + kind).c_str(), retract, name, true,
                                   replayed);
    }
  }
  return true;
}

const bool registered = register_all();

}  // namespace

}  // namespace medial_bench
