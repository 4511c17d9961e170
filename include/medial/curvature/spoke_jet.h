// The boundary's curvature at any point from the medial spokes around it: a least-squares
// jet of the boundary as the spokes sample it (docs/curvature.md, "The spoke jet").
//
// Every medial point x with radius r and spokes U_a, U_b (both sides, any object angle, in
// a sheet or not) puts two samples on the boundary: the feet b = x + U, which Damon's radial
// map sends the medial point to. Around a boundary point p with normal n, the samples within
// rho whose spoke directions agree with n (U^ . n > min_normal_dot: not the other side of a
// thin part) are fitted, in the frame (e1, e2, n), by the height function
//   z(x, y) = c0 + c1 x + c2 y + (a x^2 + 2 b x y + c y^2) / 2 + (cubic) + (quartic terms),
// with Gaussian weights exp(-|b - p|^2 / 2 (rho / 2)^2); then once more in the frame of the
// fitted normal (-c1, -c2, 1) / W, so that the mesh's own vertex normal does not enter the
// result. The curvature tensor is -[[a, b], [b, c]] / W (convex positive: a convex surface
// under an outward z axis is z ~ -k x^2 / 2).
//
// Why the feet and not the spoke directions U^: a spoke's foot lies on the mesh and moves
// continuously with x, while its direction is the normal of the facet it lands on, constant
// over the facet and jumping at its edges; on the 20 k-facet ellipsoid a fit of the
// directions was 2-4x worse than a fit of the feet at every scale (docs/curvature.md).
// Why degree 4: a quadric fitted over a ball of radius rho on a surface of curvature radius R
// is biased by about (rho / R)^2 / 8 (the sphere's own r^4 term); the quartic terms take that
// up, and a larger rho then averages more facets at no bias.
//
// A single scale: a Lepski-type choice among rho, rho / 1.5 and rho / 2.25 (the largest that
// agrees with every smaller one) was tried and made no case better: on the blob at 128 the
// worst tenth came from the crests, where the samples thin out, not from a ball too large.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "medial/curvature/medial_curvature.h"
#include "medial/curvature/vertex_curvature.h"
#include "medial/vec3.h"

namespace medial {

struct SpokeJetOptions {
  double radius = 0.0;          // rho, the largest scale, model units (> 0)
  int32_t degree = 4;           // of the height function: 2, 3 or 4
  double min_normal_dot = 0.5;  // samples whose U^ . n is not above this are ignored, (-1, 1)
  // The smaller eigenvalue of the samples' weighted second moment in the tangent plane over
  // their mean at least this ([0, 1)): samples on one side only (a sheet's rim) are refused.
  double min_spread = 0.1;
  // Where the fit is refused, one more with this degree (0: none) and spread bound, before
  // the vertex is left to propagation.
  int32_t fallback_degree = 2;
  double fallback_min_spread = 0.01;
  // The second fit's radius: at most this / |k|max of the first, and at least rho / 3 (where
  // that fit fails, rho again). (0, 4].
  double max_radius_curvature = 0.6;
  // Feet are thinned to one per cell of edge rho / this (per normal sextant) before fitting;
  // 0 keeps every foot. [0, 64].
  double thinning_cells_per_radius = 12.0;
  void validate() const;  // throws InvalidInputError naming the field
};

class SpokeJet {
 public:
  // Builds the samples of every medial point of `medial` and their spatial index.
  SpokeJet(const MedialCurvature& medial, const SpokeJetOptions& options);
  ~SpokeJet();
  SpokeJet(const SpokeJet&) = delete;
  SpokeJet& operator=(const SpokeJet&) = delete;

  // The principal curvatures at boundary point p with approximate outward normal n (unit),
  // and in `normal` the fitted normal; none where too few samples surround p. Thread-safe.
  std::optional<PrincipalCurvatures> at(const Vec3& p, const Vec3& n, Vec3& normal) const;

  double radius() const { return options_.radius; }

 private:
  struct Impl;
  SpokeJetOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace medial
