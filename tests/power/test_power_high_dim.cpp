// PowerDiagram<4> and <5> (CGAL's dD regular triangulation): the partition
// identities and the divergence theorem on random weighted sites, and every
// measure against the closed form of weighted product configurations.
#include <gtest/gtest.h>

#include "support/power_checks.hpp"

using namespace pdm_test;

namespace {

template <int D>
void check_random_box(int n, double weight_scale, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const V<D> lo = -V<D>::LinSpaced(0.0, 0.5), hi = V<D>::LinSpaced(1.0, 1.5);
  const auto q = random_points<D>(n, lo, hi, rng);
  const auto w = random_weights(n, weight_scale, rng);
  const auto pd = pdm::PowerDiagram<D>(pdm::Box<D>(lo, hi), pdm::PointList<D>(q.begin(), q.end()), w);
  const double vol = (hi - lo).prod();
  expect_partition<D>(pd, vol, vol * (lo + hi) / 2);
  expect_divergence_theorem<D>(pd);
  expect_facets_once(pd);
  int hidden = 0;
  for (pdm::Index i = 0; i < n; ++i) {
    hidden += pd.is_hidden(i);
    if (!pd.is_hidden(i)) {
      EXPECT_GT(pd.volume(i), 0);
      EXPECT_TRUE(pdm::Box<D>(lo, hi).contains(pd.centroid(i))) << "centroid of cell " << i;
    }
  }
  EXPECT_LT(hidden, n / 2);
}

}  // namespace

TEST(PowerHighDim, RandomWeighted4DBox) { check_random_box<4>(40, 0.02, 41); }
TEST(PowerHighDim, RandomWeighted5DBox) { check_random_box<5>(12, 0.02, 42); }

TEST(PowerHighDim, Grid4DCospherical) {
  const std::array<std::vector<double>, 4> a = {{{0.2, 0.7}, {0.1, 0.5, 0.8}, {0.25, 0.75}, {0.5}}};
  std::array<std::vector<double>, 4> f;
  for (int d = 0; d < 4; ++d) f[d].assign(a[d].size(), 0.0);
  const auto pc = product_config<4>(a, f, V<4>::Zero(), V<4>::Ones(), false);
  const auto pd = pdm::PowerDiagram<4>(pdm::Box<4>(), sites_of(pc), weights_of(pc));
  expect_matches_product<4>(pd, pc);
  expect_divergence_theorem<4>(pd);
}

TEST(PowerHighDim, ProductWeights4D) {
  const std::array<std::vector<double>, 4> a = {{{0.2, 0.5, 0.9}, {0.3, 0.6}, {0.1, 0.8}, {0.35, 0.7}}};
  const std::array<std::vector<double>, 4> f = {{{0.02, -0.01, 0.03}, {0.0, 0.04}, {-0.02, 0.0}, {0.03, 0.0}}};
  const V<4> lo(0, 0, 0, 0), hi(1, 1, 1.2, 1);
  const auto pc = product_config<4>(a, f, lo, hi, false);
  const auto pd = pdm::PowerDiagram<4>(pdm::Box<4>(lo, hi), sites_of(pc), weights_of(pc));
  expect_matches_product<4>(pd, pc);
  expect_partition<4>(pd, 1.2, 1.2 * (lo + hi) / 2);
}

TEST(PowerHighDim, ProductWeights5D) {
  // 2 x 2 x 2 x 2 x 1: the sites span a 4-flat of R^5 (the triangulation of the
  // real sites is lower-dimensional), the cells are 5D boxes
  const std::array<std::vector<double>, 5> a = {{{0.3, 0.6}, {0.2, 0.7}, {0.4, 0.5}, {0.1, 0.9}, {0.45}}};
  const std::array<std::vector<double>, 5> f = {{{0.02, 0.0}, {0.0, -0.03}, {0.001, 0.0}, {0.05, 0.0}, {0.0}}};
  const auto pc = product_config<5>(a, f, V<5>::Zero(), V<5>::Ones(), false);
  const auto pd = pdm::PowerDiagram<5>(pdm::Box<5>(), sites_of(pc), weights_of(pc));
  expect_matches_product<5>(pd, pc);
  expect_divergence_theorem<5>(pd);
}

TEST(PowerHighDim, PeriodicProduct4D) {
  const std::array<std::vector<double>, 4> a = {{{0.2, 0.7}, {0.3, 0.6}, {0.5}, {0.4}}};
  const std::array<std::vector<double>, 4> f = {{{0.05, 0.0}, {0.0, 0.02}, {0.0}, {0.0}}};
  const auto pc = product_config<4>(a, f, V<4>::Zero(), V<4>::Ones(), true);
  const auto pd = pdm::PowerDiagram<4>(pdm::PeriodicBox<4>(), sites_of(pc), weights_of(pc));
  expect_matches_product<4>(pd, pc);
}
