#ifndef PDM_SOLVERS_SPD_SOLVER_HPP
#define PDM_SOLVERS_SPD_SOLVER_HPP
// Sparse symmetric positive definite solves for the Newton systems (2.22,
// 2.25): CHOLMOD's Cholesky through Eigen's CholmodSupport when
// pdm::cholmod is linked (PDM_HAVE_CHOLMOD), Eigen's SimplicialLDLT otherwise
// (or for a Scalar other than double). The symbolic analysis (fill-reducing
// ordering) is reused while the sparsity pattern does not change.
//
// solve_near() serves sequences of nearby systems (the Newton iterations of
// the capacity solve, whose Laplacian changes a little from one step to the
// next): conjugate gradients preconditioned by the factor of the last matrix
// factorized, and a new factorization only when they do not converge quickly.
// (Reusing just the ordering does not work: a minimum-degree or nested-
// dissection ordering of one Delaunay graph gives 5-7x the fill on a slightly
// perturbed one.) With Preconditioner::multigrid, the preconditioner is a
// smoothed-aggregation multigrid V-cycle (multigrid.hpp) instead of a factor,
// for the large Laplacians of the capacity solve: its set-up costs a few
// matrix-vector products where a factorization costs O(n^1.5). When CG stops
// converging quickly with an old hierarchy, its operators are refreshed for
// the new matrix (AggregationMultigrid::refresh) and CG goes on from where it
// stopped; a new hierarchy is built when that does not converge either, and a
// Cholesky factorization is the fallback when CG fails with a fresh one.
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <type_traits>
#include <vector>

#ifdef PDM_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include "pdm/solvers/multigrid.hpp"

namespace pdm {

/// How solve_near preconditions its conjugate gradients.
enum class Preconditioner {
  cholesky,   ///< the sparse Cholesky factor of an earlier matrix
  multigrid,  ///< a smoothed-aggregation V-cycle (symmetric M-matrices such as Δ^ρ)
};

template <class Scalar = double>
class SpdSolver {
 public:
  using Matrix = Eigen::SparseMatrix<Scalar>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  explicit SpdSolver(Preconditioner p = Preconditioner::cholesky) : preconditioner_(p) {}
  Preconditioner preconditioner() const { return preconditioner_; }
  /// Changes the preconditioner of the next solve_near (drops the current one).
  void set_preconditioner(Preconditioner p) {
    if (p != preconditioner_) live_ = Live::none;
    preconditioner_ = p;
  }

  /// Whether the multigrid path renumbers each system breadth-first first
  /// (default). A caller whose numbering already has locality (e.g. a
  /// diagram's spatial_rank()) turns it off and saves the permuted copy.
  void set_renumbering(bool on) {
    if (on != renumber_) live_ = Live::none;
    renumber_ = on;
  }
  /// Drops the current preconditioner: the next solve_near builds a new one
  /// (e.g. when the caller's numbering of the unknowns changed).
  void drop_preconditioner() { live_ = Live::none; }

  /// Name of the backend, for logs and benchmark notes.
  static const char* backend() {
#ifdef PDM_HAVE_CHOLMOD
    if constexpr (std::is_same_v<Scalar, double>) return "CHOLMOD LLT (simplicial or supernodal)";
#endif
    return "Eigen SimplicialLDLT";
  }

