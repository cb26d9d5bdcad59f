// Multiphase power particles (4.4.3, 4.4.4): the surface-tension pressure
// jump of a round drop (Laplace: τ/R), a square drop relaxing towards a
// circle, the early growth of the Rayleigh–Taylor instability (√(A g k)),
// and an incompressible phase next to a compressible one (Dirichlet pressure
// at the compressible particles).
#include <gtest/gtest.h>

#include "fluid/fluid_fixtures.hpp"

using pdm::Index;
using P2 = pdm::Vec<2>;

namespace {

pdm::FluidParticles<2> drop(Index n, std::function<bool(const P2&)> inside) {
  pdm::FluidFields<2> f;
  f.density = [inside](const P2& x) { return inside(x) ? 2.0 : 1.0; };
  f.phase = [inside](const P2& x) { return inside(x) ? 1 : 0; };
  return pdm::centroidal_particles<2>(pdm::PeriodicBox<2>(), n, f);
}

/// Variance of the distance to the drop's centre of the dense particles with a
/// light neighbour.
double boundary_radius_variance(const pdm::FluidSolver<2>& s) {
  const auto& p = s.particles();
  P2 centre = P2::Zero();
  double mass = 0;
  for (Index i = 0; i < s.size(); ++i)
    if (p.phase[i] == 1) centre += p.mass[i] * p.position[i], mass += p.mass[i];
  centre /= mass;
  std::vector<char> boundary(s.size(), 0);
  for (const auto& f : s.diagram().facets())
    if (f.area > 0 && p.phase[f.i] != p.phase[f.j]) boundary[p.phase[f.i] == 1 ? f.i : f.j] = 1;
  double sum = 0, sum2 = 0, count = 0;
  for (Index i = 0; i < s.size(); ++i)
    if (boundary[i]) {
      const double r = (p.position[i] - centre).norm();
      sum += r, sum2 += r * r, count += 1;
    }
  return sum2 / count - (sum / count) * (sum / count);
}

}  // namespace

// A round drop at rest: the pressure inside exceeds the pressure outside by
// τ/R (Laplace), from the curvature κ = -D n (4.4.4) alone.
TEST(SurfaceTension, PressureJumpOfARoundDropIsTauOverR) {
  const double radius = 0.25, tau = 0.05;
  const P2 centre(0.5, 0.5);
  pdm::FluidOptions<2> options;
  options.surface_tension = tau;
  pdm::FluidSolver<2> solver(pdm::PeriodicBox<2>(),
                             drop(4096, [&](const P2& x) { return (x - centre).norm() < radius; }), options);
  solver.step(1e-3);
  const double h = 1.0 / 64;
  double in = 0, out = 0, nin = 0, nout = 0;
  for (Index i = 0; i < solver.size(); ++i) {
    const double r = (solver.particles().position[i] - centre).norm();
    if (r < radius - 3 * h) in += solver.particles().pressure[i], nin += 1;
    if (r > radius + 3 * h) out += solver.particles().pressure[i], nout += 1;
  }
  const double jump = in / nin - out / nout;
  EXPECT_NEAR(jump, tau / radius, 0.1 * tau / radius) << "Laplace pressure jump";
}

// A square drop becomes round: the variance of its boundary radius falls 10x.
TEST(SurfaceTension, SquareDropRelaxesTowardsACircle) {
  pdm::FluidOptions<2> options;
  options.surface_tension = 0.1;
  options.viscosity = 0.02;
  pdm::FluidSolver<2> solver(pdm::PeriodicBox<2>(), drop(2500, [](const P2& x) {
                               return std::abs(x[0] - 0.5) < 0.2 && std::abs(x[1] - 0.5) < 0.2;
                             }),
                             options);
  const double before = boundary_radius_variance(solver);
  for (int s = 0; s < 300; ++s) solver.step(0.002);
  const double after = boundary_radius_variance(solver);
  EXPECT_LT(after, before / 10) << "variance of the boundary radius " << before << " -> " << after;
}

