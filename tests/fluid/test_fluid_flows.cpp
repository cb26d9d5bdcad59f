// Flows with known behaviour (issue 25's list): Taylor–Green on the periodic
// unit square (steady without viscosity, decaying as exp(-16π²νt) with it),
// still water under gravity, heated particles rising, and a 3D run.
#include <gtest/gtest.h>

#include <map>
#include <tuple>

#include "fluid/fluid_fixtures.hpp"

using pdm::Index;
using P2 = pdm::Vec<2>;

namespace {

// Taylor–Green to t = 0.5 at n = 1024 (h ≈ 1/32) or 4096 (h ≈ 1/64); runs
// are cached so that the tests below share them (seed 1 for every run: the
// same particles at the same n).
constexpr Index tg_n = 1024, tg_fine_n = 4096;
constexpr double tg_end = 0.5;
constexpr double tg_e0 = 0.25;  // ½ ∫ |u|² over the unit square

struct TaylorGreenRun {
  double e1 = 0;         // kinetic energy after step 1 (the sampled field projected once)
  double e_end = 0;      // kinetic energy at t = 0.5
  double l2_error = 0;   // relative L2 velocity error against u at t = 0.5
};

const TaylorGreenRun& taylor_green_run(Index n, double viscosity, double dt) {
  static std::map<std::tuple<Index, double, double>, TaylorGreenRun> cache;
  const auto key = std::tuple(n, viscosity, dt);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  pdm::FluidOptions<2> options;
  options.viscosity = viscosity;
  pdm::FluidSolver<2> solver(pdm::PeriodicBox<2>(), pdm_test::taylor_green_particles(n), options);
  TaylorGreenRun run;
  const int steps = static_cast<int>(std::lround(tg_end / dt));
  for (int s = 0; s < steps; ++s) {
    const auto r = solver.step(dt);
    if (s == 0) run.e1 = r.kinetic_energy;
  }
  EXPECT_NEAR(solver.time(), tg_end, 1e-12);
  run.e_end = solver.kinetic_energy();
  run.l2_error = pdm_test::relative_l2_error(solver, pdm_test::taylor_green);
  return cache[key] = run;
}

/// Relative inviscid energy loss from after step 1 to t = 0.5. Step 1
/// projects the sampled field, which is not discretely divergence-free: that
/// loss depends on h only and is left out.
double inviscid_energy_loss(Index n, double dt) {
  const auto& run = taylor_green_run(n, 0, dt);
  return (run.e1 - run.e_end) / run.e1;
}

}  // namespace

// Each projection (lines 3-4) is orthogonal in the mass inner product
// Σ m_i u_i·w_i: v_after = v_before - (dt/ρ) G p with D v_after = 0 and
// Σ m_i v_after·(G p)_i/ρ_i = -p·D v_after = 0 (G = -V̄⁻¹ Dᵀ), so the energy
// it removes is ½ Σ m_i |v_before - v_after|². Without forces and viscosity
// v_before is the velocity at the start of the step and nothing after the
// projection changes velocities.
TEST(TaylorGreen, ProjectionIsOrthogonalInTheMassInnerProduct) {
  pdm::FluidSolver<2> solver(pdm::PeriodicBox<2>(), pdm_test::taylor_green_particles(tg_n));
  for (int s = 0; s < 3; ++s) {
    const pdm::PointList<2> before = solver.particles().velocity;
    const double e_before = solver.kinetic_energy();
    const auto r = solver.step(0.005);
    EXPECT_NEAR(r.kinetic_energy_before_projection, e_before, 1e-14 * e_before) << "no forces: line 1 leaves v";
    double removed = 0;
    for (Index i = 0; i < solver.size(); ++i)
      removed += 0.5 * solver.particles().mass[i] * (before[i] - solver.particles().velocity[i]).squaredNorm();
    ASSERT_GT(removed, 0) << "step " << s + 1;
    // Relative to the energies whose difference is taken (rounding of ~1e-16
    // each); a non-orthogonal projection would be off by O(dt ‖D v‖) ≫ this.
    EXPECT_NEAR(r.kinetic_energy_before_projection - r.kinetic_energy, removed, 1e-12 * e_before) << "step " << s + 1;
  }
}

