// Edge angle / vertex area characterization (thesis 6.4.1): derivatives and
// convexity of the circle pattern energy P (6.3), round trips from a known
// (l, w), and the targets that admit no metric.
#include <gtest/gtest.h>

#include <numbers>

#include "metric/metric_fixtures.hpp"
#include "pdm/metric/angles_areas.hpp"

using namespace pdm_test;
namespace pm = pdm::metric;

namespace {

Eigen::VectorXd log_lengths(std::span<const double> l) {
  Eigen::VectorXd u(Index(l.size()));
  for (std::size_t e = 0; e < l.size(); ++e) u[Index(e)] = std::log(l[e]);
  return u;
}

// ---- derivatives -------------------------------------------------------------

void check_derivatives(const pdm::SurfaceMesh<>& mesh, const Eigen::VectorXd& u, const char* name) {
  const auto phi = pm::edge_angle_sums(mesh);  // any targets: ∇P - (φ - φ̄) does not depend on them
  pm::CirclePatternEnergy P(mesh, phi);
  Eigen::VectorXd g, gp, gm;
  P.gradient(u, g);
  const Eigen::SparseMatrix<double> H = P.hessian(u).matrix();
  const double h = 1e-6;
  double worst_g = 0, worst_h = 0;
  for (Index e = 0; e < u.size(); ++e) {
    Eigen::VectorXd up = u, um = u;
    up[e] += h, um[e] -= h;
    worst_g = std::max(worst_g, std::abs((*P.energy(up) - *P.energy(um)) / (2 * h) - g[e]));
    P.gradient(up, gp), P.gradient(um, gm);
    worst_h = std::max(worst_h, (((gp - gm) / (2 * h)) - Eigen::VectorXd(H.col(e))).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_g, 1e-7) << name;
  EXPECT_LT(worst_h, 1e-6) << name;
}

TEST(CirclePattern, GradientAndHessianMatchFiniteDifferences) {
  const auto grid = grid_mesh(4, 4, 0.3);
  check_derivatives(grid, log_lengths(jittered(grid.lengths(), 0.1, 2)), "grid");
  const auto sphere = icosphere(1, 0.1);
  check_derivatives(sphere, log_lengths(jittered(sphere.lengths(), 0.1, 4)), "sphere");
}

TEST(CirclePattern, ExtensionPastTriangleInequalitiesIsC1) {
  // lengths jittered by 60%: some faces violate (6.1) and are extended linearly
  const auto grid = grid_mesh(4, 4, 0.3);
  const auto l = jittered(grid.lengths(), 0.6, 8);
  ASSERT_FALSE(pm::faces_violating_triangle_inequality(grid, l).empty());
  check_derivatives(grid, log_lengths(l), "grid, extended");
}

TEST(CirclePattern, HessianIsHalfTheNonConformingLaplacianWithConstantKernel) {
  const auto sphere = icosphere(1, 0.1);
  pm::CirclePatternEnergy P(sphere, pm::edge_angle_sums(sphere));
  const Eigen::VectorXd u = log_lengths(sphere.lengths());
  const Eigen::SparseMatrix<double> H = P.hessian(u).matrix();
  EXPECT_LT((H * Eigen::VectorXd::Ones(u.size())).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((Eigen::MatrixXd(H) - Eigen::MatrixXd(H).transpose()).cwiseAbs().maxCoeff(), 1e-14);
  // positive semi-definite
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig{Eigen::MatrixXd(H)};
  EXPECT_GT(eig.eigenvalues()[0], -1e-12);
  EXPECT_GT(eig.eigenvalues()[1], 1e-6);  // only the constants in its kernel
}

TEST(CirclePattern, ConvexAlongRandomLines) {
  const auto torus = torus_mesh(8, 6);
  pm::CirclePatternEnergy P(torus, jittered(pm::edge_angle_sums(torus), 0.0, 1));
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  const Eigen::VectorXd u0 = log_lengths(torus.lengths());
  for (int line = 0; line < 10; ++line) {
    Eigen::VectorXd d(u0.size());
    for (auto& x : d) x = n01(rng);
    d *= 1.5 / d.norm() * std::sqrt(double(d.size()));  // long enough to cross (6.1)
    const double h = 0.02;
    for (double t = -1; t <= 1; t += h) {
      const double second = *P.energy(u0 + (t + h) * d) - 2 * *P.energy(u0 + t * d) + *P.energy(u0 + (t - h) * d);
      EXPECT_GE(second, -1e-10 * (1 + std::abs(*P.energy(u0 + t * d)))) << "line " << line << " t " << t;
    }
  }
}

// ---- round trips ---------------------------------------------------------------

void round_trip(const pdm::SurfaceMesh<>& mesh, const char* name, double start_jitter = 0.2) {
  const auto w_true = valid_weights(mesh, 0.2, 13);
  const pdm::WeightedTriangulation<> ref(mesh, w_true);
  const std::vector<double> area(ref.volumes().begin(), ref.volumes().end());
  for (double v : area) ASSERT_GT(v, 0) << name;
  const auto phi = pm::edge_angle_sums(mesh);
  const auto start = jittered(mesh.lengths(), start_jitter, 21);
  const auto r = pm::solve_angles_areas(mesh, phi, area, start);
  ASSERT_TRUE(r.converged()) << name << ": " << r.lengths.message << " / " << r.weights.message;
  EXPECT_GE(r.lengths.iterations, 2) << name;  // the start was not the answer
  EXPECT_LE(r.lengths.relative_gradient, 1e-12) << name;
  // (6.5) fixes the scale: compare without any gauge
  double worst = 0;
  for (Index e = 0; e < mesh.num_edges(); ++e)
    worst = std::max(worst, std::abs(r.metric.lengths[e] - mesh.length(e)) / mesh.length(e));
  EXPECT_LT(worst, 1e-9) << name;
  const double l = min_edge_length(mesh);
  EXPECT_LT(weight_error_after_shift(r.metric.weights, w_true, l * l), 1e-9) << name;
  EXPECT_GT(r.lengths.seconds + r.weights.seconds, 0) << name;
}

TEST(AnglesAreas, RoundTripJitteredGrid) { round_trip(grid_mesh(6, 5, 0.25, 4), "grid"); }
TEST(AnglesAreas, RoundTripSphere) { round_trip(icosphere(2, 0.05), "sphere"); }
TEST(AnglesAreas, RoundTripTorus) { round_trip(torus_mesh(12, 8), "torus"); }
TEST(AnglesAreas, RoundTripFromFarStart) { round_trip(grid_mesh(5, 5, 0.2, 6), "grid, 60% start", 0.6); }

// ---- targets admitting no metric ------------------------------------------------

TEST(AnglesAreas, RejectsInvalidTargets) {
  const auto mesh = grid_mesh(3, 3, 0.2);
  const auto phi = pm::edge_angle_sums(mesh);
  const pdm::WeightedTriangulation<> ref(mesh);
  const std::vector<double> area(ref.volumes().begin(), ref.volumes().end());
  auto expect_throw = [&](std::vector<double> p, std::vector<double> a, const std::string& what) {
    try {
      pm::solve_angles_areas(mesh, p, a);
      ADD_FAILURE() << "no exception for " << what;
    } catch (const pdm::invalid_input& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  auto p = phi;
  p[3] += 0.01;
  expect_throw(p, area, "sum to");  // Σ φ̄ != π|F|
  Index interior = 0;
  while (mesh.is_boundary_edge(interior)) ++interior;
  p = phi;
  p[interior] = 2 * std::numbers::pi + 0.1;  // the range is checked before the sum
  expect_throw(p, area, "outside (0, 2 pi)");
  p = phi;
  p[0] = -0.1;
  expect_throw(p, area, "edge 0");
  Index boundary = 0;
  while (!mesh.is_boundary_edge(boundary)) ++boundary;
  p = phi;
  p[boundary] = std::numbers::pi + 0.05;
  expect_throw(p, area, "boundary edge");
  p = phi;
  p[2] = std::nan("");
  expect_throw(p, area, "not finite");
  auto a = area;
  a[4] = 0;
  expect_throw(phi, a, "vertex 4");
  a = area;
  a.pop_back();
  expect_throw(phi, a, "areas for");
  expect_throw(std::vector<double>(phi.begin(), phi.end() - 1), area, "angles for");
}

TEST(AnglesAreas, UnreachableAnglesAreNotConverged) {
  // two triangles on edge (0,1): a face whose two boundary angles sum past π has no metric
  const pdm::PointList<3> p = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}};
  const pdm::SurfaceMesh<> mesh(p, {{{0, 1, 2}}, {{1, 0, 3}}});
  std::vector<double> phi(mesh.num_edges());
  Index shared = 0;
  while (mesh.is_boundary_edge(shared)) ++shared;
  // face 0's boundary edges get 2.0 and 1.5 (their sum exceeds π), face 1's 0.3 each
  int k0 = 0, k1 = 0;
  for (Index e = 0; e < mesh.num_edges(); ++e) {
    if (e == shared) continue;
    const bool in_face0 = mesh.edge_halfedges(e)[0] / 3 == 0;
    phi[e] = in_face0 ? (k0++ == 0 ? 2.0 : 1.5) : (k1++, 0.3);
  }
  phi[shared] = 2 * std::numbers::pi - 2.0 - 1.5 - 0.6;
  const std::vector<double> area(4, 0.25);
  const auto r = pm::solve_angles_areas(mesh, phi, area);
  EXPECT_FALSE(r.converged());
  EXPECT_FALSE(r.lengths.message.empty());
}

TEST(AnglesAreas, SetLengthsRejectsInvalidMetrics) {
  auto mesh = grid_mesh(2, 2);
  std::vector<double> l(mesh.lengths().begin(), mesh.lengths().end());
  l[0] = 10;
  EXPECT_THROW(mesh.set_lengths(l), pdm::invalid_input);
  l[0] = -1;
  EXPECT_THROW(mesh.set_lengths(l), pdm::invalid_input);
  l.pop_back();
  EXPECT_THROW(mesh.set_lengths(l), pdm::invalid_input);
}

}  // namespace
