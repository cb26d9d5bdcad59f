#ifndef PDM_TESTS_FLUID_FLUID_FIXTURES_HPP
#define PDM_TESTS_FLUID_FLUID_FIXTURES_HPP
// Scenes shared by the fluid tests.
#include <cmath>
#include <numbers>

#include "pdm/fluid/fluid.hpp"

namespace pdm_test {

constexpr double pi = std::numbers::pi;

/// Taylor–Green on the periodic unit square: u = (-cos 2πx sin 2πy, sin 2πx cos 2πy).
inline pdm::Vec<2> taylor_green(const pdm::Vec<2>& x) {
  return {-std::cos(2 * pi * x[0]) * std::sin(2 * pi * x[1]), std::sin(2 * pi * x[0]) * std::cos(2 * pi * x[1])};
}

inline pdm::FluidParticles<2> taylor_green_particles(pdm::Index n, std::uint64_t seed = 1) {
  pdm::FluidFields<2> f;
  f.velocity = taylor_green;
  pdm::FluidInitOptions o;
  o.seed = seed;
  return pdm::centroidal_particles<2>(pdm::PeriodicBox<2>(), n, f, o);
}

/// Volume-weighted relative L2 error of the particle velocities against u.
template <class F>
double relative_l2_error(const pdm::FluidSolver<2>& s, F&& u) {
  double e = 0, r = 0;
  for (pdm::Index i = 0; i < s.size(); ++i) {
    const pdm::Vec<2> x = s.particles().position[i];
    e += s.particles().target_volume[i] * (s.particles().velocity[i] - u(x)).squaredNorm();
    r += s.particles().target_volume[i] * u(x).squaredNorm();
  }
  return std::sqrt(e / r);
}

}  // namespace pdm_test

#endif  // PDM_TESTS_FLUID_FLUID_FIXTURES_HPP
