// Flows with known behaviour (issue 25's list): Taylor–Green on the periodic
// unit square (steady without viscosity, decaying as exp(-16π²νt) with it),
// still water under gravity, heated particles rising, and a 3D run.
#include <gtest/gtest.h>

#include "fluid/fluid_fixtures.hpp"

using pdm::Index;
using P2 = pdm::Vec<2>;

namespace {

/// Runs Taylor–Green with 4096 particles, dt = 0.005 to t = 0.5; calls
/// check(solver, report) after every step.
template <class Check>
void run_taylor_green(double viscosity, Check&& check) {
  pdm::FluidOptions<2> options;
  options.viscosity = viscosity;
  pdm::FluidSolver<2> solver(pdm::PeriodicBox<2>(), pdm_test::taylor_green_particles(4096), options);
  const double e0 = solver.kinetic_energy();
  for (int s = 0; s < 100; ++s) check(solver, solver.step(0.005), e0);
}

}  // namespace

TEST(TaylorGreen, InviscidEnergyAndVelocityStay) {
  double worst_energy = 0;
  run_taylor_green(0, [&](const pdm::FluidSolver<2>& solver, const pdm::FluidStepReport<2>& r, double e0) {
    worst_energy = std::max(worst_energy, std::abs(r.kinetic_energy - e0) / e0);
    if (r.step == 100) {
      const double error = pdm_test::relative_l2_error(solver, pdm_test::taylor_green);
      EXPECT_LT(error, 0.05) << "L2 velocity error at t = " << r.time;
      EXPECT_NEAR(r.time, 0.5, 1e-12);
    }
  });
  EXPECT_LT(worst_energy, 0.01) << "relative kinetic energy change up to t = 0.5";
}

TEST(TaylorGreen, ViscousEnergyDecaysExponentially) {
  const double nu = 0.01;
  double worst = 0;
  run_taylor_green(nu, [&](const pdm::FluidSolver<2>&, const pdm::FluidStepReport<2>& r, double e0) {
    const double exact = e0 * std::exp(-16 * pdm_test::pi * pdm_test::pi * nu * r.time);
    worst = std::max(worst, std::abs(r.kinetic_energy - exact) / exact);
  });
  EXPECT_LT(worst, 0.03) << "relative deviation from E0 exp(-16π²νt)";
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
