// pdm/sampling/pen_path.hpp: the pen path visits every point once, is no
// longer than the nearest-neighbour path (itself checked against a brute-force
// greedy path), and finds the known optimum where it is known: points in
// convex position (the optimal closed tour follows the hull) and on a line
// (the open path's length is its extent).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "pdm/sampling/pen_path.hpp"

namespace {

template <int D>
pdm::PointList<D> random_points(std::size_t n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0, 1);
  pdm::PointList<D> p(n);
  for (auto& x : p)
    for (int k = 0; k < D; ++k) x[k] = u(g);
  return p;
}

template <int D>
void shuffle(pdm::PointList<D>& p, unsigned seed) {
  std::mt19937 g(seed);
  std::shuffle(p.begin(), p.end(), g);
}

void expect_permutation(const std::vector<pdm::Index>& order, std::size_t n) {
  ASSERT_EQ(order.size(), n);
  std::vector<int> seen(n, 0);
  for (pdm::Index i : order) {
    ASSERT_GE(i, 0);
    ASSERT_LT(std::size_t(i), n);
    ++seen[std::size_t(i)];
  }
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(seen[i], 1) << "point " << i;
}

// Greedy path by exhaustive search, nearest first, ties by the smaller index.
template <int D>
std::vector<pdm::Index> brute_nearest_neighbour_path(const pdm::PointList<D>& p) {
  std::vector<char> used(p.size(), 0);
  std::vector<pdm::Index> order{0};
  used[0] = 1;
  while (order.size() < p.size()) {
    pdm::Index best = -1;
    double best_d = 0;
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (used[j]) continue;
      const double d = (p[j] - p[std::size_t(order.back())]).squaredNorm();
      if (best < 0 || d < best_d) best = pdm::Index(j), best_d = d;
    }
    order.push_back(best);
    used[std::size_t(best)] = 1;
  }
  return order;
}

template <int D>
double length(const pdm::PointList<D>& p, const std::vector<pdm::Index>& order, bool closed) {
  return pdm::path_length<D>(p, order, closed);
}

}  // namespace

TEST(PenPath, NearestNeighbourListsMatchBruteForce) {
  const auto p = random_points<2>(700, 3);
  const auto lists = pdm::nearest_neighbour_lists<2>(p, 8);
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::vector<std::pair<double, pdm::Index>> all;
    for (std::size_t j = 0; j < p.size(); ++j)
      if (j != i) all.emplace_back((p[j] - p[i]).squaredNorm(), pdm::Index(j));
    std::sort(all.begin(), all.end());
    ASSERT_EQ(lists[i].size(), 8u);
    for (int k = 0; k < 8; ++k) EXPECT_EQ(lists[i][std::size_t(k)], all[std::size_t(k)].second) << i << " " << k;
  }
  // Fewer points than k: every other point.
  const auto few = pdm::nearest_neighbour_lists<3>(random_points<3>(4, 1), 10);
  for (const auto& l : few) EXPECT_EQ(l.size(), 3u);
}

TEST(PenPath, NearestNeighbourPathMatchesBruteForce) {
  for (unsigned seed : {1u, 2u}) {
    const auto p2 = random_points<2>(900, seed);
    EXPECT_EQ(pdm::nearest_neighbour_path<2>(p2), brute_nearest_neighbour_path<2>(p2)) << seed;
    const auto p3 = random_points<3>(400, seed);
    EXPECT_EQ(pdm::nearest_neighbour_path<3>(p3), brute_nearest_neighbour_path<3>(p3)) << seed;
  }
}

