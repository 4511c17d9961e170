// Test solids whose boundary principal curvatures are known in closed form, for testing
// curvature estimators: a torus, a capsule, a flat-capped rod, a pipe elbow and a bumpy
// star-shaped blob, plus poorly tessellated meshes (jittered UV rows with slivers, anisotropic
// cube-sphere strips) of the unit sphere, the blob and the ellipsoid. Each shape comes with a
// mesh builder, its volume and a truth function returning the exact curvature at the surface
// point nearest to (or a documented projection of) a query point.
//
// Meshes: closed, edge- and vertex-manifold, outward oriented (triangles counter-clockwise seen
// from outside, so the signed volume is positive), no zero-area triangle, no two vertices with
// the same coordinates. They are built from index grids, never by welding, so the topology is
// exact by construction (tests/unit/test_curvature_shapes.cpp checks it independently). Every
// vertex lies exactly on the smooth surface up to rounding (~1e-15 relative).
//
// Curvature conventions (as in the library): outward unit normal n; the shape operator
// S v = D_v n (the derivative of the outward normal along a tangent v), so convex is positive
// (a sphere of radius R has k1 = k2 = +1/R) and a saddle has k1 > 0 > k2. k1 >= k2 BY VALUE;
// d1, d2 are unit, tangent, orthogonal principal directions (S d1 = k1 d1, S d2 = k2 d2) with
// d1 x d2 = n. Where k1 = k2 (umbilics, flat parts) d1 is any unit tangent (the one chosen is
// documented per shape) and d2 = n x d1.
//
// Units: lengths in model units, curvatures in 1 / model units, angles in radians.
// Randomness: SplitMix64 seeded by a parameter, so every mesh is the same on every platform.
// Bad parameters (non-finite, out of range, wrong counts) throw std::invalid_argument.
//
// Dependencies: include/medial/vec3.h, include/medial/mesh/triangle_mesh.h and
// tests/support/analytic_shapes.h (make_icosphere for the blob's directions; the ellipsoid
// icosphere is make_ellipsoid there), which itself uses only the first two. Nothing of the
// library under test is used, so these are oracles independent of it.
#pragma once

#include <cstdint>

#include "medial/mesh/triangle_mesh.h"
#include "medial/vec3.h"

