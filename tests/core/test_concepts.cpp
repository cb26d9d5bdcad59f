// The concepts of core/concepts.hpp (pages in concepts/*.md): for each, a
// minimal archetype that must model it, near-miss types that must not, and
// the table of pdm's models. Everything is checked at compile time; the
// runtime tests only exercise the archetypes through generic code.
#include <gtest/gtest.h>

#include <span>
#include <string>
#include <vector>

#include "pdm/core/concepts.hpp"
#include "pdm/density/cell_geometry.hpp"
#include "pdm/domain/box.hpp"
#include "pdm/domain/convex_polytope.hpp"
#include "pdm/domain/periodic_box.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/surface/weighted_triangulation.hpp"

namespace archetype {

using pdm::Index;
template <int D>
using Vec = pdm::Vec<D>;

// ------------------------------------------------------------------ Domain
struct Domain2 {
  static constexpr int dimension = 2;
  static constexpr bool is_periodic = false;
  using Scalar = double;
  bool contains(const Vec<2>&) const { return true; }
  double volume() const { return 1; }
  Vec<2> lower() const { return Vec<2>::Zero(); }
  Vec<2> upper() const { return Vec<2>::Ones(); }
};
struct Bounded2 : Domain2 {
  std::vector<pdm::HalfSpace<2>> halfspaces() const { return {}; }
};
struct Periodic2 : Domain2 {
  static constexpr bool is_periodic = true;
  Vec<2> period() const { return Vec<2>::Ones(); }
  Vec<2> wrap(const Vec<2>& x) const { return x; }
  Vec<2> displacement(const Vec<2>& a, const Vec<2>& b) const { return b - a; }
};

// near misses
struct DomainNoContains {
  static constexpr int dimension = 2;
  static constexpr bool is_periodic = false;
  using Scalar = double;
  double volume() const { return 1; }
  Vec<2> lower() const { return Vec<2>::Zero(); }
  Vec<2> upper() const { return Vec<2>::Ones(); }
};
struct DomainContainsReturnsInt : Domain2 {
  int contains(const Vec<2>&) const { return 1; }
};
struct DomainWrongDimensionBounds : Domain2 {
  Vec<3> lower() const { return Vec<3>::Zero(); }  // Eigen would "convert" it: VectorOf rejects it
};
struct DomainVolumeIsText : Domain2 {
  std::string volume() const { return "one"; }
};
struct DomainNoPeriodicFlag {
  static constexpr int dimension = 2;
  using Scalar = double;
  bool contains(const Vec<2>&) const { return true; }
  double volume() const { return 1; }
  Vec<2> lower() const { return Vec<2>::Zero(); }
  Vec<2> upper() const { return Vec<2>::Ones(); }
};
struct DomainNoScalar {
  static constexpr int dimension = 2;
  static constexpr bool is_periodic = false;
  bool contains(const Vec<2>&) const { return true; }
  double volume() const { return 1; }
  Vec<2> lower() const { return Vec<2>::Zero(); }
  Vec<2> upper() const { return Vec<2>::Ones(); }
};
struct PeriodicWithoutPeriod : Domain2 {
  static constexpr bool is_periodic = true;
};
struct BoundedButPeriodic : Periodic2 {
  std::vector<pdm::HalfSpace<2>> halfspaces() const { return {}; }
};
struct BoundedWrongPlanes : Domain2 {
  std::vector<pdm::HalfSpace<3>> halfspaces() const { return {}; }
};

// ------------------------------------------------------------------ Complex
// Two sites on a segment of the plane sharing one facet.
struct Complex2 {
  static constexpr int dimension = 2;
  using Scalar = double;
  std::vector<pdm::Facet<2>> facets_ = {{0, 1, 1.0, 0.5, Vec<2>(0.5, 0.5), Vec<2>::Zero()}};
  Index size() const { return 2; }
  Vec<2> site(Index i) const { return Vec<2>(0.25 + 0.5 * double(i), 0.5); }
  double weight(Index) const { return 0; }
  double volume(Index) const { return 0.5; }
  bool is_hidden(Index) const { return false; }
  std::span<const pdm::Facet<2>> facets() const { return facets_; }
};
struct Embedded2 : Complex2 {
  Vec<2> centroid(Index i) const { return site(i); }
  double second_moment(Index) const { return 1.0 / 96 + 1.0 / 24; }
  double boundary_area(Index) const { return 2; }
  Vec<2> boundary_centroid(Index i) const { return site(i); }
  Vec<2> boundary_normal_integral(Index i) const { return Vec<2>(i ? 1 : -1, 0); }
};
struct Mutable2 : Complex2 {
  void set_weights(std::span<const double>) {}
  void update() {}
};
struct Movable2 : Mutable2 {
  void set_sites(std::span<const Vec<2>>) {}
};

// optional hooks
struct Ordered2 : Mutable2 {
  std::vector<Index> order_ = {1, 0};  // also its own inverse
  std::span<const Index> spatial_order() const { return order_; }
  std::span<const Index> spatial_rank() const { return order_; }
};
struct Trial2 : Mutable2 {
  bool update_unless_hidden() { return true; }
};
struct Witness2 : Mutable2 {
  struct Witness {
    double step = 1;
  };
  Witness first_hiding(std::span<const double>) const { return {}; }
  bool hidden_by(const Witness&) const { return false; }
};

// near misses
struct ComplexNoWeight {
  static constexpr int dimension = 2;
  using Scalar = double;
  Index size() const { return 0; }
  Vec<2> site(Index) const { return Vec<2>::Zero(); }
  double volume(Index) const { return 0; }
  bool is_hidden(Index) const { return false; }
  std::span<const pdm::Facet<2>> facets() const { return {}; }
};
struct ComplexHiddenIsInt : Complex2 {
  int is_hidden(Index) const { return 0; }
};
struct ComplexWrongFacetDimension : Complex2 {
  std::span<const pdm::Facet<3>> facets() const { return {}; }
};
struct ComplexWrongSiteDimension : Complex2 {
  Vec<3> site(Index) const { return Vec<3>::Zero(); }
};
struct ComplexSizeIsText : Complex2 {
  std::string size() const { return "two"; }
};
struct EmbeddedNoNormalIntegral : Complex2 {
  Vec<2> centroid(Index i) const { return site(i); }
  double second_moment(Index) const { return 0; }
  double boundary_area(Index) const { return 0; }
  Vec<2> boundary_centroid(Index i) const { return site(i); }
};
struct EmbeddedCentroidWrongDimension : Embedded2 {
  Vec<3> centroid(Index) const { return Vec<3>::Zero(); }
};
struct MutableNoUpdate : Complex2 {
  void set_weights(std::span<const double>) {}
};
struct MutableWeightsByVectorRef : Complex2 {  // cannot take a span
  void set_weights(std::vector<double>&) {}
  void update() {}
};
struct MovableWrongSiteDimension : Mutable2 {
  void set_sites(std::span<const Vec<3>>) {}
};
struct MovableNotMutable : Complex2 {  // set_sites alone does not make a MovableComplex
  void set_sites(std::span<const Vec<2>>) {}
  void update() {}
};


// near misses of the hooks: part of a hook makes a type no Complex at all
struct OrderWithoutRank : Mutable2 {
  std::vector<Index> order_ = {1, 0};
  std::span<const Index> spatial_order() const { return order_; }
};
struct RankWithoutOrder : Mutable2 {
  std::vector<Index> rank_ = {1, 0};
  std::span<const Index> spatial_rank() const { return rank_; }
};
struct OrderOfDoubles : Mutable2 {
  std::vector<double> order_ = {1, 0};
  std::vector<Index> rank_ = {1, 0};
  const std::vector<double>& spatial_order() const { return order_; }
  std::span<const Index> spatial_rank() const { return rank_; }
};
struct TrialReturnsInt : Mutable2 {
  int update_unless_hidden() { return 1; }
};
struct TrialWithoutMutation : Complex2 {  // a Complex, but nothing to update
  bool update_unless_hidden() { return true; }
};
struct WitnessWithoutHiddenBy : Mutable2 {
  struct Witness {
    double step = 1;
  };
  Witness first_hiding(std::span<const double>) const { return {}; }
};
struct HiddenByWithoutWitness : Mutable2 {
  bool hidden_by(int) const { return false; }
};
struct WitnessWithoutStep : Mutable2 {
  struct Witness {};
  Witness first_hiding(std::span<const double>) const { return {}; }
  bool hidden_by(const Witness&) const { return false; }
};
struct HiddenByOtherWitness : Mutable2 {
  struct Witness {
    double step = 1;
  };
  Witness first_hiding(std::span<const double>) const { return {}; }
  bool hidden_by(int) const { return false; }
};
struct WitnessWithoutMutation : Complex2 {
  struct Witness {
    double step = 1;
  };
  Witness first_hiding(std::span<const double>) const { return {}; }
  bool hidden_by(const Witness&) const { return false; }
};

}  // namespace archetype

