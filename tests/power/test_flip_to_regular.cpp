// detail::flip_to_regular against CGAL: after new weights, the flipped
// triangulation (2-2 flips, 3-1 flips that hide points, 1-3 insertions that
// bring them back) is CGAL's regular triangulation of the same weighted
// points, cell for cell, with the same hidden points.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "pdm/power/regular_triangulation.hpp"

using pdm::Index;

namespace {

using Cells = pdm::TriangulationCells<2>;

Cells triangulate(const pdm::PointList<2>& p, const std::vector<double>& w) {
  pdm::RegularTriangulation<2> rt;
  rt.insert(std::span<const pdm::Vec<2>>(p), std::span<const double>(w), 0, false);
  Cells cells;
  rt.extract(cells, Index(p.size()));
  return cells;
}

std::set<std::array<Index, 3>> cell_set(const Cells& c) {
  return {c.cells.begin(), c.cells.end()};
}

/// Every cell is positively oriented as recorded, and adjacency is symmetric
/// across a shared edge.
void expect_consistent(const Cells& c, const pdm::PointList<2>& p) {
  int bad = 0;
  for (std::size_t k = 0; k < c.cells.size(); ++k) {
    const auto& s = c.cells[k];
    const double det = (p[s[1]] - p[s[0]]).homogeneous().cross((p[s[2]] - p[s[0]]).homogeneous())[2];
    bad += !(det * c.orientation[k] > 0);
    for (int e = 0; e < 3; ++e) {
      const Index n = c.adjacent[k][e];
      if (n < 0) continue;
      const auto& t = c.cells[std::size_t(n)];
      int shared = 0;
      for (Index v : s) shared += std::count(t.begin(), t.end(), v);
      bad += shared != 2 || std::count(t.begin(), t.end(), s[e]) != 0 ||
             std::count(c.adjacent[std::size_t(n)].begin(), c.adjacent[std::size_t(n)].end(), Index(k)) != 1;
    }
  }
  EXPECT_EQ(bad, 0) << "orientation or adjacency broken";
}

}  // namespace

// Random sites in the unit square inside a fixed frame of four far points
// (as PowerDiagram<2> uses): a walk of random weights of growing size, each
// step flipped from the last, then back to zero weights.
TEST(FlipToRegular, MatchesCgalWhileHidingAndShowingPoints) {
  const int n = 3000;
  std::mt19937_64 rng(91);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  pdm::PointList<2> p;
  for (int k = 0; k < n; ++k) p.emplace_back(u(rng), u(rng));
  for (const auto& c : {pdm::Vec<2>(-8, -8), pdm::Vec<2>(9, -8), pdm::Vec<2>(9, 9), pdm::Vec<2>(-8, 9)}) p.push_back(c);
  std::vector<double> w(p.size(), 0.0);
  Cells cells = triangulate(p, w);
  const double h2 = 1.0 / n;
  int steps = 0, hid = 0, showed = 0;
  std::size_t hidden_before = 0;
  for (double size : {0.01, 0.3, 1.0, 3.0, 10.0, 0.0}) {
    for (int step = 0; step < 2; ++step) {
      for (int k = 0; k < n; ++k) w[std::size_t(k)] = size == 0 ? 0.0 : w[std::size_t(k)] + size * h2 * gauss(rng);
      SCOPED_TRACE("weights of size " + std::to_string(size) + " h^2, step " + std::to_string(step));
      ASSERT_TRUE(pdm::detail::flip_to_regular(cells, p, w));
      const Cells expected = triangulate(p, w);
      EXPECT_EQ(cell_set(cells), cell_set(expected));
      EXPECT_EQ(cells.present, expected.present);
      expect_consistent(cells, p);
      const std::size_t hidden = std::size_t(std::count(expected.present.begin(), expected.present.end(), 0));
      hid += hidden > hidden_before;
      showed += hidden < hidden_before;
      hidden_before = hidden;
      ++steps;
    }
  }
  EXPECT_GT(hid, 0) << "some steps hide points";
  EXPECT_GT(showed, 0) << "some steps bring hidden points back";
  EXPECT_EQ(hidden_before, 0u) << "zero weights hide nothing";
}

// New points (present 0) inserted into a regular triangulation: the
// `regular_already` entry, which PowerDiagram uses for missing mirrors.
TEST(FlipToRegular, InsertsNewPointsIntoARegularTriangulation) {
  std::mt19937_64 rng(92);
  std::uniform_real_distribution<double> u(0, 1);
  pdm::PointList<2> p;
  for (int k = 0; k < 2000; ++k) p.emplace_back(u(rng), u(rng));
  for (const auto& c : {pdm::Vec<2>(-8, -8), pdm::Vec<2>(9, -8), pdm::Vec<2>(9, 9), pdm::Vec<2>(-8, 9)}) p.push_back(c);
  std::vector<double> w(p.size(), 0.0);
  for (int k = 0; k < 2000; ++k) w[std::size_t(k)] = 1e-4 * u(rng);
  Cells cells = triangulate(p, w);
  for (int k = 0; k < 300; ++k) {  // new points, some with weights that hide them
    p.emplace_back(u(rng), u(rng));
    w.push_back(k % 3 == 0 ? -1e-3 : 1e-4 * u(rng));
  }
  cells.present.resize(p.size(), 0);
  cells.on_hull.resize(p.size(), 0);
  ASSERT_TRUE(pdm::detail::flip_to_regular(cells, p, w, /*regular_already=*/true));
  const Cells expected = triangulate(p, w);
  EXPECT_EQ(cell_set(cells), cell_set(expected));
  EXPECT_EQ(cells.present, expected.present);
  expect_consistent(cells, p);
  EXPECT_GT(std::count(expected.present.begin() + 2004, expected.present.end(), 0), 0) << "some new points stay hidden";
}
