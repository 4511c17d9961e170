// Microbenchmark of the union's narrow band (src/reconstruct/ball_union_band.h): time per
// union of a mesh's medial balls (bench_medial_points(), radius D(x)) on the grid `medial
// spheres` uses at resolution 256 (union voxel 2 h), on all threads, without building the
// OpenVDB grid. Counters: balls and leaves of 8^3 voxels.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "bench_fixtures.h"
#include "medial/reconstruct/sphere_union.h"
#include "reconstruct/ball_union_band.h"

namespace medial_bench {

namespace {

void ball_union_band(benchmark::State& state, const std::string& name) {
  const medial::DistanceQuery* query = bench_query(name, state);
  const std::vector<medial::Vec3>* points = bench_medial_points(name, state);
  if (query == nullptr || points == nullptr) return;
  medial::detail::BallUnionBandOptions options;
  options.voxel_size = 2.0 * query->bbox().longest_side() / kPipelineDefaults.resolution;
  options.background = static_cast<float>(3.0 * options.voxel_size);  // SphereUnion's half width
  std::vector<medial::Sphere> balls;
  for (const medial::Vec3& x : *points) {
    const double r = query->closest_point(x).distance;
    if (r >= options.voxel_size) balls.push_back({x, r});  // SphereUnion's min_radius_voxels = 1
  }
  size_t leaves = 0;
  for (auto _ : state) {
    const medial::detail::BallUnionBand band = medial::detail::ball_union_band(balls, options);
    leaves = band.leaves.size();
    benchmark::DoNotOptimize(band.leaves.data());
  }
  state.counters["balls"] = static_cast<double>(balls.size());
  state.counters["leaves"] = static_cast<double>(leaves);
}

bool register_all() {
  for (const std::string& name : bench_mesh_names()) {
    benchmark::RegisterBenchmark(("BallUnionBand/" + name).c_str(), ball_union_band, name)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  return true;
}

const bool registered = register_all();

}  // namespace

}  // namespace medial_bench
