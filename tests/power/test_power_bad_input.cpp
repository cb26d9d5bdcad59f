// Bad input throws pdm::invalid_input whose message names the offending site
// (DESIGN.md); valid neighbours of the bad cases (a site at the lower corner
// of a torus, sites very close together) are accepted.
#include <gtest/gtest.h>

#include <limits>

#include "support/power_checks.hpp"

using namespace pdm_test;

namespace {

/// Runs f, expects pdm::invalid_input, and checks that its message contains every word of `needles`.
template <class F>
void expect_invalid(F&& f, std::initializer_list<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const pdm::invalid_input& e) {
    const std::string msg = e.what();
    for (const auto& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << msg << "' does not mention '" << n << "'";
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

pdm::PointList<2> five_sites() {
  return {V<2>(0.1, 0.1), V<2>(0.9, 0.2), V<2>(0.5, 0.5), V<2>(0.2, 0.8), V<2>(0.7, 0.9)};
}

}  // namespace

TEST(PowerBadInput, NonFiniteCoordinate) {
  for (double bad : {kNaN, kInf, -kInf}) {
    auto q = five_sites();
    q[3][1] = bad;
    expect_invalid([&] { pdm::PowerDiagram<2>(pdm::Box<2>(), q); }, {"site 3"});
    expect_invalid([&] { pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), q); }, {"site 3"});
  }
  pdm::PointList<3> q3 = {V<3>(0.1, 0.2, 0.3), V<3>(0.5, 0.5, kNaN)};
  expect_invalid([&] { pdm::PowerDiagram<3>(pdm::Box<3>(), q3); }, {"site 1"});
  pdm::PointList<4> q4 = {V<4>::Constant(0.3), V<4>(0.5, kNaN, 0.5, 0.5)};
  expect_invalid([&] { pdm::PowerDiagram<4>(pdm::Box<4>(), q4); }, {"site 1"});
}

TEST(PowerBadInput, NonFiniteWeight) {
  const auto q = five_sites();
  expect_invalid([&] { pdm::PowerDiagram<2>(pdm::Box<2>(), q, {0.0, 0.0, 0.0, 0.0, kNaN}); }, {"weight 4"});
  expect_invalid([&] { pdm::PowerDiagram<2>(pdm::Box<2>(), q, {0.0, kInf, 0.0, 0.0, 0.0}); }, {"weight 1"});
}

TEST(PowerBadInput, DuplicateSites) {
  auto q = five_sites();
  q.push_back(q[2]);  // site 5 == site 2
  expect_invalid([&] { pdm::PowerDiagram<2>(pdm::Box<2>(), q); }, {"sites 2 and 5"});
  pdm::PointList<3> q3 = {V<3>(0.1, 0.2, 0.3), V<3>(0.4, 0.4, 0.4), V<3>(0.1, 0.2, 0.3)};
  expect_invalid([&] { pdm::PowerDiagram<3>(pdm::PeriodicBox<3>(), q3); }, {"sites 0 and 2"});
}

TEST(PowerBadInput, SiteOutsideTheDomain) {
  auto q = five_sites();
  q[1][0] = 1.5;
  expect_invalid([&] { pdm::PowerDiagram<2>(pdm::Box<2>(), q); }, {"site 1", "outside"});
  expect_invalid([&] { pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), q); }, {"site 1", "outside"});
  // a convex polytope: the triangle x, y >= 0, x + y <= 1
  const pdm::ConvexPolytope<2> tri({{V<2>(-1, 0), 0}, {V<2>(0, -1), 0}, {V<2>(1, 1), 1}});
  pdm::PointList<2> qt = {V<2>(0.2, 0.2), V<2>(0.1, 0.3), V<2>(0.6, 0.6)};
  expect_invalid([&] { pdm::PowerDiagram<2>(tri, qt); }, {"site 2", "outside"});
  pdm::PointList<5> q5 = {V<5>::Constant(0.5), V<5>::Constant(-0.1)};
  expect_invalid([&] { pdm::PowerDiagram<5>(pdm::Box<5>(), q5); }, {"site 1"});
}

TEST(PowerBadInput, SiteOnTheBoundary) {
  auto q = five_sites();
  q[4][1] = 1.0;  // on the top side of the unit square
  expect_invalid([&] { pdm::PowerDiagram<2>(pdm::Box<2>(), q); }, {"site 4", "boundary"});
  pdm::PointList<3> q3 = {V<3>(0.5, 0.5, 0.5), V<3>(0.0, 0.3, 0.3)};
  expect_invalid([&] { pdm::PowerDiagram<3>(pdm::Box<3>(), q3); }, {"site 1", "boundary"});
  // on the torus the upper face is outside ([lower, lower + period)), the lower one is fine
  expect_invalid([&] { pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), q); }, {"site 4"});
  q[4][1] = 0.0;
  const pdm::PowerDiagram<2> torus(pdm::PeriodicBox<2>(), q);
  double total = 0;
  for (pdm::Index i = 0; i < torus.size(); ++i) total += torus.volume(i);
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(PowerBadInput, WrongWeightCount) {
  const auto q = five_sites();
  expect_invalid([&] { pdm::PowerDiagram<2>(pdm::Box<2>(), q, {0.0, 0.0, 0.0}); }, {"3 weights", "5 sites"});
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q);
  const std::vector<double> six(6, 0.0);
  expect_invalid([&] { pd.set_weights(six); }, {"6 weights", "5 sites"});
  // the diagram is unchanged by the rejected call
  EXPECT_EQ(pd.weights().size(), 5u);
  double total = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) total += pd.volume(i);
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(PowerBadInput, SetSitesValidates) {
  pdm::PowerDiagram<3> pd(pdm::Box<3>(), pdm::PointList<3>{V<3>(0.2, 0.2, 0.2), V<3>(0.7, 0.7, 0.7)});
  pdm::PointList<3> bad = {V<3>(0.2, 0.2, 0.2), V<3>(0.7, 1.7, 0.7)};
  expect_invalid([&] { pd.set_sites(bad); }, {"site 1"});
  pdm::PointList<3> dup = {V<3>(0.3, 0.2, 0.2), V<3>(0.3, 0.2, 0.2)};
  expect_invalid([&] { pd.set_sites(dup); }, {"sites 0 and 1"});
  expect_invalid([&] { pd.set_sites(pdm::PointList<3>{}); }, {"no sites"});
}

TEST(PowerBadInput, NearlyCoincidentSitesAreValid) {
  // 1e-9 apart: distinct sites, a thin valid cell between them
  pdm::PointList<2> q = five_sites();
  q.push_back(q[2] + V<2>(1e-9, 0));
  const pdm::PowerDiagram<2> pd(pdm::Box<2>(), q);
  expect_partition<2>(pd, 1.0, V<2>::Constant(0.5));
  EXPECT_GT(pd.volume(5), 0);
  EXPECT_GT(pd.volume(2), 0);
}
