// The pressure projection of power particles (4.1), checked against dense
// operators assembled independently (D = ∇_q V by finite differences of the
// cell volumes), and the invariants of Algorithm 2: ‖D v‖ after the projection,
// momentum on a torus, Σ V̄ = |Ω| for compressible particles (2.12), bitwise
// independence of the thread count, and bad input.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <random>

#include "fluid/fluid_fixtures.hpp"

using pdm::Index;
using P2 = pdm::Vec<2>;

namespace {

/// D = ∇_q V (2.8) of the diagram of `sites`/`weights` on `domain`, by central
/// differences of the cell volumes (dense n x 2n).
Eigen::MatrixXd divergence_by_differences(const pdm::AnyDomain<2>& domain, pdm::PointList<2> sites,
                                          const std::vector<double>& weights) {
  const Index n = Index(sites.size());
  Eigen::MatrixXd d(n, 2 * n);
  const double h = 1e-6;
  for (Index j = 0; j < n; ++j)
    for (int k = 0; k < 2; ++k) {
      auto volumes = [&](double shift) {
        pdm::PointList<2> q = sites;
        q[j][k] += shift;
        pdm::PowerDiagram<2> pd(domain, q, weights);
        Eigen::VectorXd v(n);
        for (Index i = 0; i < n; ++i) v[i] = pd.volume(i);
        return v;
      };
      d.col(2 * j + k) = (volumes(h) - volumes(-h)) / (2 * h);
    }
  return d;
}

pdm::FluidParticles<2> random_flow_particles(const pdm::AnyDomain<2>& domain, Index n, std::uint64_t seed) {
  pdm::FluidFields<2> f;
  f.velocity = [](const P2& x) { return P2(std::sin(3 * x[0] + 1) + x[1], std::cos(2 * x[1]) - x[0] * x[0]); };
  f.density = [](const P2& x) { return 1 + x[0] + 0.5 * x[1]; };
  pdm::FluidInitOptions o;
  o.seed = seed;
  o.alternations = 5;
  return pdm::centroidal_particles<2>(domain, n, f, o);
}

}  // namespace

// (4.1) dt D diag(ρ)^-1 G p = D v, with D from finite differences of the
// volumes and G = -diag(V̄)^-1 D^T (2.15): the pressure the solver finds
// satisfies the dense system, and pressure_matrix is its negation.
TEST(FluidPressure, SolvesTheDenseSystemOfEquation41) {
  const pdm::AnyDomain<2> domain = pdm::Box<2>();
  const auto particles = random_flow_particles(domain, 14, 3);
  pdm::FluidSolver<2> solver(domain, particles);
  const auto& p0 = solver.particles();
  const Index n = solver.size();
  const pdm::PointList<2> sites(p0.position);
  const std::vector<double> weights(p0.weight);
  const pdm::PointList<2> v0(p0.velocity);
  const std::vector<double> rho(p0.density), volume(p0.target_volume);
  const Eigen::MatrixXd d = divergence_by_differences(domain, sites, weights);
  Eigen::MatrixXd g = -d.transpose();
  Eigen::VectorXd inverse_rho(2 * n), v(2 * n);
  for (Index i = 0; i < n; ++i) {
    g.middleRows(2 * i, 2) /= volume[i];
    inverse_rho.segment<2>(2 * i).setConstant(1 / rho[i]);
    v.segment<2>(2 * i) = v0[i];
  }
  const double dt = 0.01;
  const Eigen::MatrixXd lhs = dt * d * inverse_rho.asDiagonal() * g;

  // pressure_matrix from the library's operators is -lhs.
  const pdm::PowerDiagram<2>& pd = solver.diagram();
  const auto div = pdm::divergence(pd);
  const auto grad = pdm::detail::gradient_from_divergence<2, double>(div, n, [&](Index i) { return volume[i]; }, {});
  const Eigen::MatrixXd a = Eigen::MatrixXd(pdm::pressure_matrix<2>(div, grad, rho, dt));
  EXPECT_LT((a + lhs).norm(), 1e-6 * lhs.norm());
  EXPECT_EQ((a - a.transpose()).norm(), 0.0);

  const auto report = solver.step(dt);
  const Eigen::VectorXd p = Eigen::Map<const Eigen::VectorXd>(solver.particles().pressure.data(), n);
  const Eigen::VectorXd dv = d * v;
  ASSERT_GT(dv.norm(), 0.1);
  EXPECT_LT((lhs * p - dv).norm(), 1e-6 * dv.norm()) << "the pressure does not solve (4.1)";
  EXPECT_LT(std::abs(p.mean()), 1e-12 * p.norm()) << "gauge: zero mean";
  EXPECT_GT(report.divergence_before, 0.1);
}

