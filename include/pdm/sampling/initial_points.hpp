#ifndef PDM_SAMPLING_INITIAL_POINTS_HPP
#define PDM_SAMPLING_INITIAL_POINTS_HPP
// Random points conforming to a density ρ (Algorithm 1, line 2), reproducible
// for a seed: rejection sampling in the domain's bounding box against an upper
// bound of ρ. A density may provide `upper_bound()` (ImageDensity: its largest
// pixel); otherwise the bound is estimated on a grid and doubled, and any
// sample above it raises the bound (and restarts), so the draw stays exact.
#include <random>
#include <variant>

#include "pdm/domain/any_domain.hpp"

namespace pdm {

namespace detail {
template <int D>
bool strictly_inside(const AnyDomain<D>& domain, const Vec<D>& x) {
  return std::visit(
      [&](const auto& d) {
        using Dom = std::decay_t<decltype(d)>;
        if constexpr (Dom::is_periodic) {
          return d.contains(x);
        } else {
          if (!d.contains(x)) return false;
          for (const auto& h : d.halfspaces())
            if (!(h.signed_distance(x) < 0)) return false;
          return true;
        }
      },
      domain);
}
template <int D>
std::pair<Vec<D>, Vec<D>> bounds(const AnyDomain<D>& domain) {
  return std::visit([](const auto& d) { return std::pair<Vec<D>, Vec<D>>(d.lower(), d.upper()); }, domain);
}
}  // namespace detail

template <int D, class Rho>
PointList<D> initial_points(const AnyDomain<D>& domain, const Rho& density, Index n, std::uint64_t seed) {
  if (n <= 0) throw invalid_input("initial_points: the number of points must be positive, got " + std::to_string(n));
  const auto [lo, hi] = detail::bounds<D>(domain);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  auto draw_box = [&] {
    Vec<D> x;
    for (int k = 0; k < D; ++k) x[k] = lo[k] + (hi[k] - lo[k]) * unit(rng);
    return x;
  };
  double bound = 0;
  if constexpr (requires { density.upper_bound(); }) {
    bound = double(density.upper_bound());
  } else {
    const int g = D == 2 ? 64 : D == 3 ? 16 : 6;
    std::array<int, D> z{};
    for (;;) {
      Vec<D> x;
      for (int k = 0; k < D; ++k) x[k] = lo[k] + (hi[k] - lo[k]) * (z[k] + 0.5) / g;
      if (detail::strictly_inside<D>(domain, x)) bound = std::max(bound, double(density.value(x)));
      int k = 0;
      while (k < D && ++z[k] == g) z[k++] = 0;
      if (k == D) break;
    }
    bound *= 2;
  }
  if (!(bound > 0) || !std::isfinite(bound))
    throw invalid_input("initial_points: the density is zero (or not finite) everywhere in the domain");
  PointList<D> points;
  points.reserve(n);
  const std::size_t max_trials = std::size_t(1000) * std::size_t(n) + 100000;
  std::size_t trials = 0;
  while (Index(points.size()) < n) {
    if (++trials > max_trials)
      throw invalid_input("initial_points: rejection sampling found almost no mass; is the density zero in the domain?");
    const Vec<D> x = draw_box();
    if (!detail::strictly_inside<D>(domain, x)) continue;
    const double v = double(density.value(x));
    if (!(v >= 0) || !std::isfinite(v)) throw invalid_input("initial_points: the density is negative or not finite at " + to_string(x));
    if (v > bound) {  // the estimated bound was too low: start over with a safe one
      bound = 2 * v;
      points.clear();
      continue;
    }
    if (unit(rng) * bound < v) points.push_back(x);
  }
  return points;
}

}  // namespace pdm

#endif  // PDM_SAMPLING_INITIAL_POINTS_HPP