using namespace archetype;

// ---- archetypes model their concepts
static_assert(pdm::Domain<Domain2>);
static_assert(pdm::BoundedDomain<Bounded2>);
static_assert(pdm::PeriodicDomain<Periodic2>);
static_assert(pdm::Complex<Complex2>);
static_assert(pdm::EmbeddedComplex<Embedded2>);
static_assert(pdm::MutableComplex<Mutable2>);
static_assert(pdm::MovableComplex<Movable2>);
static_assert(pdm::SpatiallyOrderedComplex<Ordered2>);
static_assert(pdm::TrialUpdatableComplex<Trial2>);
static_assert(pdm::HidingWitness<Witness2>);

// ---- near misses do not
static_assert(!pdm::Domain<DomainNoContains>);
static_assert(!pdm::Domain<DomainContainsReturnsInt>);
static_assert(!pdm::Domain<DomainWrongDimensionBounds>);
static_assert(!pdm::Domain<DomainVolumeIsText>);
static_assert(!pdm::Domain<DomainNoPeriodicFlag>);
static_assert(!pdm::Domain<DomainNoScalar>);
static_assert(!pdm::Domain<int>);
static_assert(!pdm::BoundedDomain<Domain2>);  // no halfspaces()
static_assert(!pdm::BoundedDomain<BoundedButPeriodic>);
static_assert(!pdm::BoundedDomain<BoundedWrongPlanes>);
static_assert(!pdm::PeriodicDomain<Domain2>);  // not periodic
static_assert(!pdm::PeriodicDomain<PeriodicWithoutPeriod>);

