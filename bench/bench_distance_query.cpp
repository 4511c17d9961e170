// Microbenchmarks of DistanceQuery: ns per query near the medial surface and near the
// boundary, on data/spot.obj and (when ../shared/data/meshes/venus.off exists) venus.
//
// Point sets, each at most kMaxPoints, sorted by their finest voxel (i, j, k) as
// find_medial_points() visits them, so that "previous query's triangle" hints are as
// coherent as in the pipeline:
//   medial    shrinking-ball points: from a triangle's centroid along its inward normal,
//             the largest ball tangent there that stays empty (bisection to 1e-6 L); two
//             or more triangles are (nearly) equidistant, the BVH's hardest case.
//   boundary  mesh vertices moved inward by 1e-3 L along the area-weighted vertex normal.
// L is the longest bounding-box side. Candidate sets are those of the pipeline: the
// resolution-256 voxel (c, rho) holding the point, radius D(c) + 2 rho, at most 192
// triangles (src/detect/candidate_cap.h).
//
// bench_retract.cpp reuses the meshes and the medial points through bench_query() and
// bench_medial_points() (declared there: the benchmark is two files and no header).
#include "bench_fixtures.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "distance/triangle_lanes.h"
#include "medial/detect/detect_medial_voxels.h"
#include "medial/distance/distance_query.h"
#include "medial/grid/voxel_grid.h"
#include "medial/mesh/read_mesh.h"
#include "medial/mesh/validate_mesh.h"
#include "medial/vec3.h"

