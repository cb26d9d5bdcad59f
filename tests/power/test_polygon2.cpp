// Polygon2 (non-convex, with holes): construction, validation, the rings file
// reader, and power diagrams clipped to it against a brute-force Boost.Geometry
// construction and analytic values.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "pdm/domain/polygon2.hpp"
#include "pdm/power/power_diagram.hpp"
#include "power/brute_force_2d.hpp"
#include "power/diagram_identities.hpp"

namespace {

using pdm::Polygon2;
using V2 = pdm::Vec<2>;
using Rings = std::vector<Polygon2::Ring>;

static_assert(pdm::Domain<Polygon2>);

// L-shape [0,2]² minus [1,2]²: area 3, ∫x = (1.5, 1)·... computed by rectangles.
Rings l_shape() { return {{V2(0, 0), V2(2, 0), V2(2, 1), V2(1, 1), V2(1, 2), V2(0, 2)}}; }
// ∫_Ω x of a union of disjoint axis-aligned rectangles (x0, x1, y0, y1), signed.
V2 rect_moment(std::initializer_list<std::array<double, 5>> rects) {
  V2 m = V2::Zero();
  for (const auto& r : rects) {
    const double a = (r[1] - r[0]) * (r[3] - r[2]) * r[4];
    m += a * V2((r[0] + r[1]) / 2, (r[2] + r[3]) / 2);
  }
  return m;
}
// Square [0,3]² with the hole [1,2]×[0.8,2.2] (given counter-clockwise).
Rings square_with_hole() {
  return {{V2(0, 0), V2(3, 0), V2(3, 3), V2(0, 3)}, {V2(1, 0.8), V2(2, 0.8), V2(2, 2.2), V2(1, 2.2)}};
}
// Comb: base [0,5]×[0,1], teeth [0,1], [2,3], [4,5] × [1,4].
Rings comb() {
  return {{V2(0, 0), V2(5, 0), V2(5, 4), V2(4, 4), V2(4, 1), V2(3, 1), V2(3, 4), V2(2, 4), V2(2, 1), V2(1, 1),
           V2(1, 4), V2(0, 4)}};
}

pdm::PointList<2> random_sites_in(const Polygon2& dom, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  pdm::PointList<2> q;
  while (int(q.size()) < n) {
    const V2 x = dom.lower() + V2(u(rng), u(rng)).cwiseProduct(dom.upper() - dom.lower());
    if (dom.contains(x)) q.push_back(x);
  }
  return q;
}

void compare_with_brute_force(const pdm::PowerDiagram<2>& pd, const Rings& rings, double scale) {
  const auto domain = pdm_test::make_domain(rings);
  const pdm::PointList<2> q(pd.sites().begin(), pd.sites().end());
  const std::vector<double> w(pd.weights().begin(), pd.weights().end());
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    const auto ref = pdm_test::brute_force_cell(domain, q, w, std::size_t(i));
    EXPECT_NEAR(pd.volume(i), ref.area, 1e-12 * scale * scale) << "site " << i;
    EXPECT_EQ(pd.is_hidden(i), ref.area == 0) << "site " << i << " brute-force area " << ref.area;
    if (ref.area > 1e-9 * scale * scale) {
      EXPECT_LE((pd.centroid(i) - ref.centroid).norm(), 1e-10 * scale) << "site " << i;
      EXPECT_NEAR(pd.second_moment(i), ref.second_moment, 1e-11 * std::pow(scale, 4)) << "site " << i;
    }
  }
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "pdm_polygon2_" + name + ".txt";
  std::ofstream(path) << text;
  return path;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

// ------------------------------------------------------------ construction

TEST(Polygon2, LShapeMeasuresAndContains) {
  const Polygon2 p(l_shape());
  EXPECT_NEAR(p.volume(), 3, 1e-15);
  EXPECT_EQ(p.lower(), V2(0, 0));
  EXPECT_EQ(p.upper(), V2(2, 2));
  EXPECT_NEAR(p.boundary_length(), 8, 1e-15);
  EXPECT_TRUE(p.contains(V2(0.5, 1.5)));
  EXPECT_TRUE(p.contains(V2(1.5, 0.5)));
  EXPECT_TRUE(p.contains(V2(1, 1)));        // reflex corner (closed set)
  EXPECT_TRUE(p.contains(V2(1, 1.7)));      // on an edge
  EXPECT_TRUE(p.contains(V2(2, 0)));        // a vertex
  EXPECT_FALSE(p.contains(V2(1.5, 1.5)));   // the missing quadrant
  EXPECT_FALSE(p.contains(V2(1.0 + 1e-9, 1.5)));
  EXPECT_FALSE(p.contains(V2(-0.1, 0.5)));
  const auto h = p.halfspaces();  // the exact bounding box
  ASSERT_EQ(h.size(), 4u);
  EXPECT_EQ(h[0].signed_distance(V2(0, 1)), 0);
  EXPECT_EQ(h[1].signed_distance(V2(2, 1)), 0);
  EXPECT_EQ(h[2].signed_distance(V2(1, 0)), 0);
  EXPECT_EQ(h[3].signed_distance(V2(1, 2)), 0);
  EXPECT_LT(h[3].signed_distance(V2(1, 1)), 0);
}

TEST(Polygon2, OrientationIsNormalisedAndClosingPointDropped) {
  // Outer clockwise with a repeated closing point, hole counter-clockwise.
  Rings r = {{V2(0, 0), V2(0, 4), V2(4, 4), V2(4, 0), V2(0, 0)}, {V2(1, 1), V2(2, 1), V2(2, 2), V2(1, 2)}};
  const Polygon2 p(r);
  EXPECT_NEAR(p.volume(), 16 - 1, 1e-14);
  ASSERT_EQ(p.rings().size(), 2u);
  EXPECT_EQ(p.rings()[0].size(), 4u);
  auto signed_area = [](const Polygon2::Ring& ring) {
    double a = 0;
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const V2 &u = ring[k], &v = ring[(k + 1) % ring.size()];
      a += (u[0] * v[1] - u[1] * v[0]) / 2;
    }
    return a;
  };
  EXPECT_NEAR(signed_area(p.rings()[0]), 16, 1e-14);
  EXPECT_NEAR(signed_area(p.rings()[1]), -1, 1e-14);
  EXPECT_FALSE(p.contains(V2(1.5, 1.5)));
  EXPECT_TRUE(p.contains(V2(1.5, 1)));  // hole boundary belongs to Ω
  EXPECT_TRUE(p.contains(V2(3, 3)));
  EXPECT_NEAR(p.boundary_length(), 16 + 4, 1e-14);
}

