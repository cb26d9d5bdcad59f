#include <gtest/gtest.h>

#include <map>

#include "pdm/density/function.hpp"
#include "pdm/sampling/blue_noise.hpp"
#include "pdm/sampling/point_set_analysis.hpp"
#include "pdm/sampling/regularity.hpp"

namespace {

pdm::BlueNoiseResult<2> torus_1024(std::uint64_t seed) {
  pdm::BlueNoiseOptions o;
  o.seed = seed;
  return pdm::blue_noise<2>(pdm::AnyDomain<2>(pdm::PeriodicBox<2>()), pdm::Uniform{}, 1024, o);
}

}  // namespace

TEST(BlueNoise, PeriodicUniform1024HasBlueNoiseStatistics) {
  const auto r = torus_1024(3);
  ASSERT_EQ(r.points.size(), 1024u);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LE(r.max_relative_error, 1e-9);
  // Independent check of the capacities on a fresh diagram of the output.
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), r.points, r.weights);
  for (pdm::Index i = 0; i < pd.size(); ++i) EXPECT_NEAR(pd.volume(i) * 1024, 1.0, 1e-9) << i;
  // Spatial statistics (thesis 3.5: δ_X in [0.71, 0.76]; issue: [0.70, 0.85]).
  const auto nn = pdm::nearest_neighbour_stats(r.points, true);
  EXPECT_GE(nn.delta_min, 0.70);
  EXPECT_LE(nn.delta_min, 0.85);
  // No crystalline patches: valences of the unweighted Voronoi diagram not
  // dominated by 6, and every regularity score above τ.
  pdm::PowerDiagram<2> vor(pdm::PeriodicBox<2>(), r.points);
  std::map<pdm::Index, int> valence;
  for (pdm::Index i = 0; i < vor.size(); ++i) ++valence[vor.neighbour_count(i)];
  // BNOT's own sets: valence-6 shares 0.627-0.663; the goal bounds every seed at 0.72.
  EXPECT_LE(valence[6], 0.72 * 1024) << "valence-6 cells: " << valence[6];
  std::vector<double> T(pd.size());
  for (pdm::Index i = 0; i < pd.size(); ++i) T[i] = pd.second_moment(i);
  const auto scores = pdm::regularity_scores(pd, std::span<const double>(T));
  const double m = 1.0 / 1024;
  pdm::Index below = 0;
  for (double s : scores) below += s < 0.25 * m * m / 1024;  // τ = c m s² / n, s² = m
  EXPECT_EQ(below, 0) << "aliased points left";
  // Spectrum: no low-frequency energy (blue), white-ish tail.
  const auto spectrum = pdm::radial_spectrum(pdm::periodogram(r.points, 96));
  double low = 0, tail = 0;
  int nlow = 0, ntail = 0;
  for (std::size_t k = 0; k < spectrum.frequency.size(); ++k) {
    if (spectrum.frequency[k] <= 12) low += spectrum.power[k], ++nlow;
    if (spectrum.frequency[k] >= 64) tail += spectrum.power[k], ++ntail;
  }
  EXPECT_LT(low / nlow, 0.1);
  EXPECT_NEAR(tail / ntail, 1.0, 0.2);
}

TEST(BlueNoise, RegularityIsTestedOnAccurateCapacities) {
  // The inner solves stop at Algorithm 1's ‖V - m‖₂ <= 0.1 m; each round's
  // regularity test must still see max_i |V_i - m| / m <= 0.1 / √n (with the
  // 2-norm alone, aliased points went undetected). Seed 40 takes two rounds.
  std::vector<pdm::BlueNoiseProgress> rounds;
  pdm::BlueNoiseOptions o;
  o.seed = 40;
  o.progress = [&](const pdm::BlueNoiseProgress& p) { rounds.push_back(p); };
  const auto r = pdm::blue_noise<2>(pdm::AnyDomain<2>(pdm::PeriodicBox<2>()), pdm::Uniform{}, 1024, o);
  ASSERT_EQ(int(rounds.size()), r.rounds);
  ASSERT_GE(r.rounds, 2);
  for (const auto& p : rounds) {
    EXPECT_GT(p.capacity_error, 0) << "round " << p.round;
    EXPECT_LE(p.capacity_error, 0.1 / 32) << "round " << p.round;
    EXPECT_EQ(p.aliased, r.aliased_per_round[std::size_t(p.round - 1)]);
  }
}

TEST(BlueNoise, RegularityStatisticsOfBNOT) {
  // Issue 29's goal on seeds 1-4 (1024 points, periodic): BNOT's three sets
  // have valence-6 shares 0.627-0.663 and mean nn 0.894-0.898; every seed's
  // share at most 0.72, their mean at most 0.68, δ_X within [0.72, 0.85];
  // the radial peak's mean below pdm's crystallizing 4.81 of before.
  double six = 0, peak = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto r = torus_1024(seed);
    const auto v = pdm::valences(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), r.points));
    const double share = pdm::share_of(v, 6);
    EXPECT_LE(share, 0.72) << "seed " << seed;
    six += share / 4;
    const auto nn = pdm::nearest_neighbour_stats(r.points, true);
    EXPECT_GE(nn.delta_min, 0.72) << "seed " << seed;
    EXPECT_LE(nn.delta_min, 0.85) << "seed " << seed;
    EXPECT_NEAR(nn.delta_mean, 0.896, 0.01) << "seed " << seed;
    const auto P = pdm::periodogram(r.points, 64);
    peak += pdm::spectrum_peak(P, pdm::radial_spectrum(P)).power / 4;
  }
  EXPECT_LE(six, 0.68);
  EXPECT_LT(peak, 4.81);
}

