#ifndef PDM_MESHING_DUAL_ENERGY_HPP
#define PDM_MESHING_DUAL_ENERGY_HPP
// The energies of thesis 6.5: how far the dual vertices c_ijk of a weighted
// triangulation (5.1) are from a target point t_ijk of their triangle,
//
//   S(p, w) = Σ_ijk a_ijk ‖t_ijk − c_ijk‖²,
//
// with t = the barycenter b_ijk for well-centered meshes (S_b, 6.18a) and t =
// the incenter i_ijk for incircle and sphere packing (S_i, 6.20).
//
// Per face (i, j, k), with u = p_j − p_i, v = p_k − p_i and the Gram entries
// A = |u|², B = u·v, C = |v|², D = AC − B² = 4a²: (5.6) gives
//   c − p_i = x u + y v,  x = (βC − αB)/2D,  y = (αA − βB)/2D,
//   α = C + w_i − w_k,  β = A + w_i − w_j,
// and t − p_i = s u + t' v (barycenter: s = t' = 1/3; incenter: s = l_ik/P,
// t' = l_ij/P, P the perimeter). So with X = x − s, Y = y − t',
//   a ‖t − c‖² = ½ √D (X² A + 2XY B + Y² C),
// a function of (A, B, C) and the two weight differences only: intrinsic,
// invariant under rigid motions. Its gradient in the positions follows from
// ∂A/∂u = 2u, ∂B/∂u = v, ∂B/∂v = u, ∂C/∂v = 2v. It is quadratic in w with
// Hessian (in the differences) √D G⁻¹/4, G = [[A, B], [B, C]]: summed over
// the faces this is ½Δ°, half the cotan Laplacian, and minimizing in w is the
// Poisson solve (6.19) Δ° w = ∇·(c° − t).
#include <Eigen/Sparse>
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/core/types.hpp"
#include "pdm/solvers/spd_solver.hpp"
#include "pdm/surface/weighted_triangulation.hpp"

