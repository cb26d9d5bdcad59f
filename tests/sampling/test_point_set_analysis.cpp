#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "pdm/power/power_diagram.hpp"
#include "pdm/sampling/point_set_analysis.hpp"
#include "pdm/sampling/regularity.hpp"

namespace {

pdm::PointList<2> white_noise(std::size_t n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0, 1);
  pdm::PointList<2> p(n);
  for (auto& x : p) x = {u(g), u(g)};
  return p;
}

// Brute-force nearest neighbour distances (periodic minimum image).
std::vector<double> brute_nn(const pdm::PointList<2>& p, bool periodic) {
  std::vector<double> nn(p.size(), 1e300);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (i == j) continue;
      pdm::Vec<2> d = p[j] - p[i];
      if (periodic)
        for (int k = 0; k < 2; ++k) d[k] -= std::round(d[k]);
      nn[i] = std::min(nn[i], d.norm());
    }
  return nn;
}

}  // namespace

TEST(PointSetAnalysis, NearestNeighboursMatchBruteForce) {
  for (bool periodic : {true, false})
    for (std::size_t n : {2u, 3u, 17u, 500u}) {
      const auto p = white_noise(n, 7 + n);
      const auto nn = brute_nn(p, periodic);
      const auto s = pdm::nearest_neighbour_stats(p, periodic);
      double mn = 1e300, mean = 0;
      for (double d : nn) mn = std::min(mn, d), mean += d;
      mean /= double(n);
      EXPECT_DOUBLE_EQ(s.min_distance, mn) << n << " periodic " << periodic;
      EXPECT_NEAR(s.mean_distance, mean, 1e-15) << n;
      EXPECT_DOUBLE_EQ(s.d_hex, std::sqrt(2 / (std::sqrt(3.0) * double(n))));
    }
}

TEST(PointSetAnalysis, StaggeredLatticeDistances) {
  // Rows of M points spaced 1/M, R rows spaced 1/R, odd rows offset by 1/(2M):
  // nearest neighbours at min(1/M, sqrt(1/(2M)^2 + 1/R^2)) for every point.
  const int M = 20, R = 24;
  pdm::PointList<2> p;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < M; ++c) p.push_back({(c + 0.5 * (r % 2) + 0.25) / M, (r + 0.5) / R});
  const double expected = std::min(1.0 / M, std::hypot(0.5 / M, 1.0 / R));
  const auto s = pdm::nearest_neighbour_stats(p, true);
  EXPECT_NEAR(s.min_distance, expected, 1e-14);
  EXPECT_NEAR(s.mean_distance, expected, 1e-14);
  EXPECT_NEAR(s.delta_min, expected / std::sqrt(2 / (std::sqrt(3.0) * M * R)), 1e-12);
  // Jitter by at most eps moves each distance by at most 2 eps.
  std::mt19937 g(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const double eps = 0.05 / M;
  for (auto& x : p) x += pdm::Vec<2>(u(g), u(g)) * eps / std::sqrt(2.0);
  const auto j = pdm::nearest_neighbour_stats(p, true);
  EXPECT_GE(j.min_distance, expected - 2 * eps);
  EXPECT_LE(j.min_distance, expected + 2 * eps);
}

TEST(PointSetAnalysis, PeriodogramMatchesDirectSum) {
  const auto p = white_noise(37, 11);
  const int K = 6;
  const auto P = pdm::periodogram(p, K);
  for (int ky = -K; ky <= K; ++ky)
    for (int kx = -K; kx <= K; ++kx) {
      std::complex<double> s = 0;
      for (const auto& x : p) s += std::exp(std::complex<double>(0, -2 * std::numbers::pi * (kx * x[0] + ky * x[1])));
      EXPECT_NEAR(P.at(kx, ky), std::norm(s) / 37.0, 1e-9) << kx << " " << ky;
    }
  EXPECT_NEAR(P.at(0, 0), 37.0, 1e-9);  // DC term equals N
}

