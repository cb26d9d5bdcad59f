// Degenerate but valid inputs: grids (cocircular / cospherical), product
// configurations with closed forms, collinear and coplanar sites, hidden
// sites, weights over many orders of magnitude, one and two sites, periodic
// boxes with large weights and translated sites.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>

#include "support/power_checks.hpp"

using namespace pdm_test;

namespace {

template <int D>
std::array<std::vector<double>, D> zeros_like(const std::array<std::vector<double>, D>& a) {
  std::array<std::vector<double>, D> f;
  for (int d = 0; d < D; ++d) f[d].assign(a[d].size(), 0.0);
  return f;
}
template <int D>
pdm::PowerDiagram<D> diagram_of(const ProductConfig<D>& pc) {
  if (pc.periodic) return pdm::PowerDiagram<D>(pdm::PeriodicBox<D>(pc.lo, pc.hi - pc.lo), sites_of(pc), weights_of(pc));
  return pdm::PowerDiagram<D>(pdm::Box<D>(pc.lo, pc.hi), sites_of(pc), weights_of(pc));
}
std::vector<double> uniform_axis(int m, double lo, double hi) {
  std::vector<double> a;
  for (int k = 0; k < m; ++k) a.push_back(lo + (hi - lo) * (k + 0.5) / m);
  return a;
}

}  // namespace

// ------------------------------------------------------------- grids

TEST(PowerDegenerate, Grid2DCocircular) {
  // 5 x 4 cell centres of a non-square box: every cell a rectangle; the four
  // sites around each interior grid vertex are cocircular.
  const std::array<std::vector<double>, 2> a = {uniform_axis(5, 0, 1.3), uniform_axis(4, -0.2, 0.5)};
  const auto pc = product_config<2>(a, zeros_like<2>(a), V<2>(0, -0.2), V<2>(1.3, 0.5), false);
  const auto pd = diagram_of(pc);
  expect_matches_product<2>(pd, pc);
  expect_divergence_theorem<2>(pd);
  expect_facets_once(pd);
  // axis neighbours only: 2 (interior) to 4 neighbours of positive measure
  for (pdm::Index i = 0; i < pd.size(); ++i) EXPECT_LE(pd.neighbour_count(i), 4);
}

TEST(PowerDegenerate, Grid3DCospherical) {
  const std::array<std::vector<double>, 3> a = {uniform_axis(4, 0, 1), uniform_axis(3, 0, 0.7), uniform_axis(3, 0, 1.1)};
  const auto pc = product_config<3>(a, zeros_like<3>(a), V<3>::Zero(), V<3>(1, 0.7, 1.1), false);
  const auto pd = diagram_of(pc);
  expect_matches_product<3>(pd, pc);
  expect_divergence_theorem<3>(pd);
  for (pdm::Index i = 0; i < pd.size(); ++i) EXPECT_LE(pd.neighbour_count(i), 6);
}

// A cubic grid rotated in space: cospherical up to rounding only, so CGAL's
// exact predicates see slivers (nearly flat, nearly cospherical tetrahedra).
TEST(PowerDegenerate, RotatedGrid3DSlivers) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, V<3>(1, 2, 3).normalized()).toRotationMatrix();
  Points<3> q;
  for (int x = 0; x < 3; ++x)
    for (int y = 0; y < 3; ++y)
      for (int z = 0; z < 3; ++z) q.push_back(V<3>::Constant(0.5) + R * (0.2 * V<3>(x - 1, y - 1, z - 1)));
  const std::vector<double> w(q.size(), 0.0);
  const auto pd = pdm::PowerDiagram<3>(pdm::Box<3>(), pdm::PointList<3>(q.begin(), q.end()), w);
  expect_matches_brute_force<3>(pd, brute_force_cells<3>(q, w, box_planes<3>(V<3>::Zero(), V<3>::Ones())), V<3>::Zero());
  expect_partition<3>(pd, 1.0, V<3>::Constant(0.5));
  expect_divergence_theorem<3>(pd);
  // the central cell is the rotated cube of side 0.2
  EXPECT_NEAR(pd.volume(13), 0.008, 1e-14);
  EXPECT_NEAR(pd.second_moment(13), 0.008 * 3 * 0.04 / 12, 1e-15);
}

