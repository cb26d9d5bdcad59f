// DEC on weighted triangulations (thesis 5.4): d1 d0 = 0, the Hodge stars
// (5.8)-(5.12), the weak and strong Laplacians, linear precision, PSD (6.2).
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "pdm/io/mesh_io.hpp"
#include "pdm/operators/operators.hpp"
#include "pdm/surface/dec.hpp"
#include "surface_fixtures.hpp"

using namespace pdm_test;
using WT = pdm::WeightedTriangulation<>;
using Dense = Eigen::MatrixXd;

TEST(Dec, ExteriorDerivativesFormAChainComplex) {
  for (const auto& mesh : {grid_mesh(5, 4, 0.25), icosphere(2), pdm::read_surface_mesh(cgal_mesh("elephant.off")),
                           pdm::read_surface_mesh(cgal_mesh("mesh_with_border.off"))}) {
    WT wt(mesh);
    const Eigen::SparseMatrix<double> D0 = pdm::dec::d0(wt), D1 = pdm::dec::d1(wt);
    ASSERT_EQ(D0.rows(), mesh.num_edges());
    ASSERT_EQ(D0.cols(), mesh.num_vertices());
    ASSERT_EQ(D1.rows(), mesh.num_faces());
    ASSERT_EQ(D1.cols(), mesh.num_edges());
    const Eigen::SparseMatrix<double> P = D1 * D0;
    double worst = 0;
    for (int k = 0; k < P.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(P, k); it; ++it) worst = std::max(worst, std::abs(it.value()));
    EXPECT_EQ(worst, 0.0);
    // d0: row e = -1 at the low end, +1 at the high end
    const Dense d0 = Dense(D0.topRows(std::min<Index>(50, mesh.num_edges())));
    for (Index e = 0; e < d0.rows(); ++e) {
      const auto [i, j] = mesh.edge(e);
      ASSERT_LT(i, j);
      EXPECT_EQ(d0(e, i), -1.0);
      EXPECT_EQ(d0(e, j), 1.0);
      EXPECT_EQ(d0.row(e).cwiseAbs().sum(), 2.0);
    }
    // d1: row f = counter-clockwise boundary of face f
    const Eigen::SparseMatrix<double, Eigen::RowMajor> d1r = D1;
    for (Index f = 0; f < std::min<Index>(50, mesh.num_faces()); ++f) {
      const auto t = mesh.face(f);
      int count = 0;
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(d1r, f); it; ++it, ++count) {
        const auto [lo, hi] = mesh.edge(it.col());
        // +1 iff the face runs lo -> hi
        bool forward = false, found = false;
        for (int k = 0; k < 3; ++k) {
          if (t[k] == lo && t[(k + 1) % 3] == hi) forward = found = true;
          if (t[k] == hi && t[(k + 1) % 3] == lo) found = true;
        }
        ASSERT_TRUE(found);
        EXPECT_EQ(it.value(), forward ? 1.0 : -1.0);
      }
      EXPECT_EQ(count, 3);
    }
  }
}

