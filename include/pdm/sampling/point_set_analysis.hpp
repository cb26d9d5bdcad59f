#ifndef PDM_SAMPLING_POINT_SET_ANALYSIS_HPP
#define PDM_SAMPLING_POINT_SET_ANALYSIS_HPP
// Spectral and spatial statistics of periodic 2D point sets in [0,1)^2, as used
// to evaluate blue noise (thesis 3.5; Ulichney 1987; PSA, UTK):
//   periodogram  P(k) = |Σ_j exp(-2πi k·x_j)|^2 / N for integer k,
//   radial power spectrum  P_r(f) = mean of P over the annulus |k| ≈ f,
//   anisotropy  10 log10( s^2(f) / P_r(f)^2 ), s^2 the variance on the annulus
//               (0 dB for white noise, whose P is exponentially distributed),
//   δ_X = d_min / d_hex and δ̄_X = mean nearest-neighbour distance / d_hex,
//   with d_hex = sqrt(2 / (sqrt(3) N)) the spacing of a hexagonal lattice.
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

/// Nearest-neighbour distances on the unit torus (periodic = true) or in the
/// unit square, with a uniform bucket grid (expected O(N)).
inline NearestNeighbourStats nearest_neighbour_stats(std::span<const Vec<2>> points, bool periodic = true) {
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
  NearestNeighbourStats s;
  s.d_hex = std::sqrt(2 / (std::sqrt(3.0) * double(N)));
  s.min_distance = *std::min_element(nn.begin(), nn.end());
  double total = 0;
  for (double d : nn) total += d;  // fixed order: independent of threads
  s.mean_distance = total / double(N);
  s.delta_min = s.min_distance / s.d_hex;
  s.delta_mean = s.mean_distance / s.d_hex;
  return s;
}

}  // namespace pdm

#endif  // PDM_SAMPLING_POINT_SET_ANALYSIS_HPP
