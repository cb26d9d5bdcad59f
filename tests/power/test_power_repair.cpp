// update() after set_weights alone repairs the 2D triangulation by edge flips
// (detail::flip_to_regular) when it can, and rebuilds otherwise. Either way the
// diagram must be the one built from scratch with the same weights.
#include <gtest/gtest.h>

#include <random>

#include "pdm/solvers/centroidal.hpp"
#include "support/power_checks.hpp"

using namespace pdm_test;
using pdm::Index;

namespace {

/// Every measure of `a` against `b` (built from scratch), to rounding: the
/// two sum the same pieces in different orders.
template <class PD>
void expect_same_diagram(const PD& a, const PD& b, const V<2>& period) {
  ASSERT_EQ(a.size(), b.size());
  const double h = std::sqrt(b.domain_volume() / double(b.size()));  // mean spacing
  const double tol = 1e-12;
  int mismatches = 0;
  for (Index i = 0; i < a.size(); ++i) {
    mismatches += a.is_hidden(i) != b.is_hidden(i);
    mismatches += a.neighbour_count(i) != b.neighbour_count(i);
    mismatches += !(std::abs(a.volume(i) - b.volume(i)) <= tol * h * h);
    mismatches += !(std::abs(a.second_moment(i) - b.second_moment(i)) <= tol * h * h * h * h);
    mismatches += !(std::abs(a.boundary_area(i) - b.boundary_area(i)) <= tol * h);
    mismatches += !((a.boundary_normal_integral(i) - b.boundary_normal_integral(i)).norm() <= tol * h);
    if (!b.is_hidden(i)) mismatches += !((a.centroid(i) - b.centroid(i)).norm() <= tol * h);
  }
  EXPECT_EQ(mismatches, 0) << "per-site measures differ from a fresh build";
  // Facets of positive measure must match; degenerate input (cocircular
  // sites) leaves zero-measure facets that depend on the triangulation.
  const auto fa = facets_by_site<2>(a, period), fb = facets_by_site<2>(b, period);
  int facet_mismatches = 0;
  auto compare = [&](const auto& x, const auto& y, bool centroids) {
    for (Index i = 0; i < a.size(); ++i)
      for (const auto& [key, f] : x[i]) {
        if (!(f.area > tol * h)) continue;
        const auto it = y[i].find(key);
        facet_mismatches += it == y[i].end() || !(std::abs(it->second.area - f.area) <= tol * h) ||
                            (centroids && !((it->second.centroid - f.centroid).norm() <= 1e-10 * h));
      }
  };
  compare(fb, fa, true);
  compare(fa, fb, false);
  EXPECT_EQ(facet_mismatches, 0) << "facets differ from a fresh build";
}

/// From zero weights, perturbations of growing size (in units of h²): small
/// ones are repaired by 2-2 flips, large ones hide sites (3-1 flips), and the
/// return to zero weights brings them back (1-3 insertions); the largest ones
/// move cells across the domain's boundary, which needs new ghosts. With
/// collinear sites (a grid), a hidden site lies on the edge between its
/// neighbours and cannot be put back by a 1-3 insertion: those updates rebuild.
template <class Dom>
void check_repair(const Dom& domain, const pdm::PointList<2>& q, const V<2>& period, std::uint64_t seed,
                  bool collinear_sites = false) {
  const Index n = Index(q.size());
  const double h2 = domain.volume() / double(n);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  pdm::PowerDiagram<2> pd(domain, q);
  int updates = 0, repairs_hiding = 0, repairs_showing = 0;
  Index hidden_before = 0;
  auto update = [&](const std::vector<double>& w, const std::string& what) {
    const std::size_t repaired = pd.repaired_updates();
    pd.set_weights(w);
    pd.update();
    ++updates;
    const pdm::PowerDiagram<2> fresh(domain, q, w);
    SCOPED_TRACE(what);
    expect_same_diagram(pd, fresh, period);
    Index hidden = 0;
    for (Index i = 0; i < n; ++i) hidden += fresh.is_hidden(i);
    if (pd.repaired_updates() > repaired) {
      repairs_hiding += hidden > 0;
      repairs_showing += hidden < hidden_before;
    }
    hidden_before = hidden;
  };
  for (double size : {1e-4, 1e-3, 1e-2, 0.1, 0.3, 1.0, 3.0}) {
    for (int step = 0; step < 3; ++step) {  // a walk: each step repairs the last step's diagram
      std::vector<double> w(pd.weights().begin(), pd.weights().end());
      for (auto& x : w) x += size * h2 * gauss(rng);
      update(w, "perturbation " + std::to_string(size) + " h^2, step " + std::to_string(step));
    }
    update(std::vector<double>(n, 0.0), "back to Voronoi after " + std::to_string(size) + " h^2");
  }
  EXPECT_GE(pd.repaired_updates(), 6u) << "the small perturbations are repaired";
  if (collinear_sites) {
    EXPECT_LT(int(pd.repaired_updates()), updates) << "some updates rebuild";
  } else {
    EXPECT_GT(repairs_hiding, 0) << "repairs that hide sites";
    EXPECT_GT(repairs_showing, 0) << "repairs that bring hidden sites back";
  }
}

/// Uniform sites, at least h/100 from ∂Ω (h the mean spacing). A site at
/// distance d << h from ∂Ω and its mirror make thin triangles whose weighted
/// circumcenters (the cell's vertices on ∂Ω) carry round-off amplified by h/d;
/// the cocircular quadruples of two sites and their mirrors then give a
/// repair and a fresh build different (equally valid) triangles, and the
/// boundary measures differ by more than 1e-12 h (3e-14 at d = 2e-3 h).
pdm::PointList<2> random_sites_in(const pdm::AnyDomain<2>& domain, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double gap = 0.01 * std::sqrt(std::visit([](const auto& d) { return double(d.volume()); }, domain) / n);
  pdm::PointList<2> q;
  while (int(q.size()) < n) {
    const V<2> x(u(rng), u(rng));
    const bool inside = std::visit(
        [&](const auto& d) {
          if constexpr (std::decay_t<decltype(d)>::is_periodic) {
            return d.contains(x);
          } else {
            for (const auto& hs : d.halfspaces())
              if (!(hs.signed_distance(x) < -gap)) return false;
            return d.contains(x);
          }
        },
        domain);
    if (inside) q.push_back(x);
  }
  return q;
}

}  // namespace

