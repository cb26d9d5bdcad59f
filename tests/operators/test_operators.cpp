// Discrete operators (2.8-2.17): finite differences against the definitions
// D = ∇_q V and Δ = 2∇_w V, and the identities 2.12, 2.16a/b, Prop. 2.4.6, on
// random, degenerate (grid, hidden sites) and periodic inputs.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <tbb/global_control.h>

#include "pdm/density/uniform.hpp"
#include "pdm/operators/operators.hpp"
#include "pdm/power/power_diagram.hpp"
#include "support/solvers_fixtures.hpp"

using pdm::Index;
using Dense = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;

namespace {

template <int D>
VecX volumes(const pdm::PowerDiagram<D>& pd) {
  VecX v(pd.size());
  for (Index i = 0; i < pd.size(); ++i) v[i] = pd.volume(i);
  return v;
}

template <int D>
VecX stacked_sites(const pdm::PowerDiagram<D>& pd) {
  VecX q(pd.size() * D);
  for (Index i = 0; i < pd.size(); ++i) q.segment<D>(i * D) = pd.site(i);
  return q;
}

/// Central differences of the volumes with respect to every site coordinate.
template <int D>
Dense fd_divergence(const pdm::PowerDiagram<D>& base, double h) {
  const Index n = base.size();
  pdm::PointList<D> q(base.sites().begin(), base.sites().end());
  const std::vector<double> w(base.weights().begin(), base.weights().end());
  pdm::PowerDiagram<D> pd(base.domain(), q, w);
  Dense out(n, n * D);
  for (Index j = 0; j < n; ++j)
    for (int k = 0; k < D; ++k) {
      auto qp = q, qm = q;
      qp[j][k] += h;
      qm[j][k] -= h;
      pd.set_sites(qp);
      pd.update();
      const VecX vp = volumes(pd);
      pd.set_sites(qm);
      pd.update();
      const VecX vm = volumes(pd);
      out.col(j * D + k) = (vp - vm) / (2 * h);
    }
  return out;
}

/// Central differences of the volumes with respect to every weight.
template <int D>
Dense fd_weight_jacobian(const pdm::PowerDiagram<D>& base, double h) {
  const Index n = base.size();
  const pdm::PointList<D> q(base.sites().begin(), base.sites().end());
  std::vector<double> w(base.weights().begin(), base.weights().end());
  pdm::PowerDiagram<D> pd(base.domain(), q, w);
  Dense out(n, n);
  for (Index j = 0; j < n; ++j) {
    auto wp = w, wm = w;
    wp[j] += h;
    wm[j] -= h;
    pd.set_weights(wp);
    pd.update();
    const VecX vp = volumes(pd);
    pd.set_weights(wm);
    pd.update();
    const VecX vm = volumes(pd);
    out.col(j) = (vp - vm) / (2 * h);
  }
  return out;
}

template <int D>
void expect_divergence_matches_fd(const pdm::PowerDiagram<D>& pd, double tol) {
  const Dense d = Dense(pdm::divergence(pd));
  const Dense fd = fd_divergence(pd, 1e-6);
  EXPECT_LT((d - fd).cwiseAbs().maxCoeff(), tol * (1 + fd.cwiseAbs().maxCoeff()));
}

template <int D>
void expect_laplacian_matches_fd(const pdm::PowerDiagram<D>& pd, double tol) {
  const Dense l = Dense(pdm::laplacian(pd));
  const Dense fd = fd_weight_jacobian(pd, 1e-7);
  // Δ = 2 ∇_w V (Definition 2.4.5).
  EXPECT_LT((l - 2 * fd).cwiseAbs().maxCoeff(), tol * (1 + l.cwiseAbs().maxCoeff()));
}

/// Prop. 2.4.6: symmetric, PSD, constants in the kernel, Δq = ∫_{V_i ∩ ∂Ω} n
/// (so 0 at interior cells: linear precision).
template <int D>
void expect_laplacian_properties(const pdm::PowerDiagram<D>& pd) {
  const Dense l = Dense(pdm::laplacian(pd));
  const Index n = pd.size();
  EXPECT_LT((l - l.transpose()).cwiseAbs().maxCoeff(), 1e-14 * l.cwiseAbs().maxCoeff());
  EXPECT_LT((l * VecX::Ones(n)).cwiseAbs().maxCoeff(), 1e-12 * l.cwiseAbs().maxCoeff());
  Eigen::SelfAdjointEigenSolver<Dense> eig(l);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-12 * l.cwiseAbs().maxCoeff());
  Dense q(n, D);
  for (Index i = 0; i < n; ++i) q.row(i) = pd.site(i).transpose();
  const Dense lq = l * q;
  for (Index i = 0; i < n; ++i) {
    const pdm::Vec<D> expect = pd.is_hidden(i) ? pdm::Vec<D>::Zero() : pd.boundary_normal_integral(i);
    EXPECT_LT((lq.row(i).transpose() - expect).norm(), 1e-11) << "cell " << i;
    if (!pd.is_hidden(i) && pd.boundary_area(i) == 0) {
      EXPECT_LT(lq.row(i).norm(), 1e-11) << "interior cell " << i;
    }
  }
}

