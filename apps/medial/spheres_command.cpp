// `medial spheres MESH -o OUT`: the union of medial spheres, its boundary mesh, how well it
// rebuilds the solid, and sheet simplification (docs/cli.md, docs/sheets-and-spheres.md).
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "medial/errors.h"
#include "medial/output/write_medial_mesh.h"
#include "medial/output/write_mesh.h"
#include "medial/output/write_points_ply.h"
#include "medial/output/write_spheres.h"
#include "medial/output/write_vtp.h"
#include "medial/reconstruct/sphere_union.h"
#include "medial/sheets/medial_mesh.h"
#include "medial/sheets/simplify_sheets.h"
#include "util/format_number.h"
#include "cli_support.h"
#include "medial_pipeline.h"

namespace medial::cli {

namespace {

struct SpheresArgs {
  MedialArgs medial;
  std::string output_path;
  std::string ma_path;
  std::string union_mesh_path;
  std::string points_path;
  std::optional<int32_t> union_resolution;
  std::optional<double> union_voxel_size;
  bool simplify = false;
  SimplifyOptions simplify_options;
};

constexpr double kDefaultUnionVoxelRelMedial = 2.0;

struct UnionStage {
  ReconstructionQuality quality;
  TriangleMesh mesh;
  int64_t rasterized = 0;
  int64_t skipped = 0;
  double union_s = 0.0;
  double quality_s = 0.0;
};

// Rasterizes and meshes the union, then measures it against `reference`, which is built on
// first use (after the union, so a grid the union refuses costs nothing more) and reused
// for every later union on the same grid.
UnionStage union_stage(const DistanceQuery& query, const std::vector<Sphere>& spheres, double voxel_size,
                       std::unique_ptr<ReconstructionReference>& reference, const ProgressCallback& progress) {
  UnionStage stage;
  auto t0 = std::chrono::steady_clock::now();
  SphereUnion::Options options;
  options.voxel_size = voxel_size;
  const SphereUnion sphere_union(spheres, options, progress);
  stage.mesh = sphere_union.boundary_mesh();
  stage.rasterized = sphere_union.rasterized();
  stage.skipped = sphere_union.skipped();
  stage.union_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  if (!reference) {
    reference = std::make_unique<ReconstructionReference>(query, voxel_size, options.half_width_voxels);
  }
  stage.quality = reference->measure(sphere_union, stage.mesh);
  stage.quality_s = seconds_since(t0);
  return stage;
}

nlohmann::json quality_json(const UnionStage& s) {
  const ReconstructionQuality& q = s.quality;
  return {{"voxel_size", q.voxel_size},
          {"spheres_rasterized", s.rasterized},
          {"spheres_below_voxel_skipped", s.skipped},
          {"union_mesh_triangles", q.union_mesh_triangles},
          {"solid_volume", q.solid_volume},
          {"union_volume", q.union_volume},
          {"covered_fraction", q.covered_fraction},
          {"outside_fraction", q.outside_fraction},
          {"hausdorff_rel_diagonal", q.hausdorff_rel},
          {"hausdorff_union_to_surface_rel_diagonal", q.hausdorff_union_to_surface_rel},
          {"hausdorff_surface_to_union_rel_diagonal", q.hausdorff_surface_to_union_rel},
          {"mean_distance_rel_diagonal", q.mean_rel},
          {"mean_union_to_surface_rel_diagonal", q.mean_union_to_surface_rel},
          {"mean_surface_to_union_rel_diagonal", q.mean_surface_to_union_rel},
          {"times_s", {{"union", s.union_s}, {"quality", s.quality_s}}}};
}

void print_quality(const char* label, const UnionStage& s, int64_t spheres) {
  const ReconstructionQuality& q = s.quality;
  std::printf("%s: %lld spheres (%lld below a union voxel), covers %.2f %% of the solid, %.3f %% outside, "
              "Hausdorff %.3g, mean %.3g (x diagonal)\n",
              label, static_cast<long long>(spheres), static_cast<long long>(s.skipped), 100.0 * q.covered_fraction,
              100.0 * q.outside_fraction, q.hausdorff_rel, q.mean_rel);
}

// The report's "ma" section: the medial mesh's counts and each sheet's topology.
nlohmann::json medial_mesh_json(const MedialMesh& mesh, double seconds) {
  int64_t sheets = 0, connected = 0, discs = 0, filled = 0;
  std::map<int64_t, int64_t> histogram;
  nlohmann::json per_sheet = nlohmann::json::array();
  for (const MedialMeshSheet& s : mesh.sheets) {
    filled += s.filled_holes;
    if (s.vertices == 0) {  // removed by simplification
      per_sheet.push_back(nullptr);
      continue;
    }
    ++sheets;
    connected += s.components == 1 ? 1 : 0;
    discs += s.components == 1 && s.euler_characteristic() == 1 ? 1 : 0;
    ++histogram[s.euler_characteristic()];
    per_sheet.push_back(s.euler_characteristic());
  }
  nlohmann::json counts = nlohmann::json::object();
  for (const auto& [chi, n] : histogram) counts[std::to_string(chi)] = n;
  return {{"vertices", mesh.size()},
          {"edges", mesh.edges.size()},
          {"faces", mesh.faces.size()},
          {"seam_edges", mesh.seam_edges},
          {"seam_faces", mesh.seam_faces},
          {"joining_edges", mesh.joining_edges},
          {"isolated_vertices", mesh.isolated_vertices},
          {"filled_holes", filled},
          {"folded_faces", mesh.folded_faces},
          {"sheets", sheets},
          {"connected_sheets", connected},
          {"disc_sheets", discs},
          {"euler_characteristic_counts", counts},
          {"sheet_euler_characteristic", per_sheet},
          {"time_s", seconds}};
}

// Sheets (with at least min_sheet_points) and tiny sheets that simplification left.
struct SheetCounts {
  int32_t sheets = 0, tiny = 0;
};

SheetCounts sheets_left(const SheetSummary& summary, const SimplifyResult& simplified) {
  SheetCounts left{summary.sheets, summary.tiny_sheets};
  for (int32_t s : simplified.removed_sheets) {
    if (s < 0) continue;
    --(s < summary.sheets ? left.sheets : left.tiny);
  }
  return left;
}

// The output formats, from the names (checked before any work; a device, which has no
// extension, gets the option's default format: output_extension).
struct SpheresFormats {
  SphereFormat spheres = SphereFormat::Xyzr;
  MeshFormat union_mesh = MeshFormat::Ply;
  bool points_vtp = false;
};

// What `medial spheres` computed: the run, the union before (and after) simplification, and
// the medial mesh of the spheres written when an output asks for it.
struct SpheresRun {
  MedialRun run;
  double union_voxel = 0.0;
  UnionStage before;
  std::optional<SimplifyResult> simplified;
  std::optional<UnionStage> after;
  double simplify_s = 0.0;
  std::vector<uint8_t> keep;  // the final sphere set: after simplification when it ran (empty: all)
  std::optional<MedialMesh> medial_mesh;
  double medial_mesh_s = 0.0;