TEST(PowerDegenerate, ProductWeights2DAnd3D) {
  {
    const std::array<std::vector<double>, 2> a = {{{0.1, 0.3, 0.45, 0.8}, {0.2, 0.5, 0.9}}};
    const std::array<std::vector<double>, 2> f = {{{0.01, -0.02, 0.005, 0.03}, {0.0, 0.04, -0.03}}};
    const auto pc = product_config<2>(a, f, V<2>::Zero(), V<2>::Ones(), false);
    const auto pd = diagram_of(pc);
    expect_matches_product<2>(pd, pc);
  }
  {
    const std::array<std::vector<double>, 3> a = {{{0.1, 0.5, 0.7}, {0.2, 0.6}, {0.3, 0.4, 0.9}}};
    const std::array<std::vector<double>, 3> f = {{{0.02, -0.01, 0.01}, {0.0, 0.05}, {-0.01, 0.0, 0.02}}};
    const auto pc = product_config<3>(a, f, V<3>::Zero(), V<3>::Ones(), false);
    const auto pd = diagram_of(pc);
    expect_matches_product<3>(pd, pc);
    expect_divergence_theorem<3>(pd);
  }
}

// ------------------------------------------------------------- collinear / coplanar

TEST(PowerDegenerate, CollinearSites2D) {
  // on an axis-parallel line (exactly collinear) and on a slanted one (collinear up to rounding)
  for (int slanted = 0; slanted < 2; ++slanted) {
    Points<2> q;
    std::vector<double> w;
    for (int k = 0; k < 7; ++k) {
      const double t = 0.05 + 0.13 * k;
      q.push_back(slanted ? V<2>(t, 0.1 + 0.8 * t) : V<2>(t, 0.5));
      w.push_back(0.001 * (k % 3));
    }
    const auto pd = pdm::PowerDiagram<2>(pdm::Box<2>(), pdm::PointList<2>(q.begin(), q.end()), w);
    expect_matches_brute_force<2>(pd, brute_force_cells<2>(q, w, box_planes<2>(V<2>::Zero(), V<2>::Ones())), V<2>::Zero());
    expect_partition<2>(pd, 1.0, V<2>::Constant(0.5));
    expect_divergence_theorem<2>(pd);
  }
}

TEST(PowerDegenerate, CollinearAndCoplanarSites3D) {
  for (int kind = 0; kind < 2; ++kind) {
    Points<3> q;
    std::vector<double> w;
    for (int k = 0; k < 6; ++k) {
      const double t = 0.1 + 0.15 * k;
      // kind 0: on the main diagonal; kind 1: on the plane z = 0.3, slanted in x-y
      q.push_back(kind == 0 ? V<3>(t, t, t) : V<3>(t, 0.2 + 0.5 * std::fmod(7.3 * t, 1.0), 0.3));
      w.push_back(0.002 * (k % 2));
    }
    const auto pd = pdm::PowerDiagram<3>(pdm::Box<3>(), pdm::PointList<3>(q.begin(), q.end()), w);
    expect_matches_brute_force<3>(pd, brute_force_cells<3>(q, w, box_planes<3>(V<3>::Zero(), V<3>::Ones())), V<3>::Zero());
    expect_partition<3>(pd, 1.0, V<3>::Constant(0.5));
    expect_divergence_theorem<3>(pd);
  }
}

// ------------------------------------------------------------- hidden sites