/// (2.12) Σ_i [Dv]_i = 0, and (2.16a/b) with f = 0 on boundary cells.
template <int D>
void expect_divergence_identities(const pdm::PowerDiagram<D>& pd, unsigned seed, bool rotation_invariant = true) {
  const Index n = pd.size();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  VecX v(n * D), f(n);
  for (auto& x : v) x = g(rng);
  for (auto& x : f) x = g(rng);
  const auto d = pdm::divergence(pd);
  const VecX dv = d * v;
  EXPECT_LT(std::abs(dv.sum()), 1e-12 * (1 + dv.cwiseAbs().sum()));  // (2.12)

  // Σ_i V_i [Gf]_i = Σ_j f_j ∫_{V_j ∩ ∂Ω} n, for any f (translation of all sites).
  const VecX gf = pdm::gradient(pd) * f;
  pdm::Vec<D> lhs = pdm::Vec<D>::Zero(), rhs = pdm::Vec<D>::Zero();
  for (Index i = 0; i < n; ++i) {
    lhs += pd.volume(i) * gf.segment<D>(i * D);
    if (!pd.is_hidden(i)) rhs += f[i] * pd.boundary_normal_integral(i);
  }
  EXPECT_LT((lhs - rhs).norm(), 1e-11 * (1 + f.cwiseAbs().sum()));

  // Dirichlet (Prop. 2.4.4): f_i = 0 on cells touching ∂Ω.
  const auto mask = pdm::boundary_mask(pd);
  pdm::OperatorOptions opt;
  opt.dirichlet = mask;
  const VecX gd = pdm::gradient(pd, opt) * f;
  pdm::Vec<D> sum = pdm::Vec<D>::Zero();
  using Torque = Eigen::Matrix<double, (D == 2 ? 1 : 3), 1>;
  Torque torque = Torque::Zero();
  for (Index i = 0; i < n; ++i) {
    const pdm::Vec<D> gi = pd.volume(i) * gd.segment<D>(i * D);
    sum += gi;
    if constexpr (D == 2)
      torque[0] += gi[0] * pd.site(i)[1] - gi[1] * pd.site(i)[0];
    else if constexpr (D == 3)
      torque += gi.cross(pd.site(i));
  }
  const double scale = 1 + f.cwiseAbs().sum();
  EXPECT_LT(sum.norm(), 1e-11 * scale);     // (2.16a)
  if (rotation_invariant) {  // not on a torus
    EXPECT_LT(torque.norm(), 1e-11 * scale);  // (2.16b)
  }
}

template <int D>
void expect_dg_laplacian_properties(const pdm::PowerDiagram<D>& pd) {
  const Dense l = Dense(pdm::dg_laplacian(pd));
  const Dense d = Dense(pdm::divergence(pd));
  Dense expect = Dense::Zero(pd.size(), pd.size());
  VecX inv(pd.size() * D);
  for (Index i = 0; i < pd.size(); ++i)
    inv.segment<D>(i * D).setConstant(pd.is_hidden(i) ? 0.0 : 1.0 / pd.volume(i));
  expect = d * inv.asDiagonal() * d.transpose();
  const double s = l.cwiseAbs().maxCoeff();
  EXPECT_LT((l - expect).cwiseAbs().maxCoeff(), 1e-12 * s);
  EXPECT_LT((l - l.transpose()).cwiseAbs().maxCoeff(), 1e-12 * s);
  EXPECT_LT((l * VecX::Ones(pd.size())).cwiseAbs().maxCoeff(), 1e-11 * s);
  Eigen::SelfAdjointEigenSolver<Dense> eig(l);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-11 * s);
}

}  // namespace

