// Union of balls as a narrow-band level set, and its reconstruction error.
//
// The union's narrow band is computed here (ball_union_band.h); the level sets are OpenVDB's,
// reached through the level-set module (level_set.h, loaded on first use): levelSetVolume measures volumes to
// O(h^2) without filling the interior, volumeToMesh contours the zero level set. This file
// keeps the policy: input validation, the radius filter, the quad split, the orientation and
// the distances between the boundaries.
#include "medial/reconstruct/sphere_union.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "medial/distance/distance_query.h"
#include "medial/errors.h"
#include "reconstruct/ball_union_band.h"
#include "reconstruct/level_set.h"

namespace medial {

struct SphereUnion::Impl {
  std::unique_ptr<detail::LevelSetGrid> grid;  // narrow-band SDF, model units, negative inside
  double voxel_size = 0.0;
  double half_width_voxels = 0.0;
  int64_t rasterized = 0;
  int64_t skipped = 0;
};

namespace {

void validate(const std::vector<Sphere>& spheres, const SphereUnion::Options& options) {
  if (!(std::isfinite(options.voxel_size) && options.voxel_size > 0.0)) {
    std::ostringstream msg;
    msg << "SphereUnion: voxel_size must be finite and > 0, got " << options.voxel_size;
    throw InvalidInputError(msg.str());
  }
  if (!(std::isfinite(options.half_width_voxels) && options.half_width_voxels >= 2.0)) {
    std::ostringstream msg;
    msg << "SphereUnion: half_width_voxels must be finite and >= 2, got " << options.half_width_voxels;
    throw InvalidInputError(msg.str());
  }
  if (!(std::isfinite(options.min_radius_voxels) && options.min_radius_voxels >= 0.0)) {
    std::ostringstream msg;
    msg << "SphereUnion: min_radius_voxels must be finite and >= 0, got " << options.min_radius_voxels;
    throw InvalidInputError(msg.str());
  }
  // Voxel coordinates are int32 in OpenVDB; keep every ball's band well inside that range.
  const double max_index = 1e9;
  int64_t bad_center = 0, bad_radius = 0, too_far = 0;
  size_t first_center = 0, first_radius = 0, first_far = 0;
  for (size_t i = 0; i < spheres.size(); ++i) {
    const Sphere& s = spheres[i];
    if (!is_finite(s.center)) {
      if (bad_center++ == 0) first_center = i;
      continue;
    }
    if (!(std::isfinite(s.radius) && s.radius >= 0.0)) {
      if (bad_radius++ == 0) first_radius = i;
      continue;
    }
    const double extent =
        std::max({std::abs(s.center.x), std::abs(s.center.y), std::abs(s.center.z)}) + s.radius;
    if (!(extent / options.voxel_size + options.half_width_voxels < max_index)) {
      if (too_far++ == 0) first_far = i;
    }
  }
  if (bad_center > 0) {
    throw InvalidInputError("SphereUnion: " + std::to_string(bad_center) +
                            " spheres have a non-finite centre, first sphere " +
                            std::to_string(first_center));
  }
  if (bad_radius > 0) {
    std::ostringstream msg;
    msg << "SphereUnion: " << bad_radius << " spheres have a negative or non-finite radius, first sphere "
        << first_radius << " (radius " << spheres[first_radius].radius << ")";
    throw InvalidInputError(msg.str());
  }
  if (too_far > 0) {
    throw InvalidInputError(
        "SphereUnion: " + std::to_string(too_far) +
        " spheres reach beyond 1e9 voxels from the origin (voxel index overflow), first sphere " +
        std::to_string(first_far));
  }
}

// Six times the signed volume (divergence theorem), about `origin` for less cancellation.
double six_signed_volume(const TriangleMesh& mesh, const Vec3& origin) {
  double sum = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[static_cast<size_t>(t[0])] - origin;
    const Vec3 b = mesh.vertices[static_cast<size_t>(t[1])] - origin;
    const Vec3 c = mesh.vertices[static_cast<size_t>(t[2])] - origin;
    sum += dot(a, cross(b, c));
  }
  return sum;
}

// Merges vertices with bit-identical coordinates and drops the triangles that collapse
// (two equal corners). Dual contouring may clamp the points of two neighbouring voxels to the
// same spot; such zero-length edges break the exact point-triangle distance (0/0). Removing
// a collapsed triangle keeps every other edge paired, so a closed mesh stays closed.
// Vertex order is kept (first occurrence), so the result is as deterministic as the input.
TriangleMesh weld_and_drop_collapsed(TriangleMesh mesh) {
  const size_t n = mesh.vertices.size();
  std::vector<int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](int32_t i, int32_t j) {
    const Vec3& a = mesh.vertices[static_cast<size_t>(i)];
    const Vec3& b = mesh.vertices[static_cast<size_t>(j)];
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.z != b.z) return a.z < b.z;
    return i < j;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<int32_t> representative(n);
  bool any_merged = false;
  for (size_t k = 0; k < n; ++k) {
    const auto i = static_cast<size_t>(order[k]);
    if (k > 0 && mesh.vertices[i] == mesh.vertices[static_cast<size_t>(order[k - 1])]) {
      representative[i] = representative[static_cast<size_t>(order[k - 1])];
      any_merged = true;
    } else {
      representative[i] = order[k];  // lowest index of its run, since ties sort by index
    }
  }
  if (!any_merged) return mesh;
  std::vector<int32_t> new_index(n, -1);
  std::vector<Vec3> vertices;
  for (size_t i = 0; i < n; ++i) {
    if (representative[i] == static_cast<int32_t>(i)) {
      new_index[i] = static_cast<int32_t>(vertices.size());
      vertices.push_back(mesh.vertices[i]);
    }
  }
  std::vector<std::array<int32_t, 3>> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    std::array<int32_t, 3> m;
    for (int c = 0; c < 3; ++c) {
      m[static_cast<size_t>(c)] =
          new_index[static_cast<size_t>(representative[static_cast<size_t>(t[static_cast<size_t>(c)])])];
    }
    if (m[0] == m[1] || m[1] == m[2] || m[2] == m[0]) continue;
    triangles.push_back(m);
  }
  mesh.vertices = std::move(vertices);
  mesh.triangles = std::move(triangles);
  // Vertices used only by dropped triangles are left in place: harmless for distances.
  return mesh;
}