template <int D>
void check_hidden_site() {
  // a grid plus one site at a grid-cell corner whose weight is far below its
  // neighbours': its power distance there is 0.5 > the neighbours' (at most
  // D/16), so its power cell is empty
  const int m = D <= 3 ? 3 : 2;
  std::array<std::vector<double>, D> a;
  for (int d = 0; d < D; ++d) a[d] = uniform_axis(m, 0, 1);
  const auto pc = product_config<D>(a, zeros_like<D>(a), V<D>::Zero(), V<D>::Ones(), false);
  auto q = sites_of(pc);
  auto w = weights_of(pc);
  const pdm::Index hidden = pdm::Index(q.size());
  q.push_back(V<D>::Constant(m == 3 ? 2.0 / 3 : 0.5));
  w.push_back(-0.5);
  const auto pd = pdm::PowerDiagram<D>(pdm::Box<D>(), q, w);
  EXPECT_TRUE(pd.is_hidden(hidden));
  EXPECT_EQ(pd.volume(hidden), 0.0);
  EXPECT_EQ(pd.second_moment(hidden), 0.0);
  EXPECT_EQ(pd.neighbour_count(hidden), 0);
  EXPECT_TRUE(pd.centroid(hidden).array().isNaN().all());  // documented: NaN for hidden sites
  for (const auto& f : pd.facets()) EXPECT_TRUE(f.i != hidden && f.j != hidden) << "facet " << f.i << "-" << f.j;
  // the others are exactly the grid's cells
  const auto pd_grid = diagram_of(pc);
  for (pdm::Index i = 0; i < hidden; ++i) EXPECT_NEAR(pd.volume(i), pd_grid.volume(i), 1e-15);
  expect_partition<D>(pd, 1.0, V<D>::Constant(0.5));
  // the reference agrees
  if constexpr (D <= 3) {
    Points<D> qq(q.begin(), q.end());
    expect_matches_brute_force<D>(pd, brute_force_cells<D>(qq, w, box_planes<D>(V<D>::Zero(), V<D>::Ones())), V<D>::Zero());
  }
}
TEST(PowerDegenerate, HiddenSite2D) { check_hidden_site<2>(); }
TEST(PowerDegenerate, HiddenSite3D) { check_hidden_site<3>(); }
TEST(PowerDegenerate, HiddenSite4D) { check_hidden_site<4>(); }

// A site whose power cell is not empty in R^2 but lies outside the box:
// bisector with its neighbour at x = -0.525 (2.6), so its clipped cell is empty.
TEST(PowerDegenerate, CellOutsideTheDomainIsEmpty) {
  Points<2> q = {V<2>(0.45, 0.5), V<2>(0.5, 0.5), V<2>(0.8, 0.3)};
  std::vector<double> w = {0, 0.1, 0.1};
  const auto pd = pdm::PowerDiagram<2>(pdm::Box<2>(), pdm::PointList<2>(q.begin(), q.end()), w);
  EXPECT_EQ(pd.volume(0), 0.0);
  EXPECT_TRUE(pd.is_hidden(0));
  for (const auto& f : pd.facets()) EXPECT_NEAR(f.i == 0 || f.j == 0 ? f.area : 0.0, 0.0, 1e-15);
  expect_partition<2>(pd, 1.0, V<2>::Constant(0.5));
  expect_matches_brute_force<2>(pd, brute_force_cells<2>(q, w, box_planes<2>(V<2>::Zero(), V<2>::Ones())), V<2>::Zero());
}

TEST(PowerDegenerate, ManyHiddenSitesRandom) {
  // strongly spread weights hide a good share of random sites
  std::mt19937_64 rng(31);
  const int n = 40;
  const auto q = random_points<2>(n, V<2>::Zero(), V<2>::Ones(), rng);
  const auto w = random_weights(n, 0.2, rng);
  const auto pd = pdm::PowerDiagram<2>(pdm::Box<2>(), pdm::PointList<2>(q.begin(), q.end()), w);
  int hidden = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) hidden += pd.is_hidden(i);
  EXPECT_GE(hidden, 5);
  expect_matches_brute_force<2>(pd, brute_force_cells<2>(q, w, box_planes<2>(V<2>::Zero(), V<2>::Ones())), V<2>::Zero());
  expect_partition<2>(pd, 1.0, V<2>::Constant(0.5));
  expect_divergence_theorem<2>(pd);
}

// ------------------------------------------------------------- weights

TEST(PowerDegenerate, WeightsOverManyOrdersOfMagnitude) {
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> u(0, 1);
  for (int dim3 = 0; dim3 < 2; ++dim3) {
    const int n = dim3 ? 20 : 30;
    std::vector<double> w(n);
    for (auto& x : w) x = (u(rng) < 0.5 ? -1 : 1) * std::pow(10.0, -14 + 12 * u(rng));  // |w| in [1e-14, 1e-2]
    if (dim3) {
      const auto q = random_points<3>(n, V<3>::Zero(), V<3>::Ones(), rng);
      const auto pd = pdm::PowerDiagram<3>(pdm::Box<3>(), pdm::PointList<3>(q.begin(), q.end()), w);
      expect_matches_brute_force<3>(pd, brute_force_cells<3>(q, w, box_planes<3>(V<3>::Zero(), V<3>::Ones())), V<3>::Zero());
      expect_partition<3>(pd, 1.0, V<3>::Constant(0.5));
    } else {
      const auto q = random_points<2>(n, V<2>::Zero(), V<2>::Ones(), rng);
      const auto pd = pdm::PowerDiagram<2>(pdm::Box<2>(), pdm::PointList<2>(q.begin(), q.end()), w);
      expect_matches_brute_force<2>(pd, brute_force_cells<2>(q, w, box_planes<2>(V<2>::Zero(), V<2>::Ones())), V<2>::Zero());
      expect_partition<2>(pd, 1.0, V<2>::Constant(0.5));
    }
  }
}

