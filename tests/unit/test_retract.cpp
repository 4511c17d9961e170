// RETRACT on rays with a known crossing: the retraction lemma as a unit test (docs/retract.md,
// "The lemma", "Bisection").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "medial/distance/distance_query.h"
#include "medial/sample/retract.h"
#include "support/analytic_shapes.h"
#include "support/oracles.h"

namespace medial::test {
namespace {

// Random rays in a box, from a point p along grad D(p) to the far side: RETRACT must stop
// within epsilon before the closed-form medial surface, on the ray.
TEST(Retract, BracketsTheFirstMedialPointOfTheRay) {
  const Vec3 half{1.0, 0.7, 0.4};
  const TriangleMesh mesh = make_box(half, 4);
  const DistanceQuery query(mesh);
  const double tau = foot_point_tolerance(query);
  const double slack = retract_slack(query);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> ux(-0.95, 0.95), uy(-0.65, 0.65), uz(-0.35, 0.35);
  int tested = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p{ux(rng), uy(rng), uz(rng)};
    const ClosestPoint cp = query.closest_point(p);
    const Vec3 g = (p - cp.point) / cp.distance;
    // Just short of where the ray leaves the box: past the middle, still inside.
    double t_exit = 1e300;
    for (int a = 0; a < 3; ++a) {
      if (g[a] != 0.0) t_exit = std::min(t_exit, ((g[a] > 0 ? half[a] : -half[a]) - p[a]) / g[a]);
    }
    const Vec3 q = p + 0.99 * t_exit * g;
    const ClosestPoint cq = query.closest_point(q);
    if (!cq.inside || !past_medial_surface(cq, q, cp, slack)) continue;
    for (const double eps : {1e-2, 1e-4, 1e-7}) {
      const RetractResult r = retract(query, p, cp, q, cq, eps, tau, slack);
      ++tested;
      // On the segment, with the same foot point as p, within epsilon of the crossing.
      const double t = dot(r.point - p, g);
      ASSERT_NEAR(distance(p + t * g, r.point), 0.0, 1e-12);
      ASSERT_LT(distance(r.near_foot.point, cp.point), tau);
      ASSERT_LE(box_medial_distance(half, r.point), eps + 1e-12);
      ASSERT_TRUE(certify_medial_point(mesh, r.point, eps).certified) << "eps " << eps;
      ASSERT_GE(r.iterations, 1);
      ASSERT_LE(distance(r.point, r.far_point), eps);
      ASSERT_GT(box_medial_distance(half, r.far_point) + box_medial_distance(half, r.point), 0.0);
    }
  }
  EXPECT_GT(tested, 3000);
}

// Random inside points of `mesh` whose ray along grad D, `reach` long, ends past the medial
// surface: the pairs (p, q) RETRACT is given.
struct RayPair {
  Vec3 p, q;
  ClosestPoint cp, cq;
};
std::vector<RayPair> past_pairs(const DistanceQuery& query, const Vec3& half, double reach, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double slack = retract_slack(query);
  std::vector<RayPair> pairs;
  for (int i = 0; i < 50 * count && static_cast<int>(pairs.size()) < count; ++i) {
    RayPair r;
    r.p = {half.x * u(rng), half.y * u(rng), half.z * u(rng)};
    r.cp = query.closest_point(r.p);
    if (!r.cp.inside || !(r.cp.distance > 0.0)) continue;
    r.q = r.p + reach * (r.p - r.cp.point) / r.cp.distance;
    r.cq = query.closest_point(r.q);
    if (r.cq.inside && past_medial_surface(r.cq, r.q, r.cp, slack)) pairs.push_back(r);
  }
  return pairs;
}

// The replayed bisection (docs/retract.md, "Replayed bisection") returns the plain
// bisection's bracket bit for bit: on flat faces, on a reflex edge (the L's; its feet on
// the edge exercise predicted_cut()'s line), on a curved faceted surface (where the
// prediction often misses, and the replay gallops or falls back), for rays as short as the
// samplers' and ten times longer, and for two tolerances. It must use fewer emptiness tests
// than the plain bisection everywhere, and where the far side is one flat feature (short
// rays in the box and the L) predict the cut exactly: about the two ends' tests only.
TEST(Retract, ReplayedBisectionEqualsThePlainOne) {
  struct Case {
    const char* name;
    TriangleMesh mesh;
    Vec3 half;
    bool flat;  // every face is planar, and larger than a short ray
  };
  const std::vector<Case> cases = {
      {"box", make_box({1.0, 0.7, 0.4}, 4), {1.0, 0.7, 0.4}, true},
      {"L", make_non_convex_solid(1.0, 0.4, 0.6, 3), {1.0, 1.0, 0.6}, true},
      {"ellipsoid", make_ellipsoid(1.0, 0.75, 0.5, 4), {1.0, 0.75, 0.5}, false},
  };
  int edge_feet = 0;
  for (const Case& c : cases) {
    const DistanceQuery query(c.mesh);
    const double tau = foot_point_tolerance(query);
    const double slack = retract_slack(query);
    for (const double reach : {0.02, 0.2}) {
      const std::vector<RayPair> pairs = past_pairs(query, c.half, reach, 400, 5);
      ASSERT_GT(pairs.size(), 300u) << c.name;
      for (const double eps : {1e-2 * reach, 1e-4 * reach}) {
        SCOPED_TRACE(std::string(c.name) + " reach " + std::to_string(reach) + " eps " + std::to_string(eps));
        const DistanceQuery replayed = query.counting_copy();
        const DistanceQuery plain = query.counting_copy();
        size_t predicted_exactly = 0;
        for (const RayPair& r : pairs) {
          const RetractResult a = retract(replayed, r.p, r.cp, r.q, r.cq, eps, tau, slack);
          const RetractResult b = retract_by_bisection(plain, r.p, r.cp, r.q, r.cq, eps, tau, slack);
          ASSERT_TRUE(a.point == b.point);
          ASSERT_TRUE(a.far_point == b.far_point);
          ASSERT_TRUE(a.near_foot.point == b.near_foot.point);
          ASSERT_TRUE(a.far_foot.point == b.far_foot.point);
          ASSERT_EQ(a.iterations, b.iterations);
          // The prediction inside the final bracket: the replay's first guess held.
          const double t = predicted_cut(c.mesh, r.p, r.cp, r.q, r.cq);
          const Vec3 g = (r.q - r.p) / distance(r.p, r.q);
          if (dot(a.point - r.p, g) <= t && t <= dot(a.far_point - r.p, g)) {
            ++predicted_exactly;
            if (r.cq.feature == Feature::Edge) ++edge_feet;
          }
        }
        const auto n = static_cast<double>(pairs.size());
        const double replay_tests = static_cast<double>(replayed.counts().emptiness_bvh) / n;
        const double plain_tests = static_cast<double>(plain.counts().emptiness_bvh) / n;
        EXPECT_LT(replay_tests, 0.8 * plain_tests);
        if (c.flat && reach < 0.1) {
          EXPECT_GE(static_cast<double>(predicted_exactly), 0.99 * n);
          EXPECT_LE(replay_tests, 2.1);
        }
      }
    }
  }
  EXPECT_GT(edge_feet, 10) << edge_feet;

  // A foot that claims an edge but names none (a caller's hand-built ClosestPoint) gives no
  // prediction, and RETRACT still brackets the cut by the plain bisection.
  const TriangleMesh box = make_box({1.0, 0.7, 0.4}, 4);
  const DistanceQuery query(box);
  const std::vector<RayPair> pairs = past_pairs(query, {1.0, 0.7, 0.4}, 0.2, 20, 9);
  ASSERT_FALSE(pairs.empty());
  for (const RayPair& r : pairs) {
    ClosestPoint cq = r.cq;
    cq.feature = Feature::Edge;
    cq.feature_vertices = {-1, -1};
    EXPECT_TRUE(std::isnan(predicted_cut(box, r.p, r.cp, r.q, cq)));
    const double eps = 2e-3;
    const double tau = foot_point_tolerance(query);
    const double slack = retract_slack(query);
    const RetractResult a = retract(query, r.p, r.cp, r.q, cq, eps, tau, slack);
    const RetractResult b = retract_by_bisection(query, r.p, r.cp, r.q, cq, eps, tau, slack);
    EXPECT_TRUE(a.point == b.point);
  }
}

}  // namespace
}  // namespace medial::test
