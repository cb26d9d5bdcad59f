#ifndef PDM_METRIC_NEWTON_HPP
#define PDM_METRIC_NEWTON_HPP
// Newton's method for the convex metric energies of thesis 6.4 (the circle
// pattern energy P (6.3) and the inversive-distance packing energy), whose
// Hessians are Laplacians with the constants in their kernel:
//   (H + μ I) δ = -g with one unknown pinned (the gauge) and μ ∝ ‖g‖,
//   CHOLMOD through SpdSolver;
//   a backtracking line search that accepts a step when the energy meets
//   Armijo's condition (energy values, or for an energy known only through
//   its gradient the integral of the gradient along the step) or, where
//   energy differences drown in rounding near the solution, when the
//   gradient norm falls by (1 - t/4);
//   stop at ‖g‖ <= tolerance · scale (the targets' norm).
// Why not Ceres here: its GradientProblemSolver has only line-search
// quasi-Newton methods (L-BFGS: hundreds of iterations at 10^6 unknowns), and
// least squares on the gradient (Levenberg–Marquardt on g = 0) would
// factorize HᵀH, denser and with the square of H's condition number; a
// Newton step on H itself is one sparse Cholesky of a 2D Laplacian.
#include <Eigen/Sparse>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "pdm/core/types.hpp"
#include "pdm/solvers/spd_solver.hpp"

namespace pdm::metric {

/// The outcome of one metric solve.
struct MetricResult {
  bool converged = false;
  int iterations = 0;            ///< Newton (or Levenberg–Marquardt) steps taken
  double gradient_norm = 0;      ///< ‖∇‖₂ at the end (the residual of the measures)
  double relative_gradient = 0;  ///< gradient_norm / ‖targets‖₂
  double seconds = 0;
  std::string message;           ///< why it stopped
};

struct NewtonOptions {
  double tolerance = 1e-12;  ///< on ‖∇‖₂ / ‖targets‖₂
  int max_iterations = 100;
  int max_halvings = 50;
  double regularization = 1e-3;  ///< μ = regularization ‖g‖_∞ added to the Hessian's diagonal
};

/// The pattern of a sparse symmetric matrix that is a sum of 3 x 3 blocks,
/// one per face on three unknowns (edges or vertices), with the position of
/// every block entry in the value array: Hessians are filled in O(nnz).
class FaceBlockPattern {
 public:
  FaceBlockPattern() = default;
  FaceBlockPattern(Index n, const std::vector<std::array<Index, 3>>& unknowns) : n_(n) {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(9 * unknowns.size() + std::size_t(n));
    for (Index i = 0; i < n; ++i) t.emplace_back(int(i), int(i), 0.0);  // diagonal always present
    for (const auto& u : unknowns)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) t.emplace_back(int(u[a]), int(u[b]), 0.0);
    matrix_.resize(n, n);
    matrix_.setFromTriplets(t.begin(), t.end());
    matrix_.makeCompressed();
    position_.resize(unknowns.size());
    for (std::size_t f = 0; f < unknowns.size(); ++f)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) position_[f][3 * a + b] = find(unknowns[f][a], unknowns[f][b]);
  }
  /// Zeroes the values; then add(f, a, b, v) adds v at (unknown a, unknown b) of face f.
  Eigen::SparseMatrix<double>& clear() {
    std::fill(matrix_.valuePtr(), matrix_.valuePtr() + matrix_.nonZeros(), 0.0);
    return matrix_;
  }
  void add(std::size_t f, int a, int b, double v) { matrix_.valuePtr()[position_[f][3 * a + b]] += v; }
  Eigen::SparseMatrix<double>& matrix() { return matrix_; }
  /// Replaces row and column `pin` by those of the identity (fixes the gauge).
  void pin(Index p) {
    double* v = matrix_.valuePtr();
    for (int k = matrix_.outerIndexPtr()[p]; k < matrix_.outerIndexPtr()[p + 1]; ++k) {
      const int r = matrix_.innerIndexPtr()[k];
      v[k] = r == p ? 1.0 : 0.0;
      if (r != p) v[find(r, p)] = 0.0;
    }
  }
  void shift_diagonal(double s) {
    for (Index i = 0; i < n_; ++i) matrix_.valuePtr()[find(i, i)] += s;
  }
  double max_diagonal() {
    double m = 0;
    for (Index i = 0; i < n_; ++i) m = std::max(m, std::abs(matrix_.valuePtr()[find(i, i)]));
    return m;
  }

 private:
  int find(Index row, Index col) const {
    const int* first = matrix_.innerIndexPtr() + matrix_.outerIndexPtr()[col];
    const int* last = matrix_.innerIndexPtr() + matrix_.outerIndexPtr()[col + 1];
    return int(std::lower_bound(first, last, int(row)) - matrix_.innerIndexPtr());
  }
  Index n_ = 0;
  Eigen::SparseMatrix<double> matrix_;
  std::vector<std::array<int, 9>> position_;
};