// (2.2) is invariant under w_i -> w_i + C: a large common offset changes
// nothing but rounding (weight differences keep ~1e-13 absolute accuracy).
TEST(PowerDegenerate, CommonWeightOffsetIsInvisible) {
  std::mt19937_64 rng(33);
  const int n = 50;
  const auto q = random_points<3>(n, V<3>::Zero(), V<3>::Ones(), rng);
  const auto w = random_weights(n, 0.02, rng);
  std::vector<double> w_big = w, w_neg = w;
  for (auto& x : w_big) x += 1000;
  for (auto& x : w_neg) x -= 1000;
  const pdm::PointList<3> qq(q.begin(), q.end());
  const auto a = pdm::PowerDiagram<3>(pdm::Box<3>(), qq, w);
  for (const auto& ww : {w_big, w_neg}) {
    const auto b = pdm::PowerDiagram<3>(pdm::Box<3>(), qq, ww);
    for (pdm::Index i = 0; i < n; ++i) {
      EXPECT_NEAR(a.volume(i), b.volume(i), 1e-10);
      EXPECT_EQ(a.is_hidden(i), b.is_hidden(i));
    }
  }
}

// ------------------------------------------------------------- one and two sites

template <int D>
void check_single_site() {
  const V<D> lo = V<D>::LinSpaced(-0.5, 0.25), hi = lo + V<D>::LinSpaced(1.0, 2.0);
  const pdm::PointList<D> q = {lo + V<D>::LinSpaced(0.2, 0.7)};
  const auto pd = pdm::PowerDiagram<D>(pdm::Box<D>(lo, hi), q, std::vector<double>{3.5});
  const V<D> ext = hi - lo;
  const double vol = ext.prod();
  EXPECT_NEAR(pd.volume(0), vol, 1e-13 * vol);
  EXPECT_LE((pd.centroid(0) - (lo + hi) / 2).norm(), 1e-13);
  // ∫_box |x - q|^2 = vol Σ_d (ext_d^2/12 + (c_d - q_d)^2)
  const double sm = vol * (ext.squaredNorm() / 12 + ((lo + hi) / 2 - q[0]).squaredNorm());
  EXPECT_NEAR(pd.second_moment(0), sm, 1e-13 * sm);
  EXPECT_TRUE(pd.facets().empty());
  double surface = 0;
  for (int d = 0; d < D; ++d) surface += 2 * vol / ext[d];
  EXPECT_NEAR(pd.boundary_area(0), surface, 1e-13 * surface);
  EXPECT_LE(pd.boundary_normal_integral(0).norm(), 1e-13 * surface);
  EXPECT_LE((pd.boundary_centroid(0) - (lo + hi) / 2).norm(), 1e-13);
}
TEST(PowerDegenerate, SingleSite2D) { check_single_site<2>(); }
TEST(PowerDegenerate, SingleSite3D) { check_single_site<3>(); }
TEST(PowerDegenerate, SingleSite4D) { check_single_site<4>(); }
TEST(PowerDegenerate, SingleSite5D) { check_single_site<5>(); }

TEST(PowerDegenerate, SingleSiteOnTorus) {
  // the cell is the period box centred at the site; its facets are with its own images
  const V<3> L(1, 0.5, 2);
  const pdm::PointList<3> q = {V<3>(0.9, 0.1, 0.3)};
  const auto pd = pdm::PowerDiagram<3>(pdm::PeriodicBox<3>(V<3>::Zero(), L), q);
  ProductConfig<3> pc = product_config<3>({{{0.9}, {0.1}, {0.3}}}, {{{0.0}, {0.0}, {0.0}}}, V<3>::Zero(), L, true);
  expect_matches_product<3>(pd, pc);
  // once per pair of opposite images; the edge and corner images (cospherical) touch with measure 0
  int positive = 0;
  for (const auto& f : pd.facets()) positive += f.area > 1e-12;
  EXPECT_EQ(positive, 3);
  EXPECT_EQ(pd.neighbour_count(0), 6);  // seen from the site: six faces
}

