// WeightedTriangulation against the closed forms (5.1)-(5.6), Prop. 5.2.3,
// Σ V_i = area, ∇_w V = Δ/2, and the Complex concept.
#include <gtest/gtest.h>

#include "pdm/io/mesh_io.hpp"
#include "pdm/surface/dec.hpp"
#include "pdm/surface/weighted_triangulation.hpp"
#include "surface_fixtures.hpp"

using namespace pdm_test;
using WT = pdm::WeightedTriangulation<>;

namespace {

struct Case {
  const char* name;
  pdm::SurfaceMesh<> mesh;
  std::vector<double> w;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  auto grid = grid_mesh(7, 6, 0.25, 3);
  auto sphere = icosphere(2, 0.1, 5);
  const double lg = min_edge_length(grid), ls = min_edge_length(sphere);
  // weights far outside (6.2) too: the closed forms hold for any weights
  out.push_back({"grid", grid, random_weights(grid.num_vertices(), 0.8 * lg * lg, 11)});
  out.push_back({"grid-wild", grid, random_weights(grid.num_vertices(), 5 * lg * lg, 12)});
  out.push_back({"sphere", sphere, random_weights(sphere.num_vertices(), 0.8 * ls * ls, 13)});
  out.push_back({"sphere-wild", sphere, random_weights(sphere.num_vertices(), 4 * ls * ls, 14)});
  return out;
}

}  // namespace

TEST(WeightedTriangulation, ModelsComplexButNotEmbeddedComplex) {
  static_assert(pdm::Complex<WT>);
  static_assert(pdm::MutableComplex<WT>);
  static_assert(!pdm::EmbeddedComplex<WT>);
  static_assert(!pdm::MovableComplex<WT>);
}

TEST(WeightedTriangulation, HeightsMatchClosedForm53) {
  for (const auto& c : cases()) {
    WT wt(c.mesh, c.w);
    const auto& m = wt.mesh();
    double scale = 0;
    for (Index h = 0; h < m.num_halfedges(); ++h) scale = std::max(scale, std::abs(wt.height(h)));
    for (Index h = 0; h < m.num_halfedges(); ++h) {
      const Index i = m.tail(h), j = m.head(h), k = m.opposite_vertex(h);
      const double ref = closed_height(m.position(i), m.position(j), m.position(k), c.w[i], c.w[j], c.w[k]);
      ASSERT_NEAR(wt.height(h), ref, 1e-11 * scale) << c.name << " halfedge " << h;
    }
  }
}

TEST(WeightedTriangulation, DualLengthsAndAreasMatchClosedForms54And55) {
  for (const auto& c : cases()) {
    WT wt(c.mesh, c.w);
    const auto& m = wt.mesh();
    std::vector<double> A(m.num_edges(), 0.0), V(m.num_vertices(), 0.0);
    for (Index h = 0; h < m.num_halfedges(); ++h) {
      const Index i = m.tail(h), j = m.head(h), k = m.opposite_vertex(h);
      A[m.halfedge_edge(h)] += closed_height(m.position(i), m.position(j), m.position(k), c.w[i], c.w[j], c.w[k]);
    }
    double amax = 0;
    for (double a : A) amax = std::max(amax, std::abs(a));
    for (Index e = 0; e < m.num_edges(); ++e) {
      ASSERT_NEAR(wt.dual_length(e), A[e], 1e-11 * amax) << c.name << " edge " << e;
      const auto [i, j] = m.edge(e);
      const double l = (m.position(j) - m.position(i)).norm();
      V[i] += 0.5 * closed_d(l, c.w[i], c.w[j]) * A[e];  // (5.5)
      V[j] += 0.5 * closed_d(l, c.w[j], c.w[i]) * A[e];
      EXPECT_NEAR(wt.signed_distance(e, i), closed_d(l, c.w[i], c.w[j]), 1e-14);
      EXPECT_NEAR(wt.signed_distance(e, i) + wt.signed_distance(e, j), l, 1e-14);
      // Facet = edge: (i, j, A_ij, l_ij)
      const auto& fc = wt.facets()[e];
      EXPECT_EQ(fc.i, i);
      EXPECT_EQ(fc.j, j);
      EXPECT_EQ(fc.area, wt.dual_length(e));
      EXPECT_NEAR(fc.length, l, 1e-15);
    }
    double vmax = 0;
    for (double v : V) vmax = std::max(vmax, std::abs(v));
    for (Index i = 0; i < m.num_vertices(); ++i) ASSERT_NEAR(wt.volume(i), V[i], 1e-11 * vmax) << c.name << " vertex " << i;
  }
}