// Sample points of a mesh: every vertex, the midpoint of every edge (each undirected edge
// once for a closed oriented mesh: taken from the half-edge with the smaller first index),
// and every triangle's centroid. Centroids come last, in triangle order, so the caller can
// find d(centroid_t) at index `centroid_offset + t`.
struct Samples {
  std::vector<Vec3> points;
  size_t centroid_offset = 0;
};

Samples surface_samples(const TriangleMesh& mesh) {
  Samples s;
  s.points.reserve(mesh.vertices.size() + 3 * mesh.triangles.size());
  // Only vertices that a triangle uses: unused ones are not on the surface.
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const auto& t : mesh.triangles) {
    for (int32_t v : t) used[static_cast<size_t>(v)] = 1;
  }
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (used[v]) s.points.push_back(mesh.vertices[v]);
  }
  for (const auto& t : mesh.triangles) {
    for (size_t i = 0; i < 3; ++i) {
      const int32_t a = t[i];
      const int32_t b = t[(i + 1) % 3];
      if (a < b) {
        s.points.push_back((mesh.vertices[static_cast<size_t>(a)] + mesh.vertices[static_cast<size_t>(b)]) *
                           0.5);
      }
    }
  }
  s.centroid_offset = s.points.size();
  for (const auto& t : mesh.triangles) {
    s.points.push_back((mesh.vertices[static_cast<size_t>(t[0])] + mesh.vertices[static_cast<size_t>(t[1])] +
                        mesh.vertices[static_cast<size_t>(t[2])]) /
                       3.0);
  }
  return s;
}

struct OneSided {
  double hausdorff = 0.0;  // max over samples, model units
  double mean = 0.0;       // area-weighted centroid rule, model units
};

// Distances from the samples of `mesh` to `target`. The batch query is parallel; the
// reductions run sequentially in sample order, so the result does not depend on threads.
OneSided one_sided_distance(const TriangleMesh& mesh, const DistanceQuery& target) {
  OneSided result;
  if (mesh.triangles.empty()) return result;
  const Samples s = surface_samples(mesh);
  const std::vector<ClosestPoint> cp = target.closest_points(s.points);
  for (const ClosestPoint& c : cp) result.hausdorff = std::max(result.hausdorff, c.distance);
  double weighted = 0.0;
  double total_area = 0.0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3& a = mesh.vertices[static_cast<size_t>(tri[0])];
    const Vec3& b = mesh.vertices[static_cast<size_t>(tri[1])];
    const Vec3& c = mesh.vertices[static_cast<size_t>(tri[2])];
    const double area = 0.5 * norm(cross(b - a, c - a));
    weighted += area * cp[s.centroid_offset + t].distance;
    total_area += area;
  }
  result.mean = total_area > 0.0 ? weighted / total_area : 0.0;
  return result;
}

}  // namespace

std::vector<Sphere> medial_spheres(const MedialPoints& points, const std::vector<uint8_t>& keep) {
  std::vector<Sphere> spheres;
  for (size_t n = 0; n < points.size(); ++n) {
    if (keep.empty() || keep[n]) spheres.push_back({points.position[n], points.radius[n]});
  }
  return spheres;
}

