// Edge star / vertex angle characterization (thesis 6.4.2): the gradients
// (6.12), (6.13) of L_c (6.11) against finite differences, the analytic
// Jacobian of the Ceres residuals against finite differences of the
// residuals, the residuals against WeightedTriangulation's stars (computed
// by the flag decomposition, independently), the Poisson system (6.14),
// round trips, and targets that admit no metric.
#include <gtest/gtest.h>

#include <numbers>

#include "metric/metric_fixtures.hpp"
#include "pdm/metric/stars_angles.hpp"

using namespace pdm_test;
namespace pm = pdm::metric;

namespace {

struct Truth {
  std::vector<double> weights, stars, theta;
};
Truth measure(const pdm::SurfaceMesh<>& mesh, unsigned seed) {
  Truth t;
  t.weights = valid_weights(mesh, 0.3, seed);
  const pdm::WeightedTriangulation<> wt(mesh, t.weights);
  t.stars = pm::edge_stars(wt);
  t.theta = pm::vertex_angle_sums(mesh);
  return t;
}

TEST(StarsAngles, GradientsOfLcAreHalfTheResiduals) {
  const auto mesh = icosphere(1, 0.1);
  const Truth t = measure(mesh, 3);
  const auto stars = jittered(t.stars, 0.3, 1);  // any targets
  std::vector<double> l(mesh.lengths().begin(), mesh.lengths().end());
  const auto w = valid_weights(mesh, 0.3, 9);
  const pdm::WeightedTriangulation<> wt(mesh, w);
  const auto star = pm::edge_stars(wt);
  const auto theta = pm::vertex_angle_sums(mesh);
  const double h = 1e-6;
  for (Index e = 0; e < mesh.num_edges(); ++e) {  // (6.13) ∂L_c/∂l² = ½ (⋆̄ - ⋆)
    auto lp = l, lm = l;
    lp[e] = std::sqrt(l[e] * l[e] + h), lm[e] = std::sqrt(l[e] * l[e] - h);
    const double fd = (pm::curvature_constrained_energy(mesh, lp, w, stars, t.theta) -
                       pm::curvature_constrained_energy(mesh, lm, w, stars, t.theta)) / (2 * h);
    EXPECT_NEAR(fd, 0.5 * (stars[e] - star[e]), 1e-7) << "edge " << e;
  }
  for (Index v = 0; v < mesh.num_vertices(); ++v) {  // (6.12) ∂L_c/∂w = ½ (θ - θ̄)
    auto wp = w, wm = w;
    wp[v] += h, wm[v] -= h;
    const double fd = (pm::curvature_constrained_energy(mesh, l, wp, stars, t.theta) -
                       pm::curvature_constrained_energy(mesh, l, wm, stars, t.theta)) / (2 * h);
    EXPECT_NEAR(fd, 0.5 * (theta[v] - t.theta[v]), 1e-8) << "vertex " << v;
  }
}

/// The residuals and Jacobian of the Ceres problem at (λ, w).
struct Evaluated {
  std::vector<double> residuals;
  Eigen::MatrixXd jacobian;
};
Evaluated evaluate(pm::StarsAnglesState& s, pm::StarsAnglesProblem& p, bool jacobian) {
  Evaluated out;
  ceres::Problem::EvaluateOptions eo;
  for (auto& x : s.lambda) eo.parameter_blocks.push_back(&x);
  for (auto& x : s.w) eo.parameter_blocks.push_back(&x);
  for (double* b : eo.parameter_blocks) p.problem().SetParameterBlockVariable(b);
  ceres::CRSMatrix crs;
  EXPECT_TRUE(p.problem().Evaluate(eo, nullptr, &out.residuals, nullptr, jacobian ? &crs : nullptr));
  if (jacobian) {
    out.jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int r = 0; r < crs.num_rows; ++r)
      for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) out.jacobian(r, crs.cols[k]) = crs.values[k];
  }
  return out;
}

