// Per-vertex curvature of the input mesh from the medial boundary samples (spec 7, our
// design: the paper only says the estimates are projected onto B and gaps are filled from
// neighbouring surface points).
//
// 1. Every valid side of a medial point is a boundary sample: its point b = x + U, normal
//    n_b = U^ and tensor II_b = k1 d1 d1^T + k2 d2 d2^T.
// 2. Each vertex v (normal n_v, Max weights) averages the samples within `radius` whose
//    normals agree (n_b . n_v > min_normal_dot), weighted by exp(-|b - v|^2 / 2 sigma^2)
//    (radius and sigma scale with the medial smoothing sigma, which already spans a facet)
//    (n_b . n_v), each tensor re-expressed in v's frame (trimesh2's proj_curv): "measured".
// 3. Vertices that no sample reaches take, ring by ring, the point-area-weighted average of
//    their measured or already filled 1-ring neighbours' tensors: "propagated". A ring only
//    reads the tensors of earlier rings, so the result does not depend on vertex order.
// 4. A connected component of the mesh that no sample reaches at all (a sphere, whose medial
//    locus is its centre) and whose vertices all lie on one medial ball, within
//    cap_tolerance_rel_sigma x sigma of its sphere, gets that ball's curvature (+1/r, +1/r),
//    exact for the union of spheres (spec 7.3's option); it counts as measured (`sphere_cap`).
//    Brute force over the balls, skipped (and reported) past 2e8 vertex-ball pairs.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "medial/curvature/medial_curvature.h"
#include "medial/curvature/vertex_curvature.h"
#include "medial/mesh/triangle_mesh.h"

namespace medial {

enum class CurvatureSource : uint8_t { None = 0, Measured = 1, Propagated = 2 };

struct CurvatureMapOptions {
  // R_map, model units; when unset radius_rel_sigma x the medial smoothing sigma (spec 7.2:
  // 2 h with sigma = h).
  std::optional<double> radius;
  double radius_rel_sigma = 2.0;
  // sigma of the Gaussian weight, model units; when unset sigma_rel_sigma x the medial
  // smoothing sigma.
  std::optional<double> sigma;
  double sigma_rel_sigma = 1.0;
  // Samples whose normal is not within acos(min_normal_dot) of the vertex normal are ignored
  // (the other side of a thin part). (-1, 1).
  double min_normal_dot = 0.5;
  // Propagation stops after this many rings (>= 0); vertices still unreached have source None.
  int32_t max_propagation_rings = 50;
  // Step 4's tolerance, x the medial smoothing sigma (>= 0; 0 turns step 4 off).
  double cap_tolerance_rel_sigma = 1.0;
  void validate() const;  // throws InvalidInputError naming the field
};

struct MappedCurvature {
  VertexCurvature curvature;           // zero curvature where source is None
  std::vector<CurvatureSource> source;  // #V
  int64_t measured = 0, propagated = 0, unreached = 0;
  int32_t rings = 0;                   // propagation rings used
  int64_t sphere_cap = 0;              // of the measured: on a medial ball's cap (step 4)
  bool caps_skipped = false;           // step 4 was too large to run
  int64_t samples = 0;                 // valid boundary samples
};

// `mesh` is the prepared input (outward normals). Deterministic; parallel over vertices.
MappedCurvature map_curvature_to_mesh(const TriangleMesh& mesh, const MedialCurvature& medial,
                                      const CurvatureMapOptions& options = {});

}  // namespace medial
