// AggregationMultigrid and SpdSolver's multigrid path (solvers/multigrid.hpp):
// on the Newton systems of the capacity solve (½Δ of 2D and 3D power
// diagrams, one weight pinned), conjugate gradients preconditioned by the
// V-cycle reach the requested residual (checked with Eigen's own product) and
// the Cholesky solution; the hierarchy's pieces against independent
// computations (Galerkin product against Eigen's, P 1 = 1, the renumbering
// against a dense permutation); the V-cycle is symmetric positive definite;
// results do not depend on the thread count; bad matrices fall back or throw.
// Padded columns give the matrix's products bit for bit; a refreshed
// hierarchy has the Galerkin operators of its new matrix, and solve_near
// refreshes an old one that no longer preconditions well.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <array>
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
  // A fresh hierarchy, then a nearby system through the refreshed one.
  const Matrix h0 = newton_matrix<2>(30000, 61), h1 = newton_matrix<2>(30000, 61, 1.1);
  const Vector b = zero_mean_rhs(h0.rows(), 62);
  auto solve = [&](int threads) {
    tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
    pdm::SpdSolver<double> solver(pdm::Preconditioner::multigrid);
    std::array<Vector, 2> x;
    EXPECT_TRUE(solver.solve_near(h0, b, x[0], 1e-10));
    EXPECT_TRUE(solver.solve_near(h1, b, x[1], 1e-10));
    EXPECT_EQ(solver.multigrid_refreshes(), 1);
    return x;
  };
  const auto one = solve(1), two = solve(2);
  for (int s = 0; s < 2; ++s)
    for (pdm::Index i = 0; i < one[s].size(); ++i) ASSERT_EQ(one[s][i], two[s][i]) << "system " << s << ", entry " << i;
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

TEST(Multigrid, PaddedColumnsGiveTheProductsOfTheMatrixBitForBit) {
  const Matrix h = newton_matrix<2>(3000, 81);
  const Vector v = zero_mean_rhs(h.rows(), 82);
  pdm::detail::PaddedColumns<double, 8> padded;
  padded.assign(Matrix(h.topRows(2000)));  // not square: 2000 x 3000, columns of 0-9 entries
  const Matrix top = h.topRows(2000);
  ASSERT_EQ(padded.cols(), top.cols());
  const Vector u = v.head(2000);
  for (pdm::Index j = 0; j < top.cols(); ++j) {
    const auto length = padded.outer[j + 1] - padded.outer[j];
    ASSERT_EQ(length % 8, 0);
    ASSERT_GE(length, top.col(j).nonZeros());
    ASSERT_LT(length, top.col(j).nonZeros() + 8);
    double plain = 0;  // the column's own entries, in storage order
    for (Matrix::InnerIterator it(top, j); it; ++it) plain += it.value() * u[it.index()];
    ASSERT_EQ(padded.dot(j, u), plain) << "column " << j;
  }
  // y = h v and v · y through the padded operator, against Eigen's product.
  pdm::detail::PaddedOperator<double> a;
  a.assign(h);
  Vector y;
  const double vy = pdm::detail::symmetric_times_dot(a, v, y);
  EXPECT_LE((y - h * v).norm(), 1e-14 * (h * v).norm());
  EXPECT_NEAR(vy, v.dot(h * v), 1e-12 * std::abs(v.dot(h * v)));
}

