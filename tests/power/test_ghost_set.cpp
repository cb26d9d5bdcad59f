// detail::GhostSet: the points of a PowerDiagram's extended triangulation.
// Positions are checked against reflections and translations worked out by
// hand; the diagram-level checks (measures with mirrors and periodic copies)
// are in test_power_identities.cpp and test_power_repair.cpp.
#include <gtest/gtest.h>

#include "pdm/domain/box.hpp"
#include "pdm/power/detail/ghost_set.hpp"

namespace {

using pdm::Index;
using pdm::Vec;
using pdm::detail::GhostKind;
using Ghosts = pdm::detail::GhostSet<2, double>;

Ghosts two_sites() {
  const pdm::PointList<2> q{{0.25, 0.5}, {0.75, 0.125}};
  const std::vector<double> w{0.01, 0.02};
  Ghosts g;
  g.assign_sites(q, w, std::vector<Index>{1, 0});  // internal order: site 1 first
  return g;
}

TEST(GhostSet, SitesComeInTheInternalOrder) {
  const Ghosts g = two_sites();
  ASSERT_EQ(g.sites(), 2);
  EXPECT_EQ(g.points[0], Vec<2>(0.75, 0.125));
  EXPECT_EQ(g.weights[0], 0.02);
  EXPECT_EQ(g.origin[1], 1);
  EXPECT_EQ(g.source[1], 1);
  EXPECT_TRUE(g.is_site(1));
  EXPECT_FALSE(g.is_site(2));
}

TEST(GhostSet, MirrorsAndCopiesFollowTheirSites) {
  Ghosts g = two_sites();
  // the unit box's halfspace x <= 1 (normal (1, 0), offset 1)
  const std::vector<pdm::HalfSpace<2>> planes{{Vec<2>(1, 0), 1.0}};
  g.add_mirror(planes[0].reflect(g.points[1]), 1, 0);
  g.add_copy(g.points[0] + Vec<2>(0, 1), 0, Vec<2>(0, 1));
  g.add_frame(Vec<2>(0, 0), Vec<2>(1, 1));
  ASSERT_EQ(g.points.size(), 2u + 2u + 4u);
  EXPECT_EQ(g.sites(), 2);
  EXPECT_EQ(g.kind_of(2), GhostKind::mirror);
  EXPECT_EQ(g.kind_of(3), GhostKind::periodic_copy);
  EXPECT_EQ(g.kind_of(4), GhostKind::frame);
  EXPECT_EQ(g.origin[2], -1);  // a mirror stands for ∂Ω
  EXPECT_EQ(g.origin[3], 0);   // a copy for its site
  EXPECT_EQ(g.origin[4], -1);
  EXPECT_EQ(g.points[2], Vec<2>(1.75, 0.5));  // (0.25, 0.5) reflected across x = 1
  EXPECT_EQ(g.points[4], Vec<2>(0.5 - 8, 0.5 - 8));  // 8 box sizes from the centre
  EXPECT_EQ(g.weights[4], 0.0);
  EXPECT_EQ(g.source[4], 4);

  g.points[0] = Vec<2>(0.5, 0.25);  // the sites move
  g.points[1] = Vec<2>(0.125, 0.75);
  g.follow_sites(planes);
  EXPECT_EQ(g.points[2], Vec<2>(1.875, 0.75));
  EXPECT_EQ(g.points[3], Vec<2>(0.5, 1.25));
  EXPECT_EQ(g.points[5], Vec<2>(0.5 + 8, 0.5 - 8));  // frame points stay

  g.weights[0] = 0.5;
  g.weights[1] = 0.25;
  g.copy_weights();
  EXPECT_EQ(g.weights[2], 0.25);
  EXPECT_EQ(g.weights[3], 0.5);
  EXPECT_EQ(g.weights[7], 0.0);
}

}  // namespace
