// PowerDiagram against the independent half-space reference of
// tests/support/brute_force.hpp, on small random weighted inputs (2D, 3D; box,
// convex polytope, torus), plus the w = 0 (Voronoi) case checked against CGAL's
// Delaunay triangulations.
#include <gtest/gtest.h>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <set>

#include "support/power_checks.hpp"

using namespace pdm_test;

namespace {

template <int D>
pdm::PowerDiagram<D> make(const auto& domain, const Points<D>& q, const std::vector<double>& w) {
  return pdm::PowerDiagram<D>(domain, pdm::PointList<D>(q.begin(), q.end()), w);
}

// A hexagon and a cut cube, with the same half-spaces given to pdm and to the reference.
std::vector<Plane<2>> hexagon_planes() {
  std::vector<Plane<2>> p;
  for (int k = 0; k < 6; ++k) {
    const double a = 2 * M_PI * k / 6 + 0.3;
    p.push_back({V<2>(std::cos(a), std::sin(a)), 0.5 + 0.05 * k});
  }
  return p;
}
std::vector<Plane<3>> cut_cube_planes() {
  auto p = box_planes<3>(V<3>::Zero(), V<3>::Ones());
  p.push_back({V<3>(1, 1, 1), 2.4});      // cut the corner (1,1,1)
  p.push_back({V<3>(-1, -1, 0.5), -0.3});  // and a slanted cut near the origin edge
  return p;
}
template <int D>
pdm::ConvexPolytope<D> polytope_of(const std::vector<Plane<D>>& planes) {
  std::vector<pdm::HalfSpace<D>> h;
  for (const auto& p : planes) h.push_back({p.n, p.c});
  return pdm::ConvexPolytope<D>(h);
}
template <int D>
Points<D> points_inside(int n, const std::vector<Plane<D>>& planes, const V<D>& lo, const V<D>& hi, std::mt19937_64& rng) {
  Points<D> out;
  while (int(out.size()) < n) {
    const V<D> x = random_points<D>(1, lo, hi, rng)[0];
    bool inside = true;
    for (const auto& p : planes) inside = inside && p.n.dot(x) < p.c - 1e-3;
    if (inside) out.push_back(x);
  }
  return out;
}

}  // namespace

// The reference itself against closed forms: two sites split the unit square/cube.
TEST(BruteForce, TwoSitesAnalytic) {
  {
    Points<2> q = {V<2>(0.25, 0.5), V<2>(0.75, 0.5)};
    const auto c = brute_force_cells<2>(q, {0, 0}, box_planes<2>(V<2>::Zero(), V<2>::Ones()));
    EXPECT_NEAR(c[0].volume, 0.5, 1e-15);
    EXPECT_NEAR(c[0].second_moment, 1.0 / 96 + 1.0 / 24, 1e-15);
    EXPECT_NEAR(c[0].facet_area(1), 1.0, 1e-15);
    EXPECT_NEAR(c[0].boundary_area, 2.0, 1e-15);
    EXPECT_LE((c[0].boundary_normal - V<2>(-1, 0)).norm(), 1e-15);
    EXPECT_LE((c[1].centroid - V<2>(0.75, 0.5)).norm(), 1e-15);
  }
  {
    // weights move the bisector: x = 1/2 + (w0 - w1) / (2 * 0.5)
    Points<3> q = {V<3>(0.25, 0.5, 0.5), V<3>(0.75, 0.5, 0.5)};
    const auto c = brute_force_cells<3>(q, {0.1, 0}, box_planes<3>(V<3>::Zero(), V<3>::Ones()));
    const double t = 0.6;
    EXPECT_NEAR(c[0].volume, t, 1e-14);
    EXPECT_NEAR(c[1].volume, 1 - t, 1e-14);
    // ∫_0^t (x - 1/4)^2 + t (1/12 + 1/12)
    const double sm = (std::pow(t - 0.25, 3) + std::pow(0.25, 3)) / 3 + t / 6;
    EXPECT_NEAR(c[0].second_moment, sm, 1e-14);
    EXPECT_LE((c[0].centroid - V<3>(t / 2, 0.5, 0.5)).norm(), 1e-14);
    EXPECT_NEAR(c[0].facet_area(1), 1.0, 1e-14);
    EXPECT_LE((c[0].facet(1)->centroid - V<3>(t, 0.5, 0.5)).norm(), 1e-14);
    EXPECT_NEAR(c[1].boundary_area, 1 + 4 * (1 - t), 1e-14);
  }
}