TEST(Polygon2, ContainsAgreesWithBoostOnManyPoints) {
  // A polygon with many edges exercises the point-location grid.
  Polygon2::Ring star, hole;
  for (int k = 0; k < 200; ++k) {
    const double a = 2 * std::numbers::pi * k / 200, r = (k % 2 ? 1.0 : 0.55) + 0.1 * std::sin(7 * a);
    star.push_back(V2(r * std::cos(a), r * std::sin(a)));
    hole.push_back(V2(0.2 * std::cos(-a), 0.2 * std::sin(-a)));
  }
  const Polygon2 p({star, hole});
  const auto ref = pdm_test::make_domain({star, hole});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  int inside = 0;
  for (int k = 0; k < 20000; ++k) {
    const V2 x(u(rng), u(rng));
    const bool want = boost::geometry::covered_by(pdm_test::BPoint(x[0], x[1]), ref);
    ASSERT_EQ(p.contains(x), want) << x.transpose();
    inside += want;
  }
  EXPECT_GT(inside, 1000);
  EXPECT_NEAR(p.volume(), boost::geometry::area(ref), 1e-14);
}

TEST(Polygon2, InvalidRingsAreRejectedByName) {
  auto msg = [](Rings r) { return error_of([&] { Polygon2 p(r); }); };
  EXPECT_THROW(Polygon2({{V2(0, 0), V2(1, 0)}}), pdm::invalid_input);
  EXPECT_NE(msg({{V2(0, 0), V2(1, 0), V2(0, 0)}}).find("ring 0"), std::string::npos);
  EXPECT_NE(msg({{V2(0, 0), V2(1, 0), V2(1, NAN)}}).find("non-finite"), std::string::npos);
  // Bow tie.
  const std::string bow = msg({{V2(0, 0), V2(2, 1), V2(2, 0), V2(0, 1.5)}});
  EXPECT_NE(bow.find("ring 0"), std::string::npos) << bow;
  EXPECT_NE(bow.find("self-intersect"), std::string::npos) << bow;
  EXPECT_NE(msg({{V2(0, 0), V2(1, 1), V2(2, 2)}}).find("zero area"), std::string::npos);
  // A self-intersecting hole is named as ring 1.
  const std::string hole =
      msg({{V2(0, 0), V2(4, 0), V2(4, 4), V2(0, 4)}, {V2(1, 1), V2(2, 2), V2(2, 1), V2(1, 2)}});
  EXPECT_NE(hole.find("ring 1"), std::string::npos) << hole;
  EXPECT_NE(hole.find("self-intersect"), std::string::npos) << hole;
  // Hole sticking out of the outer ring; overlapping holes.
  const std::string out = msg({{V2(0, 0), V2(4, 0), V2(4, 4), V2(0, 4)}, {V2(3, 1), V2(5, 1), V2(5, 2), V2(3, 2)}});
  EXPECT_NE(out.find("ring 1"), std::string::npos) << out;
  EXPECT_NE(out.find("not inside"), std::string::npos) << out;
  const std::string overlap = msg({{V2(0, 0), V2(4, 0), V2(4, 4), V2(0, 4)},
                                   {V2(1, 1), V2(2, 1), V2(2, 2), V2(1, 2)},
                                   {V2(1.5, 1.5), V2(3, 1.5), V2(3, 3), V2(1.5, 3)}});
  EXPECT_NE(overlap.find("overlap"), std::string::npos) << overlap;
  EXPECT_NE(overlap.find("ring 2"), std::string::npos) << overlap;
  EXPECT_THROW(Polygon2(Rings{}), pdm::invalid_input);
}

