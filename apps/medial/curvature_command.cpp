// `medial curvature MESH -o OUT.ply|OUT.vtp`: per-vertex principal curvatures of the input mesh from
// the medial points alone (Damon's radial shape operator), or by Rusinkiewicz's estimator,
// coloured by curvature class on one scale for both (docs/curvature.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "cli_support.h"
#include "medial/pipeline/file_order_curvature.h"
#include "medial/curvature/boundary_curvature.h"
#include "medial/curvature/curvature_colour.h"
#include "medial/curvature/jet_curvature.h"
#include "medial/curvature/map_curvature_to_mesh.h"
#include "medial/curvature/medial_curvature.h"
#include "medial/curvature/rusinkiewicz_curvature.h"
#include "medial/errors.h"
#include "medial/output/write_curvature_ply.h"
#include "medial/output/write_points_ply.h"
#include "medial/output/write_vtp.h"
#include "medial/sheets/medial_curve_points.h"
#include "medial_pipeline.h"

namespace medial::cli {

namespace {

struct CurvatureArgs {
  MedialArgs medial;
  std::string output_path;
  std::string points_path;
  std::string method = "medial";
  std::string points_colour = "sheet";
  std::string derivative = "finite-difference";
  MedialCurvatureOptions curvature;
  CurvatureMapOptions map;
  MedialCurveOptions curves;
  CanalCurvatureOptions canal;
  std::string map_estimator = "spoke-jet";
  int32_t jet_degree = JetCurvatureOptions{}.degree;
};

std::vector<std::array<uint8_t, 3>> colours_of(const VertexCurvature& c, double cscale) {
  std::vector<std::array<uint8_t, 3>> colours(c.size());
  for (size_t v = 0; v < c.size(); ++v) colours[v] = curvature_colour(c.k1[v], c.k2[v], cscale);
  return colours;
}

// Per curvature class of the baseline: vertices, and both methods' mean k1, k2 there.
nlohmann::json compare_json(const VertexCurvature& baseline, const VertexCurvature& method,
                            const std::vector<CurvatureSource>& source, double cscale) {
  struct Acc {
    int64_t n = 0, n_medial = 0;
    double k1 = 0, k2 = 0, mk1 = 0, mk2 = 0, dk1 = 0, dk2 = 0;
  };
  Acc acc[6];
  for (size_t v = 0; v < baseline.size(); ++v) {
    if (!std::isfinite(baseline.k1[v]) || !std::isfinite(baseline.k2[v])) continue;  // a vertex without a normal
    Acc& a = acc[static_cast<int>(curvature_class(baseline.k1[v], baseline.k2[v], cscale))];
    ++a.n;
    a.k1 += baseline.k1[v];
    a.k2 += baseline.k2[v];
    if (source[v] == CurvatureSource::None) continue;
    ++a.n_medial;
    a.mk1 += method.k1[v];
    a.mk2 += method.k2[v];
    a.dk1 += std::abs(method.k1[v] - baseline.k1[v]);
    a.dk2 += std::abs(method.k2[v] - baseline.k2[v]);
  }
  nlohmann::json classes = nlohmann::json::object();
  for (int c = 0; c < 6; ++c) {
    const Acc& a = acc[c];
    if (a.n == 0) continue;
    const double n = static_cast<double>(a.n), m = static_cast<double>(std::max<int64_t>(a.n_medial, 1));
    classes[curvature_class_name(static_cast<CurvatureClass>(c))] = {
        {"vertices", a.n},
        {"vertices_with_a_value", a.n_medial},
        {"rusinkiewicz_mean_k1", a.k1 / n},
        {"rusinkiewicz_mean_k2", a.k2 / n},
        {"method_mean_k1", a.mk1 / m},
        {"method_mean_k2", a.mk2 / m},
        {"mean_abs_difference_k1", a.dk1 / m},
        {"mean_abs_difference_k2", a.dk2 / m}};
  }
  return classes;
}

// The library's options for the arguments, validated (exit 2 for a bad value).
struct CurvatureSettings {
  bool medial_method = false;
  bool jet_method = false;
  MedialCurvatureOptions curvature;
  CurvatureMapOptions map;
};

CurvatureSettings curvature_settings(const CurvatureArgs& args) {
  CurvatureSettings s;
  s.medial_method = args.method == "medial";
  s.jet_method = args.method == "jet";
  s.curvature = args.curvature;
  s.curvature.derivative =
      args.derivative == "least-squares" ? SpokeDerivative::LeastSquares : SpokeDerivative::FiniteDifference;
  s.curvature.validate();
  s.map = args.map;
  s.map.estimator =
      args.map_estimator == "side-average" ? CurvatureMapEstimator::SideAverage : CurvatureMapEstimator::SpokeJet;
  s.map.validate();
  if (!s.medial_method && !args.points_path.empty()) {
    throw InvalidInputError("--points needs --method medial (the baseline computes no medial points)");
  }
  return s;
}

// What `medial curvature` computed. The Rusinkiewicz baseline always runs: its curvatures
// fix the one colour scale every method shares.
struct CurvatureRun {
  std::optional<MedialRun> run;  // --method medial
  LoadedMesh loaded_only;        // the other methods read the mesh alone
  VertexCurvature baseline;
  double baseline_s = 0.0;
  double feature_size = 0.0;
  double cscale = 0.0;
  std::optional<BoundaryCurvature> boundary;  // --method medial
  std::optional<VertexCurvature> jet;         // --method jet
  std::vector<CurvatureSource> jet_source;
  JetCurvatureOptions jet_options;
  double jet_s = 0.0;
  std::vector<CurvatureSource> source;  // of result(), per vertex of mesh()
  int64_t without = 0;                  // vertices without an estimate

