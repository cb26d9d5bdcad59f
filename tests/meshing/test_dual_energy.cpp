// The energies S_b (6.18a) and S_i (6.20): values against the dual vertices
// computed from 3D positions by (5.6), gradients in positions and weights by
// central differences, the weight Hessian against the core's cotan
// Laplacian, the Poisson solve (6.19) against the thesis' right-hand side,
// and the reduced energy's gradient (envelope theorem) by differences.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "meshing/meshing_fixtures.hpp"
#include "pdm/meshing/dual_energy.hpp"
#include "pdm/surface/dec.hpp"

using namespace pdm_test;
using pdm::meshing::DualEnergy;
using pdm::meshing::DualTarget;

namespace {

constexpr DualTarget kTargets[] = {DualTarget::barycenter, DualTarget::incenter};

/// The target point of triangle (a, b, c) from positions.
V3 target_point(DualTarget t, const V3& a, const V3& b, const V3& c) {
  if (t == DualTarget::barycenter) return (a + b + c) / 3;
  const double la = (b - c).norm(), lb = (c - a).norm(), lc = (a - b).norm();  // opposite a, b, c
  return (la * a + lb * b + lc * c) / (la + lb + lc);
}

/// Σ a ‖t − c‖² with c from the closed form (5.6) of the surface tests.
double reference_energy(DualTarget t, const pdm::SurfaceMesh<>& m, std::span<const double> x, std::span<const double> w) {
  double s = 0;
  for (const auto& f : m.faces()) {
    const V3 a = DualEnergy::point(x, f[0]), b = DualEnergy::point(x, f[1]), c = DualEnergy::point(x, f[2]);
    const V3 dual = closed_dual_vertex(a, b, c, w[f[0]], w[f[1]], w[f[2]]);
    s += 0.5 * (b - a).cross(c - a).norm() * (target_point(t, a, b, c) - dual).squaredNorm();
  }
  return s;
}

/// A noisy sphere and a jittered grid lifted to a saddle: curved, one closed, one with boundary.
std::vector<pdm::SurfaceMesh<>> curved_meshes() {
  auto g = grid_mesh(4, 3, 0.3, 5);
  pdm::PointList<3> p(g.positions().begin(), g.positions().end());
  for (auto& q : p) q[2] = 0.4 * (q[0] - 0.5) * (q[1] - 0.3);
  return {icosphere(1, 0.1, 2), moved(g, p)};
}

}  // namespace

TEST(DualEnergy, MatchesTheClosedFormDualVertices) {
  for (const auto& m : curved_meshes())
    for (DualTarget t : kTargets) {
      DualEnergy e(m, t);
      const auto x = flatten(m.positions());
      const auto w = random_weights(m.num_vertices(), 0.01, 11);
      const double ref = reference_energy(t, m, x, w);
      EXPECT_NEAR(e.value(x, w), ref, 1e-12 * ref);
      EXPECT_GT(ref, 0);
    }
}

TEST(DualEnergy, GradientsMatchCentralDifferences) {
  for (const auto& m : curved_meshes())
    for (DualTarget t : kTargets) {
      DualEnergy e(m, t);
      auto x = flatten(m.positions());
      auto w = random_weights(m.num_vertices(), 0.01, 13);
      std::vector<double> gx(x.size()), gw(w.size());
      e.value(x, w, gx, gw);
      // largest |central difference − gradient| over the entries of `arg`, and the largest |gradient|
      auto check = [&](std::vector<double>& arg, const std::vector<double>& grad, double& worst, double& scale) {
        const double h = 1e-6;
        for (std::size_t k = 0; k < arg.size(); ++k) {
          const double a0 = arg[k];
          arg[k] = a0 + h;
          const double fp = e.value(x, w);
          arg[k] = a0 - h;
          const double fm = e.value(x, w);
          arg[k] = a0;
          worst = std::max(worst, std::abs((fp - fm) / (2 * h) - grad[k]));
          scale = std::max(scale, std::abs(grad[k]));
        }
      };
      double worst_x = 0, scale_x = 0, worst_w = 0, scale_w = 0;
      check(x, gx, worst_x, scale_x);
      check(w, gw, worst_w, scale_w);
      EXPECT_LT(worst_x, 1e-7 * scale_x) << int(t);
      EXPECT_LT(worst_w, 1e-7 * scale_w) << int(t);
      EXPECT_GT(scale_x, 0);
    }
}

TEST(DualEnergy, WeightHessianIsHalfTheCotanLaplacian) {
  for (const auto& m : curved_meshes()) {
    DualEnergy e(m, DualTarget::barycenter);
    const auto x = flatten(m.positions());
    const Eigen::MatrixXd H(e.weight_hessian(x));
    const Eigen::MatrixXd L(pdm::dec::laplacian(pdm::WeightedTriangulation<>(m)));  // the core's Δ°
    EXPECT_LT((H - 0.5 * L).cwiseAbs().maxCoeff(), 1e-12 * L.cwiseAbs().maxCoeff());
    // and the Hessian of value() in w (exact differences: S is quadratic in w)
    const Index n = m.num_vertices();
    std::vector<double> w(n, 0.0), g0(n), g1(n);
    e.value(x, w, {}, g0);
    for (Index j = 0; j < n; j += 3) {
      w.assign(n, 0.0);
      w[j] = 1;
      e.value(x, w, {}, g1);
      for (Index i = 0; i < n; ++i) EXPECT_NEAR(g1[i] - g0[i], H(i, j), 1e-9 * std::abs(H(j, j)));
    }
  }
}

