// The domain and cell-piece hooks of the density path (domain/visit.hpp,
// density/cell_geometry.hpp): near-miss types are rejected at compile time;
// a complex whose domain() is a plain domain type (not a std::variant) goes
// through the same density and site-placement code as PowerDiagram and gets
// the same results.
#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <vector>

#include "pdm/density/function.hpp"
#include "pdm/density/image.hpp"
#include "pdm/domain/any_domain.hpp"
#include "pdm/domain/visit.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/centroidal.hpp"
#include "support/solvers_fixtures.hpp"

using pdm::Index;
using P2 = pdm::Vec<2>;

namespace {

// ------------------------------------------------------------ near misses
/// A Domain without is_convex.
struct NoConvexityDomain {
  static constexpr int dimension = 2;
  using Scalar = double;
  static constexpr bool is_periodic = false;
  bool contains(const P2&) const { return true; }
  double volume() const { return 1; }
  P2 lower() const { return P2::Zero(); }
  P2 upper() const { return P2::Ones(); }
};
/// is_convex that is not a constant expression.
struct RuntimeConvexityDomain : NoConvexityDomain {
  static inline bool is_convex = true;
};
/// Says it is not convex but cannot clip a cell (no clip_cell_measures).
struct NonConvexWithoutClipping : NoConvexityDomain {
  static constexpr bool is_convex = false;
  std::vector<pdm::HalfSpace<2>> halfspaces() const { return pdm::Box<2>().halfspaces(); }
};
struct ConstantConvexDomain : NoConvexityDomain {
  static constexpr bool is_convex = true;
};

static_assert(pdm::Domain<NoConvexityDomain> && !pdm::ConvexityAwareDomain<NoConvexityDomain>);
static_assert(!pdm::ConvexityAwareDomain<RuntimeConvexityDomain>);
static_assert(pdm::ConvexityAwareDomain<ConstantConvexDomain>);
static_assert(pdm::ConvexityAwareDomain<NonConvexWithoutClipping> && !pdm::NonConvexDomain<NonConvexWithoutClipping>);
static_assert(pdm::NonConvexDomain<pdm::Polygon2> && !pdm::NonConvexDomain<pdm::Box<2>>);
static_assert(pdm::Box<3>::is_convex && pdm::PeriodicBox<2>::is_convex && pdm::ConvexPolytope<3>::is_convex &&
              !pdm::Polygon2::is_convex);
static_assert(pdm::DomainOf<pdm::AnyDomain<2>> && pdm::DomainOf<pdm::AnyDomain<3>> && pdm::DomainOf<pdm::Box<2>>);
static_assert(!pdm::DomainOf<std::variant<pdm::Box<2>, NoConvexityDomain>>);  // one alternative is a near miss
static_assert(!pdm::DomainOf<int>);
static_assert(pdm::ComplexWithDomain<pdm::PowerDiagram<2>> && pdm::ComplexWithDomain<pdm::PowerDiagram<3>>);
static_assert(pdm::LabelledCellPieces<pdm::PowerDiagram<3>> && pdm::SimplicialCells<pdm::PowerDiagram<3>>);
static_assert(pdm::SpatialPolygonalCells<pdm::PowerDiagram<2>> && !pdm::SpatialPolygonalCells<pdm::PowerDiagram<3>>);

/// PowerDiagram<2>'s Complex, EmbeddedComplex and cell geometry, with
/// domain() as `Dom` (a plain domain type) and hooks chosen by the flags.
template <class Dom, bool with_domain = true, bool with_labels = true>
struct PlainDomainDiagram {
  static constexpr int dimension = 2;
  using Scalar = double;
  const pdm::PowerDiagram<2>& pd;
  Dom dom;
  Index size() const { return pd.size(); }
  const P2& site(Index i) const { return pd.site(i); }
  double weight(Index i) const { return pd.weight(i); }
  double volume(Index i) const { return pd.volume(i); }
  bool is_hidden(Index i) const { return pd.is_hidden(i); }
  auto facets() const { return pd.facets(); }
  P2 centroid(Index i) const { return pd.centroid(i); }
  double second_moment(Index i) const { return pd.second_moment(i); }
  double boundary_area(Index i) const { return pd.boundary_area(i); }
  P2 boundary_centroid(Index i) const { return pd.boundary_centroid(i); }
  P2 boundary_normal_integral(Index i) const { return pd.boundary_normal_integral(i); }
  const Dom& domain() const
    requires with_domain
  {
    return dom;
  }
  Index ghost_origin(Index g) const
    requires with_labels
  {
    return pd.ghost_origin(g);
  }
  P2 extended_point(Index g) const
    requires with_labels
  {
    return pd.extended_point(g);
  }
  template <class Visit>
  void for_each_cell_simplex(Index i, Visit&& visit) const {
    pd.for_each_cell_simplex(i, std::forward<Visit>(visit));
  }
  void cell_polygon(Index i, std::vector<P2>& poly, std::vector<Index>& labels) const {
    pd.cell_polygon(i, poly, labels);
  }
};
using PlainBox = PlainDomainDiagram<pdm::Box<2>>;
static_assert(pdm::ComplexWithDomain<PlainBox> && pdm::SimplicialCells<PlainBox> && pdm::PolygonalCells<PlainBox>);
static_assert(!pdm::SpatiallyOrderedComplex<PlainBox> && !pdm::SpatialPolygonalCells<PlainBox>);
static_assert(!pdm::ComplexWithDomain<PlainDomainDiagram<pdm::Box<2>, false>>);
static_assert(!pdm::ComplexWithDomain<PlainDomainDiagram<NoConvexityDomain>>);  // domain() of a near-miss type
using NoLabels = PlainDomainDiagram<pdm::Box<2>, true, false>;
static_assert(pdm::EmbeddedComplex<NoLabels> && !pdm::LabelledCellPieces<NoLabels> && !pdm::SimplicialCells<NoLabels>);

void expect_same_measures(const pdm::DensityMeasures<2, double>& a, const pdm::DensityMeasures<2, double>& b) {
  ASSERT_EQ(a.mass.size(), b.mass.size());
  ASSERT_EQ(a.facet_mass.size(), b.facet_mass.size());
  for (std::size_t i = 0; i < a.mass.size(); ++i) {
    EXPECT_EQ(a.mass[i], b.mass[i]) << "cell " << i;
    if (b.mass[i] > 0)
      EXPECT_EQ(a.centroid[i], b.centroid[i]) << "cell " << i;
    else  // a hidden site: no centroid (NaN) in both
      EXPECT_EQ(std::isnan(a.centroid[i][0]), std::isnan(b.centroid[i][0])) << "cell " << i;
  }
  for (std::size_t k = 0; k < a.facet_mass.size(); ++k) EXPECT_EQ(a.facet_mass[k], b.facet_mass[k]) << "facet " << k;
}

}  // namespace