namespace detail {

/// A solve of (H + μ I) δ = -g with H's row and column `pin` replaced by
/// the identity; μ = regularization ‖g‖_∞ when some faces are extended past
/// (6.1), where H is singular (regularized Newton: Li, Fukushima, Qi and
/// Yamashita 2004), else 0 (a μ ∝ ‖g‖ everywhere slows the low modes of
/// large meshes, whose eigenvalues are O(1/n)); μ grows if the
/// factorization still fails.
template <class Problem>
bool newton_direction(Problem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& g, double scale,
                      double regularization, SpdSolver<double>& solver, Eigen::VectorXd& step) {
  Eigen::VectorXd rhs = -g;
  rhs[p.pinned()] = 0;
  double mu = 0;
  for (int attempt = 0; attempt < 5; ++attempt) {
    FaceBlockPattern& h = p.hessian(x);
    h.pin(p.pinned());
    // μ only where faces are extended past (6.1): elsewhere H's kernel is the gauge, pinned
    if (attempt == 0 && p.extended_faces() > 0) mu = regularization * g.cwiseAbs().maxCoeff();
    if (attempt > 0) mu = std::max(100 * mu, 1e-8 * h.max_diagonal());
    if (mu > 0) h.shift_diagonal(mu);
    // inexact Newton: CG preconditioned by the last factor (SpdSolver::solve_near)
    // to a relative residual that shrinks with the gradient, refactorizing when slow
    const double cg_tolerance = std::clamp(1e-2 * g.norm() / scale, 1e-14, 1e-4);
    step.setZero(rhs.size());
    if (solver.solve_near(h.matrix(), rhs, step, cg_tolerance)) {
      step[p.pinned()] = 0;
      return step.allFinite();
    }
  }
  return false;
}

}  // namespace detail

namespace detail {

/// E(trial) - E(x): the problem's own difference when it has one
/// (energy_change: an energy known only through its gradient), else the
/// difference of its energy values; nullopt without either.
template <class Problem>
std::optional<double> energy_change(Problem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& trial,
                                    const std::optional<double>& energy_x, std::optional<double>& energy_trial) {
  if constexpr (requires { p.energy_change(x, trial); }) {
    return p.energy_change(x, trial);
  } else {
    energy_trial = p.energy(trial);
    if (!energy_x || !energy_trial) return std::nullopt;
    return *energy_trial - *energy_x;
  }
}

}  // namespace detail

/// Minimizes a convex energy over x (in place). Problem provides
///   void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g);
///   FaceBlockPattern& hessian(const Eigen::VectorXd& x);   // filled
///   std::optional<double> energy(const Eigen::VectorXd& x);
///   Index pinned() const;                                  // gauge unknown
///   Index extended_faces() const;  // faces outside (6.1) at the last hessian()
/// and optionally double energy_change(x, trial) (see detail::energy_change);
/// `scale` is the norm the gradient tolerance is relative to.
template <class Problem>
MetricResult convex_newton(Problem& p, Eigen::VectorXd& x, double scale, const NewtonOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  MetricResult r;
  SpdSolver<double> solver;
  Eigen::VectorXd g(x.size()), g_trial(x.size()), step;
  p.gradient(x, g);
  std::optional<double> energy = p.energy(x);
  auto finish = [&](bool ok, std::string why) {
    r.converged = ok;
    r.gradient_norm = g.norm();
    r.relative_gradient = r.gradient_norm / scale;
    r.message = std::move(why);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  };
  for (;;) {
    const double norm = g.norm();
    if (!std::isfinite(norm)) return finish(false, "the gradient is not finite");
    if (norm <= opt.tolerance * scale) return finish(true, "gradient below tolerance");
    if (r.iterations == opt.max_iterations) return finish(false, "iteration limit reached");
    if (!detail::newton_direction(p, x, g, scale, opt.regularization, solver, step)) return finish(false, "singular Hessian");
    const double slope = g.dot(step);
    double t = 1;
    bool accepted = false;
    for (int k = 0; k <= opt.max_halvings && !accepted; ++k, t /= 2) {
      const Eigen::VectorXd trial = x + t * step;
      p.gradient(trial, g_trial);
      if (!g_trial.allFinite()) continue;  // e.g. lengths overflowing: too long a step
      std::optional<double> e_trial;
      const std::optional<double> change = detail::energy_change(p, x, trial, energy, e_trial);
      const bool armijo = change && *change <= 1e-4 * t * slope;
      // energy differences below rounding: judge by the gradient norm
      const bool in_rounding = !change || -t * slope <= 1e-10 * (1 + std::abs(energy.value_or(0)));
      const bool smaller_gradient = in_rounding && g_trial.norm() <= (1 - t / 4) * norm;
      if (armijo || smaller_gradient) {
        x = trial;
        g.swap(g_trial);
        energy = e_trial;
        accepted = true;
      }
    }
    if (!accepted) return finish(false, "line search failed: no step decreases the energy or the gradient");
    ++r.iterations;
#ifdef PDM_METRIC_TRACE
    std::fprintf(stderr, "it %d t %g |g| %.3e\n", r.iterations, 2 * t, g.norm());
#endif
  }
}

}  // namespace pdm::metric

#endif  // PDM_METRIC_NEWTON_HPP
