// Finite differences for the derivatives of F (2.19): ∇_w F = V̄ - V (2.20),
// Hess_w F = -Δ/2 (2.21), ∇_q F = 2V(q - b) (2.23) and Hess_q F (2.25), with
// the uniform density, in 2D, 3D and on a torus.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "pdm/density/uniform.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/energy.hpp"
#include "support/solvers_fixtures.hpp"

using pdm::Index;
using Dense = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;

namespace {

constexpr auto all_parts = pdm::MeasureParts::all;

template <int D>
std::vector<double> targets_for(const pdm::PowerDiagram<D>& pd, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  std::vector<double> t(pd.size());
  double s = 0;
  for (auto& x : t) s += x = u(rng);
  for (auto& x : t) x *= pdm::measure(pd, pdm::Uniform{}, pdm::MeasureParts::mass).total_mass() / s;
  return t;
}

template <int D>
double energy_at(pdm::PowerDiagram<D>& pd, const std::vector<double>& targets) {
  pd.update();
  return pdm::capacity_energy(pd, pdm::measure(pd, pdm::Uniform{}), std::span<const double>(targets));
}

template <int D>
void check_weight_derivatives(const pdm::PowerDiagram<D>& base, double tol) {
  const pdm::PointList<D> q(base.sites().begin(), base.sites().end());
  const std::vector<double> w0(base.weights().begin(), base.weights().end());
  pdm::PowerDiagram<D> pd(base.domain(), q, w0);
  const auto targets = targets_for(pd, 5);
  const auto m = pdm::measure(pd, pdm::Uniform{});
  const VecX grad = pdm::weights_gradient(pd, m, std::span<const double>(targets));
  const Dense hess = Dense(pdm::weights_hessian(pd, m));
  const double h = 1e-6;
  const Index n = pd.size();
  Dense fd_hess(n, n);
  VecX fd_grad(n);
  for (Index j = 0; j < n; ++j) {
    auto wp = w0, wm = w0;
    wp[j] += h;
    wm[j] -= h;
    pd.set_weights(wp);
    const double fp = energy_at(pd, targets);
    const VecX gp = pdm::weights_gradient(pd, pdm::measure(pd, pdm::Uniform{}), std::span<const double>(targets));
    pd.set_weights(wm);
    const double fm = energy_at(pd, targets);
    const VecX gm = pdm::weights_gradient(pd, pdm::measure(pd, pdm::Uniform{}), std::span<const double>(targets));
    fd_grad[j] = (fp - fm) / (2 * h);
    fd_hess.col(j) = (gp - gm) / (2 * h);
  }
  EXPECT_LT((grad - fd_grad).cwiseAbs().maxCoeff(), tol * grad.cwiseAbs().maxCoeff());  // (2.20)
  EXPECT_LT((hess - fd_hess).cwiseAbs().maxCoeff(), tol * hess.cwiseAbs().maxCoeff());  // (2.21)
}

template <int D>
void check_site_derivatives(const pdm::PowerDiagram<D>& base, double tol) {
  const pdm::PointList<D> q0(base.sites().begin(), base.sites().end());
  const std::vector<double> w(base.weights().begin(), base.weights().end());
  pdm::PowerDiagram<D> pd(base.domain(), q0, w);
  const auto targets = targets_for(pd, 6);
  const auto m = pdm::measure(pd, pdm::Uniform{}, all_parts);
  const VecX grad = pdm::sites_gradient(pd, m);
  const Dense hess = Dense(pdm::sites_hessian(pd, m));
  EXPECT_LT((hess - hess.transpose()).cwiseAbs().maxCoeff(), 1e-12 * hess.cwiseAbs().maxCoeff());
  const double h = 1e-6;
  const Index n = pd.size();
  Dense fd_hess(n * D, n * D);
  VecX fd_grad(n * D);
  for (Index j = 0; j < n; ++j)
    for (int k = 0; k < D; ++k) {
      auto qp = q0, qm = q0;
      qp[j][k] += h;
      qm[j][k] -= h;
      pd.set_sites(qp);
      const double fp = energy_at(pd, targets);
      const VecX gp = pdm::sites_gradient(pd, pdm::measure(pd, pdm::Uniform{}));
      pd.set_sites(qm);
      const double fm = energy_at(pd, targets);
      const VecX gm = pdm::sites_gradient(pd, pdm::measure(pd, pdm::Uniform{}));
      fd_grad[j * D + k] = (fp - fm) / (2 * h);
      fd_hess.col(j * D + k) = (gp - gm) / (2 * h);
    }
  EXPECT_LT((grad - fd_grad).cwiseAbs().maxCoeff(), tol * grad.cwiseAbs().maxCoeff());  // (2.23)
  EXPECT_LT((hess - fd_hess).cwiseAbs().maxCoeff(), tol * hess.cwiseAbs().maxCoeff());  // (2.25)
}

}  // namespace

