// Capacity round trip (Theorem 6.4.4: ∇_w V = ½Δ): the dual areas of a
// random valid weighted mesh determine its weights up to a constant, found
// by pdm::solve_capacities (generic over Complex) and by a local Newton.
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>

#include <random>

#include "pdm/io/mesh_io.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/capacity.hpp"
#include "pdm/surface/dec.hpp"
#include "pdm/surface/delaunay.hpp"
#include "surface_fixtures.hpp"

using namespace pdm_test;
using WT = pdm::WeightedTriangulation<>;

namespace {

/// Damped Newton on ½Δ δw = V̄ - V (2.22), gauge fixed by δw_0 = 0, step
/// halved until the residual norm decreases by the factor (1 - t/2).
int newton_capacities(WT& wt, const std::vector<double>& target, double tol) {
  const Index n = wt.size();
  std::vector<double> w(wt.weights().begin(), wt.weights().end());
  auto residual = [&] {
    Eigen::VectorXd r(n);
    for (Index i = 0; i < n; ++i) r[i] = target[i] - wt.volume(i);
    return r;
  };
  Eigen::VectorXd r = residual();
  const double mean = wt.total_area() / double(n);
  for (int it = 0; it < 50; ++it) {
    if (r.cwiseAbs().maxCoeff() <= tol * mean) return it;
    const Eigen::SparseMatrix<double> L = pdm::dec::laplacian(wt);
    const Eigen::SparseMatrix<double> H = (0.5 * L).bottomRightCorner(n - 1, n - 1);
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
    if (solver.info() != Eigen::Success) return -1;
    Eigen::VectorXd dw = Eigen::VectorXd::Zero(n);
    dw.tail(n - 1) = solver.solve(r.tail(n - 1));
    const double r0 = r.norm();
    double t = 1;
    for (int k = 0; k < 30; ++k, t /= 2) {
      std::vector<double> trial(w);
      for (Index i = 0; i < n; ++i) trial[i] += t * dw[i];
      wt.set_weights(trial);
      wt.update();
      r = residual();
      if (r.norm() <= (1 - t / 2) * r0) {
        w = trial;
        break;
      }
    }
  }
  return r.cwiseAbs().maxCoeff() <= tol * mean ? 50 : -1;
}

/// CGAL's meshes have obtuse triangles, hence negative circumcentric cells;
/// intrinsic Delaunay flips (zero weights) give a mesh whose cells are
/// positive for small valid weights (the capacity targets must be positive).
pdm::SurfaceMesh<> intrinsic_delaunay(pdm::SurfaceMesh<> mesh) {
  WT wt(std::move(mesh));
  pdm::make_weighted_delaunay(wt);
  return wt.mesh();
}

void round_trip(const pdm::SurfaceMesh<>& mesh, double frac, unsigned seed, const char* name) {
  const auto w_true = valid_weights(mesh, frac, seed);
  WT ref(mesh, w_true);
  ASSERT_TRUE(ref.is_valid_dual_metric());
  std::vector<double> target(ref.volumes().begin(), ref.volumes().end());
  for (double v : target) ASSERT_GT(v, 0) << name;
  const double l = min_edge_length(mesh), scale = frac * l * l;
  auto error = [&](const WT& wt) {  // weights are determined up to an additive constant
    double shift = 0, worst = 0;
    for (Index i = 0; i < wt.size(); ++i) shift += wt.weight(i) - w_true[i];
    shift /= double(wt.size());
    for (Index i = 0; i < wt.size(); ++i) worst = std::max(worst, std::abs(wt.weight(i) - shift - w_true[i]));
    return worst;
  };
  // the library's generic solver, on the surface Complex without special code
  {
    WT wt(mesh);  // zero weights: the circumcentric dual
    pdm::CapacityOptions opt;
    opt.start_from_zero = true;
    opt.tolerance = 1e-12;
    const auto result = pdm::solve_capacities(wt, std::span<const double>(target), pdm::Uniform{}, opt);
    ASSERT_TRUE(result.converged) << name << ": " << result.message;
    EXPECT_LT(error(wt), 1e-6 * scale) << name << " after " << result.iterations << " Newton steps";
    ::testing::Test::RecordProperty(std::string(name) + "_solve_capacities_steps", result.iterations);
  }
  // the same with a CapacityState that served a power diagram (more cells,
  // numbered by its spatial_rank()) first
  {
    pdm::CapacityState<3> state;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.01, 0.99);
    pdm::PointList<3> q(std::size_t(mesh.num_vertices()) + 37);
    for (auto& x : q) x = pdm::Vec<3>(u(rng), u(rng), u(rng));
    pdm::PowerDiagram<3> pd(pdm::Box<3>(), q);
    const std::vector<double> equal(q.size(), 1.0 / double(q.size()));
    pdm::CapacityOptions diagram_opt;
    ASSERT_TRUE(pdm::solve_capacities(pd, std::span<const double>(equal), pdm::Uniform{}, diagram_opt, state).converged);
    WT wt(mesh);
    pdm::CapacityOptions opt;
    opt.start_from_zero = true;
    opt.tolerance = 1e-12;
    const auto result = pdm::solve_capacities(wt, std::span<const double>(target), pdm::Uniform{}, opt, state);
    ASSERT_TRUE(result.converged) << name << ": " << result.message;
    EXPECT_LT(error(wt), 1e-6 * scale) << name << " with a state that served a power diagram";
  }
  // an independent damped Newton on ½Δ δw = V̄ - V
  {
    WT wt(mesh);
    const int iterations = newton_capacities(wt, target, 1e-13);
    ASSERT_GE(iterations, 1) << name << ": Newton did not converge";
    EXPECT_LT(error(wt), 1e-6 * scale) << name << " after " << iterations << " Newton steps";
  }
}

}  // namespace

TEST(Capacities, RoundTripOnClosedCgalMeshes) {
  for (const char* name : {"sphere.off", "elephant.off", "eight.off"})
    round_trip(intrinsic_delaunay(pdm::read_surface_mesh(cgal_mesh(name))), 0.5, 3, name);
}

TEST(Capacities, RoundTripOnOpenCgalMeshes) {
  for (const char* name : {"mesh_with_border.off", "patch-01.off", "mushroom.off"})
    round_trip(intrinsic_delaunay(pdm::read_surface_mesh(cgal_mesh(name))), 0.5, 4, name);
}

TEST(Capacities, RoundTripOnGeneratedMeshes) {
  round_trip(icosphere(3, 0.2, 9), 0.9, 5, "noisy icosphere");
  round_trip(grid_mesh(12, 10, 0.25, 10), 0.9, 6, "jittered grid");
}