static_assert(!pdm::Complex<ComplexNoWeight>);
static_assert(!pdm::Complex<ComplexHiddenIsInt>);
static_assert(!pdm::Complex<ComplexWrongFacetDimension>);
static_assert(!pdm::Complex<ComplexWrongSiteDimension>);
static_assert(!pdm::Complex<ComplexSizeIsText>);
static_assert(!pdm::Complex<Domain2>);
static_assert(!pdm::EmbeddedComplex<Complex2>);
static_assert(!pdm::EmbeddedComplex<EmbeddedNoNormalIntegral>);
static_assert(!pdm::EmbeddedComplex<EmbeddedCentroidWrongDimension>);
static_assert(!pdm::MutableComplex<Complex2>);
static_assert(!pdm::MutableComplex<MutableNoUpdate>);
static_assert(!pdm::MutableComplex<MutableWeightsByVectorRef>);
static_assert(!pdm::MutableComplex<const Mutable2>);  // mutation needs a non-const object
static_assert(!pdm::MovableComplex<Mutable2>);
static_assert(!pdm::MovableComplex<MovableWrongSiteDimension>);
static_assert(!pdm::MovableComplex<MovableNotMutable>);

static_assert(!pdm::SpatiallyOrderedComplex<Mutable2> && !pdm::TrialUpdatableComplex<Mutable2> &&
              !pdm::HidingWitness<Mutable2>);  // hooks are optional
static_assert(!pdm::Complex<OrderWithoutRank> && !pdm::SpatiallyOrderedComplex<OrderWithoutRank>);
static_assert(!pdm::Complex<RankWithoutOrder> && !pdm::SpatiallyOrderedComplex<RankWithoutOrder>);
static_assert(!pdm::Complex<OrderOfDoubles> && !pdm::SpatiallyOrderedComplex<OrderOfDoubles>);
static_assert(!pdm::Complex<TrialReturnsInt> && !pdm::TrialUpdatableComplex<TrialReturnsInt>);
static_assert(pdm::Complex<TrialWithoutMutation> && !pdm::TrialUpdatableComplex<TrialWithoutMutation>);
static_assert(!pdm::Complex<WitnessWithoutHiddenBy> && !pdm::HidingWitness<WitnessWithoutHiddenBy>);
static_assert(!pdm::Complex<HiddenByWithoutWitness> && !pdm::HidingWitness<HiddenByWithoutWitness>);
static_assert(!pdm::Complex<WitnessWithoutStep> && !pdm::HidingWitness<WitnessWithoutStep>);
static_assert(!pdm::Complex<HiddenByOtherWitness> && !pdm::HidingWitness<HiddenByOtherWitness>);
static_assert(pdm::Complex<WitnessWithoutMutation> && !pdm::HidingWitness<WitnessWithoutMutation>);

