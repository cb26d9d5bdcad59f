// FacetLocator, the facet lookup of every density's measures: seen from the
// cells' own simplices, every facet of c.facets() is found exactly once from
// its owner (facets[k].i) and exactly once from the cell across, on boxes
// (facets in the diagram's spatial order), tori with few sites (several
// facets between the same two sites, self-facets) in 2D and 3D, and a
// non-convex domain (facets in site order: the locator sorts them itself).
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "pdm/density/cell_geometry.hpp"
#include "pdm/domain/periodic_box.hpp"
#include "pdm/domain/polygon2.hpp"
#include "pdm/power/power_diagram.hpp"
#include "support/solvers_fixtures.hpp"

using pdm::Index;

namespace {

template <int D>
void expect_each_facet_found_once_per_side(const pdm::PowerDiagram<D>& pd, bool every_neighbour_has_a_facet) {
  using Locator = pdm::FacetLocator<D, double>;
  const Locator locate(pd);
  const auto facets = pd.facets();
  const Index n = pd.size();
  std::vector<int> from_owner(facets.size(), 0), from_across(facets.size(), 0);
  for (Index i = 0; i < n; ++i) {
    const Index slot = pdm::detail::cell_slot(pd, i);
    std::set<Index> neighbours;  // extended indices across the cell's facets
    pd.for_each_cell_simplex(i, [&](const pdm::Flag<D, D, double>& flag) { neighbours.insert(flag.neighbour); });
    for (Index g : neighbours) {
      const auto hit = locate.locate_extended(pd, slot, g);
      const Index o = g < n ? g : pd.ghost_origin(g);
      EXPECT_EQ(locate.owned_extended(pd, slot, g), hit.owner ? hit.facet : Index(-1)) << "cell " << i << " g " << g;
      if (o < 0) {  // a mirror: ∂Ω
        EXPECT_EQ(hit.facet, -1);
        continue;
      }
      if (hit.facet < 0) {
        EXPECT_FALSE(every_neighbour_has_a_facet) << "cell " << i << " finds no facet towards " << g;
        continue;
      }
      const auto& f = facets[std::size_t(hit.facet)];
      if (hit.owner) {
        EXPECT_EQ(f.i, i);
        EXPECT_EQ(f.j, o);
        ++from_owner[std::size_t(hit.facet)];
      } else {
        EXPECT_EQ(f.j, i);
        EXPECT_EQ(f.i, o);
        ++from_across[std::size_t(hit.facet)];
      }
    }
    std::vector<Index> owned, expected;
    locate.for_each_owned(slot, [&](Index k) { owned.push_back(k); });
    for (std::size_t k = 0; k < facets.size(); ++k)
      if (facets[k].i == i) expected.push_back(Index(k));
    EXPECT_EQ(owned, expected) << "cell " << i;
  }
  for (std::size_t k = 0; k < facets.size(); ++k) {
    EXPECT_EQ(from_owner[k], 1) << "facet " << k << " (" << facets[k].i << ", " << facets[k].j << ")";
    EXPECT_EQ(from_across[k], 1) << "facet " << k << " (" << facets[k].i << ", " << facets[k].j << ")";
  }
}

}  // namespace

TEST(FacetLocator, BoxDiagramsIn2DAnd3D) {
  expect_each_facet_found_once_per_side(
      pdm::PowerDiagram<2>(pdm::Box<2>(), pdm_test::random_sites<2>(300, 3), pdm_test::random_weights(300, 0.002, 4)),
      true);
  expect_each_facet_found_once_per_side(
      pdm::PowerDiagram<3>(pdm::Box<3>(), pdm_test::random_sites<3>(200, 5), pdm_test::random_weights(200, 0.002, 6)),
      true);
}

TEST(FacetLocator, ToriWithSeveralFacetsBetweenTwoSites) {
  // Few sites on a torus: a site meets copies of a neighbour (or of itself)
  // across several facets, told apart by their shifts.
  for (int n : {1, 2, 3, 7}) {
    pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(n, 10 + n, 0, 1, 0));
    std::map<std::pair<Index, Index>, int> between;
    for (const auto& f : pd.facets()) ++between[{f.i, f.j}];
    if (n <= 2) {
      int most = 0;
      for (const auto& [pair, count] : between) most = std::max(most, count);
      EXPECT_GE(most, 2) << n << " sites";
    }
    expect_each_facet_found_once_per_side(pd, true);
  }
  expect_each_facet_found_once_per_side(
      pdm::PowerDiagram<3>(pdm::PeriodicBox<3>(), pdm_test::random_sites<3>(4, 21, 0, 1, 0)), true);
  expect_each_facet_found_once_per_side(
      pdm::PowerDiagram<3>(pdm::PeriodicBox<3>(), pdm_test::random_sites<3>(60, 22, 0, 1, 0)), true);
}

TEST(FacetLocator, NonConvexDomainListsFacetsInSiteOrder) {
  // An L-shaped polygon: its diagram lists the clipped facets by site, not by
  // slot; the simplices of a cell reach neighbours whose facet lies outside Ω.
  using V2 = pdm::Vec<2>;
  const pdm::Polygon2 l({{V2(0, 0), V2(1, 0), V2(1, 0.5), V2(0.5, 0.5), V2(0.5, 1), V2(0, 1)}});
  pdm::PointList<2> q;
  for (const auto& p : pdm_test::random_sites<2>(400, 31))
    if (l.contains(p)) q.push_back(p);
  ASSERT_GT(q.size(), 200u);
  const pdm::PowerDiagram<2> pd(l, q);
  bool in_slot_order = true;
  const auto facets = pd.facets();
  for (std::size_t k = 1; k < facets.size(); ++k)
    in_slot_order = in_slot_order && pdm::detail::cell_slot(pd, facets[k - 1].i) <= pdm::detail::cell_slot(pd, facets[k].i);
  EXPECT_FALSE(in_slot_order);  // the case this test is for
  expect_each_facet_found_once_per_side(pd, false);
}
