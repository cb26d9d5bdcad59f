#pragma once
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
// perturbed one.)
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <memory>
#include <type_traits>
#include <vector>

#ifdef PDM_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

namespace pdm {

template <class Scalar = double>
class SpdSolver {
 public:
  using Matrix = Eigen::SparseMatrix<Scalar>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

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
    return ok_;
  }
  Vector solve(const Vector& b) const { return impl_.solve(b); }

  /// Solves a x = b (a symmetric, both triangles stored) to the relative
  /// residual `tolerance`: by preconditioned
  /// conjugate gradients with the current factor when there is one of the
  /// same size and they converge within `max_iterations`, else by factorizing
  /// a. False if a is not positive definite.
  bool solve_near(const Matrix& a, const Vector& b, Vector& x, Scalar tolerance, int max_iterations = 25) {
    if (ok_ && rows_ == a.rows() && preconditioned_cg(a, b, x, tolerance, max_iterations)) return true;
    if (!factorize(a)) return false;
    ++factorizations_;
    x = solve(b);
    return true;
  }
  /// Factorizations done by solve_near (the other solves were iterative).
  int factorizations() const { return factorizations_; }
  /// Conjugate-gradient iterations done by solve_near, in all.
  int cg_iterations() const { return cg_iterations_; }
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
  bool preconditioned_cg(const Matrix& a, const Vector& b, Vector& x, Scalar tolerance, int max_iterations) {
    const Scalar target = tolerance * b.norm();
    x.setZero(b.size());
    Vector r = b, z = solve(r), p = z, ap(b.size());
    Scalar rz = r.dot(z);
    for (int k = 0; k < max_iterations; ++k) {
      if (r.norm() <= target) return true;
      ++cg_iterations_;
      ap.noalias() = a * p;  // a holds both triangles
      const Scalar pap = p.dot(ap);
      if (!(pap > 0)) return false;
      const Scalar alpha = rz / pap;
      x += alpha * p;
      r -= alpha * ap;
      z = solve(r);
      const Scalar rz_next = r.dot(z);
      p = z + (rz_next / rz) * p;
      rz = rz_next;
    }
    return r.norm() <= target;
  }
#ifdef PDM_HAVE_CHOLMOD
  // LL^T, simplicial or supernodal as CHOLMOD's analysis decides from
  // flops / nnz(L) >= supernodal_switch. CHOLMOD's default switch, 40, takes
  // the supernodal path from ~10^4 sites of a 2D diagram, where on this
  // library's Laplacians the simplicial factorization is still 2-3x faster;
  // they break even near 200 (~3·10^5 2D sites; docs/benchmarks.md).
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
  Impl impl_;
  bool has_pattern_ = false, ok_ = false;
  Eigen::Index rows_ = 0;
  std::vector<typename Matrix::StorageIndex> outer_, inner_;
  int analyses_ = 0, factorizations_ = 0, cg_iterations_ = 0;
};

}  // namespace pdm