// The loss of each projection, ½ Σ m |dt ρ⁻¹ G p|², is O(dt²) a step, so the
// inviscid energy loss over a fixed time is first order in dt: about
// ½ T dt ∫|∇p|² with p = -(cos 4πx + cos 4πy)/4, ∫|∇p|² = π² (docs/fluid.md).
TEST(TaylorGreen, InviscidEnergyLossIsFirstOrderInTime) {
  const double dt = 0.005;
  const double coarse = inviscid_energy_loss(tg_n, dt), fine = inviscid_energy_loss(tg_n, dt / 2);
  const double ratio = coarse / fine;
  EXPECT_GE(ratio, 1.7) << "loss at dt " << coarse << ", at dt/2 " << fine;
  EXPECT_LE(ratio, 2.3) << "loss at dt " << coarse << ", at dt/2 " << fine;
  const double predicted = 0.5 * (tg_end - dt) * dt * pdm_test::pi * pdm_test::pi / tg_e0;
  // Against the analytic p the other error source is the O(h) spatial
  // error: at n = 1024 (h ≈ 1/32) the measured loss is 8.7% at dt and 4.7%
  // at dt/2, a dt-linear part 2(8.7 - 4.7) = 8.0% = 1.64x the prediction
  // (4.9%), the discrete field carrying a 24% L2 error (noise whose pressure
  // gradients add to ∫|∇p|²). Halving h should about halve that excess, to
  // ~1.3x at n = 4096, so there the loss must lie within a factor 1.5.
  const double measured = inviscid_energy_loss(tg_fine_n, dt);
  EXPECT_GT(measured, predicted / 1.5) << "n = 4096, predicted " << predicted;
  EXPECT_LT(measured, predicted * 1.5) << "n = 4096, predicted " << predicted;
}

// ν L v alone, on the smooth sampled field: one step from the same start
// with ν = 0.01 and ν = 0, the energy ratio is (1 - dt ν λ)² with λ the
// Rayleigh quotient of -L on v, 8π² for Taylor–Green, the projection's loss
// cancelling; the decay 1 - E_ν/E_0 must match 1 - exp(-16π²ν dt) within 3%.
// (Over t = 0.5 the ratio is 0.420 at n = 1024 and 0.413 at n = 4096 against
// 0.454: the advected particle velocities gain rough components, the
// Rayleigh quotient of L on them rising from 78.5 to 141 (n = 1024) and 156
// (n = 4096) after 20 steps while it stays 79.8 on the exact field sampled
// at the moved particles; ν damps that roughness, so the ratio over many
// steps does not isolate ν L v. See docs/fluid.md.)
TEST(TaylorGreen, ViscousStepDecaysTheEnergyAsExp16Pi2NuDt) {
  const double nu = 0.01, dt = 0.005;
  auto one_step_energy = [&](double viscosity) {
    pdm::FluidOptions<2> options;
    options.viscosity = viscosity;
    pdm::FluidSolver<2> solver(pdm::PeriodicBox<2>(), pdm_test::taylor_green_particles(tg_n), options);
    return solver.step(dt).kinetic_energy;
  };
  const double decay = 1 - one_step_energy(nu) / one_step_energy(0);
  const double exact = 1 - std::exp(-16 * pdm_test::pi * pdm_test::pi * nu * dt);
  EXPECT_NEAR(decay, exact, 0.03 * exact) << "1 - E_ν/E_0 after one step";
}

// The velocity error against the exact steady field at t = 0.5 falls when
// dt is halved (the time error dominates at this n; see docs/fluid.md for
// the values against the 5%).
TEST(TaylorGreen, VelocityErrorFallsWithTheTimeStep) {
  const double coarse = taylor_green_run(tg_n, 0, 0.005).l2_error, fine = taylor_green_run(tg_n, 0, 0.0025).l2_error;
  EXPECT_LT(fine, coarse) << "L2 error at dt 0.005 " << coarse << ", at dt 0.0025 " << fine;
}

// A closed box of fluid at rest under gravity stays at rest.
TEST(StillWater, StaysStillUnderGravity) {
  const double g = 9.81, side = 1;
  pdm::FluidOptions<2> options;
  options.gravity = P2(0, -g);
  const pdm::AnyDomain<2> domain = pdm::Box<2>();
  pdm::FluidSolver<2> solver(domain, pdm::centroidal_particles<2>(domain, 1000, {}), options);
  double speed = 0;
  for (int s = 0; s < 100; ++s) solver.step(0.005);
  for (const auto& v : solver.particles().velocity) speed = std::max(speed, v.norm());
  EXPECT_LT(speed, 1e-6 * std::sqrt(g * side)) << "max speed after 100 steps";
}

