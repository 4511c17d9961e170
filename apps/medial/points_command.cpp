// `medial points MESH -o OUT.ply`: certified medial points (docs/cli.md).
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli_support.h"
#include "medial/distance/distance_query.h"
#include "medial/errors.h"
#include "medial/mesh/read_mesh.h"
#include "medial/output/atomic_file.h"
#include "medial/output/write_points_ply.h"
#include "medial/sample/medial_points.h"
#include "medial/sample/retract.h"

namespace medial::cli {

namespace {

struct PointsArgs {
  std::string mesh_path;
  std::string output_path;
  std::string report_path;
  MedialPointsOptions options;
  std::optional<double> voxel_size;
  std::optional<double> epsilon;
  std::optional<double> min_radius;
  std::string choice = "first";
  int threads = 0;
  bool ascii = false;
  bool quiet = false;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json to_json(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

nlohmann::json mesh_json(const PreparedMesh& prepared, const std::string& path) {
  const MeshReport& r = prepared.report;
  return {{"path", path},
          {"vertices", prepared.mesh.vertices.size()},
          {"triangles", prepared.mesh.triangles.size()},
          {"components", r.components},
          {"genus", r.genus},
          {"signed_volume", prepared.flipped ? -r.signed_volume : r.signed_volume},
          {"flipped_inside_out", prepared.flipped},
          {"removed_unreferenced_vertices", prepared.removed_unreferenced_vertices},
          {"bbox_min", to_json(r.bbox.min)},
          {"bbox_max", to_json(r.bbox.max)},
          {"longest_side", r.bbox.longest_side()},
          {"diagonal", r.bbox.diagonal()}};
}

int run_points(const PointsArgs& args) {
  const auto t_start = std::chrono::steady_clock::now();
  std::unique_ptr<tbb::global_control> thread_limit;
  if (args.threads > 0) {
    thread_limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                         static_cast<size_t>(args.threads));
  }
  const int threads = args.threads > 0 ? args.threads : tbb::info::default_concurrency();

  MedialPointsOptions options = args.options;
  options.voxel_size = args.voxel_size;
  options.epsilon = args.epsilon;
  options.min_radius = args.min_radius;
  options.choice = args.choice == "max-angle" ? PointChoice::LargestObjectAngle : PointChoice::FirstAccepted;
  options.validate();  // before the (possibly long) read

  const LoadedMesh loaded = load_mesh(args.mesh_path, args.quiet);
  const PreparedMesh& prepared = loaded.prepared;

  auto t0 = std::chrono::steady_clock::now();
  const DistanceQuery query(prepared.mesh);
  const double bvh_s = seconds_since(t0);

  ProgressLine progress_line(args.quiet);
  MedialPointsResult result = find_medial_points(
      query, options, [&](const std::string& stage, int64_t done, int64_t total) { progress_line.update(stage, done, total); });
  progress_line.finish();
  result.times.distance_query_s = bvh_s;

  t0 = std::chrono::steady_clock::now();
  write_points_ply(args.output_path, result.points, args.ascii ? PlyEncoding::Ascii : PlyEncoding::BinaryLittleEndian);
  const double write_s = seconds_since(t0);
  const double total_s = seconds_since(t_start);

  if (!args.report_path.empty()) {
    nlohmann::json levels = nlohmann::json::array();
    for (const DetectLevelStats& s : result.detect.levels) {
      levels.push_back({{"level", s.level},
                        {"voxels_per_side", int64_t{1} << s.level},
                        {"voxel_size", result.detect.grid.edge(s.level)},
                        {"examined", s.examined},
                        {"outside", s.outside},
                        {"crossing_boundary", s.crossing},
                        {"flux_tested", s.flux_tested},
                        {"pruned_not_salient", s.pruned},
                        {"count_only", s.count_only},
                        {"flagged", s.flagged}});
    }
    const RejectionCounts& rej = result.rejected;
    const DetectOptions& d = options.detect;
    nlohmann::json report = {
        {"medial_version", MEDIAL_VERSION},
        {"command", "points"},
        {"mesh", mesh_json(prepared, args.mesh_path)},
        {"input",
         {{"format", loaded.format},
          {"welded_vertices", loaded.welded_vertices},
          {"skipped_primitives", loaded.skipped_primitives}}},
        {"parameters",
         {{"resolution", result.detect.grid.resolution},
          {"voxel_size", result.voxel_size},
          {"finest_level", result.detect.grid.finest_level},
          {"grid_origin", to_json(result.detect.grid.origin)},
          {"epsilon", result.epsilon},
          {"epsilon_rel_voxel", result.epsilon / result.voxel_size},
          {"min_object_angle", options.min_object_angle},
          {"min_radius", result.min_radius},
          {"choice", args.choice},
          {"samples_per_sphere", d.samples_per_sphere},
          {"rays_per_voxel", options.rays_per_voxel},
          {"start_level", d.start_level},
          {"coarse_flux_threshold", d.coarse_flux_threshold},
          {"final_flux_threshold", d.final_flux_threshold},
          {"coarse_sphere_scale", d.coarse_sphere_scale},
          {"corner_spread_rel_angle", d.corner_spread_rel_angle},
          {"prune_non_salient", d.prune_non_salient},
          {"foot_point_tolerance", result.foot_tolerance},
          {"retract_slack", retract_slack(query)},
          {"threads", threads},
          {"encoding", args.ascii ? "ascii" : "binary_little_endian"},
          {"output", args.output_path}}},
        {"octree",
         {{"levels", levels},
          {"interior_voxels", result.detect.interior_voxels},
          {"finest_voxels_searched", result.detect.finest.size()},
          {"finest_low_corner_spread", result.low_spread_voxels},
          {"finest_low_flux", result.low_flux_voxels},
          {"finest_sampled", static_cast<int64_t>(result.detect.finest.size()) - result.low_spread_voxels -
                                 result.low_flux_voxels}}},
        {"points",
         {{"found", result.points.size()},
          {"voxels_without_point", result.voxels_without_point},
          {"retractions", result.retractions},
          {"rejected",
           {{"sample_outside", rej.sample_outside},
            {"no_reentry", rej.no_reentry},
            {"far_end_outside", rej.far_end_outside},
            {"same_gradient", rej.same_gradient},
            {"too_close_to_boundary", rej.too_close_to_boundary},
            {"outside_voxel", rej.outside_voxel},
            {"not_salient", rej.not_salient},
            {"below_precision", rej.below_precision}}}}},
        {"times_s",
         {{"read", loaded.read_s},
          {"prepare", loaded.prepare_s},
          {"bvh", bvh_s},
          {"detect", result.times.detect_s},
          {"retract", result.times.retract_s},
          {"write", write_s},
          {"total", total_s}}},
        {"peak_memory_bytes", peak_memory_bytes()}};
    write_file_atomically(args.report_path, [&](std::ostream& out) { out << report.dump(2) << "\n"; });
  }

  if (!args.quiet) {
    std::printf("%s: %zu triangles, %lld interior voxels at resolution %d (h = %.6g)\n", args.mesh_path.c_str(),
                prepared.mesh.triangles.size(), static_cast<long long>(result.detect.interior_voxels),
                result.detect.grid.resolution, result.voxel_size);
    const int64_t sampled = static_cast<int64_t>(result.detect.finest.size()) - result.low_spread_voxels -
                            result.low_flux_voxels;
    std::printf("%zu medial points (epsilon = %.3g) from %lld sampled voxels in %.2f s on %d threads, peak %.0f MiB\n",
                result.points.size(), result.epsilon, static_cast<long long>(sampled), total_s, threads,
                static_cast<double>(peak_memory_bytes()) / (1024.0 * 1024.0));
    std::printf("wrote %s%s%s\n", args.output_path.c_str(), args.report_path.empty() ? "" : " and ",
                args.report_path.c_str());
  }
  return kExitOk;
}

}  // namespace

Command add_points_command(CLI::App& parent) {
  auto args = std::make_shared<PointsArgs>();
  const MedialPointsOptions defaults;
  CLI::App* app = parent.add_subcommand("points", "Certified medial points of a closed triangle mesh, written as PLY");
  app->add_option("mesh", args->mesh_path, "Input mesh (OBJ, OFF, PLY, STL, ...)")->required();
  app->add_option("-o,--output", args->output_path, "Output PLY file")->required();
  auto* resolution = app->add_option("--resolution", args->options.resolution,
                                     "Finest voxels along the longest bounding-box side")
                         ->default_val(defaults.resolution)
                         ->check(CLI::Range(4, 8192));
  app->add_option("--voxel-size", args->voxel_size, "Finest voxel edge h, model units (instead of --resolution)")
      ->excludes(resolution)
      ->check(CLI::PositiveNumber);
  app->add_option("--epsilon", args->epsilon,
                  "Certified distance to the medial surface, model units [default: epsilon-rel-voxel x h]")
      ->check(CLI::PositiveNumber);
  app->add_option("--epsilon-rel-voxel", args->options.epsilon_rel_voxel, "Default epsilon as a fraction of h")
      ->default_val(defaults.epsilon_rel_voxel)
      ->check(CLI::Range(1e-9, 1.0));
  app->add_option("--min-object-angle", args->options.min_object_angle,
                  "Keep points whose object angle is at least this, radians (OR --min-radius)")
      ->default_val(defaults.min_object_angle)
      ->check(CLI::Range(0.0, M_PI / 2));
  app->add_option("--min-radius", args->min_radius,
                  "Keep points whose radius is at least this, model units [default: " +
                      std::to_string(defaults.min_radius_rel_bbox).substr(0, 4) + " x longest bbox side]")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--choice", args->choice, "Which salient point a voxel keeps: first (in sample order) or max-angle")
      ->default_val(args->choice)
      ->check(CLI::IsMember({"first", "max-angle"}));
  app->add_option("--samples-per-sphere", args->options.detect.samples_per_sphere,
                  "m, flux samples on each voxel's sphere")
      ->default_val(defaults.detect.samples_per_sphere);
  app->add_option("--rays-per-voxel", args->options.rays_per_voxel,
                  "RETRACT rays per flagged finest voxel, after its 8 corners")
      ->default_val(defaults.rays_per_voxel);
  app->add_option("--start-level", args->options.detect.start_level, "First octree level tested (2^k voxels per side)")
      ->default_val(defaults.detect.start_level);
  app->add_option("--coarse-flux-threshold", args->options.detect.coarse_flux_threshold,
                  "Subdivide coarse voxels whose inward flux exceeds this")
      ->default_val(defaults.detect.coarse_flux_threshold);
  app->add_option("--flux-threshold", args->options.detect.final_flux_threshold,
                  "Finest voxels where the corner test does not apply: sample when the inward flux exceeds this (0: all)")
      ->default_val(defaults.detect.final_flux_threshold);
  app->add_option("--corner-spread-rel-angle", args->options.detect.corner_spread_rel_angle,
                  "Finest level: sample a voxel when two corner gradients differ by more than this x 2 x "
                  "min-object-angle (0: use the flux threshold)")
      ->default_val(defaults.detect.corner_spread_rel_angle)
      ->check(CLI::Range(0.0, 1.0));
  app->add_option("--coarse-sphere-scale", args->options.detect.coarse_sphere_scale,
                  "Coarse levels: flux sphere radius as a multiple of the voxel's circumsphere")
      ->default_val(defaults.detect.coarse_sphere_scale)
      ->check(CLI::Range(1.0, 2.0));
  app->add_flag("--no-prune", [args](int64_t) { args->options.detect.prune_non_salient = false; },
                "Also search balls that provably hold no salient point (slower; for measuring the prune)");
  app->add_option("--threads", args->threads, "Worker threads (0: all cores); the output does not depend on it")
      ->default_val(0)
      ->check(CLI::Range(0, 1024));
  app->add_flag("--ascii", args->ascii, "Write ascii PLY instead of binary little-endian");
  app->add_option("--report", args->report_path, "Write a JSON report of parameters, counts and timings");
  app->add_flag("-q,--quiet", args->quiet, "No progress line, notes or summary");
  return {app, [args] { return run_points(*args); }};
}

}  // namespace medial::cli