TEST(PenPath, VisitsEveryPointOnceAndIsNoLongerThanTheGreedyPath) {
  for (bool closed : {false, true}) {
    SCOPED_TRACE(closed ? "closed" : "open");
    pdm::PenPathOptions o;
    o.closed = closed;
    const auto p = random_points<2>(3000, 7);
    const auto r = pdm::pen_path<2>(p, o);
    expect_permutation(r.order, p.size());
    EXPECT_NEAR(r.length, length<2>(p, r.order, closed), 1e-9 * r.length);
    const auto greedy = brute_nearest_neighbour_path<2>(p);
    EXPECT_NEAR(r.nearest_neighbour_length, length<2>(p, greedy, closed), 1e-9 * r.length);
    std::vector<pdm::Index> input(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) input[i] = pdm::Index(i);
    EXPECT_NEAR(r.input_length, length<2>(p, input, closed), 1e-9 * r.input_length);
    EXPECT_LE(r.length, r.nearest_neighbour_length);
    EXPECT_GT(r.two_opt_moves, 0);
    // Random points in the unit square: the optimal tour is about
    // 0.7124 √(n A) (Beardwood-Halton-Hammersley; 39.0 here), greedy about 25%
    // longer; 2-opt + Or-opt come within 10%.
    EXPECT_LT(r.length, 1.10 * 0.7124 * std::sqrt(3000.0));
    const auto p3 = random_points<3>(1000, 8);
    const auto r3 = pdm::pen_path<3>(p3, o);
    expect_permutation(r3.order, p3.size());
    EXPECT_LE(r3.length, r3.nearest_neighbour_length);
  }
}

TEST(PenPath, ConvexPositionClosedTourFollowsTheHull) {
  // Points on a flat ellipse (axes 2 and 0.01) at random parameters: the
  // optimal closed tour is the polygon in angular order (no tour of points in
  // convex position is shorter than their hull's perimeter). Points are
  // closer across the ellipse than along it, so the greedy tour zigzags.
  // With complete candidate lists, 2-opt removes every crossing (uncrossing
  // two edges of points in convex position shortens the tour), and a tour of
  // such points without crossings is the hull. (With 10-nearest lists the
  // zigzag's crossings can join points that are not on each other's lists.)
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(0, 2 * std::numbers::pi);
  std::vector<double> angle(200);
  for (double& t : angle) t = u(g);
  auto at = [](double t) { return pdm::Vec<2>(3 + 2 * std::cos(t), -1 + 0.01 * std::sin(t)); };
  pdm::PointList<2> p;
  for (double t : angle) p.push_back(at(t));
  std::sort(angle.begin(), angle.end());
  double perimeter = 0;
  for (std::size_t k = 0; k < angle.size(); ++k) perimeter += (at(angle[(k + 1) % angle.size()]) - at(angle[k])).norm();
  pdm::PenPathOptions o;
  o.closed = true;
  o.neighbours = int(p.size()) - 1;
  const auto r = pdm::pen_path<2>(p, o);
  expect_permutation(r.order, p.size());
  EXPECT_NEAR(r.length, perimeter, 1e-9 * perimeter);
  EXPECT_GT(r.nearest_neighbour_length, perimeter * (1 + 1e-3)) << "the greedy tour is already optimal: no test";
}

TEST(PenPath, CollinearOpenPathIsTheExtent) {
  std::mt19937_64 g(9);
  std::uniform_real_distribution<double> u(-1, 4);
  pdm::PointList<3> p;
  double lo = 1e300, hi = -1e300;
  const pdm::Vec<3> direction = pdm::Vec<3>(1, 2, -2) / 3;
  for (int k = 0; k < 500; ++k) {
    const double t = u(g);
    lo = std::min(lo, t), hi = std::max(hi, t);
    p.push_back(pdm::Vec<3>(0.5, 0.5, 0.5) + t * direction);
  }
  const auto r = pdm::pen_path<3>(p);
  expect_permutation(r.order, p.size());
  EXPECT_NEAR(r.length, hi - lo, 1e-9);
}

TEST(PenPath, SmallAndBadInput) {
  const pdm::PointList<2> one{{0.5, 0.5}};
  EXPECT_EQ(pdm::pen_path<2>(one).order, std::vector<pdm::Index>{0});
  const pdm::PointList<2> three{{0, 0}, {2, 0}, {1, 0}};
  const auto r = pdm::pen_path<2>(three);
  expect_permutation(r.order, 3);
  EXPECT_DOUBLE_EQ(r.input_length, 3.0);
  EXPECT_DOUBLE_EQ(r.length, 2.0);
  EXPECT_THROW(pdm::pen_path<2>(pdm::PointList<2>{}), pdm::invalid_input);
  const pdm::PointList<2> nan{{0, 0}, {NAN, 1}};
  EXPECT_THROW(pdm::pen_path<2>(nan), pdm::invalid_input);
  EXPECT_THROW(pdm::nearest_neighbour_lists<2>(three, 0), pdm::invalid_input);
  EXPECT_THROW(pdm::nearest_neighbour_path<2>(three, 3), pdm::invalid_input);
}