namespace medial::test {

// Exact boundary curvature at one surface point.
struct SurfaceCurvature {
  Vec3 point;                 // the surface point (nearest point or documented projection)
  Vec3 normal;                // outward unit normal at `point`
  double k1 = 0.0, k2 = 0.0;  // principal curvatures, 1 / model units, k1 >= k2, convex > 0
  Vec3 d1, d2;                // unit principal directions of k1 and k2; d1 x d2 = normal
};

// false where a truth function reports an undefined curvature (the flat-capped rod's rim),
// i.e. where it returned NaN.
bool curvature_defined(const SurfaceCurvature& c);

// ---------------------------------------------------------------------------------------------
// Torus
// ---------------------------------------------------------------------------------------------

// Ring torus around the z axis, centred at the origin: major radius R (axis to tube centre),
// minor (tube) radius r, 0 < r < R. Parametrisation, theta around z, phi around the tube
// measured from the outer equator towards +z:
//   x(theta, phi) = ((R + r cos phi) cos theta, (R + r cos phi) sin theta, r sin phi).
// Vertex (i, j) at theta = 2 pi i / major_segments, phi = 2 pi j / minor_segments; each quad
// (i, j), (i+1, j), (i+1, j+1), (i, j+1) (counter-clockwise from outside, since
// x_theta x x_phi points outward) is split along (i, j)-(i+1, j+1).
// Vertices: major_segments * minor_segments; triangles: twice that. Genus 1 (Euler
// characteristic 0). Suggested ~31k triangles: make_torus(1, 0.35, 192, 80) (V 15360).
// Throws std::invalid_argument unless 0 < r < R (finite), major_segments >= 3 and
// minor_segments >= 3.
TriangleMesh make_torus(double R, double r, int major_segments, int minor_segments);

// Volume 2 pi^2 R r^2 of the smooth torus (model units cubed).
double torus_volume(double R, double r);

// Exact volume of make_torus(R, r, nu, nv): nu sin(2 pi / nu) R (nv / 2) sin(2 pi / nv) r^2.
// (The mesh is the regular nv-gon of circumradius r swept around z by nu chords; a wedge
// between two meridian planes Delta apart has volume sin(Delta) * area * centroid radius, and
// the quads are planar isosceles trapezoids, so the split does not matter.)
double torus_mesh_volume(double R, double r, int major_segments, int minor_segments);

// Curvature at the torus point nearest to p. Projection: theta = atan2(y, x) (theta = 0 on
// the z axis, where every theta is equally near), then phi = atan2(z, rho - R) with
// rho = hypot(x, y) (phi = 0 when p is on the core circle rho = R, z = 0), point = x(theta,
// phi). Outward normal n = (cos phi cos theta, cos phi sin theta, sin phi).
// Curvatures: meridian (around the tube) 1/r; parallel (around z) cos(phi) / (R + r cos phi),
// which is 1/(R + r) on the outer equator, 0 on the top and bottom circles and -1/(R - r) on
// the inner equator; it is always < 1/r, so
//   k1 = 1/r,                            d1 = (-sin phi cos theta, -sin phi sin theta, cos phi),
//   k2 = cos(phi) / (R + r cos(phi)),    d2 = n x d1 = (sin theta, -cos theta, 0).
// Gaussian curvature K = cos(phi) / (r (R + r cos phi)): negative (saddle) on the inner half
// cos(phi) < 0. Throws std::invalid_argument unless 0 < r < R and p is finite.
SurfaceCurvature torus_curvature(double R, double r, Vec3 p);

// ---------------------------------------------------------------------------------------------
// Capsule (rod with hemispherical caps) and flat-capped rod
// ---------------------------------------------------------------------------------------------

// Capsule along the z axis: all points within distance r of the segment from (0, 0, -h) to
// (0, 0, h), h = half_length. Its boundary is the cylinder side rho = r for |z| <= h and two
// hemispheres of radius r centred at (0, 0, +-h). Built as rings of segments_around vertices
// at angles 2 pi j / segments_around (the same on every ring):
//   - side: segments_along + 1 rings at z = h (2k - segments_along) / segments_along;
//   - each cap: cap_rings - 1 rings at polar angle beta = (pi/2) i / cap_rings from the pole
//     (rho = r sin beta, z = +-(h + r cos beta)), i = 1 .. cap_rings - 1, and a pole vertex
//     (0, 0, +-(h + r)) joined to the last ring by a triangle fan.
// The side's end rings are exactly at z = -h and z = h.
// Vertices V = segments_around (segments_along + 2 cap_rings - 1) + 2; triangles 2 (V - 2).
// Genus 0. Suggested ~32k triangles: make_capsule(0.5, 1, 128, 64, 32) (V 16258, T 32512).
// Throws std::invalid_argument unless r > 0, half_length > 0 (finite), segments_around >= 3,
// segments_along >= 1 and cap_rings >= 1.
TriangleMesh make_capsule(double r, double half_length, int segments_around, int segments_along,
                          int cap_rings);

// Volume 2 pi r^2 h + (4/3) pi r^3 of the smooth capsule.
double capsule_volume(double r, double half_length);

// Curvature at the capsule point nearest to p: c = (0, 0, clamp(z, -h, h)) is the nearest
// point of the axis segment, point = c + r w with w = (p - c) / |p - c| (w = (1, 0, 0) when p
// is on the segment itself). normal = w.
//   side (|z| <= h, seam rings included): k1 = 1/r, d1 = (-sin theta, cos theta, 0) (around),
//                                         k2 = 0,   d2 = (0, 0, 1) (along the axis);
//   caps (|z| > h): k1 = k2 = 1/r (umbilic), d1 = (-sin theta, cos theta, 0) as on the side
//                   (a tangent basis from the normal at the poles), d2 = n x d1.
// The surface is C^1 but not C^2 at the seams |z| = h: k2 jumps from 0 to 1/r there, so
// estimators are expected to smear over about one ring on each side.
// Throws std::invalid_argument unless r > 0, half_length > 0 and p is finite.
SurfaceCurvature capsule_curvature(double r, double half_length, Vec3 p);

// Flat-capped rod (solid cylinder) {rho <= r, |z| <= h}, h = half_length: the capsule's side
// rings (segments_along + 1 of them, z = h (2k - segments_along) / segments_along, the first
// and last being the rims) and on each flat disc cap_rings - 1 rings at rho = r i / cap_rings,
// i = cap_rings - 1 .. 1, plus a centre vertex (0, 0, +-h) joined by a fan. The two rims
// rho = r, z = +-h are 90-degree creases (convex edges).
// The rim rings are exactly at z = +-h, coplanar with the discs.
// Vertices V = segments_around (segments_along + 2 cap_rings - 1) + 2; triangles 2 (V - 2).
// Suggested: make_flat_capped_rod(0.5, 1, 128, 64, 32) (V 16258, T 32512).
// Throws std::invalid_argument as make_capsule.
TriangleMesh make_flat_capped_rod(double r, double half_length, int segments_around, int segments_along,
                                  int cap_rings);

// Volume 2 pi r^2 h of the smooth rod.
double flat_capped_rod_volume(double r, double half_length);

// Curvature at the rod point nearest to p. In the meridian half-plane of p (rho, z), the
// boundary is the three segments top {z = h, rho <= r}, side {rho = r, |z| <= h}, bottom
// {z = -h, rho <= r}; the nearest point on them (ties: side, then top, then bottom) revolved
// back to p's angle theta (theta = 0 on the axis) is `point`.
//   side: n = (cos theta, sin theta, 0), k1 = 1/r, d1 = (-sin theta, cos theta, 0),
//         k2 = 0, d2 = (0, 0, 1);
//   caps: n = (0, 0, +-1), k1 = k2 = 0, d1 = (1, 0, 0), d2 = n x d1 = (0, +-1, 0).
// At the rims the surface has a crease and no curvature: if `point` is within rim_tolerance
// (model units, >= 0) of a rim circle, normal, k1, k2, d1 and d2 are all quiet NaN
// (curvature_defined() is false) and only `point` is set. The mesh's rim vertices are on the
// rim only up to rounding, so pass at least ~1e-12 (r + h) to catch them; pass a band of a
// few edge lengths to exclude also the vertices whose neighbourhoods straddle the crease.
// Throws std::invalid_argument unless r > 0, half_length > 0, rim_tolerance >= 0 and p is
// finite.
SurfaceCurvature flat_capped_rod_curvature(double r, double half_length, Vec3 p, double rim_tolerance);

// ---------------------------------------------------------------------------------------------
// Pipe elbow
// ---------------------------------------------------------------------------------------------

// Solid tube of radius r around a planar centreline in z = 0 made of three parts, plus
// hemispherical caps of radius r at both ends:
//   straight 1: (-L, 0, 0) -> (0, 0, 0), heading +x;
//   bend:       quarter circle of radius Rb = bend_radius about (0, Rb, 0),
//               c(psi) = (Rb sin psi, Rb (1 - cos psi), 0), psi in [0, pi/2], turning towards +y;
//   straight 2: (Rb, Rb, 0) -> (Rb, Rb + L, 0), heading +y;
// L = straight_length. The centreline is C^1 with curvature 1/Rb on the bend, so for Rb > r
// the tube is embedded and its boundary is exactly the set of points at distance r from the
// centreline (the reach of the centreline is Rb: it has no double normals).
// Tessellation: rings of segments_around vertices; a ring about centre c with unit tangent t is
// c + r (cos a u + sin a v), a = 2 pi j / segments_around, with the rotation-minimising frame
// v = (0, 0, 1), u = v x t = (-t.y, t.x, 0) (on the bend pointing towards the bend centre), so
// u x v = t. straight_segments bands on each straight, bend_segments bands on the bend
// (psi_l = (pi/2) l / bend_segments), cap_rings latitude bands on each cap (as make_capsule).
// The joint rings at (0, 0, 0) and (Rb, Rb, 0) are single rings shared by both neighbouring
// parts (computed once, from the straight part's frame), so the mesh is closed and manifold.
// Vertices V = segments_around (2 straight_segments + bend_segments + 2 cap_rings - 1) + 2;
// triangles 2 (V - 2). Genus 0. Suggested ~24k triangles:
// make_pipe_elbow(0.3, 1, 1.5, 64, 48, 64, 16) (V 12226, T 24448).
// Throws std::invalid_argument unless r > 0, bend_radius > r, straight_length > 0 (finite),
// segments_around >= 3, straight_segments >= 1, bend_segments >= 1 and cap_rings >= 1.
TriangleMesh make_pipe_elbow(double r, double bend_radius, double straight_length, int segments_around,
                             int straight_segments, int bend_segments, int cap_rings);

// Volume pi r^2 (2 L + pi Rb / 2) + (4/3) pi r^3 of the smooth elbow (Pappus for the bend).
double pipe_elbow_volume(double r, double bend_radius, double straight_length);

// Curvature at the elbow point nearest to p. The nearest centreline point c is the best of the
// three parts' nearest points (straight: clamped projection; bend: the circle point in p's
// direction about the bend axis, psi clamped to [0, pi/2]); exact ties go to the earlier part
// in the order straight 1, bend, straight 2. point = c + r w, w = (p - c) / |p - c| (w = u when
// p is on the centreline), normal = w. With t the centreline tangent at c:
//   straights: k1 = 1/r, d1 = t x w (around the tube), k2 = 0, d2 = t;
//   bend:      as torus_curvature with R = Rb: cos(phi) = -w . u (phi = 0 on the outer side,
//              away from the bend centre), k1 = 1/r, d1 = t x w,
//              k2 = cos(phi) / (Rb + r cos(phi)) (negative, a saddle, on the inner half),
//              d2 = t;
//   caps (c is an end point and p lies beyond its end plane, e.g. x < -L):
//              k1 = k2 = 1/r, d1 = t x w (a tangent basis from the normal at the cap's tip),
//              d2 = n x d1.
// The surface is C^1 but not C^2 at the four seam circles (the joints in the planes x = 0 and
// y = Rb, the cap junctions in x = -L and y = Rb + L): k2 jumps there.
// Throws std::invalid_argument on the parameters make_pipe_elbow rejects or a non-finite p.
SurfaceCurvature pipe_elbow_curvature(double r, double bend_radius, double straight_length, Vec3 p);

// ---------------------------------------------------------------------------------------------
// Bumpy star-shaped blob
// ---------------------------------------------------------------------------------------------

// The blob's surface is { rho(u) u : u unit }, rho(u) = 1 + A f(u), with the fixed polynomial
//   f(u) = 3 ux uy uz - 2.5 (ux^6 + uy^6 + uz^6 - 3/7) + 0.3 (ux^2 - uz^2)
// (each bracket has mean 0 over the sphere, so the mean radius is 1). The sextic term digs a
// dent at each of the six axis directions, the quadric term makes them unequal (f = -1.13 at
// +-x, -1.43 at +-y, -1.73 at +-z) and the cubic term raises the four octant directions with
// ux uy uz > 0 (f = 1.37 at (1, 1, 1)/sqrt 3) and lowers the other four, so the only
// symmetries left are the rotations by pi about the coordinate axes (sign flips of two
// coordinates). f ranges over about [-1.729, 1.383].
// At A = 0.12 (make_blob(0.12, 5) vertices): 22.3% saddles (k1 > 0 > k2), 6.5% concave
// (k1 < 0; every axis dent floor is concave in both directions, e.g. k = (-1.20, -2.35) at
// +-z, (-0.62, -1.59) at +-x), 71% convex; k in [-2.35, 2.60]. For comparison A = 0.10:
// 17.6% saddles, 4.9% concave; A = 0.15: 29% and 7.9%; A = 0.08: 13% and 1.6%.
// Star-shaped and smooth: |f| <= 1/sqrt(3) + 2.5 (1 - 3/7) + 0.3 < 2.31, so rho > 0 for
// |A| <= 0.4 (the bound the functions below enforce).
// Reference scale for relative curvature errors: R = 1 (kBlobReferenceRadius), i.e. divide
// curvature errors by 1/R = 1.
inline constexpr double kBlobReferenceRadius = 1.0;

// f(u) above, evaluated at u as given (the caller passes a unit vector).
double blob_function(Vec3 u);

// rho(u) = 1 + A f(u / |u|); u non-zero.
double blob_radius(double amplitude, Vec3 u);

// The implicit function F(x) = |x| - 1 - A f(x / |x|): 0 on the blob, < 0 inside, > 0
// outside; |grad F| >= 1 everywhere (the radial derivative is 1), so the level set is regular.
double blob_implicit(double amplitude, Vec3 x);

// make_icosphere(1, subdivisions) (analytic_shapes.h) with every vertex direction u mapped to
// rho(u) u. 20 * 4^s triangles, 10 * 4^s + 2 vertices (s = 5: V 10242, T 20480).
// Throws std::invalid_argument unless |amplitude| <= 0.4 (finite) and 0 <= subdivisions <= 8.
TriangleMesh make_blob(double amplitude, int icosphere_subdivisions);

// Volume (1/3) integral over the unit sphere of rho(u)^3 of the smooth blob, by a product rule
// (64-point Gauss-Legendre in uz times the 128-point trapezoid rule in the longitude), which is
// exact up to rounding for this degree-18 polynomial integrand. Throws as make_blob.
double blob_volume(double amplitude);

// Curvature at the radial projection of p (p != 0): u = p / |p|, point = rho(u) u (for p = 0,
// u = (0, 0, 1)). This is not the nearest point in general. The curvature comes from F above
// with its EXACT gradient g and Hessian H, computed by second-order forward-mode automatic
// differentiation (a 3-variable value/gradient/Hessian jet; no finite differences):
//   n = g / |g| (outward), S = P H P / |g| on the tangent plane, P = I - n n^T,
// eigen-decomposed in the tangent basis (t1, t2) (t1 = normalize(a x n), a = x or y axis,
// t2 = n x t1): M_ij = t_i^T H t_j / |g|, k1,2 = (M11 + M22)/2 +- sqrt(((M11 - M22)/2)^2 +
// M12^2), d1 = cos(th) t1 + sin(th) t2 with th = atan2(2 M12, M11 - M22) / 2, d2 = n x d1.
// At A = 0 this is the unit sphere: k1 = k2 = 1.
// Throws std::invalid_argument unless |amplitude| <= 0.4 and p is finite.
SurfaceCurvature blob_curvature(double amplitude, Vec3 p);

// ---------------------------------------------------------------------------------------------
// Poor tessellations: unit-sphere direction meshes and their maps onto the blob / ellipsoid
// ---------------------------------------------------------------------------------------------

// A badly shaped tessellation of the UNIT sphere ("directions"), UV-style with pole fans:
//   - north pole (0, 0, 1), south pole (0, 0, -1) and rings i = 1 .. latitude_bands - 1 at
//     polar angle pi (i + jitter s_i) / latitude_bands (rows jittered in latitude); with
//     probability 1/4 a ring i >= 2 is instead put 0.05 pi / latitude_bands south of ring i-1
//     (two nearly coincident rows: flat sliver triangles with an angle near 180 degrees);
//   - ring i has longitude_segments vertices at longitudes 2 pi (j + o_i + jitter s_ij) /
//     longitude_segments, o_i a per-ring rotation in [-0.5, 0.5] (so consecutive rows are not
//     aligned); with probability 1/8 vertex j >= 1 is instead put 0.03 steps east of vertex
//     j - 1 (unless that one was moved so): a very short edge and needle triangles;
//   - the quad between vertices j, j+1 of ring i and of ring i+1 is split by a random
//     diagonal; the pole caps are fans.
// s uniform in [-1, 1]; all random numbers from SplitMix64 seeded with `seed`.
// Validity by construction: a triangle is accepted only if it faces away from the origin
// (a . (b x c) > 0); that makes the mesh the radial image of a tiling of the sphere, hence
// embedded, closed and outward. Between nearly coincident or skewed rows the random diagonal
// can fail this (great-circle chords bulge off the latitude circles); then the other diagonal
// is taken, and if neither works ring i is drawn again from the generator (attempts 8+ without
// slivers, 16+ also without the rotation, 24+ also without jitter; after 32 attempts it
// throws std::invalid_argument). This needs latitude_bands <= longitude_segments; in a sweep
// of 14310 meshes (6 <= longitude_segments <= 200, 3 <= latitude_bands <= min(that, 120),
// jitter 0 / 0.2 / 0.45, 6 seeds each) it never threw. No triangle has zero area (three
// distinct points of a sphere are never collinear).
// Example: make_poor_sphere_mesh(96, 48, 0.4, 42) has angles from 0.03 to 178 degrees and a
// smallest triangle of 1.4e-4 times the mean area.
// Vertices: 2 + (latitude_bands - 1) longitude_segments; triangles 2 longitude_segments
// (latitude_bands - 1); suggested (192, 96, 0.4, seed): V 18242, T 36480.
// Throws std::invalid_argument unless longitude_segments >= 6,
// 3 <= latitude_bands <= longitude_segments and 0 <= jitter <= 0.45 (and as above).
TriangleMesh make_poor_sphere_mesh(int longitude_segments, int latitude_bands, double jitter, uint64_t seed);

// An anisotropic tessellation of the UNIT sphere: a cube-sphere whose axes have different cell
// counts. Axis a has cells_a cells with node coordinates t_k = -1 + 2 k / cells_a, interior
// nodes moved by jitter * (2 / cells_a) s (s uniform in [-1, 1], per axis, so faces sharing an
// axis stay conforming), mapped equiangularly to tan(pi/4 t); the six faces of [-1, 1]^3 are
// the resulting tensor grids, every vertex normalised onto the sphere, every quad split by a
// random diagonal. Cells are long in the direction of the axis with fewer cells, so on each
// face the triangles are stretched along a different direction: with cells (128, 16, 40) they
// are about 8:1 long along y on the z faces, 2.5:1 along y on the x faces and 3:1 along z on
// the y faces, the long direction turning abruptly at the cube's edges. Positively oriented
// seen from the origin (a . (b x c) > 0) like make_poor_sphere_mesh, here by construction:
// each triangle is a positively oriented planar triangle on a face of the cube, and radial
// scaling of the vertices keeps the sign of a . (b x c). With (64, 8, 20, 0.3) the median
// triangle has longest edge / altitude onto it = 4.2 (90th percentile 9.5).
// Vertices: 2 (cx cy + cy cz + cz cx) + 2; triangles 4 (cx cy + cy cz + cz cx)
// (suggested (128, 16, 40, 0.3, seed): V 15618, T 31232).
// Throws std::invalid_argument unless every cells_* >= 1 and 0 <= jitter <= 0.45.
TriangleMesh make_anisotropic_sphere_mesh(int cells_x, int cells_y, int cells_z, double jitter,
                                          uint64_t seed);

// Maps a mesh whose vertices are directions (any non-zero vectors; normalised first) onto the
// blob (u -> rho(u) u) or onto the ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 (u -> (a ux, b uy,
// c uz)). Both maps keep the connectivity; a triangle positively oriented seen from the origin
// stays so (the radial map scales each vertex by rho > 0, the linear map has det abc > 0), so
// an outward, embedded direction mesh maps to an outward, embedded mesh on the surface.
// Throws std::invalid_argument unless |amplitude| <= 0.4, resp. a, b, c > 0 (finite).
TriangleMesh map_directions_to_blob(const TriangleMesh& directions, double amplitude);
TriangleMesh map_directions_to_ellipsoid(const TriangleMesh& directions, double a, double b, double c);

// make_poor_sphere_mesh(...) mapped onto the blob / the ellipsoid (any a, b, c > 0; the
// curvature oracle is ellipsoid_principal_curvatures in oracles.h).
TriangleMesh make_poor_blob(double amplitude, int longitude_segments, int latitude_bands, double jitter,
                            uint64_t seed);
TriangleMesh make_poor_ellipsoid(double a, double b, double c, int longitude_segments, int latitude_bands,
                                 double jitter, uint64_t seed);

// make_anisotropic_sphere_mesh(...) mapped onto the blob / the ellipsoid.
TriangleMesh make_anisotropic_blob(double amplitude, int cells_x, int cells_y, int cells_z, double jitter,
                                   uint64_t seed);
TriangleMesh make_anisotropic_ellipsoid(double a, double b, double c, int cells_x, int cells_y, int cells_z,
                                        double jitter, uint64_t seed);

}  // namespace medial::test
