#ifndef PDM_SAMPLING_POINT_SET_ANALYSIS_HPP
#define PDM_SAMPLING_POINT_SET_ANALYSIS_HPP
// Spectral and spatial statistics of periodic 2D point sets in [0,1)^2, as used
// to evaluate blue noise (thesis 3.5; Ulichney 1987; PSA, UTK):
//   periodogram  P(k) = |Σ_j exp(-2πi k·x_j)|^2 / N for integer k,
//   radial power spectrum  P_r(f) = mean of P over the annulus |k| ≈ f,
//   anisotropy  10 log10( s^2(f) / P_r(f)^2 ), s^2 the variance on the annulus
//               (0 dB for white noise, whose P is exponentially distributed),
//   δ_X = d_min / d_hex and δ̄_X = mean nearest-neighbour distance / d_hex,
//   with d_hex = sqrt(2 / (sqrt(3) N)) the spacing of a hexagonal lattice,
//   spectral peak  the largest annulus mean of P_r and the mean power of the
//               frequencies below half the peak's radius (blue noise: ≈ 0),
//   density bands  the points split by the density at them into bands of
//               equal count, with each band's valence-6 share and distances in
//               units of the local hexagonal spacing d_hex √(M / (|Ω| ρ(x)))
//               (M = ∫ρ), for non-uniform densities (cells on the boundary of
//               the square left out of the valence share).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "pdm/core/types.hpp"

