// The stress-induced dual (7.11-7.16), the energy H and its derivatives
// (7.17-7.20), the harmonic basis (7.12), and the analytic paraboloid dome.
#include <gtest/gtest.h>

#include <random>

#include "pdm/masonry/loads.hpp"
#include "pdm/masonry/shapes.hpp"
#include "pdm/masonry/stress_model.hpp"
#include "pdm/surface/dec.hpp"

using namespace pdm;
using namespace pdm::masonry;

namespace {

StressModel model_of(const Shape& s) { return StressModel(Plan(s.positions, s.faces), s.roles); }

StressState random_state(const StressModel& m, unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  VectorXd y(m.num_unknowns());
  for (Index k = 0; k < y.size(); ++k) y[k] = scale * u(rng);
  return m.unpack(y);
}

}  // namespace

// (7.13)-(7.15) with ω = d0 w reproduce the weighted triangulation of Ch. 5.
TEST(StressModel, ExactFormsGiveTheWeightedTriangulationsDual) {
  const Shape s = hemisphere(4);
  const StressModel m = model_of(s);
  StressState st = random_state(m, 1, 0.002);
  st.c.setZero();
  st.a_inf.setZero();
  WeightedTriangulation<> wt(m.plan().mesh(), std::vector<double>(st.w.data(), st.w.data() + st.w.size()));
  const VectorXd a = m.dual_lengths(st);
  for (Index e = 0; e < m.num_edges(); ++e) EXPECT_NEAR(a[e], wt.dual_length(e), 1e-13) << "edge " << e;
}

// Interior vertices are divergence free for any closed ω (7.8).
TEST(StressModel, InteriorVerticesAreDivergenceFree) {
  const StressModel m = model_of(free_form_with_holes(5));
  ASSERT_EQ(m.num_holes(), 3);
  const StressState st = random_state(m, 2, 0.01);
  const auto div = m.divergence(st);
  double worst = 0, boundary = 0;
  for (Index i = 0; i < m.num_vertices(); ++i) {
    double& slot = m.plan().is_boundary_vertex(i) ? boundary : worst;
    slot = std::max(slot, div.row(i).norm());
  }
  EXPECT_LT(worst, 1e-13);
  EXPECT_GT(boundary, 1e-4);  // the boundary needs the constraints of (7.16)
}

TEST(HarmonicBasis, ClosedUnitCirculationAroundItsOwnHoleOnly) {
  const Shape s = free_form_with_holes(6);
  const Plan plan(s.positions, s.faces);
  const Eigen::MatrixXd g = harmonic_basis(plan);
  ASSERT_EQ(g.cols(), 3);
  const WeightedTriangulation<> wt(plan.mesh());
  const Eigen::SparseMatrix<double> d1 = dec::d1(wt), d0 = dec::d0(wt), star1 = dec::star1(wt);
  for (Index q = 0; q < 3; ++q) {
    const VectorXd gq = g.col(q);
    EXPECT_LT((d1 * gq).cwiseAbs().maxCoeff(), 1e-13) << "closed";
    EXPECT_LT((d0.transpose() * (star1 * gq)).cwiseAbs().maxCoeff(), 1e-10) << "co-closed";
    for (Index r = 1; r <= 3; ++r)
      EXPECT_NEAR(circulation_around_hole(plan, gq, r), r == q + 1 ? 1.0 : 0.0, 1e-12) << q << " around " << r;
    EXPECT_GT(gq.cwiseAbs().maxCoeff(), 0.01);
  }
}