// The in-place assembly the solver uses, A = dt D diag(1/(ρV̄)) D^T column by
// column, against the sparse products of pressure_matrix, in 2D and 3D and on
// a torus (where a site may meet its own image): equal to rounding, exactly
// symmetric, and bitwise the same on 1 and 2 threads.
template <int D>
void check_in_place_pressure_system(const pdm::AnyDomain<D>& domain, const pdm::PointList<D>& sites) {
  const Index n = Index(sites.size());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  std::vector<double> rho(n), volume(n), scale(n);
  const double dt = 0.02;
  pdm::PowerDiagram<D> pd(domain, sites);
  for (Index i = 0; i < n; ++i) rho[i] = u(rng), volume[i] = pd.volume(i), scale[i] = dt / (rho[i] * volume[i]);
  const auto div = pdm::divergence(pd);
  const auto grad = pdm::detail::gradient_from_divergence<D, double>(div, n, [&](Index i) { return volume[i]; }, {});
  const Eigen::MatrixXd reference = Eigen::MatrixXd(pdm::pressure_matrix<D>(div, grad, rho, dt));
  pdm::SparseMatrix<double> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    pdm::detail::assemble_pressure_system<D>(div, grad, scale, one);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    pdm::detail::assemble_pressure_system<D>(div, grad, scale, two);
  }
  const Eigen::MatrixXd a = Eigen::MatrixXd(one);
  ASSERT_GT(reference.norm(), 0);
  EXPECT_LT((a - reference).norm(), 1e-14 * reference.norm());
  EXPECT_EQ((a - a.transpose()).norm(), 0.0) << "not symmetric bit for bit";
  ASSERT_EQ(one.nonZeros(), two.nonZeros());
  EXPECT_TRUE(std::equal(one.valuePtr(), one.valuePtr() + one.nonZeros(), two.valuePtr()));
  EXPECT_TRUE(std::equal(one.innerIndexPtr(), one.innerIndexPtr() + one.nonZeros(), two.innerIndexPtr()));
}

TEST(FluidPressure, InPlaceAssemblyIsPressureMatrix) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  pdm::PointList<2> s2(3000), tiny(3);
  for (auto& q : s2) q = P2(u(rng), u(rng));
  for (auto& q : tiny) q = P2(u(rng), u(rng));
  pdm::PointList<3> s3(800);
  for (auto& q : s3) q = pdm::Vec<3>(u(rng), u(rng), u(rng));
  check_in_place_pressure_system<2>(pdm::Box<2>(), s2);
  check_in_place_pressure_system<2>(pdm::PeriodicBox<2>(), s2);
  check_in_place_pressure_system<2>(pdm::PeriodicBox<2>(), tiny);
  check_in_place_pressure_system<3>(pdm::Box<3>(), s3);
}

// Lines 3-4 make D v vanish on the diagram of the projection, every step
// (a user force with divergence keeps D v before the projection away from 0).
TEST(FluidPressure, ProjectionRemovesTheDivergence) {
  for (const pdm::AnyDomain<2>& domain : {pdm::AnyDomain<2>(pdm::Box<2>()), pdm::AnyDomain<2>(pdm::PeriodicBox<2>())}) {
    pdm::FluidOptions<2> options;
    options.force = [](const pdm::FluidSolver<2>& s, pdm::PointList<2>& accel) {
      for (Index i = 0; i < s.size(); ++i) {
        const P2 x = s.particles().position[i];
        accel[i] += P2(std::sin(2 * pdm_test::pi * x[0]), std::cos(2 * pdm_test::pi * x[1]));
      }
    };
    pdm::FluidSolver<2> solver(domain, random_flow_particles(domain, 400, 5), options);
    for (int s = 0; s < 3; ++s) {
      const auto r = solver.step(0.005);
      EXPECT_GT(r.divergence_before, 1e-3);
      EXPECT_LE(r.divergence_after, 1e-10 * r.divergence_before) << "step " << s;
    }
  }
}

// The pressure does not depend on how its CG is preconditioned: the
// multigrid V-cycle (default) and an earlier step's Cholesky factor solve
// (4.1) to the same relative residual 1e-11, so the trajectories agree to
// round-off amplified by a few steps.
TEST(FluidPressure, PreconditionersGiveTheSamePressure) {
  const pdm::AnyDomain<2> domain = pdm::Box<2>();
  const auto particles = random_flow_particles(domain, 400, 7);
  auto run = [&](pdm::Preconditioner preconditioner) {
    pdm::FluidOptions<2> options;
    options.gravity = P2(0, -1);
    options.pressure_preconditioner = preconditioner;
    pdm::FluidSolver<2> solver(domain, particles, options);
    for (int s = 0; s < 4; ++s) EXPECT_LE(solver.step(0.005).relative_divergence(), 1e-10);
    return Eigen::Map<const Eigen::VectorXd>(solver.particles().pressure.data(), solver.size()).eval();
  };
  const Eigen::VectorXd multigrid = run(pdm::Preconditioner::multigrid);
  const Eigen::VectorXd cholesky = run(pdm::Preconditioner::cholesky);
  ASSERT_GT(cholesky.norm(), 0.1);
  EXPECT_LT((multigrid - cholesky).norm(), 1e-8 * cholesky.norm());
}

