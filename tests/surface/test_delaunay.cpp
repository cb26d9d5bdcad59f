// Weighted Delaunay by flips: planar (exact, hidden vertices) against CGAL's
// Regular_triangulation_2, and intrinsic flips on surfaces.
#include <gtest/gtest.h>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <set>

#include "pdm/io/mesh_io.hpp"
#include "pdm/power/regular_triangulation.hpp"
#include "pdm/surface/dec.hpp"
#include "pdm/surface/delaunay.hpp"
#include "surface_fixtures.hpp"

using namespace pdm_test;
using WT = pdm::WeightedTriangulation<>;
using Triple = std::array<Index, 3>;

namespace {

/// Points in the unit disk: `hull` on the circle (convex position, never
/// hidden), `inner` uniformly inside radius 0.9.
pdm::PointList<3> disk_points(int hull, int inner, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  pdm::PointList<3> p;
  for (int k = 0; k < hull; ++k) {
    const double t = 2 * M_PI * (k + 0.3 * u(rng)) / hull;
    p.emplace_back(std::cos(t), std::sin(t), 0);
  }
  for (int k = 0; k < inner; ++k) {
    const double r = 0.9 * std::sqrt(u(rng)), t = 2 * M_PI * u(rng);
    p.emplace_back(r * std::cos(t), r * std::sin(t), 0);
  }
  return p;
}

/// The Delaunay triangulation of the points (CGAL), as a face list.
std::vector<Triple> delaunay_faces(const pdm::PointList<3>& p) {
  using K = CGAL::Epick;
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<Index, K>;
  using DT = CGAL::Delaunay_triangulation_2<K, CGAL::Triangulation_data_structure_2<Vb>>;
  std::vector<std::pair<K::Point_2, Index>> pts;
  for (std::size_t i = 0; i < p.size(); ++i) pts.push_back({K::Point_2(p[i][0], p[i][1]), Index(i)});
  DT dt(pts.begin(), pts.end());
  std::vector<Triple> f;
  for (auto fh : dt.finite_face_handles()) f.push_back({fh->vertex(0)->info(), fh->vertex(1)->info(), fh->vertex(2)->info()});
  return f;
}

/// Random flips of convex quadrilaterals: a valid but far from Delaunay triangulation.
void scramble(pdm::SurfaceMesh<>& m, int flips, unsigned seed) {
  std::mt19937 rng(seed);
  const auto orient = CGAL::Epick().orientation_2_object();
  auto pt = [&](Index v) { return CGAL::Epick::Point_2(m.position(v)[0], m.position(v)[1]); };
  for (int k = 0; k < flips; ++k) {
    const Index e = Index(rng() % m.num_edges());
    const auto he = m.edge_halfedges(e);
    if (he[1] < 0) continue;
    const Index a = m.tail(he[0]), b = m.head(he[0]), c = m.opposite_vertex(he[0]), d = m.opposite_vertex(he[1]);
    if (orient(pt(c), pt(a), pt(d)) == CGAL::LEFT_TURN && orient(pt(d), pt(b), pt(c)) == CGAL::LEFT_TURN)
      m.flip(e, (m.position(c) - m.position(d)).norm());
  }
}

std::set<Triple> canonical(std::span<const Triple> faces) {
  std::set<Triple> s;
  for (Triple t : faces) {
    std::sort(t.begin(), t.end());
    s.insert(t);
  }
  return s;
}

double polygon_area_of_hull(const pdm::SurfaceMesh<>& m) {
  double a = 0;
  for (Index f = 0; f < m.num_faces(); ++f) {
    const auto [i, j, k] = m.face(f);
    const V3 n = (m.position(j) - m.position(i)).cross(m.position(k) - m.position(i));
    a += 0.5 * n[2];
  }
  return a;
}

}  // namespace