TEST(DomainHooks, VisitAndConvexityOfPlainAndVariantDomains) {
  const pdm::AnyDomain<2> polygon = pdm::Polygon2({{P2(0, 0), P2(2, 0), P2(2, 1), P2(1, 1), P2(1, 2), P2(0, 2)}});
  const pdm::AnyDomain<2> box = pdm::Box<2>();
  EXPECT_FALSE(pdm::is_convex(polygon));
  EXPECT_TRUE(pdm::is_convex(box));
  EXPECT_TRUE(pdm::is_convex(pdm::PeriodicBox<2>()));
  EXPECT_FALSE(pdm::is_convex(std::get<pdm::Polygon2>(polygon)));
  // visit_domain calls f with the domain held, for both kinds: the L-shape has area 3
  const auto volume = [](const auto& d) { return double(d.volume()); };
  EXPECT_DOUBLE_EQ(pdm::visit_domain(polygon, volume), 3.0);
  EXPECT_DOUBLE_EQ(pdm::visit_domain(std::get<pdm::Polygon2>(polygon), volume), 3.0);
}

// The function-density measures of a plain-domain model are PowerDiagram's,
// bit for bit (the same cells, taken in the identity order instead of the
// spatial one; each entry is written by one cell), on a box and on a torus
// (where the density is evaluated at the representative).
TEST(DomainHooks, FunctionDensityOnAPlainDomainModel) {
  const auto sites = pdm_test::random_sites<2>(60, 5);
  const auto weights = pdm_test::random_weights(60, 0.002, 6);
  const auto rho = pdm::function_density<2>([](const P2& x) { return 1 + std::sin(6 * x[0]) * x[1]; }, 5);
  {
    const pdm::PowerDiagram<2> pd(pdm::Box<2>(), sites, weights);
    const PlainBox plain{pd, pdm::Box<2>()};
    expect_same_measures(pdm::measure(plain, rho, pdm::MeasureParts::standard),
                         pdm::measure(pd, rho, pdm::MeasureParts::standard));
  }
  {
    const pdm::PeriodicBox<2> torus(P2(0, 0), P2(1, 1));
    const pdm::PowerDiagram<2> pd(torus, sites, weights);
    const PlainDomainDiagram<pdm::PeriodicBox<2>> plain{pd, torus};
    ASSERT_TRUE(pdm::detail::periodic_box_of(plain).has_value());
    expect_same_measures(pdm::measure(plain, rho, pdm::MeasureParts::standard),
                         pdm::measure(pd, rho, pdm::MeasureParts::standard));
  }
}