// ------------------------------------------------------------ finite differences
TEST(Divergence, IsTheVolumeGradient2D) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(25, 1), pdm_test::random_weights(25, 0.003, 2));
  expect_divergence_matches_fd(pd, 1e-6);
}
TEST(Divergence, IsTheVolumeGradient3D) {
  pdm::PowerDiagram<3> pd(pdm::Box<3>(), pdm_test::random_sites<3>(18, 3), pdm_test::random_weights(18, 0.01, 4));
  expect_divergence_matches_fd(pd, 1e-6);
}
TEST(Divergence, IsTheVolumeGradientOnATorus) {
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(20, 5, 0, 1, 0.01),
                          pdm_test::random_weights(20, 0.003, 6));
  expect_divergence_matches_fd(pd, 1e-6);
}
TEST(Divergence, IsTheVolumeGradientOnATinyTorus) {  // sites neighbour their own images
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(3, 7, 0, 1, 0.05));
  bool self = false;
  for (const auto& f : pd.facets()) self = self || f.i == f.j;
  EXPECT_TRUE(self);
  expect_divergence_matches_fd(pd, 1e-6);
  expect_laplacian_matches_fd(pd, 1e-6);
}
TEST(Laplacian, IsTwiceTheWeightGradientOfVolumes) {
  pdm::PowerDiagram<2> pd2(pdm::Box<2>(), pdm_test::random_sites<2>(30, 8), pdm_test::random_weights(30, 0.003, 9));
  expect_laplacian_matches_fd(pd2, 1e-6);
  pdm::PowerDiagram<3> pd3(pdm::Box<3>(), pdm_test::random_sites<3>(20, 10));
  expect_laplacian_matches_fd(pd3, 1e-6);
  pdm::PowerDiagram<3> pt(pdm::PeriodicBox<3>(), pdm_test::random_sites<3>(20, 11, 0, 1, 0.01));
  expect_laplacian_matches_fd(pt, 1e-6);
}

// ------------------------------------------------------------------ identities
TEST(Laplacian, Proposition246OnRandomAndDegenerateInputs) {
  expect_laplacian_properties(pdm::PowerDiagram<2>(pdm::Box<2>(), pdm_test::random_sites<2>(60, 12)));
  expect_laplacian_properties(pdm::PowerDiagram<2>(pdm::Box<2>(), pdm_test::grid_sites<2>(7)));  // cocircular
  expect_laplacian_properties(pdm::PowerDiagram<3>(pdm::Box<3>(), pdm_test::grid_sites<3>(4)));  // cospherical
  expect_laplacian_properties(pdm::PowerDiagram<3>(pdm::Box<3>(), pdm_test::random_sites<3>(40, 13)));
  expect_laplacian_properties(pdm::PowerDiagram<4>(pdm::Box<4>(), pdm_test::random_sites<4>(30, 14)));
  // Hidden sites: a few sites with much smaller weights.
  auto w = pdm_test::random_weights(60, 0.001, 15);
  for (int k = 0; k < 60; k += 7) w[k] = -0.2;
  pdm::PowerDiagram<2> hidden(pdm::Box<2>(), pdm_test::random_sites<2>(60, 16), w);
  int count = 0;
  for (Index i = 0; i < hidden.size(); ++i) count += hidden.is_hidden(i);
  EXPECT_GT(count, 0);
  expect_laplacian_properties(hidden);
  const auto l = Dense(pdm::laplacian(hidden));
  for (Index i = 0; i < hidden.size(); ++i)
    if (hidden.is_hidden(i)) {
      EXPECT_EQ(l.row(i).cwiseAbs().sum(), 0.0);
    }
}