namespace pdm {

/// P(k) on the integer frequencies k ∈ [-K, K]^2, stored row-major with
/// index (ky + K) * (2K + 1) + (kx + K).
struct Periodogram {
  int K = 0;
  std::vector<double> values;
  double at(int kx, int ky) const { return values[std::size_t((ky + K) * (2 * K + 1) + (kx + K))]; }
};

inline void check_unit_torus_points(std::span<const Vec<2>> points) {
  if (points.empty()) throw invalid_input("point set analysis: no points");
  for (std::size_t j = 0; j < points.size(); ++j)
    if (!is_finite(points[j]) || (points[j].array() < 0).any() || (points[j].array() >= 1).any())
      throw invalid_input("point set analysis: point " + std::to_string(j) + " at " + to_string(points[j]) +
                          " is not in the unit torus [0,1)^2");
}

/// Direct evaluation: O(N K^2), exact (no binning of points), parallel over ky.
inline Periodogram periodogram(std::span<const Vec<2>> points, int K) {
  check_unit_torus_points(points);
  if (K < 1) throw invalid_input("periodogram: the frequency range K must be >= 1, got " + std::to_string(K));
  Periodogram P;
  P.K = K;
  const int side = 2 * K + 1;
  P.values.assign(std::size_t(side) * side, 0);
  const double N = double(points.size());
  tbb::parallel_for(-K, K + 1, [&](int ky) {
    std::vector<std::complex<double>> sum(side);
    for (const auto& x : points) {
      // exp(-2πi (kx x + ky y)) by recurrence in kx.
      const double two_pi = 2 * std::numbers::pi;
      const std::complex<double> step = std::polar(1.0, -two_pi * x[0]);
      std::complex<double> e = std::polar(1.0, -two_pi * (-K * x[0] + ky * x[1]));
      for (int kx = -K; kx <= K; ++kx) {
        sum[kx + K] += e;
        e *= step;
      }
    }
    for (int kx = -K; kx <= K; ++kx) P.values[std::size_t((ky + K) * side + kx + K)] = std::norm(sum[kx + K]) / N;
  });
  return P;
}

struct RadialSpectrum {
  std::vector<double> frequency;   ///< annulus centre |k| (integer radii 1..K)
  std::vector<double> power;       ///< mean P over the annulus
  std::vector<double> anisotropy_db;
  std::vector<int> count;          ///< frequencies in the annulus
};

/// Annuli of unit width around integer radii f = 1..K: k with round(|k|) = f.
inline RadialSpectrum radial_spectrum(const Periodogram& P) {
  const int K = P.K;
  std::vector<double> sum(K + 1, 0), sum2(K + 1, 0);
  std::vector<int> count(K + 1, 0);
  for (int ky = -K; ky <= K; ++ky)
    for (int kx = -K; kx <= K; ++kx) {
      const int f = int(std::lround(std::sqrt(double(kx * kx + ky * ky))));
      if (f < 1 || f > K) continue;
      const double v = P.at(kx, ky);
      sum[f] += v;
      sum2[f] += v * v;
      ++count[f];
    }
  RadialSpectrum r;
  for (int f = 1; f <= K; ++f) {
    if (count[f] < 2) continue;
    const double mean = sum[f] / count[f];
    const double var = (sum2[f] - count[f] * mean * mean) / (count[f] - 1);
    r.frequency.push_back(f);
    r.power.push_back(mean);
    r.anisotropy_db.push_back(mean > 0 ? 10 * std::log10(var / (mean * mean)) : std::numeric_limits<double>::quiet_NaN());
    r.count.push_back(count[f]);
  }
  return r;
}

struct NearestNeighbourStats {
  double d_hex = 0;         ///< sqrt(2 / (sqrt(3) N))
  double min_distance = 0;  ///< d_min
  double mean_distance = 0; ///< mean over points of the nearest-neighbour distance
  double delta_min = 0;     ///< δ_X = d_min / d_hex
  double delta_mean = 0;    ///< δ̄_X
};

/// Nearest-neighbour distance of every point, on the unit torus (periodic =
/// true) or in the unit square, with a uniform bucket grid (expected O(N)).
inline std::vector<double> nearest_neighbour_distances(std::span<const Vec<2>> points, bool periodic = true) {
  check_unit_torus_points(points);
  const std::size_t N = points.size();
  if (N < 2) throw invalid_input("nearest-neighbour statistics need at least 2 points");
  const int G = std::max(1, int(std::sqrt(double(N) / 2)));
  std::vector<std::vector<std::size_t>> grid(std::size_t(G) * G);
  auto bucket = [&](double v) { return std::min(G - 1, int(v * G)); };
  for (std::size_t j = 0; j < N; ++j) grid[std::size_t(bucket(points[j][1]) * G + bucket(points[j][0]))].push_back(j);
  std::vector<double> nn(N);
  tbb::parallel_for(std::size_t(0), N, [&](std::size_t j) {
    const Vec<2>& x = points[j];
    const int bx = bucket(x[0]), by = bucket(x[1]);
    double best = std::numeric_limits<double>::max();
    // Search rings of buckets; ring r lies at least (r-1)/G away from x.
    const int max_ring = periodic ? G / 2 + 1 : G;
    for (int ring = 0; ring <= max_ring; ++ring) {
      if (ring >= 2 && double(ring - 1) / G > std::sqrt(best)) break;
      for (int dy = -ring; dy <= ring; ++dy)
        for (int dx = -ring; dx <= ring; ++dx) {
          if (std::max(std::abs(dx), std::abs(dy)) != ring) continue;
          int gx = bx + dx, gy = by + dy;
          if (periodic) {
            gx = ((gx % G) + G) % G;
            gy = ((gy % G) + G) % G;
          } else if (gx < 0 || gy < 0 || gx >= G || gy >= G) {
            continue;
          }
          for (std::size_t k : grid[std::size_t(gy * G + gx)]) {
            if (k == j) continue;
            Vec<2> d = points[k] - x;
            if (periodic) d -= d.array().round().matrix();
            best = std::min(best, d.squaredNorm());
          }
        }
    }
    nn[j] = std::sqrt(best);
  });
  return nn;
}

/// d_hex = sqrt(2 / (sqrt(3) N)): the spacing of a hexagonal lattice of N
/// points in the unit square.
inline double hexagonal_spacing(std::size_t N) { return std::sqrt(2 / (std::sqrt(3.0) * double(N))); }

inline NearestNeighbourStats nearest_neighbour_stats(std::span<const Vec<2>> points, bool periodic = true) {
  const auto nn = nearest_neighbour_distances(points, periodic);
  NearestNeighbourStats s;
  s.d_hex = hexagonal_spacing(points.size());
  s.min_distance = *std::min_element(nn.begin(), nn.end());
  double total = 0;
  for (double d : nn) total += d;  // fixed order: independent of threads
  s.mean_distance = total / double(points.size());
  s.delta_min = s.min_distance / s.d_hex;
  s.delta_mean = s.mean_distance / s.d_hex;
  return s;
}

struct SpectrumPeak {
  double frequency = 0;            ///< |k| of the annulus with the largest mean power
  double power = 0;                ///< that mean power (radial peak)
  double low_frequency_power = 0;  ///< mean P(k) over 0 < |k| < frequency / 2
  int low_frequencies = 0;         ///< how many k that mean is over
};

/// The radial spectrum's peak and the power below half its frequency.
inline SpectrumPeak spectrum_peak(const Periodogram& P, const RadialSpectrum& r) {
  if (r.power.empty()) throw invalid_input("spectrum_peak: the radial spectrum is empty");
  const auto top = std::max_element(r.power.begin(), r.power.end()) - r.power.begin();
  SpectrumPeak s;
  s.frequency = r.frequency[std::size_t(top)];
  s.power = r.power[std::size_t(top)];
  const double cut2 = s.frequency * s.frequency / 4;
  double sum = 0;
  for (int ky = -P.K; ky <= P.K; ++ky)
    for (int kx = -P.K; kx <= P.K; ++kx) {
      const double k2 = double(kx * kx + ky * ky);
      if (k2 == 0 || !(k2 < cut2)) continue;
      sum += P.at(kx, ky);
      ++s.low_frequencies;
    }
  s.low_frequency_power = s.low_frequencies ? sum / s.low_frequencies : 0;
  return s;
}

/// Share of the values equal to `v` (the valence-6 share of a valence list).
inline double share_of(std::span<const Index> values, Index v) {
  if (values.empty()) return 0;
  return double(std::count(values.begin(), values.end(), v)) / double(values.size());
}

struct BandStatistics {
  double lower = 0, upper = 0;  ///< range of the key (density) in the band
  Index count = 0;
  Index valence_count = 0;      ///< points of the band with a valence (>= 0)
  double valence6_share = 0;    ///< among those
  double delta_min = 0;   ///< min over the band of nn / local spacing
  double delta_mean = 0;  ///< mean over the band of nn / local spacing
};

/// Points sorted by `key` (the density at them) into `bands` bands of equal
/// count; per band, the valence-6 share and the nearest-neighbour distance in
/// units of the local spacing (`normalized_nn[i]` = nn_i / local d_hex). A
/// negative valence leaves the point out of the share (a cell on the domain's
/// boundary, whose valence counts only its neighbours inside).
inline std::vector<BandStatistics> band_statistics(std::span<const double> key, std::span<const Index> valence,
                                                   std::span<const double> normalized_nn, int bands) {
  const std::size_t N = key.size();
  if (valence.size() != N || normalized_nn.size() != N)
    throw invalid_input("band_statistics: " + std::to_string(N) + " keys, " + std::to_string(valence.size()) +
                        " valences, " + std::to_string(normalized_nn.size()) + " distances");
  if (bands < 1 || std::size_t(bands) > N)
    throw invalid_input("band_statistics: " + std::to_string(bands) + " bands for " + std::to_string(N) + " points");
  std::vector<std::size_t> order(N);
  for (std::size_t i = 0; i < N; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  std::vector<BandStatistics> out(static_cast<std::size_t>(bands));
  for (int b = 0; b < bands; ++b) {
    const std::size_t lo = N * std::size_t(b) / std::size_t(bands), hi = N * std::size_t(b + 1) / std::size_t(bands);
    auto& s = out[std::size_t(b)];
    s.lower = key[order[lo]];
    s.upper = key[order[hi - 1]];
    s.count = Index(hi - lo);
    s.delta_min = std::numeric_limits<double>::infinity();
    double six = 0, total = 0;
    for (std::size_t k = lo; k < hi; ++k) {
      six += valence[order[k]] == 6;
      s.valence_count += valence[order[k]] >= 0;
      total += normalized_nn[order[k]];
      s.delta_min = std::min(s.delta_min, normalized_nn[order[k]]);
    }
    s.valence6_share = s.valence_count ? six / double(s.valence_count) : 0;
    s.delta_mean = total / double(hi - lo);
  }
  return out;
}

}  // namespace pdm

#endif  // PDM_SAMPLING_POINT_SET_ANALYSIS_HPP
