// RETRACT (the paper's Algorithm 1) on top of exact closest points.
//
// Paper -> code: the lemma's "grad D(a) != grad D(b)" is decided by comparing foot
// points, |B(a) - B(b)| > tau_B (docs/retract.md, "Gradient-difference test"): points of one ray before its
// cut point share their foot point whatever feature holds it, while comparing triangle ids would
// call an edge's two incident faces "different".
//
// The bisection is replayed from a predicted cut point (docs/retract.md, "Replayed
// bisection"): along the ray, "past the surface" is monotone, so the bracket the bisection
// ends on is fixed by where the cut point is; predicted from the far end's foot feature,
// two emptiness tests confirm that bracket instead of one test per halving.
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

double predicted_cut(const TriangleMesh& mesh, const Vec3& p, const ClosestPoint& p_foot, const Vec3& q,
                     const ClosestPoint& q_foot) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double length = distance(p, q);
  if (!(length > 0.0) || !q_foot.inside || !(q_foot.distance > 0.0)) return nan;
  // x(t) = p + t g is D(p) + t from B(p) for t before the cut; the cut is where the far
  // side, modelled by q's foot feature, is as near.
  const Vec3 g = (q - p) / length;
  const double d = p_foot.distance;
  double t = nan;
  if (q_foot.feature == Feature::Face) {
    // The face's plane through B(q), normal n towards q: D(p) + t = (p - B(q)).n + t g.n.
    const Vec3 n = (q - q_foot.point) / q_foot.distance;
    t = (dot(p - q_foot.point, n) - d) / (1.0 - dot(g, n));
  } else if (q_foot.feature == Feature::Vertex) {
    // (D(p) + t)^2 = |p - v + t g|^2 is linear in t.
    const Vec3 w = p - q_foot.point;
    t = (squared_norm(w) - d * d) / (2.0 * (d - dot(g, w)));
  } else {
    // The edge's line through v0 along e: (D(p) + t)^2 = |w|^2 - (w.e)^2, w = p - v0 + t g,
    // a quadratic a t^2 + b t + c = 0 whose root in (0, length) is the cut.
    // A foot built by hand may name no edge: then there is no prediction, not a bad read.
    const auto n = static_cast<int64_t>(mesh.vertices.size());
    for (const int32_t v : q_foot.feature_vertices) {
      if (v < 0 || v >= n) return nan;
    }
    const Vec3& v0 = mesh.vertices[static_cast<size_t>(q_foot.feature_vertices[0])];
    const Vec3& v1 = mesh.vertices[static_cast<size_t>(q_foot.feature_vertices[1])];
    const Vec3 e = (v1 - v0) / distance(v0, v1);
    const Vec3 w = p - v0;
    const double we = dot(w, e);
    const double ge = dot(g, e);
    const double a = -ge * ge;
    const double b = 2.0 * (dot(w, g) - we * ge - d);
    const double c = squared_norm(w) - we * we - d * d;
    if (std::abs(a) < 1e-12 * std::abs(b)) {
      t = -c / b;
    } else {
      const double disc = b * b - 4.0 * a * c;
      if (!(disc >= 0.0)) return nan;
      const double s = std::sqrt(disc);
      // Both roots, the one in the segment wins (a < 0: the parabola opens downwards).
      const double r1 = (-b + s) / (2.0 * a);
      const double r2 = (-b - s) / (2.0 * a);
      t = (r1 > 0.0 && r1 < length) ? r1 : r2;
    }
  }
  return (t > 0.0 && t < length) ? t : nan;
}