TEST(PowerDegenerate, TwoSitesWeighted) {
  // 2D box: bisector x = 1/2 + (w0 - w1) / (2 l) (2.6), l = 0.5
  for (double dw : {0.0, 0.1, -0.2}) {
    const pdm::PointList<2> q = {V<2>(0.25, 0.3), V<2>(0.75, 0.3)};
    const auto pd = pdm::PowerDiagram<2>(pdm::Box<2>(), q, std::vector<double>{dw, 0.0});
    const double t = 0.5 + dw;
    EXPECT_NEAR(pd.volume(0), t, 1e-15);
    EXPECT_NEAR(pd.volume(1), 1 - t, 1e-15);
    ASSERT_EQ(pd.facets().size(), 1u);
    EXPECT_NEAR(pd.facets()[0].area, 1.0, 1e-15);
    EXPECT_LE((pd.facets()[0].centroid - V<2>(t, 0.5)).norm(), 1e-15);
    EXPECT_NEAR(pd.facets()[0].length, 0.5, 1e-15);
  }
  // two sites on a torus: two facets (the direct one and through the image)
  const std::array<std::vector<double>, 2> a = {{{0.25, 0.75}, {0.5}}};
  const std::array<std::vector<double>, 2> f = {{{0.2, 0.0}, {0.0}}};
  const auto pc = product_config<2>(a, f, V<2>::Zero(), V<2>::Ones(), true);
  EXPECT_NEAR(pc.cells[0].volume, 0.9, 1e-15);  // 0.5 + 2 (w0 - w1)
  expect_matches_product<2>(diagram_of(pc), pc);
}

// ------------------------------------------------------------- periodic

// Large weight differences on the torus (1D cells differing by a factor of
// 40-50 along an axis, cells straddling the box) that still leave every cell
// non-empty: closed form.
TEST(PowerDegenerate, PeriodicLargeWeightsProduct) {
  {
    const std::array<std::vector<double>, 2> a = {{{0.12, 0.44, 0.52, 0.94}, {0.07, 1.24, 1.36}}};
    const std::array<std::vector<double>, 2> f = {{{-0.05, 0.03, 0.08, -0.02}, {-0.07, -0.05, 0.1}}};
    const auto pc = product_config<2>(a, f, V<2>(0, 0), V<2>(1, 1.5), true);
    double vmin = 1, vmax = 0;
    for (const auto& c : pc.cells) vmin = std::min(vmin, c.volume), vmax = std::max(vmax, c.volume);
    EXPECT_GT(vmax / vmin, 1000);
    expect_matches_product<2>(diagram_of(pc), pc);
  }
  {
    const std::array<std::vector<double>, 3> a = {{{0.08, 0.14, 0.81}, {0.1, 0.6}, {0.5}}};
    const std::array<std::vector<double>, 3> f = {{{0.03, 0.07, -0.07}, {0.2, 0.0}, {0.0}}};
    const auto pc = product_config<3>(a, f, V<3>::Zero(), V<3>::Ones(), true);
    const auto pd = diagram_of(pc);
    expect_matches_product<3>(pd, pc);
    expect_divergence_theorem<3>(pd);
  }
}