// ----------------------------------------------------------------- reader

TEST(Polygon2, ReadsRingsFile) {
  const std::string path = write_temp("good",
                                      "# square with a hole\r\n"
                                      "0 0\r\n4 0\r\n  4 4\n0\t4\n0 0\n"
                                      "\n   \n"
                                      "1 1\n1 2\n2 2\n2 1\n"
                                      "\n");
  const Polygon2 p = Polygon2::read(path);
  EXPECT_NEAR(p.volume(), 15, 1e-14);
  ASSERT_EQ(p.rings().size(), 2u);
  EXPECT_EQ(p.rings()[0].size(), 4u);
  std::remove(path.c_str());
  std::istringstream in("0 0\n1e0 0\n+1 1\n-0.0 1\n");
  EXPECT_NEAR(Polygon2::parse(in).volume(), 1, 1e-15);
}

TEST(Polygon2, ReaderErrorsNameTheLine) {
  auto err = [](const std::string& name, const std::string& text) {
    const std::string path = write_temp(name, text);
    const std::string e = error_of([&] { Polygon2::read(path); });
    std::remove(path.c_str());
    return e;
  };
  EXPECT_THROW(Polygon2::read("/nonexistent/pdm/polygon.txt"), pdm::io_error);
  EXPECT_NE(err("three", "0 0\n1 0\n1 1 5\n").find("line 3"), std::string::npos);
  EXPECT_NE(err("word", "0 0\n1 zero\n1 1\n").find("line 2"), std::string::npos);
  EXPECT_NE(err("one", "0 0\n1 0\n\n\n7\n").find("line 5"), std::string::npos);
  EXPECT_NE(err("nan", "0 0\nnan 0\n1 1\n").find("line 2"), std::string::npos);
  EXPECT_NE(err("inf", "0 0\n1 0\n1 inf\n").find("line 3"), std::string::npos);
  EXPECT_NE(err("trail", "0 0\n1 0x\n1 1\n").find("line 2"), std::string::npos);
  EXPECT_NE(err("empty", "# nothing\n\n").find("no rings"), std::string::npos);
  // Geometric errors name the ring and its lines.
  const std::string bow = err("bow", "0 0\n4 0\n4 4\n0 4\n\n1 1\n2 2\n2 1\n1 2\n");
  EXPECT_NE(bow.find("ring 1"), std::string::npos) << bow;
  EXPECT_NE(bow.find("lines 6-9"), std::string::npos) << bow;
  EXPECT_NE(bow.find("self-intersect"), std::string::npos) << bow;
  const std::string two = err("two", "0 0\n1 0\n\n");
  EXPECT_NE(two.find("lines 1-2"), std::string::npos) << two;
  {
    const std::string path = write_temp("bowtype", "0 0\n2 1\n2 0\n0 1.5\n");
    EXPECT_THROW(Polygon2::read(path), pdm::invalid_input);
    std::remove(path.c_str());
    const std::string bad = write_temp("badtype", "0 0\n2 x\n");
    EXPECT_THROW(Polygon2::read(bad), pdm::io_error);
    std::remove(bad.c_str());
  }
}

