// Per-vertex principal curvatures and directions of a triangle mesh from a weighted
// least-squares jet (a polynomial height function) fitted over a ball of radius rho around
// each vertex: the scale-matched surface baseline of `--method jet`. Where Rusinkiewicz's
// estimator (rusinkiewicz_curvature.h) sees one ring of faces, this one sees the surface at a
// chosen scale rho (model units), so it can be compared with the medial method at the same
// smoothing scale (the CLI sets rho to the medial method's smoothing sigma).
//
// Method, at each vertex v (position p_v, Max vertex normal n_v, see vertex_curvature.h):
//
//  1. Neighbourhood N(v), v included. The ball: a breadth-first search from v over the
//     mesh's edge graph that never leaves the ball |p - p_v| <= rho (first-in first-out,
//     each vertex's neighbours in index order), i.e. the vertices connected to v by edge paths
//     inside the ball. The other side of a thin plate, inside the ball but connected to v only
//     around the rim, is not taken.
//     Growth: if the ball holds fewer than m = options.effective_min_neighbours() vertices,
//     N(v) is instead the first m vertices popped by a best-first search over the edge graph
//     from v, keyed by the Euclidean distance d_j = |p_j - p_v| (ties: lower index first),
//     which pops the ball's vertices first and then the nearest vertices adjacent to those
//     taken; fewer than m if v's component is exhausted.
//     Normal test (both searches): a vertex j with n_j . n_v < options.min_normal_dot (for the
//     default 0: a normal more than 90 degrees from n_v, as on the far side of a thin part
//     reached around its rim) or with no normal is neither taken nor searched through.
//
//  2. Weights. w_j = A_j * phi(d_j / h), phi(t) = (1 - t^2)^2 for t < 1, else 0, where A_j is
//     the Voronoi point area of j (point_areas, model units^2) and h is the falloff radius:
//     h = rho, or h = 1.5 * max_j d_j when the neighbourhood had to grow past the ball (the
//     farthest taken vertex then keeps the weight (1 - 1/2.25)^2 = 0.31). The point areas make
//     the fit an approximation of a surface integral, independent of the vertex spacing (a
//     dense patch does not outvote a coarse one). The biweight phi is used rather than a
//     Gaussian because it has compact support on exactly the ball and phi(1) = phi'(1) = 0:
//     a vertex entering or leaving the ball as rho changes has zero weight there, so the
//     curvatures vary continuously with rho and the mesh (a Gaussian truncated at rho would
//     jump by exp(-2)), except where a neighbourhood starts or stops needing growth. Its
//     spread along a tangent axis is sqrt(<x^2>) = h / sqrt(8) = 0.35 h (a Gaussian of
//     sigma = rho / 2 truncated at rho would give 0.41 rho).
//
//  3. Local frame. (u, w, n_v): n_v the Max vertex normal (outward), u and w any orthonormal
//     tangent pair with u x w = n_v. Coordinates of neighbour j, scaled by h (dimensionless,
//     |.| <= 1 inside the ball, which keeps the least-squares system well scaled):
//       (x_j, y_j, z_j) = ((p_j - p_v) . u, (p_j - p_v) . w, (p_j - p_v) . n_v) / h.
//
//  4. Fit. The jet (height function over the tangent plane, in the scaled coordinates)
//       z(x, y) = c0 + c1 x + c2 y + 1/2 (a x^2 + 2 b x y + c y^2)
//                 [+ e0 x^3 + e1 x^2 y + e2 x y^2 + e3 y^3   for degree 3],
//     6 (degree 2) or 10 (degree 3) unknowns, minimizing sum_j w_j (z(x_j, y_j) - z_j)^2.
//     Solved by Householder QR of the weighted design matrix (rows sqrt(w_j) * monomials, its
//     columns first scaled to unit norm), never by forming normal equations; vertices of zero
//     weight (at d_j >= h, or of zero point area) give no row. The fit is declared
//     ill-conditioned when there are fewer rows than unknowns, when the smallest
//     |R_ii| of the column-equilibrated triangular factor is below 1e-7 times the largest (a
//     neighbourhood too flat in the plane: collinear vertices, a one-vertex-wide strip), or
//     when a result is not finite. Back in model units the derivatives at (0, 0) are
//       z_x = c1, z_y = c2 (dimensionless), z_xx = a / h, z_xy = b / h, z_yy = c / h
//     (1 / model units); the cubic terms do not enter them but absorb the odd part of the
//     surface, which would otherwise bias the gradient and hence the curvatures.
//
//  5. Curvature of the fitted graph X(x, y) = (x, y, z(x, y)) at (0, 0), exactly. Tangents
//     X_x = (1, 0, z_x), X_y = (0, 1, z_y); first fundamental form E = 1 + z_x^2,
//     F = z_x z_y, G = 1 + z_y^2; unit normal N = (-z_x, -z_y, 1) / W, W = sqrt(1 + z_x^2 +
//     z_y^2), the outward one (its local z component is positive; X_x x X_y = W N). With the
//     convex-positive convention the second fundamental form is taken against the INWARD
//     normal: II = -[[z_xx, z_xy], [z_xy, z_yy]] / W (a convex surface under an outward z axis
//     is z ~ -k/2 x^2, so k = -z_xx). The shape operator I^-1 II is diagonalized in the
//     orthonormal tangent basis t1 = X_x / |X_x|, t2 = the Gram-Schmidt completion of X_y
//     (t1 x t2 = N), where it is the symmetric matrix S_ij = II(t_i, t_j): k1,2 = (S11 + S22)/2
//     +- hypot((S11 - S22)/2, S12), d1 = cos(th) t1 + sin(th) t2 with th = atan2(2 S12,
//     S11 - S22) / 2, d2 = N x d1. t1, t2, N are mapped to 3D through (u, w, n_v).
//
// Result (VertexCurvature conventions, vertex_curvature.h): k1 >= k2 by value, convex positive
// for the mesh's outward orientation, 1 / model units; d1, d2 unit, tangent to the FITTED
// surface, d1 x d2 = normal; `normal` is the fitted normal N in 3D (not the Max normal n_v).
// A vertex with no normal (on no triangle of non-zero area) gets NaN k1, k2 and zero d1, d2,
// normal. A vertex whose fit is ill-conditioned (step 4) gets NaN k1, k2, zero d1, d2 and its
// Max normal n_v as `normal`. Test with std::isnan(k1).
//
// Bias. The fit reproduces exactly any surface that is, in the vertex's frame, a polynomial
// graph of the degree (or less). Otherwise, for a surface sampled finely and evenly, the
// quartic terms of the height function z over the tangent plane leak into the quadratic
// ones: to leading order the fitted Hessian is Hess z + (h^2 / 24) Hess(Lap z), Lap z =
// z_xx + z_yy (the constant 1/24 comes from the biweight's moments). Hence on a sphere of
// radius R k R = 1 + (rho/R)^2 / 6 + O((rho/R)^4), across a cylinder of radius r k r = 1 +
// (rho/r)^2 / 8 and along it 0: a relative bias that depends on rho and the surface only,
// not on the tessellation, which adds about (edge / rho)^2 of the bias itself (2-10% at
// rho = 3 edges in the tests). Degrees 2 and 3 share that bias (odd monomials are orthogonal
// to even ones under a symmetric weight); degree 3 fits the gradient, hence the normal and
// the principal directions, much better where the surface has cubic terms (ellipsoid, torus).
//
// Cost: O(|N(v)| * unknowns^2) per vertex; |N(v)| grows as (rho / edge)^2 (about 35-40
// vertices at rho = 3 median edges on a regular mesh), so a rho of many edges is slow. On 2
// cores a 100k-vertex mesh at rho = 3 median edges takes 0.2-0.3 s (degree 3). Memory:
// the results, the edge graph, and 4 bytes per vertex per worker thread (search marks).
//
// Threading: vertices are processed in parallel (TBB). Each vertex's computation is sequential
// with a fixed neighbour order, so the result is bit-identical for any number of threads.
#pragma once

