// The quality measures of 6.5 against hand-made cases and independent
// geometric constructions.
#include <gtest/gtest.h>

#include <numbers>

#include "meshing/meshing_fixtures.hpp"
#include "pdm/meshing/quality.hpp"

using namespace pdm_test;
namespace mesh = pdm::meshing;

TEST(Quality, DualVertexInsideForAcuteNotForRightOrObtuseTriangles) {
  // three separate triangles: one acute, two obtuse
  const pdm::SurfaceMesh<> m(pdm::PointList<3>{{0, 0, 0}, {2, 0, 0}, {1, 1.5, 0}, {3, 0, 0}, {5, 0, 0}, {3.2, 0.5, 0},
                                               {6, 0, 0}, {10, 0, 0}, {7, 0.5, 0}},
                             Faces{{0, 1, 2}, {3, 4, 5}, {6, 7, 8}});
  EXPECT_DOUBLE_EQ(mesh::share_of_dual_vertices_inside(pdm::WeightedTriangulation<>(m)), 1.0 / 3);
  // (5.1) c = c° − ½∇w: c° = (8, −2.75) for the last triangle; w = 3 − 6y there
  // (3 at its base, 0 at its apex) gives c = (8, 0.25), inside
  std::vector<double> w(9, 0.0);
  w[6] = w[7] = 3.0;
  EXPECT_DOUBLE_EQ(mesh::share_of_dual_vertices_inside(pdm::WeightedTriangulation<>(m, w)), 2.0 / 3);
}

TEST(Quality, SmallestAngleOfAKnownTriangle) {
  const pdm::SurfaceMesh<> m(pdm::PointList<3>{{0, 0, 0}, {1, 0, 0}, {0, std::sqrt(3.0), 0}}, Faces{{0, 1, 2}});
  EXPECT_NEAR(mesh::smallest_angle_degrees(m), 30.0, 1e-12);
}

TEST(Quality, TangencyResidualsMatchIncirclesBuiltFromPositions) {
  const auto m = icosphere(1, 0.2, 8);
  // touch point of the incircle of (a, b, c) on ab: the foot of the incenter on the line ab
  auto touch = [](const V3& a, const V3& b, const V3& c) {
    const double la = (b - c).norm(), lb = (c - a).norm(), lc = (a - b).norm();
    const V3 incenter = (la * a + lb * b + lc * c) / (la + lb + lc);
    const V3 e = (b - a).normalized();
    return V3(a + (incenter - a).dot(e) * e);
  };
  const auto res = mesh::tangency_residuals(m);
  ASSERT_EQ(Index(res.size()), m.num_edges());  // closed: every edge is interior
  double largest = 0;
  for (const auto& r : res) {
    const auto& he = m.edge_halfedges(r.edge);
    const V3 t0 = touch(m.position(m.tail(he[0])), m.position(m.head(he[0])), m.position(m.opposite_vertex(he[0])));
    const V3 t1 = touch(m.position(m.tail(he[1])), m.position(m.head(he[1])), m.position(m.opposite_vertex(he[1])));
    EXPECT_NEAR(r.residual, (t0 - t1).norm() / m.length(r.edge), 1e-12);
    largest = std::max(largest, r.residual);
  }
  EXPECT_GT(largest, 1e-3);
  EXPECT_DOUBLE_EQ(mesh::max_tangency_residual(m), largest);
}

TEST(Quality, ResidualsSkipBoundaryEdgesAndRadiiOfAnEquilateralLattice) {
  const pdm::SurfaceMesh<> m(pdm::PointList<3>{{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(0.75), 0}, {1.5, std::sqrt(0.75), 0}},
                             Faces{{0, 1, 2}, {1, 3, 2}});
  const auto res = mesh::tangency_residuals(m);
  ASSERT_EQ(res.size(), 1u);
  EXPECT_NEAR(res[0].residual, 0.0, 1e-15);
  for (double r : mesh::sphere_radii(m)) EXPECT_NEAR(r, 0.5, 1e-15);
}

TEST(Quality, SurfaceDistanceOfAnOffsetCopy) {
  const auto m = grid_mesh(3, 3, 0.1);
  const mesh::SurfaceConstraint surface(m);
  pdm::PointList<3> p(m.positions().begin(), m.positions().end());
  for (auto& q : p) q[2] += 0.01 * std::sqrt(2.0);  // the bbox diagonal is sqrt(2)
  const auto d = mesh::surface_distance(moved(m, p), surface);
  EXPECT_NEAR(d.max_vertex, 0.01, 1e-12);
  EXPECT_NEAR(d.mean_vertex, 0.01, 1e-12);
  EXPECT_NEAR(d.max_centroid, 0.01, 1e-12);
  EXPECT_NEAR(d.mean_centroid, 0.01, 1e-12);
}

TEST(Quality, ConstraintKindsFollowTheInputBoundary) {
  const auto m = grid_mesh(4, 4, 0.2);
  const mesh::SurfaceConstraint c(m);
  EXPECT_EQ(c.kind(0), mesh::SurfaceConstraint::Kind::fixed);    // corner
  EXPECT_EQ(c.kind(2), mesh::SurfaceConstraint::Kind::boundary);  // side
  EXPECT_EQ(c.kind(6), mesh::SurfaceConstraint::Kind::surface);   // interior
  // a boundary vertex slides along its side; an interior one stays in the plane
  EXPECT_LT((c.project(2, V3(0.4, -0.3, 0.2)) - V3(0.4, 0, 0)).norm(), 1e-15);
  EXPECT_LT((c.project(6, V3(0.3, 0.4, 0.2)) - V3(0.3, 0.4, 0)).norm(), 1e-15);
  EXPECT_LT((c.project(0, V3(0.3, 0.4, 0.2)) - m.position(0)).norm(), 1e-15);
}
