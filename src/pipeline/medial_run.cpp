#include "medial/pipeline/medial_run.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>
#include <utility>

#include "medial/errors.h"
#include "medial/sample/retract.h"
#include "util/format_number.h"
#include "util/malloc_thresholds.h"

namespace medial {

namespace detail {
// MedialRun::query(), built once on first use.
struct LazyQuery {
  std::shared_ptr<const LoadedMesh> loaded;
  std::once_flag once;
  std::unique_ptr<DistanceQuery> query;
  std::atomic<double> seconds{0.0};
};
}  // namespace detail

const char* version() { return MEDIAL_VERSION; }

void MedialRunOptions::validate() const {
  points.validate();
  sheets.validate();
  if (union_voxel_size && !(*union_voxel_size > 0.0 && std::isfinite(*union_voxel_size))) {
    throw InvalidInputError("union voxel size must be a positive number, got " + detail::format_number(*union_voxel_size));
  }
  if (union_resolution && (*union_resolution < 4 || *union_resolution > 8192)) {
    throw InvalidInputError("union resolution must be in [4, 8192], got " + std::to_string(*union_resolution));
  }
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json to_json(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

nlohmann::json to_json(const QueryCounts& q) {
  return {{"closest_bvh", q.closest_bvh},       {"closest_list", q.closest_list},
          {"emptiness_bvh", q.emptiness_bvh},   {"emptiness_list", q.emptiness_list},
          {"candidate_lists", q.candidate_lists}, {"total", q.total()}};
}

nlohmann::json mesh_json(const LoadedMesh& loaded, const std::string& path) {
  const PreparedMesh& prepared = loaded.prepared;
  const MeshReport& r = prepared.report;
  return {{"path", path},
          {"vertices", prepared.mesh.vertices.size()},
          {"triangles", prepared.mesh.triangles.size()},
          {"file_vertices", loaded.file_vertices.size()},
          {"unreferenced_vertices", loaded.unreferenced_vertices},
          {"polygons", loaded.polygons},
          {"components", r.components},
          {"genus", r.genus},
          {"signed_volume", prepared.flipped ? -r.signed_volume : r.signed_volume},
          {"flipped_inside_out", prepared.flipped},
          {"removed_unreferenced_vertices", prepared.removed_unreferenced_vertices},
          {"self_intersecting_pairs", r.self_intersecting_pairs},
          {"bbox_min", to_json(r.bbox.min)},
          {"bbox_max", to_json(r.bbox.max)},
          {"longest_side", r.bbox.longest_side()},
          {"diagonal", r.bbox.diagonal()}};
}

// Estimates the run's peak memory from the mesh (before the BVH and the grids) and refuses
// it when over the limit (docs/performance.md, "Memory estimate").
void check_memory(const MedialRunOptions& run_options, MedialRun& run) {
  MemoryEstimateOptions options;
  options.points = run.options;
  options.command = run_options.memory_command;
  const TriangleMesh& mesh = run.loaded->prepared.mesh;
  if (run_options.union_voxel_size) {
    options.union_voxel_size = *run_options.union_voxel_size;
  } else if (run_options.union_resolution) {
    options.union_voxel_size = bounding_box(mesh).longest_side() / *run_options.union_resolution;
  }
  run.memory = estimate_memory(mesh, options);
  run.memory_limit = run_options.max_memory_bytes ? std::max<int64_t>(*run_options.max_memory_bytes, 0)
                                                  : available_memory_bytes();
  if (run.memory_limit <= 0 || run.memory.total_bytes <= run.memory_limit) return;
  const int32_t fits = largest_resolution_within(mesh, options, run.memory_limit);
  throw InvalidInputError("the run needs about " + format_bytes(run.memory.total_bytes) +
                          " (estimated peak memory), more than the " + format_bytes(run.memory_limit) +
                          " of --max-memory; " +
                          (fits > 0 ? "the largest --resolution that fits is " + std::to_string(fits)
                                    : std::string("no --resolution fits")));
}

// RETRACT certifies a point only where its rounding allowance (retract_slack) is below
// 0.02 epsilon sin^2 theta (docs/medial-points.md, "Certification"); at theta = pi/2 that is
// epsilon > 50 slack. A smaller epsilon could certify no point at all: refuse it, naming the
// smallest that can, in model units.
void check_epsilon_is_certifiable(const DistanceQuery& frame_query, const MedialPointsOptions& frame_options,
                                  const ModelFrame& frame, const BoundingBox& box) {
  const double h = frame_options.voxel_size
                       ? *frame_options.voxel_size
                       : make_voxel_grid(BoundingBox{frame.to_frame(box.min), frame.to_frame(box.max)},
                                         frame_options.resolution)
                             .voxel_size;
  const double epsilon = frame_options.epsilon ? *frame_options.epsilon : frame_options.epsilon_rel_voxel * h;
  // find_medial_points() checks this too, but in frame units: say it in the user's.
  if (epsilon > h) {
    throw InvalidInputError("epsilon (" + detail::format_number(frame.length_to_model(epsilon)) +
                            ") must not exceed the voxel size (" + detail::format_number(frame.length_to_model(h)) +
                            ")");
  }
  const double smallest = 50.0 * retract_slack(frame_query);
  if (epsilon <= smallest) {
    throw InvalidInputError("epsilon " + detail::format_number(frame.length_to_model(epsilon)) +
                            " is below what double precision can certify on this model: the smallest is " +
                            detail::format_number(frame.length_to_model(smallest) * 1.01) + " model units (" +
                            detail::format_number(smallest * 1.01 / h) + " x h with --epsilon-rel-voxel)");
  }
}

// No medial point: say why (docs/cli.md, "Empty results") and exit 2 unless --allow-empty.
void explain_empty_run(MedialRun& run, const MedialRunOptions& options) {
  const TriangleMesh& mesh = run.loaded->prepared.mesh;
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    area += 0.5 * norm(cross(mesh.vertices[t[1]] - mesh.vertices[t[0]], mesh.vertices[t[2]] - mesh.vertices[t[0]]));
  }
  const double volume = std::fabs(run.loaded->prepared.report.signed_volume);
  // A slab of thickness t has V / A = t / 2: 2 V / A is the model's mean thickness.
  const double thickness = area > 0.0 ? 2.0 * volume / area : 0.0;
  const double h = run.result.voxel_size;
  const double longest = bounding_box(mesh).longest_side();
  std::string why;
  if (run.result.interior_voxels() == 0) {
    why = "no voxel centre lies inside the solid: its mean thickness (2 x volume / area) is " + detail::format_number(thickness) +
          " against a voxel size h = " + detail::format_number(h);
  } else {
    why = std::to_string(run.result.interior_voxels()) +
          " voxels are inside but none holds a salient point (--min-object-angle " +
          detail::format_number(run.options.min_object_angle) + ", --min-radius " + detail::format_number(run.result.min_radius) +
          "); the mean thickness (2 x volume / area) is " + detail::format_number(thickness) + " against h = " + detail::format_number(h);
  }
  const double suggested_h = thickness / 8.0;
  const double resolution = suggested_h > 0.0 ? std::ceil(longest / suggested_h) : 0.0;
  const std::string advice =
      suggested_h <= 0.0 ? ""
      : resolution <= 8192.0
          ? "; try --voxel-size " + detail::format_number(suggested_h) + " (--resolution " +
                std::to_string(static_cast<long long>(resolution)) + ")"
          : "; it needs a voxel size near " + detail::format_number(suggested_h) + ", a resolution of " +
                std::to_string(static_cast<long long>(resolution)) + ", beyond the 8192 --resolution allows";
  if (options.allow_empty) {
    run.warnings.push_back("no medial point found: " + why + advice);
    return;
  }
  throw InvalidInputError("no medial point found: " + why + advice + " (--allow-empty accepts an empty result)");
}

// The parallelism a run in this arena gets: the arena's, capped by a global limit.
int current_parallelism() {
  const size_t global = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return static_cast<int>(std::min<size_t>(static_cast<size_t>(tbb::this_task_arena::max_concurrency()), global));
}

// The report's "parameters": the resolved grid, tolerances and every option of stages 1-3.
nlohmann::json parameters_json(const MedialRun& run, const MedialRunOptions& run_options) {
  const MedialPointsResult& result = run.result;
  const MedialPointsOptions& options = run.options;
  const DetectOptions& d = options.detect;
  const SheetOptions& sheet_options = run_options.sheets;
  return {{"resolution", result.detect.grid.resolution},
         {"voxel_size", result.voxel_size},
         {"finest_level", result.detect.grid.finest_level},
         {"grid_origin", to_json(result.detect.grid.origin)},
         {"epsilon", result.epsilon},
         {"epsilon_rel_voxel", result.epsilon / result.voxel_size},
         {"min_object_angle", options.min_object_angle},
         {"min_radius", result.min_radius},
         {"sampler", options.sampler == Sampler::SphereRays ? "sphere" : "lattice"},
         {"choice", options.choice == PointChoice::LargestObjectAngle ? "max-angle" : "first"},
         {"samples_per_sphere", d.samples_per_sphere},
         {"rays_per_voxel", options.rays_per_voxel},
         {"start_level", d.start_level},
         {"coarse_spread_levels", d.coarse_spread_levels},
         {"coarse_flux_threshold", d.coarse_flux_threshold},
         {"final_flux_threshold", d.final_flux_threshold},
         {"coarse_sphere_scale", d.coarse_sphere_scale},
         {"corner_spread_rel_angle", d.corner_spread_rel_angle},
         {"prune_non_salient", d.prune_non_salient},
         {"foot_point_tolerance", result.foot_tolerance},
         {"retract_slack", retract_slack(bounding_box(run.loaded->prepared.mesh))},
         {"sheet_angle", sheet_options.max_normal_angle},
         {"min_sheet_points", sheet_options.min_sheet_points},
         {"min_normal_object_angle", sheet_options.min_normal_object_angle},
         {"threads", run.threads}};
}

// The report's "octree": per level, then the finest level's verdicts.
nlohmann::json octree_json(const MedialPointsResult& result) {
  nlohmann::json levels = nlohmann::json::array();
  for (const DetectLevelStats& s : result.levels()) {
    levels.push_back({{"level", s.level},
                      {"voxels_per_side", int64_t{1} << s.level},
                      {"voxel_size", result.detect.grid.edge(s.level)},
                      {"examined", s.examined},
                      {"outside", s.outside},
                      {"crossing_boundary", s.crossing},
                      {"flux_tested", s.flux_tested},
                      {"pruned_not_salient", s.pruned},
                      {"count_only", s.count_only},
                      {"low_corner_spread", s.low_spread},
                      {"flagged", s.flagged}});
  }
  return {{"levels", levels},
         {"interior_voxels", result.interior_voxels()},
         {"finest_voxels_searched", result.finest_voxels().size()},
         {"finest_low_corner_spread", result.low_spread_voxels},
         {"finest_low_flux", result.sphere.low_flux_voxels},
         {"finest_sampled", static_cast<int64_t>(result.finest_voxels().size()) - result.low_spread_voxels -
                                result.sphere.low_flux_voxels}};
}

// The report's "points": what the samplers found and why rays gave no point.
nlohmann::json points_json(const MedialPointsResult& result) {
  const RejectionCounts& rej = result.rejected;
  return {{"found", result.points.size()},
         {"voxels_without_point", result.voxels_without_point},
         {"retractions", result.retractions},
         {"rays", result.lattice.rays},
         {"list_overflows", result.list_overflows},
         {"filled_voxels", result.lattice.filled_voxels},
         {"rejected",
          {{"sample_outside", rej.sample_outside},
           {"no_reentry", result.sphere.no_reentry},
           {"far_end_outside", rej.far_end_outside},
           {"same_gradient", rej.same_gradient},
           {"too_close_to_boundary", rej.too_close_to_boundary},
           {"outside_voxel", rej.outside_voxel},
           {"not_salient", rej.not_salient},
           {"below_precision", rej.below_precision},
           {"predicted_not_salient", result.lattice.predicted_not_salient},
           {"not_kept", result.lattice.not_kept}}}};
}

}  // namespace


MedialRun run_medial(std::shared_ptr<const LoadedMesh> loaded, const MedialRunOptions& options,
                     const ProgressCallback& progress) {
  options.validate();
  detail::raise_malloc_thresholds_once();  // a library host's first run as fast as its later ones
  MedialRun run;
  run.loaded = std::move(loaded);
  run.threads = current_parallelism();
  run.options = options.points;
  check_memory(options, run);
  const TriangleMesh& mesh = run.loaded->prepared.mesh;
  const BoundingBox box = bounding_box(mesh);

  // Stages 1-3 run centred and scaled to the model (docs/medial-points.md, "Units and
  // precision"); the lengths the user gave are in model units.
  run.frame = model_frame(box);
  MedialPointsOptions frame_options = run.options;
  if (frame_options.voxel_size) frame_options.voxel_size = run.frame.length_to_frame(*frame_options.voxel_size);
  if (frame_options.epsilon) frame_options.epsilon = run.frame.length_to_frame(*frame_options.epsilon);
  if (frame_options.min_radius) frame_options.min_radius = run.frame.length_to_frame(*frame_options.min_radius);
  auto t0 = std::chrono::steady_clock::now();
  {
    const DistanceQuery frame_query(to_frame(mesh, run.frame));
    run.bvh_s = seconds_since(t0);
    check_epsilon_is_certifiable(frame_query, frame_options, run.frame, box);
    run.result = find_medial_points(frame_query, frame_options, progress);
  }
  t0 = std::chrono::steady_clock::now();
  run.sheets = segment_sheets(run.result.points, options.sheets);
  run.sheets_s = seconds_since(t0);
  to_model_units(run.result, run.frame);
  if (run.result.points.size() == 0) explain_empty_run(run, options);

  // The later stages (curvature, the union of spheres) query the model-unit mesh: built when
  // first asked for (MedialRun::query()).
  run.lazy_query_ = std::make_shared<detail::LazyQuery>();
  run.lazy_query_->loaded = run.loaded;
  run.result.times.distance_query_s = run.bvh_s;
  return run;
}

const DistanceQuery& MedialRun::query() const {
  detail::LazyQuery& lazy = *lazy_query_;
  std::call_once(lazy.once, [&lazy] {
    const auto t0 = std::chrono::steady_clock::now();
    lazy.query = std::make_unique<DistanceQuery>(lazy.loaded->prepared.mesh);
    lazy.seconds = seconds_since(t0);
  });
  return *lazy.query;
}

double MedialRun::query_s() const { return lazy_query_ ? lazy_query_->seconds.load() : 0.0; }

std::string medial_report_json(const MedialRun& run, const MedialRunOptions& run_options, const std::string& mesh_path,
                               const std::string& command) {
  const MedialPointsResult& result = run.result;
  const LoadedMesh& loaded = *run.loaded;
  const nlohmann::json report = {{"medial_version", MEDIAL_VERSION},
          {"command", command},
          {"mesh", mesh_json(loaded, mesh_path)},
          {"input",
           {{"format", loaded.format},
            {"welded_vertices", loaded.welded_vertices},
            {"skipped_primitives", loaded.skipped_primitives}}},
          {"parameters", parameters_json(run, run_options)},
          {"octree", octree_json(result)},
          {"points", points_json(result)},
          {"sheets",
           {{"sheets", run.sheets.sheets},
            {"tiny_sheets", run.sheets.tiny_sheets},
            {"tiny_sheet_points", run.sheets.tiny_sheet_points},
            {"points_without_sheet", run.sheets.unsheeted_points},
            {"orientation_conflicts", run.sheets.orientation_conflicts},
            {"points_per_sheet", run.sheets.sheet_points}}},
          {"memory",
           {{"estimate_bytes", run.memory.total_bytes},
            {"limit_bytes", run.memory_limit},
            {"estimated_flagged_voxels", run.memory.flagged_voxels},
            {"estimated_points", run.memory.medial_points}}},
          {"times_s",
           {{"read", loaded.read_s},
            {"prepare", loaded.prepare_s},
            {"bvh", run.bvh_s + run.query_s()},
            {"detect", result.times.detect_s},
            {"retract", result.times.retract_s},
            {"fill", result.lattice.fill_s},
            {"sheets", run.sheets_s}}},
          {"queries",
           {{"detect", to_json(result.queries.detect)},
            {"retract", to_json(result.queries.retract)},
            {"fill", to_json(result.lattice.fill_queries)},
            {"per_point", result.points.size() == 0
                              ? nlohmann::json(nullptr)
                              : nlohmann::json(static_cast<double>(result.queries.detect.total() +
                                                                   result.queries.retract.total()) /
                                               static_cast<double>(result.points.size()))}}}};
  return report.dump();
}

}  // namespace medial