TEST(EnergyDerivatives, WeightsFiniteDifferences2D) {
  check_weight_derivatives(pdm::PowerDiagram<2>(pdm::Box<2>(), pdm_test::random_sites<2>(25, 1),
                                                pdm_test::random_weights(25, 0.003, 2)),
                           1e-6);
}
TEST(EnergyDerivatives, WeightsFiniteDifferences3DAndTorus) {
  check_weight_derivatives(pdm::PowerDiagram<3>(pdm::Box<3>(), pdm_test::random_sites<3>(20, 3)), 1e-6);
  check_weight_derivatives(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(20, 4, 0, 1, 0.01),
                                                pdm_test::random_weights(20, 0.003, 5)),
                           1e-6);
}
TEST(EnergyDerivatives, SitesFiniteDifferences2D) {
  check_site_derivatives(pdm::PowerDiagram<2>(pdm::Box<2>(), pdm_test::random_sites<2>(25, 6, 0, 1, 0.01),
                                              pdm_test::random_weights(25, 0.003, 7)),
                         1e-6);
}
TEST(EnergyDerivatives, SitesFiniteDifferences3DAndTorus) {
  check_site_derivatives(pdm::PowerDiagram<3>(pdm::Box<3>(), pdm_test::random_sites<3>(15, 8, 0, 1, 0.01)), 1e-6);
  check_site_derivatives(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(20, 9, 0, 1, 0.01),
                                              pdm_test::random_weights(20, 0.002, 10)),
                         1e-6);
  // Three sites on a torus: facets between a site and its own images.
  check_site_derivatives(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(3, 11, 0, 1, 0.05)),
                         1e-6);
}
TEST(EnergyDerivatives, HessianIsPositiveAtAHexagonalLattice) {
  // Near a centroidal Voronoi tessellation the energy is locally convex up to
  // the translations of a torus: the Hessian (2.25) has a 2-dim kernel there.
  pdm::PointList<2> q;
  const int nx = 6, ny = 4;
  const pdm::Vec<2> period(1.0, ny * std::sqrt(3.0) / 2 / nx);
  for (int r = 0; r < ny; ++r)
    for (int c = 0; c < nx; ++c) q.push_back(pdm::Vec<2>((c + 0.5 * (r % 2) + 0.25) / nx, (r + 0.5) * period[1] / ny));
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(pdm::Vec<2>::Zero(), period), q);
  const auto m = pdm::measure(pd, pdm::Uniform{}, all_parts);
  EXPECT_LT(pdm::sites_gradient(pd, m).norm(), 1e-12);
  Eigen::SelfAdjointEigenSolver<Dense> eig(Dense(pdm::sites_hessian(pd, m)));
  EXPECT_NEAR(eig.eigenvalues()[0], 0, 1e-12);
  EXPECT_NEAR(eig.eigenvalues()[1], 0, 1e-12);
  EXPECT_GT(eig.eigenvalues()[2], 1e-4);
}
