#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "pdm/density/uniform.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/sampling/initial_points.hpp"
#include "pdm/sampling/regularity.hpp"

namespace {

// Scores computed straight from the definition (3.4.6), with the neighbour
// sets collected independently from the facet list.
std::vector<double> scores_by_definition(const pdm::PowerDiagram<2>& pd, const std::vector<double>& T) {
  std::map<pdm::Index, std::vector<pdm::Index>> nb;
  for (const auto& f : pd.facets())
    if (f.area > 0 && f.i != f.j) nb[f.i].push_back(f.j), nb[f.j].push_back(f.i);
  std::vector<double> r(pd.size(), 0);
  for (auto& [i, js] : nb) {
    double s = 0;
    for (auto j : js) s += std::abs(T[i] - T[j]);
    r[i] = s / double(js.size());
  }
  return r;
}

}  // namespace

TEST(Regularity, ScoresFollowTheDefinition) {
  pdm::AnyDomain<2> dom = pdm::PeriodicBox<2>();
  const auto q = pdm::initial_points<2>(dom, pdm::Uniform{}, 300, 9);
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), q);
  std::vector<double> T(pd.size());
  for (pdm::Index i = 0; i < pd.size(); ++i) T[i] = pd.second_moment(i);
  const auto r = pdm::regularity_scores(pd, std::span<const double>(T));
  const auto ref = scores_by_definition(pd, T);
  for (pdm::Index i = 0; i < pd.size(); ++i) EXPECT_NEAR(r[i], ref[i], 1e-15) << i;
}

TEST(Regularity, CongruentCellsAreAliased) {
  // A staggered lattice on the torus: every cell is a translate of one cell,
  // so all T_i agree and every score vanishes (up to rounding).
  const int M = 16, R = 18;
  pdm::PointList<2> q;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < M; ++c) q.push_back({(c + 0.5 * (r % 2) + 0.25) / M, (r + 0.5) / R});
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), q);
  const double m = 1.0 / (M * R);
  std::vector<double> T(pd.size());
  for (pdm::Index i = 0; i < pd.size(); ++i) T[i] = pd.second_moment(i);
  const auto r = pdm::regularity_scores(pd, std::span<const double>(T));
  for (double s : r) EXPECT_LT(s, 1e-9 * m * m);
  EXPECT_EQ(pdm::aliased_sites(pd, std::span<const double>(r), 0.25e-3 * m * m).size(), q.size());
}

TEST(Regularity, WhiteNoiseIsNotAliased) {
  // Unoptimised random cells differ wildly: (almost) nothing is aliased.
  pdm::AnyDomain<2> dom = pdm::PeriodicBox<2>();
  const auto q = pdm::initial_points<2>(dom, pdm::Uniform{}, 1000, 4);
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), q);
  const double m = 1e-3;
  std::vector<double> T(pd.size());
  for (pdm::Index i = 0; i < pd.size(); ++i) T[i] = pd.second_moment(i);
  const auto r = pdm::regularity_scores(pd, std::span<const double>(T));
  EXPECT_LE(pdm::aliased_sites(pd, std::span<const double>(r), 0.25e-3 * m * m).size(), 5u);
  EXPECT_THROW(pdm::regularity_scores(pd, std::span<const double>(T).first(10)), pdm::invalid_input);
}

TEST(InitialPoints, FollowTheDensityAndAreReproducible) {
  // ρ(x, y) = x on the unit square: P(x < 1/2) = 1/4.
  struct Ramp {
    double value(const pdm::Vec<2>& x) const { return x[0]; }
  };
  pdm::AnyDomain<2> dom = pdm::Box<2>();
  const auto a = pdm::initial_points<2>(dom, Ramp{}, 20000, 42);
  const auto b = pdm::initial_points<2>(dom, Ramp{}, 20000, 42);
  ASSERT_EQ(a.size(), 20000u);
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
  int left = 0;
  for (const auto& x : a) {
    EXPECT_TRUE(x[0] > 0 && x[0] < 1 && x[1] > 0 && x[1] < 1);
    left += x[0] < 0.5;
  }
  // binomial(20000, 1/4): sd ≈ 61; 6 sd
  EXPECT_NEAR(left, 5000, 370);
  struct Zero {
    double value(const pdm::Vec<2>&) const { return 0; }
  };
  EXPECT_THROW(pdm::initial_points<2>(dom, Zero{}, 10, 1), pdm::invalid_input);
  EXPECT_THROW(pdm::initial_points<2>(dom, Ramp{}, 0, 1), pdm::invalid_input);
}

TEST(Regularity, ThresholdsInTheAuthorsUnits) {
  // ρ = 1 on the unit torus: τ = 0.25 m³ (the authors' r_i / m < 0.25 m²);
  // ρ = 4: m is 4 times larger, s² 4 times smaller, so τ_i = 0.25 m s² / n.
  pdm::AnyDomain<2> dom = pdm::PeriodicBox<2>();
  const auto q = pdm::initial_points<2>(dom, pdm::Uniform{}, 200, 3);
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), q);
  const double m = 1.0 / 200;
  for (double t : pdm::regularity_thresholds(pd, pdm::Uniform{}, m, 0.25)) EXPECT_NEAR(t, 0.25 * m * m * m, 1e-20);
  struct Four {
    double value(const pdm::Vec<2>&) const { return 4; }
  };
  const double m4 = 4.0 / 200, s2 = m4 / 4;
  for (double t : pdm::regularity_thresholds(pd, Four{}, m4, 0.25)) EXPECT_NEAR(t, 0.25 * m4 * s2 / 200, 1e-20);
  // The per-site overload agrees with the scalar one.
  std::vector<double> T(pd.size());
  for (pdm::Index i = 0; i < pd.size(); ++i) T[i] = pd.second_moment(i);
  const auto r = pdm::regularity_scores(pd, std::span<const double>(T));
  std::vector<double> median(r);
  std::nth_element(median.begin(), median.begin() + 100, median.end());
  const std::vector<double> tau(pd.size(), median[100]);
  EXPECT_EQ(pdm::aliased_sites(pd, std::span<const double>(r), std::span<const double>(tau)),
            pdm::aliased_sites(pd, std::span<const double>(r), median[100]));
}