TEST(PowerRepair, BoxMatchesAFreshBuildOnBothPaths) {
  const pdm::Box<2> box;
  check_repair(box, random_sites_in(box, 1500, 71), V<2>::Zero(), 72);
}

TEST(PowerRepair, TorusMatchesAFreshBuildOnBothPaths) {
  const pdm::PeriodicBox<2> torus;
  check_repair(torus, random_sites_in(torus, 1500, 73), V<2>(1, 1), 74);
}

TEST(PowerRepair, TriangleMatchesAFreshBuildOnBothPaths) {
  const pdm::ConvexPolytope<2> triangle({{V<2>(-1, 0), 0}, {V<2>(0, -1), 0}, {V<2>(1, 1), 1}});
  check_repair(triangle, random_sites_in(triangle, 1500, 75), V<2>::Zero(), 76);
}

TEST(PowerRepair, CocircularGridMatchesAFreshBuildOnBothPaths) {
  // Zero weights on a grid: every quadrilateral is cocircular, so the first
  // perturbation decides all of them by flips.
  pdm::PointList<2> q;
  for (int a = 0; a < 36; ++a)
    for (int b = 0; b < 36; ++b) q.push_back(V<2>((a + 0.5) / 36, (b + 0.5) / 36));
  check_repair(pdm::Box<2>(), q, V<2>::Zero(), 78, /*collinear_sites=*/true);
}