// Heavy fluid on light fluid under gravity, interface y = 1 + a cos(kx) in
// [0,1]x[0,2]: the mode cos(kx) of the vertical velocity grows like
// sinh(σt), σ = √(A g k) (A the Atwood number; tanh(kH) = 1 - 1e-5 here).
TEST(RayleighTaylor, EarlyGrowthRateIsSqrtAgk) {
  const double heavy = 3, light = 1, g = 1, k = 2 * pdm_test::pi, a = 0.02;
  const double atwood = (heavy - light) / (heavy + light), sigma = std::sqrt(atwood * g * k);
  auto above = [&](const P2& x) { return x[1] > 1 + a * std::cos(k * x[0]); };
  pdm::FluidFields<2> f;
  f.density = [&](const P2& x) { return above(x) ? heavy : light; };
  f.phase = [&](const P2& x) { return above(x) ? 1 : 0; };
  const pdm::AnyDomain<2> domain = pdm::Box<2>(P2(0, 0), P2(1, 2));
  pdm::FluidOptions<2> options;
  options.gravity = P2(0, -g);
  pdm::FluidSolver<2> solver(domain, pdm::centroidal_particles<2>(domain, 6400, f), options);
  auto mode = [&] {
    double w = 0;
    for (Index i = 0; i < solver.size(); ++i)
      w += solver.particles().mass[i] * solver.particles().velocity[i][1] * std::cos(k * solver.particles().position[i][0]);
    return w;
  };
  const double dt = 0.01, t1 = 0.3, t2 = 0.6;
  double w1 = 0, w2 = 0;
  for (int s = 1; s <= 60; ++s) {
    solver.step(dt);
    if (s == int(std::lround(t1 / dt))) w1 = mode();
    if (s == int(std::lround(t2 / dt))) w2 = mode();
  }
  // σ from w2/w1 = sinh(σ t2)/sinh(σ t1), increasing in σ: bisection.
  double lo = 0.01, hi = 20;
  for (int it = 0; it < 100; ++it) {
    const double mid = (lo + hi) / 2;
    (std::sinh(mid * t2) / std::sinh(mid * t1) < w2 / w1 ? lo : hi) = mid;
  }
  EXPECT_NEAR(lo, sigma, 0.15 * sigma) << "growth rate (w1 " << w1 << ", w2 " << w2 << ")";
}

// A compressible gas under an incompressible liquid: the liquid's pressure
// comes from the projection with the gas's state-equation pressure as
// Dirichlet values; the liquid stays divergence-free, its volumes fixed,
// while the gas's volumes follow D v (their sum is |Ω| minus the liquid's).
TEST(Multiphase, IncompressibleLiquidOnCompressibleGas) {
  pdm::FluidFields<2> f;
  f.density = [](const P2& x) { return x[1] > 0.5 ? 1.0 : 0.1; };
  f.compressible = [](const P2& x) { return x[1] <= 0.5; };
  const pdm::AnyDomain<2> domain = pdm::Box<2>();
  pdm::FluidOptions<2> options;
  options.gravity = P2(0, -1);
  options.stiffness = 10;
  pdm::FluidSolver<2> solver(domain, pdm::centroidal_particles<2>(domain, 1500, f), options);
  const auto start = solver.particles().target_volume;
  for (int s = 0; s < 20; ++s) {
    const auto r = solver.step(0.005);
    EXPECT_LE(r.divergence_after, 1e-10 * r.divergence_before);
  }
  double total = 0, change = 0;
  for (Index i = 0; i < solver.size(); ++i) {
    const double v = solver.particles().target_volume[i];
    total += v;
    if (solver.particles().compressible[i])
      change = std::max(change, std::abs(v - start[i]) / start[i]);
    else
      EXPECT_EQ(v, start[i]) << "incompressible particle " << i;
  }
  EXPECT_GT(change, 1e-3) << "the gas's volumes follow D v (4.3)";
  EXPECT_NEAR(total, 1.0, 1e-12);
}