// No external force on a torus: Σ m v is kept (the pressure forces cancel
// in pairs, D annihilating translations).
TEST(FluidInvariants, MomentumIsConservedOnATorus) {
  const pdm::AnyDomain<2> domain = pdm::PeriodicBox<2>();
  pdm::FluidParticles<2> particles = random_flow_particles(domain, 300, 7);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0, 1);
  for (auto& v : particles.velocity) v += P2(noise(rng), noise(rng));  // far from divergence-free
  pdm::FluidSolver<2> solver(domain, particles);
  const P2 start = solver.momentum();
  double scale = 0;
  for (Index i = 0; i < solver.size(); ++i) scale += solver.particles().mass[i] * solver.particles().velocity[i].norm();
  for (int s = 0; s < 20; ++s) solver.step(0.002);
  EXPECT_LE((solver.momentum() - start).norm(), 1e-12 * scale)
      << "momentum " << pdm::to_string(start) << " -> " << pdm::to_string(solver.momentum());
}

// (4.3) with Σ_i [D v]_i = 0 (2.12): the target volumes of compressible
// particles keep summing to |Ω|, while they do change.
TEST(FluidInvariants, CompressibleTargetVolumesSumToTheDomain) {
  for (const pdm::AnyDomain<2>& domain : {pdm::AnyDomain<2>(pdm::Box<2>()), pdm::AnyDomain<2>(pdm::PeriodicBox<2>())}) {
    pdm::FluidParticles<2> particles = random_flow_particles(domain, 300, 9);
    for (auto& c : particles.compressible) c = 1;
    pdm::FluidOptions<2> options;
    options.stiffness = 1;
    pdm::FluidSolver<2> solver(domain, particles, options);
    const std::vector<double> before = solver.particles().target_volume;
    for (int s = 0; s < 10; ++s) solver.step(0.002);
    double sum = 0, change = 0;
    for (Index i = 0; i < solver.size(); ++i) {
      sum += solver.particles().target_volume[i];
      change = std::max(change, std::abs(solver.particles().target_volume[i] - before[i]) / before[i]);
    }
    EXPECT_LE(std::abs(sum - 1), 1e-12);
    EXPECT_GT(change, 1e-3) << "the volumes should follow D v";
    EXPECT_LE(solver.max_volume_error(), 1e-3);
  }
}

// Bitwise the same state with 1 and 2 threads.
TEST(FluidInvariants, ThreadCountDoesNotChangeTheResult) {
  auto run = [](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    const pdm::AnyDomain<2> domain = pdm::Box<2>();
    pdm::FluidOptions<2> options;
    options.gravity = P2(0, -1);
    options.viscosity = 1e-3;
    pdm::FluidSolver<2> solver(domain, random_flow_particles(domain, 2000, 11), options);
    for (int s = 0; s < 4; ++s) solver.step(0.005);
    return solver.particles();
  };
  const auto one = run(1), two = run(2);
  for (std::size_t i = 0; i < one.position.size(); ++i) {
    ASSERT_EQ(one.position[i], two.position[i]) << "particle " << i;
    ASSERT_EQ(one.velocity[i], two.velocity[i]) << "particle " << i;
    ASSERT_EQ(one.pressure[i], two.pressure[i]) << "particle " << i;
    ASSERT_EQ(one.weight[i], two.weight[i]) << "particle " << i;
  }
}

TEST(FluidBadInput, ClearErrors) {
  const pdm::AnyDomain<2> domain = pdm::Box<2>();
  pdm::FluidFields<2> f;
  EXPECT_THROW(pdm::centroidal_particles<2>(domain, 0, f), pdm::invalid_input);
  f.density = [](const P2& x) { return x[0] < 0.5 ? std::nan("") : 1.0; };
  EXPECT_THROW(pdm::centroidal_particles<2>(domain, 50, f), pdm::invalid_input);
  f.density = {};
  auto particles = pdm::centroidal_particles<2>(domain, 50, f);
  pdm::FluidSolver<2> ok(domain, particles);
  EXPECT_THROW(ok.step(0), pdm::invalid_input);
  EXPECT_THROW(ok.step(-1), pdm::invalid_input);
  EXPECT_THROW(ok.step(std::nan("")), pdm::invalid_input);
  auto outside = particles;
  outside.position[3] = P2(1.5, 0.5);
  EXPECT_THROW(pdm::FluidSolver<2>(domain, outside), pdm::invalid_input);
  auto short_mass = particles;
  short_mass.mass.pop_back();
  EXPECT_THROW(pdm::FluidSolver<2>(domain, short_mass), pdm::invalid_input);
  auto bad_volumes = particles;
  bad_volumes.target_volume[0] *= 2;
  EXPECT_THROW(pdm::FluidSolver<2>(domain, bad_volumes), pdm::invalid_input);
  pdm::FluidOptions<2> bad_part;
  bad_part.no_slip = {7};
  pdm::FluidSolver<2> s(domain, particles, bad_part);
  EXPECT_THROW(s.step(0.01), pdm::invalid_input);
}