TEST(DualEnergy, OptimalWeightsSolveThePoissonEquation) {
  for (const auto& m : curved_meshes()) {
    DualEnergy e(m, DualTarget::barycenter);
    const auto x = flatten(m.positions());
    const Index n = m.num_vertices();
    const auto w = e.optimal_weights(x);
    ASSERT_EQ(e.pinned_vertices().size(), 1u);
    EXPECT_EQ(w[e.pinned_vertices()[0]], 0.0);
    // (6.19) Δ° w = ∇·(c° − b), [∇·v]_i = Σ_ijk v_ijk · e_jk^⊥, computed from positions
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
    for (const auto& f : m.faces()) {
      const V3 p[3] = {m.position(f[0]), m.position(f[1]), m.position(f[2])};
      const V3 normal = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
      const V3 d = closed_dual_vertex(p[0], p[1], p[2], 0, 0, 0) - (p[0] + p[1] + p[2]) / 3;
      for (int k = 0; k < 3; ++k) rhs[f[k]] += d.dot(normal.cross(p[(k + 2) % 3] - p[(k + 1) % 3]));
    }
    const Eigen::SparseMatrix<double> L = pdm::dec::laplacian(pdm::WeightedTriangulation<>(m));
    const Eigen::VectorXd wv = Eigen::Map<const Eigen::VectorXd>(w.data(), n);
    EXPECT_LT((L * wv - rhs).cwiseAbs().maxCoeff(), 1e-10 * rhs.cwiseAbs().maxCoeff());
    // stationary in w, and lower than nearby weights
    std::vector<double> gw(n);
    const double s = e.value(x, w, {}, gw);
    double gmax = 0;
    for (double g : gw) gmax = std::max(gmax, std::abs(g));
    std::vector<double> zero(n, 0.0), g0(n);
    e.value(x, zero, {}, g0);
    double g0max = 0;
    for (double g : g0) g0max = std::max(g0max, std::abs(g));
    EXPECT_LT(gmax, 1e-10 * g0max);
    auto other = w;
    const auto noise = random_weights(n, 1e-3, 17);
    for (Index i = 0; i < n; ++i) other[i] += noise[i];
    EXPECT_LT(s, e.value(x, other));
    EXPECT_LT(s, e.value(x, zero));
  }
}

TEST(DualEnergy, ReducedGradientMatchesCentralDifferences) {
  for (const auto& m : curved_meshes())
    for (DualTarget t : kTargets) {
      DualEnergy e(m, t);
      auto x = flatten(m.positions());
      std::vector<double> g(x.size());
      e.reduced(x, g);
      const double h = 1e-6;
      double worst = 0, scale = 0;
      for (std::size_t k = 0; k < x.size(); ++k) {
        const double x0 = x[k];
        x[k] = x0 + h;
        const double fp = e.reduced(x);
        x[k] = x0 - h;
        const double fm = e.reduced(x);
        x[k] = x0;
        worst = std::max(worst, std::abs((fp - fm) / (2 * h) - g[k]));
        scale = std::max(scale, std::abs(g[k]));
      }
      EXPECT_LT(worst, 1e-6 * scale) << int(t);
    }
}

TEST(DualEnergy, IncircleEnergyVanishesExactlyOnAPacking) {
  // Any radii give a planar two-triangle packing: l_ij = r_i + r_j on all five edges.
  const double r[4] = {0.7, 0.4, 1.1, 0.55};
  auto apex = [&](const V3& a, const V3& b, double la, double lb, double side) {  // |pa| = la, |pb| = lb
    const double d = (b - a).norm(), s = (la * la - lb * lb + d * d) / (2 * d);
    const V3 ex = (b - a) / d, ey(-ex[1], ex[0], 0);
    return V3(a + s * ex + side * std::sqrt(la * la - s * s) * ey);
  };
  const V3 p0(0, 0, 0), p1(r[0] + r[1], 0, 0);
  const V3 p2 = apex(p0, p1, r[0] + r[2], r[1] + r[2], 1), p3 = apex(p0, p1, r[0] + r[3], r[1] + r[3], -1);
  const pdm::SurfaceMesh<> m(pdm::PointList<3>{p0, p1, p2, p3}, Faces{{0, 1, 2}, {1, 0, 3}});
  DualEnergy e(m, DualTarget::incenter);
  std::vector<double> w;
  const auto x = flatten(m.positions());
  const double s = e.reduced(x, {}, &w);
  EXPECT_LT(s, 1e-28);
  EXPECT_GT(e.value(x, std::vector<double>(4, 0.0)), 1e-4);  // not at w = 0
  // the weights of the packing are the squared radii, up to a constant
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(w[i] - w[0], r[i] * r[i] - r[0] * r[0], 1e-12);
}

TEST(DualEnergy, RejectsMismatchedSizes) {
  const auto m = icosphere(0);
  DualEnergy e(m, DualTarget::barycenter);
  const auto x = flatten(m.positions());
  EXPECT_THROW(e.value(x, std::vector<double>(3, 0.0)), pdm::invalid_input);
  EXPECT_THROW(e.value(std::span<const double>(x).first(6), std::vector<double>(12, 0.0)), pdm::invalid_input);
}