SphereUnion::SphereUnion(const std::vector<Sphere>& spheres, const Options& options, const ProgressCallback& progress)
    : impl_(std::make_unique<Impl>()) {
  validate(spheres, options);
  const detail::LevelSetBackend& backend = detail::level_set_backend();
  Impl& u = *impl_;
  u.voxel_size = options.voxel_size;
  u.half_width_voxels = options.half_width_voxels;

  // Small balls are skipped by OpenVDB's own comparison, R = rad / dx < Rmin, so that the
  // reference rasterizer (ParticlesToLevelSet) would keep the same balls. A ball of radius 0
  // has no volume and is skipped even when min_radius_voxels is 0.
  const double inv_dx = 1.0 / options.voxel_size;
  std::vector<Sphere> kept;
  kept.reserve(spheres.size());
  for (const Sphere& s : spheres) {
    if (inv_dx * s.radius < options.min_radius_voxels || s.radius <= 0.0) {
      ++u.skipped;
    } else {
      kept.push_back(s);
    }
  }
  u.rasterized = static_cast<int64_t>(kept.size());
  // A grid too fine for its balls is refused by ball_union_band (InvalidInputError) once its
  // band outgrows max_leaves, before it exhausts memory.
  detail::BallUnionBandOptions band_options;
  band_options.voxel_size = options.voxel_size;
  band_options.background = static_cast<float>(options.half_width_voxels * options.voxel_size);
  std::function<void(int64_t, int64_t)> on_block;
  if (progress) on_block = [&](int64_t done, int64_t total) { progress("union of spheres (blocks)", done, total); };
  const detail::BallUnionBand band = detail::ball_union_band(kept, band_options, on_block);
  u.grid = backend.union_of_balls(band, options.voxel_size, options.half_width_voxels);
}

SphereUnion::~SphereUnion() = default;
SphereUnion::SphereUnion(SphereUnion&&) noexcept = default;
SphereUnion& SphereUnion::operator=(SphereUnion&&) noexcept = default;

double SphereUnion::voxel_size() const { return impl_->voxel_size; }
double SphereUnion::half_width_voxels() const { return impl_->half_width_voxels; }
int64_t SphereUnion::rasterized() const { return impl_->rasterized; }
int64_t SphereUnion::skipped() const { return impl_->skipped; }

double SphereUnion::volume() const { return impl_->grid->volume(); }

TriangleMesh SphereUnion::boundary_mesh() const {
  TriangleMesh mesh;
  // Adaptivity 0: a uniform quad mesh, one vertex per voxel the surface crosses, in an order
  // that depends on the grid only (ResultsDoNotDependOnThreads).
  const detail::LevelSetGrid::Contour contour = impl_->grid->contour();
  mesh.vertices.reserve(contour.points.size());
  for (const auto& p : contour.points) {
    mesh.vertices.push_back(
        {static_cast<double>(p[0]), static_cast<double>(p[1]), static_cast<double>(p[2])});
  }
  mesh.triangles.reserve(contour.triangles.size() + 2 * contour.quads.size());
  for (const auto& t : contour.triangles) {
    mesh.triangles.push_back(
        {static_cast<int32_t>(t[0]), static_cast<int32_t>(t[1]), static_cast<int32_t>(t[2])});
  }
  // Always the 0-2 diagonal: a fixed rule, so the split does not depend on the geometry's
  // rounding and the output is reproducible.
  for (const auto& q : contour.quads) {
    const auto a = static_cast<int32_t>(q[0]);
    const auto b = static_cast<int32_t>(q[1]);
    const auto c = static_cast<int32_t>(q[2]);
    const auto d = static_cast<int32_t>(q[3]);
    mesh.triangles.push_back({a, b, c});
    mesh.triangles.push_back({a, c, d});
  }
  mesh = weld_and_drop_collapsed(std::move(mesh));
  // volumeToMesh orients every component the same way; which way is a convention of the
  // library, so it is decided here by the sign of the enclosed volume.
  if (six_signed_volume(mesh, bounding_box(mesh).center()) < 0.0) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  }
  return mesh;
}

struct ReconstructionReference::Impl {
  const DistanceQuery* surface_query = nullptr;
  double voxel_size = 0.0;
  double half_width_voxels = 0.0;
  std::unique_ptr<detail::LevelSetGrid> solid;  // the solid's narrow-band level set
  double solid_volume = 0.0;
};