// Image density: a plain convex domain is measured as the variant one; a
// plain non-convex domain is rejected as the variant one is.
TEST(DomainHooks, ImageDensityOnAPlainDomainModel) {
  const auto sites = pdm_test::random_sites<2>(40, 7);
  std::vector<double> pixels(8 * 8);
  for (std::size_t k = 0; k < pixels.size(); ++k) pixels[k] = 1 + double(k % 5);
  const pdm::ImageDensity image(8, 8, pixels, P2(0, 0), P2(1, 1));
  const pdm::PowerDiagram<2> pd(pdm::Box<2>(), sites);
  const PlainBox plain{pd, pdm::Box<2>()};
  expect_same_measures(pdm::measure(plain, image, pdm::MeasureParts::standard),
                       pdm::measure(pd, image, pdm::MeasureParts::standard));
  const pdm::Polygon2 l_shape({{P2(0, 0), P2(1, 0), P2(1, 0.5), P2(0.5, 0.5), P2(0.5, 1), P2(0, 1)}});
  const PlainDomainDiagram<pdm::Polygon2> non_convex{pd, l_shape};
  EXPECT_THROW(pdm::measure(non_convex, image), pdm::invalid_input);
  const pdm::PowerDiagram<2> variant_non_convex(pdm::AnyDomain<2>(l_shape), pdm_test::random_sites<2>(40, 8, 0.05, 0.45));
  EXPECT_THROW(pdm::measure(variant_non_convex, image), pdm::invalid_input);
}

// The centroidal solver's site placement: the same answers through a plain
// domain as through the diagram's variant (inside, outside, wrapped).
TEST(DomainHooks, SitePlacementOnAPlainDomainModel) {
  const pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(20, 9));
  const PlainBox plain{pd, pdm::Box<2>()};
  for (const P2& x : {P2(0.5, 0.5), P2(1.5, 0.5), P2(0.2, -0.1)}) {
    pdm::PointList<2> a{x}, b{x};
    EXPECT_EQ(pdm::detail::place_sites(plain, a), pdm::detail::place_sites(pd, b)) << x.transpose();
    EXPECT_EQ(pdm::detail::place_sites(plain, a), x == P2(0.5, 0.5));
  }
  const pdm::PeriodicBox<2> torus(P2(0, 0), P2(1, 1));
  const pdm::PowerDiagram<2> pt(torus, pdm_test::random_sites<2>(20, 10));
  const PlainDomainDiagram<pdm::PeriodicBox<2>> plain_torus{pt, torus};
  pdm::PointList<2> a{P2(1.25, -0.5)}, b = a;
  ASSERT_TRUE(pdm::detail::place_sites(plain_torus, a));
  ASSERT_TRUE(pdm::detail::place_sites(pt, b));
  EXPECT_EQ(a[0], b[0]);
  EXPECT_NEAR((a[0] - P2(0.25, 0.5)).norm(), 0, 1e-15);
}