// Buoyancy β T against gravity: a hot blob in the middle of a box rises,
// and heat diffuses (its peak falls, its total stays).
TEST(Buoyancy, HeatedParticlesRise) {
  pdm::FluidOptions<2> options;
  options.gravity = P2(0, -1);
  options.buoyancy = 2;
  options.diffusivity = 1e-3;
  pdm::FluidFields<2> f;
  f.temperature = [](const P2& x) { return (x - P2(0.5, 0.3)).norm() < 0.15 ? 1.0 : 0.0; };
  const pdm::AnyDomain<2> domain = pdm::Box<2>();
  pdm::FluidSolver<2> solver(domain, pdm::centroidal_particles<2>(domain, 1500, f), options);
  auto hot_height = [&] {
    double y = 0, t = 0;
    for (Index i = 0; i < solver.size(); ++i) {
      const double w = solver.particles().temperature[i] * solver.particles().target_volume[i];
      y += w * solver.particles().position[i][1], t += w;
    }
    return std::pair(y / t, t);
  };
  const auto [y0, heat0] = hot_height();
  double peak0 = *std::max_element(solver.particles().temperature.begin(), solver.particles().temperature.end());
  for (int s = 0; s < 40; ++s) solver.step(0.01);
  const auto [y1, heat1] = hot_height();
  EXPECT_GT(y1, y0 + 0.02) << "the hot fluid's centre of heat";
  EXPECT_LT(*std::max_element(solver.particles().temperature.begin(), solver.particles().temperature.end()), peak0);
  EXPECT_NEAR(heat1, heat0, 1e-10 * heat0) << "Σ V T (Δ conserves it; V = V̄ up to the tolerance)";
}

// 3D: the projection and the capacities work in a cube.
TEST(Fluid3D, VortexInACubeKeepsVolumesAndDivergence) {
  pdm::FluidFields<3> f;
  f.velocity = [](const pdm::Vec<3>& x) {
    const double s = pdm_test::pi;
    return pdm::Vec<3>(std::sin(s * x[0]) * std::cos(s * x[1]), -std::cos(s * x[0]) * std::sin(s * x[1]), 0.3 * x[2] * (1 - x[2]));
  };
  const pdm::AnyDomain<3> domain = pdm::Box<3>();
  pdm::FluidInitOptions o;
  o.alternations = 5;
  pdm::FluidSolver<3> solver(domain, pdm::centroidal_particles<3>(domain, 500, f, o));
  for (int s = 0; s < 3; ++s) {
    const auto r = solver.step(0.01);
    EXPECT_LE(r.divergence_after, 1e-10 * r.divergence_before);
    EXPECT_LE(r.max_volume_error, 1e-3);
  }
}

// No slip on the bottom wall (part 2 of a Box: -x1): the particles whose
// cells have an edge on y = 0 (found from their cell polygons) lose their
// tangential velocity, the others on the free-slip top wall keep theirs.
TEST(NoSlip, BottomWallParticlesLoseTheirTangentialVelocity) {
  pdm::FluidFields<2> f;
  f.velocity = [](const P2& x) { return P2(std::sin(pdm_test::pi * x[1]) + 0.5, 0.0); };
  const pdm::AnyDomain<2> domain = pdm::Box<2>();
  pdm::FluidOptions<2> options;
  options.no_slip = {2};
  pdm::FluidSolver<2> solver(domain, pdm::centroidal_particles<2>(domain, 400, f), options);
  auto on_wall = [&](Index i, double y) {
    const auto [poly, labels] = solver.diagram().cell_polygon(i);
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const P2 a = poly[k], b = poly[(k + 1) % poly.size()];
      if (std::abs(a[1] - y) < 1e-12 && std::abs(b[1] - y) < 1e-12 && (a - b).norm() > 1e-12) return true;
    }
    return false;
  };
  std::vector<char> bottom(solver.size()), top(solver.size());
  for (Index i = 0; i < solver.size(); ++i) bottom[i] = on_wall(i, 0), top[i] = on_wall(i, 1);
  ASSERT_GT(std::count(bottom.begin(), bottom.end(), 1), 10);
  solver.step(0.001);
  double top_speed = 0;
  for (Index i = 0; i < solver.size(); ++i) {
    if (bottom[i]) {
      EXPECT_EQ(solver.particles().velocity[i][0], 0.0) << "particle " << i;
    }
    if (top[i] && !bottom[i]) top_speed = std::max(top_speed, std::abs(solver.particles().velocity[i][0]));
  }
  EXPECT_GT(top_speed, 0.1) << "free slip on the top wall";
}
