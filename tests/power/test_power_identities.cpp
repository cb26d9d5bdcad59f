// Identities every clipped power diagram satisfies, on random weighted inputs
// large enough to exercise many cell shapes (2D, 3D; box, convex polytope,
// torus): Σ V_i = |Ω| and Σ V_i b_i = ∫_Ω x (2.7) to 1e-12 relative; the
// per-cell divergence theorem; A_ij reported once with i < j and equal to the
// facet measured from either side (both sides computed by the brute force).
#include <gtest/gtest.h>

#include "support/power_checks.hpp"

using namespace pdm_test;

namespace {

template <int D>
pdm::PowerDiagram<D> random_box_diagram(int n, double weight_scale, const V<D>& lo, const V<D>& hi, std::uint64_t seed,
                                        Points<D>* sites = nullptr, std::vector<double>* weights = nullptr) {
  std::mt19937_64 rng(seed);
  const auto q = random_points<D>(n, lo, hi, rng);
  const auto w = random_weights(n, weight_scale, rng);
  if (sites) *sites = q;
  if (weights) *weights = w;
  return pdm::PowerDiagram<D>(pdm::Box<D>(lo, hi), pdm::PointList<D>(q.begin(), q.end()), w);
}

}  // namespace

TEST(PowerIdentities, PartitionOfTheBox2D) {
  const V<2> lo(-1, 2), hi(3, 2.5);
  for (double ws : {0.0, 1e-3, 1e-2}) {
    const auto pd = random_box_diagram<2>(500, ws, lo, hi, 61);
    const double vol = (hi - lo).prod();
    expect_partition<2>(pd, vol, vol * (lo + hi) / 2);
    expect_divergence_theorem<2>(pd);
    expect_facets_once(pd);
  }
}

TEST(PowerIdentities, PartitionOfTheBox3D) {
  const V<3> lo(0, 0, 0), hi(1, 2, 0.5);
  for (double ws : {0.0, 1e-3, 1e-2}) {
    const auto pd = random_box_diagram<3>(300, ws, lo, hi, 62);
    const double vol = (hi - lo).prod();
    expect_partition<3>(pd, vol, vol * (lo + hi) / 2);
    expect_divergence_theorem<3>(pd);
    expect_facets_once(pd);
  }
}

// A regular-ish polytope (a slanted prism) where many cells meet slanted
// planes; ∫_Ω x from a single brute-force cell (the whole domain).
TEST(PowerIdentities, PartitionOfAConvexPolytope3D) {
  std::vector<Plane<3>> planes = box_planes<3>(V<3>::Zero(), V<3>::Ones());
  planes.push_back({V<3>(1, 1, 0), 1.6});
  planes.push_back({V<3>(-1, 0.3, -0.2), -0.1});
  planes.push_back({V<3>(0.2, -1, 1), 0.9});
  std::vector<pdm::HalfSpace<3>> h;
  for (const auto& p : planes) h.push_back({p.n, p.c});
  const pdm::ConvexPolytope<3> dom(h);
  const auto whole = brute_force_cells<3>({V<3>::Constant(0.5)}, {0}, planes)[0];
  ASSERT_NEAR(dom.volume(), whole.volume, 1e-12);
  std::mt19937_64 rng(63);
  Points<3> q;
  while (q.size() < 200) {
    const V<3> x = random_points<3>(1, V<3>::Zero(), V<3>::Ones(), rng)[0];
    if (dom.contains(x)) {
      bool strictly = true;
      for (const auto& hs : dom.halfspaces()) strictly = strictly && hs.signed_distance(x) < -1e-6;
      if (strictly) q.push_back(x);
    }
  }
  const auto w = random_weights(200, 2e-3, rng);
  const auto pd = pdm::PowerDiagram<3>(dom, pdm::PointList<3>(q.begin(), q.end()), w);
  expect_partition<3>(pd, whole.volume, whole.volume * whole.centroid);
  expect_divergence_theorem<3>(pd);
  expect_facets_once(pd);
}

TEST(PowerIdentities, PartitionOfAConvexPolygon2D) {
  // a pentagon with unnormalised normals
  std::vector<Plane<2>> planes = {{V<2>(0, -1), 0}, {V<2>(3, 1), 3}, {V<2>(1, 2), 2.2}, {V<2>(-2, 1), 0.9}, {V<2>(-1, -1), -0.1}};
  std::vector<pdm::HalfSpace<2>> h;
  for (const auto& p : planes) h.push_back({p.n, p.c});
  const pdm::ConvexPolytope<2> dom(h);
  const auto whole = brute_force_cells<2>({V<2>(0.4, 0.4)}, {0}, planes)[0];
  ASSERT_NEAR(dom.volume(), whole.volume, 1e-12);
  std::mt19937_64 rng(64);
  Points<2> q;
  while (q.size() < 300) {
    const V<2> x = random_points<2>(1, dom.lower(), dom.upper(), rng)[0];
    bool strictly = true;
    for (const auto& hs : dom.halfspaces()) strictly = strictly && hs.signed_distance(x) < -1e-6;
    if (strictly) q.push_back(x);
  }
  const auto w = random_weights(300, 1e-3, rng);
  const auto pd = pdm::PowerDiagram<2>(dom, pdm::PointList<2>(q.begin(), q.end()), w);
  expect_partition<2>(pd, whole.volume, whole.volume * whole.centroid);
  expect_divergence_theorem<2>(pd);
  expect_facets_once(pd);
}

