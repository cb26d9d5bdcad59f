#ifndef PDM_MASONRY_LEAST_SQUARES_QP_HPP
#define PDM_MASONRY_LEAST_SQUARES_QP_HPP
// Convex QPs of the form of (7.21) and (7.22):
//
//   min ½‖A x - b‖² + ½ ε ‖x - x0‖²   s.t.  E x = e,  G x >= g,  lo <= x <= hi
//
// solved by IPOPT (interior point, MUMPS) through its TNLP interface with the
// residual as extra unknowns (constraints A x - r = b: the Hessian is
// diagonal and the Jacobian as sparse as A), then polished: the constraints
// active at IPOPT's solution are made equalities and the KKT system of the
// equality-constrained problem is solved by a sparse LU factorization, which
// removes the O(μ) offset of the barrier (kept only if it is feasible and no
// worse).
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"

namespace pdm::masonry {

struct LeastSquaresQP {
  Eigen::SparseMatrix<double> A, E, G;
  Eigen::VectorXd b, e, g, lo, hi, x0;
  double epsilon = 1e-12;
};

struct QPOptions {
  double tolerance = 1e-10;
  int max_iterations = 500;
  int print_level = 0;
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

/// Solves the KKT system of min ½‖Ax - b‖² + ½ε‖x - x0‖² s.t. C x = c.
inline bool solve_equality_constrained(const LeastSquaresQP& qp, const Eigen::SparseMatrix<double>& C,
                                       const Eigen::VectorXd& c, Eigen::VectorXd& x) {
  const Eigen::Index n = qp.A.cols(), m = C.rows();
  Eigen::SparseMatrix<double> eye(n, n);
  eye.setIdentity();
  const Eigen::SparseMatrix<double> h = Eigen::SparseMatrix<double>(qp.A.transpose() * qp.A) + qp.epsilon * eye;
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index k = 0; k < h.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(h, k); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
  for (Eigen::Index k = 0; k < C.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(C, k); it; ++it)
      t.emplace_back(n + it.row(), it.col(), it.value()), t.emplace_back(it.col(), n + it.row(), it.value());
  for (Eigen::Index i = 0; i < m; ++i) t.emplace_back(n + i, n + i, -1e-13);  // quasi-definite: dependent rows
  Eigen::SparseMatrix<double> kkt(n + m, n + m);
  kkt.setFromTriplets(t.begin(), t.end());
  Eigen::VectorXd rhs(n + m);
  rhs << qp.A.transpose() * qp.b + qp.epsilon * qp.x0, c;
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(kkt);
  if (lu.info() != Eigen::Success) return false;
  const Eigen::VectorXd sol = lu.solve(rhs);
  if (lu.info() != Eigen::Success || !sol.allFinite()) return false;
  x = sol.head(n);
  return true;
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
  Eigen::VectorXd candidate;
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
  result.status = "IPOPT status " + std::to_string(int(status));
  if (result.x.size() != qp.A.cols()) result.x = qp.x0;
  result.polished = qp_detail::polish(qp, result.x);
  return result;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_LEAST_SQUARES_QP_HPP