#include <cstdint>

#include "medial/curvature/vertex_curvature.h"
#include "medial/mesh/triangle_mesh.h"

namespace medial {

struct JetCurvatureOptions {
  // rho: radius of the ball the jet is fitted over, model units. Required: > 0 and finite.
  double radius = 0.0;
  // Degree of the jet: 2 (quadric, 6 unknowns) or 3 (cubic, 10 unknowns).
  int32_t degree = 3;
  // Minimum size of a neighbourhood (v included). A ball holding fewer vertices is grown to
  // the nearest ones through the mesh's edges (step 1 above). 0 means automatic: twice the
  // number of unknowns (12 for degree 2, 20 for degree 3). Otherwise it must be at least the
  // number of unknowns (6 or 10) and at most 1,000,000.
  int32_t min_neighbours = 0;
  // Neighbours j with n_j . n_v < min_normal_dot are dropped (and not searched through): the
  // other side of a thin part. In [-1, 1]; -1 keeps every vertex that has a normal.
  double min_normal_dot = 0.0;

  // The neighbourhood size in effect (min_neighbours, or its automatic value).
  int32_t effective_min_neighbours() const;
  // Throws InvalidInputError naming the offending field.
  void validate() const;
};

// Jet curvature of every vertex of `mesh` (method above). `mesh`: any triangle soup with
// outward (CCW) orientation; a closed manifold mesh is the intended input, but open meshes
// work too (a boundary vertex gets a one-sided neighbourhood). Throws InvalidInputError if
// the options are invalid (JetCurvatureOptions::validate), or the mesh has no triangle, a
// vertex index is out of range or a referenced vertex is not finite (as vertex_normals).
VertexCurvature jet_curvature(const TriangleMesh& mesh, const JetCurvatureOptions& options);

}  // namespace medial
