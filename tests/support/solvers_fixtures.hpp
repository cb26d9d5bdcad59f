#ifndef PDM_TESTS_SUPPORT_SOLVERS_FIXTURES_HPP
#define PDM_TESTS_SUPPORT_SOLVERS_FIXTURES_HPP
// Random and degenerate site sets shared by tests/operators, tests/solvers and
// tests/density.
#include <random>

#include "pdm/density/image.hpp"
#include "pdm/power/power_diagram.hpp"

namespace pdm_test {

/// A size x size image on the unit square with values in [0.2, 1.2), a
/// fraction `zero_fraction` of the pixels set to 0.
inline pdm::ImageDensity random_image(int size, unsigned seed, double zero_fraction = 0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> v(std::size_t(size) * size);
  for (auto& x : v) x = u(rng) < zero_fraction ? 0.0 : 0.2 + u(rng);
  return pdm::ImageDensity(size, size, std::move(v), pdm::Vec<2>(0, 0), pdm::Vec<2>(1, 1));
}

/// n uniform random sites strictly inside [lo, hi]^D (margin keeps them off ∂Ω).
template <int D>
pdm::PointList<D> random_sites(int n, unsigned seed, double lo = 0, double hi = 1, double margin = 1e-3) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(lo + margin * (hi - lo), hi - margin * (hi - lo));
  pdm::PointList<D> q(n);
  for (auto& p : q)
    for (int k = 0; k < D; ++k) p[k] = u(rng);
  return q;
}

/// Sites of a regular grid (cospherical quadruples: zero-length facets), jittered by `jitter`.
template <int D>
pdm::PointList<D> grid_sites(int per_axis, double jitter = 0, unsigned seed = 1) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  pdm::PointList<D> q;
  int total = 1;
  for (int k = 0; k < D; ++k) total *= per_axis;
  for (int id = 0; id < total; ++id) {
    pdm::Vec<D> p;
    int r = id;
    for (int k = 0; k < D; ++k) {
      p[k] = (r % per_axis + 0.5) / per_axis + (jitter > 0 ? u(rng) : 0.0);
      r /= per_axis;
    }
    q.push_back(p);
  }
  return q;
}

inline std::vector<double> random_weights(int n, double scale, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> w(n);
  for (auto& x : w) x = u(rng);
  return w;
}

}  // namespace pdm_test

#endif  // PDM_TESTS_SUPPORT_SOLVERS_FIXTURES_HPP