namespace {
/// Random sites at least h/2 apart (torus distances on a torus): with small
/// weights no site is hidden, so that the repair is possible.
pdm::PointList<2> spaced_sites_in(const pdm::AnyDomain<2>& domain, int n, std::uint64_t seed) {
  const double area = std::visit([](const auto& d) { return double(d.volume()); }, domain);
  const double min_d = 0.5 * std::sqrt(area / n);
  const bool torus = std::visit([](const auto& d) { return std::decay_t<decltype(d)>::is_periodic; }, domain);
  pdm::PointList<2> q;
  for (const auto& x : random_sites_in(domain, 20 * n, seed)) {
    bool far = true;
    for (const auto& y : q) {
      V<2> d = (x - y).cwiseAbs();
      if (torus) d = d.cwiseMin(V<2>::Ones() - d);
      if (d.norm() < min_d) far = false;
    }
    if (far) q.push_back(x);
    if (int(q.size()) == n) break;
  }
  return q;
}

/// Site walks of growing size (in units of h), at fixed random weights: small
/// moves are repaired (the points move with their ghosts, then flips), large
/// ones invert triangles even a sixteenth of the way (neighbours move
/// independently) or move cells across ∂Ω and need the rebuild.
template <class Dom>
void check_moves(const Dom& domain, pdm::PointList<2> q, const V<2>& period, std::uint64_t seed) {
  const Index n = Index(q.size());
  const double h = std::sqrt(domain.volume() / double(n));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  std::vector<double> w(q.size());
  for (auto& x : w) x = 0.01 * h * h * gauss(rng);
  pdm::PowerDiagram<2> pd(domain, q, w);
  const pdm::AnyDomain<2> any(domain);
  std::size_t updates = 0;
  for (double size : {1e-3, 1e-2, 0.03, 0.3, 1.0}) {
    for (int step = 0; step < 3; ++step) {
      for (auto& x : q) {
        pdm::PointList<2> trial{V<2>(x + size * h * V<2>(gauss(rng), gauss(rng)))};
        if (pdm::detail::place_sites(pd, trial)) x = trial[0];  // wrapped on a torus; kept if it left Ω
      }
      pd.set_sites(q);
      pd.update();
      ++updates;
      SCOPED_TRACE("moves of " + std::to_string(size) + " h, step " + std::to_string(step));
      expect_same_diagram(pd, pdm::PowerDiagram<2>(domain, q, w), period);
    }
  }
  EXPECT_GE(pd.repaired_updates(), 4u) << "the small moves are repaired";
  EXPECT_LT(pd.repaired_updates(), updates) << "the large moves rebuild";
}
}  // namespace

TEST(PowerRepair, MovedSitesMatchAFreshBuildOnBothPaths) {
  check_moves(pdm::Box<2>(), spaced_sites_in(pdm::Box<2>(), 1500, 77), V<2>::Zero(), 78);
  check_moves(pdm::PeriodicBox<2>(), spaced_sites_in(pdm::PeriodicBox<2>(), 1500, 79), V<2>(1, 1), 80);
  const pdm::ConvexPolytope<2> triangle({{V<2>(-1, 0), 0}, {V<2>(0, -1), 0}, {V<2>(1, 1), 1}});
  check_moves(triangle, spaced_sites_in(triangle, 1500, 81), V<2>::Zero(), 82);
}

namespace {
/// Lloyd steps from random sites (coherent moves, as in centroidal): the
/// steps that turn triangles over are repaired in stages (flips at a fraction
/// of the way first), and every step matches a fresh build.
template <class Dom>
void check_lloyd_steps(const Dom& domain, const pdm::PointList<2>& q) {
  pdm::PowerDiagram<2> pd(domain, q);
  for (int step = 0; step < 8; ++step) {
    pdm::lloyd_step(pd);
    SCOPED_TRACE("Lloyd step " + std::to_string(step));
    expect_same_diagram(pd, pdm::PowerDiagram<2>(domain, pd.sites()), V<2>::Zero());
  }
  EXPECT_GT(pd.staged_repairs(), 0u) << "Lloyd steps that turn triangles over are repaired in stages";
}
}  // namespace

TEST(PowerRepair, LloydStepsAreRepairedInStagesAndMatchAFreshBuild) {
  check_lloyd_steps(pdm::Box<2>(), random_sites_in(pdm::Box<2>(), 3000, 85));
  const pdm::ConvexPolytope<2> triangle({{V<2>(-1, 0), 0}, {V<2>(0, -1), 0}, {V<2>(1, 1), 1}});
  check_lloyd_steps(triangle, random_sites_in(triangle, 3000, 86));
}

TEST(PowerRepair, CoincidingSitesAreRejectedAndFarMovesRebuild) {
  const pdm::Box<2> box;
  auto q = random_sites_in(box, 200, 83);
  pdm::PowerDiagram<2> pd(box, q);
  const auto before = q;
  q[7] = q[3];
  EXPECT_THROW(pd.set_sites(q), pdm::invalid_input);
  EXPECT_EQ(pd.site(7), before[7]) << "a rejected set_sites keeps the sites";
  q[7] = before[7];
  // A site moved far (across others) rebuilds and matches a fresh build.
  q[7] = V<2>(q[7][0] < 0.5 ? 0.95 : 0.05, q[7][1] < 0.5 ? 0.95 : 0.05);
  pd.set_sites(q);
  const std::size_t repaired = pd.repaired_updates();
  pd.update();
  EXPECT_EQ(pd.repaired_updates(), repaired);
  expect_same_diagram(pd, pdm::PowerDiagram<2>(box, q), V<2>::Zero());
}