TEST(Dec, EdgesAreNumberedByFirstAppearance) {
  // faces (0 1 2), (0 2 3): edges 01, 12, 02, 23, 03
  pdm::SurfaceMesh<> m({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
  ASSERT_EQ(m.num_edges(), 5);
  const std::array<std::array<Index, 2>, 5> expected{{{0, 1}, {1, 2}, {0, 2}, {2, 3}, {0, 3}}};
  for (Index e = 0; e < 5; ++e) EXPECT_EQ(m.edge(e), expected[e]) << e;
}

// Constant weights: ⋆1 is the cotan formula (5.11) and ⋆0 the circumcentric
// (signed Voronoi) areas Σ_f (l_ij² cot α_k + l_ik² cot α_j) / 8.
TEST(Dec, ConstantWeightsGiveCotanStarAndCircumcentricAreas) {
  for (const auto& mesh : {grid_mesh(6, 5, 0.25, 2), icosphere(2, 0.2, 3), pdm::read_surface_mesh(cgal_mesh("head.off"))}) {
    for (double c : {0.0, 2.5}) {
      WT wt(mesh, std::vector<double>(mesh.num_vertices(), c));
      std::vector<double> cot(mesh.num_edges(), 0.0), vor(mesh.num_vertices(), 0.0);
      for (Index h = 0; h < mesh.num_halfedges(); ++h) {
        const V3 &pi = mesh.position(mesh.tail(h)), &pj = mesh.position(mesh.head(h)),
                 &pk = mesh.position(mesh.opposite_vertex(h));
        const double ck = cot_at(pi, pk, pj);
        cot[mesh.halfedge_edge(h)] += 0.5 * ck;  // (5.11)
        // Voronoi area: edge ij seen from k contributes l_ij² cot α_k / 8 to both i and j
        vor[mesh.tail(h)] += (pj - pi).squaredNorm() * ck / 8;
        vor[mesh.head(h)] += (pj - pi).squaredNorm() * ck / 8;
      }
      const Eigen::VectorXd s1 = Eigen::VectorXd(pdm::dec::star1(wt).diagonal());
      const Eigen::VectorXd s0 = Eigen::VectorXd(pdm::dec::star0(wt).diagonal());
      for (Index e = 0; e < mesh.num_edges(); ++e) ASSERT_NEAR(s1[e], cot[e], 1e-11 * (1 + std::abs(cot[e]))) << e;
      for (Index i = 0; i < mesh.num_vertices(); ++i) ASSERT_NEAR(s0[i], vor[i], 1e-11 * std::abs(vor[i]) + 1e-16) << i;
    }
  }
}

// (5.12): ⋆_ij = ⋆°_ij + Σ cot(angle)/(2 l²) (weight differences); ⋆1 is affine in w.
TEST(Dec, Star1IsLinearInTheWeights512) {
  for (const auto& mesh : {grid_mesh(6, 5, 0.25, 4), icosphere(2, 0.2, 5)}) {
    const double l = min_edge_length(mesh);
    const auto w = random_weights(mesh.num_vertices(), 3 * l * l, 6);
    WT wt(mesh, w);
    const Eigen::VectorXd s1 = Eigen::VectorXd(pdm::dec::star1(wt).diagonal());
    std::vector<double> ref(mesh.num_edges(), 0.0);
    for (Index h = 0; h < mesh.num_halfedges(); ++h) {
      const Index i = mesh.tail(h), j = mesh.head(h), k = mesh.opposite_vertex(h);
      const V3 &pi = mesh.position(i), &pj = mesh.position(j), &pk = mesh.position(k);
      const double l2 = (pj - pi).squaredNorm();
      // face ijk's half of (5.12): ½cot α_k + cot(at j)(w_i - w_k)/(2l²) + cot(at i)(w_j - w_k)/(2l²)
      ref[mesh.halfedge_edge(h)] += 0.5 * cot_at(pi, pk, pj) + cot_at(pi, pj, pk) / (2 * l2) * (w[i] - w[k]) +
                                    cot_at(pk, pi, pj) / (2 * l2) * (w[j] - w[k]);
    }
    for (Index e = 0; e < mesh.num_edges(); ++e) ASSERT_NEAR(s1[e], ref[e], 1e-10 * (1 + std::abs(ref[e]))) << e;
    // affine: ⋆(a) + ⋆(b) = ⋆(a + b) + ⋆(0)
    const auto b = random_weights(mesh.num_vertices(), 3 * l * l, 8);
    std::vector<double> ab(w.size());
    for (std::size_t v = 0; v < w.size(); ++v) ab[v] = w[v] + b[v];
    WT wb(mesh, b), wab(mesh, ab), w0(mesh);
    const Eigen::VectorXd lhs = s1 + Eigen::VectorXd(pdm::dec::star1(wb).diagonal());
    const Eigen::VectorXd rhs = Eigen::VectorXd(pdm::dec::star1(wab).diagonal()) + Eigen::VectorXd(pdm::dec::star1(w0).diagonal());
    EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff(), 1e-10 * (1 + lhs.cwiseAbs().maxCoeff()));
  }
}

TEST(Dec, Star0AndStar2) {
  const auto mesh = icosphere(1, 0.1, 9);
  WT wt(mesh, random_weights(mesh.num_vertices(), 0.01, 10));
  const Eigen::VectorXd s0 = Eigen::VectorXd(pdm::dec::star0(wt).diagonal());
  const Eigen::VectorXd s2 = Eigen::VectorXd(pdm::dec::star2(wt).diagonal());
  for (Index i = 0; i < wt.size(); ++i) EXPECT_EQ(s0[i], wt.volume(i));
  for (Index f = 0; f < mesh.num_faces(); ++f) {
    const auto [a, b, c] = mesh.face(f);
    const double area = 0.5 * (mesh.position(b) - mesh.position(a)).cross(mesh.position(c) - mesh.position(a)).norm();
    EXPECT_NEAR(s2[f], 1 / area, 1e-12 / area);  // (5.8)
  }
}

// Δ = d0^T ⋆1 d0 (literal product) = the generic Complex Laplacian
// Δ_ij = -A_ij/l_ij from facets() (2.17, 5.9); strong = ⋆0^{-1} Δ.
TEST(Dec, LaplacianIsD0TransposeStar1D0AndTheComplexLaplacian) {
  for (const auto& mesh : {grid_mesh(5, 5, 0.25, 11), icosphere(2, 0.2, 12)}) {
    const double l = min_edge_length(mesh);
    WT wt(mesh, random_weights(mesh.num_vertices(), 4 * l * l, 13));
    const Eigen::SparseMatrix<double> D0 = pdm::dec::d0(wt), S1 = pdm::dec::star1(wt);
    const Dense ref = Dense(Eigen::SparseMatrix<double>(D0.transpose() * S1 * D0));
    const Dense L = Dense(pdm::dec::laplacian(wt));
    EXPECT_LT((L - ref).cwiseAbs().maxCoeff(), 1e-12 * ref.cwiseAbs().maxCoeff());
    EXPECT_LT((L - L.transpose()).cwiseAbs().maxCoeff(), 1e-15 * ref.cwiseAbs().maxCoeff());
    EXPECT_LT(L.rowwise().sum().cwiseAbs().maxCoeff(), 1e-12 * ref.cwiseAbs().maxCoeff());
    // generic: only facets() of the Complex concept
    Dense G = Dense::Zero(wt.size(), wt.size());
    pdm::for_each_facet(wt, [&](const auto& f) {
      const double s = f.area / f.length;
      G(f.i, f.j) -= s, G(f.j, f.i) -= s, G(f.i, f.i) += s, G(f.j, f.j) += s;
    });
    EXPECT_LT((L - G).cwiseAbs().maxCoeff(), 1e-12 * ref.cwiseAbs().maxCoeff());
    const Dense S = Dense(pdm::dec::strong_laplacian(wt));
    for (Index i = 0; i < wt.size(); ++i)
      for (Index j = 0; j < wt.size(); ++j) ASSERT_NEAR(S(i, j), L(i, j) / wt.volume(i), 1e-12 * std::abs(L(i, j) / wt.volume(i)) + 1e-300);
  }
}

// Linear precision: on a flat mesh Δ u = 0 at interior vertices for every
// linear u, whatever the weights (the dual cell is a closed polygon with
// edges orthogonal to the primal edges).
TEST(Dec, LinearPrecisionOnFlatMeshes) {
  const auto mesh = grid_mesh(9, 8, 0.25, 14);
  const double l = min_edge_length(mesh);
  for (double s : {0.0, 0.5, 5.0}) {
    WT wt(mesh, random_weights(mesh.num_vertices(), s * l * l, 15));
    const Eigen::SparseMatrix<double> L = pdm::dec::laplacian(wt);
    Eigen::VectorXd u(wt.size());
    for (Index i = 0; i < wt.size(); ++i) u[i] = 0.7 * mesh.position(i)[0] - 1.3 * mesh.position(i)[1] + 0.2;
    const Eigen::VectorXd Lu = L * u;
    std::vector<char> boundary(wt.size(), 0);
    for (Index e = 0; e < mesh.num_edges(); ++e)
      if (mesh.is_boundary_edge(e)) boundary[mesh.edge(e)[0]] = boundary[mesh.edge(e)[1]] = 1;
    const double scale = Eigen::VectorXd(L.diagonal()).cwiseAbs().maxCoeff();
    int interior = 0;
    for (Index i = 0; i < wt.size(); ++i) {
      if (boundary[i]) continue;
      ++interior;
      ASSERT_NEAR(Lu[i], 0.0, 1e-12 * scale) << "vertex " << i << " weights scale " << s;
    }
    EXPECT_GT(interior, 40);
    // not vacuous: a quadratic is not in the kernel
    for (Index i = 0; i < wt.size(); ++i) u[i] = mesh.position(i).squaredNorm();
    EXPECT_GT((L * u).cwiseAbs().maxCoeff(), 1e-3);
  }
}

// Glickenstein's sufficient condition (6.2): d_ij >= 0 for every oriented
// edge gives a PSD Laplacian with the constants as kernel, even when some
// dual lengths A_ij are negative.
TEST(Dec, LaplacianIsPsdWhenDualMetricIsValid) {
  int which = 0;
  for (const auto& mesh : {icosphere(2, 0.25, 16), grid_mesh(8, 8, 0.25, 17),
                           pdm::read_surface_mesh(cgal_mesh("mesh_with_border.off"))}) {
    ++which;
    const double l = min_edge_length(mesh);
    WT wt(mesh, random_weights(mesh.num_vertices(), 0.5 * l * l, 18));  // |w_i - w_j| <= l_min² <= l_ij²
    ASSERT_TRUE(wt.is_valid_dual_metric());
    int negative = 0;
    for (Index e = 0; e < mesh.num_edges(); ++e) negative += wt.dual_length(e) < 0;
    const Dense L = Dense(pdm::dec::laplacian(wt));
    Eigen::SelfAdjointEigenSolver<Dense> eig(L);
    const auto ev = eig.eigenvalues();
    const double scale = ev.cwiseAbs().maxCoeff();
    EXPECT_GT(ev[0], -1e-12 * scale);
    EXPECT_GT(ev[1], 1e-9 * scale);  // connected: only constants in the kernel
    RecordProperty("negative_dual_lengths", negative);
    if (which <= 2) {
      EXPECT_GT(negative, 0) << "the test should exercise A_ij < 0";
    }
  }
}

// dec::laplacian (filled into the triangulation's cached pattern) is the
// generic laplacian() of operators.hpp (triplets, 2.17) for the Complex
// concept: the same stored entries, the same values up to the order in which
// the diagonal sums (here to the last bits).
TEST(Dec, LaplacianIsTheGenericLaplacian) {
  for (const auto& mesh : {grid_mesh(6, 5, 0.25, 21), icosphere(2, 0.2, 22)}) {
    const double l = min_edge_length(mesh);
    WT wt(mesh, random_weights(mesh.num_vertices(), 4 * l * l, 23));
    const Eigen::SparseMatrix<double> L = pdm::dec::laplacian(wt), G = pdm::laplacian(wt);
    ASSERT_EQ(L.nonZeros(), G.nonZeros());
    const Dense dl = Dense(L), dg = Dense(G);
    double off = 0, diag = 0;
    for (Index i = 0; i < wt.size(); ++i)
      for (Index j = 0; j < wt.size(); ++j) {
        double& worst = i == j ? diag : off;
        worst = std::max(worst, std::abs(dl(i, j) - dg(i, j)));
      }
    EXPECT_EQ(off, 0.0);  // one term each
    EXPECT_LT(diag, 1e-14 * dg.cwiseAbs().maxCoeff());
  }
}