// Random sites with large weights, w_i = λ cos(2πx) cos(2πy) (λ up to 0.3, a
// cell's squared size is ~1/n), without the sites whose cells the reference
// finds empty (removing a site only grows the others): every cell non-empty,
// volumes spread over orders of magnitude. Against the periodic brute force.
TEST(PowerDegenerate, PeriodicLargeWeightsRandom) {
  std::mt19937_64 rng(34);
  for (int trial = 0; trial < 3; ++trial) {
    const int n0 = 14;
    const auto q0 = random_points<2>(n0, V<2>::Zero(), V<2>::Ones(), rng);
    const double lambda = 0.1 * (trial + 1);
    std::vector<double> w0(n0);
    for (int i = 0; i < n0; ++i) w0[i] = lambda * std::cos(2 * M_PI * q0[i][0]) * std::cos(2 * M_PI * q0[i][1]);
    const auto ref0 = brute_force_periodic_cells<2>(q0, w0, V<2>::Ones());
    Points<2> q;
    std::vector<double> w;
    for (int i = 0; i < n0; ++i)
      if (!ref0[i].empty && ref0[i].volume > 1e-6) q.push_back(q0[i]), w.push_back(w0[i]);
    const int n = int(q.size());
    ASSERT_GE(n, 4);
    const auto ref = brute_force_periodic_cells<2>(q, w, V<2>::Ones());
    double vmin = 1, vmax = 0;
    for (const auto& c : ref) {
      ASSERT_FALSE(c.empty);
      vmin = std::min(vmin, c.volume), vmax = std::max(vmax, c.volume);
    }
    EXPECT_GT(vmax / vmin, 5);
    const auto pd = pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), pdm::PointList<2>(q.begin(), q.end()), w);
    expect_matches_brute_force<2>(pd, ref, V<2>::Ones());
    double total = 0;
    for (pdm::Index i = 0; i < n; ++i) total += pd.volume(i);
    EXPECT_NEAR(total, 1.0, 1e-12);
    expect_divergence_theorem<2>(pd);
  }
}

// Translating every site (then wrapping into the box) moves the diagram
// rigidly: per-site volumes and second moments are unchanged to 1e-12.
template <int D>
void check_translation_invariance(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const V<D> lo = V<D>::Zero(), L = V<D>::LinSpaced(1.0, 1.5);
  const pdm::PeriodicBox<D> box(lo, L);
  const auto q = random_points<D>(n, lo, lo + L, rng);
  const auto w = random_weights(n, 0.5 * std::pow(1.0 / n, 2.0 / D), rng);
  const auto a = pdm::PowerDiagram<D>(box, pdm::PointList<D>(q.begin(), q.end()), w);
  double total = 0;
  for (pdm::Index i = 0; i < n; ++i) total += a.volume(i);
  EXPECT_NEAR(total, L.prod(), 1e-12 * L.prod());
  expect_divergence_theorem<D>(a);
  for (int t = 0; t < 3; ++t) {
    const V<D> shift = random_points<D>(1, -2 * L, 2 * L, rng)[0];
    pdm::PointList<D> moved;
    for (const auto& x : q) moved.push_back(box.wrap(x + shift));
    const auto b = pdm::PowerDiagram<D>(box, moved, w);
    for (pdm::Index i = 0; i < n; ++i) {
      EXPECT_NEAR(a.volume(i), b.volume(i), 1e-12) << "site " << i;
      EXPECT_NEAR(a.second_moment(i), b.second_moment(i), 1e-12) << "site " << i;
      EXPECT_EQ(a.neighbour_count(i), b.neighbour_count(i)) << "site " << i;
      ASSERT_EQ(a.is_hidden(i), b.is_hidden(i)) << "site " << i;
      if (a.is_hidden(i)) continue;
      // centroid relative to the site is a rigid invariant too
      EXPECT_LE(((a.centroid(i) - a.site(i)) - (b.centroid(i) - b.site(i))).norm(), 1e-11);
    }
  }
}
TEST(PowerDegenerate, PeriodicTranslationInvariance2D) { check_translation_invariance<2>(200, 35); }
TEST(PowerDegenerate, PeriodicTranslationInvariance3D) { check_translation_invariance<3>(150, 36); }