TEST(Multigrid, RefreshedHierarchyHasTheGalerkinOperatorsOfTheNewMatrix) {
  const Matrix h0 = newton_matrix<2>(6000, 91);
  // The same sites with weights 10% larger: 23 more hidden cells (172), as
  // after a Newton step that hides a few sites. The old operators then need
  // 4 times the iterations of a fresh hierarchy (116 against 26).
  const Matrix h1 = newton_matrix<2>(6000, 91, 1.1);
  const Vector b = zero_mean_rhs(h0.rows(), 92);
  pdm::AggregationMultigrid<double> mg;
  mg.setup(h0);
  ASSERT_GE(mg.levels(), 3);
  std::vector<Matrix> prolongations;
  for (int l = 0; l + 1 < mg.levels(); ++l) prolongations.push_back(mg.prolongation(l));
  mg.refresh(h1);
  EXPECT_EQ((Matrix(mg.level_matrix(0) - h1)).norm(), 0);
  for (int l = 0; l + 1 < mg.levels(); ++l) {
    const Matrix& p = mg.prolongation(l);
    EXPECT_EQ((Matrix(p - prolongations[std::size_t(l)])).norm(), 0) << "level " << l << ": prolongation kept";
    const Matrix eigen = Matrix(p.transpose()) * mg.level_matrix(l) * p;
    EXPECT_LE((Eigen::MatrixXd(eigen) - Eigen::MatrixXd(mg.level_matrix(l + 1))).norm(),
              1e-13 * Eigen::MatrixXd(eigen).norm())
        << "level " << l;
  }
  // Still symmetric positive definite; on h1 it preconditions CG in less
  // than half the iterations of the old operators and at most 1.5 times
  // those of a fresh hierarchy (33 against 116 and 26).
  Vector u = zero_mean_rhs(h1.rows(), 93), v = zero_mean_rhs(h1.rows(), 94), mu, mv;
  mg.apply(u, mu), mg.apply(v, mv);
  EXPECT_NEAR(u.dot(mv), v.dot(mu), 1e-12 * u.norm() * mv.norm());
  EXPECT_GT(u.dot(mu), 0);
  auto cg_iterations = [&](pdm::AggregationMultigrid<double>& m) {
    Vector x = Vector::Zero(h1.rows()), r = b, z, p;
    m.apply(r, z);
    p = z;
    double rz = r.dot(z);
    for (int k = 1; k <= 500; ++k) {
      const Vector ap = h1 * p;
      const double alpha = rz / p.dot(ap);
      x += alpha * p, r -= alpha * ap;
      if (r.norm() <= 1e-10 * b.norm()) return k;
      m.apply(r, z);
      const double next = r.dot(z);
      p = z + (next / rz) * p, rz = next;
    }
    return 501;
  };
  pdm::AggregationMultigrid<double> stale, fresh;
  stale.setup(h0), fresh.setup(h1);
  const int refreshed_its = cg_iterations(mg), stale_its = cg_iterations(stale), fresh_its = cg_iterations(fresh);
  std::cout << "[ multigrid ] CG iterations on h1: fresh " << fresh_its << ", refreshed " << refreshed_its
            << ", old operators " << stale_its << "\n";
  EXPECT_LT(2 * refreshed_its, stale_its);
  EXPECT_LE(2 * refreshed_its, 3 * fresh_its);
  EXPECT_THROW(mg.refresh(Matrix(h1.topLeftCorner(100, 100))), std::invalid_argument);
  EXPECT_EQ(mg.size(), h1.rows()) << "a matrix of another size leaves the hierarchy as it was";
  Matrix bad = h1;
  bad.coeffRef(5, 5) = -1;
  EXPECT_THROW(mg.refresh(bad), std::invalid_argument);
  EXPECT_TRUE(mg.empty()) << "a failed refresh leaves no hierarchy";
}

TEST(Multigrid, SolveNearRefreshesAnOldHierarchyThatNoLongerFits) {
  const Matrix h0 = newton_matrix<2>(20000, 101);
  const Matrix h1 = newton_matrix<2>(20000, 101, 1.1);  // 10% larger weights: more hidden cells
  const Vector b = zero_mean_rhs(h0.rows(), 102);
  pdm::SpdSolver<double> solver(pdm::Preconditioner::multigrid);
  Vector x;
  ASSERT_TRUE(solver.solve_near(h0, b, x, 1e-10));
  const int fresh = solver.cg_iterations();
  ASSERT_TRUE(solver.solve_near(h1, b, x, 1e-10));
  EXPECT_EQ(solver.multigrid_setups(), 1);
  EXPECT_EQ(solver.multigrid_refreshes(), 1) << "the old operators no longer fit: refreshed, not rebuilt";
  EXPECT_EQ(solver.factorizations(), 0);
  EXPECT_GT(solver.cg_iterations() - fresh, 2 * fresh) << "the old hierarchy used up its budget first";
  EXPECT_LE(relative_residual(h1, x, b), 1e-10) << "relative to b, after the warm restart";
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
