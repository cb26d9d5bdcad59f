// A power-particle fluid scene built in C++ (thesis Ch. 4, Algorithm 2):
// Rayleigh–Taylor in the box [0,1] x [0,2], a heavy fluid (ρ = 3) above a
// light one (ρ = 1) across the interface y = 1 + 0.02 cos(2πx), under gravity.
// FluidSolver<2> takes the domain, the particles (a centroidal power diagram
// of equal volumes, fields given as lambdas) and the options; step(dt) is one
// pass of Algorithm 2. After each step the program checks
//   Σ_i V̄_i = |Ω| and Σ_i V_i = |Ω|     (2.12: the cells tile Ω)
//   max_i |V_i − V̄_i| / V̄_i <= the capacity tolerance        (line 8)
//   ‖D v‖ after the projection <= 1e-9 ‖D v‖ before it         (4.1)
// and prints the momentum (walls exchange it with the fluid), the kinetic
// energy and the potential energy Σ m_i g y_i of the sites as the heavy
// fluid starts to sink. It exits non-zero if a check fails.
#include <pdm/fluid/fluid.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

using P2 = pdm::Vec<2>;

double potential_energy(const pdm::FluidSolver<2>& s, double g) {  // Σ m_i g y_i
  double u = 0;
  for (pdm::Index i = 0; i < s.size(); ++i) u += s.particles().mass[i] * g * s.particles().position[i][1];
  return u;
}

int main() {
  const double heavy = 3, light = 1, g = 1, k = 2 * std::numbers::pi;
  auto above = [&](const P2& x) { return x[1] > 1 + 0.02 * std::cos(k * x[0]); };
  pdm::FluidFields<2> fields;
  fields.density = [&](const P2& x) { return above(x) ? heavy : light; };
  fields.phase = [&](const P2& x) { return above(x) ? 1 : 0; };
  const pdm::AnyDomain<2> domain = pdm::Box<2>(P2(0, 0), P2(1, 2));
  const double area = 2;
  pdm::FluidOptions<2> options;
  options.gravity = P2(0, -g);
  pdm::FluidSolver<2> solver(domain, pdm::centroidal_particles<2>(domain, 1600, fields), options);

  bool ok = true;
  for (int s = 1; s <= 40; ++s) {
    const pdm::FluidStepReport<2> r = solver.step(0.01);
    double target = 0, measured = 0;
    for (pdm::Index i = 0; i < solver.size(); ++i)
      target += solver.particles().target_volume[i], measured += solver.diagram().volume(i);
    const bool step_ok = std::abs(target - area) <= 1e-12 * area && std::abs(measured - area) <= 1e-10 * area &&
                         r.max_volume_error <= options.capacity_tolerance && r.relative_divergence() <= 1e-9;
    ok = ok && step_ok;
    if (s % 10 == 0 || !step_ok)
      std::printf("step %2d  t = %.2f  |ΣV̄-|Ω|| = %.1e  |ΣV-|Ω|| = %.1e  max|V-V̄|/V̄ = %.1e  ‖Dv‖ %.2e -> %.2e"
                  "  momentum (%+.2e, %+.2e)  K = %.4e  U = %.6f%s\n",
                  r.step, r.time, std::abs(target - area), std::abs(measured - area), r.max_volume_error,
                  r.divergence_before, r.divergence_after, r.momentum[0], r.momentum[1], r.kinetic_energy,
                  potential_energy(solver, g), step_ok ? "" : "  <- FAILED");
  }
  std::printf(ok ? "checks hold\n" : "a check FAILED\n");
  return ok ? 0 : 1;
}
