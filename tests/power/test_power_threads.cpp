// Results are bitwise independent of the number of threads (DESIGN.md): one
// thread (tbb::global_control, and a one-slot task_arena, which also makes
// pdm take CGAL's sequential insertion path) against two threads (3D above
// 1000 sites uses CGAL's parallel insertion).
#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <cstring>
#include <optional>

#include "pdm/solvers/centroidal.hpp"
#include "support/power_checks.hpp"

using namespace pdm_test;

namespace {

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

/// Everything a PowerDiagram reports, compared bit for bit.
template <int D>
void expect_bitwise_equal(const pdm::PowerDiagram<D>& a, const pdm::PowerDiagram<D>& b) {
  ASSERT_EQ(a.size(), b.size());
  int mismatches = 0;
  for (pdm::Index i = 0; i < a.size(); ++i) {
    for (int k = 0; k < D; ++k) {
      mismatches += !same_bits(a.centroid(i)[k], b.centroid(i)[k]);
      mismatches += !same_bits(a.boundary_centroid(i)[k], b.boundary_centroid(i)[k]);
      mismatches += !same_bits(a.boundary_normal_integral(i)[k], b.boundary_normal_integral(i)[k]);
    }
    mismatches += !same_bits(a.volume(i), b.volume(i));
    mismatches += !same_bits(a.second_moment(i), b.second_moment(i));
    mismatches += !same_bits(a.boundary_area(i), b.boundary_area(i));
    mismatches += a.is_hidden(i) != b.is_hidden(i);
    mismatches += a.neighbour_count(i) != b.neighbour_count(i);
  }
  ASSERT_EQ(a.facets().size(), b.facets().size());
  for (std::size_t k = 0; k < a.facets().size(); ++k) {
    const auto &f = a.facets()[k], &g = b.facets()[k];
    mismatches += f.i != g.i || f.j != g.j;
    mismatches += !same_bits(f.area, g.area) || !same_bits(f.length, g.length);
    for (int d = 0; d < D; ++d) mismatches += !same_bits(f.centroid[d], g.centroid[d]) || !same_bits(f.shift[d], g.shift[d]);
  }
  EXPECT_EQ(mismatches, 0);
}

template <int D, class Dom>
void check_thread_independence(const Dom& domain, int n, double weight_scale, std::uint64_t seed) {
  ASSERT_GE(tbb::info::default_concurrency(), 2) << "needs two hardware threads to mean anything";
  std::mt19937_64 rng(seed);
  const auto q = random_points<D>(n, domain.lower(), domain.upper(), rng);
  const auto w = random_weights(n, weight_scale, rng);
  const pdm::PointList<D> qq(q.begin(), q.end());
  auto build = [&] { return pdm::PowerDiagram<D>(domain, qq, w); };
  std::optional<pdm::PowerDiagram<D>> two, one, arena_one;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two.emplace(build());
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one.emplace(build());
  }
  tbb::task_arena(1).execute([&] { arena_one.emplace(build()); });
  expect_bitwise_equal<D>(*two, *one);
  expect_bitwise_equal<D>(*two, *arena_one);
  // and a rebuild from the same state (update() after set_weights) is identical too
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    auto again = build();
    again.set_weights(w);
    again.update();
    expect_bitwise_equal<D>(*two, again);
  }
  double total = 0;
  for (pdm::Index i = 0; i < two->size(); ++i) total += two->volume(i);
  EXPECT_NEAR(total, domain.volume(), 1e-12 * domain.volume());
}

}  // namespace

TEST(PowerThreads, Box2DBitwiseIdentical) { check_thread_independence<2>(pdm::Box<2>(), 4000, 1e-4, 51); }
TEST(PowerThreads, Box3DParallelInsertionBitwiseIdentical) {
  check_thread_independence<3>(pdm::Box<3>(), 1500, 1e-3, 52);
}
TEST(PowerThreads, Torus3DBitwiseIdentical) { check_thread_independence<3>(pdm::PeriodicBox<3>(), 1200, 1e-3, 53); }

TEST(PowerThreads, Repair2DBitwiseIdentical) {
  // A repair tests every edge in parallel before flipping in sequence: the
  // same diagram for any thread count (test_power_repair compares repairs
  // with builds from scratch).
  ASSERT_GE(tbb::info::default_concurrency(), 2);
  std::mt19937_64 rng(54);
  const auto q = random_points<2>(20000, pdm::Vec<2>(0, 0), pdm::Vec<2>(1, 1), rng);
  const auto w = random_weights(20000, 1e-4, rng), w2 = random_weights(20000, 2e-4, rng);
  const pdm::PointList<2> qq(q.begin(), q.end());
  auto repaired = [&](int threads) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
    pdm::PowerDiagram<2> pd(pdm::Box<2>(), qq, w);
    pd.set_weights(w2);
    pd.update();
    EXPECT_EQ(pd.repaired_updates(), 1u) << "a repair, not a rebuild";
    return pd;
  };
  const auto two = repaired(2), one = repaired(1);
  expect_bitwise_equal<2>(two, one);
  double total = 0;
  for (pdm::Index i = 0; i < two.size(); ++i) total += two.volume(i);
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(PowerThreads, StagedRepair2DBitwiseIdentical) {
  // Two Lloyd steps from random sites: the second turns triangles over and
  // is repaired in stages (flips at a fraction of the way first), the same
  // for any thread count.
  ASSERT_GE(tbb::info::default_concurrency(), 2);
  std::mt19937_64 rng(55);
  const auto q = random_points<2>(20000, pdm::Vec<2>(0, 0), pdm::Vec<2>(1, 1), rng);
  const pdm::PointList<2> qq(q.begin(), q.end());
  auto staged = [&](int threads) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
    pdm::PowerDiagram<2> pd(pdm::Box<2>(), qq);
    pdm::lloyd_step(pd);
    const std::size_t before = pd.staged_repairs();
    pdm::lloyd_step(pd);
    EXPECT_EQ(pd.staged_repairs(), before + 1) << "a repair in stages";
    return pd;
  };
  const auto two = staged(2), one = staged(1);
  expect_bitwise_equal<2>(two, one);
}
