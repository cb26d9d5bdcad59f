// Finite differences for the derivatives of F^ρ (3.6) with an image density:
// ∇_w F^ρ = V̄ - V^ρ, Hess_w = -Δ^ρ/2, ∇_q F^ρ = 2V^ρ(q - b^ρ), Hess_q (2.25),
// the divergence D^ρ = ∇_q V^ρ, and the capacity solve on an image with zero pixels.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "pdm/density/image.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/capacity.hpp"
#include "pdm/solvers/energy.hpp"
#include "support/solvers_fixtures.hpp"

using pdm::Index;
using Dense = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;
using P2 = pdm::Vec<2>;

namespace {

using pdm_test::random_image;

struct Probe {
  double energy;
  VecX grad_w, grad_q, volume;
};

Probe probe(pdm::PowerDiagram<2>& pd, const pdm::ImageDensity& img, const std::vector<double>& targets) {
  pd.update();
  const auto m = pdm::measure(pd, img);
  Probe p;
  p.energy = pdm::capacity_energy(pd, m, std::span<const double>(targets));
  p.grad_w = pdm::weights_gradient(pd, m, std::span<const double>(targets));
  p.grad_q = pdm::sites_gradient(pd, m);
  p.volume = Eigen::Map<const VecX>(m.mass.data(), m.mass.size());
  return p;
}

}  // namespace

TEST(EnergyDerivativesImage, FiniteDifferencesInWeightsAndSites) {
  const auto img = random_image(24, 1, 0.15);
  const auto q0 = pdm_test::random_sites<2>(20, 2, 0, 1, 0.02);
  const auto w0 = pdm_test::random_weights(20, 0.002, 3);
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q0, w0);
  const Index n = pd.size();
  std::vector<double> targets(n, img.total_mass() / n);
  const auto m = pdm::measure(pd, img, pdm::MeasureParts::all);
  const VecX gw = pdm::weights_gradient(pd, m, std::span<const double>(targets));
  const Dense hw = Dense(pdm::weights_hessian(pd, m));
  const VecX gq = pdm::sites_gradient(pd, m);
  const Dense hq = Dense(pdm::sites_hessian(pd, m));
  const Dense div = Dense(pdm::divergence(pd, m));
  EXPECT_LT((hq - hq.transpose()).cwiseAbs().maxCoeff(), 1e-12 * hq.cwiseAbs().maxCoeff());

  const double h = 1e-7;
  Dense fd_hw(n, n), fd_hq(2 * n, 2 * n), fd_div(n, 2 * n);
  VecX fd_gw(n), fd_gq(2 * n);
  for (Index j = 0; j < n; ++j) {
    auto wp = w0, wm = w0;
    wp[j] += h;
    wm[j] -= h;
    pd.set_weights(wp);
    const Probe a = probe(pd, img, targets);
    pd.set_weights(wm);
    const Probe b = probe(pd, img, targets);
    fd_gw[j] = (a.energy - b.energy) / (2 * h);
    fd_hw.col(j) = (a.grad_w - b.grad_w) / (2 * h);
  }
  pd.set_weights(w0);
  for (Index j = 0; j < n; ++j)
    for (int k = 0; k < 2; ++k) {
      auto qp = q0, qm = q0;
      qp[j][k] += h;
      qm[j][k] -= h;
      pd.set_sites(qp);
      const Probe a = probe(pd, img, targets);
      pd.set_sites(qm);
      const Probe b = probe(pd, img, targets);
      fd_gq[2 * j + k] = (a.energy - b.energy) / (2 * h);
      fd_hq.col(2 * j + k) = (a.grad_q - b.grad_q) / (2 * h);
      fd_div.col(2 * j + k) = (a.volume - b.volume) / (2 * h);
    }
  EXPECT_LT((gw - fd_gw).cwiseAbs().maxCoeff(), 1e-6 * gw.cwiseAbs().maxCoeff());    // (2.20)
  EXPECT_LT((hw - fd_hw).cwiseAbs().maxCoeff(), 1e-5 * hw.cwiseAbs().maxCoeff());    // (2.21) with ρ
  EXPECT_LT((gq - fd_gq).cwiseAbs().maxCoeff(), 1e-6 * gq.cwiseAbs().maxCoeff());    // (2.23) with ρ
  EXPECT_LT((hq - fd_hq).cwiseAbs().maxCoeff(), 1e-5 * hq.cwiseAbs().maxCoeff());    // (2.25) with ρ
  EXPECT_LT((div - fd_div).cwiseAbs().maxCoeff(), 1e-5 * div.cwiseAbs().maxCoeff()); // D^ρ = ∇_q V^ρ
}

TEST(CapacityImage, ConvergesQuadraticallyOnAnImage) {
  const auto img = random_image(64, 4, 0.0);
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(800, 5));
  const std::vector<double> targets(pd.size(), img.total_mass() / pd.size());
  const auto r = pdm::solve_capacities(pd, std::span<const double>(targets), img);
  EXPECT_TRUE(r.converged);
  const auto m = pdm::measure(pd, img);
  for (Index i = 0; i < pd.size(); ++i) EXPECT_NEAR(m.mass[i], targets[i], 1e-10 * targets[i]);
  EXPECT_EQ(r.continuation_stages, 0);
  RecordProperty("newton_iterations_image", r.iterations);
  EXPECT_LE(r.iterations, 12);
}

TEST(CapacityImage, SurvivesZeroPixelsAndEmptyStartingCells) {
  // Left third of the image black: Voronoi cells there start with no mass.
  const int size = 48;
  std::vector<double> v(size * size);
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(0.2, 1.0);
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) v[r * size + c] = c < size / 3 ? 0.0 : u(rng);
  const pdm::ImageDensity img(size, size, v, P2(0, 0), P2(1, 1));
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(300, 7));
  const auto start = pdm::measure(pd, img);
  ASSERT_FALSE(start.zero_mass.empty());
  const std::vector<double> targets(pd.size(), img.total_mass() / pd.size());
  const auto r = pdm::solve_capacities(pd, std::span<const double>(targets), img);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_GT(r.continuation_stages, 0);
  const auto m = pdm::measure(pd, img);
  for (Index i = 0; i < pd.size(); ++i) EXPECT_NEAR(m.mass[i], targets[i], 1e-10 * targets[i]);
  RecordProperty("continuation_stages", r.continuation_stages);
  RecordProperty("newton_iterations_zero_pixels", r.iterations);
}