// The capacity solver assembles Δ in the diagram's spatial numbering, into a
// reused matrix: the same entries, permuted; a periodic diagram repeats pairs.
TEST(Laplacian, RenumberedAssemblyIsThePermutedLaplacian) {
  for (const pdm::AnyDomain<2>& domain : {pdm::AnyDomain<2>(pdm::Box<2>()), pdm::AnyDomain<2>(pdm::PeriodicBox<2>())}) {
    auto w = pdm_test::random_weights(80, 0.002, 41);
    for (int k = 0; k < 80; k += 9) w[k] = -0.2;  // hidden sites
    const pdm::PowerDiagram<2> pd(domain, pdm_test::random_sites<2>(80, 42, 0, 1, 0.01), w);
    const auto rank = pd.spatial_rank();
    const Dense l = Dense(pdm::laplacian(pd));
    Eigen::SparseMatrix<double> renumbered = pdm::laplacian(pd);  // storage to reuse
    pdm::detail::assemble_laplacian(renumbered, pd.size(), pdm::detail::facet_view(pd), {}, rank);
    const Dense r = Dense(renumbered);
    double diff = 0;
    for (Index i = 0; i < pd.size(); ++i)
      for (Index j = 0; j < pd.size(); ++j) diff = std::max(diff, std::abs(r(rank[i], rank[j]) - l(i, j)));
    EXPECT_LT(diff, 1e-14 * l.cwiseAbs().maxCoeff());
    EXPECT_EQ(renumbered.nonZeros(), pdm::laplacian(pd).nonZeros());
    std::vector<char> mask(80, 0);
    mask[3] = 1;
    EXPECT_THROW(pdm::detail::assemble_laplacian(renumbered, pd.size(), pdm::detail::facet_view(pd), mask, rank),
                 pdm::invalid_input);
  }
}

TEST(Laplacian, PeriodicKernelAndShiftedLinearPrecision) {
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(pdm::Vec<2>(0, 0), pdm::Vec<2>(2, 1)),
                          pdm_test::random_sites<2>(50, 17, 0, 1, 0.01), pdm_test::random_weights(50, 0.002, 18));
  const Dense l = Dense(pdm::laplacian(pd));
  const Index n = pd.size();
  EXPECT_LT((l * VecX::Ones(n)).cwiseAbs().maxCoeff(), 1e-12);
  // Linear functions of the covering space: Σ_j A_ij/l_ij (q_i - q_j - shift_ij) = 0
  // (each cell closes), i.e. Δq equals the shift terms.
  Dense q(n, 2), shifts = Dense::Zero(n, 2);
  for (Index i = 0; i < n; ++i) q.row(i) = pd.site(i).transpose();
  for (const auto& f : pd.facets()) {
    shifts.row(f.i) += f.area / f.length * f.shift.transpose();
    shifts.row(f.j) -= f.area / f.length * f.shift.transpose();
  }
  EXPECT_LT((l * q - shifts).cwiseAbs().maxCoeff(), 1e-11);
  Eigen::SelfAdjointEigenSolver<Dense> eig(l);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-12);
  EXPECT_GT(eig.eigenvalues()[1], 1e-6);  // kernel = constants only
  EXPECT_LT(eig.eigenvalues()[0], 1e-12);
}

TEST(Divergence, Identities212And216) {
  expect_divergence_identities(pdm::PowerDiagram<2>(pdm::Box<2>(), pdm_test::random_sites<2>(80, 19)), 1);
  expect_divergence_identities(pdm::PowerDiagram<2>(pdm::Box<2>(), pdm_test::grid_sites<2>(8)), 2);
  {
    auto q = pdm_test::random_sites<2>(60, 20);
    for (auto& p : q) p = pdm::Vec<2>(-1 + 4 * p[0], 2 + 2 * p[1]);
    expect_divergence_identities(pdm::PowerDiagram<2>(pdm::Box<2>(pdm::Vec<2>(-1, 2), pdm::Vec<2>(3, 4)), q), 3);
  }
  expect_divergence_identities(pdm::PowerDiagram<3>(pdm::Box<3>(), pdm_test::random_sites<3>(50, 21)), 4);
  expect_divergence_identities(pdm::PowerDiagram<3>(pdm::Box<3>(), pdm_test::grid_sites<3>(4)), 5);
  expect_divergence_identities(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(40, 22)), 6, false);
  // Convex polygon domain (a hexagon).
  std::vector<pdm::HalfSpace<2>> h;
  for (int k = 0; k < 6; ++k) {
    const double a = 2 * M_PI * k / 6;
    h.push_back({pdm::Vec<2>(std::cos(a), std::sin(a)), 0.5});
  }
  auto q = pdm_test::random_sites<2>(60, 23, -0.4, 0.4);
  pdm::PointList<2> inside;
  for (const auto& p : q)
    if (p.norm() < 0.42) inside.push_back(p);
  expect_divergence_identities(pdm::PowerDiagram<2>(pdm::ConvexPolytope<2>(h), inside), 7);
}