TEST(Delaunay, PlanarFlipsMatchCgalRegularTriangulation) {
  for (unsigned seed : {1u, 2u, 3u}) {
    for (double scale : {0.0, 0.01, 0.04}) {
      auto p = disk_points(16, 200, seed);
      pdm::SurfaceMesh<> mesh(p, delaunay_faces(p));
      scramble(mesh, 4000, seed + 10);
      const auto w = random_weights(mesh.num_vertices(), scale, seed + 20);
      WT wt(mesh, w);
      int negative_before = 0;
      for (Index e = 0; e < mesh.num_edges(); ++e) negative_before += wt.dual_length(e) < 0;
      EXPECT_GT(negative_before, 50) << "the scrambled mesh should be far from Delaunay";
      const auto report = pdm::make_weighted_delaunay(wt);
      EXPECT_TRUE(report.is_weighted_delaunay());
      // CGAL's regular triangulation of the same weighted points
      pdm::RegularTriangulation<2> rt;
      pdm::PointList<2> p2;
      for (const auto& x : p) p2.emplace_back(x[0], x[1]);
      rt.insert(std::span<const pdm::Vec<2>>(p2), std::span<const double>(w), 0, false);
      pdm::TriangulationCells<2> cells;
      rt.extract(cells, Index(p.size()));
      EXPECT_EQ(canonical(wt.mesh().faces()), canonical(cells.cells)) << "seed " << seed << " scale " << scale;
      std::set<Index> hidden_cgal, hidden_ours(report.hidden_vertices.begin(), report.hidden_vertices.end());
      for (Index v = 0; v < Index(p.size()); ++v) {
        if (!cells.present[v]) hidden_cgal.insert(v);
        EXPECT_EQ(wt.is_hidden(v), !cells.present[v]) << v;
      }
      EXPECT_EQ(hidden_ours, hidden_cgal);
      if (scale > 0.03) {
        EXPECT_FALSE(hidden_cgal.empty()) << "the test should exercise hidden vertices";
      }
      // a weighted Delaunay triangulation: every dual length non-negative
      double sum = 0;
      // (boundary edges cannot flip: their single half may be negative)
      for (Index e = 0; e < wt.mesh().num_edges(); ++e)
        if (!wt.mesh().is_boundary_edge(e)) {
          EXPECT_GE(wt.dual_length(e), -1e-12) << e;
        }
      for (Index v = 0; v < wt.size(); ++v) sum += wt.volume(v);
      EXPECT_NEAR(sum, polygon_area_of_hull(wt.mesh()), 1e-12);
    }
  }
}

TEST(Delaunay, HiddenVertexIsRemovedAndReported) {
  // a square with a centre vertex of very low weight
  pdm::SurfaceMesh<> mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.45, 0}},
                          {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}});
  WT wt(mesh, std::vector<double>{0, 0, 0, 0, -1});
  const auto report = pdm::make_weighted_delaunay(wt);
  ASSERT_EQ(report.hidden_vertices, std::vector<Index>{4});
  EXPECT_TRUE(wt.is_hidden(4));
  EXPECT_EQ(wt.volume(4), 0.0);
  EXPECT_EQ(wt.mesh().num_faces(), 2);
  EXPECT_EQ(wt.mesh().num_edges(), 5);
  double sum = 0;
  for (Index v = 0; v < 5; ++v) sum += wt.volume(v);
  EXPECT_NEAR(sum, 1.0, 1e-15);
  const Eigen::MatrixXd d0 = Eigen::MatrixXd(pdm::dec::d0(wt));
  EXPECT_EQ(d0.col(4).cwiseAbs().sum(), 0.0);
  const Eigen::MatrixXd S = Eigen::MatrixXd(pdm::dec::strong_laplacian(wt));
  EXPECT_EQ(S.row(4).cwiseAbs().sum(), 0.0);
  int interior = 0;
  for (Index e = 0; e < 5; ++e)
    if (!wt.mesh().is_boundary_edge(e)) {
      ++interior;
      EXPECT_GE(wt.dual_length(e), -1e-15);
    }
  EXPECT_EQ(interior, 1);
}