ReconstructionReference::ReconstructionReference(const DistanceQuery& surface_query, double voxel_size,
                                                 double half_width_voxels)
    : impl_(std::make_unique<Impl>()) {
  if (!(std::isfinite(voxel_size) && voxel_size > 0.0) || !(half_width_voxels >= 2.0)) {
    throw InvalidInputError("ReconstructionReference: voxel_size must be > 0 and half_width_voxels >= 2");
  }
  const detail::LevelSetBackend& backend = detail::level_set_backend();
  Impl& r = *impl_;
  r.surface_query = &surface_query;
  r.voxel_size = voxel_size;
  r.half_width_voxels = half_width_voxels;
  // The union's transform (the same voxel lattice, as CSG needs) and the same half width, so
  // both level sets share one background value.
  r.solid = backend.solid(surface_query.mesh(), voxel_size, half_width_voxels);
  r.solid_volume = r.solid->volume();
}

ReconstructionReference::~ReconstructionReference() = default;
ReconstructionReference::ReconstructionReference(ReconstructionReference&&) noexcept = default;
ReconstructionReference& ReconstructionReference::operator=(ReconstructionReference&&) noexcept = default;

ReconstructionQuality measure_reconstruction(const DistanceQuery& surface_query,
                                             const SphereUnion& sphere_union,
                                             const TriangleMesh& union_mesh) {
  return ReconstructionReference(surface_query, sphere_union.voxel_size(), sphere_union.half_width_voxels())
      .measure(sphere_union, union_mesh);
}

ReconstructionQuality ReconstructionReference::measure(const SphereUnion& sphere_union,
                                                       const TriangleMesh& union_mesh) const {
  const SphereUnion::Impl& u = *sphere_union.impl_;
  const Impl& r = *impl_;
  if (u.voxel_size != r.voxel_size || u.half_width_voxels != r.half_width_voxels) {
    throw InvalidInputError("ReconstructionReference: the union's grid differs from the reference's");
  }
  const DistanceQuery& surface_query = *r.surface_query;
  const TriangleMesh& surface = surface_query.mesh();
  ReconstructionQuality q;
  q.voxel_size = u.voxel_size;
  q.union_mesh_triangles = static_cast<int64_t>(union_mesh.triangles.size());

  // Volumes.
  q.solid_volume = r.solid_volume;
  q.union_volume = u.grid->volume();
  if (u.grid->active_voxels() > 0 && r.solid->active_voxels() > 0) {
    const double covered_volume = u.grid->intersection(*r.solid)->volume();
    // |U \ Omega| = |U| - |U n Omega|, not the measure of csgDifferenceCopy(U, Omega): medial
    // balls touch the surface, and where the two boundaries coincide max(phi_U, -phi_Omega)
    // is a valley that only touches 0. levelSetVolume's smeared Dirac delta (3 voxels wide)
    // counts part of such a valley as volume: the difference grid reports about 0.4 h * area
    // of phantom volume where the exact answer is 0 (measured: 1.3% of an ellipsoid filled
    // with 10^4 inscribed balls at 256 voxels; 5.9% for a ball tangent to an icosphere at 20
    // voxels per radius). The subtraction cancels it: where phi_U >= phi_Omega (U inside
    // Omega) the intersection grid equals the union grid voxel by voxel. Rounding can take
    // it a hair below 0, which is clamped.
    const double outside_volume = std::max(0.0, q.union_volume - covered_volume);
    const double solid_volume =
        q.solid_volume > 0.0 ? q.solid_volume : std::numeric_limits<double>::quiet_NaN();
    q.covered_fraction = covered_volume / solid_volume;
    q.outside_fraction = outside_volume / solid_volume;
  }

  // Distances, relative to the input's bbox diagonal.
  const double diagonal = surface_query.bbox().diagonal();
  const OneSided to_surface = one_sided_distance(union_mesh, surface_query);
  OneSided to_union;
  if (union_mesh.triangles.empty()) {
    // The distance to an empty set is infinite.
    to_union.hausdorff = std::numeric_limits<double>::infinity();
    to_union.mean = std::numeric_limits<double>::infinity();
  } else {
    const DistanceQuery union_query(weld_and_drop_collapsed(union_mesh));
    to_union = one_sided_distance(surface, union_query);
  }
  q.hausdorff_union_to_surface_rel = to_surface.hausdorff / diagonal;
  q.hausdorff_surface_to_union_rel = to_union.hausdorff / diagonal;
  q.hausdorff_rel = std::max(q.hausdorff_union_to_surface_rel, q.hausdorff_surface_to_union_rel);
  q.mean_union_to_surface_rel = to_surface.mean / diagonal;
  q.mean_surface_to_union_rel = to_union.mean / diagonal;
  q.mean_rel = 0.5 * (q.mean_union_to_surface_rel + q.mean_surface_to_union_rel);
  return q;
}

}  // namespace medial
