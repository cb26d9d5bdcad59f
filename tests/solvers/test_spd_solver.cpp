// SpdSolver (solvers/spd_solver.hpp): direct solves against a dense Cholesky,
// solve_near on a sequence of nearby systems (the Laplacians of a power
// diagram whose weights change a little): the same solution as a fresh
// factorization to the requested residual, through conjugate gradients
// preconditioned by the first factor, and a refactorization when the
// preconditioner no longer fits.
#include <gtest/gtest.h>

#include <array>
#include <random>

#include "pdm/density/uniform.hpp"
#include "pdm/operators/operators.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/spd_solver.hpp"

namespace {

using Matrix = pdm::SpdSolver<double>::Matrix;
using Vector = pdm::SpdSolver<double>::Vector;

/// Δ of a power diagram of n random sites with weights `scale` h² · U[0,1),
/// plus the identity / n (positive definite).
Matrix diagram_laplacian(const pdm::PointList<2>& q, double scale, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double h2 = 1.0 / double(q.size());
  std::vector<double> w(q.size());
  for (auto& x : w) x = scale * h2 * u(rng);
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q, w);
  Matrix a = pdm::laplacian(pd);
  for (pdm::Index i = 0; i < a.rows(); ++i) a.coeffRef(i, i) += 1.0 / double(q.size());
  a.makeCompressed();
  return a;
}

pdm::PointList<2> random_sites(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.001, 0.999);
  pdm::PointList<2> q(n);
  for (auto& p : q) p = pdm::Vec<2>(u(rng), u(rng));
  return q;
}

double relative_residual(const Matrix& a, const Vector& x, const Vector& b) { return (a * x - b).norm() / b.norm(); }

TEST(SpdSolver, DirectSolveMatchesDenseCholesky) {
  const auto q = random_sites(300, 1);
  const Matrix a = diagram_laplacian(q, 0.1, 2);
  Vector b = Vector::LinSpaced(a.rows(), -1, 1);
  pdm::SpdSolver<double> solver;
  ASSERT_TRUE(solver.factorize(a));
  const Vector x = solver.solve(b);
  const Vector dense = Eigen::MatrixXd(a).llt().solve(b);
  EXPECT_LE((x - dense).norm(), 1e-10 * dense.norm());
}

TEST(SpdSolver, SolveNearReusesTheFactorForNearbySystems) {
  const auto q = random_sites(2000, 3);
  const Matrix a0 = diagram_laplacian(q, 0.0, 4);
  const Matrix a1 = diagram_laplacian(q, 0.02, 5);  // a few facets flip, lengths change
  ASSERT_NE(a0.nonZeros(), 0);
  std::mt19937_64 rng(6);
  std::normal_distribution<double> g(0, 1);
  Vector b(a0.rows());
  for (auto& v : b) v = g(rng);

  pdm::SpdSolver<double> solver;
  Vector x0, x1;
  ASSERT_TRUE(solver.solve_near(a0, b, x0, 1e-10));
  EXPECT_EQ(solver.factorizations(), 1);
  EXPECT_EQ(solver.cg_iterations(), 0);
  EXPECT_LE(relative_residual(a0, x0, b), 1e-10);

  ASSERT_TRUE(solver.solve_near(a1, b, x1, 1e-10));
  EXPECT_EQ(solver.factorizations(), 1) << "a nearby system is solved by preconditioned CG";
  EXPECT_GT(solver.cg_iterations(), 0);
  EXPECT_LE(relative_residual(a1, x1, b), 1e-10);
  // the same solution as a direct solve of a1
  pdm::SpdSolver<double> direct;
  ASSERT_TRUE(direct.factorize(a1));
  const Vector x1_direct = direct.solve(b);
  EXPECT_LE((x1 - x1_direct).norm(), 1e-8 * x1_direct.norm());
}

TEST(SpdSolver, SolveNearRefactorizesWhenThePreconditionerNoLongerFits) {
  const auto q = random_sites(2000, 7);
  const Matrix a0 = diagram_laplacian(q, 0.0, 8);
  Matrix far = diagram_laplacian(q, 0.0, 8);
  far *= 1e3;  // same pattern, a different scale along one block: CG stalls
  for (pdm::Index i = 0; i < far.rows() / 2; ++i) far.coeffRef(i, i) += 1e4;
  far.makeCompressed();
  Vector b = Vector::Ones(a0.rows());
  pdm::SpdSolver<double> solver;
  Vector x;
  ASSERT_TRUE(solver.solve_near(a0, b, x, 1e-12));
  ASSERT_TRUE(solver.solve_near(far, b, x, 1e-12, /*max_iterations=*/3));
  EXPECT_EQ(solver.factorizations(), 2);
  EXPECT_LE(relative_residual(far, x, b), 1e-12);
}

TEST(SpdSolver, SolveNearReportsAnIndefiniteMatrix) {
  Matrix a(2, 2);
  a.insert(0, 0) = 1;
  a.insert(1, 0) = 2;
  a.insert(0, 1) = 2;
  a.insert(1, 1) = 1;  // eigenvalues 3 and -1
  a.makeCompressed();
  pdm::SpdSolver<double> solver;
  Vector x;
  EXPECT_FALSE(solver.solve_near(a, Vector::Ones(2), x, 1e-12));
}

#ifdef PDM_HAVE_CHOLMOD
// CHOLMOD picks simplicial or supernodal per pattern (flops / nnz(L) against
// the switch SpdSolver sets): a 2D diagram of 300 sites is simplicial, a 3D
// one of 4000 sites supernodal; both solve to the dense / LDLT answer.
TEST(SpdSolver, SimplicialAndSupernodalFactorsAgreeWithAnIndependentSolver) {
  const Matrix small = diagram_laplacian(random_sites(300, 9), 0.1, 10);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.001, 0.999);
  pdm::PointList<3> q3(4000);
  for (auto& p : q3) p = pdm::Vec<3>(u(rng), u(rng), u(rng));
  pdm::PowerDiagram<3> pd3(pdm::Box<3>(), q3);
  Matrix big = pdm::laplacian(pd3);
  for (pdm::Index i = 0; i < big.rows(); ++i) big.coeffRef(i, i) += 1.0 / double(big.rows());
  big.makeCompressed();
  for (const Matrix* a : std::array<const Matrix*, 2>{&small, &big}) {
    const bool expect_super = a == &big;
    Vector b = Vector::LinSpaced(a->rows(), -1, 1);
    pdm::SpdSolver<double> solver;
    ASSERT_TRUE(solver.factorize(*a));
    EXPECT_EQ(solver.supernodal(), expect_super) << a->rows() << " unknowns";
    const Vector x = solver.solve(b);
    Eigen::SimplicialLDLT<Matrix> ldlt(*a);
    const Vector y = ldlt.solve(b);
    EXPECT_LE((x - y).norm(), 1e-9 * y.norm());
    EXPECT_LE(relative_residual(*a, x, b), 1e-12);
  }
}
#endif

}  // namespace