TEST(PowerVsBruteForce, RandomWeighted2DBox) {
  std::mt19937_64 rng(11);
  const auto planes = box_planes<2>(V<2>::Zero(), V<2>::Ones());
  for (int trial = 0; trial < 6; ++trial) {
    const int n = 5 + 4 * trial;
    const auto q = random_points<2>(n, V<2>::Zero(), V<2>::Ones(), rng);
    const auto w = random_weights(n, 0.6 / n, rng);
    const auto pd = make<2>(pdm::Box<2>(), q, w);
    expect_matches_brute_force<2>(pd, brute_force_cells<2>(q, w, planes), V<2>::Zero());
    expect_facets_once(pd);
  }
}

TEST(PowerVsBruteForce, RandomWeighted3DBox) {
  std::mt19937_64 rng(12);
  const V<3> lo(-1, 0, 2), hi(1, 0.5, 3);  // not the unit cube
  const auto planes = box_planes<3>(lo, hi);
  for (int trial = 0; trial < 4; ++trial) {
    const int n = 4 + 6 * trial;
    const auto q = random_points<3>(n, lo, hi, rng);
    const auto w = random_weights(n, 0.3 / std::pow(n, 2.0 / 3), rng);
    const auto pd = make<3>(pdm::Box<3>(lo, hi), q, w);
    expect_matches_brute_force<3>(pd, brute_force_cells<3>(q, w, planes, 2), V<3>::Zero(), 1e-9, 2);
    expect_facets_once(pd);
  }
}

TEST(PowerVsBruteForce, RandomWeighted2DPolytope) {
  std::mt19937_64 rng(13);
  const auto planes = hexagon_planes();
  const auto dom = polytope_of<2>(planes);
  for (int trial = 0; trial < 4; ++trial) {
    const int n = 3 + 6 * trial;
    const auto q = points_inside<2>(n, planes, V<2>::Constant(-0.8), V<2>::Constant(0.8), rng);
    const auto w = random_weights(n, 0.4 / n, rng);
    const auto pd = make<2>(dom, q, w);
    expect_matches_brute_force<2>(pd, brute_force_cells<2>(q, w, planes), V<2>::Zero());
    expect_facets_once(pd);
  }
}

TEST(PowerVsBruteForce, RandomWeighted3DPolytope) {
  std::mt19937_64 rng(14);
  const auto planes = cut_cube_planes();
  const auto dom = polytope_of<3>(planes);
  // The domain's own volume (ConvexPolytope's vertex enumeration) against one brute-force cell.
  const auto whole = brute_force_cells<3>({V<3>::Constant(0.5)}, {0}, planes);
  EXPECT_NEAR(dom.volume(), whole[0].volume, 1e-12);
  for (int trial = 0; trial < 3; ++trial) {
    const int n = 5 + 7 * trial;
    const auto q = points_inside<3>(n, planes, V<3>::Zero(), V<3>::Ones(), rng);
    const auto w = random_weights(n, 0.3 / std::pow(n, 2.0 / 3), rng);
    const auto pd = make<3>(dom, q, w);
    expect_matches_brute_force<3>(pd, brute_force_cells<3>(q, w, planes), V<3>::Zero());
    expect_facets_once(pd);
    expect_partition<3>(pd, whole[0].volume, whole[0].volume * whole[0].centroid);
  }
}

TEST(PowerVsBruteForce, RandomWeightedTorus2D) {
  std::mt19937_64 rng(15);
  const V<2> lo(0.5, -1), L(2, 1.5);
  for (int trial = 0; trial < 4; ++trial) {
    const int n = 2 + 5 * trial;
    auto q = random_points<2>(n, lo, lo + L, rng);
    const auto w = random_weights(n, 1.5 / n, rng);
    const auto pd = make<2>(pdm::PeriodicBox<2>(lo, L), q, w);
    Points<2> local = q;
    expect_matches_brute_force<2>(pd, brute_force_periodic_cells<2>(local, w, L), L, 1e-9, 2);
    double total = 0;
    for (pdm::Index i = 0; i < pd.size(); ++i) {
      total += pd.volume(i);
      EXPECT_EQ(pd.boundary_area(i), 0);
    }
    EXPECT_NEAR(total, L.prod(), 1e-12 * L.prod());
  }
}