TEST(Divergence, PeriodicDivergenceOfAnyFieldSumsToZeroAndGradientHasZeroMean) {
  pdm::PowerDiagram<3> pd(pdm::PeriodicBox<3>(), pdm_test::random_sites<3>(30, 24, 0, 1, 0.01));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  VecX f(pd.size());
  for (auto& x : f) x = g(rng);
  const VecX gf = pdm::gradient(pd) * f;
  pdm::Vec<3> sum = pdm::Vec<3>::Zero();
  for (Index i = 0; i < pd.size(); ++i) sum += pd.volume(i) * gf.segment<3>(i * 3);
  EXPECT_LT(sum.norm(), 1e-12 * f.cwiseAbs().sum());
}

TEST(Gradient, IsMinusVolumeWeightedDivergenceTranspose) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(40, 25));
  const Dense g = Dense(pdm::gradient(pd)), d = Dense(pdm::divergence(pd));
  VecX v(pd.size() * 2);
  for (Index i = 0; i < pd.size(); ++i) v.segment<2>(2 * i).setConstant(pd.volume(i));
  EXPECT_LT((v.asDiagonal() * g + d.transpose()).cwiseAbs().maxCoeff(), 1e-14 * d.cwiseAbs().maxCoeff());
  // Gradient of a constant is zero; of a linear function, exact at interior cells
  // only up to the first-order consistency of (2.15): check it is finite and bounded.
  EXPECT_LT((g * VecX::Ones(pd.size())).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(DgLaplacian, IsSymmetricPsdAndEqualsDVinvDt) {
  expect_dg_laplacian_properties(pdm::PowerDiagram<2>(pdm::Box<2>(), pdm_test::random_sites<2>(40, 26)));
  expect_dg_laplacian_properties(pdm::PowerDiagram<3>(pdm::PeriodicBox<3>(), pdm_test::random_sites<3>(25, 27)));
}

TEST(Curl, TwoDimensionalCurlIsDivergenceOfTheRotatedField) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(40, 28), pdm_test::random_weights(40, 0.002, 29));
  const Dense c = Dense(pdm::curl(pd)), d = Dense(pdm::divergence(pd));
  ASSERT_EQ(c.rows(), pd.size());
  ASSERT_EQ(c.cols(), 2 * pd.size());
  // a × v = a_x v_y - a_y v_x = a · (v_y, -v_x)
  Dense r = Dense::Zero(2 * pd.size(), 2 * pd.size());
  for (Index i = 0; i < pd.size(); ++i) {
    r(2 * i, 2 * i + 1) = 1;
    r(2 * i + 1, 2 * i) = -1;
  }
  EXPECT_LT((c - d * r).cwiseAbs().maxCoeff(), 1e-13 * d.cwiseAbs().maxCoeff());
}

