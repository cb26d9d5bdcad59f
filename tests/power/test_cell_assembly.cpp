// The 2D/3D cell assembly (power/cell_assembly.hpp) against the generic flag
// decomposition (core/flag_measures.hpp) on the same regular triangulation:
// interior vertices of random weighted point sets, including weights large
// enough that sites lie outside their own cells, and an input order of the
// simplices that must not matter.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "pdm/power/cell_assembly.hpp"
#include "pdm/power/regular_triangulation.hpp"

namespace {

template <int D>
void compare_with_flags(int n, double weight_scale, std::uint64_t seed) {
  using V = pdm::Vec<D>;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  pdm::PointList<D> q(n);
  std::vector<double> w(n);
  for (auto& p : q)
    for (int k = 0; k < D; ++k) p[k] = u(rng);
  const double h2 = std::pow(1.0 / n, 2.0 / D);
  for (auto& x : w) x = weight_scale * h2 * u(rng);

  pdm::RegularTriangulation<D> rt;
  rt.insert(std::span<const V>(q), std::span<const double>(w), 0, false);
  pdm::TriangulationCells<D> cells;
  rt.extract(cells, n);
  ASSERT_EQ(cells.dimension, D);
  ASSERT_EQ(cells.orientation.size(), cells.cells.size());
  pdm::PointList<D> centers(cells.cells.size());
  for (std::size_t c = 0; c < cells.cells.size(); ++c)
    centers[c] = pdm::weighted_circumcenter<D, D, double>(cells.cells[c], q, w);
  std::vector<std::vector<pdm::Index>> incident(n);
  for (std::size_t c = 0; c < cells.cells.size(); ++c)
    for (pdm::Index v : cells.cells[c]) incident[v].push_back(pdm::Index(c));

  pdm::CellAssembler<D> assembler;
  int checked = 0, outside = 0;
  const double scale = 1.0 / n;  // cell volume scale
  for (pdm::Index i = 0; i < n; ++i) {
    // Cells of hull vertices are unbounded, and those of their neighbours can
    // be far larger than 1/n (no clipping here): compare the bounded cells of
    // the interior, where 1/n is the scale of the measures.
    if (!cells.present[i] || cells.on_hull[i]) continue;
    bool near_hull = false;
    for (pdm::Index c : incident[i])
      for (pdm::Index v : cells.cells[c]) near_hull = near_hull || cells.on_hull[v];
    if (near_hull) continue;
    pdm::CellAccumulator<D> flags, fast;
    flags.reset();
    for (pdm::Index c : incident[i]) pdm::accumulate_flags<D, D, double>(i, cells.cells[c], q, w, flags);
    auto order = incident[i];
    std::shuffle(order.begin(), order.end(), rng);  // the result must not depend on it
    fast.reset();
    assembler.assemble(i, std::span<const pdm::Index>(order), cells, centers, q, w, fast);
    // Relative to each measure's own size (without clipping, cells near the
    // square's sides reach far out of it), or to the typical cell for cells
    // that are nearly hidden.
    const double v = std::max(std::abs(flags.volume), scale);
    EXPECT_LE(std::abs(fast.volume - flags.volume), 1e-11 * v) << "site " << i;
    EXPECT_LE((fast.moment - flags.moment).norm(), 1e-11 * std::max(flags.moment.norm(), v)) << "site " << i;
    EXPECT_LE(std::abs(fast.second_moment - flags.second_moment),
              1e-11 * std::max(flags.second_moment, v * std::pow(scale, 2.0 / D)))
        << "site " << i;
    ASSERT_EQ(fast.facets.size(), flags.facets.size()) << "site " << i;
    const double area_scale = std::pow(scale, double(D - 1) / D);
    for (const auto& f : flags.facets) {
      auto it = std::find_if(fast.facets.begin(), fast.facets.end(), [&](const auto& g) { return g.j == f.j; });
      ASSERT_NE(it, fast.facets.end()) << "site " << i << " neighbour " << f.j;
      EXPECT_NEAR(it->area, f.area, 1e-11 * area_scale) << "site " << i << " neighbour " << f.j;
      EXPECT_LE((it->moment - f.moment).norm(), 1e-11 * area_scale) << "site " << i << " neighbour " << f.j;
    }
    // The orthoschemes are signed: a site may lie outside its own cell.
    bool inside = true;
    for (const auto& f : fast.facets) {
      const V e = (q[f.j] - q[i]).normalized();
      const V b = f.moment / f.area;  // facet centroid, on the bisector plane
      if (f.area > 1e-6 * area_scale && e.dot(q[i] - b) > 0) inside = false;
    }
    outside += !inside;
    ++checked;
  }
  EXPECT_GT(checked, n / 5);  // in 3D most of 800 cells are near the hull
  if (weight_scale > 1) {
    EXPECT_GT(outside, 0) << "no site outside its cell: the signed case is not exercised";
  }
}

// Reference values from an independent computation: the flag decomposition
// differs from the assembly in every arithmetic step (Gram-Schmidt frames per
// flag vs one circumcenter per simplex and a determinant per pair of flags).
TEST(CellAssembly, MatchesFlagDecomposition2D) { compare_with_flags<2>(600, 0.1, 1); }
TEST(CellAssembly, MatchesFlagDecomposition3D) { compare_with_flags<3>(800, 0.1, 2); }
TEST(CellAssembly, SitesOutsideTheirCells2D) { compare_with_flags<2>(600, 3.0, 3); }
TEST(CellAssembly, SitesOutsideTheirCells3D) { compare_with_flags<3>(800, 3.0, 4); }

TEST(CellAssembly, OrientationIsTheSignOfTheSortedSimplex) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  pdm::PointList<3> q(200);
  for (auto& p : q) p = pdm::Vec<3>(u(rng), u(rng), u(rng));
  const std::vector<double> w(q.size(), 0.0);
  pdm::RegularTriangulation<3> rt;
  rt.insert(std::span<const pdm::Vec<3>>(q), std::span<const double>(w), 0, false);
  pdm::TriangulationCells<3> cells;
  rt.extract(cells, pdm::Index(q.size()));
  for (std::size_t c = 0; c < cells.cells.size(); ++c) {
    const auto& s = cells.cells[c];
    ASSERT_TRUE(std::is_sorted(s.begin(), s.end()));
    pdm::Mat<3> m;
    for (int k = 0; k < 3; ++k) m.col(k) = q[s[k + 1]] - q[s[0]];
    EXPECT_EQ(cells.orientation[c], m.determinant() > 0 ? 1 : -1) << "cell " << c;
  }
}

}  // namespace