TEST(PowerVsBruteForce, RandomWeightedTorus3D) {
  std::mt19937_64 rng(16);
  const V<3> L(1, 1.25, 0.75);
  for (int trial = 0; trial < 3; ++trial) {
    const int n = 2 + 4 * trial;
    const auto q = random_points<3>(n, V<3>::Zero(), L, rng);
    const auto w = random_weights(n, 0.5 / std::pow(n, 2.0 / 3), rng);
    const auto pd = make<3>(pdm::PeriodicBox<3>(V<3>::Zero(), L), q, w);
    expect_matches_brute_force<3>(pd, brute_force_periodic_cells<3>(q, w, L), L);
    expect_divergence_theorem<3>(pd);
  }
}

// ---------------------------------------------------------------- Voronoi

template <int D>
std::set<std::pair<long, long>> delaunay_edges(const Points<D>& q) {
  std::set<std::pair<long, long>> edges;
  using K = CGAL::Epick;
  if constexpr (D == 2) {
    using Vb = CGAL::Triangulation_vertex_base_with_info_2<long, K>;
    using DT = CGAL::Delaunay_triangulation_2<K, CGAL::Triangulation_data_structure_2<Vb>>;
    std::vector<std::pair<K::Point_2, long>> pts;
    for (std::size_t i = 0; i < q.size(); ++i) pts.push_back({K::Point_2(q[i][0], q[i][1]), long(i)});
    DT dt(pts.begin(), pts.end());
    for (auto e : dt.finite_edges()) {
      const long a = e.first->vertex(DT::cw(e.second))->info(), b = e.first->vertex(DT::ccw(e.second))->info();
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  } else {
    using Vb = CGAL::Triangulation_vertex_base_with_info_3<long, K>;
    using DT = CGAL::Delaunay_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb>>;
    std::vector<std::pair<K::Point_3, long>> pts;
    for (std::size_t i = 0; i < q.size(); ++i) pts.push_back({K::Point_3(q[i][0], q[i][1], q[i][2]), long(i)});
    DT dt(pts.begin(), pts.end());
    for (auto e : dt.finite_edges()) {
      const long a = e.first->vertex(e.second)->info(), b = e.first->vertex(e.third)->info();
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  return edges;
}

// w = 0: the cells are Voronoi cells (brute force with zero weights), and every
// facet of positive measure is a Delaunay edge; every Delaunay edge whose dual
// Voronoi facet meets the box (positive brute-force measure) is a facet.
template <int D>
void check_voronoi(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto q = random_points<D>(n, V<D>::Zero(), V<D>::Ones(), rng);
  const std::vector<double> w(n, 0.0);
  const auto pd = pdm::PowerDiagram<D>(pdm::Box<D>(), pdm::PointList<D>(q.begin(), q.end()));
  const auto ref = brute_force_cells<D>(q, w, box_planes<D>(V<D>::Zero(), V<D>::Ones()));
  expect_matches_brute_force<D>(pd, ref, V<D>::Zero());
  const auto edges = delaunay_edges<D>(q);
  std::set<std::pair<long, long>> facets;
  for (const auto& f : pd.facets())
    if (f.area > 1e-12) {
      facets.insert({long(f.i), long(f.j)});
      EXPECT_TRUE(edges.count({long(f.i), long(f.j)})) << "facet " << f.i << "-" << f.j << " is not a Delaunay edge";
    }
  int interior_edges = 0;
  for (const auto& [a, b] : edges) {
    const double area = ref[a].facet_area(b);
    EXPECT_NEAR(area, ref[b].facet_area(a), 1e-12);  // the reference is symmetric too
    if (area > 1e-9) {
      ++interior_edges;
      EXPECT_TRUE(facets.count({a, b})) << "Delaunay edge " << a << "-" << b << " with a Voronoi facet in the box is missing";
    }
  }
  EXPECT_GT(interior_edges, n);  // the test is not vacuous
  // every cell contains its own site (Voronoi)
  for (pdm::Index i = 0; i < pd.size(); ++i) EXPECT_GT(pd.volume(i), 0);
}

TEST(PowerVsBruteForce, ZeroWeightsAreVoronoi2D) { check_voronoi<2>(40, 21); }
TEST(PowerVsBruteForce, ZeroWeightsAreVoronoi3D) { check_voronoi<3>(30, 22); }