// ∇H (7.19) against central differences (H is quadratic: exact up to round-off),
// with free boundaries (τ, A∞) and holes (c).
TEST(StressModel, EnergyGradientMatchesFiniteDifferences) {
  for (const Shape& s : {dome_with_oculus(4), free_form_with_holes(4)}) {
    const StressModel m = model_of(s);
    ASSERT_GT(m.num_holes(), 0);
    ASSERT_GT(m.num_tau(), 0);
    const Plan& plan = m.plan();
    const VectorXd loads = self_weight_loads(plan, circumcentric_corner_areas(plan), m.heights());
    const StressState st = random_state(m, 3, 0.01);
    const VectorXd y = m.pack(st), g = m.energy_gradient(st, loads);
    const double eps = 1e-4;
    for (Index k = 0; k < y.size(); ++k) {
      VectorXd yp = y, ym = y;
      yp[k] += eps, ym[k] -= eps;
      const double fd = (m.energy(m.unpack(yp), loads) - m.energy(m.unpack(ym), loads)) / (2 * eps);
      EXPECT_NEAR(g[k], fd, 1e-8 * (1 + std::abs(fd))) << s.name << " unknown " << k;
    }
  }
}

TEST(StressModel, EnergyHessianMatchesFiniteDifferencesAndIsSymmetric) {
  const StressModel m = model_of(dome_with_oculus(4));
  const VectorXd loads = VectorXd::Ones(m.num_vertices());
  const StressState st = random_state(m, 4, 0.01);
  const VectorXd y = m.pack(st);
  const Eigen::MatrixXd hess(m.energy_hessian());
  EXPECT_LT((hess - hess.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  const double eps = 1e-3;
  for (Index k = 0; k < y.size(); ++k) {
    VectorXd yp = y, ym = y;
    yp[k] += eps, ym[k] -= eps;
    const VectorXd fd = (m.energy_gradient(m.unpack(yp), loads) - m.energy_gradient(m.unpack(ym), loads)) / (2 * eps);
    EXPECT_LT((hess.col(k) - fd).cwiseAbs().maxCoeff(), 1e-9) << "column " << k;
  }
  // the w-block is the thesis's (7.20): off-diagonal entries from the opposite heights
  const Plan& plan = m.plan();
  const auto& mesh = plan.mesh();
  const auto& z = m.heights();
  for (Index e = 0; e < mesh.num_edges(); ++e) {
    if (mesh.is_boundary_edge(e)) continue;
    double expected = 0;
    const double l2 = mesh.length(e) * mesh.length(e);
    for (Index h : mesh.edge_halfedges(e)) {  // h: i -> j, opposite k
      const Index i = mesh.tail(h), j = mesh.head(h), k = mesh.opposite_vertex(h);
      expected += plan.cot(h) / (2 * l2) * (z[k] - z[j]) + plan.cot(Plan::Mesh::next(h)) / (2 * l2) * (z[k] - z[i]);
    }
    EXPECT_NEAR(hess(mesh.edge(e)[0], mesh.edge(e)[1]), expected, 1e-12) << "edge " << e;
  }
}

// z = h (1 - r²/R²) under a uniform plan load ρ: the isotropic stress σ = -s Id
// with s = ρ g R² / 4h balances it exactly (Δ(-h r²/R²) = -4h/R²). The
// stress-induced dual is the circumcentric dual scaled by s: w = (1 - s)|u|²
// (every power centre becomes s times the circumcentre), ⋆^σ = s ⋆cot.
TEST(Paraboloid, IsotropicStressBalancesItExactly) {
  const double R = 1, h = 0.4, rho = 1;
  const Shape shape = paraboloid_dome(8, R, h);
  const StressModel m = model_of(shape);
  const double s = rho * R * R / (4 * h);
  StressState st = m.zero_state();
  for (Index i = 0; i < m.num_vertices(); ++i) st.w[i] = (1 - s) * m.plan().mesh().position(i).squaredNorm();
  const VectorXd loads = plan_density_loads(m.plan(), std::vector<double>(m.num_vertices(), rho));
  const VectorXd r = m.balance_residual(st, loads);
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-12 * loads.maxCoeff());
  const WeightedTriangulation<> wt(m.plan().mesh());
  const VectorXd star = m.star(st);
  for (Index e = 0; e < m.num_edges(); ++e) {
    if (m.plan().mesh().is_boundary_edge(e)) continue;
    EXPECT_NEAR(star[e], s * wt.dual_length(e) / wt.edge_length(e), 1e-12);
  }
}