  /// Factorizes a (compressed) SPD matrix; false if it is not positive definite.
  bool factorize(const Matrix& a) {
    const bool same = has_pattern_ && a.rows() == rows_ &&
                      std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1, outer_.begin(),
                                 outer_.end()) &&
                      std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), inner_.begin(), inner_.end());
    if (!same) {
      impl_.analyzePattern(a);
      rows_ = a.rows();
      outer_.assign(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1);
      inner_.assign(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros());
      has_pattern_ = true;
      ++analyses_;
    }
    impl_.factorize(a);
    ok_ = impl_.info() == Eigen::Success;
    if constexpr (requires { impl_.vectorD(); })  // LDLT: positive definite iff D > 0
      ok_ = ok_ && impl_.vectorD().size() > 0 && impl_.vectorD().minCoeff() > 0;
    live_ = ok_ ? Live::cholesky : Live::none;
    return ok_;
  }
  Vector solve(const Vector& b) const { return impl_.solve(b); }

  /// Solves a x = b (a symmetric, both triangles stored) to the relative
  /// residual `tolerance`: by conjugate gradients preconditioned by the
  /// current preconditioner when there is one of the same size and they
  /// converge within `max_iterations` (for an old multigrid hierarchy: or
  /// twice its first system's iterations per decade of tolerance, then as
  /// many more with the hierarchy refreshed for a, warm); else with a new
  /// preconditioner (a factorization solves directly; a fresh multigrid
  /// hierarchy runs CG up to 10 max_iterations, then falls back to a
  /// factorization). False if a is not positive definite.
  bool solve_near(const Matrix& a, const Vector& b, Vector& x, Scalar tolerance, int max_iterations = 25) {
    Clock clock{total_seconds_};
    if (preconditioner_ == Preconditioner::multigrid && multigrid_solve(a, b, x, tolerance, max_iterations)) return true;
    if (live_ == Live::cholesky && rows_ == a.rows()) {
      fast_a_.assign(a);
      if (preconditioned_cg(fast_a_, b, x, tolerance, max_iterations)) return true;
    }
    {
      Clock setup{setup_seconds_};
      if (!factorize(a)) return false;
    }
    ++factorizations_;
    x = solve(b);
    return true;
  }
  /// Factorizations done by solve_near (the other solves were iterative).
  int factorizations() const { return factorizations_; }
  /// Multigrid hierarchies built by solve_near.
  int multigrid_setups() const { return multigrid_setups_; }
  /// Multigrid hierarchies refreshed for a nearby matrix by solve_near.
  int multigrid_refreshes() const { return multigrid_refreshes_; }
  /// Conjugate-gradient iterations done by solve_near, in all.
  int cg_iterations() const { return cg_iterations_; }
  /// Seconds solve_near spent building preconditioners (factorizations and
  /// multigrid set-ups) and, apart from that, solving.
  double setup_seconds() const { return setup_seconds_; }
  double solve_seconds() const { return total_seconds_ - setup_seconds_; }
  /// The current multigrid hierarchy (empty unless Preconditioner::multigrid).
  const AggregationMultigrid<Scalar>& multigrid() const { return multigrid_; }
  bool ok() const { return ok_; }
  /// Whether the current factor is supernodal (CHOLMOD decides per pattern).
  bool supernodal() const {
#ifdef PDM_HAVE_CHOLMOD
    if constexpr (std::is_same_v<Scalar, double>) return ok_ && impl_.is_supernodal();
#endif
    return false;
  }
  /// Number of symbolic analyses performed (pattern changes).
  int analyses() const { return analyses_; }

 private:
  // Conjugate gradients from x = 0, or from the given x when `warm` (the
  // tolerance stays relative to ‖b‖), every vector operation fused with a
  // dot product into one parallel pass (detail::blocked_sum: thread-count
  // independent), the work vectors kept from solve to solve (fresh pages cost
  // more than the arithmetic at 10^6 unknowns).
  bool preconditioned_cg(const detail::PaddedOperator<Scalar>& fast_a, const Vector& b, Vector& x, Scalar tolerance,
                         int max_iterations, bool warm = false) {
    const Index n = b.size();
    auto sum = [n](auto&& f) { return detail::blocked_sum<Scalar>(n, f); };
    Vector &r = r_, &z = z_, &p = p_, &ap = ap_;
    r.resize(n), z.resize(n), p.resize(n), ap.resize(n);
    if (warm)
      detail::symmetric_times(fast_a, x, ap);
    else
      x.resize(n);
    Scalar bb = 0;
    Scalar rr = sum([&](Index i) {
      if (!warm) x[i] = 0;
      r[i] = warm ? b[i] - ap[i] : b[i];
      return r[i] * r[i];
    });
    if (warm) bb = sum([&](Index i) { return b[i] * b[i]; });
    const Scalar target = tolerance * std::sqrt(warm ? bb : rr);
    precondition(r, z);
    Scalar rz = sum([&](Index i) {
      p[i] = z[i];
      return r[i] * z[i];
    });
    for (int k = 0; k < max_iterations; ++k) {
      if (std::sqrt(rr) <= target) return true;
      ++cg_iterations_;
      const Scalar pap = detail::symmetric_times_dot(fast_a, p, ap);  // a holds both triangles
      if (!(pap > 0)) return false;
      const Scalar alpha = rz / pap;
      rr = sum([&](Index i) {
        x[i] += alpha * p[i];
        r[i] -= alpha * ap[i];
        return r[i] * r[i];
      });
      precondition(r, z);
      const Scalar rz_next = sum([&](Index i) { return r[i] * z[i]; });
      const Scalar beta = rz_next / rz;
      detail::parallel_entries(n, [&](Index i) { p[i] = z[i] + beta * p[i]; });
      rz = rz_next;
    }
    return std::sqrt(rr) <= target;
  }
  /// solve_near with multigrid, on the system renumbered in breadth-first
  /// order (computed for the first system of each size and kept: the
  /// Laplacians of nearby diagrams have nearly the same graph) unless
  /// renumbering is off. False when multigrid fails (the caller factorizes).
  bool multigrid_solve(const Matrix& a, const Vector& b, Vector& x, Scalar tolerance, int max_iterations) {
    const Index n = a.rows();
    if (renumber_) {
      if (Index(order_.size()) != n) {
        order_ = detail::breadth_first_order(a);
        rank_.resize(order_.size());
        for (std::size_t k = 0; k < order_.size(); ++k) rank_[std::size_t(order_[k])] = Index(k);
      }
      detail::permute_symmetric(a, order_, rank_, permuted_);
      permuted_b_.resize(n);
      for (Index k = 0; k < n; ++k) permuted_b_[k] = b[order_[k]];
    }
    const Matrix& m = renumber_ ? permuted_ : a;
    fast_a_.assign(m);
    const Vector& mb = renumber_ ? permuted_b_ : b;
    Vector& mx = renumber_ ? permuted_x_ : x;
    auto done = [&] {
      if (renumber_) {
        x.resize(n);
        for (Index k = 0; k < n; ++k) x[order_[k]] = permuted_x_[k];
      }
      return true;
    };
    // An old hierarchy may take up to twice the iterations its first system
    // took (per decade of tolerance); then its operators are refreshed for
    // this matrix and CG goes on from where it stopped, with the same
    // budget; then a new hierarchy, still from there.
    bool warm = false;
    if (live_ == Live::multigrid && multigrid_.size() == n) {
      const int budget = std::max(max_iterations, int(std::ceil(2 * fresh_rate_ * decades(tolerance))));
      if (preconditioned_cg(fast_a_, mb, mx, tolerance, budget)) return done();
      warm = true;
      try {
        Clock setup{setup_seconds_};
        multigrid_.refresh(m);
        ++multigrid_refreshes_;
      } catch (const std::invalid_argument&) {
        live_ = Live::none;  // a new hierarchy below
      }
      if (live_ == Live::multigrid && preconditioned_cg(fast_a_, mb, mx, tolerance, budget, true)) return done();
    }
    try {
      Clock setup{setup_seconds_};
      multigrid_.setup(m);
      live_ = Live::multigrid;
      ++multigrid_setups_;
    } catch (const std::invalid_argument&) {
      live_ = Live::none;  // not a matrix for multigrid
      return false;
    }
    const int before = cg_iterations_;
    if (!preconditioned_cg(fast_a_, mb, mx, tolerance, 10 * max_iterations, warm)) return false;
    if (!warm) fresh_rate_ = (cg_iterations_ - before) / decades(tolerance);
    return done();
  }
  /// Decades of residual reduction asked for (at least one).
  static double decades(Scalar tolerance) { return std::max(1.0, -std::log10(double(tolerance))); }
  void precondition(const Vector& r, Vector& z) {
    if (live_ == Live::multigrid)
      multigrid_.apply(r, z);
    else
      z = solve(r);
  }
  /// Adds the seconds of its lifetime to `to`.
  struct Clock {
    double& to;
    std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
    ~Clock() { to += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
  };
#ifdef PDM_HAVE_CHOLMOD
  // LL^T, simplicial or supernodal as CHOLMOD's analysis decides from
  // flops / nnz(L) >= supernodal_switch. CHOLMOD's default switch, 40, takes
  // the supernodal path from ~10^4 sites of a 2D diagram, where on this
  // library's Laplacians the simplicial factorization is still 2-3x faster;
  // they break even near 200 (~3·10^5 2D sites; docs/performance-notes.md,
  // CHOLMOD).
  struct Cholmod : Eigen::CholmodDecomposition<Matrix, Eigen::Lower> {
    Cholmod() {
      this->setMode(Eigen::CholmodSimplicialLLt);
      this->cholmod().supernodal = CHOLMOD_AUTO;
      this->cholmod().supernodal_switch = 200;
      this->cholmod().print = 0;  // failures are reported through info()
    }
    bool is_supernodal() const { return this->m_cholmodFactor && this->m_cholmodFactor->is_super; }
  };
  using Impl = std::conditional_t<std::is_same_v<Scalar, double>, Cholmod, Eigen::SimplicialLDLT<Matrix, Eigen::Lower>>;
#else
  using Impl = Eigen::SimplicialLDLT<Matrix, Eigen::Lower>;
#endif
  enum class Live { none, cholesky, multigrid };  // what preconditions CG now
  Preconditioner preconditioner_;
  Live live_ = Live::none;
  Impl impl_;
  AggregationMultigrid<Scalar> multigrid_;
  bool has_pattern_ = false, ok_ = false, renumber_ = true;
  Eigen::Index rows_ = 0;
  std::vector<typename Matrix::StorageIndex> outer_, inner_;
  int analyses_ = 0, factorizations_ = 0, multigrid_setups_ = 0, cg_iterations_ = 0;
  int multigrid_refreshes_ = 0;
  double fresh_rate_ = 0;  // CG iterations per decade of the last hierarchy that began from x = 0
  std::vector<Index> order_, rank_;  // breadth-first renumbering for multigrid: new -> old, old -> new
  Matrix permuted_;
  Vector permuted_b_, permuted_x_;
  Vector r_, z_, p_, ap_;  // conjugate gradients' work vectors
  detail::PaddedOperator<Scalar> fast_a_;  // conjugate gradients' matrix, padded for its products
  double setup_seconds_ = 0, total_seconds_ = 0;  // in solve_near: building preconditioners, in all
};

}  // namespace pdm

#endif  // PDM_SOLVERS_SPD_SOLVER_HPP