  const LoadedMesh& loaded() const { return run ? *run->loaded : loaded_only; }
  const TriangleMesh& mesh() const { return loaded().prepared.mesh; }
  const VertexCurvature& result() const { return boundary ? boundary->mapped.curvature : jet ? *jet : baseline; }
};

// The scale-matched surface baseline: a jet over the spoke jet's own ball.
void run_jet(const CurvatureArgs& args, const CurvatureSettings& settings, CurvatureRun& r) {
  const TriangleMesh& mesh = r.mesh();
  const BoundingBox box = bounding_box(mesh);
  const double h = args.medial.voxel_size ? *args.medial.voxel_size
                                          : make_voxel_grid(box, args.medial.options.resolution).voxel_size;
  r.jet_options.radius = spoke_jet_radius(mesh, h, settings.map);
  r.jet_options.degree = args.jet_degree;
  const auto t0 = std::chrono::steady_clock::now();
  r.jet = jet_curvature(mesh, r.jet_options);
  r.jet_s = seconds_since(t0);
  r.jet_source.resize(mesh.vertices.size());
  for (size_t v = 0; v < r.jet_source.size(); ++v) {
    r.jet_source[v] = std::isnan(r.jet->k1[v]) ? CurvatureSource::None : CurvatureSource::Measured;
  }
}

// Reads the mesh (and runs the pipeline for --method medial), then the baseline and the
// method; prints only notices and progress.
CurvatureRun compute_curvature(const CurvatureArgs& args, const CurvatureSettings& settings) {
  CurvatureRun r;
  if (settings.medial_method) {
    r.run = run_medial_pipeline(args.medial);
  } else {
    r.loaded_only = load_mesh(args.medial.mesh_path, args.medial.quiet, args.medial.prepare);
  }
  const TriangleMesh& mesh = r.mesh();
  const auto t0 = std::chrono::steady_clock::now();
  r.baseline = rusinkiewicz_curvature(mesh);
  r.baseline_s = seconds_since(t0);
  r.feature_size = curvature_feature_size(r.baseline, mesh);
  r.cscale = curvature_colour_scale(r.feature_size);
  if (settings.medial_method) {
    BoundaryCurvatureOptions options;
    options.per_point = !args.points_path.empty();  // the points PLY carries both sides' curvatures
    options.medial = settings.curvature;
    options.curves = args.curves;
    options.canal = args.canal;
    options.map = settings.map;
    r.boundary = boundary_curvature(r.run->query(), r.run->result, r.run->sheets, options);
  }
  if (settings.jet_method) run_jet(args, settings, r);
  r.source = r.boundary ? r.boundary->mapped.source
             : r.jet    ? r.jet_source
                        : std::vector<CurvatureSource>(mesh.vertices.size(), CurvatureSource::Measured);
  r.without = static_cast<int64_t>(std::count(r.source.begin(), r.source.end(), CurvatureSource::None));
  return r;
}

// Each point coloured by the class of its a side (its b side where a is not valid).
std::vector<std::array<uint8_t, 3>> point_curvature_colours(const MedialPoints& pts, const MedialCurvature& medial,
                                                            double cscale) {
  std::vector<std::array<uint8_t, 3>> colours(pts.size(), {128, 128, 128});
  for (size_t n = 0; n < pts.size(); ++n) {
    const BoundarySide& side = medial.a.validity[n] == CurvatureValidity::Valid ? medial.a : medial.b;
    if (side.validity[n] == CurvatureValidity::Valid) colours[n] = curvature_colour(side.k1[n], side.k2[n], cscale);
  }
  return colours;
}

// Stages -o (the mesh in the file's numbering) and --points.
void stage_curvature_outputs(OutputSet& outputs, const CurvatureArgs& args, const CurvatureRun& r) {
  const bool vtp = output_extension(args.output_path, kPointsExtensions) == ".vtp";
  const FileOrderCurvature file_order = in_file_order(r.loaded(), r.result(), r.source);
  const std::vector<std::array<uint8_t, 3>> colours = colours_of(file_order.curvature, r.cscale);
  outputs.stage(args.output_path, [&](std::ostream& out) {
    if (vtp) return write_curvature_vtp(out, file_order.mesh, file_order.curvature, file_order.source, colours);
    write_curvature_ply(out, file_order.mesh, file_order.curvature, file_order.source, colours);
  });
  if (args.points_path.empty()) return;
  const bool points_vtp = output_extension(args.points_path, kPointsExtensions) == ".vtp";
  const MedialPointsResult& result = r.run->result;
  PointsPlyExtras extras;
  extras.curvature = &r.boundary->medial;
  std::vector<std::array<uint8_t, 3>> point_colours;
  if (args.points_colour == "curvature") {
    point_colours = point_curvature_colours(result.points, r.boundary->medial, r.cscale);
    extras.colours = &point_colours;
  }
  extras.epsilon = result.epsilon;  // what `medial check` reads back (docs/check.md)
  extras.voxel_size = result.voxel_size;
  outputs.stage(args.points_path, [&](std::ostream& out) {
    if (points_vtp) return write_points_vtp(out, result.points, extras);
    write_points_ply(out, result.points, PlyEncoding::BinaryLittleEndian, extras);
  });
}

// The report's sections of --method medial.
void add_medial_sections(nlohmann::json& report, const CurvatureArgs& args, const CurvatureRun& r) {
  const BoundaryCurvature& b = *r.boundary;
  const MedialCurvature& medial = b.medial;
  const MappedCurvature& mapped = b.mapped;
  nlohmann::json sides;
  for (const auto& [name, side] : {std::pair<const char*, const BoundarySide*>{"a", &medial.a}, {"b", &medial.b}}) {
    nlohmann::json counts;
    for (int v = 0; v < kCurvatureValidityCount; ++v) {
      counts[curvature_validity_name(static_cast<CurvatureValidity>(v))] = side->count[static_cast<size_t>(v)];
    }
    sides[name] = counts;
  }
  report["parameters"]["smoothing_sigma"] = medial.smoothing_sigma;
  report["parameters"]["step"] = medial.step;
  report["parameters"]["derivative"] = args.derivative;
  report["parameters"]["map_estimator"] = args.map_estimator;
  report["parameters"]["spoke_jet_radius"] = mapped.jet_radius;
  report["medial_curvature"] = {{"sides", sides}, {"boundary_samples", mapped.samples}};
  report["medial_curves"] = {{"points", static_cast<int64_t>(b.curves.size())},
                             {"fan_voxels", b.curves.fan_voxels},
                             {"tube_vertices", b.canal.tube_vertices},
                             {"cap_vertices", b.canal.cap_vertices}};
  report["mesh_curvature"] = {{"measured_vertices", mapped.measured},
                              {"curve_vertices", mapped.curve},
                              {"propagated_vertices", mapped.propagated},
                              {"unreached_vertices", mapped.unreached},
                              {"sphere_cap_vertices", mapped.sphere_cap},
                              {"sphere_caps_skipped", mapped.caps_skipped},
                              {"propagation_rings", mapped.rings}};
  report["compare"] = compare_json(r.baseline, mapped.curvature, mapped.source, r.cscale);
  report["times_s"]["medial_curvature"] = b.medial_s;
  report["times_s"]["medial_curves"] = b.curves_s;
  report["times_s"]["map_to_mesh"] = b.map_s;
}

nlohmann::json curvature_report(const CurvatureArgs& args, const CurvatureRun& r) {
  nlohmann::json report = r.run ? medial_report(*r.run, args.medial, "curvature")
                                : nlohmann::json{{"medial_version", MEDIAL_VERSION}, {"command", "curvature"}};
  report["parameters"]["method"] = args.method;
  report["parameters"]["output"] = args.output_path;
  report["parameters"]["feature_size"] = r.feature_size;
  report["parameters"]["colour_scale"] = r.cscale;
  report["times_s"]["rusinkiewicz"] = r.baseline_s;
  if (r.jet) {
    report["parameters"]["jet_radius"] = r.jet_options.radius;
    report["parameters"]["jet_degree"] = r.jet_options.degree;
    report["mesh_curvature"] = {{"measured_vertices", static_cast<int64_t>(r.jet_source.size()) - r.without},
                                {"unreached_vertices", r.without}};
    report["compare"] = compare_json(r.baseline, *r.jet, r.jet_source, r.cscale);
    report["times_s"]["jet"] = r.jet_s;
  }
  if (r.boundary) add_medial_sections(report, args, r);
  return report;
}

void print_curvature_summary(const CurvatureArgs& args, const CurvatureRun& r, double total_s) {
  // Never silent: vertices without an estimate are NaN in the output, and many of them is
  // worth a warning even under --quiet (stderr, not the summary).
  const size_t vertices = r.mesh().vertices.size();
  if (r.without * 100 > static_cast<int64_t>(vertices)) {
    std::fprintf(stderr,
                 "medial curvature: warning: %lld of %zu vertices (%.1f %%) have no estimate (NaN k1, k2, source 0)\n",
                 static_cast<long long>(r.without), vertices,
                 100.0 * static_cast<double>(r.without) / static_cast<double>(vertices));
  }
  if (args.medial.quiet) return;
  if (r.run) {
    const MedialCurvature& medial = r.boundary->medial;
    const MappedCurvature& mapped = r.boundary->mapped;
    print_medial_summary(*r.run, args.medial);
    std::printf("medial curvature: %lld + %lld valid sides, %zu curve points; mesh: %lld vertices measured, %lld "
                "on medial curves, %lld propagated, %lld without an estimate (NaN)\n",
                static_cast<long long>(medial.a.valid()), static_cast<long long>(medial.b.valid()),
                r.boundary->curves.size(), static_cast<long long>(mapped.measured),
                static_cast<long long>(mapped.curve), static_cast<long long>(mapped.propagated),
                static_cast<long long>(mapped.unreached));
  }
  std::printf("%.2f s, peak %.0f MiB; wrote %s%s%s\n", total_s,
              static_cast<double>(peak_memory_bytes()) / (1024.0 * 1024.0), args.output_path.c_str(),
              args.points_path.empty() ? "" : ", ", args.points_path.c_str());
}

int run_curvature(const CurvatureArgs& args) {
  const auto t_start = std::chrono::steady_clock::now();
  OutputSet outputs;  // every output checked before any work, all replaced or none
  expect_outputs(outputs,
                 {{"-o", args.output_path, kPointsExtensions},
                  {"--points", args.points_path, kPointsExtensions},
                  {"--report", args.medial.report_path}},
                 {{"the input mesh", args.medial.mesh_path}});
  const auto thread_limit = limit_threads(args.medial.threads);
  const CurvatureSettings settings = curvature_settings(args);
  const CurvatureRun r = compute_curvature(args, settings);

  const double total_s = commit_outputs(
      outputs, args.medial, t_start, [&] { stage_curvature_outputs(outputs, args, r); },
      [&] { return curvature_report(args, r); });
  print_curvature_summary(args, r, total_s);
  return kExitOk;
}

}  // namespace

Command add_curvature_command(CLI::App& parent) {
  auto args = std::make_shared<CurvatureArgs>();
  const MedialCurvatureOptions defaults;
  const CurvatureMapOptions map_defaults;
  CLI::App* app = parent.add_subcommand(
      "curvature",
      "Principal curvatures of the mesh from its medial points (or Rusinkiewicz's estimator), as PLY or VTK XML");
  MedialPointsOptions points_defaults;
  points_defaults.min_object_angle = kCurvatureMinObjectAngle;
  add_medial_options(app, args->medial, points_defaults);
  args->medial.memory_command = MemoryCommand::Curvature;
  app->add_option("-o,--output", args->output_path,
                  "The mesh with per-vertex curvature: .ply, or .vtp (VTK XML PolyData, every value a named array)")
      ->required();
  app->add_option("--method", args->method,
                  "medial (from the medial points alone), jet (a cubic jet of the mesh over the medial method's "
                  "ball: the scale-matched baseline) or rusinkiewicz (the 1-ring baseline)")
      ->default_val(args->method)
      ->check(CLI::IsMember({"medial", "jet", "rusinkiewicz"}));
  app->add_option("--map", args->map_estimator,
                  "How vertices are measured from the medial points: spoke-jet (a quartic jet of the spokes' feet) "
                  "or side-average (the radial shape operator's tensors, averaged)")
      ->default_val(args->map_estimator)
      ->check(CLI::IsMember({"spoke-jet", "side-average"}));
  app->add_option("--jet-radius-rel-voxel", args->map.jet_radius_rel_voxel,
                  "rho of the spoke jet (and of --method jet) as a multiple of h")
      ->default_val(map_defaults.jet_radius_rel_voxel)
      ->check(number_range(1.0, 256.0));
  app->add_option("--jet-radius", args->map.jet_radius, "rho of the spoke jet and of --method jet, model units")
      ->check(positive_number());
  app->add_option("--jet-degree", args->jet_degree, "Degree of --method jet's height function (2 or 3)")
      ->default_val(args->jet_degree)
      ->check(CLI::IsMember({2, 3}));
  app->add_option("--points", args->points_path,
                  "Also write the medial points with both sides' curvatures (.ply or .vtp)");
  app->add_option("--points-colour", args->points_colour, "Colour the points by sheet or by curvature class")
      ->default_val(args->points_colour)
      ->check(CLI::IsMember({"sheet", "curvature"}));
  app->add_option("--smoothing-sigma", args->curvature.smoothing_sigma,
                  "sigma of the spoke smoothing, model units [default: the larger of the two terms below]")
      ->check(positive_number());
  app->add_option("--smoothing-sigma-rel-voxel", args->curvature.smoothing_sigma_rel_voxel,
                  "Default sigma as a multiple of h")
      ->default_val(defaults.smoothing_sigma_rel_voxel);
  app->add_option("--smoothing-sigma-rel-edge", args->curvature.smoothing_sigma_rel_edge,
                  "Default sigma at least this x the mesh's median edge length (facets have parallel spokes)")
      ->default_val(defaults.smoothing_sigma_rel_edge);
  app->add_option("--derivative", args->derivative,
                  "dU/dv from one neighbour and one interpolated point (finite-difference, the paper) or a "
                  "weighted fit over all neighbours (least-squares: half the spread, ~1 % bias on the test wall)")
      ->default_val(args->derivative)
      ->check(CLI::IsMember({"finite-difference", "least-squares"}));
  app->add_option("--step-rel-voxel", args->curvature.step_rel_voxel, "delta, the derivative step, as a multiple of h")
      ->default_val(defaults.step_rel_voxel);
  app->add_option("--map-radius-rel-sigma", args->map.radius_rel_sigma,
                  "Boundary samples within this x sigma of a vertex give it its curvature")
      ->default_val(map_defaults.radius_rel_sigma);
  app->add_option("--max-propagation-rings", args->map.max_propagation_rings,
                  "Vertices no sample reaches take their neighbours' curvature for at most this many rings")
      ->default_val(map_defaults.max_propagation_rings);
  return {app, [args] { return run_curvature(*args); }};
}

}  // namespace medial::cli
