// Inversive-distance circle packing (thesis 6.4.3): the packing energy's
// gradient (θ̄ - θ) against finite differences of the energy (integrated
// along segments), its Hessian (the weighted Laplacian Δ) against finite
// differences of the gradient and against pdm::dec::laplacian, convexity
// along random lines, round trips, and targets that admit no metric.
#include <gtest/gtest.h>

#include <numbers>

#include "metric/metric_fixtures.hpp"
#include "pdm/metric/inversive.hpp"
#include "pdm/surface/dec.hpp"

using namespace pdm_test;
namespace pm = pdm::metric;

namespace {

/// A packing metric of the mesh: its lengths and radii r_i = c_i (shortest edge at i)/2, c in [0.5, 0.9].
struct Packing {
  std::vector<double> weights, eta, theta;
  Eigen::VectorXd u;
};
Packing known_packing(const pdm::SurfaceMesh<>& mesh, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> c(0.5, 0.9);
  Packing p;
  p.u = pm::default_scalings(mesh);
  p.weights.resize(mesh.num_vertices());
  for (Index v = 0; v < mesh.num_vertices(); ++v) {
    p.u[v] += std::log(c(rng));
    p.weights[v] = std::exp(2 * p.u[v]);
  }
  p.eta = pm::inversive_distances(mesh, mesh.lengths(), p.weights);
  p.theta = pm::vertex_angle_sums(mesh);
  return p;
}

TEST(CirclePacking, LengthsReproduceTheMetric) {
  const auto mesh = icosphere(1, 0.1);
  const Packing p = known_packing(mesh, 1);
  for (double e : p.eta) EXPECT_GT(e, 0);
  const auto l = pm::packing_lengths(mesh, p.eta, p.u);  // (6.16) inverts (6.15)
  for (Index e = 0; e < mesh.num_edges(); ++e) EXPECT_NEAR(l[e], mesh.length(e), 1e-14 * mesh.length(e));
}

TEST(CirclePacking, GradientAndHessianMatchFiniteDifferences) {
  for (const auto& mesh : {grid_mesh(4, 4, 0.3), icosphere(1, 0.1), torus_mesh(8, 6)}) {
    const Packing p = known_packing(mesh, 2);
    auto theta = jittered(p.theta, 0.0, 1);
    pm::CirclePackingEnergy E(mesh, theta, p.eta);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> d(-0.1, 0.1);
    Eigen::VectorXd u = p.u, ref = p.u;
    for (auto& x : u) x += d(rng);
    Eigen::VectorXd g, gp, gm;
    E.gradient(u, g);
    const Eigen::SparseMatrix<double> H = E.hessian(u).matrix();
    const double h = 1e-5;
    double worst_g = 0, worst_h = 0;
    for (Index v = 0; v < u.size(); ++v) {
      Eigen::VectorXd up = u, um = u;
      up[v] += h, um[v] -= h;
      worst_g = std::max(worst_g, std::abs((pm::packing_energy(E, up, ref) - pm::packing_energy(E, um, ref)) / (2 * h) - g[v]));
      E.gradient(up, gp), E.gradient(um, gm);
      worst_h = std::max(worst_h, (((gp - gm) / (2 * h)) - Eigen::VectorXd(H.col(v))).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst_g, 1e-7);
    EXPECT_LT(worst_h, 1e-7);
  }
}

TEST(CirclePacking, HessianIsTheWeightedLaplacian) {
  const auto mesh = torus_mesh(8, 6);
  const Packing p = known_packing(mesh, 3);
  pm::CirclePackingEnergy E(mesh, p.theta, p.eta);
  const Eigen::SparseMatrix<double> H = E.hessian(p.u).matrix();
  const pdm::WeightedTriangulation<> wt(mesh, p.weights);
  const Eigen::SparseMatrix<double> L = pdm::dec::laplacian(wt);
  EXPECT_LT((Eigen::MatrixXd(H) - Eigen::MatrixXd(L)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(CirclePacking, ConvexAlongRandomLines) {
  const auto mesh = icosphere(1, 0.1);
  const Packing p = known_packing(mesh, 5);
  pm::CirclePackingEnergy E(mesh, p.theta, p.eta);
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  for (int line = 0; line < 10; ++line) {
    Eigen::VectorXd d(p.u.size());
    for (auto& x : d) x = n01(rng);
    d *= 0.5 / d.norm() * std::sqrt(double(d.size()));
    // the directional derivative ∇E · d is non-decreasing along the line
    Eigen::VectorXd g;
    double last = -1e300;
    for (double t = -1; t <= 1; t += 0.02) {
      E.gradient(p.u + t * d, g);
      const double slope = g.dot(d);
      EXPECT_GE(slope, last - 1e-12 * std::abs(slope)) << "line " << line << " t " << t;
      last = slope;
    }
  }
}

void round_trip(const pdm::SurfaceMesh<>& mesh, const char* name) {
  const Packing p = known_packing(mesh, 7);
  const auto r = pm::solve_inversive(mesh, p.theta, p.eta);  // default start: every c = 1
  ASSERT_TRUE(r.converged()) << name << ": " << r.solve.message;
  EXPECT_GE(r.solve.iterations, 2) << name;
  EXPECT_LE(r.solve.relative_gradient, 1e-12) << name;
  EXPECT_LT(length_error_after_scale(r.metric.lengths, mesh.lengths()), 1e-9) << name;
  // weights scale with the square of the lengths
  double s = 0, n = 0;
  for (Index e = 0; e < mesh.num_edges(); ++e) s += mesh.length(e) * r.metric.lengths[e], n += r.metric.lengths[e] * r.metric.lengths[e];
  s /= n;
  double worst = 0;
  for (Index v = 0; v < mesh.num_vertices(); ++v)
    worst = std::max(worst, std::abs(s * s * r.metric.weights[v] - p.weights[v]) / p.weights[v]);
  EXPECT_LT(worst, 1e-9) << name;
}

TEST(InversivePacking, RoundTripJitteredGrid) { round_trip(grid_mesh(6, 5, 0.25, 4), "grid"); }
TEST(InversivePacking, RoundTripSphere) { round_trip(icosphere(2, 0.05), "sphere"); }
TEST(InversivePacking, RoundTripTorus) { round_trip(torus_mesh(12, 8), "torus"); }

TEST(InversivePacking, RejectsInvalidTargets) {
  const auto mesh = grid_mesh(3, 3, 0.2);
  const Packing p = known_packing(mesh, 1);
  auto expect_throw = [&](std::vector<double> theta, std::vector<double> eta, const std::string& what) {
    try {
      pm::solve_inversive(mesh, theta, eta);
      ADD_FAILURE() << "no exception for " << what;
    } catch (const pdm::invalid_input& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  auto eta = p.eta;
  eta[5] = -0.1;
  expect_throw(p.theta, eta, "edge 5");
  eta = p.eta;
  eta[1] = std::numeric_limits<double>::infinity();
  expect_throw(p.theta, eta, "not finite");
  auto theta = p.theta;
  theta[2] += 0.1;
  expect_throw(theta, p.eta, "sum to");
  theta = p.theta;
  theta[3] = -theta[3];
  expect_throw(theta, p.eta, "vertex 3");
  expect_throw(std::vector<double>(p.theta.begin(), p.theta.end() - 1), p.eta, "angles for");
  EXPECT_THROW(pm::inversive_distances(mesh, mesh.lengths(), std::vector<double>(mesh.num_vertices(), -1.0)),
               pdm::invalid_input);
}

TEST(InversivePacking, UnreachableAnglesAreNotConverged) {
  // one triangle with orthogonal circles (η = 0): l_ij² = r_i² + r_j², so
  // cos α_0 = r_0² / (l_01 l_02) > 0 and no packing has an angle of 2 at vertex 0
  const pdm::PointList<3> p = {{0, 0, 0}, {1, 0, 0}, {0.3, 0.8, 0}};
  const pdm::SurfaceMesh<> mesh(p, {{{0, 1, 2}}});
  const std::vector<double> theta = {2.0, 0.6, std::numbers::pi - 2.6}, eta(3, 0.0);
  const auto r = pm::solve_inversive(mesh, theta, eta);
  EXPECT_FALSE(r.converged()) << r.solve.message;
  EXPECT_FALSE(r.solve.message.empty());
  // reachable angles (those of a packing with η = 0) converge
  const std::vector<double> w = {0.2, 0.3, 0.25};
  std::vector<double> l(3);
  for (Index e = 0; e < 3; ++e) l[e] = std::sqrt(w[mesh.edge(e)[0]] + w[mesh.edge(e)[1]]);
  const auto ok = pm::solve_inversive(mesh, pm::vertex_angle_sums(mesh, l), eta);
  EXPECT_TRUE(ok.converged()) << ok.solve.message;
}

}  // namespace
