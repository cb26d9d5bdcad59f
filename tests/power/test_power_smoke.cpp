#include <gtest/gtest.h>
#include "pdm/power/power_diagram.hpp"

// Two sites in the unit square, equal weights: the bisector x = 1/2 splits it.
TEST(PowerDiagramSmoke, TwoSitesSplitTheSquare) {
  pdm::PointList<2> q = {{0.25, 0.5}, {0.75, 0.5}};
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q);
  EXPECT_NEAR(pd.volume(0), 0.5, 1e-15);
  EXPECT_NEAR(pd.volume(1), 0.5, 1e-15);
  ASSERT_EQ(pd.facets().size(), 1u);
  EXPECT_NEAR(pd.facets()[0].area, 1.0, 1e-15);
  EXPECT_NEAR(pd.facets()[0].centroid[0], 0.5, 1e-15);
  EXPECT_NEAR(pd.centroid(0)[0], 0.25, 1e-15);
  // ∫ over [0,1/2]x[0,1] of |x - (1/4, 1/2)|^2 = 1/96 + 1/24
  EXPECT_NEAR(pd.second_moment(0), 1.0 / 96 + 1.0 / 24, 1e-15);
}