namespace {

// The bracket of the bisection of [p, q] under a given decision rule `past(mid)`: each
// halving exactly as RETRACT's loop does it, so that equal decisions give equal bits.
struct Bracket {
  Vec3 before;
  Vec3 after;
  bool moved_after = false;
  int32_t steps = 0;
};

template <typename Past>
Bracket bisect(const Vec3& p, const Vec3& q, double tolerance2, Past&& past) {
  Bracket br{p, q};
  // 200 halvings take any double interval below any positive tolerance; the bound only
  // guards NaN.
  while (squared_norm(br.after - br.before) > tolerance2 && br.steps < 200) {
    const Vec3 mid = (br.before + br.after) * 0.5;
    ++br.steps;
    if (past(mid)) {
      br.after = mid;
      br.moved_after = true;
    } else {
      br.before = mid;
    }
  }
  return br;
}

RetractResult retract_impl(const DistanceQuery& query, const Vec3& p, const ClosestPoint& p_foot, const Vec3& q,
                           const ClosestPoint& q_foot, double tolerance, double foot_tolerance, double slack,
                           const CandidateSet* candidates, bool predict) {
  const double tolerance2 = tolerance * tolerance;
  // A midpoint whose foot point is still B(p) is exactly |mid - B(p)| from the mesh, so
  // "some triangle is closer than that, by more than rounding (slack)" means
  // grad D(mid) != grad D(p). This early-exit emptiness test replaces a full closest-point
  // query (3-4x cheaper, docs/decisions/distance-backend.md). A midpoint outside the solid
  // is caught too: the ray left through a triangle that is closer than B(p).
  auto past = [&](const Vec3& mid) { return query.closer_than(mid, distance(mid, p_foot.point) - slack, candidates); };
  // What the tests have shown, as distances from p along the ray: "past" is monotone there
  // (docs/retract.md, "Replayed bisection"), so every point up to the farthest one found
  // before the surface is before it, and every point from the nearest one found past it is
  // past. p is before, q past (both as the same arithmetic places them).
  const Vec3 g = (q - p) / distance(p, q);
  double before_t = 0.0;
  double past_t = dot(q - p, g);
  auto is_past = [&](const Vec3& mid) {
    const double t = dot(mid - p, g);
    if (t <= before_t) return false;
    if (t >= past_t) return true;
    const bool result = past(mid);
    (result ? past_t : before_t) = t;
    return result;
  };
  // The bisection's path if the cut point were at t_hat, then its last bracket's two ends
  // tested; where an end disagrees, the cut lies in the neighbouring bracket, which is
  // tried next (one more test), up to kGuesses brackets. When the ends hold, every
  // midpoint the plain bisection would test answers as predicted: the same bracket.
  constexpr int kGuesses = 3;
  double t_hat = predict ? predicted_cut(query.mesh(), p, p_foot, q, q_foot) : std::numeric_limits<double>::quiet_NaN();
  // A nudge far below the last bracket's width (>= tolerance / 2) and far above rounding.
  const double nudge = 1e-3 * tolerance;
  Bracket br;
  bool done = false;
  for (int guess = 0; guess < kGuesses && std::isfinite(t_hat) && !done; ++guess) {
    const Bracket path = bisect(p, q, tolerance2, [&](const Vec3& mid) { return dot(mid - p, g) >= t_hat; });
    if (is_past(path.before)) {
      t_hat = dot(path.before - p, g) - nudge;
    } else if (!is_past(path.after)) {
      t_hat = dot(path.after - p, g) + nudge;
    } else {
      br = path;
      done = true;
    }
  }
  // The plain bisection, answering from what the tests above have shown where they have.
  if (!done) br = bisect(p, q, tolerance2, is_past);
  RetractResult r;
  r.iterations = br.steps;
  r.point = br.before;
  auto closest = [&](const Vec3& x) {
    return candidates ? query.closest_point(x, *candidates) : query.closest_point(x, p_foot.triangle);
  };
  r.near_foot = br.before == p ? p_foot : closest(br.before);
  if (distance(r.near_foot.point, p_foot.point) > foot_tolerance) {
    // x lies within `slack` of the sheet and the other side wins the tie there: the spoke
    // on x's side still ends on B(p)'s triangle.
    const auto& tri = query.mesh().triangles[static_cast<size_t>(p_foot.triangle)];
    const auto& V = query.mesh().vertices;
    const TrianglePoint tp = closest_point_on_triangle(br.before, V[static_cast<size_t>(tri[0])],
                                                       V[static_cast<size_t>(tri[1])], V[static_cast<size_t>(tri[2])]);
    ClosestPoint own = p_foot;
    own.point = tp.point;
    own.distance = distance(tp.point, br.before);
    r.near_foot = own;
  }
  r.far_point = br.after;
  r.far_foot = br.moved_after ? closest(br.after) : q_foot;
  r.far_end_inside = r.far_foot.inside;
  return r;
}

}  // namespace

RetractResult retract(const DistanceQuery& query, const Vec3& p, const ClosestPoint& p_foot, const Vec3& q,
                      const ClosestPoint& q_foot, double tolerance, double foot_tolerance, double slack,
                      const CandidateSet* candidates) {
  return retract_impl(query, p, p_foot, q, q_foot, tolerance, foot_tolerance, slack, candidates, true);
}

RetractResult retract_by_bisection(const DistanceQuery& query, const Vec3& p, const ClosestPoint& p_foot,
                                   const Vec3& q, const ClosestPoint& q_foot, double tolerance,
                                   double foot_tolerance, double slack, const CandidateSet* candidates) {
  return retract_impl(query, p, p_foot, q, q_foot, tolerance, foot_tolerance, slack, candidates, false);
}

}  // namespace medial
