// RETRACT: bisection onto the medial surface along a ray of grad D (docs/retract.md).
#pragma once

#include <cstdint>
#include <vector>

#include "medial/distance/distance_query.h"
#include "medial/vec3.h"

namespace medial {

// Foot points farther apart than this mean different gradients (docs/retract.md, "Gradient-difference test"):
// tau_B = 1e-7 * bounding-box diagonal.
double foot_point_tolerance(const DistanceQuery& query);

// The rounding allowance of RETRACT's test: a point m is past the medial surface when some
// triangle is closer to m than B(p) by more than this, 1e-12 * (diagonal + largest
// |coordinate|), far above the few-ulp noise of distances to triangles sharing one foot
// point. The test flips slack / (2 sin^2 theta) past a sheet of object angle theta, which
// find_medial_points() requires to be below epsilon / 100.
double retract_slack(const DistanceQuery& query);
double retract_slack(const BoundingBox& box);  // the same, from the mesh's bounding box

// Whether q is past the medial surface as seen from p, by RETRACT's own test:
// D(q) < |q - B(p)| - slack.
bool past_medial_surface(const ClosestPoint& q_foot, const Vec3& q, const ClosestPoint& p_foot, double slack);

struct RetractResult {
  Vec3 point;                // x: the last bracket end before the medial surface
  ClosestPoint near_foot;    // B(x), the foot point on x's side (spoke a = B(x) - x)
  Vec3 far_point;            // q: the last bracket end past the surface, |q - x| <= tolerance
  ClosestPoint far_foot;     // B(q)
  int32_t iterations = 0;    // bisection steps taken
  bool far_end_inside = true;  // q stayed inside the solid
};

// Given p inside, with B(p) = p_foot, and q = p + gamma g(p) (gamma > 0) past the medial
// surface (past_medial_surface(q_foot, q, p_foot, slack)), halves [p, q] until
// |p - q| <= tolerance, keeping p before and q past the first medial point on the segment
// (the lemma of [I09]).
// Every returned point is therefore within `tolerance` of the medial surface along
// the ray. Each step is an early-exit emptiness test ("is a triangle closer than
// B(p)?"), not a closest-point query; the two ends get one full query each.
// The halvings are first replayed from predicted_cut() and only the final bracket's two
// ends tested (docs/retract.md, "Replayed bisection"); where a test disagrees, the plain
// bisection runs. The result is retract_by_bisection()'s, bit for bit.
// Closest points are taken over `candidates` when given (they must contain the closest
// triangle of every point of the segment), otherwise over the whole mesh.
RetractResult retract(const DistanceQuery& query, const Vec3& p, const ClosestPoint& p_foot,
                      const Vec3& q, const ClosestPoint& q_foot, double tolerance,
                      double foot_tolerance, double slack, const CandidateSet* candidates = nullptr);

// RETRACT's plain bisection, one emptiness test per halving: the reference retract() is
// tested against, and the bench's baseline.
RetractResult retract_by_bisection(const DistanceQuery& query, const Vec3& p, const ClosestPoint& p_foot,
                                   const Vec3& q, const ClosestPoint& q_foot, double tolerance,
                                   double foot_tolerance, double slack, const CandidateSet* candidates = nullptr);

// Where on [p, q] (as the distance t from p) the cut point lies if the far side near it is
// q's foot feature: its face's plane, its edge's line or its vertex, solving
// D(p) + t = d(p + t g, feature). NaN when that has no solution in (0, |q - p|). Exact
// when the cut point's far foot lies on that feature, as on a mesh whose triangles are
// larger than a voxel; a guess elsewhere.
double predicted_cut(const TriangleMesh& mesh, const Vec3& p, const ClosestPoint& p_foot, const Vec3& q,
                     const ClosestPoint& q_foot);

}  // namespace medial