TEST(PowerIdentities, PartitionOfTheTorus) {
  std::mt19937_64 rng(65);
  {
    const V<2> lo(-0.5, 1), L(2, 1);
    const auto q = random_points<2>(400, lo, lo + L, rng);
    const auto w = random_weights(400, 5e-3, rng);
    const auto pd = pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(lo, L), pdm::PointList<2>(q.begin(), q.end()), w);
    expect_partition<2>(pd, L.prod(), V<2>::Zero(), 1e-12, /*check_moment=*/false);
    expect_divergence_theorem<2>(pd);
  }
  {
    const V<3> lo(0, 0, 0), L(1, 1, 1.5);
    const auto q = random_points<3>(200, lo, lo + L, rng);
    const auto w = random_weights(200, 5e-3, rng);
    const auto pd = pdm::PowerDiagram<3>(pdm::PeriodicBox<3>(lo, L), pdm::PointList<3>(q.begin(), q.end()), w);
    expect_partition<3>(pd, L.prod(), V<3>::Zero(), 1e-12, false);
    expect_divergence_theorem<3>(pd);
    for (pdm::Index i = 0; i < pd.size(); ++i) EXPECT_EQ(pd.boundary_area(i), 0.0);
  }
}

// A_ij = A_ji: pdm reports each pair once; the brute force computes the facet
// from cell i and from cell j independently; all three agree.
template <int D>
void check_facet_symmetry(int n, std::uint64_t seed) {
  Points<D> q;
  std::vector<double> w;
  const auto pd = random_box_diagram<D>(n, 0.3 * std::pow(1.0 / n, 2.0 / D), V<D>::Zero(), V<D>::Ones(), seed, &q, &w);
  const auto ref = brute_force_cells<D>(q, w, box_planes<D>(V<D>::Zero(), V<D>::Ones()));
  expect_facets_once(pd);
  int checked = 0;
  for (const auto& f : pd.facets()) {
    const double from_i = ref[f.i].facet_area(f.j), from_j = ref[f.j].facet_area(f.i);
    EXPECT_NEAR(from_i, from_j, 1e-10) << f.i << "-" << f.j;
    EXPECT_NEAR(f.area, from_i, 1e-10) << f.i << "-" << f.j;
    if (from_i > 1e-9) {
      ++checked;
      EXPECT_LE((ref[f.i].facet(f.j)->centroid - ref[f.j].facet(f.i)->centroid).norm(), 1e-9);
      EXPECT_LE((f.centroid - ref[f.i].facet(f.j)->centroid).norm(), 1e-9);
    }
  }
  // and no facet of the reference is missing from pdm
  int ref_facets = 0;
  for (int i = 0; i < n; ++i)
    for (const auto& f : ref[i].facets) ref_facets += f.area > 1e-9 && f.j > i;
  EXPECT_EQ(checked, ref_facets);
  EXPECT_GT(checked, n);
}
TEST(PowerIdentities, FacetSymmetry2D) { check_facet_symmetry<2>(60, 66); }
TEST(PowerIdentities, FacetSymmetry3D) { check_facet_symmetry<3>(30, 67); }

// update() after set_sites / set_weights equals a fresh construction.
TEST(PowerIdentities, UpdateEqualsRebuild) {
  std::mt19937_64 rng(68);
  const auto q1 = random_points<3>(100, V<3>::Zero(), V<3>::Ones(), rng);
  const auto q2 = random_points<3>(100, V<3>::Zero(), V<3>::Ones(), rng);
  const auto w2 = random_weights(100, 1e-2, rng);
  pdm::PowerDiagram<3> pd(pdm::Box<3>(), pdm::PointList<3>(q1.begin(), q1.end()));
  pd.set_sites(pdm::PointList<3>(q2.begin(), q2.end()));
  pd.set_weights(w2);
  pd.update();
  const pdm::PowerDiagram<3> fresh(pdm::Box<3>(), pdm::PointList<3>(q2.begin(), q2.end()), w2);
  ASSERT_EQ(pd.facets().size(), fresh.facets().size());
  for (pdm::Index i = 0; i < 100; ++i) {
    EXPECT_EQ(pd.volume(i), fresh.volume(i));
    EXPECT_EQ(pd.second_moment(i), fresh.second_moment(i));
  }
}
