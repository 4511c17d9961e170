// RETRACT (the paper's Algorithm 1) on top of exact closest points.
//
// Paper -> code: the lemma's "grad D(a) != grad D(b)" is decided by comparing foot
// points, |B(a) - B(b)| > tau_B (spec 3.4): points of one ray before its cut point
// share their foot point whatever feature holds it, while comparing triangle ids would
// call an edge's two incident faces "different".
#include "medial/sample/retract.h"

namespace medial {

double foot_point_tolerance(const DistanceQuery& query) { return 1e-7 * query.bbox().diagonal(); }

RetractResult retract(const DistanceQuery& query, const Vec3& p, const ClosestPoint& p_foot,
                      const Vec3& q, const ClosestPoint& q_foot, double tolerance,
                      double foot_tolerance, const CandidateSet* candidates) {
  RetractResult r;
  Vec3 before = p;
  Vec3 after = q;
  r.near_foot = p_foot;
  r.far_foot = q_foot;
  const double tolerance2 = tolerance * tolerance;
  // 200 halvings take any double interval below any positive tolerance; the bound
  // only guards against a NaN tolerance.
  while (squared_norm(after - before) > tolerance2 && r.iterations < 200) {
    const Vec3 mid = (before + after) * 0.5;
    const ClosestPoint cm =
        candidates ? query.closest_point(mid, *candidates) : query.closest_point(mid, r.near_foot.triangle);
    ++r.iterations;
    // A midpoint outside the solid is past the medial surface: its unsigned foot point
    // cannot be B(p) (spec 3.3).
    if (!cm.inside || distance(cm.point, p_foot.point) > foot_tolerance) {
      after = mid;
      r.far_foot = cm;
    } else {
      before = mid;
      r.near_foot = cm;
    }
  }
  r.point = before;
  r.far_end_inside = r.far_foot.inside;
  return r;
}

}  // namespace medial
