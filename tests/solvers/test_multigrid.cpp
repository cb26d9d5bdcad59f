// AggregationMultigrid and SpdSolver's multigrid path (solvers/multigrid.hpp):
// on the Newton systems of the capacity solve (½Δ of 2D and 3D power
// diagrams, one weight pinned), conjugate gradients preconditioned by the
// V-cycle reach the requested residual (checked with Eigen's own product) and
// the Cholesky solution; the hierarchy's pieces against independent
// computations (Galerkin product against Eigen's, P 1 = 1, the renumbering
// against a dense permutation); the V-cycle is symmetric positive definite;
// results do not depend on the thread count; bad matrices fall back or throw.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <random>

#include "pdm/operators/operators.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/spd_solver.hpp"

namespace {

using Matrix = pdm::SpdSolver<double>::Matrix;
using Vector = pdm::SpdSolver<double>::Vector;

template <int D>
pdm::PointList<D> random_sites(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.001, 0.999);
  pdm::PointList<D> q(n);
  for (auto& p : q)
    for (int k = 0; k < D; ++k) p[k] = u(rng);
  return q;
}

/// ½Δ of a power diagram with random weights (up to 0.3 h², times
/// weight_factor), the diagonal of
/// cell 0 doubled and that of hidden cells set to 1: the capacity
/// solve's Newton matrix (2.22).
template <int D>
Matrix newton_matrix(int n, std::uint64_t seed, double weight_factor = 1) {
  const auto q = random_sites<D>(n, seed);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> u(0, 0.3 * std::pow(1.0 / n, 2.0 / D));
  std::vector<double> w(q.size());
  for (auto& x : w) x = weight_factor * u(rng);
  pdm::PowerDiagram<D> pd(pdm::Box<D>(), q, w);
  Matrix h = pdm::laplacian(pd);
  h *= 0.5;
  h.coeffRef(0, 0) *= 2;
  int hidden = 0;
  for (pdm::Index i = 0; i < h.rows(); ++i)
    if (h.coeff(i, i) == 0) h.coeffRef(i, i) = 1, ++hidden;
  h.makeCompressed();
  if (hidden > 0) std::cout << "[ multigrid ] " << hidden << " hidden cells of " << n << "\n";
  return h;
}

Vector zero_mean_rhs(pdm::Index n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  Vector b(n);
  for (auto& x : b) x = g(rng);
  b.array() -= b.mean();
  return b;
}

double relative_residual(const Matrix& a, const Vector& x, const Vector& b) { return (a * x - b).norm() / b.norm(); }

template <int D>
void check_against_cholesky(int n) {
  const Matrix h = newton_matrix<D>(n, 11);
  const Vector b = zero_mean_rhs(h.rows(), 12);
  pdm::SpdSolver<double> multigrid(pdm::Preconditioner::multigrid), cholesky;
  Vector x, y;
  ASSERT_TRUE(multigrid.solve_near(h, b, x, 1e-10));
  ASSERT_TRUE(cholesky.solve_near(h, b, y, 1e-10));
  EXPECT_EQ(multigrid.multigrid_setups(), 1);
  EXPECT_EQ(multigrid.factorizations(), 0) << "multigrid converged, no fallback";
  EXPECT_GE(multigrid.multigrid().levels(), 3);
  EXPECT_LE(relative_residual(h, x, b), 1e-10);
  // |x - y| <= κ · 1e-10 |y|; κ of a Laplacian pinned at one cell is O(n).
  EXPECT_LE((x - y).norm(), 1e-10 * double(n) * y.norm());
  std::cout << "[ multigrid ] D = " << D << ", n = " << n << ": " << multigrid.cg_iterations()
            << " CG iterations, " << multigrid.multigrid().levels() << " levels, operator complexity "
            << multigrid.multigrid().operator_complexity() << "\n";
}

TEST(Multigrid, SolvesThe2DNewtonSystemLikeCholesky) { check_against_cholesky<2>(6000); }
TEST(Multigrid, SolvesThe3DNewtonSystemLikeCholesky) { check_against_cholesky<3>(4000); }

TEST(Multigrid, IterationsDoNotGrowWithTheNumberOfCells) {
  std::vector<int> iterations;
  for (int n : {2000, 32000}) {
    const Matrix h = newton_matrix<2>(n, 21);
    const Vector b = zero_mean_rhs(h.rows(), 22);
    pdm::SpdSolver<double> solver(pdm::Preconditioner::multigrid);
    Vector x;
    ASSERT_TRUE(solver.solve_near(h, b, x, 1e-10));
    EXPECT_LE(relative_residual(h, x, b), 1e-10);
    iterations.push_back(solver.cg_iterations());
  }
  std::cout << "[ multigrid ] CG iterations to 1e-10 at 2000 / 32000 cells: " << iterations[0] << " / "
            << iterations[1] << "\n";
  // Multigrid: bounded independently of n (a Cholesky-free CG, e.g. Jacobi-
  // preconditioned, needs ~4x more iterations for 16x the cells).
  EXPECT_LE(iterations[1], iterations[0] + iterations[0] / 2 + 5);
}

TEST(Multigrid, VCycleIsSymmetricPositiveDefinite) {
  const Matrix h = newton_matrix<2>(5000, 31);
  pdm::AggregationMultigrid<double> mg;
  mg.setup(h);
  ASSERT_GE(mg.levels(), 3);
  std::mt19937_64 rng(32);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 5; ++trial) {
    Vector u(h.rows()), v(h.rows()), mu, mv;
    for (auto& x : u) x = g(rng);
    for (auto& x : v) x = g(rng);
    mg.apply(u, mu);
    mg.apply(v, mv);
    EXPECT_NEAR(u.dot(mv), v.dot(mu), 1e-12 * u.norm() * mv.norm());
    EXPECT_GT(u.dot(mu), 0);
  }
}

