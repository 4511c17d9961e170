// RETRACT (the paper's Algorithm 1) on top of exact closest points.
//
// Paper -> code: the lemma's "grad D(a) != grad D(b)" is decided by comparing foot
// points, |B(a) - B(b)| > tau_B (spec 3.4): points of one ray before its cut point
// share their foot point whatever feature holds it, while comparing triangle ids would
// call an edge's two incident faces "different".
#include "medial/sample/retract.h"

#include <algorithm>
#include <cmath>

namespace medial {

double foot_point_tolerance(const DistanceQuery& query) { return 1e-7 * query.bbox().diagonal(); }

double retract_slack(const DistanceQuery& query) {
  const BoundingBox& box = query.bbox();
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
  if (q_foot.inside && q_foot.triangle >= 0 && squared_norm(q - p) > tolerance2) {
    // Warm start: the cut point between B(p) and B(q)'s triangle T, where
    // d(x, T) = |x - B(p)| along the ray, found on T alone (no query; the sign change of
    // d_T - |x - B(p)| from p to q brackets it). Another triangle may cut the ray sooner,
    // so the bracket around it is tested like any bisection step: only its verdicts move
    // `before` and `after`, and the lemma's guarantee is unchanged.
    const auto& tri = query.mesh().triangles[static_cast<size_t>(q_foot.triangle)];
    const auto& V = query.mesh().vertices;
    const Vec3& v0 = V[static_cast<size_t>(tri[0])];
    const Vec3& v1 = V[static_cast<size_t>(tri[1])];
    const Vec3& v2 = V[static_cast<size_t>(tri[2])];
    const double length = distance(p, q);
    const Vec3 dir = (q - p) / length;
    auto gap = [&](double t) {
      const Vec3 x = p + t * dir;
      return distance(closest_point_on_triangle(x, v0, v1, v2).point, x) - distance(x, p_foot.point);
    };
    double lo = 0.0, hi = length, f_lo = gap(lo), f_hi = gap(hi);
    if (f_lo >= 0.0 && f_hi < 0.0) {
      // Illinois regula falsi: exact in one step where the gap is linear (face feet), and
      // never leaves [lo, hi]. The estimate is the last point, or the bracket's middle once
      // it is narrow.
      int side = 0;
      double mid = 0.5 * (lo + hi);
      for (int it = 0; it < 40; ++it) {
        if (hi - lo <= 0.05 * tolerance) {
          mid = 0.5 * (lo + hi);
          break;
        }
        const double t = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        const double f = gap(t);
        mid = t;
        if (std::abs(f) <= 0.01 * tolerance) break;
        if (f >= 0.0) {
          lo = t, f_lo = f;
          if (side == -1) f_hi *= 0.5;
          side = -1;
        } else {
          hi = t, f_hi = f;
          if (side == 1) f_lo *= 0.5;
          side = 1;
        }
      }
      const double half = 0.49 * tolerance;
      const Vec3 b = p + std::max(0.0, mid - half) * dir;
      const Vec3 a = p + std::min(length, mid + half) * dir;
      ++r.iterations;
      if (query.closer_than(a, distance(a, p_foot.point) - slack, candidates)) {
        after = a;
        moved_after = true;
        ++r.iterations;
        if (query.closer_than(b, distance(b, p_foot.point) - slack, candidates)) {
          after = b;  // another triangle cuts sooner: bisect [p, b]
        } else {
          before = b;
        }
      } else {
        before = a;  // rounding kept the cut beyond a: bisect [a, q]
      }
    }
  }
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