// -------------------------------------------------------------- diagrams

TEST(Polygon2, DiagramInLShapeMatchesBruteForce) {
  std::mt19937 rng(31);
  const Polygon2 dom(l_shape());
  const V2 moment = rect_moment({{0, 2, 0, 1, 1}, {0, 1, 1, 2, 1}});
  for (int trial = 0; trial < 3; ++trial) {
    auto q = random_sites_in(dom, 30, rng);
    std::vector<double> w(q.size(), 0.0);
    std::uniform_real_distribution<double> uw(-0.02, 0.02);
    if (trial > 0)
      for (auto& x : w) x = uw(rng);
    pdm::PowerDiagram<2> pd(dom, q, w);
    pdm_test::expect_identities<2>(pd, 3, moment, 2);
    compare_with_brute_force(pd, l_shape(), 2);
  }
}

TEST(Polygon2, GridInLShapeHasSquareCells) {
  // Cocircular grid; cell edges end exactly at the reflex corner.
  const Polygon2 dom(l_shape());
  pdm::PointList<2> q;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const V2 x(0.25 + 0.5 * i, 0.25 + 0.5 * j);
      if (dom.contains(x)) q.push_back(x);
    }
  ASSERT_EQ(q.size(), 12u);
  pdm::PowerDiagram<2> pd(dom, q);
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    EXPECT_NEAR(pd.volume(i), 0.25, 1e-14) << i;
    EXPECT_LE((pd.centroid(i) - pd.site(i)).norm(), 1e-14) << i;
    // ∫ over a square of side s centred on the site of |x - q|² = s⁴/6
    EXPECT_NEAR(pd.second_moment(i), std::pow(0.5, 4) / 6, 1e-15) << i;
  }
  double boundary = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) boundary += pd.boundary_area(i);
  EXPECT_NEAR(boundary, 8, 1e-13);
  double facets = 0;
  for (const auto& f : pd.facets()) {
    EXPECT_NEAR(f.area, 0.5, 1e-14) << f.i << " " << f.j;
    EXPECT_NEAR(f.length, 0.5, 1e-15);
    facets += f.area;
  }
  // Interior grid lines inside the L: 2 horizontal lines of length 2/1.5/1 ...
  // counted directly: 12 cells × 4 sides = 48 half-edges, 16 on ∂Ω.
  EXPECT_NEAR(facets, (48 - 16) / 2 * 0.5, 1e-13);
  pdm_test::expect_identities<2>(pd, 3, rect_moment({{0, 2, 0, 1, 1}, {0, 1, 1, 2, 1}}), 2);
}