TEST(PointSetAnalysis, GridPeriodogramIsADiracComb) {
  // x = (a/M, b/M): P(k) = N when k ≡ 0 (mod M), else 0.
  const int M = 8;
  pdm::PointList<2> p;
  for (int a = 0; a < M; ++a)
    for (int b = 0; b < M; ++b) p.push_back({double(a) / M, double(b) / M});
  const auto P = pdm::periodogram(p, 2 * M);
  for (int ky = -2 * M; ky <= 2 * M; ++ky)
    for (int kx = -2 * M; kx <= 2 * M; ++kx) {
      const bool on = kx % M == 0 && ky % M == 0;
      EXPECT_NEAR(P.at(kx, ky), on ? double(M * M) : 0.0, 1e-9) << kx << " " << ky;
    }
}

TEST(PointSetAnalysis, WhiteNoiseHasFlatSpectrumAndNoAnisotropy) {
  // For N uniform points, E[P(k)] = 1 for k != 0 and P is ~exponential, so the
  // annulus variance equals the squared mean: 0 dB anisotropy on average.
  const auto p = white_noise(2000, 5);
  const auto P = pdm::periodogram(p, 40);
  const auto r = pdm::radial_spectrum(P);
  double mean_power = 0, mean_aniso = 0;
  int cnt = 0;
  for (std::size_t f = 0; f < r.power.size(); ++f) {
    if (r.frequency[f] < 10) continue;  // annuli with enough samples
    mean_power += r.power[f];
    mean_aniso += r.anisotropy_db[f];
    ++cnt;
  }
  mean_power /= cnt;
  mean_aniso /= cnt;
  EXPECT_NEAR(mean_power, 1.0, 0.05);
  EXPECT_NEAR(mean_aniso, 0.0, 0.5);
}

TEST(PointSetAnalysis, RejectsBadInput) {
  pdm::PointList<2> p = {{0.5, 0.5}, {1.0, 0.2}};
  try {
    pdm::periodogram(p, 4);
    FAIL();
  } catch (const pdm::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("point 1"), std::string::npos);
  }
  EXPECT_THROW(pdm::nearest_neighbour_stats(pdm::PointList<2>{{0.5, 0.5}}), pdm::invalid_input);
  EXPECT_THROW(pdm::periodogram(pdm::PointList<2>{}, 4), pdm::invalid_input);
  EXPECT_THROW(pdm::periodogram(pdm::PointList<2>{{0.1, 0.1}}, 0), pdm::invalid_input);
}

namespace {

// A staggered lattice of R rows of M points; R = 30, M = 26 is within 0.04%
// of hexagonal (row spacing 1/30 against the hexagon's √3/2 · 1/26).
pdm::PointList<2> staggered(int M, int R, bool stagger) {
  pdm::PointList<2> q;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < M; ++c) q.push_back({(c + (stagger ? 0.5 * (r % 2) : 0.0) + 0.25) / M, (r + 0.5) / R});
  return q;
}

}  // namespace

TEST(PointSetAnalysis, HexagonalLatticeStatistics) {
  const int M = 26, R = 30;
  const auto q = staggered(M, R, true);
  const auto nn = pdm::nearest_neighbour_stats(q, true);
  // Nearest distance from the geometry: min(1/M, |(1/(2M), 1/R)|).
  const double d = std::min(1.0 / M, std::hypot(0.5 / M, 1.0 / R));
  EXPECT_NEAR(nn.delta_min, d / std::sqrt(2 / (std::sqrt(3.0) * M * R)), 1e-12);
  EXPECT_NEAR(nn.delta_min, 1.0, 1e-3);
  EXPECT_NEAR(nn.delta_mean, nn.delta_min, 1e-12);
  const auto v = pdm::valences(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), q));
  EXPECT_EQ(pdm::share_of(v, 6), 1.0);
  // A square lattice: cocircular sites, zero-length facets not counted.
  const auto sq = pdm::valences(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), staggered(20, 20, false)));
  EXPECT_EQ(pdm::share_of(sq, 4), 1.0);
}