TEST(BlueNoise, RampBandsHaveTheStatisticsOfUniformBlueNoise) {
  // ρ = x² on the unit square, 4096 points in four bands of 1024 by the
  // density at them (BNOT's sets have 1024 points): inside each band, the
  // statistics goal of the uniform case, with distances in units of the local
  // hexagonal spacing d_hex √(M / ρ) (M = ∫ρ = 1/3) and valences of the cells
  // off the square's boundary. The lowest band (ρ < 0.4, x < 0.63) is left
  // out: there ρ falls to 0 and changes by a large factor over one local
  // spacing, so a local spacing does not describe a neighbourhood.
  auto rho = [](const pdm::Vec<2>& x) { return x[0] * x[0]; };
  pdm::BlueNoiseOptions o;
  o.seed = 1;
  const auto r = pdm::blue_noise<2>(pdm::AnyDomain<2>(pdm::Box<2>()), pdm::function_density<2>(rho), 4096, o);
  ASSERT_LE(r.max_relative_error, 1e-9);
  const pdm::PowerDiagram<2> vor(pdm::Box<2>(), r.points);
  auto valence = pdm::valences(vor);
  const auto boundary = pdm::meets_boundary(vor);
  for (std::size_t i = 0; i < valence.size(); ++i)
    if (boundary[i]) valence[i] = -1;
  const auto nn = pdm::nearest_neighbour_distances(r.points, false);
  std::vector<double> key, normalized;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    key.push_back(rho(r.points[i]));
    normalized.push_back(nn[i] / (pdm::hexagonal_spacing(4096) * std::sqrt(1.0 / 3 / key.back())));
  }
  const auto bands = pdm::band_statistics(key, valence, normalized, 4);
  for (std::size_t b = 1; b < 4; ++b) {
    SCOPED_TRACE("band " + std::to_string(b + 1));
    EXPECT_GT(bands[b].valence_count, bands[b].count / 2);  // most cells are off the boundary
    EXPECT_LE(bands[b].valence6_share, 0.72);
    EXPECT_GE(bands[b].delta_min, 0.72);
    EXPECT_LE(bands[b].delta_min, 0.85);
    EXPECT_NEAR(bands[b].delta_mean, 0.896, 0.01);
  }
}

TEST(BlueNoise, DeterministicForASeed) {
  const auto a = torus_1024(11), b = torus_1024(11);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) EXPECT_EQ(a.points[i], b.points[i]) << i;
}

TEST(BlueNoise, QuadraticRampQuarters) {
  // ρ ∝ x² on the unit square: the vertical quarters hold (k³ - (k-1)³)/64 of the ink.
  auto rho = pdm::function_density<2>([](const pdm::Vec<2>& x) { return x[0] * x[0]; });
  pdm::BlueNoiseOptions o;
  o.seed = 5;
  const auto r = pdm::blue_noise<2>(pdm::AnyDomain<2>(pdm::Box<2>()), rho, 1000, o);
  EXPECT_LE(r.max_relative_error, 1e-9);
  int count[4] = {0, 0, 0, 0};
  for (const auto& x : r.points) ++count[std::min(3, int(x[0] * 4))];
  const double expected[4] = {1.5625, 10.9375, 29.6875, 57.8125};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(count[k] / 10.0, expected[k], 0.5) << "quarter " << k;
}

TEST(BlueNoise, ThreeDimensionalTorus) {
  pdm::BlueNoiseOptions o;
  o.seed = 2;
  const auto r = pdm::blue_noise<3>(pdm::AnyDomain<3>(pdm::PeriodicBox<3>()), pdm::Uniform{}, 300, o);
  EXPECT_LE(r.max_relative_error, 1e-9);
  pdm::PowerDiagram<3> pd(pdm::PeriodicBox<3>(), r.points, r.weights);
  for (pdm::Index i = 0; i < pd.size(); ++i) EXPECT_NEAR(pd.volume(i) * 300, 1.0, 1e-9);
}

TEST(BlueNoise, BadInput) {
  EXPECT_THROW(pdm::blue_noise<2>(pdm::AnyDomain<2>(pdm::PeriodicBox<2>()), pdm::Uniform{}, 0), pdm::invalid_input);
  auto zero = pdm::function_density<2>([](const pdm::Vec<2>&) { return 0.0; });
  EXPECT_THROW(pdm::blue_noise<2>(pdm::AnyDomain<2>(pdm::Box<2>()), zero, 10), pdm::invalid_input);
}
