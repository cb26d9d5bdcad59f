// The planar flip kernel (power/planar_flip.hpp): the counter-clockwise rule
// against the orientation of the stored triangle, and the edge test against
// CGAL's exact predicates and hand-made quadrilaterals.
#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <array>
#include <random>

#include "pdm/power/planar_flip.hpp"

using pdm::detail::PlanarWeightedPoint;
using Point = CGAL::Epick::Point_2;

namespace {
PlanarWeightedPoint wp(double x, double y, double w = 0) { return PlanarWeightedPoint(Point(x, y), w); }
}  // namespace

// For both orientations of every stored order of a triangle, the positions
// returned start at p and run counter-clockwise (checked with CGAL's
// orientation of the actual points).
TEST(PlanarFlip, CounterClockwisePositionsRunCounterClockwise) {
  const std::array<Point, 3> ccw{Point(0, 0), Point(1, 0), Point(0, 1)};
  const std::array<std::array<int, 3>, 6> orders{{{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}}};
  for (const auto& order : orders) {
    const std::array<Point, 3> s{ccw[order[0]], ccw[order[1]], ccw[order[2]]};
    const int orientation = CGAL::orientation(s[0], s[1], s[2]) == CGAL::LEFT_TURN ? 1 : -1;
    for (int p = 0; p < 3; ++p) {
      const auto r = pdm::detail::counter_clockwise_positions(p, orientation);
      EXPECT_EQ(r[0], p);
      EXPECT_EQ(r[0] + r[1] + r[2], 3);  // a permutation of 0, 1, 2
      EXPECT_EQ(CGAL::orientation(s[r[0]], s[r[1]], s[r[2]]), CGAL::LEFT_TURN) << "order " << order[0] << order[1]
                                                                               << order[2] << ", p = " << p;
    }
  }
}

// The filtered test is Epick's exact one, also on cocircular points (zero
// determinant) and near-degenerate ones (tiny perturbations of them).
TEST(PlanarFlip, OutsidePowerCircleIsEpicksPredicate) {
  const auto exact = CGAL::Epick().power_side_of_oriented_power_circle_2_object();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int cocircular = 0;
  for (int k = 0; k < 20000; ++k) {
    const bool degenerate = k % 2 == 0;
    const double e = degenerate ? (k % 4 == 0 ? 0.0 : 1e-17) : 1.0;
    const auto x = wp(0, 0), a = wp(1, 0), b = wp(1, 1);
    const auto y = degenerate ? wp(e * u(rng), 1 + e * u(rng)) : wp(u(rng), u(rng), 0.1 * u(rng));
    const bool expected = exact(x, a, b, y) != CGAL::ON_POSITIVE_SIDE;
    cocircular += exact(x, a, b, y) == CGAL::ON_ORIENTED_BOUNDARY;
    ASSERT_EQ(pdm::detail::outside_power_circle(x, a, b, y), expected) << k;
  }
  EXPECT_GT(cocircular, 0);
}

// Edge (a, b) of the counter-clockwise (x, a, b), (y, b, a) with y = (u, v)
// on the far side of ab: regular when y is outside the circle through x, a,
// b; otherwise the turns at a and b say whether the quadrilateral is convex.
TEST(PlanarFlip, EdgeTestOnHandMadeQuadrilaterals) {
  const auto x = wp(0, 1), a = wp(-1, 0), b = wp(1, 0);  // circle: centre (0, 0), radius 1
  {
    const auto t = pdm::detail::test_planar_edge(x, a, b, wp(0, -2));  // outside the circle
    EXPECT_TRUE(t.regular);
  }
  {
    const auto t = pdm::detail::test_planar_edge(x, a, b, wp(0, -0.5));  // inside, convex kite
    EXPECT_FALSE(t.regular);
    EXPECT_TRUE(t.convex());
  }
  {
    // a heavy y beyond the line x a (lifted to 10 - 20, below the plane z = 1
    // of the lifted x, a, b): a is reflex, inside the triangle (x, y, b)
    const auto t = pdm::detail::test_planar_edge(x, a, b, wp(-3, -1, 20));
    EXPECT_FALSE(t.regular);
    EXPECT_EQ(t.turn_a, CGAL::RIGHT_TURN);
    EXPECT_EQ(t.turn_b, CGAL::LEFT_TURN);
    EXPECT_FALSE(t.convex());
  }
  {
    const auto t = pdm::detail::test_planar_edge(x, a, b, wp(3, -1, 20));  // the mirror image: b is reflex
    EXPECT_FALSE(t.regular);
    EXPECT_EQ(t.turn_a, CGAL::LEFT_TURN);
    EXPECT_EQ(t.turn_b, CGAL::RIGHT_TURN);
  }
  {
    // weights move the power circle: a heavy y is inside even far away (lifted to 4 - 10)
    const auto t = pdm::detail::test_planar_edge(x, a, b, wp(0, -2, 10));
    EXPECT_FALSE(t.regular);
    EXPECT_TRUE(t.convex());
  }
}
