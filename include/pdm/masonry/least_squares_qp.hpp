#ifndef PDM_MASONRY_LEAST_SQUARES_QP_HPP
#define PDM_MASONRY_LEAST_SQUARES_QP_HPP
// Convex QPs of the form of (7.21) and (7.22):
//
//   min ½‖A x - b‖² + ½ ε ‖x - x0‖²   s.t.  E x = e,  G x >= g,  lo <= x <= hi
//
// solved by a primal-dual interior point method (Mehrotra's predictor-
// corrector) whose Newton steps are the normal equations
// AᵀA + εI + G̃ᵀ Z S⁻¹ G̃, factorized by CHOLMOD (interior_point), or by IPOPT
// (interior point, MUMPS) through its TNLP interface with the residual as
// extra unknowns (constraints A x - r = b: the Hessian is diagonal and the
// Jacobian as sparse as A), which is also the fallback when the former does
// not converge. Then polished: the constraints active at the solution are
// made equalities and the equality-constrained problem is solved (proximal
// method of multipliers on one Cholesky factor), which removes the O(μ)
// offset of the barrier (kept only if it is feasible and no worse).
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/solvers/spd_solver.hpp"

namespace pdm::masonry {

struct LeastSquaresQP {
  Eigen::SparseMatrix<double> A, E, G;
  Eigen::VectorXd b, e, g, lo, hi, x0;
  double epsilon = 1e-12;
};

/// The QP solver: a primal-dual interior point method on the normal
/// equations (CHOLMOD), falling back to IPOPT when it does not converge, or
/// IPOPT alone.
enum class QPSolver { interior_point, ipopt };

struct QPOptions {
  double tolerance = 1e-10;
  int max_iterations = 500;
  int print_level = 0;
  QPSolver solver = QPSolver::interior_point;
  /// interior point: when it stalls, it returns the best iterate whose
  /// residuals (relative) and μ are below these, or fails
  double acceptable_tolerance = 1e-6, acceptable_mu = 1e-8;  // IPOPT: acceptable_tol = 1e-6
};

struct QPResult {
  Eigen::VectorXd x;
  bool solved = false;
  bool polished = false;
  int iterations = 0;
  std::string status;
};

namespace qp_detail {

using Ipopt::Number;
using IIndex = Ipopt::Index;

class Problem : public Ipopt::TNLP {
 public:
  Problem(const LeastSquaresQP& qp, QPResult& out) : qp_(qp), out_(out) {
    nx_ = IIndex(qp.A.cols());
    nr_ = IIndex(qp.A.rows());
    auto add = [&](const Eigen::SparseMatrix<double>& m, IIndex row0) {
      for (Eigen::Index k = 0; k < m.outerSize(); ++k)
        for (Eigen::SparseMatrix<double>::InnerIterator it(m, k); it; ++it)
          rows_.push_back(row0 + IIndex(it.row())), cols_.push_back(IIndex(it.col())), vals_.push_back(it.value());
    };
    add(qp.A, 0);
    for (IIndex i = 0; i < nr_; ++i) rows_.push_back(i), cols_.push_back(nx_ + i), vals_.push_back(-1);
    add(qp.E, nr_);
    add(qp.G, nr_ + IIndex(qp.E.rows()));
  }
  bool get_nlp_info(IIndex& n, IIndex& m, IIndex& nnz_jac, IIndex& nnz_h, IndexStyleEnum& style) override {
    n = nx_ + nr_;
    m = nr_ + IIndex(qp_.E.rows() + qp_.G.rows());
    nnz_jac = IIndex(vals_.size());
    nnz_h = n;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(IIndex n, Number* xl, Number* xu, IIndex m, Number* gl, Number* gu) override {
    for (IIndex j = 0; j < n; ++j) xl[j] = j < nx_ ? qp_.lo[j] : -2e19, xu[j] = j < nx_ ? qp_.hi[j] : 2e19;
    const IIndex ne = IIndex(qp_.E.rows());
    for (IIndex i = 0; i < m; ++i) {
      if (i < nr_) gl[i] = gu[i] = qp_.b[i];
      else if (i < nr_ + ne) gl[i] = gu[i] = qp_.e[i - nr_];
      else gl[i] = qp_.g[i - nr_ - ne], gu[i] = 2e19;
    }
    return true;
  }
  bool get_starting_point(IIndex, bool, Number* x, bool, Number*, Number*, IIndex, bool, Number*) override {
    const Eigen::VectorXd r = qp_.A * qp_.x0 - qp_.b;
    for (IIndex j = 0; j < nx_; ++j) x[j] = qp_.x0[j];
    for (IIndex i = 0; i < nr_; ++i) x[nx_ + i] = r[i];
    return true;
  }
  bool eval_f(IIndex, const Number* x, bool, Number& f) override {
    f = 0;
    for (IIndex j = 0; j < nx_; ++j) f += 0.5 * qp_.epsilon * (x[j] - qp_.x0[j]) * (x[j] - qp_.x0[j]);
    for (IIndex i = 0; i < nr_; ++i) f += 0.5 * x[nx_ + i] * x[nx_ + i];
    return true;
  }
  bool eval_grad_f(IIndex, const Number* x, bool, Number* g) override {
    for (IIndex j = 0; j < nx_; ++j) g[j] = qp_.epsilon * (x[j] - qp_.x0[j]);
    for (IIndex i = 0; i < nr_; ++i) g[nx_ + i] = x[nx_ + i];
    return true;
  }
  bool eval_g(IIndex, const Number* x, bool, IIndex m, Number* g) override {
    for (IIndex i = 0; i < m; ++i) g[i] = 0;
    for (std::size_t k = 0; k < vals_.size(); ++k) g[rows_[k]] += vals_[k] * x[cols_[k]];
    return true;
  }
  bool eval_jac_g(IIndex, const Number*, bool, IIndex, IIndex, IIndex* r, IIndex* c, Number* v) override {
    if (v == nullptr) {
      std::copy(rows_.begin(), rows_.end(), r);
      std::copy(cols_.begin(), cols_.end(), c);
    } else {
      std::copy(vals_.begin(), vals_.end(), v);
    }
    return true;
  }
  bool eval_h(IIndex n, const Number*, bool, Number sigma, IIndex, const Number*, bool, IIndex, IIndex* r, IIndex* c,
              Number* v) override {
    for (IIndex j = 0; j < n; ++j) {
      if (v == nullptr) r[j] = c[j] = j;
      else v[j] = sigma * (j < nx_ ? qp_.epsilon : 1.0);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, IIndex, const Number* x, const Number*, const Number*, IIndex,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.x = Eigen::Map<const Eigen::VectorXd>(x, nx_);
    out_.solved = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
  }

 private:
  const LeastSquaresQP& qp_;
  QPResult& out_;
  IIndex nx_ = 0, nr_ = 0;
  std::vector<IIndex> rows_, cols_;
  std::vector<double> vals_;
};

/// The inequality rows G̃ x >= g̃ of the interior point method: the rows of G
/// that involve an unknown (a constant row cannot be changed, and one that
/// is exactly active, as when only c moves in (7.22), would leave the
/// feasible set no interior), then the finite bounds (x_j >= lo_j as +e_j,
/// x_j <= hi_j as -e_j).
inline Eigen::SparseMatrix<double> inequality_rows(const LeastSquaresQP& qp, Eigen::VectorXd& rhs) {
  std::vector<Eigen::Index> row_of(qp.G.rows(), -1);
  std::vector<double> r;
  for (Eigen::Index k = 0; k < qp.G.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(qp.G, k); it; ++it)
      if (it.value() != 0 && row_of[it.row()] < 0) row_of[it.row()] = 0;
  for (Eigen::Index i = 0; i < qp.G.rows(); ++i)
    if (row_of[i] == 0) row_of[i] = Eigen::Index(r.size()), r.push_back(qp.g[i]);
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index k = 0; k < qp.G.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(qp.G, k); it; ++it)
      if (it.value() != 0) t.emplace_back(row_of[it.row()], it.col(), it.value());
  for (Eigen::Index j = 0; j < qp.A.cols(); ++j) {
    if (qp.lo[j] > -1e19) t.emplace_back(Eigen::Index(r.size()), j, 1.0), r.push_back(qp.lo[j]);
    if (qp.hi[j] < 1e19) t.emplace_back(Eigen::Index(r.size()), j, -1.0), r.push_back(-qp.hi[j]);
  }
  Eigen::SparseMatrix<double> m(Eigen::Index(r.size()), qp.A.cols());
  m.setFromTriplets(t.begin(), t.end());
  rhs = Eigen::Map<Eigen::VectorXd>(r.data(), Eigen::Index(r.size()));
  return m;
}

/// Largest α <= 1 with v + α dv >= 0.
inline double step_to_boundary(const Eigen::VectorXd& v, const Eigen::VectorXd& dv) {
  double alpha = 1;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (dv[i] < 0) alpha = std::min(alpha, -v[i] / dv[i]);
  return alpha;
}

/// How qp_detail::interior_point ended.
enum class InteriorPointExit { failed, converged, acceptable };

/// Mehrotra's predictor-corrector primal-dual interior point method. With
/// slacks s = G̃x - g̃ >= 0, their multipliers z >= 0 and y for E x = e, each
/// Newton step solves the normal equations
///   (AᵀA + εI + G̃ᵀ Z S⁻¹ G̃) dx - Eᵀ dy = r_x,   E dx = -(E x - e)
/// by a sparse Cholesky factorization K = LLᵀ (CHOLMOD; the pattern of K is
/// fixed, so its ordering is computed once), the equalities through their
/// dense Schur complement E K⁻¹ Eᵀ (E has two rows per free boundary vertex).
/// Stops when the scaled dual, primal and equality residuals and μ = sᵀz/p
/// are all below the tolerance (converged), or, when progress stalls, at the
/// best iterate within the acceptable tolerances (acceptable); else failed.
inline InteriorPointExit interior_point(const LeastSquaresQP& qp, const QPOptions& options, Eigen::VectorXd& x_out,
                                        int& iterations) {
  using Vector = Eigen::VectorXd;
  using Sparse = Eigen::SparseMatrix<double>;
  const Eigen::Index n = qp.A.cols(), me = qp.E.rows();
  Vector g;
  const Sparse G = inequality_rows(qp, g);
  const Sparse Gt = G.transpose(), Et = qp.E.transpose();
  const Eigen::Index p = G.rows();
  Sparse eye(n, n);
  eye.setIdentity();
  const Sparse H = Sparse(qp.A.transpose() * qp.A) + qp.epsilon * eye;
  const Vector linear = qp.A.transpose() * qp.b + qp.epsilon * qp.x0;  // ∇f = H x - linear
  const double scale_p = 1 + (p ? g.lpNorm<Eigen::Infinity>() : 0);
  const double scale_e = 1 + (me ? qp.e.lpNorm<Eigen::Infinity>() : 0);
  Vector x = qp.x0, s = (G * x - g).cwiseMax(1.0), z = Vector::Ones(p), y = Vector::Zero(me);
  SpdSolver<double> factor;
  Eigen::MatrixXd W;  // K⁻¹Eᵀ
  Eigen::LDLT<Eigen::MatrixXd> schur;  // E K⁻¹ Eᵀ
  // Few unknowns (the hole-induced step (7.22) with two divergence rows per
  // free boundary vertex: E nearly square, the optimum degenerate): the
  // steps stay in the null space of E exactly, dense.
  const bool small = me > 0 && (n + me <= 200 || n <= 2 * me);
  Eigen::MatrixXd null_basis;
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> multipliers;  // least squares Eᵀ dy = K dx - bx
  Eigen::LDLT<Eigen::MatrixXd> reduced;                                // Nᵀ K N
  if (small) {
    const Eigen::MatrixXd e_dense(qp.E);
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(e_dense.transpose());
    null_basis = Eigen::MatrixXd(qr.householderQ()).rightCols(n - qr.rank());
    multipliers.compute(e_dense.transpose());
    x += Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(e_dense).solve(Vector(qp.e - qp.E * x));
    s = (G * x - g).cwiseMax(1.0);
  }
  double best_error = std::numeric_limits<double>::infinity();
  int best_iteration = 0;
  double acceptable_error = std::numeric_limits<double>::infinity();
  Vector acceptable_x;
  for (iterations = 0; iterations < options.max_iterations; ++iterations) {
    const Vector hx = H * x, gz = Gt * z, ey = Et * y;
    const Vector rd = hx - linear - ey - gz, rp = G * x - s - g, re = qp.E * x - qp.e;
    // the dual residual relative to its largest term (round-off: w/l̄² is large)
    const double scale_d = 1 + std::max({linear.lpNorm<Eigen::Infinity>(), hx.lpNorm<Eigen::Infinity>(),
                                         p ? gz.lpNorm<Eigen::Infinity>() : 0.0, me ? ey.lpNorm<Eigen::Infinity>() : 0.0});
    const double mu = p ? s.dot(z) / double(p) : 0;
    const double infeasibility =
        std::max({rd.lpNorm<Eigen::Infinity>() / scale_d, p ? rp.lpNorm<Eigen::Infinity>() / scale_p : 0.0,
                  me ? re.lpNorm<Eigen::Infinity>() / scale_e : 0.0});
    const double error = std::max(infeasibility, mu);
    if (options.print_level > 0)
      std::fprintf(stderr, "ipm %3d  error %.3e  mu %.3e  dual %.3e  primal %.3e  equality %.3e  (n %d, p %d, me %d)\n",
                   iterations, error, mu, rd.lpNorm<Eigen::Infinity>(), p ? rp.lpNorm<Eigen::Infinity>() : 0.0,
                   me ? re.lpNorm<Eigen::Infinity>() : 0.0, int(n), int(p), int(me));
    if (!std::isfinite(error)) return InteriorPointExit::failed;
    if (error <= options.tolerance) {
      x_out = x;
      return InteriorPointExit::converged;
    }
    if (error < 0.5 * best_error) best_error = error, best_iteration = iterations;
    if (infeasibility <= options.acceptable_tolerance && mu <= options.acceptable_mu && error < acceptable_error)
      acceptable_error = error, acceptable_x = x;
    // no progress: like IPOPT, the best acceptable iterate (the Newton
    // systems' round-off bounds the dual residual near a degenerate optimum,
    // and a feasible set with an empty interior, as when only c moves in
    // (7.22) and ⋆ >= 0 holds with equality, lets μ go no further)
    if (iterations - best_iteration >= 3) {
      if (acceptable_x.size() == 0) return InteriorPointExit::failed;
      x_out = acceptable_x;
      return InteriorPointExit::acceptable;
    }
    const Vector d = z.cwiseQuotient(s);
    const Sparse K = H + Sparse(Gt * d.asDiagonal() * G);
    Sparse shifted = K;
    double shift = 0;
    while (!factor.factorize(shifted)) {  // round-off: a small diagonal shift
      const double next = shift == 0 ? 1e-14 * K.diagonal().maxCoeff() : 100 * shift;
      if (next > 1e-6 * K.diagonal().maxCoeff()) return InteriorPointExit::failed;
      shifted += (next - shift) * eye;
      shift = next;
    }
    if (small) {
      reduced.compute(null_basis.transpose() * (Eigen::MatrixXd(K) * null_basis));
    } else if (me) {
      W.resize(n, me);
      for (Eigen::Index i = 0; i < me; ++i) W.col(i) = factor.solve(Vector(Et.col(i)));
      schur.compute(qp.E * W);
    }
    // K dx - Eᵀ dy = bx, E dx = be; with equalities or a shift, refined twice
    // against the unshifted K (the Schur complement loses accuracy as K
    // becomes ill-conditioned near a degenerate optimum)
    Vector dx, dy;
    const int passes = me || shift > 0 ? 3 : 2;
    auto solve_kkt = [&](const Vector& bx, const Vector& be) {
      if (small) {  // be = -(E x - e) = 0 up to round-off: x stays on E x = e
        dx = null_basis * reduced.solve(Vector(null_basis.transpose() * bx));
        dy = multipliers.solve(Vector(K * dx - bx));
        return;
      }
      dx = Vector::Zero(n), dy = Vector::Zero(me);
      for (int pass = 0; pass < passes; ++pass) {
        const Vector rx = bx - (K * dx - Et * dy), re_ = be - qp.E * dx;
        Vector u = factor.solve(rx);
        if (me) {
          const Vector v = schur.solve(Vector(re_ - qp.E * u));
          u += W * v;
          dy += v;
        }
        dx += u;
      }
    };
    // the step for Z ds + S dz = rc
    Vector ds, dz;
    auto direction = [&](const Vector& rc) {
      solve_kkt(-rd + Gt * (rc - z.cwiseProduct(rp)).cwiseQuotient(s), -re);
      ds = G * dx + rp;
      dz = (rc - z.cwiseProduct(ds)).cwiseQuotient(s);
    };
    direction(-s.cwiseProduct(z));  // predictor (affine scaling)
    double alpha = std::min(step_to_boundary(s, ds), step_to_boundary(z, dz));
    const double mu_affine = p ? (s + alpha * ds).dot(z + alpha * dz) / double(p) : 0;
    const double sigma = mu > 0 ? std::pow(mu_affine / mu, 3) : 0;
    direction(Vector(-s.cwiseProduct(z) - ds.cwiseProduct(dz)).array() + sigma * mu);  // corrector
    alpha = std::min(1.0, 0.99 * std::min(step_to_boundary(s, ds), step_to_boundary(z, dz)));
    x += alpha * dx;
    s += alpha * ds;
    z += alpha * dz;
    if (me) y += alpha * dy;
  }
  return InteriorPointExit::failed;
}

/// Rows of G (and bounds) within `slack` of being violated at x, as equality rows.
inline Eigen::SparseMatrix<double> active_rows(const LeastSquaresQP& qp, const Eigen::VectorXd& x, double slack,
                                               Eigen::VectorXd& rhs) {
  const Eigen::VectorXd gx = qp.G * x;
  const Eigen::SparseMatrix<double, Eigen::RowMajor> g_rows(qp.G);
  std::vector<Eigen::Triplet<double>> t;
  std::vector<double> r;
  for (Eigen::Index i = 0; i < gx.size(); ++i) {
    if (gx[i] - qp.g[i] > slack * (1 + std::abs(qp.g[i]))) continue;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(g_rows, i); it; ++it)
      t.emplace_back(Eigen::Index(r.size()), it.col(), it.value());
    r.push_back(qp.g[i]);
  }
  for (Eigen::Index j = 0; j < x.size(); ++j)
    for (double bound : {qp.lo[j], qp.hi[j]})
      if (std::abs(bound) < 1e19 && std::abs(x[j] - bound) <= slack * (1 + std::abs(bound)))
        t.emplace_back(Eigen::Index(r.size()), j, 1.0), r.push_back(bound);
  Eigen::SparseMatrix<double> m(Eigen::Index(r.size()), x.size());
  m.setFromTriplets(t.begin(), t.end());
  rhs = Eigen::Map<Eigen::VectorXd>(r.data(), Eigen::Index(r.size()));
  return m;
}

/// Solves min ½‖Ax - b‖² + ½ε‖x - x0‖² s.t. C x = c, from x, by the
/// proximal method of multipliers: each step minimizes the augmented
/// Lagrangian plus ½ρ‖x - x_k‖², with one Cholesky factor of
///   M = AᵀA + (ε + ρ) I + β CᵀC
/// (CHOLMOD; dependent rows of C are harmless), and updates λ += β (C x - c);
/// its fixed point is the KKT point. Steps are solved for increments from
/// the current residuals, so round-off stays relative to them.
inline bool solve_equality_constrained(const LeastSquaresQP& qp, const Eigen::SparseMatrix<double>& C,
                                       const Eigen::VectorXd& c, Eigen::VectorXd& x) {
  using Sparse = Eigen::SparseMatrix<double>;
  const Eigen::Index n = qp.A.cols();
  Sparse eye(n, n);
  eye.setIdentity();
  const Sparse H = Sparse(qp.A.transpose() * qp.A) + qp.epsilon * eye;
  const Sparse CtC = C.transpose() * C;
  const double scale = std::max(H.diagonal().maxCoeff(), 1e-300);
  const double rho = 1e-10 * scale, beta = 1e2 * scale / std::max(CtC.rows() ? CtC.diagonal().maxCoeff() : 0.0, 1e-300);
  SpdSolver<double> factor;
  if (!factor.factorize(Sparse(H + rho * eye + beta * CtC))) return false;
  const Eigen::VectorXd linear = qp.A.transpose() * qp.b + qp.epsilon * qp.x0;
  const double c_scale = 1 + (c.size() ? c.lpNorm<Eigen::Infinity>() : 0.0);
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(C.rows());
  for (int k = 0; k < 50; ++k) {
    const Eigen::VectorXd violation = C * x - c;
    const Eigen::VectorXd gradient = H * x - linear + C.transpose() * (lambda + beta * violation);
    const Eigen::VectorXd step = factor.solve(Eigen::VectorXd(-gradient));
    if (!step.allFinite()) return false;
    x += step;
    const Eigen::VectorXd v = C * x - c;
    lambda += beta * v;
    if ((v.size() == 0 || v.lpNorm<Eigen::Infinity>() <= 1e-14 * c_scale) &&
        step.lpNorm<Eigen::Infinity>() <= 1e-14 * (1 + x.lpNorm<Eigen::Infinity>()))
      break;
  }
  return x.allFinite();
}

/// Active-set polish of an interior-point solution: the constraints active
/// at x become equalities and the equality-constrained problem, regularized
/// towards x (not x0: the least-squares part may have a large null space),
/// is solved exactly; kept when feasible and its residual is no larger.
inline bool polish(const LeastSquaresQP& qp, Eigen::VectorXd& x) {
  Eigen::VectorXd active_rhs;
  const Eigen::SparseMatrix<double> active = active_rows(qp, x, 1e-6, active_rhs);
  std::vector<Eigen::Triplet<double>> t;
  for (const auto* m : {&qp.E, &active})
    for (Eigen::Index k = 0; k < m->outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(*m, k); it; ++it)
        t.emplace_back(it.row() + (m == &qp.E ? 0 : qp.E.rows()), it.col(), it.value());
  Eigen::SparseMatrix<double> C(qp.E.rows() + active.rows(), x.size());
  C.setFromTriplets(t.begin(), t.end());
  Eigen::VectorXd c(C.rows());
  c << qp.e, active_rhs;
  LeastSquaresQP local = qp;
  local.x0 = x;
  Eigen::VectorXd candidate = x;
  if (!solve_equality_constrained(local, C, c, candidate)) return false;
  const double tol = 1e-9;
  if (((qp.G * candidate - qp.g).array() < -tol * (1 + qp.g.array().abs())).any()) return false;
  if (((candidate - qp.lo).array() < -tol).any() || ((qp.hi - candidate).array() < -tol).any()) return false;
  if (qp.E.rows() > 0 && (qp.E * candidate - qp.e).cwiseAbs().maxCoeff() > 1e-9 * (1 + qp.e.cwiseAbs().maxCoeff()))
    return false;
  if ((qp.A * candidate - qp.b).norm() > (qp.A * x - qp.b).norm() * (1 + 1e-9) + 1e-300) return false;
  x = candidate.cwiseMax(qp.lo).cwiseMin(qp.hi);  // round-off below a bound
  return true;
}

}  // namespace qp_detail

inline QPResult solve_least_squares_qp(const LeastSquaresQP& qp, const QPOptions& options = {}) {
  QPResult result;
  std::string fallback;
  if (options.solver == QPSolver::interior_point) {
    if (const auto exit = qp_detail::interior_point(qp, options, result.x, result.iterations);
        exit != qp_detail::InteriorPointExit::failed) {
      result.solved = true;
      result.status = exit == qp_detail::InteriorPointExit::converged
                          ? "interior point: converged"
                          : "interior point: solved to an acceptable level (progress stalled)";
      result.polished = qp_detail::polish(qp, result.x);
      return result;
    }
    fallback = "interior point: not converged in " + std::to_string(result.iterations) + " iterations; ";
  }
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetNumericValue("bound_relax_factor", 0);
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw numerical_error("masonry: IPOPT cannot be initialized");
  Ipopt::SmartPtr<Ipopt::TNLP> problem = new qp_detail::Problem(qp, result);
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(problem);
  result.iterations = Ipopt::IsValid(app->Statistics()) ? int(app->Statistics()->IterationCount()) : 0;
  result.status = fallback + "IPOPT status " + std::to_string(int(status));
  if (result.x.size() != qp.A.cols()) result.x = qp.x0;
  result.polished = qp_detail::polish(qp, result.x);
  return result;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_LEAST_SQUARES_QP_HPP