TEST(Delaunay, IntrinsicFlipsOnAPlanarMeshAreEuclideanFlips) {
  auto p = disk_points(12, 120, 5);
  pdm::SurfaceMesh<> mesh(p, delaunay_faces(p));
  scramble(mesh, 2000, 6);
  WT wt(mesh);
  const auto report = pdm::make_weighted_delaunay_intrinsic(wt);
  EXPECT_GT(report.flips, 100);
  EXPECT_TRUE(report.is_weighted_delaunay());
  EXPECT_EQ(canonical(wt.mesh().faces()), canonical(delaunay_faces(p)));
  for (Index e = 0; e < wt.mesh().num_edges(); ++e) {
    const auto [i, j] = wt.mesh().edge(e);
    EXPECT_NEAR(wt.edge_length(e), (p[j] - p[i]).norm(), 1e-12) << e;
  }
}

// Intrinsic Delaunay (zero weights) always exists on a surface: every interior
// dual length becomes non-negative, the metric (lengths of unflipped edges,
// total area) is unchanged and, on a closed mesh, Δ is an M-matrix.
TEST(Delaunay, IntrinsicFlipsOnCgalSurfaces) {
  for (const char* name : {"elephant.off", "head.off", "pig.off"}) {
    const auto mesh = pdm::read_surface_mesh(cgal_mesh(name));
    WT wt(mesh);
    const double area = wt.total_area();
    int negative_before = 0;
    for (Index e = 0; e < mesh.num_edges(); ++e) negative_before += wt.dual_length(e) < 0;
    ASSERT_GT(negative_before, 0) << name;
    const auto report = pdm::make_weighted_delaunay(wt);
    EXPECT_TRUE(report.is_weighted_delaunay()) << name;
    EXPECT_GT(report.flips, 0);
    EXPECT_FALSE(wt.mesh().is_embedded());
    EXPECT_NEAR(wt.total_area(), area, 1e-12 * area) << name;
    double sum = 0;
    for (Index v = 0; v < wt.size(); ++v) sum += wt.volume(v);
    EXPECT_NEAR(sum, area, 1e-11 * area);
    bool closed = true;
    for (Index e = 0; e < wt.mesh().num_edges(); ++e) {
      closed = closed && !wt.mesh().is_boundary_edge(e);
      if (!wt.mesh().is_boundary_edge(e)) {
        EXPECT_GE(wt.dual_length(e), -1e-12 * wt.edge_length(e)) << name << " edge " << e;
      }
      // unflipped edges keep their endpoints and Euclidean length
      if (wt.mesh().edge(e) == mesh.edge(e)) {
        EXPECT_EQ(wt.edge_length(e), mesh.length(e));
      }
    }
    // intrinsic lengths satisfy the triangle inequalities (6.1)
    for (Index f = 0; f < wt.mesh().num_faces(); ++f) EXPECT_GT(wt.face_area(f), 0) << f;
    if (!closed) continue;  // boundary edges keep their (possibly negative) half dual length
    const Eigen::SparseMatrix<double> L = pdm::dec::laplacian(wt);
    for (int k = 0; k < L.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(L, k); it; ++it)
        if (it.row() != it.col()) {
          EXPECT_LE(it.value(), 1e-12) << name;
        }
  }
}

TEST(Delaunay, IntrinsicFlipsWithWeights) {
  const auto mesh = icosphere(3, 0.2, 7);
  const double l = min_edge_length(mesh);
  WT wt(mesh, random_weights(mesh.num_vertices(), 0.5 * l * l, 8));
  const auto report = pdm::make_weighted_delaunay(wt);
  EXPECT_GT(report.flips, 0);
  for (Index e = 0; e < wt.mesh().num_edges(); ++e) {
    const bool reported = std::find(report.unflippable_edges.begin(), report.unflippable_edges.end(), e) !=
                          report.unflippable_edges.end();
    if (!reported) {
      EXPECT_GE(wt.dual_length(e), -1e-12 * wt.edge_length(e)) << e;  // closed mesh: all edges interior
    } else {
      EXPECT_LT(wt.dual_length(e), 0) << e;
    }
  }
  double sum = 0;
  for (Index v = 0; v < wt.size(); ++v) sum += wt.volume(v);
  EXPECT_NEAR(sum, wt.total_area(), 1e-12 * sum);
}