TEST(PointSetAnalysis, BoundaryCellsOfAClippedDiagram) {
  // A 10 x 10 grid of cell centres in the unit square: the 36 cells of the
  // outer ring meet the boundary, the 64 inside do not; on the torus none does.
  pdm::PointList<2> q;
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 10; ++c) q.push_back({(c + 0.5) / 10, (r + 0.5) / 10});
  const auto box = pdm::meets_boundary(pdm::PowerDiagram<2>(pdm::Box<2>(), q));
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 10; ++c)
      EXPECT_EQ(bool(box[std::size_t(10 * r + c)]), r == 0 || r == 9 || c == 0 || c == 9) << r << " " << c;
  const auto torus = pdm::meets_boundary(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), q));
  EXPECT_EQ(std::count(torus.begin(), torus.end(), 1), 0);
}

TEST(PointSetAnalysis, SpectrumPeakAndLowFrequencies) {
  // A lattice's periodogram is N on its reciprocal lattice and 0 elsewhere:
  // for the 20 x 20 square grid the first peak is at |k| = 20 (power N over
  // the annulus' 4 lattice points of its members), nothing below.
  const auto q = staggered(20, 20, false);
  const auto P = pdm::periodogram(q, 30);
  const auto r = pdm::radial_spectrum(P);
  const auto peak = pdm::spectrum_peak(P, r);
  EXPECT_EQ(peak.frequency, 20);
  EXPECT_LT(peak.low_frequency_power, 1e-20);
  EXPECT_GT(peak.low_frequencies, 0);
  // White noise: the low-frequency mean recomputed from its definition.
  const auto w = white_noise(2000, 5);
  const auto Pw = pdm::periodogram(w, 40);
  const auto rw = pdm::radial_spectrum(Pw);
  const auto pw = pdm::spectrum_peak(Pw, rw);
  EXPECT_EQ(pw.power, *std::max_element(rw.power.begin(), rw.power.end()));
  double sum = 0;
  int count = 0;
  for (int ky = -40; ky <= 40; ++ky)
    for (int kx = -40; kx <= 40; ++kx)
      if ((kx || ky) && std::hypot(kx, ky) < pw.frequency / 2) sum += Pw.at(kx, ky), ++count;
  EXPECT_EQ(pw.low_frequencies, count);
  if (count > 0) {
    EXPECT_NEAR(pw.low_frequency_power, sum / count, 1e-12);
  } else {
    EXPECT_EQ(pw.low_frequency_power, 0.0);
  }
}

TEST(PointSetAnalysis, BandStatistics) {
  const std::vector<double> key{0.4, 0.1, 0.3, 0.2};
  const std::vector<pdm::Index> valence{6, 5, 6, 7};
  const std::vector<double> nn{0.9, 0.7, 0.8, 1.0};
  const auto b = pdm::band_statistics(key, valence, nn, 2);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].lower, 0.1);
  EXPECT_EQ(b[0].upper, 0.2);
  EXPECT_EQ(b[0].valence6_share, 0.0);
  EXPECT_NEAR(b[0].delta_mean, 0.85, 1e-15);
  EXPECT_EQ(b[0].delta_min, 0.7);
  EXPECT_EQ(b[1].valence6_share, 1.0);
  EXPECT_EQ(b[1].delta_min, 0.8);
  // A negative valence (a boundary cell) is left out of the share only.
  const std::vector<pdm::Index> with_boundary{6, 5, -1, 7};
  const auto c = pdm::band_statistics(key, with_boundary, nn, 2);
  EXPECT_EQ(c[1].count, 2);
  EXPECT_EQ(c[1].valence_count, 1);
  EXPECT_EQ(c[1].valence6_share, 1.0);
  EXPECT_EQ(c[1].delta_min, 0.8);
  EXPECT_EQ(c[0].valence_count, 2);
  EXPECT_EQ(c[0].valence6_share, 0.0);
  EXPECT_THROW(pdm::band_statistics(key, valence, nn, 5), pdm::invalid_input);
  EXPECT_THROW(pdm::band_statistics(key, std::span<const pdm::Index>(valence).first(2), nn, 2), pdm::invalid_input);
}