TEST(StarsAngles, ResidualsAndAnalyticJacobian) {
  for (const auto& mesh : {grid_mesh(3, 3, 0.3), torus_mesh(6, 5)}) {
    const Truth t = measure(mesh, 5);
    std::vector<double> lambda(mesh.num_edges());
    for (Index e = 0; e < mesh.num_edges(); ++e) lambda[e] = std::log(mesh.length(e));
    pm::StarsAnglesState s(mesh, lambda, t.weights);
    const auto targets = jittered(t.stars, 0.2, 2);
    pm::StarsAnglesProblem p(s, targets, t.theta);
    const Evaluated at = evaluate(s, p, true);
    const Index ne = mesh.num_edges(), nv = mesh.num_vertices();
    // residuals = ⋆ - ⋆̄ (⋆ by WeightedTriangulation) and θ - θ̄ = 0 at the true lengths
    const pdm::WeightedTriangulation<> wt(mesh, t.weights);
    for (Index e = 0; e < ne; ++e) EXPECT_NEAR(at.residuals[e], wt.dual_length(e) / wt.edge_length(e) - targets[e], 1e-12);
    for (Index v = 0; v < nv; ++v) EXPECT_NEAR(at.residuals[ne + v], 0.0, 1e-12);
    // the Jacobian against central differences of the residuals
    const double h = 1e-6;
    double worst = 0;
    for (Index c = 0; c < ne + nv; ++c) {
      double& x = c < ne ? s.lambda[c] : s.w[c - ne];
      const double x0 = x;
      x = x0 + h;
      const auto rp = evaluate(s, p, false).residuals;
      x = x0 - h;
      const auto rm = evaluate(s, p, false).residuals;
      x = x0;
      for (std::size_t r = 0; r < rp.size(); ++r)
        worst = std::max(worst, std::abs((rp[r] - rm[r]) / (2 * h) - at.jacobian(Index(r), c)));
    }
    EXPECT_LT(worst, 1e-7);
    // the symmetry of L_c's Hessian: ∂θ_i/∂(l_e²) = -∂⋆_e/∂w_i
    for (Index e = 0; e < ne; ++e)
      for (Index v = 0; v < nv; ++v) {
        const double dtheta_dx = at.jacobian(ne + v, e) / (2 * mesh.length(e) * mesh.length(e));
        EXPECT_NEAR(dtheta_dx, -at.jacobian(e, ne + v), 1e-12);
      }
  }
}

TEST(StarsAngles, PoissonSystemRecoversTheWeights) {
  const auto mesh = torus_mesh(8, 6);
  const Truth t = measure(mesh, 7);
  double residual = 0;
  const auto w = pm::detail::poisson_weights(mesh, {mesh.lengths().begin(), mesh.lengths().end()}, t.stars, residual);
  EXPECT_LT(residual, 1e-12);
  EXPECT_LT(weight_error_after_shift(w, t.weights, std::pow(min_edge_length(mesh), 2)), 1e-10);
}

void round_trip(const pdm::SurfaceMesh<>& mesh, const char* name) {
  const Truth t = measure(mesh, 11);
  const auto start = jittered(mesh.lengths(), 0.05, 17);
  const auto r = pm::solve_stars_angles(mesh, t.stars, t.theta, start);
  ASSERT_TRUE(r.converged()) << name << ": " << r.solve.message << "\n" << r.ceres_report;
  EXPECT_GE(r.solve.iterations, 2) << name;
  EXPECT_LE(r.solve.relative_gradient, 1e-12) << name;
  EXPECT_LT(length_error_after_scale(r.metric.lengths, mesh.lengths()), 1e-9) << name;
  double num = 0, den = 0;  // the scale s maps the solution to the truth; weights scale by s²
  for (Index e = 0; e < mesh.num_edges(); ++e) num += r.metric.lengths[e] * mesh.length(e), den += std::pow(r.metric.lengths[e], 2);
  const double s = num / den;
  std::vector<double> w = r.metric.weights;
  for (double& x : w) x *= s * s;
  EXPECT_LT(weight_error_after_shift(w, t.weights, std::pow(min_edge_length(mesh), 2)), 1e-9) << name;
  EXPECT_LT(r.poisson_residual, 1e-9) << name;
  EXPECT_NE(r.ceres_report.find("Solver Summary"), std::string::npos);
}

TEST(StarsAngles, RoundTripJitteredGrid) { round_trip(grid_mesh(5, 4, 0.25, 4), "grid"); }
TEST(StarsAngles, RoundTripSphere) { round_trip(icosphere(2, 0.05), "sphere"); }
TEST(StarsAngles, RoundTripTorus) { round_trip(torus_mesh(10, 7), "torus"); }

TEST(StarsAngles, RejectsInvalidTargets) {
  const auto mesh = grid_mesh(3, 3, 0.2);
  const Truth t = measure(mesh, 1);
  auto stars = t.stars;
  stars[4] = std::nan("");
  EXPECT_THROW(pm::solve_stars_angles(mesh, stars, t.theta), pdm::invalid_input);
  auto theta = t.theta;
  theta[0] += 0.5;
  try {
    pm::solve_stars_angles(mesh, t.stars, theta);
    ADD_FAILURE() << "no exception";
  } catch (const pdm::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("sum to"), std::string::npos) << e.what();
  }
  EXPECT_THROW(pm::solve_stars_angles(mesh, std::vector<double>(3, 1.0), t.theta), pdm::invalid_input);
}

TEST(StarsAngles, UnreachableStarsAreNotConverged) {
  // Σ_ij ⋆_ij l_ij² = 2 Area > 0 for every metric (6.9): all-negative stars are unreachable
  const auto mesh = grid_mesh(3, 3, 0.2);
  const Truth t = measure(mesh, 1);
  std::vector<double> stars(t.stars.size(), -0.5);
  pm::StarsAnglesOptions opt;
  opt.max_iterations = 50;
  const auto r = pm::solve_stars_angles(mesh, stars, t.theta, {}, opt);
  EXPECT_FALSE(r.converged());
  EXPECT_GT(r.solve.relative_gradient, 1e-3);
}

}  // namespace