TEST(Polygon2, DiagramWithHoleMatchesBruteForceAndAnalyticCell) {
  const Polygon2 dom(square_with_hole());
  const double area = 9 - 1 * 1.4;
  const V2 moment = rect_moment({{0, 3, 0, 3, 1}, {1, 2, 0.8, 2.2, -1}});
  // Two sites: the bisector x = 2.25 leaves the whole hole inside cell 0.
  {
    pdm::PointList<2> q = {{2, 2.5}, {2.5, 2.5}};  // above the hole
    pdm::PowerDiagram<2> pd(dom, q);
    EXPECT_NEAR(pd.volume(0), 2.25 * 3 - 1.4, 1e-13);
    EXPECT_NEAR(pd.volume(1), 0.75 * 3, 1e-13);
    ASSERT_EQ(pd.facets().size(), 1u);
    EXPECT_NEAR(pd.facets()[0].area, 3, 1e-13);
    EXPECT_NEAR(pd.boundary_area(0), 2.25 * 2 + 3 + 2 * 1 + 2 * 1.4, 1e-13);  // outer + hole perimeter
    const auto [poly, labels] = pd.cell_polygon(0);
    std::vector<pdm::Index> l(labels);
    for (auto& x : l)
      if (x >= pd.size()) x = -1;
    const auto m = dom.clip_cell_measures(pd.site(0), poly, l);
    EXPECT_EQ(m.pieces, 1);
    EXPECT_EQ(m.holes, 1);
    pdm_test::expect_identities<2>(pd, area, moment, 3);
  }
  std::mt19937 rng(32);
  for (int trial = 0; trial < 2; ++trial) {
    auto q = random_sites_in(dom, 35, rng);
    std::vector<double> w(q.size(), 0.0);
    std::uniform_real_distribution<double> uw(-0.05, 0.05);
    if (trial)
      for (auto& x : w) x = uw(rng);
    pdm::PowerDiagram<2> pd(dom, q, w);
    pdm_test::expect_identities<2>(pd, area, moment, 3);
    compare_with_brute_force(pd, square_with_hole(), 3);
  }
}

TEST(Polygon2, CombSplitsACellInTwo) {
  const Polygon2 dom(comb());
  const double area = 5 + 3 * 3;
  const V2 moment = rect_moment({{0, 5, 0, 1, 1}, {0, 1, 1, 4, 1}, {2, 3, 1, 4, 1}, {4, 5, 1, 4, 1}});
  pdm::PointList<2> q = {{0.5, 3.9}, {4.5, 3.9}, {2.5, 0.2}};
  pdm::PowerDiagram<2> pd(dom, q);
  // Cell 0 = {x < 2.5, closer to site 0 than to site 2}: the top of the left
  // tooth and the top-left of the middle tooth, separated by the gap.
  const auto [poly, labels] = pd.cell_polygon(0);
  std::vector<pdm::Index> l(labels);
  for (auto& x : l)
    if (x >= pd.size()) x = -1;
  const auto m = dom.clip_cell_measures(pd.site(0), poly, l);
  EXPECT_EQ(m.pieces, 2);
  EXPECT_NEAR(m.area, pd.volume(0), 1e-15);
  pdm_test::expect_identities<2>(pd, area, moment, 5);
  compare_with_brute_force(pd, comb(), 5);
  // Facet 0-1 is the part of x = 2.5 in the middle tooth above the 0/2 bisector.
  for (const auto& f : pd.facets())
    if (f.i == 0 && f.j == 1) {
      // bisector of sites 0 and 2 at x = 2.5: 3.7 (y - 2.05) = 2 (x - 1.5)
      EXPECT_NEAR(f.area, 4 - (2.05 + 2.0 / 3.7), 1e-13);
    }
  std::mt19937 rng(33);
  for (int trial = 0; trial < 2; ++trial) {
    auto r = random_sites_in(dom, 40, rng);
    std::vector<double> w(r.size(), 0.0);
    std::uniform_real_distribution<double> uw(0, 0.1);
    if (trial)
      for (auto& x : w) x = uw(rng);
    pdm::PowerDiagram<2> pr(dom, r, w);
    pdm_test::expect_identities<2>(pr, area, moment, 5);
    compare_with_brute_force(pr, comb(), 5);
  }
}

TEST(Polygon2, BisectorAlongAnEdgeOfTheDomain) {
  // Sites 0 (left tooth) and 1 (right tooth, weight 2): their bisector is
  // x = 1, which is also the left tooth's right edge for y in [1, 3]. Only the
  // part in the base (y in [0, 1]) separates the two cells inside Ω.
  const Rings u = {{V2(0, 0), V2(3, 0), V2(3, 3), V2(2, 3), V2(2, 1), V2(1, 1), V2(1, 3), V2(0, 3)}};
  const Polygon2 dom(u);
  pdm::PointList<2> q = {{0.5, 2}, {2.5, 2}};
  pdm::PowerDiagram<2> pd(dom, q, std::vector<double>{0, 2});
  EXPECT_NEAR(pd.volume(0), 3, 1e-13);
  EXPECT_NEAR(pd.volume(1), 4, 1e-13);
  ASSERT_EQ(pd.facets().size(), 1u);
  EXPECT_NEAR(pd.facets()[0].area, 1, 1e-12);
  EXPECT_NEAR(pd.boundary_area(0), 3 + 1 + 1 + 2, 1e-12);
  pdm_test::expect_identities<2>(pd, 7, rect_moment({{0, 3, 0, 1, 1}, {0, 1, 1, 3, 1}, {2, 3, 1, 3, 1}}), 3);
}