namespace medial_bench {

namespace {

using medial::CandidateSet;
using medial::ClosestPoint;
using medial::DistanceQuery;
using medial::Vec3;
using medial::VoxelIndex;

constexpr size_t kMaxPoints = 4096;
const int32_t kResolution = kPipelineDefaults.resolution;

std::string mesh_path(const std::string& name) {
  if (name == "spot") return MEDIAL_SOURCE_DIR "/data/spot.obj";
  return MEDIAL_SOURCE_DIR "/../shared/data/meshes/" + name + ".off";
}

// One point with what the benchmarks query it with.
struct QueryPoint {
  Vec3 p;
  double distance = 0.0;     // D(p)
  VoxelIndex voxel{};        // the resolution-256 voxel holding p
  Vec3 centre;               // its centre c
  double centre_distance = 0.0;  // D(c)
  int32_t candidate_set = -1;    // index into PointSet::sets, -1 when over kMaxCandidates
};

struct PointSet {
  std::vector<QueryPoint> points;
  std::vector<CandidateSet> sets;
};

struct BenchMesh {
  std::unique_ptr<DistanceQuery> query;
  medial::VoxelGrid grid;  // resolution 256
  PointSet medial;
  PointSet boundary;
  std::vector<Vec3> medial_positions;  // medial.points[n].p
};

std::vector<size_t> strided(size_t n) {
  const size_t step = std::max<size_t>(1, n / kMaxPoints);
  std::vector<size_t> out;
  for (size_t i = 0; i < n && out.size() < kMaxPoints; i += step) out.push_back(i);
  return out;
}

Vec3 face_normal(const medial::TriangleMesh& mesh, size_t f) {
  const auto& t = mesh.triangles[f];
  const Vec3& a = mesh.vertices[t[0]];
  return cross(mesh.vertices[t[1]] - a, mesh.vertices[t[2]] - a);  // length 2 * area
}

// The centre of the largest empty ball tangent to triangle f at its centroid, inside.
bool shrinking_ball_point(const DistanceQuery& query, size_t f, Vec3& out) {
  const medial::TriangleMesh& mesh = query.mesh();
  const Vec3 n = face_normal(mesh, f);
  if (!(norm(n) > 0.0)) return false;
  const Vec3 inward = -normalized(n);
  const auto& t = mesh.triangles[f];
  const Vec3 b = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0;
  const double L = query.bbox().longest_side();
  double lo = 0.0;
  double hi = L;
  // Tangent balls at b are nested, so "still empty" is monotone in the radius.
  while (hi - lo > 1e-6 * L) {
    const double r = 0.5 * (lo + hi);
    if (query.closer_than(b + r * inward, r * (1.0 - 1e-9))) {
      hi = r;
    } else {
      lo = r;
    }
  }
  if (!(lo > 1e-3 * L)) return false;  // a sliver sheet at the surface: not what we want
  out = b + lo * inward;
  return query.closest_point(out).inside;
}

PointSet make_point_set(const DistanceQuery& query, const medial::VoxelGrid& grid, const std::vector<Vec3>& ps) {
  PointSet set;
  for (const Vec3& p : ps) {
    QueryPoint qp;
    qp.p = p;
    qp.distance = query.closest_point(p).distance;
    for (int axis = 0; axis < 3; ++axis) {
      qp.voxel[axis] = static_cast<int32_t>(std::floor((p[axis] - grid.origin[axis]) / grid.voxel_size));
    }
    if (!grid.contains(qp.voxel, p)) continue;  // rounding at a voxel face: rare, drop it
    qp.centre = grid.center(grid.finest_level, qp.voxel);
    qp.centre_distance = query.closest_point(qp.centre).distance;
    set.points.push_back(qp);
  }
  std::sort(set.points.begin(), set.points.end(),
            [](const QueryPoint& a, const QueryPoint& b) { return a.voxel < b.voxel; });
  const double rho = grid.circumradius(grid.finest_level);
  for (QueryPoint& qp : set.points) {
    CandidateSet cs;
    if (query.candidates(qp.centre, qp.centre_distance + 2.0 * rho, kMaxCandidates, cs)) {
      qp.candidate_set = static_cast<int32_t>(set.sets.size());
      set.sets.push_back(std::move(cs));
    }
  }
  return set;
}

std::unique_ptr<BenchMesh> load(const std::string& name) {
  auto bm = std::make_unique<BenchMesh>();
  // venus has 44 self-intersecting pairs (docs/validation.md): accepted, as table1.py does.
  medial::PrepareOptions options;
  options.allow_self_intersections = true;
  medial::PreparedMesh prepared = medial::prepare_mesh(medial::read_mesh(mesh_path(name)).mesh, options);
  bm->query = std::make_unique<DistanceQuery>(prepared.mesh);
  const DistanceQuery& query = *bm->query;
  const medial::TriangleMesh& mesh = query.mesh();
  bm->grid = medial::make_voxel_grid(query.bbox(), kResolution);

  std::vector<Vec3> medial_points;
  for (size_t f : strided(mesh.triangles.size())) {
    Vec3 x;
    if (shrinking_ball_point(query, f, x)) medial_points.push_back(x);
  }
  bm->medial = make_point_set(query, bm->grid, medial_points);
  for (const QueryPoint& qp : bm->medial.points) bm->medial_positions.push_back(qp.p);

  std::vector<Vec3> normals(mesh.vertices.size());
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Vec3 n = face_normal(mesh, f);
    for (int32_t v : mesh.triangles[f]) normals[v] += n;
  }
  const double offset = 1e-3 * query.bbox().longest_side();
  std::vector<Vec3> boundary_points;
  for (size_t v : strided(mesh.vertices.size())) {
    if (norm(normals[v]) > 0.0) boundary_points.push_back(mesh.vertices[v] - offset * normalized(normals[v]));
  }
  bm->boundary = make_point_set(query, bm->grid, boundary_points);
  return bm;
}

// The mesh `name` ("spot", "venus") with its point sets, loaded on first use; nullptr
// (after SkipWithError) when it cannot be read.
const BenchMesh* bench_mesh(const std::string& name, benchmark::State& state) {
  static std::map<std::string, std::unique_ptr<BenchMesh>> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    std::unique_ptr<BenchMesh> bm;
    try {
      bm = load(name);
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      return nullptr;
    }
    it = cache.emplace(name, std::move(bm)).first;
  }
  return it->second.get();
}

}  // namespace

const medial::DistanceQuery* bench_query(const std::string& name, benchmark::State& state) {
  const BenchMesh* bm = bench_mesh(name, state);
  return bm ? bm->query.get() : nullptr;
}

