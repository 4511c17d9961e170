// Test solids of poor mesh quality with the geometry of a shape from analytic_shapes.h: every
// vertex lies exactly on the smooth surface (up to rounding), only the spacing and the
// triangulation change. For the question whether a curvature estimator depends on the mesh.
//
// Depends only on include/medial/vec3.h and include/medial/mesh/triangle_mesh.h.
#pragma once

#include <cstdint>

#include "medial/mesh/triangle_mesh.h"
#include "medial/vec3.h"

namespace medial::test {

// The thick cylindrical wall {r_in <= rho <= r_out, 0 <= z <= height} of
// make_cylindrical_wall, irregularly tessellated:
//   - the outer and inner walls have height_segments + 1 rings of `segments` vertices each,
//     exactly on their circles; ring k is at z_k = height k / height_segments, the interior
//     rings moved by up to z_jitter_rel_step * height / height_segments (z_0 = 0 and
//     z_H = height exactly);
//   - on every ring independently, vertex j is at angle 2 pi (j + angle_jitter_rel_step s) /
//     segments, s uniform on [-1, 1] (SplitMix64 from `seed`), so consecutive rings are not
//     aligned and the triangles between them are skewed;
//   - each quad between two rings is split along a diagonal chosen at random;
//   - each cap is one band of triangles zipping the inner and the outer cap ring by angle
//     (no interior vertex), long and thin triangles of radial extent r_out - r_in.
// With segments >> height_segments the wall triangles are long and thin as well.
// Closed, manifold, outward (CCW) oriented, genus 1.
// Throws std::invalid_argument unless 0 < r_in < r_out, height > 0, segments >= 8,
// height_segments >= 1, 0 <= angle_jitter_rel_step <= 0.45 and 0 <= z_jitter_rel_step <= 0.45.
TriangleMesh make_irregular_cylindrical_wall(double r_in, double r_out, double height, int segments,
                                             int height_segments, double angle_jitter_rel_step,
                                             double z_jitter_rel_step, uint64_t seed);

}  // namespace medial::test