  const UnionStage& final_union() const { return after ? *after : before; }
  int64_t spheres_written() const {
    return simplified ? simplified->points_after : static_cast<int64_t>(run.result.points.size());
  }
};

// The union's grid: twice the medial grid's voxel unless told otherwise. Rasterizing a ball
// costs its volume in voxels, so h itself costs 8 times as much (36 s instead of about 5 s
// for the 49k balls of data/spot.obj at resolution 256) for a boundary that moves by less
// than a voxel.
double union_voxel_size(const SpheresArgs& args, const MedialRun& run) {
  const double longest = run.query().bbox().longest_side();
  return args.union_voxel_size  ? *args.union_voxel_size
         : args.union_resolution ? longest / *args.union_resolution
                                 : kDefaultUnionVoxelRelMedial * run.result.voxel_size;
}

// Simplification's coverage grid is dense over the balls' box (inside the mesh's): refuse a
// grid too fine for memory before the union's work.
void check_coverage_grid(const MedialRun& run, double union_voxel) {
  const Vec3 e = run.query().bbox().extent();
  const double cells = (e.x / union_voxel + 2.0) * (e.y / union_voxel + 2.0) * (e.z / union_voxel + 2.0);
  if (cells > static_cast<double>(kMaxCoverageCells)) {
    throw InvalidInputError("--simplify: a union voxel of " + detail::format_number(union_voxel) +
                            " gives a coverage grid of more than 2^28 cells; use a coarser --union-resolution");
  }
}

// Runs the pipeline, the union, simplification and the medial mesh; prints only progress.
SpheresRun compute_spheres(const SpheresArgs& args, const SpheresFormats& formats) {
  SpheresRun r;
  r.run = run_medial_pipeline(args.medial);
  const MedialRun& run = r.run;
  const MedialPoints& points = run.result.points;
  r.union_voxel = union_voxel_size(args, run);
  if (args.simplify) check_coverage_grid(run, r.union_voxel);
  {
    // Progress by balls: the union's rasterization, then simplification's coverage grid.
    ProgressLine progress_line(args.medial.quiet);
    const ProgressCallback progress = [&](const std::string& stage, int64_t done, int64_t total) {
      progress_line.update(stage, done, total);
    };
    std::unique_ptr<ReconstructionReference> reference;
    r.before = union_stage(run.query(), medial_spheres(points), r.union_voxel, reference, progress);
    if (args.simplify) {
      const auto t0 = std::chrono::steady_clock::now();
      SimplifyOptions options = args.simplify_options;
      options.voxel_size = r.union_voxel;
      r.simplified = simplify_sheets(points, options, progress);
      r.simplify_s = seconds_since(t0);
      r.after = union_stage(run.query(), medial_spheres(points, r.simplified->keep), r.union_voxel, reference,
                            [&](const std::string&, int64_t done, int64_t total) {
                              progress_line.update("union of spheres after simplification (blocks)", done, total);
                            });
    }
  }
  if (r.simplified) r.keep = r.simplified->keep;
  // A .ma file is the medial mesh of the spheres written: its vertices are the kept points,
  // in their order, so vertex n is the n-th ball of an x y z r file of the same run.
  if (formats.spheres == SphereFormat::Ma || !args.ma_path.empty()) {
    const auto t_mesh = std::chrono::steady_clock::now();
    r.medial_mesh = r.keep.empty() ? medial_mesh(points, run.result.detect.grid)
                                   : medial_mesh(kept_points(points, r.keep), run.result.detect.grid);
    r.medial_mesh_s = seconds_since(t_mesh);
  }
  return r;
}

// Stages -o, --ma, --union-mesh and --points; outputs describe the final sphere set.
void stage_spheres_outputs(OutputSet& outputs, const SpheresArgs& args, const SpheresFormats& formats,
                           const SpheresRun& r) {
  const MedialPoints& points = r.run.result.points;
  const std::vector<uint8_t>& keep = r.keep;
  outputs.stage(args.output_path, [&](std::ostream& out) {
    if (formats.spheres == SphereFormat::Ma) {
      write_medial_mesh(out, *r.medial_mesh);
    } else {
      write_spheres(out, points, keep, formats.spheres);
    }
  });
  if (!args.ma_path.empty()) {
    outputs.stage(args.ma_path, [&](std::ostream& out) { write_medial_mesh(out, *r.medial_mesh); });
  }
  if (!args.union_mesh_path.empty()) {
    outputs.stage(args.union_mesh_path,
                  [&](std::ostream& out) { write_triangle_mesh(out, r.final_union().mesh, formats.union_mesh); });
  }
  if (!args.points_path.empty()) {
    PointsPlyExtras extras;  // what `medial check` reads back (docs/check.md)
    extras.epsilon = r.run.result.epsilon;
    extras.voxel_size = r.run.result.voxel_size;
    outputs.stage(args.points_path, [&](std::ostream& out) {
      const MedialPoints& kept = keep.empty() ? points : kept_points(points, keep);
      if (formats.points_vtp) return write_points_vtp(out, kept, extras);
      write_points_ply(out, kept, PlyEncoding::BinaryLittleEndian, extras);
    });
  }
}

nlohmann::json spheres_report(const SpheresArgs& args, const SpheresRun& r) {
  const MedialRun& run = r.run;
  nlohmann::json report = medial_report(run, args.medial, "spheres");
  report["parameters"]["output"] = args.output_path;
  report["parameters"]["ma"] = args.ma_path;
  report["parameters"]["union_mesh"] = args.union_mesh_path;
  report["parameters"]["points_output"] = args.points_path;
  report["parameters"]["union_voxel_size"] = r.union_voxel;
  report["parameters"]["simplify"] = args.simplify;
  report["parameters"]["max_volume_loss"] = args.simplify_options.max_volume_loss;
  report["spheres_written"] = r.spheres_written();
  report["reconstruction"] = quality_json(r.before);
  if (r.medial_mesh) report["ma"] = medial_mesh_json(*r.medial_mesh, r.medial_mesh_s);
  if (r.simplified) {
    const SimplifyResult& s = *r.simplified;
    const SheetCounts left = sheets_left(run.sheets, s);
    report["simplification"] = {{"sheets_before", run.sheets.sheets},
                                {"tiny_sheets_before", run.sheets.tiny_sheets},
                                {"sheets_after", left.sheets},
                                {"tiny_sheets_after", left.tiny},
                                {"points_before", s.points_before},
                                {"points_after", s.points_after},
                                {"union_cells", s.union_cells},
                                {"lost_cells", s.lost_cells},
                                {"cell_volume", s.cell_volume},
                                {"volume_loss", s.volume_loss},
                                {"removed_sheets", s.removed_sheets},
                                {"reconstruction_after", quality_json(*r.after)}};
  }
  report["times_s"]["union"] = r.before.union_s;
  if (r.medial_mesh) report["times_s"]["medial_mesh"] = r.medial_mesh_s;
  report["times_s"]["quality"] = r.before.quality_s;
  if (r.after) {
    report["times_s"]["simplify"] = r.simplify_s;
    report["times_s"]["union_after"] = r.after->union_s;
    report["times_s"]["quality_after"] = r.after->quality_s;
  }
  return report;
}

void print_medial_mesh_summary(const MedialMesh& m) {
  int64_t sheets = 0, discs = 0;
  for (const MedialMeshSheet& sheet : m.sheets) {
    sheets += sheet.vertices > 0 ? 1 : 0;
    discs += sheet.vertices > 0 && sheet.components == 1 && sheet.euler_characteristic() == 1 ? 1 : 0;
  }
  std::printf("medial mesh: %zu vertices, %zu edges, %zu faces (%lld seam faces); %lld of %lld sheets are discs\n",
              m.size(), m.edges.size(), m.faces.size(), static_cast<long long>(m.seam_faces),
              static_cast<long long>(discs), static_cast<long long>(sheets));
}

void print_spheres_summary(const SpheresArgs& args, const SpheresRun& r, double total_s) {
  const MedialRun& run = r.run;
  print_medial_summary(run, args.medial);
  if (args.medial.quiet) return;
  print_quality("union", r.before, static_cast<int64_t>(run.result.points.size()));
  if (r.simplified) {
    const SheetCounts left = sheets_left(run.sheets, *r.simplified);
    std::printf("simplified: %d (+%d tiny) -> %d (+%d tiny) sheets, %lld -> %lld points, volume loss %.3f %% "
                "(budget %.3f %%)\n",
                run.sheets.sheets, run.sheets.tiny_sheets, left.sheets, left.tiny,
                static_cast<long long>(r.simplified->points_before), static_cast<long long>(r.simplified->points_after),
                100.0 * r.simplified->volume_loss, 100.0 * args.simplify_options.max_volume_loss);
    print_quality("union after", *r.after, r.spheres_written());
  }
  if (r.medial_mesh) print_medial_mesh_summary(*r.medial_mesh);
  std::printf("%.2f s on %d threads, peak %.0f MiB; wrote %s", total_s, run.threads,
              static_cast<double>(peak_memory_bytes()) / (1024.0 * 1024.0), args.output_path.c_str());
  for (const std::string* path : {&args.ma_path, &args.union_mesh_path, &args.points_path, &args.medial.report_path}) {
    if (!path->empty()) std::printf(", %s", path->c_str());
  }
  std::printf("\n");
}

int run_spheres(const SpheresArgs& args) {
  const auto t_start = std::chrono::steady_clock::now();
  OutputSet outputs;  // every output checked before any work, all replaced or none
  expect_outputs(outputs,
                 {{"-o", args.output_path, kSpheresExtensions},
                  {"--ma", args.ma_path},
                  {"--union-mesh", args.union_mesh_path, kMeshExtensions},
                  {"--points", args.points_path, kPointsExtensions},
                  {"--report", args.medial.report_path}},
                 {{"the input mesh", args.medial.mesh_path}});
  SpheresFormats formats;
  formats.spheres = sphere_format_from_path("x" + output_extension(args.output_path, kSpheresExtensions));
  formats.union_mesh = mesh_format_from_path("x" + output_extension(args.union_mesh_path, kMeshExtensions));
  formats.points_vtp = output_extension(args.points_path, kPointsExtensions) == ".vtp";
  const auto thread_limit = limit_threads(args.medial.threads);
  const SpheresRun r = compute_spheres(args, formats);

  const double total_s = commit_outputs(
      outputs, args.medial, t_start, [&] { stage_spheres_outputs(outputs, args, formats, r); },
      [&] { return spheres_report(args, r); });
  print_spheres_summary(args, r, total_s);
  return kExitOk;
}

}  // namespace

Command add_spheres_command(CLI::App& parent) {
  auto args = std::make_shared<SpheresArgs>();
  const SimplifyOptions defaults;
  CLI::App* app = parent.add_subcommand(
      "spheres", "The union of medial spheres: sphere set, its boundary mesh and reconstruction error");
  add_medial_options(app, args->medial);
  args->medial.memory_command = MemoryCommand::Spheres;  // the estimate counts the union's level sets
  args->medial.union_resolution = &args->union_resolution;
  args->medial.union_voxel_size = &args->union_voxel_size;
  app->add_option("-o,--output", args->output_path,
                  "Sphere set, by extension: .txt ('x y z r' lines), .ma (the medial mesh: the spheres as "
                  "vertices, with edges and faces), .ply or .vtp (a point cloud with a radius per point)")
      ->required();
  app->add_option("--ma", args->ma_path,
                  "Also write the medial mesh as .ma: the spheres as vertices, with edges and faces (Q-MAT, "
                  "Coverage Axis, SEG-MAT, MATFP)");
  app->add_option("--union-mesh", args->union_mesh_path,
                  "Write the union's boundary as a closed mesh (.ply, .obj, .off or .vtp)");
  app->add_option("--points", args->points_path, "Write the kept medial points (.ply or .vtp, as `medial points`)");
  auto* res = app->add_option("--union-resolution", args->union_resolution,
                              "Union level-set voxels along the longest bbox side [default: half the medial resolution]")
                  ->check(CLI::Range(8, 4096));
  app->add_option("--union-voxel-size", args->union_voxel_size, "Union level-set voxel edge, model units")
      ->excludes(res)
      ->check(positive_number());
  app->add_flag("--simplify", args->simplify,
                "Remove the sheets that add least to the union, within --max-volume-loss");
  app->add_option("--max-volume-loss", args->simplify_options.max_volume_loss,
                  "Simplification budget: largest fraction of the union's volume removed sheets may take")
      ->default_val(defaults.max_volume_loss)
      ->check(number_range(0.0, 1.0));
  return {app, [args] { return run_spheres(*args); }};
}

}  // namespace medial::cli