const std::vector<medial::Vec3>* bench_medial_points(const std::string& name, benchmark::State& state) {
  const BenchMesh* bm = bench_mesh(name, state);
  return bm ? &bm->medial_positions : nullptr;
}

// The meshes to benchmark: spot always, venus when the shared data is there.
std::vector<std::string> bench_mesh_names() {
  std::vector<std::string> names{"spot"};
  if (std::filesystem::exists(mesh_path("venus"))) names.push_back("venus");
  return names;
}

namespace {

enum class Which { Medial, Boundary };

const PointSet* point_set(const std::string& name, Which which, benchmark::State& state) {
  const BenchMesh* bm = bench_mesh(name, state);
  if (!bm) return nullptr;
  const PointSet& set = which == Which::Medial ? bm->medial : bm->boundary;
  if (set.points.empty()) {
    state.SkipWithError("no query points");
    return nullptr;
  }
  return &set;
}

void finish(benchmark::State& state, const PointSet& set) {
  state.SetItemsProcessed(state.iterations());
  state.counters["points"] = static_cast<double>(set.points.size());
}

void closest_point(benchmark::State& state, const std::string& name, Which which) {
  const PointSet* set = point_set(name, which, state);
  if (!set) return;
  const DistanceQuery& query = *bench_mesh(name, state)->query;
  const size_t n = set->points.size();
  size_t i = 0;
  for (auto _ : state) {
    ClosestPoint cp = query.closest_point(set->points[i].p);
    benchmark::DoNotOptimize(cp);
    if (++i == n) i = 0;
  }
  finish(state, *set);
}

void closest_point_hint(benchmark::State& state, const std::string& name, Which which) {
  const PointSet* set = point_set(name, which, state);
  if (!set) return;
  const DistanceQuery& query = *bench_mesh(name, state)->query;
  const size_t n = set->points.size();
  size_t i = 0;
  int32_t hint = -1;
  for (auto _ : state) {
    ClosestPoint cp = query.closest_point(set->points[i].p, hint);
    hint = cp.triangle;
    benchmark::DoNotOptimize(cp);
    if (++i == n) i = 0;
  }
  finish(state, *set);
}

// The points whose voxel's candidate set is within the cap (the pipeline falls back to the
// BVH for the rest); none, with the case skipped, when there is no such point.
std::vector<const QueryPoint*> listed_points(const PointSet& set, benchmark::State& state) {
  std::vector<const QueryPoint*> listed;
  for (const QueryPoint& qp : set.points)
    if (qp.candidate_set >= 0) listed.push_back(&qp);
  if (listed.empty()) state.SkipWithError("no candidate set within the cap");
  return listed;
}

// Over the points whose voxel's candidate set is within the cap.
void closest_point_candidates(benchmark::State& state, const std::string& name, Which which) {
  const PointSet* set = point_set(name, which, state);
  if (!set) return;
  const DistanceQuery& query = *bench_mesh(name, state)->query;
  const std::vector<const QueryPoint*> listed = listed_points(*set, state);
  if (listed.empty()) return;
  const size_t n = listed.size();
  size_t i = 0;
  double triangles = 0.0;
  for (auto _ : state) {
    const CandidateSet& cs = set->sets[static_cast<size_t>(listed[i]->candidate_set)];
    ClosestPoint cp = query.closest_point(listed[i]->p, cs);
    benchmark::DoNotOptimize(cp);
    triangles += static_cast<double>(cs.size());
    if (++i == n) i = 0;
  }
  finish(state, *set);
  state.counters["listed_fraction"] = static_cast<double>(n) / static_cast<double>(set->points.size());
  state.counters["set_size"] = benchmark::Counter(triangles, benchmark::Counter::kAvgIterations);
}

// radius = (1 - 1e-9) D(p): no triangle is closer, so the whole ball is searched (the near
// side of RETRACT's test; exactly D(p) is not used because closer_than squares the radius,
// and sqrt-then-square rounds below D^2 for about a quarter of the points). radius =
// 1.01 D(p): the first triangle found ends it.
void closer_than(benchmark::State& state, const std::string& name, Which which, double radius_rel_distance) {
  const PointSet* set = point_set(name, which, state);
  if (!set) return;
  const DistanceQuery& query = *bench_mesh(name, state)->query;
  const size_t n = set->points.size();
  size_t i = 0;
  int64_t hits = 0;
  for (auto _ : state) {
    const QueryPoint& qp = set->points[i];
    const bool hit = query.closer_than(qp.p, radius_rel_distance * qp.distance);
    hits += hit ? 1 : 0;
    if (++i == n) i = 0;
  }
  finish(state, *set);
  state.counters["hit_fraction"] =
      benchmark::Counter(static_cast<double>(hits), benchmark::Counter::kAvgIterations);
}

void candidates(benchmark::State& state, const std::string& name, Which which) {
  const PointSet* set = point_set(name, which, state);
  if (!set) return;
  const BenchMesh& bm = *bench_mesh(name, state);
  const double rho = bm.grid.circumradius(bm.grid.finest_level);
  const size_t n = set->points.size();
  size_t i = 0;
  CandidateSet out;
  double triangles = 0.0;
  int64_t overflows = 0;
  for (auto _ : state) {
    const QueryPoint& qp = set->points[i];
    if (bm.query->candidates(qp.centre, qp.centre_distance + 2.0 * rho, kMaxCandidates, out)) {
      triangles += static_cast<double>(out.size());
    } else {
      ++overflows;
    }
    benchmark::DoNotOptimize(out.triangles.data());
    if (++i == n) i = 0;
  }
  finish(state, *set);
  state.counters["overflow_fraction"] =
      benchmark::Counter(static_cast<double>(overflows), benchmark::Counter::kAvgIterations);
  // Mean over the sets within the cap (an overflow returns no set).
  const double built = static_cast<double>(state.iterations()) - static_cast<double>(overflows);
  state.counters["set_size"] = built > 0.0 ? triangles / built : 0.0;
}

// The prune's cone test (docs/detection.md, "Prune") for a block's ball (c, 3 rho) around
// each point's voxel centre, theta_min = 0.3: over the BVH (DistanceQuery::normals_within_cone,
// whole children accepted by their normal cones) or, `list`, by building the block's
// witness-tested list (cap kMaxBlockCandidates) and testing its normals. Near the boundary
// most balls pass (every triangle is visited or accepted); near the medial surface the
// walk stops at the first normal outside the cone.
void cone_test(benchmark::State& state, const std::string& name, Which which, bool list) {
  const PointSet* set = point_set(name, which, state);
  if (!set) return;
  const BenchMesh& bm = *bench_mesh(name, state);
  const double reach = 3.0 * bm.grid.circumradius(bm.grid.finest_level);
  const double theta_min = 0.3;
  std::vector<ClosestPoint> feet;
  for (const QueryPoint& qp : set->points) feet.push_back(bm.query->closest_point(qp.centre));
  const size_t n = set->points.size();
  size_t i = 0;
  int64_t within = 0;
  CandidateSet out;
  for (auto _ : state) {
    const Vec3& c = set->points[i].centre;
    bool pass = false;
    if (list) {
      pass = bm.query->candidates(c, feet[i], reach, medial::detail::kMaxBlockCandidates, out) &&
             medial::normals_within_cone(bm.query->face_normals(), out.triangles, theta_min);
    } else {
      pass = bm.query->normals_within_cone(c, feet[i], reach, theta_min);
    }
    within += pass ? 1 : 0;
    if (++i == n) i = 0;
  }
  finish(state, *set);
  state.counters["within_fraction"] =
      benchmark::Counter(static_cast<double>(within), benchmark::Counter::kAvgIterations);
}

// Exact point-triangle tests as the list scans make them: every triangle of each medial
// point's candidate set, one at a time (closest_point_on_triangle, the scalar test) or four
// at a time in the lanes (src/distance/triangle_lanes.h; "portable", or the build this CPU
// runs). Items are triangles, so items_per_second is the price of one test.
enum class TriangleKernel { Scalar, PortableLanes, Lanes };

void triangle_tests(benchmark::State& state, const std::string& name, TriangleKernel kernel) {
  const PointSet* set = point_set(name, Which::Medial, state);
  if (!set) return;
  const medial::TriangleMesh& mesh = bench_mesh(name, state)->query->mesh();
  std::vector<const QueryPoint*> listed = listed_points(*set, state);
  if (listed.empty()) return;
  // The pipeline scans a block's list dozens of times while it is in cache: 4096 sets of
  // 136 bytes an entry would measure memory instead. A few sets, repeated, would let the
  // branch predictor learn the scalar test's branches. 512 sets (a few MB, in L3) do
  // neither.
  if (listed.size() > 512) listed.resize(512);
  const medial::detail::LaneKernels& lanes =
      kernel == TriangleKernel::PortableLanes ? medial::detail::portable_lane_kernels() : medial::detail::lane_kernels();
  std::vector<double> d2;
  size_t i = 0;
  int64_t triangles = 0;
  for (auto _ : state) {
    const QueryPoint& qp = *listed[i];
    const CandidateSet& cs = set->sets[static_cast<size_t>(qp.candidate_set)];
    if (kernel == TriangleKernel::Scalar) {
      double sum = 0.0;
      for (const int32_t t : cs.triangles) {
        const auto& f = mesh.triangles[static_cast<size_t>(t)];
        sum += squared_norm(medial::closest_point_on_triangle(qp.p, mesh.vertices[static_cast<size_t>(f[0])],
                                                              mesh.vertices[static_cast<size_t>(f[1])],
                                                              mesh.vertices[static_cast<size_t>(f[2])])
                                .point -
                            qp.p);
      }
      benchmark::DoNotOptimize(sum);
    } else {
      const size_t groups = cs.lanes.size() / medial::detail::kGroupDoubles;
      d2.resize(groups * medial::detail::kLanes);
      lanes.squared_distances(qp.p, cs.lanes.data(), groups, d2.data());
      benchmark::DoNotOptimize(d2.data());
    }
    triangles += static_cast<int64_t>(cs.size());
    if (++i == listed.size()) i = 0;
  }
  state.SetItemsProcessed(triangles);
  if (kernel == TriangleKernel::Lanes) state.SetLabel(lanes.name);
}

bool register_all() {
  for (const std::string& name : bench_mesh_names()) {
    for (Which which : {Which::Medial, Which::Boundary}) {
      const std::string suffix = "/" + name + (which == Which::Medial ? "/medial" : "/boundary");
      benchmark::RegisterBenchmark(("DistanceQuery/closest_point" + suffix).c_str(), closest_point, name, which);
      benchmark::RegisterBenchmark(("DistanceQuery/closest_point_hint" + suffix).c_str(), closest_point_hint, name,
                                   which);
      benchmark::RegisterBenchmark(("DistanceQuery/closest_point_candidates" + suffix).c_str(),
                                   closest_point_candidates, name, which);
      benchmark::RegisterBenchmark(("DistanceQuery/closer_than_miss" + suffix).c_str(), closer_than, name, which,
                                   1.0 - 1e-9);
      benchmark::RegisterBenchmark(("DistanceQuery/closer_than_hit" + suffix).c_str(), closer_than, name, which,
                                   1.01);
      benchmark::RegisterBenchmark(("DistanceQuery/candidates" + suffix).c_str(), candidates, name, which);
      benchmark::RegisterBenchmark(("DistanceQuery/cone_test" + suffix).c_str(), cone_test, name, which, false);
      benchmark::RegisterBenchmark(("DistanceQuery/cone_test_list" + suffix).c_str(), cone_test, name, which, true);
    }
    benchmark::RegisterBenchmark(("TriangleTest/scalar/" + name).c_str(), triangle_tests, name, TriangleKernel::Scalar);
    benchmark::RegisterBenchmark(("TriangleTest/portable_lanes/" + name).c_str(), triangle_tests, name,
                                 TriangleKernel::PortableLanes);
    benchmark::RegisterBenchmark(("TriangleTest/lanes/" + name).c_str(), triangle_tests, name, TriangleKernel::Lanes);
  }
  return true;
}

const bool registered = register_all();

}  // namespace

}  // namespace medial_bench