namespace {

/// update_unless_hidden() through a sequence of random weights, each state
/// repaired from the last: the same
/// hidden flags as a fresh build, measures only when no site is hidden (then
/// bit for bit those of a twin diagram updated with update() along the same
/// walk), accessors that throw in between, and update() that brings every
/// measure back.
template <class Dom>
void check_update_unless_hidden(const Dom& domain, const pdm::PointList<2>& q, const V<2>& period,
                                std::uint64_t seed) {
  const Index n = Index(q.size());
  const double h2 = domain.volume() / double(n);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  pdm::PowerDiagram<2> pd(domain, q), twin(domain, q);
  int skipped = 0, measured = 0;
  for (double size : {1e-3, 0.3, 1e-3, 3.0, 1e-3, 0.1}) {
    std::vector<double> w(n);
    for (auto& x : w) x = size * h2 * gauss(rng);
    SCOPED_TRACE("perturbation " + std::to_string(size) + " h^2");
    pd.set_weights(w);
    twin.set_weights(w);
    const bool built = pd.update_unless_hidden();
    twin.update();
    const pdm::PowerDiagram<2> fresh(domain, q, w);
    Index hidden = 0;
    for (Index i = 0; i < n; ++i) {
      hidden += fresh.is_hidden(i);
      EXPECT_EQ(pd.is_hidden(i), fresh.is_hidden(i)) << "site " << i;
    }
    EXPECT_EQ(built, hidden == 0);
    if (built) {
      ++measured;
      expect_same_diagram(pd, fresh, period);
      for (Index i = 0; i < n; ++i) EXPECT_EQ(pd.volume(i), twin.volume(i)) << "site " << i;
      EXPECT_EQ(pd.facets().size(), twin.facets().size());
    } else {
      ++skipped;
      EXPECT_THROW((void)pd.volume(0), pdm::numerical_error);
      EXPECT_THROW((void)pd.facets(), pdm::numerical_error);
      EXPECT_THROW((void)pd.centroid(0), pdm::numerical_error);
      EXPECT_THROW((void)pd.cell_polygon(0), pdm::numerical_error);
    }
  }
  EXPECT_GT(skipped, 0);
  EXPECT_GT(measured, 0);
  pd.update();
  expect_same_diagram(pd, pdm::PowerDiagram<2>(domain, q, std::vector<double>(pd.weights().begin(), pd.weights().end())),
                      period);
}

}  // namespace

TEST(PowerRepair, UpdateUnlessHiddenMeasuresOnlyStatesWithoutHiddenSites) {
  const pdm::Box<2> box;
  check_update_unless_hidden(box, random_sites_in(box, 1500, 91), V<2>::Zero(), 92);
  const pdm::PeriodicBox<2> torus;
  check_update_unless_hidden(torus, random_sites_in(torus, 1500, 93), V<2>(1, 1), 94);
}

TEST(PowerRepair, UpdateUnlessHiddenAlwaysMeasuresOnAPolygon) {
  // The L-shape: clipping may hide what the triangulation shows.
  const pdm::Polygon2 l_shape({{V<2>(0, 0), V<2>(2, 0), V<2>(2, 1), V<2>(1, 1), V<2>(1, 2), V<2>(0, 2)}});
  pdm::PointList<2> q;
  std::mt19937_64 rng(95);
  std::uniform_real_distribution<double> u(0.01, 1.99);
  while (q.size() < 400) {
    const V<2> x(u(rng), u(rng));
    if (l_shape.contains(x)) q.push_back(x);
  }
  pdm::PowerDiagram<2> pd(l_shape, q);
  std::normal_distribution<double> gauss(0, 1);
  std::vector<double> w(q.size());
  for (auto& x : w) x = 2.0 * (3.0 / 400) * gauss(rng);  // hides sites
  pd.set_weights(w);
  const bool built = pd.update_unless_hidden();
  const pdm::PowerDiagram<2> fresh(l_shape, q, w);
  Index hidden = 0;
  for (Index i = 0; i < Index(q.size()); ++i) hidden += fresh.is_hidden(i);
  EXPECT_GT(hidden, 0);
  EXPECT_EQ(built, hidden == 0);
  for (Index i = 0; i < Index(q.size()); ++i)  // measured: a repair against a fresh build, to rounding
    EXPECT_NEAR(pd.volume(i), fresh.volume(i), 1e-12 * 3.0 / 400) << "site " << i;
}