TEST(Polygon2, WeightedWithHiddenSites) {
  std::mt19937 rng(34);
  const Polygon2 dom(square_with_hole());
  const double area = 9 - 1.4;
  const V2 moment = rect_moment({{0, 3, 0, 3, 1}, {1, 2, 0.8, 2.2, -1}});
  auto q = random_sites_in(dom, 40, rng);
  std::vector<double> w(q.size());
  std::uniform_real_distribution<double> uw(0, 0.6);
  for (auto& x : w) x = uw(rng);
  pdm::PowerDiagram<2> pd(dom, q, w);
  int hidden = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) hidden += pd.is_hidden(i);
  EXPECT_GT(hidden, 3);
  pdm_test::expect_identities<2>(pd, area, moment, 3);
  compare_with_brute_force(pd, square_with_hole(), 3);
}

TEST(Polygon2, CellEntirelyInAHoleIsHidden) {
  // Site 0 at (0.9, 1.5) is in Ω, but the weight of site 1 pushes its power
  // cell to x in [1.05, 1.7], between the lines y = 0.5x + 0.3 and 2.7 - 0.5x:
  // inside the hole [1,2]×[0.8,2.2].
  const Polygon2 dom(square_with_hole());
  pdm::PointList<2> q = {{0.9, 1.5}, {0.3, 1.5}, {2.5, 1.5}, {1.5, 0.3}, {1.5, 2.7}};
  std::vector<double> w = {0, 0.54, 0, 0, 0};
  pdm::PowerDiagram<2> pd(dom, q, w);
  EXPECT_TRUE(pd.is_hidden(0));
  EXPECT_EQ(pd.volume(0), 0);
  for (const auto& f : pd.facets()) EXPECT_NE(f.i, 0);
  pdm_test::expect_identities<2>(pd, 9 - 1.4, rect_moment({{0, 3, 0, 3, 1}, {1, 2, 0.8, 2.2, -1}}), 3);
  compare_with_brute_force(pd, square_with_hole(), 3);
}

TEST(Polygon2, FacetsMatchWeightDerivatives) {
  std::mt19937 rng(35);
  const Polygon2 dom(comb());
  auto q = random_sites_in(dom, 14, rng);
  std::vector<double> w(q.size());
  std::uniform_real_distribution<double> uw(-0.1, 0.1);
  for (auto& x : w) x = uw(rng);
  pdm_test::expect_facets_match_weight_derivatives<2>(pdm::PowerDiagram<2>(dom, q, w), 1e-6);
}

TEST(Polygon2, SitesInAHoleOrOutsideAreRejected) {
  const Polygon2 dom(square_with_hole());
  pdm::PointList<2> in_hole = {{0.5, 0.5}, {1.5, 1.5}};
  const std::string e = error_of([&] { pdm::PowerDiagram<2> pd(dom, in_hole); });
  EXPECT_NE(e.find("site 1"), std::string::npos) << e;
  EXPECT_THROW(pdm::PowerDiagram<2>(dom, in_hole), pdm::invalid_input);
  const Polygon2 l(l_shape());
  pdm::PointList<2> outside = {{0.5, 0.5}, {1.5, 1.5}};
  EXPECT_THROW(pdm::PowerDiagram<2>(l, outside), pdm::invalid_input);
  pdm::PointList<2> on_box = {{0.5, 0.5}, {0, 1.5}};
  EXPECT_THROW(pdm::PowerDiagram<2>(l, on_box), pdm::invalid_input);
  // set_sites validates too.
  pdm::PointList<2> ok = {{0.5, 0.5}, {0.5, 1.5}};
  pdm::PowerDiagram<2> pd(l, ok);
  EXPECT_THROW(pd.set_sites(outside), pdm::invalid_input);
}

}  // namespace