namespace pdm::meshing {

/// The point each dual vertex is pulled towards.
enum class DualTarget {
  barycenter,  ///< S_b (6.18a): well-centered meshes
  incenter,    ///< S_i (6.20): incircle and sphere packing
};

/// Gram entries of a face (i, j, k): A = |p_j − p_i|², B = (p_j − p_i)·(p_k − p_i), C = |p_k − p_i|².
struct FaceGram {
  double A = 0, B = 0, C = 0;
};

/// a_ijk ‖t_ijk − c_ijk‖² of one face and its partial derivatives.
struct FaceEnergy {
  double value = 0;
  std::array<double, 3> d_gram{};    ///< ∂/∂(A, B, C)
  std::array<double, 2> d_weights{};  ///< ∂/∂(w_i − w_j), ∂/∂(w_i − w_k)
};

namespace detail {

/// t − p_i = s u + t v and the derivatives of (s, t) in (A, B, C).
struct TargetCoordinates {
  double s = 1.0 / 3, t = 1.0 / 3;
  std::array<double, 3> ds{}, dt{};
};

/// Barycenter (1/3, 1/3); incenter (l_ik, l_ij) / P with P = l_ij + l_jk + l_ik.
inline TargetCoordinates target_coordinates(DualTarget target, const FaceGram& g) {
  TargetCoordinates c;
  if (target == DualTarget::barycenter) return c;
  const double a = std::sqrt(std::max(0.0, g.A + g.C - 2 * g.B)), b = std::sqrt(g.C), cc = std::sqrt(g.A);
  const double P = a + b + cc;
  const std::array<double, 3> da{1 / (2 * a), -1 / a, 1 / (2 * a)}, db{0, 0, 1 / (2 * b)}, dc{1 / (2 * cc), 0, 0};
  c.s = b / P;
  c.t = cc / P;
  for (int q = 0; q < 3; ++q) {
    const double dP = da[q] + db[q] + dc[q];
    c.ds[q] = (db[q] - c.s * dP) / P;
    c.dt[q] = (dc[q] - c.t * dP) / P;
  }
  return c;
}

}  // namespace detail

/// a ‖t − c‖² for one face (see the header comment); dj = w_i − w_j, dk = w_i − w_k.
inline FaceEnergy face_energy(DualTarget target, const FaceGram& g, double dj, double dk) {
  const double A = g.A, B = g.B, C = g.C, D = A * C - B * B, sqrtD = std::sqrt(D);
  const double alpha = C + dk, beta = A + dj;
  const double x = (beta * C - alpha * B) / (2 * D), y = (alpha * A - beta * B) / (2 * D);  // (5.6)
  const auto tc = detail::target_coordinates(target, g);
  const double X = x - tc.s, Y = y - tc.t;
  const double Q = X * X * A + 2 * X * Y * B + Y * Y * C;
  const double gX = 2 * (X * A + Y * B), gY = 2 * (X * B + Y * C);  // ∂Q/∂X, ∂Q/∂Y
  const std::array<double, 3> dD{C, -2 * B, A};
  const std::array<double, 3> dNx{C, -alpha, beta - B}, dNy{alpha - B, -beta, A};
  const std::array<double, 3> dQ_direct{X * X, 2 * X * Y, Y * Y};
  FaceEnergy e;
  e.value = 0.5 * sqrtD * Q;
  for (int q = 0; q < 3; ++q) {
    const double dX = (dNx[q] - 2 * x * dD[q]) / (2 * D) - tc.ds[q];
    const double dY = (dNy[q] - 2 * y * dD[q]) / (2 * D) - tc.dt[q];
    const double dQ = gX * dX + gY * dY + dQ_direct[q];
    e.d_gram[q] = 0.25 * dD[q] / sqrtD * Q + 0.5 * sqrtD * dQ;
  }
  // ∂(x, y)/∂(dj, dk) = G⁻¹/2
  e.d_weights[0] = 0.5 * sqrtD * (gX * C - gY * B) / (2 * D);
  e.d_weights[1] = 0.5 * sqrtD * (-gX * B + gY * A) / (2 * D);
  return e;
}

/// Hessian of face_energy in (w_i − w_j, w_i − w_k): √D G⁻¹ / 4 (independent of w).
inline Mat<2> face_weight_hessian(const FaceGram& g) {
  const double D = g.A * g.C - g.B * g.B;
  Mat<2> h;
  h << g.C, -g.B, -g.B, g.A;
  return h * (0.25 / std::sqrt(D));
}

/// S(p, w) over a fixed connectivity (that of `mesh`); positions are 3n
/// numbers (x0, y0, z0, x1, ...). Keeps a sparse solver for the Poisson
/// solves (6.19), so it is not const-callable from several threads.
class DualEnergy {
 public:
  DualEnergy(const SurfaceMesh<>& mesh, DualTarget target) : mesh_(mesh), target_(target) {
    pattern_ = WeightedTriangulation<>(mesh).laplacian_pattern();
    pinned_ = component_pins();
  }
  Index num_vertices() const { return mesh_.num_vertices(); }
  DualTarget target() const { return target_; }
  const SurfaceMesh<>& mesh() const { return mesh_; }
  /// One vertex per connected component, whose weight (6.19) is fixed at 0
  /// (weights are defined up to a constant per component).
  const std::vector<Index>& pinned_vertices() const { return pinned_list_; }

  /// Gram entries of face f at positions x; D <= 0 means degenerate.
  FaceGram gram(std::span<const double> x, Index f) const {
    const auto& t = mesh_.face(f);
    const Vec<3> u = point(x, t[1]) - point(x, t[0]), v = point(x, t[2]) - point(x, t[0]);
    return {u.squaredNorm(), u.dot(v), v.squaredNorm()};
  }
  /// Whether every face has positive area (relative to 1e-14 of its |u|²|v|²).
  bool all_faces_proper(std::span<const double> x) const {
    for (Index f = 0; f < mesh_.num_faces(); ++f) {
      const FaceGram g = gram(x, f);
      if (!(g.A * g.C - g.B * g.B > 1e-14 * g.A * g.C)) return false;
    }
    return true;
  }