// PowerDiagram::appearance: a hidden site given the reported weight minus a
// little stays hidden, plus a little gets a cell (both checked on diagrams
// built from scratch).
TEST(PowerDegenerate, HiddenSitesAppearAtTheReportedWeight) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.05, 0.95), small(0, 1e-3);
  const int n = 400;
  pdm::PointList<2> q(n);
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) q[i] = pdm::Vec<2>(u(rng), u(rng)), w[i] = small(rng);
  for (int i = 0; i < n; i += 8) w[i] = -0.01;  // far below its neighbours: hidden
  const pdm::PowerDiagram<2> pd(pdm::Box<2>(), q, w);
  int checked = 0;
  pdm::Index hint = -1;
  for (int i = 0; i < n; ++i) {
    if (!pd.is_hidden(i)) continue;
    const auto a = pd.appearance(pd.site(i), hint);
    ASSERT_TRUE(a.has_value()) << i;
    hint = a->triangle;
    // away from ∂Ω, where the new cell (around the triangle's power vertex) lies inside Ω
    if (std::abs(q[i][0] - 0.5) > 0.25 || std::abs(q[i][1] - 0.5) > 0.25) continue;
    for (double side : {-1.0, 1.0}) {
      auto moved = w;
      moved[i] = a->weight + side * 1e-8;
      const pdm::PowerDiagram<2> probe(pdm::Box<2>(), q, moved);
      EXPECT_EQ(probe.is_hidden(i), side < 0) << "site " << i << ", threshold " << a->weight << (side < 0 ? " - " : " + ")
                                              << "1e-8";
    }
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

// PowerDiagram::first_hiding: along w + t dw, the step is the least over every
// site and every triangle of its real neighbours that fans its link from the
// neighbour of largest dw, found here from the cell polygons by bisection on
// the exact test; just beyond it the witness's site is hidden (exactly, and
// in a diagram built from scratch), just before it the witness does not hide
// it.
TEST(PowerDegenerate, FirstHidingStepIsTheLeastOverLinkTriangles) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.05, 0.95), small(0, 1e-3);
  std::normal_distribution<double> normal(0, 1e-3);
  const int n = 300;
  pdm::PointList<2> q(n);
  std::vector<double> w(n), dw(n);
  for (int i = 0; i < n; ++i) q[i] = pdm::Vec<2>(u(rng), u(rng)), w[i] = small(rng), dw[i] = normal(rng);
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q, w);
  const auto h = pd.first_hiding(std::span<const double>(dw));
  ASSERT_TRUE(std::isfinite(h.step));
  ASSERT_GT(h.step, 0.0);
  ASSERT_LT(h.step, 1.0);
  auto at = [&](double t) {
    std::vector<double> x(n);
    for (int i = 0; i < n; ++i) x[i] = w[i] + t * dw[i];
    return x;
  };
  std::vector<std::vector<pdm::Index>> links(n);
  for (int i = 0; i < n; ++i)
    if (!pd.is_hidden(i)) links[i] = pd.cell_polygon(i).second;  // the neighbours, counter-clockwise
  double least = std::numeric_limits<double>::infinity();
  int triangles = 0;
  for (int i = 0; i < n; ++i) {
    const auto& link = links[i];
    const std::size_t k = link.size();
    pdm::Index x = -1;  // the apex
    for (pdm::Index v : link)
      if (v < n && (x < 0 || dw[v] > dw[x])) x = v;
    if (x < 0) continue;
    for (std::size_t e = 0; e < k; ++e) {
      const pdm::Index b = link[e], c = link[(e + 1) % k];
      if (b >= n || c >= n || x == b || x == c) continue;
      const pdm::PowerDiagram<2>::HidingWitness witness{0, i, {x, b, c}};
      pd.set_weights(at(1));
      if (!pd.hidden_by(witness)) continue;
      ++triangles;
      double lo = 0, hi = 1;
      for (int it = 0; it < 60; ++it) {
        const double mid = (lo + hi) / 2;
        pd.set_weights(at(mid));
        (pd.hidden_by(witness) ? hi : lo) = mid;
      }
      least = std::min(least, hi);
    }
  }
  EXPECT_GT(triangles, 10);
  EXPECT_NEAR(h.step, least, 1e-9 * least);
  pd.set_weights(at(h.step * (1 + 1e-7)));
  EXPECT_TRUE(pd.hidden_by(h)) << "site " << h.site;
  EXPECT_TRUE(pdm::PowerDiagram<2>(pdm::Box<2>(), q, at(h.step * (1 + 1e-7))).is_hidden(h.site));
  pd.set_weights(at(h.step * (1 - 1e-7)));
  EXPECT_FALSE(pd.hidden_by(h)) << "site " << h.site;
  // after a trial that hid a site and skipped the measures, no witness
  pd.set_weights(at(1));
  ASSERT_FALSE(pd.update_unless_hidden());
  EXPECT_TRUE(std::isinf(pd.first_hiding(std::span<const double>(dw)).step));
  EXPECT_THROW(pd.first_hiding(std::span<const double>(dw).first(n - 1)), pdm::invalid_input);
}
