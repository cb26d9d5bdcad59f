#ifndef PDM_POWER_PLANAR_FLIP_HPP
#define PDM_POWER_PLANAR_FLIP_HPP
// The kernel of the planar weighted flip algorithm (Edelsbrunner & Shah,
// Algorithmica 15, 1996; thesis 5.3): the test of one edge, shared by the
// repair of 2D power diagrams (detail::flip_to_regular) and the planar
// weighted Delaunay flips of surface/delaunay.hpp, and the rule that orders a
// stored triangle counter-clockwise from one of its vertices.
//
// An edge (a, b) between the counter-clockwise triangles (x, a, b) and
// (y, b, a) is locally regular when y is not strictly inside the power circle
// (2.3) of (x, a, b): the lifted points (p, |p|² - w_p) of the two triangles
// then form a convex fold. If it is not and the quadrilateral (x, a, y, b) is
// strictly convex, the 2-2 flip to (x, a, y), (x, y, b) lowers the lifted
// surface; if it is not convex, the reflex vertex lies above the lifted plane
// of the other three and is hidden. The predicate is the semi-statically
// filtered power test of power_predicates.hpp (Epick's signs, bit for bit);
// the turns are Epick's exact orientations.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <array>

#include "pdm/power/power_predicates.hpp"

namespace pdm::detail {

using PlanarWeightedPoint = CGAL::Epick::Weighted_point_2;

/// Positions {p, a, b} in a triangle s stored with sign `orientation` (the
/// sign of the orientation of (s[0], s[1], s[2])) such that (s[p], s[a], s[b])
/// is counter-clockwise: (p, p+1, p+2 mod 3) is an even permutation of
/// (0, 1, 2), so it has the triangle's orientation.
constexpr std::array<int, 3> counter_clockwise_positions(int p, int orientation) {
  const int a = p == 2 ? 0 : p + 1, b = 3 - p - a;
  return orientation > 0 ? std::array<int, 3>{p, a, b} : std::array<int, 3>{p, b, a};
}

/// y is not strictly inside the power circle of the counter-clockwise
/// (x, a, b) (2.3): the edge (a, b) of (x, a, b) and (y, b, a) is locally
/// regular, or a point y is not below the lifted triangle (x, a, b).
inline bool outside_power_circle(const PlanarWeightedPoint& x, const PlanarWeightedPoint& a,
                                 const PlanarWeightedPoint& b, const PlanarWeightedPoint& y) {
  return PowerSideOfOrientedPowerCircle2()(x, a, b, y) != CGAL::ON_POSITIVE_SIDE;
}

/// The test of edge (a, b) between the counter-clockwise triangles (x, a, b)
/// and (y, b, a).
struct PlanarEdgeTest {
  bool regular = true;  ///< outside_power_circle(x, a, b, y)
  /// orientation(x, a, y) and orientation(x, y, b), computed only when the
  /// edge is not regular: RIGHT_TURN marks a reflex vertex a (b).
  CGAL::Orientation turn_a = CGAL::LEFT_TURN, turn_b = CGAL::LEFT_TURN;
  /// The quadrilateral (x, a, y, b) is strictly convex: the edge can be flipped.
  bool convex() const { return turn_a == CGAL::LEFT_TURN && turn_b == CGAL::LEFT_TURN; }
};

inline PlanarEdgeTest test_planar_edge(const PlanarWeightedPoint& x, const PlanarWeightedPoint& a,
                                       const PlanarWeightedPoint& b, const PlanarWeightedPoint& y) {
  if (outside_power_circle(x, a, b, y)) return {};
  const auto orientation = CGAL::Epick().orientation_2_object();
  return {false, orientation(x.point(), a.point(), y.point()), orientation(x.point(), y.point(), b.point())};
}

}  // namespace pdm::detail

#endif  // PDM_POWER_PLANAR_FLIP_HPP