  /// S(p, w) (6.18a / 6.20); adds ∂S/∂p (3n) and ∂S/∂w (n) when given.
  double value(std::span<const double> x, std::span<const double> w, std::span<double> grad_x = {},
               std::span<double> grad_w = {}) const {
    check_sizes(x, w);
    if (!grad_x.empty()) std::fill(grad_x.begin(), grad_x.end(), 0.0);
    if (!grad_w.empty()) std::fill(grad_w.begin(), grad_w.end(), 0.0);
    double total = 0;
    for (Index f = 0; f < mesh_.num_faces(); ++f) {
      const auto& t = mesh_.face(f);
      const FaceGram g = gram(x, f);
      const FaceEnergy e = face_energy(target_, g, w[t[0]] - w[t[1]], w[t[0]] - w[t[2]]);
      total += e.value;
      if (!grad_x.empty()) add_position_gradient(x, t, e, grad_x);
      if (!grad_w.empty()) {
        grad_w[t[0]] += e.d_weights[0] + e.d_weights[1];
        grad_w[t[1]] -= e.d_weights[0];
        grad_w[t[2]] -= e.d_weights[1];
      }
    }
    return total;
  }

  /// ∂²S/∂w² = ½Δ° (the cotan Laplacian of the positions x, halved), in the
  /// pattern of the mesh's Laplacian (both triangles stored).
  Eigen::SparseMatrix<double> weight_hessian(std::span<const double> x) const {
    Eigen::SparseMatrix<double> m(num_vertices(), num_vertices());
    m.resizeNonZeros(Index(pattern_.inner.size()));
    std::copy(pattern_.outer.begin(), pattern_.outer.end(), m.outerIndexPtr());
    std::copy(pattern_.inner.begin(), pattern_.inner.end(), m.innerIndexPtr());
    double* v = m.valuePtr();
    std::fill(v, v + pattern_.inner.size(), 0.0);
    for (Index f = 0; f < mesh_.num_faces(); ++f) {
      const Mat<2> h = face_weight_hessian(gram(x, f));
      // (w_i, w_j, w_k) -> (w_i − w_j, w_i − w_k): M = [[1, −1, 0], [1, 0, −1]], H_w = Mᵀ h M
      Mat<3> hw;
      hw(0, 0) = h.sum();
      hw(0, 1) = hw(1, 0) = -(h(0, 0) + h(0, 1));
      hw(0, 2) = hw(2, 0) = -(h(1, 0) + h(1, 1));
      hw(1, 1) = h(0, 0);
      hw(2, 2) = h(1, 1);
      hw(1, 2) = hw(2, 1) = h(0, 1);
      const auto& t = mesh_.face(f);
      for (int k = 0; k < 3; ++k) {
        v[pattern_.diag_pos[t[k]]] += hw(k, k);
        const Index e = mesh_.halfedge_edge(3 * f + k);  // corners k, k+1
        const double off = hw(k, (k + 1) % 3);
        v[pattern_.edge_pos[e][0]] += off;
        v[pattern_.edge_pos[e][1]] += off;
      }
    }
    return m;
  }

  /// (6.19): the weights minimizing S at positions x (S is quadratic in w:
  /// one Newton step from w = 0 is exact), 0 at the pinned vertices.
  /// Throws numerical_error if the Laplacian cannot be factorized.
  std::vector<double> optimal_weights(std::span<const double> x) {
    const Index n = num_vertices();
    std::vector<double> zero(n, 0.0), g(n);
    value(x, zero, {}, g);
    Eigen::SparseMatrix<double> h = weight_hessian(x);
    pin(h);
    Eigen::VectorXd rhs(n);
    for (Index i = 0; i < n; ++i) rhs[i] = pinned_[i] ? 0.0 : -g[i];
    if (!solver_.factorize(h)) throw numerical_error("DualEnergy: the cotan Laplacian (6.19) is not positive definite");
    const Eigen::VectorXd w = solver_.solve(rhs);
    return std::vector<double>(w.data(), w.data() + n);
  }