TEST(WeightedTriangulation, DualVerticesMatchClosedForms51And56) {
  for (const auto& c : cases()) {
    WT wt(c.mesh, c.w);
    const auto& m = wt.mesh();
    for (Index f = 0; f < m.num_faces(); ++f) {
      const auto [i, j, k] = m.face(f);
      const V3 ref = closed_dual_vertex(m.position(i), m.position(j), m.position(k), c.w[i], c.w[j], c.w[k]);
      const V3 ref51 = closed_dual_vertex_gradient(m.position(i), m.position(j), m.position(k), c.w[i], c.w[j], c.w[k]);
      const double s = 1 + ref.norm();
      ASSERT_LT((wt.dual_vertex(f) - ref).norm(), 1e-11 * s) << c.name << " face " << f;
      ASSERT_LT((ref51 - ref).norm(), 1e-11 * s) << c.name << " face " << f;
      EXPECT_NEAR(wt.dual_vertex_barycentric(f).sum(), 1.0, 1e-12);
    }
  }
}

// Prop. 5.2.3: both dual vertices of *ij project onto edge ij at the same
// point c_ij, (c_ijk - p_i)·e_ij = ½ (l² + w_i - w_j).
TEST(WeightedTriangulation, DualEdgesAreOrthogonalToPrimalEdges) {
  for (const auto& c : cases()) {
    WT wt(c.mesh, c.w);
    const auto& m = wt.mesh();
    for (Index h = 0; h < m.num_halfedges(); ++h) {
      const Index i = m.tail(h), j = m.head(h), f = m.face_of(h);
      const V3 e = m.position(j) - m.position(i);
      const double l2 = e.squaredNorm();
      const double scale = l2 + std::abs(c.w[i]) + std::abs(c.w[j]) + wt.dual_vertex(f).squaredNorm();
      ASSERT_NEAR((wt.dual_vertex(f) - m.position(i)).dot(e), 0.5 * (l2 + c.w[i] - c.w[j]), 1e-11 * scale)
          << c.name << " halfedge " << h;
    }
    for (Index e = 0; e < m.num_edges(); ++e) {
      const auto [i, j] = m.edge(e);
      const V3 dir = (m.position(j) - m.position(i)).normalized();
      const V3 foot = wt.edge_foot(e);
      // c_ij = p_i + (l² + w_i - w_j)/(2 l²) e_ij
      const V3 ref = m.position(i) + (m.length(e) * m.length(e) + c.w[i] - c.w[j]) /
                                         (2 * m.length(e) * m.length(e)) * (m.position(j) - m.position(i));
      ASSERT_LT((foot - ref).norm(), 1e-12 * (1 + ref.norm()));
      // the facet centroid (dual edge midpoint) projects onto c_ij too
      const V3 b = wt.facets()[e].centroid;
      ASSERT_NEAR((b - foot).dot(dir), 0.0, 1e-10 * (1 + (b - foot).norm())) << c.name << " edge " << e;
    }
  }
}

// On a planar mesh the dual edge is the straight segment c_ijk c_imj: its
// signed length is A_ij and its midpoint is Facet::centroid.
TEST(WeightedTriangulation, PlanarDualEdgeIsTheSegmentBetweenDualVertices) {
  auto grid = grid_mesh(6, 6, 0.25, 21);
  const double l = min_edge_length(grid);
  WT wt(grid, random_weights(grid.num_vertices(), 2 * l * l, 22));
  const auto& m = wt.mesh();
  for (Index e = 0; e < m.num_edges(); ++e) {
    const auto& he = m.edge_halfedges(e);
    if (he[1] < 0) continue;
    const V3 c0 = wt.dual_vertex(m.face_of(he[0])), c1 = wt.dual_vertex(m.face_of(he[1]));
    // oriented: positive from the side of he[1]'s face towards he[0]'s face... |A| = |c0 - c1|
    EXPECT_NEAR(std::abs(wt.dual_length(e)), (c0 - c1).norm(), 1e-12);
    EXPECT_LT((wt.facets()[e].centroid - (c0 + c1) / 2).norm(), 1e-12) << "edge " << e;
  }
}

TEST(WeightedTriangulation, DualAreasSumToTotalArea) {
  // closed (sphere) and with boundary (grid), small and wild weights
  for (const auto& c : cases()) {
    WT wt(c.mesh, c.w);
    double sum = 0, area = 0;
    for (Index i = 0; i < wt.size(); ++i) sum += wt.volume(i);
    for (Index f = 0; f < wt.mesh().num_faces(); ++f) {
      const auto [a, b, d] = wt.mesh().face(f);
      area += 0.5 * (wt.mesh().position(b) - wt.mesh().position(a)).cross(wt.mesh().position(d) - wt.mesh().position(a)).norm();
    }
    EXPECT_NEAR(sum, area, 1e-12 * area) << c.name;
    EXPECT_NEAR(wt.total_area(), area, 1e-12 * area) << c.name;
  }
}