TEST(Multigrid, GalerkinProductAndProlongationAgreeWithIndependentComputations) {
  const Matrix h = newton_matrix<2>(5000, 41);
  pdm::AggregationMultigrid<double> mg;
  mg.setup(h);
  ASSERT_GE(mg.levels(), 3);
  for (int l = 0; l + 1 < mg.levels(); ++l) {
    const Matrix& p = mg.prolongation(l);
    const Matrix eigen = Matrix(p.transpose()) * mg.level_matrix(l) * p;
    EXPECT_LE((Eigen::MatrixXd(eigen) - Eigen::MatrixXd(mg.level_matrix(l + 1))).norm(),
              1e-13 * Eigen::MatrixXd(eigen).norm())
        << "level " << l;
  }
  // P_0 1 = 1 and (A_F 1)_i = (A 1)_i = 0 off the pinned row: P 1 = 1 there,
  // except at hidden cells (no neighbours), which have no coarse part.
  const Vector p1 = mg.prolongation(0) * Vector::Ones(mg.level_size(1));
  int coarse_rows = 0;
  for (pdm::Index i = 1; i < p1.size(); ++i) {
    bool isolated = true;
    for (Matrix::InnerIterator it(h, i); it; ++it) isolated = isolated && (it.index() == i || it.value() == 0);
    ASSERT_NEAR(p1[i], isolated ? 0 : 1, 1e-12) << "row " << i << ", " << h.col(i).nonZeros() << " entries";
    coarse_rows += !isolated;
  }
  EXPECT_GT(coarse_rows, 4500);
}

TEST(Multigrid, BreadthFirstRenumberingIsASymmetricPermutation) {
  const Matrix h = newton_matrix<2>(800, 51);
  const auto order = pdm::detail::breadth_first_order(h);
  ASSERT_EQ(pdm::Index(order.size()), h.rows());
  std::vector<pdm::Index> rank(order.size(), -1);
  for (std::size_t k = 0; k < order.size(); ++k) {
    ASSERT_EQ(rank[std::size_t(order[k])], -1) << "index listed twice";
    rank[std::size_t(order[k])] = pdm::Index(k);
  }
  Matrix permuted;
  pdm::detail::permute_symmetric(h, order, rank, permuted);
  const Eigen::MatrixXd dense(h), mine(permuted);
  for (pdm::Index k = 0; k < h.rows(); ++k)
    for (pdm::Index l = 0; l < h.rows(); ++l) ASSERT_EQ(mine(k, l), dense(order[k], order[l]));
  // Neighbours in a breadth-first order: every cell's first neighbour comes
  // within a few hundred places (the random input order spreads them over n).
  long far = 0;
  for (pdm::Index k = 0; k < permuted.outerSize(); ++k)
    for (Matrix::InnerIterator it(permuted, k); it; ++it) far += std::abs(it.index() - k) > 200;
  EXPECT_LT(far, permuted.nonZeros() / 20);
}

TEST(Multigrid, ResultsDoNotDependOnTheThreadCount) {
  const Matrix h = newton_matrix<2>(30000, 61);
  const Vector b = zero_mean_rhs(h.rows(), 62);
  auto solve = [&](int threads) {
    tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
    pdm::SpdSolver<double> solver(pdm::Preconditioner::multigrid);
    Vector x;
    EXPECT_TRUE(solver.solve_near(h, b, x, 1e-10));
    return x;
  };
  const Vector one = solve(1), two = solve(2);
  for (pdm::Index i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], two[i]) << "entry " << i;
}

TEST(Multigrid, ReusesTheHierarchyForNearbySystems) {
  pdm::SpdSolver<double> solver(pdm::Preconditioner::multigrid);
  Vector x;
  const Matrix h0 = newton_matrix<2>(8000, 71);
  const Vector b = zero_mean_rhs(h0.rows(), 72);
  ASSERT_TRUE(solver.solve_near(h0, b, x, 1e-10));
  // The same sites with 1% larger weights (a few more hidden cells): a nearby Laplacian.
  const Matrix h1 = newton_matrix<2>(8000, 71, 1.01);
  ASSERT_GT((Matrix(h1 - h0)).norm(), 1e-3 * h0.norm()) << "a different matrix";
  ASSERT_TRUE(solver.solve_near(h1, b, x, 1e-10));
  EXPECT_EQ(solver.multigrid_setups(), 1) << "the old hierarchy still preconditions well";
  EXPECT_LE(relative_residual(h1, x, b), 1e-10);
}

TEST(Multigrid, NonMMatricesFallBackToCholeskyAndBadDiagonalsThrow) {
  // SPD with positive off-diagonal entries (not a Laplacian): the answer is
  // still right, through the fallback factorization if CG fails.
  const int n = 600;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 4.0);
    if (i + 1 < n) t.emplace_back(i, i + 1, 1.5), t.emplace_back(i + 1, i, 1.5);
  }
  Matrix a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  const Vector b = Vector::LinSpaced(n, -1, 2);
  pdm::SpdSolver<double> solver(pdm::Preconditioner::multigrid);
  Vector x;
  ASSERT_TRUE(solver.solve_near(a, b, x, 1e-12));
  EXPECT_LE(relative_residual(a, x, b), 1e-12);

  Matrix bad = a;
  bad.coeffRef(3, 3) = -1;
  pdm::AggregationMultigrid<double> mg;
  EXPECT_THROW(mg.setup(bad), std::invalid_argument);
  Matrix rectangular(3, 4);
  EXPECT_THROW(mg.setup(rectangular), std::invalid_argument);
  EXPECT_THROW(mg.apply(b, x), std::invalid_argument) << "no hierarchy of this size";
}

}  // namespace