  /// F(p) = min_w S(p, w) with its gradient ∂S/∂p at the minimizing weights
  /// (envelope theorem: ∂S/∂w = 0 there); the weights go to `weights`.
  double reduced(std::span<const double> x, std::span<double> grad_x = {}, std::vector<double>* weights = nullptr) {
    std::vector<double> w = optimal_weights(x);
    const double s = value(x, w, grad_x);
    if (weights) *weights = std::move(w);
    return s;
  }

  static Eigen::Map<const Vec<3>> point(std::span<const double> x, Index v) { return Eigen::Map<const Vec<3>>(&x[3 * v]); }
  static void set_point(std::span<double> x, Index v, const Vec<3>& p) { Eigen::Map<Vec<3>>(x.data() + 3 * v) = p; }

 private:
  void check_sizes(std::span<const double> x, std::span<const double> w) const {
    if (Index(x.size()) != 3 * num_vertices() || Index(w.size()) != num_vertices())
      throw invalid_input("DualEnergy: " + std::to_string(x.size()) + " coordinates and " + std::to_string(w.size()) +
                          " weights for " + std::to_string(num_vertices()) + " vertices");
  }
  void add_position_gradient(std::span<const double> x, const SurfaceMesh<>::Face& t, const FaceEnergy& e,
                             std::span<double> grad) const {
    const Vec<3> u = point(x, t[1]) - point(x, t[0]), v = point(x, t[2]) - point(x, t[0]);
    const Vec<3> gu = 2 * e.d_gram[0] * u + e.d_gram[1] * v;  // ∂/∂u
    const Vec<3> gv = e.d_gram[1] * u + 2 * e.d_gram[2] * v;  // ∂/∂v
    for (int c = 0; c < 3; ++c) {
      grad[3 * t[0] + c] -= gu[c] + gv[c];
      grad[3 * t[1] + c] += gu[c];
      grad[3 * t[2] + c] += gv[c];
    }
  }
  /// Lowest vertex of each connected component (breadth-first over edges).
  std::vector<char> component_pins() {
    const Index n = num_vertices();
    std::vector<std::vector<Index>> adj(n);
    for (const auto& e : mesh_.edges()) adj[e[0]].push_back(e[1]), adj[e[1]].push_back(e[0]);
    std::vector<char> seen(n, 0), pinned(n, 0);
    std::vector<Index> queue;
    for (Index r = 0; r < n; ++r) {
      if (seen[r]) continue;
      pinned[r] = 1;
      pinned_list_.push_back(r);
      seen[r] = 1;
      queue.assign(1, r);
      for (std::size_t q = 0; q < queue.size(); ++q)
        for (Index b : adj[queue[q]])
          if (!seen[b]) seen[b] = 1, queue.push_back(b);
    }
    return pinned;
  }
  /// Rows and columns of pinned vertices become those of the identity (the
  /// pattern is kept, so the symbolic factorization is reused).
  void pin(Eigen::SparseMatrix<double>& h) const {
    for (Index c = 0; c < h.outerSize(); ++c)
      for (Eigen::SparseMatrix<double>::InnerIterator it(h, c); it; ++it)
        if (pinned_[it.row()] || pinned_[it.col()]) it.valueRef() = it.row() == it.col() ? 1.0 : 0.0;
  }

  SurfaceMesh<> mesh_;
  DualTarget target_;
  LaplacianPattern pattern_;
  std::vector<char> pinned_;
  std::vector<Index> pinned_list_;
  SpdSolver<double> solver_;
};

}  // namespace pdm::meshing

#endif  // PDM_MESHING_DUAL_ENERGY_HPP
