#ifndef PDM_TESTS_METRIC_METRIC_FIXTURES_HPP
#define PDM_TESTS_METRIC_METRIC_FIXTURES_HPP
// Meshes with known augmented metrics for the round trips of thesis 6.4, and
// the comparisons modulo the gauges the thesis states.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "pdm/metric/measures.hpp"
#include "surface/surface_fixtures.hpp"

namespace pdm_test {

/// Torus (R, r) with nu x nv vertices, each quad split along alternating
/// diagonals, vertices jittered along the surface parameters.
inline pdm::SurfaceMesh<> torus_mesh(int nu, int nv, double R = 1, double r = 0.45, double jitter = 0.15,
                                     unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(-1, 1);
  pdm::PointList<3> p;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double a = 2 * std::numbers::pi * (i + jitter * u01(rng)) / nu;
      const double b = 2 * std::numbers::pi * (j + jitter * u01(rng)) / nv;
      p.push_back(V3((R + r * std::cos(b)) * std::cos(a), (R + r * std::cos(b)) * std::sin(a), r * std::sin(b)));
    }
  Faces f;
  auto id = [&](int i, int j) { return Index(((j + nv) % nv) * nu + (i + nu) % nu); };
  pdm::split_grid_quads(f, nu, nv, id);
  return pdm::SurfaceMesh<>(std::move(p), std::move(f));
}

/// Lengths multiplied by factors in [1 - a, 1 + a] (a start that is not the answer).
inline std::vector<double> jittered(std::span<const double> x, double a, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(1 - a, 1 + a);
  std::vector<double> out(x.begin(), x.end());
  for (auto& v : out) v *= u(rng);
  return out;
}

/// max_e |s l_e - l̄_e| / l̄_e with s the least-squares scale (the global-scale gauge).
inline double length_error_after_scale(std::span<const double> l, std::span<const double> truth) {
  double num = 0, den = 0;
  for (std::size_t e = 0; e < l.size(); ++e) num += l[e] * truth[e], den += l[e] * l[e];
  const double s = num / den;
  double worst = 0;
  for (std::size_t e = 0; e < l.size(); ++e) worst = std::max(worst, std::abs(s * l[e] - truth[e]) / truth[e]);
  return worst;
}

/// max_i |w_i - c - w̄_i| / l², c the mean difference (weights up to a constant).
inline double weight_error_after_shift(std::span<const double> w, std::span<const double> truth, double length2) {
  double c = 0;
  for (std::size_t i = 0; i < w.size(); ++i) c += w[i] - truth[i];
  c /= double(w.size());
  double worst = 0;
  for (std::size_t i = 0; i < w.size(); ++i) worst = std::max(worst, std::abs(w[i] - c - truth[i]) / length2);
  return worst;
}

inline double mean_length(const pdm::SurfaceMesh<>& m) {
  double s = 0;
  for (Index e = 0; e < m.num_edges(); ++e) s += m.length(e);
  return s / double(m.num_edges());
}

}  // namespace pdm_test

#endif  // PDM_TESTS_METRIC_METRIC_FIXTURES_HPP