TEST(Curl, ThreeDimensionalCurlComponentsAreDivergences) {
  pdm::PowerDiagram<3> pd(pdm::Box<3>(), pdm_test::random_sites<3>(30, 30));
  const auto c = pdm::curl(pd);
  const auto d = pdm::divergence(pd);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g;
  VecX v(3 * pd.size());
  for (auto& x : v) x = g(rng);
  const VecX cv = c * v;
  double total = 0;
  for (int k = 0; k < 3; ++k) {
    // e_k · (a × v) = a · (v × e_k)
    VecX u(3 * pd.size());
    for (Index i = 0; i < pd.size(); ++i) u.segment<3>(3 * i) = v.segment<3>(3 * i).cross(pdm::Vec<3>::Unit(k));
    const VecX du = d * u;
    for (Index i = 0; i < pd.size(); ++i) EXPECT_NEAR(cv[3 * i + k], du[i], 1e-12 * (1 + std::abs(du[i])));
    total += std::abs(du.sum());
  }
  EXPECT_LT(total, 1e-11);  // Σ_i [Cv]_i = 0, as (2.12)
}

TEST(Dirichlet, MaskedLaplacianIsSymmetricDefiniteWithIdentityRows) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(60, 31));
  const auto mask = pdm::boundary_mask(pd);
  int masked = 0;
  for (char m : mask) masked += m;
  EXPECT_GT(masked, 0);
  EXPECT_LT(masked, 60);
  pdm::OperatorOptions opt;
  opt.dirichlet = mask;
  const Dense l = Dense(pdm::laplacian(pd, opt)), full = Dense(pdm::laplacian(pd));
  EXPECT_LT((l - l.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  for (Index i = 0; i < pd.size(); ++i)
    for (Index j = 0; j < pd.size(); ++j) {
      if (mask[i] || mask[j]) {
        EXPECT_EQ(l(i, j), i == j ? 1.0 : 0.0);
      } else {
        EXPECT_EQ(l(i, j), full(i, j));
      }
    }
  Eigen::LLT<Dense> llt(l);
  EXPECT_EQ(llt.info(), Eigen::Success);
  // Columns of masked cells vanish in D and G.
  const Dense g = Dense(pdm::gradient(pd, opt));
  for (Index i = 0; i < pd.size(); ++i)
    if (mask[i]) {
      EXPECT_EQ(g.col(i).cwiseAbs().sum(), 0.0);
    }
  pdm::OperatorOptions bad;
  std::vector<char> short_mask(3, 1);
  bad.dirichlet = short_mask;
  EXPECT_THROW(pdm::laplacian(pd, bad), pdm::invalid_input);
}

TEST(DensityWeighted, UniformMeasuresGiveTheSameOperators) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(40, 32));
  const auto m = pdm::measure(pd, pdm::Uniform{});
  EXPECT_EQ(Dense(pdm::laplacian(pd, m)), Dense(pdm::laplacian(pd)));
  EXPECT_EQ(Dense(pdm::divergence(pd, m)), Dense(pdm::divergence(pd)));
  EXPECT_EQ(Dense(pdm::gradient(pd, m)), Dense(pdm::gradient(pd)));
  EXPECT_EQ(Dense(pdm::curl(pd, m)), Dense(pdm::curl(pd)));
  pdm::DensityMeasures<2> masses_only = pdm::measure(pd, pdm::Uniform{}, pdm::MeasureParts::mass);
  EXPECT_THROW(pdm::laplacian(pd, masses_only), pdm::invalid_input);
}

