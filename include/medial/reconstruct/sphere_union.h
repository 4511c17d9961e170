// The union of medial spheres as a narrow-band level set (OpenVDB), its boundary mesh, and
// how well it reconstructs the input solid (docs/sheets-and-spheres.md, "Union of medial spheres").
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "medial/mesh/triangle_mesh.h"
#include "medial/progress.h"
#include "medial/sample/medial_points.h"
#include "medial/vec3.h"

namespace medial {

class DistanceQuery;

// A ball of the medial sphere set, model units.
struct Sphere {
  Vec3 center;
  double radius = 0.0;
};

// The medial balls (x_n, r_n) of the points with keep[n] != 0 (all when keep is empty).
std::vector<Sphere> medial_spheres(const MedialPoints& points, const std::vector<uint8_t>& keep = {});

// Union of balls rasterized as a signed-distance level set on a grid of cubic voxels of edge
// `voxel_size` (model units), negative inside, with OpenVDB's ParticlesToLevelSet values
// (computed only in the narrow band, docs/sheets-and-spheres.md). A ball is represented only
// when its radius is at least `min_radius_voxels` voxels; smaller balls are skipped and
// counted, never silently lost.
class SphereUnion {
 public:
  struct Options {
    double voxel_size = 0.0;        // level-set voxel edge, model units (> 0)
    double half_width_voxels = 3.0;  // narrow band on each side, voxels (>= 2)
    double min_radius_voxels = 1.0;  // smaller balls are skipped (counted in skipped())
  };
  // `progress`, when set, hears ("union of spheres (blocks)", blocks done, blocks) from worker
  // threads while the band is computed; a block is a cube of 32^3 voxels. Throws
  // InvalidInputError when the band would need more than 2^19 leaves of 8^3 voxels (about
  // 2.3 GB while the grid is built): the grid is too fine for its balls.
  SphereUnion(const std::vector<Sphere>& spheres, const Options& options, const ProgressCallback& progress = {});
  ~SphereUnion();
  SphereUnion(SphereUnion&&) noexcept;
  SphereUnion& operator=(SphereUnion&&) noexcept;

  double voxel_size() const;
  double half_width_voxels() const;
  int64_t rasterized() const;  // balls in the level set
  int64_t skipped() const;     // balls below min_radius_voxels
  double volume() const;       // of the level set's interior, model units^3
  // The zero level set as a closed triangle mesh (quads split), outward normals.
  TriangleMesh boundary_mesh() const;

 private:
  // The level set (an OpenVDB grid) stays in the .cpp; ReconstructionReference measures it
  // against the solid's level set, so it may read it.
  friend class ReconstructionReference;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reconstruction error of a sphere union against the solid bounded by `surface` (a prepared
// closed mesh with outward normals). Volumes come from level sets of both at the union's voxel
// size (OpenVDB CSG and level-set measure); distances from exact point-triangle distances at
// samples of both surfaces (vertices, edge midpoints and triangle centroids; the mean is
// area-weighted by the centroid rule).
struct ReconstructionQuality {
  double voxel_size = 0.0;         // of the level sets, model units
  double solid_volume = 0.0;       // |Omega| of the solid's level set, model units^3
  double union_volume = 0.0;       // |U|
  double covered_fraction = 0.0;   // |U intersect Omega| / |Omega|
  double outside_fraction = 0.0;   // |U minus Omega| / |Omega| (about 0: medial balls are inscribed)
  // Distances between the union's boundary mesh and the input surface, / bbox diagonal of the
  // input. Two-sided Hausdorff = max of the one-sided ones; two-sided mean = their average.
  double hausdorff_rel = 0.0;
  double hausdorff_union_to_surface_rel = 0.0;
  double hausdorff_surface_to_union_rel = 0.0;
  double mean_rel = 0.0;
  double mean_union_to_surface_rel = 0.0;
  double mean_surface_to_union_rel = 0.0;
  int64_t union_mesh_triangles = 0;
};

// `surface_query` is the DistanceQuery of the input surface; `union_mesh` is
// sphere_union.boundary_mesh() (passed in so a caller that writes it computes it once).
ReconstructionQuality measure_reconstruction(const DistanceQuery& surface_query, const SphereUnion& sphere_union,
                                             const TriangleMesh& union_mesh);

// The input solid as measure_reconstruction sees it, built once for a union grid (voxel size
// and half width), so that several unions on that grid (before and after simplification) are
// measured without rebuilding the solid's level set. Keeps a reference to surface_query.
class ReconstructionReference {
 public:
  ReconstructionReference(const DistanceQuery& surface_query, double voxel_size, double half_width_voxels);
  ~ReconstructionReference();
  ReconstructionReference(ReconstructionReference&&) noexcept;
  ReconstructionReference& operator=(ReconstructionReference&&) noexcept;
  // Throws InvalidInputError when the union's grid is not the reference's.
  ReconstructionQuality measure(const SphereUnion& sphere_union, const TriangleMesh& union_mesh) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace medial