// ---- the models of pdm
static_assert(pdm::BoundedDomain<pdm::Box<2>> && pdm::BoundedDomain<pdm::Box<3>> && pdm::BoundedDomain<pdm::Box<4>> &&
              pdm::BoundedDomain<pdm::Box<5>>);
static_assert(pdm::PeriodicDomain<pdm::PeriodicBox<2>> && pdm::PeriodicDomain<pdm::PeriodicBox<3>> &&
              pdm::PeriodicDomain<pdm::PeriodicBox<4>>);
static_assert(pdm::BoundedDomain<pdm::ConvexPolytope<2>> && pdm::BoundedDomain<pdm::ConvexPolytope<3>>);
static_assert(!pdm::PeriodicDomain<pdm::Box<3>> && !pdm::BoundedDomain<pdm::PeriodicBox<3>>);
static_assert(pdm::Domain<pdm::Box<3, float>>);

static_assert(pdm::MovableComplex<pdm::PowerDiagram<2>> && pdm::EmbeddedComplex<pdm::PowerDiagram<2>>);
static_assert(pdm::MovableComplex<pdm::PowerDiagram<3>> && pdm::EmbeddedComplex<pdm::PowerDiagram<3>>);
static_assert(pdm::MovableComplex<pdm::PowerDiagram<4>> && pdm::EmbeddedComplex<pdm::PowerDiagram<4>>);
static_assert(pdm::MovableComplex<pdm::PowerDiagram<5>> && pdm::EmbeddedComplex<pdm::PowerDiagram<5>>);
// The cell geometry that density integration uses (density/cell_geometry.hpp).
static_assert(pdm::PolygonalCells<pdm::PowerDiagram<2>> && pdm::SimplicialCells<pdm::PowerDiagram<3>> &&
              !pdm::PolygonalCells<pdm::PowerDiagram<3>> && pdm::SimplicialCells<pdm::PowerDiagram<5>>);
// A weighted triangulation of a surface: weights change, its dual cells are not flat.
static_assert(pdm::MutableComplex<pdm::WeightedTriangulation<>> && !pdm::EmbeddedComplex<pdm::WeightedTriangulation<>>);
// The optional hooks of power diagrams (the hiding witness exists in 2D).
static_assert(pdm::SpatiallyOrderedComplex<pdm::PowerDiagram<2>> && pdm::SpatiallyOrderedComplex<pdm::PowerDiagram<3>>);
static_assert(pdm::TrialUpdatableComplex<pdm::PowerDiagram<2>> && pdm::TrialUpdatableComplex<pdm::PowerDiagram<3>>);
static_assert(pdm::HidingWitness<pdm::PowerDiagram<2>> && !pdm::HidingWitness<pdm::PowerDiagram<3>>);
static_assert(!pdm::SpatiallyOrderedComplex<pdm::WeightedTriangulation<>> &&
              !pdm::TrialUpdatableComplex<pdm::WeightedTriangulation<>> &&
              !pdm::HidingWitness<pdm::WeightedTriangulation<>>);

// ---- generic code runs on the archetypes
namespace {
template <pdm::Complex C>
double total_volume(const C& c) {
  double v = 0;
  for (pdm::Index i = 0; i < c.size(); ++i) v += c.volume(i);
  return v;
}
template <pdm::Complex C>
double total_facet_area(const C& c) {
  double a = 0;
  pdm::for_each_facet(c, [&](const auto& f) { a += f.area; });
  return a;
}
}  // namespace

TEST(Concepts, GenericCodeRunsOnArchetypeAndModel) {
  EXPECT_EQ(total_volume(Embedded2{}), 1.0);
  EXPECT_EQ(total_facet_area(Embedded2{}), 1.0);
  // the archetype describes the same two cells as the real power diagram
  const pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm::PointList<2>{Vec<2>(0.25, 0.5), Vec<2>(0.75, 0.5)});
  const Embedded2 arch;
  EXPECT_NEAR(total_volume(pd), total_volume(arch), 1e-15);
  EXPECT_NEAR(total_facet_area(pd), total_facet_area(arch), 1e-15);
  for (pdm::Index i = 0; i < 2; ++i) {
    EXPECT_NEAR(pd.second_moment(i), arch.second_moment(i), 1e-15);
    EXPECT_LE((pd.boundary_normal_integral(i) - arch.boundary_normal_integral(i)).norm(), 1e-15);
    EXPECT_NEAR(pd.boundary_area(i), arch.boundary_area(i), 1e-15);
  }
}
