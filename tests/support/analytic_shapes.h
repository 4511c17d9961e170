// Analytic test solids as closed, outward-oriented triangle meshes.
//
// Every mesh returned here is watertight, edge- and vertex-manifold and consistently oriented
// (triangles counter-clockwise seen from outside, so the signed volume is positive). Vertices
// are shared: no two vertices have the same coordinates. The meshes are built from index
// grids, never by welding, so the topology is exact by construction; tests/unit/test_support.cpp
// checks it anyway with an independent edge count.
//
// This file depends only on include/medial/vec3.h and include/medial/mesh/triangle_mesh.h, so
// the shapes are an oracle independent of the library under test.
//
// Units: whatever unit the caller passes lengths in ("model units"); angles in radians.
#pragma once

#include "medial/mesh/triangle_mesh.h"
#include "medial/vec3.h"

namespace medial::test {

// ---------------------------------------------------------------------------------------------
// Box
// ---------------------------------------------------------------------------------------------

// Axis-aligned box [-hx, hx] x [-hy, hy] x [-hz, hz] centred at the origin.
//   half_sizes:   (hx, hy, hz), each > 0, model units.
//   subdivisions: number of cells along the longest edge (>= 1). An axis of half size h gets
//                 max(1, round(subdivisions * h / h_max)) cells, so cells are nearly cubic.
// Each face is a conforming grid of those cells, every cell split into two triangles. The
// geometry is exact: the face planes are at exactly +-h (node i is h * (2i - n) / n).
// Triangles: 4 * (nx*ny + ny*nz + nz*nx). Throws std::invalid_argument on bad input.
TriangleMesh make_box(Vec3 half_sizes, int subdivisions);

// Closed-form volume 8 hx hy hz of the box; the mesh encloses exactly this volume.
double box_volume(Vec3 half_sizes);

// ---------------------------------------------------------------------------------------------
// Icosphere and ellipsoid
// ---------------------------------------------------------------------------------------------

// Sphere of the given radius centred at the origin: a regular icosahedron (which has the three
// coordinate planes as mirror planes) refined `subdivisions` times by 1-to-4 midpoint splits,
// every vertex projected radially onto the sphere. 20 * 4^subdivisions triangles,
// 10 * 4^subdivisions + 2 vertices. The mesh is symmetric under x -> -x, y -> -y and z -> -z.
// Throws std::invalid_argument unless radius > 0 and 0 <= subdivisions <= 8.
TriangleMesh make_icosphere(double radius, int subdivisions);

// Rigorous upper bound (model units) of the Hausdorff distance between make_icosphere(radius,
// subdivisions) and the sphere. Derivation: the three vertices of a triangle T lie on the
// sphere, so the foot of the perpendicular from the centre onto T's plane is T's circumcentre
// and the plane is at distance sqrt(R^2 - rho_T^2) from the centre (rho_T = circumradius).
//  - mesh -> sphere: T lies in the ball, so a point p of T is R - |p| <= R - sqrt(R^2 - rho_T^2)
//    from the sphere;
//  - sphere -> mesh: the chord triangles are the radial projections of a tiling of the sphere
//    by geodesic triangles, so the ray from the centre through a sphere point q meets some
//    chord triangle T at p, and |q - p| = R - |p| <= the same quantity.
// The bound is max over T of R - sqrt(R^2 - rho_T^2), computed on the actual mesh.
double icosphere_deviation_bound(double radius, int subdivisions);

// Ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1: make_icosphere(1, subdivisions) with each vertex
// scaled by diag(a, b, c), so every vertex lies on the ellipsoid (up to rounding, <= 1e-15
// relative) and the mesh keeps the three mirror symmetries. Orientation is preserved because
// the scale factors are positive. Expects a >= b > c > 0 (the medial-surface closed forms in
// oracles.h need it); throws std::invalid_argument otherwise.
TriangleMesh make_ellipsoid(double a, double b, double c, int subdivisions);

// Closed-form volume (4/3) pi a b c of the smooth ellipsoid (the mesh encloses slightly less).
double ellipsoid_volume(double a, double b, double c);

// Rigorous upper bound (model units) of the Hausdorff distance between make_ellipsoid(a, b, c,
// subdivisions) and the smooth ellipsoid. Derivation: the mesh and the ellipsoid are the images
// of the unit icosphere mesh and the unit sphere under S = diag(a, b, c). S is Lipschitz with
// constant max(a, b, c), so it multiplies every distance, and therefore both one-sided
// Hausdorff distances, by at most max(a, b, c):
//   bound = max(a, b, c) * icosphere_deviation_bound(1, subdivisions).
double ellipsoid_deviation_bound(double a, double b, double c, int subdivisions);

// ---------------------------------------------------------------------------------------------
// Thick cylindrical wall (pipe segment)
// ---------------------------------------------------------------------------------------------

// Thick closed cylindrical wall around the z axis: {r_in <= sqrt(x^2 + y^2) <= r_out,
// 0 <= z <= height}, with flat annular caps. It is the revolution of the rectangle
// [r_in, r_out] x [0, height] of the (rho, z) half-plane, so it has genus 1 (Euler
// characteristic 0).
//   segments:        vertices around each circle (>= 3); vertex j is at angle 2 pi j / segments,
//                    exactly on its circle.
//   height_segments: edges along z on the inner and outer walls (>= 1).
//   radial_segments: edges along rho on each cap (>= 1).
// Triangles: 2 * segments * 2 * (height_segments + radial_segments).
// Throws std::invalid_argument unless 0 < r_in < r_out, height > 0 and the counts are valid.
TriangleMesh make_cylindrical_wall(double r_in, double r_out, double height, int segments,
                                   int height_segments, int radial_segments);

// Closed-form volume pi (r_out^2 - r_in^2) height of the smooth wall.
double cylindrical_wall_volume(double r_in, double r_out, double height);

// Exact volume of make_cylindrical_wall(...): the wall between two regular polygons,
// (segments / 2) sin(2 pi / segments) (r_out^2 - r_in^2) height.
double cylindrical_wall_mesh_volume(double r_in, double r_out, double height, int segments);

// Rigorous upper bound (model units) of the Hausdorff distance between the wall mesh and the
// smooth wall, r_out (1 - cos(pi / segments)). Derivation: a chord between two neighbouring
// vertices of a circle of radius r stays within r (1 - cos(pi / segments)) of the circle (the
// sagitta), and every point of the circle is within the same distance of the chord, measured
// along the radius. The outer and inner walls are ruled by such chords along z; the caps are
// the flat region between the two polygons, which differs from the true annulus only in
// slivers of radial width <= the sagitta. Each mesh point is thus moved radially by at most
// r_in (1 - cos) <= r_out (1 - cos) to reach the smooth surface and vice versa. 1e-14 r_out is
// added for the rounding of the vertex coordinates.
double cylindrical_wall_deviation_bound(double r_in, double r_out, double height, int segments);

// ---------------------------------------------------------------------------------------------
// Non-convex solid with a reflex edge
// ---------------------------------------------------------------------------------------------

// Extruded L: the planar L {0 <= x <= arm, 0 <= y <= thickness} U {0 <= x <= thickness,
// 0 <= y <= arm} extruded over 0 <= z <= height. It has one reflex (concave, 270-degree) edge,
// the segment x = y = thickness, 0 <= z <= height, and two reflex vertices at its ends.
//   subdivisions: cells along `arm` (>= 1); [0, thickness], [thickness, arm] and [0, height]
//                 get max(1, round(subdivisions * length / arm)) cells each, so the reflex
//                 edge is a grid line and the faces are conforming grids.
// Throws std::invalid_argument unless 0 < thickness < arm and height > 0.
TriangleMesh make_non_convex_solid(double arm, double thickness, double height, int subdivisions);

// Closed-form volume (2 arm thickness - thickness^2) height; the mesh encloses exactly this.
double non_convex_solid_volume(double arm, double thickness, double height);

// ---------------------------------------------------------------------------------------------
// Spheres of poorer mesh quality (for curvature estimators' dependence on the tessellation)
// ---------------------------------------------------------------------------------------------

// make_icosphere(radius, subdivisions) with every vertex moved tangentially by a pseudo-random
// offset and projected back onto the sphere, so every vertex still lies on it (up to rounding)
// and the exact curvature is still 1/radius everywhere. The offset is
// jitter_rel_edge * L * (s t1 + w t2), L the mean edge length of the unjittered mesh, (t1, t2)
// an orthonormal tangent basis at the vertex and s, w uniform on [-1, 1] from SplitMix64 seeded
// with `seed` (portable: the same mesh on every platform). The topology is unchanged; each
// vertex moves at most 0.36 L for jitter_rel_edge <= 0.25, which keeps the triangles
// outward-oriented in practice (not proven; test_rusinkiewicz_curvature.cpp checks it).
// Throws std::invalid_argument unless radius > 0, 0 <= subdivisions <= 8 and
// 0 <= jitter_rel_edge <= 0.25.
TriangleMesh make_jittered_icosphere(double radius, int subdivisions, double jitter_rel_edge,
                                     uint64_t seed);

// Latitude-longitude ("UV") sphere of the given radius: two poles and rings = latitude_bands - 1
// rings of `longitude_segments` vertices at polar angles pi i / latitude_bands, longitudes
// 2 pi j / longitude_segments, all exactly on the sphere. Pole caps are triangle fans, the
// bands quads split along (i, j)-(i+1, j+1). With longitude_segments >> latitude_bands the
// triangles are long and thin (and slivers near the poles). Outward (CCW) orientation.
// Vertices: 2 + (latitude_bands - 1) longitude_segments; triangles: 2 longitude_segments
// (latitude_bands - 1). Throws std::invalid_argument unless radius > 0,
// longitude_segments >= 3 and latitude_bands >= 2.
TriangleMesh make_uv_sphere(double radius, int longitude_segments, int latitude_bands);

}  // namespace medial::test
