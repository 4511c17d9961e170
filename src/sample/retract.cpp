// RETRACT (the paper's Algorithm 1) on top of exact closest points.
//
// Paper -> code: the lemma's "grad D(a) != grad D(b)" is decided by comparing foot
// points, |B(a) - B(b)| > tau_B (docs/retract.md, "Gradient-difference test"): points of one ray before its
// cut point share their foot point whatever feature holds it, while comparing triangle ids would
// call an edge's two incident faces "different".
#include "medial/sample/retract.h"

#include <algorithm>
#include <cmath>

namespace medial {

double foot_point_tolerance(const DistanceQuery& query) { return 1e-7 * query.bbox().diagonal(); }

double retract_slack(const DistanceQuery& query) { return retract_slack(query.bbox()); }

double retract_slack(const BoundingBox& box) {
  double max_abs = 0.0;
  for (int axis = 0; axis < 3; ++axis) max_abs = std::max({max_abs, std::abs(box.min[axis]), std::abs(box.max[axis])});
  return 1e-12 * (box.diagonal() + max_abs);
}

bool past_medial_surface(const ClosestPoint& q_foot, const Vec3& q, const ClosestPoint& p_foot, double slack) {
  return !q_foot.inside || q_foot.distance < distance(q, p_foot.point) - slack;
}

RetractResult retract(const DistanceQuery& query, const Vec3& p, const ClosestPoint& p_foot, const Vec3& q,
                      const ClosestPoint& q_foot, double tolerance, double foot_tolerance, double slack,
                      const CandidateSet* candidates) {
  RetractResult r;
  Vec3 before = p;
  Vec3 after = q;
  bool moved_after = false;
  const double tolerance2 = tolerance * tolerance;
  // A midpoint whose foot point is still B(p) is exactly |mid - B(p)| from the mesh, so
  // "some triangle is closer than that, by more than rounding (slack)" means
  // grad D(mid) != grad D(p). This early-exit emptiness test replaces a full closest-point
  // query (3-4x cheaper, docs/decisions/distance-backend.md). A midpoint outside the solid
  // is caught too: the ray left through a triangle that is closer than B(p). 200 halvings
  // take any double interval below any positive tolerance; the bound only guards NaN.
  while (squared_norm(after - before) > tolerance2 && r.iterations < 200) {
    const Vec3 mid = (before + after) * 0.5;
    ++r.iterations;
    if (query.closer_than(mid, distance(mid, p_foot.point) - slack, candidates)) {
      after = mid;
      moved_after = true;
    } else {
      before = mid;
    }
  }
  r.point = before;
  auto closest = [&](const Vec3& x) {
    return candidates ? query.closest_point(x, *candidates) : query.closest_point(x, p_foot.triangle);
  };
  r.near_foot = before == p ? p_foot : closest(before);
  if (distance(r.near_foot.point, p_foot.point) > foot_tolerance) {
    // x lies within `slack` of the sheet and the other side wins the tie there: the spoke
    // on x's side still ends on B(p)'s triangle.
    const auto& tri = query.mesh().triangles[static_cast<size_t>(p_foot.triangle)];
    const auto& V = query.mesh().vertices;
    const TrianglePoint tp = closest_point_on_triangle(before, V[static_cast<size_t>(tri[0])],
                                                       V[static_cast<size_t>(tri[1])], V[static_cast<size_t>(tri[2])]);
    ClosestPoint own = p_foot;
    own.point = tp.point;
    own.distance = distance(tp.point, before);
    r.near_foot = own;
  }
  r.far_point = after;
  r.far_foot = moved_after ? closest(after) : q_foot;
  r.far_end_inside = r.far_foot.inside;
  return r;
}

}  // namespace medial