TEST(WeightedTriangulation, DualAreasSumToTotalAreaOnCgalMeshes) {
  for (const char* name : {"elephant.off", "eight.off", "knot.off", "mesh_with_border.off", "head.off", "pig.off"}) {
    const pdm::SurfaceMesh<> mesh = pdm::read_surface_mesh(cgal_mesh(name));
    const double l = min_edge_length(mesh);
    WT wt(mesh, random_weights(mesh.num_vertices(), 3 * l * l, 31));
    double sum = 0, area = 0;
    for (Index i = 0; i < wt.size(); ++i) sum += wt.volume(i);
    for (Index f = 0; f < mesh.num_faces(); ++f) {
      const auto [a, b, d] = mesh.face(f);
      area += 0.5 * (mesh.position(b) - mesh.position(a)).cross(mesh.position(d) - mesh.position(a)).norm();
    }
    EXPECT_NEAR(sum, area, 1e-11 * area) << name;
  }
}

// ∂V_i/∂w_j = Δ_ij / 2 (Theorem 6.4.4 / 2.21). V is quadratic in w, so
// central differences are exact up to rounding.
TEST(WeightedTriangulation, GradientOfVolumesIsHalfTheLaplacian) {
  for (const auto& c : cases()) {
    WT wt(c.mesh, c.w);
    const Eigen::MatrixXd L = Eigen::MatrixXd(pdm::dec::laplacian(wt));
    const Index n = wt.size();
    std::vector<double> w = c.w;
    const double l = min_edge_length(c.mesh), eps = 1e-3 * l * l;
    double worst = 0, scale = L.cwiseAbs().maxCoeff();
    for (Index j = 0; j < n; j += 3) {
      w[j] = c.w[j] + eps;
      wt.set_weights(w);
      wt.update();
      std::vector<double> vp(wt.volumes().begin(), wt.volumes().end());
      w[j] = c.w[j] - eps;
      wt.set_weights(w);
      wt.update();
      for (Index i = 0; i < n; ++i) worst = std::max(worst, std::abs((vp[i] - wt.volume(i)) / (2 * eps) - L(i, j) / 2));
      w[j] = c.w[j];
    }
    EXPECT_LT(worst, 1e-7 * scale) << c.name;
  }
}

TEST(WeightedTriangulation, ConstantWeightsGiveTheCircumcentricDual) {
  auto sphere = icosphere(2, 0.15, 41);
  WT w0(sphere), w5(sphere, std::vector<double>(sphere.num_vertices(), 5.0));
  for (Index i = 0; i < w0.size(); ++i) EXPECT_NEAR(w0.volume(i), w5.volume(i), 1e-13);
  for (Index f = 0; f < sphere.num_faces(); ++f) {
    // circumcenter: equidistant from the three corners, in the face plane
    const auto [a, b, c] = sphere.face(f);
    const V3 x = w0.dual_vertex(f);
    const double ra = (x - sphere.position(a)).norm();
    EXPECT_NEAR((x - sphere.position(b)).norm(), ra, 1e-12);
    EXPECT_NEAR((x - sphere.position(c)).norm(), ra, 1e-12);
    EXPECT_LT((w5.dual_vertex(f) - x).norm(), 1e-12);
  }
}

TEST(WeightedTriangulation, RejectsBadWeights) {
  WT wt(grid_mesh(2, 2));
  std::vector<double> w(wt.size(), 0.0);
  w[4] = std::nan("");
  EXPECT_THROW(wt.set_weights(w), pdm::invalid_input);
  try {
    wt.set_weights(w);
  } catch (const pdm::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 4"), std::string::npos) << e.what();
  }
  w.pop_back();
  EXPECT_THROW(wt.set_weights(w), pdm::invalid_input);
}

TEST(WeightedTriangulation, DualMetricValidity62) {
  auto grid = grid_mesh(3, 3);
  std::vector<double> w(grid.num_vertices(), 0.0);
  WT wt(grid, w);
  EXPECT_TRUE(wt.is_valid_dual_metric());
  // edge (0, 1) has length 1/3: |w_0 - w_1| <= 1/9 is valid, more is not
  w[0] = 1.0 / 9 - 1e-9;
  wt.set_weights(w);
  EXPECT_TRUE(wt.is_valid_dual_metric());
  w[0] = 1.0 / 9 + 1e-9;
  wt.set_weights(w);
  const auto bad = wt.invalid_dual_metric_edges();
  ASSERT_FALSE(bad.empty());
  for (Index e : bad) {
    const auto [i, j] = wt.mesh().edge(e);
    EXPECT_TRUE(i == 0 || j == 0);
    EXPECT_GT(std::abs(w[i] - w[j]), wt.edge_length(e) * wt.edge_length(e));
  }
  // equivalently d_ij < 0 for some orientation (6.2)
  for (Index e : bad) EXPECT_LT(std::min(wt.signed_distance(e, wt.mesh().edge(e)[0]), wt.signed_distance(e, wt.mesh().edge(e)[1])), 0);
}
