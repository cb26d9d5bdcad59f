// `pdm metric measure|solve KIND MESH ...`, run as a separate process: the
// measured targets equal the library's, measure then solve is a round trip,
// and bad input exits 1 with one line naming the problem.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "metric/metric_fixtures.hpp"
#include "pdm/io/mesh_io.hpp"
#include "pdm/metric/inversive.hpp"
#include "support/tool_run.hpp"

using namespace pdm_test;
namespace pm = pdm::metric;

namespace {

using MetricTool = ToolTest;

/// Values of a TARGETS / OUT file: by edge (i, j) and by vertex.
struct Values {
  std::map<std::pair<Index, Index>, double> edge;
  std::map<Index, double> vertex;
};
Values parse(const std::string& text) {
  Values v;
  std::istringstream in(text);
  std::string line;
  int section = 0;
  while (std::getline(in, line)) {
    if (line == "# edges") section = 1;
    if (line == "# vertices") section = 2;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    Index i, j;
    double x;
    if (section == 1 && (s >> i >> j >> x)) v.edge[{i, j}] = x;
    if (section == 2 && (s >> i >> x)) v.vertex[i] = x;
  }
  return v;
}

std::string weights_text(const std::vector<double>& w) {
  std::ostringstream s;
  s.precision(17);
  for (double x : w) s << x << '\n';
  return s.str();
}

TEST_F(MetricTool, MeasureWritesTheLibraryTargetsInDecOrder) {
  const auto mesh = torus_mesh(8, 6);
  pdm::write_surface_mesh((dir / "t.off").string(), mesh);
  const auto w = valid_weights(mesh, 0.2, 3);
  write("w.txt", weights_text(w));
  const auto r = run("metric measure stars-angles t.off --weights w.txt -o targets.txt");
  ASSERT_EQ(r.status, 0) << r.err;
  const Values v = parse(slurp(dir / "targets.txt"));
  const auto read = pdm::read_surface_mesh((dir / "t.off").string());  // the file's lengths
  const pdm::WeightedTriangulation<> wt(read, w);
  ASSERT_EQ(Index(v.edge.size()), read.num_edges());
  ASSERT_EQ(Index(v.vertex.size()), read.num_vertices());
  for (Index e = 0; e < read.num_edges(); ++e)
    EXPECT_EQ(v.edge.at({read.edge(e)[0], read.edge(e)[1]}), wt.dual_length(e) / wt.edge_length(e));
  const auto theta = pm::vertex_angle_sums(read);
  for (Index i = 0; i < read.num_vertices(); ++i) EXPECT_EQ(v.vertex.at(i), theta[i]);
}

TEST_F(MetricTool, MeasureThenSolveIsARoundTrip) {
  const auto mesh = grid_mesh(5, 4, 0.25, 2);
  pdm::write_surface_mesh((dir / "g.off").string(), mesh);
  const auto truth = pdm::read_surface_mesh((dir / "g.off").string());
  std::vector<double> w = valid_weights(mesh, 0.2, 5), radii2(mesh.num_vertices());
  for (Index i = 0; i < mesh.num_vertices(); ++i) radii2[i] = std::exp(2 * pm::default_scalings(truth)[i]) * 0.5;
  // the solve starts from a mesh whose lengths are not the answer
  pdm::PointList<3> moved(truth.positions().begin(), truth.positions().end());
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  for (auto& x : moved) x += V3(u(rng), u(rng), 0);
  pdm::write_surface_mesh((dir / "start.off").string(), moved, truth.faces());
  write("w.txt", weights_text(w));
  write("r.txt", weights_text(radii2));
  for (const std::string kind : {"angles-areas", "stars-angles", "inversive"}) {
    const std::string wf = kind == "inversive" ? "r.txt" : "w.txt";
    auto r = run("metric measure " + kind + " g.off --weights " + wf + " -o " + kind + ".txt");
    ASSERT_EQ(r.status, 0) << kind << ": " << r.err;
    r = run("metric solve " + kind + " start.off --targets " + kind + ".txt -o " + kind + "-out.txt");
    ASSERT_EQ(r.status, 0) << kind << ": " << r.err;
    EXPECT_NE(r.err.find("converged"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("iterations"), std::string::npos) << r.err;
    const Values out = parse(slurp(dir / (kind + "-out.txt")));
    std::vector<double> l(truth.num_edges());
    for (Index e = 0; e < truth.num_edges(); ++e) l[e] = out.edge.at({truth.edge(e)[0], truth.edge(e)[1]});
    EXPECT_LT(length_error_after_scale(l, truth.lengths()), 1e-9) << kind;
    EXPECT_EQ(Index(out.vertex.size()), truth.num_vertices()) << kind;
  }
}

TEST_F(MetricTool, BadInputExitsOneNamingTheProblem) {
  const auto mesh = grid_mesh(2, 2, 0.1);
  pdm::write_surface_mesh((dir / "g.off").string(), mesh);
  auto r = run("metric measure angles-areas g.off -o t.txt");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string good = slurp(dir / "t.txt");
  auto expect_error = [&](const std::string& args, const std::string& what) {
    const auto res = run(args);
    EXPECT_EQ(res.status, 1) << args;
    EXPECT_NE(res.err.find(what), std::string::npos) << args << ": " << res.err;
  };
  // malformed targets
  write("a.txt", "1 2 3\n");
  expect_error("metric solve angles-areas g.off --targets a.txt -o o.txt", "line 1");
  write("b.txt", "# edges\n0 1 x\n");
  expect_error("metric solve angles-areas g.off --targets b.txt -o o.txt", "'x' is not a number");
  write("c.txt", "# edges\n0 8 1\n");
  expect_error("metric solve angles-areas g.off --targets c.txt -o o.txt", "(0, 8) is not an edge");
  write("d.txt", good.substr(0, good.find("# vertices")));
  expect_error("metric solve angles-areas g.off --targets d.txt -o o.txt", "no value for vertex 0");
  write("e.txt", good + "0 1\n");
  expect_error("metric solve angles-areas g.off --targets e.txt -o o.txt", "vertex 0 is repeated");
  // targets that admit no metric: Σ φ̄ != π|F|
  {
    Values v = parse(good);
    std::ostringstream s;
    s.precision(17);
    s << "# edges\n";
    for (auto [e, x] : v.edge) s << e.first << ' ' << e.second << ' ' << x * 1.01 << '\n';
    s << "# vertices\n";
    for (auto [i, x] : v.vertex) s << i << ' ' << x << '\n';
    write("f.txt", s.str());
  }
  expect_error("metric solve angles-areas g.off --targets f.txt -o o.txt", "sum to");
  // inversive without positive weights; unknown kind; missing and non-manifold meshes
  expect_error("metric measure inversive g.off -o t2.txt", "must be positive");
  const auto usage = run("metric measure lengths g.off -o t2.txt");  // a usage error: CLI11's exit code
  EXPECT_NE(usage.status, 0);
  EXPECT_NE(usage.err.find("lengths"), std::string::npos) << usage.err;
  expect_error("metric measure angles-areas missing.off -o t2.txt", "missing.off");
  write("nm.off", "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 1 4\n");
  expect_error("metric measure angles-areas nm.off -o t2.txt", "non-manifold");
  expect_error("metric solve angles-areas g.off --targets missing.txt -o o.txt", "missing.txt");
  EXPECT_FALSE(std::filesystem::exists(dir / "o.txt"));
}

TEST_F(MetricTool, UnreachableTargetsExitOneAndWriteNothing) {
  const pdm::PointList<3> p = {{0, 0, 0}, {1, 0, 0}, {0.3, 0.8, 0}};
  pdm::write_surface_mesh((dir / "t.off").string(), pdm::SurfaceMesh<>(p, {{{0, 1, 2}}}));
  // orthogonal circles (η = 0) cannot make an angle of 2 (see test_inversive.cpp)
  write("t.txt", "# edges\n0 1 0\n1 2 0\n0 2 0\n# vertices\n0 2\n1 0.6\n2 0.54159265358979312\n");  // Σ = π
  const auto r = run("metric solve inversive t.off --targets t.txt -o o.txt");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("NOT converged"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.txt"));
}

}  // namespace