// laplacian() (triplets, 2.17) and the Newton systems' assembler
// (detail::assemble_laplacian, into reused storage) give the same matrix: the
// same stored entries, off-diagonal values equal (periodic pairs summed in
// facet order by both), the diagonal up to the order of its sum; with a
// Dirichlet mask too. On a tiny complex, the entries by hand.
TEST(Laplacian, TripletsAndTheNewtonAssemblerAgree) {
  for (const pdm::AnyDomain<2>& domain : {pdm::AnyDomain<2>(pdm::Box<2>()), pdm::AnyDomain<2>(pdm::PeriodicBox<2>())}) {
    const pdm::PowerDiagram<2> pd(domain, pdm_test::random_sites<2>(70, 51, 0, 1, 0.01), pdm_test::random_weights(70, 0.002, 52));
    std::vector<char> mask(70, 0);
    for (int k = 0; k < 70; k += 11) mask[k] = 1;
    for (const std::span<const char> m : {std::span<const char>(), std::span<const char>(mask)}) {
      const Eigen::SparseMatrix<double> t = pdm::laplacian(pd, pdm::OperatorOptions{m});
      Eigen::SparseMatrix<double> a;
      pdm::detail::assemble_laplacian(a, pd.size(), pdm::detail::facet_view(pd), m);
      ASSERT_EQ(t.nonZeros(), a.nonZeros());
      const Dense dt = Dense(t), da = Dense(a);
      for (Index i = 0; i < pd.size(); ++i)
        for (Index j = 0; j < pd.size(); ++j) {
          if (i != j) ASSERT_EQ(dt(i, j), da(i, j)) << i << ", " << j;
          else ASSERT_NEAR(dt(i, i), da(i, i), 1e-14 * std::abs(da(i, i)));
        }
    }
  }
  // Two sites: one facet, the bisector x = 1/2 of the unit square (A = 1, l = 1/2).
  const pdm::PowerDiagram<2> two(pdm::Box<2>(), pdm::PointList<2>{pdm::Vec<2>(0.25, 0.5), pdm::Vec<2>(0.75, 0.5)});
  const Dense l = Dense(pdm::laplacian(two));
  EXPECT_NEAR(l(0, 0), 2, 1e-14);
  EXPECT_NEAR(l(1, 1), 2, 1e-14);
  EXPECT_NEAR(l(0, 1), -2, 1e-14);
  EXPECT_NEAR(l(1, 0), -2, 1e-14);
}

// The block-by-block assembly of D against (2.9) read facet by facet into
// triplets (summed by Eigen), with and without a Dirichlet mask, in 2D, 3D
// and on a torus where sites meet their own images; bitwise the same on 1
// and 2 threads.
template <int D>
void expect_divergence_is_the_facet_sum(const pdm::PowerDiagram<D>& pd) {
  const Index n = pd.size();
  std::vector<char> mask(n, 0);
  for (Index i = 0; i < n; i += 7) mask[i] = 1;
  for (const bool masked : {false, true}) {
    std::vector<Eigen::Triplet<double>> t;
    for (const auto& f : pd.facets()) {
      if (f.area == 0) continue;
      const double c = f.area / f.length;
      const pdm::Vec<D> ri = c * (pd.site(f.i) - f.centroid), rj = c * (pd.site(f.j) + f.shift - f.centroid);
      for (int k = 0; k < D; ++k) {
        if (!masked || !mask[f.j]) t.emplace_back(f.i, f.j * D + k, rj[k]), t.emplace_back(f.j, f.j * D + k, -rj[k]);
        if (!masked || !mask[f.i]) t.emplace_back(f.j, f.i * D + k, ri[k]), t.emplace_back(f.i, f.i * D + k, -ri[k]);
      }
    }
    pdm::SparseMatrix<double> reference(n, n * D);
    reference.setFromTriplets(t.begin(), t.end());
    pdm::OperatorOptions o;
    if (masked) o.dirichlet = mask;
    pdm::SparseMatrix<double> one, two;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = pdm::divergence(pd, o);
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = pdm::divergence(pd, o);
    }
    ASSERT_GT(reference.norm(), 0);
    EXPECT_LE(pdm::SparseMatrix<double>(one - reference).norm(), 1e-15 * reference.norm()) << "masked " << masked;
    ASSERT_EQ(one.nonZeros(), two.nonZeros());
    EXPECT_TRUE(std::equal(one.valuePtr(), one.valuePtr() + one.nonZeros(), two.valuePtr()));
    EXPECT_TRUE(std::equal(one.innerIndexPtr(), one.innerIndexPtr() + one.nonZeros(), two.innerIndexPtr()));
  }
}

TEST(Divergence, BlockAssemblyIsTheFacetSumOf29) {
  expect_divergence_is_the_facet_sum(
      pdm::PowerDiagram<2>(pdm::Box<2>(), pdm_test::random_sites<2>(3000, 8), pdm_test::random_weights(3000, 1e-5, 9)));
  expect_divergence_is_the_facet_sum(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(2000, 10)));
  expect_divergence_is_the_facet_sum(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(3, 7, 0, 1, 0.05)));
  expect_divergence_is_the_facet_sum(pdm::PowerDiagram<3>(pdm::Box<3>(), pdm_test::random_sites<3>(1000, 11)));
}
