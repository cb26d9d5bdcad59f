// `pdm dec MESH [--weights FILE] [--delaunay] --out DIR`, run as a separate
// process: its MatrixMarket files and duals.txt match the library's values
// for the same input, and bad input exits 1 naming the element.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <unsupported/Eigen/SparseExtra>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "pdm/io/mesh_io.hpp"
#include "pdm/surface/dec.hpp"
#include "pdm/surface/delaunay.hpp"
#include "support/tool_run.hpp"

namespace {

namespace fs = std::filesystem;
using pdm::Index;
using V3 = pdm::Vec<3>;

using pdm_test::slurp;
using DecTool = pdm_test::ToolTest;

/// A jittered planar grid (valid embedding) and a noisy sphere-like surface.
pdm::SurfaceMesh<> grid(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  pdm::PointList<3> p;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      V3 x(double(i) / n, double(j) / n, 0);
      if (i > 0 && i < n && j > 0 && j < n) x += V3(u(rng), u(rng), 0) / n;
      p.push_back(x);
    }
  std::vector<std::array<Index, 3>> f;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Index a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      f.push_back({a, b, c});
      f.push_back({a, c, d});
    }
  return pdm::SurfaceMesh<>(std::move(p), std::move(f));
}

Eigen::SparseMatrix<double> load(const fs::path& p) {
  Eigen::SparseMatrix<double> m;
  EXPECT_TRUE(Eigen::loadMarket(m, p.string())) << p;
  return m;
}

void expect_same(const Eigen::SparseMatrix<double>& a, const Eigen::SparseMatrix<double>& b, const char* what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  const Eigen::MatrixXd d = Eigen::MatrixXd(a) - Eigen::MatrixXd(b);
  const double scale = std::max(1.0, Eigen::MatrixXd(b).cwiseAbs().maxCoeff());
  EXPECT_LE(d.cwiseAbs().maxCoeff(), 1e-15 * scale) << what;
}

void check_outputs(const fs::path& out, const pdm::WeightedTriangulation<>& wt) {
  expect_same(load(out / "d0.mtx"), pdm::dec::d0(wt), "d0");
  expect_same(load(out / "d1.mtx"), pdm::dec::d1(wt), "d1");
  expect_same(load(out / "star0.mtx"), pdm::dec::star0(wt), "star0");
  expect_same(load(out / "star1.mtx"), pdm::dec::star1(wt), "star1");
  expect_same(load(out / "star2.mtx"), pdm::dec::star2(wt), "star2");
  expect_same(load(out / "laplacian.mtx"), pdm::dec::laplacian(wt), "laplacian");
  std::istringstream duals(slurp(out / "duals.txt"));
  for (Index f = 0; f < wt.mesh().num_faces(); ++f) {
    V3 c;
    ASSERT_TRUE(duals >> c[0] >> c[1] >> c[2]) << "duals.txt line " << f + 1;
    EXPECT_EQ(c, wt.dual_vertex(f)) << "face " << f;
  }
  double extra;
  EXPECT_FALSE(duals >> extra) << "duals.txt has more lines than faces";
}

}  // namespace

TEST_F(DecTool, WritesTheLibraryOperatorsInFileOrder) {
  const auto mesh = grid(5, 1);
  pdm::write_surface_mesh((dir / "grid.off").string(), mesh);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.004, 0.004);
  std::vector<double> w(mesh.num_vertices());
  std::ofstream wf(dir / "w.txt");
  wf.precision(17);
  for (auto& x : w) wf << (x = u(rng)) << '\n';
  wf.close();
  const auto r = run("dec grid.off --weights w.txt --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("faces 50"), std::string::npos) << r.out;
  pdm::WeightedTriangulation<> wt(pdm::read_surface_mesh((dir / "grid.off").string()), w);
  check_outputs(dir / "out", wt);
  EXPECT_FALSE(fs::exists(dir / "out" / "faces.txt"));
  // laplacian = d0^T star1 d0, from the files alone
  const auto d0 = load(dir / "out" / "d0.mtx"), s1 = load(dir / "out" / "star1.mtx");
  expect_same(load(dir / "out" / "laplacian.mtx"), Eigen::SparseMatrix<double>(d0.transpose() * s1 * d0), "d0^T star1 d0");
}

TEST_F(DecTool, ReadsWeightsFromAPlyVertexProperty) {
  const auto mesh = grid(4, 3);
  std::vector<double> w(mesh.num_vertices());
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = 1e-3 * double(i % 5) - 2e-3;
  pdm::write_ply_with_weights((dir / "m.ply").string(), mesh, w);
  const auto r = run("dec m.ply --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  check_outputs(dir / "out", pdm::WeightedTriangulation<>(mesh, w));
  // and as --weights for another mesh file with the same vertices
  pdm::write_surface_mesh((dir / "m.obj").string(), mesh);
  const auto r2 = run("dec m.obj --weights m.ply --out out2");
  ASSERT_EQ(r2.status, 0) << r2.err;
  check_outputs(dir / "out2", pdm::WeightedTriangulation<>(mesh, w));
}

TEST_F(DecTool, DelaunayWritesTheFlippedConnectivity) {
  const auto mesh = grid(6, 4);
  pdm::write_surface_mesh((dir / "g.off").string(), mesh);
  std::vector<double> w(mesh.num_vertices(), 0.0);
  w[3 * 7 + 3] = -0.05;  // an interior vertex low enough to be hidden
  std::ofstream wf(dir / "w.txt");
  wf.precision(17);
  for (double x : w) wf << x << '\n';
  wf.close();
  const auto r = run("dec g.off --weights w.txt --delaunay --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  pdm::WeightedTriangulation<> wt(mesh, w);
  const auto report = pdm::make_weighted_delaunay(wt);
  ASSERT_FALSE(report.hidden_vertices.empty());
  EXPECT_NE(r.out.find("hidden: " + std::to_string(report.hidden_vertices[0])), std::string::npos) << r.out;
  check_outputs(dir / "out", wt);
  std::istringstream faces(slurp(dir / "out" / "faces.txt"));
  for (Index f = 0; f < wt.mesh().num_faces(); ++f) {
    std::array<Index, 3> t;
    ASSERT_TRUE(faces >> t[0] >> t[1] >> t[2]);
    EXPECT_EQ(t, wt.mesh().face(f));
  }
  std::istringstream edges(slurp(dir / "out" / "edges.txt"));
  for (Index e = 0; e < wt.mesh().num_edges(); ++e) {
    Index a, b;
    double l;
    ASSERT_TRUE(edges >> a >> b >> l);
    EXPECT_EQ(a, wt.mesh().edge(e)[0]);
    EXPECT_EQ(b, wt.mesh().edge(e)[1]);
    EXPECT_EQ(l, wt.edge_length(e));
  }
}

TEST_F(DecTool, BadInputExitsOneNamingTheElement) {
  std::ofstream(dir / "fin.off") << "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  auto r = run("dec fin.off --out out");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("edge (0, 1)"), std::string::npos) << r.err;
  const auto mesh = grid(2, 5);
  pdm::write_surface_mesh((dir / "g.off").string(), mesh);
  std::ofstream(dir / "short.txt") << "0\n0\n";
  r = run("dec g.off --weights short.txt --out out");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("2 weights for 9 vertices"), std::string::npos) << r.err;
  std::ofstream(dir / "bad.txt") << "0\n0\nx\n";
  r = run("dec g.off --weights bad.txt --out out");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
  r = run("dec missing.off --out out");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("missing.off"), std::string::npos) << r.err;
  r = run("dec g.off");  // --out is required
  EXPECT_NE(r.status, 0);
}
