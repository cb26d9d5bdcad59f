// `pdm wellcentered` and `pdm incircle`, run as a user would: the written
// mesh, weights and radii against the library's measures, and every error.
#include <gtest/gtest.h>

#include <fstream>

#include "meshing/meshing_fixtures.hpp"
#include "pdm/io/mesh_io.hpp"
#include "pdm/meshing/quality.hpp"
#include "support/tool_run.hpp"

using namespace pdm_test;
using MeshingTool = ToolTest;
namespace mesh = pdm::meshing;

namespace {

std::vector<double> read_numbers(const std::string& path) {
  std::ifstream in(path);
  std::vector<double> v;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') v.push_back(std::stod(line));
  return v;
}

}  // namespace

TEST_F(MeshingTool, WellCenteredWritesMeshAndWeights) {
  const auto input = grid_mesh(6, 6, 0.35, 4);
  const std::string in = (dir / "grid.off").string();
  pdm::write_surface_mesh(in, input);
  const auto r = run("wellcentered grid.off -o out.ply --weights w.txt");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto out = pdm::read_surface_mesh((dir / "out.ply").string());
  ASSERT_EQ(out.num_vertices(), input.num_vertices());
  ASSERT_EQ(out.num_faces(), input.num_faces());
  const auto w = read_numbers((dir / "w.txt").string());
  ASSERT_EQ(Index(w.size()), input.num_vertices());
  EXPECT_EQ(mesh::share_of_dual_vertices_inside(pdm::WeightedTriangulation<>(out, w)), 1.0);
  EXPECT_NE(r.err.find("after 100%"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("smallest angle"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("distance to the input surface"), std::string::npos) << r.err;
}

TEST_F(MeshingTool, IncircleWritesMeshAndRadii) {
  pdm::write_surface_mesh((dir / "cap.obj").string(), spherical_cap(3));
  const auto r = run("incircle cap.obj --iterations 400 -o out.off --radii r.txt");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto out = pdm::read_surface_mesh((dir / "out.off").string());
  const auto radii = read_numbers((dir / "r.txt").string());
  ASSERT_EQ(Index(radii.size()), out.num_vertices());
  const auto expected = mesh::sphere_radii(out);
  for (Index v = 0; v < out.num_vertices(); ++v) EXPECT_NEAR(radii[v], expected[v], 1e-12 * expected[v]);
  EXPECT_LT(mesh::max_tangency_residual(out), 1e-6);
  EXPECT_NE(r.err.find("tangency residual"), std::string::npos) << r.err;
}

TEST_F(MeshingTool, IterationsBoundTheSolver) {
  pdm::write_surface_mesh((dir / "s.off").string(), icosphere(1, 0.1, 3));
  const auto r = run("wellcentered s.off --iterations 0 -o out.off");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("L-BFGS 0 iterations"), std::string::npos) << r.err;
}

TEST_F(MeshingTool, BadInputExitsOneNamingTheProblem) {
  write("nonmanifold.off", "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");
  write("degenerate.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n");
  write("garbage.off", "OFF\nthis is not a mesh\n");
  pdm::write_surface_mesh((dir / "ok.off").string(), icosphere(0));
  struct Case {
    std::string args, message;
    bool cli_error = false;  // CLI11's own parse errors exit with its codes (not 0)
  };
  const Case cases[] = {
      {"wellcentered nonmanifold.off -o o.off", "non-manifold edge (0, 1)"},
      {"incircle nonmanifold.off -o o.off", "non-manifold edge (0, 1)"},
      {"wellcentered degenerate.off -o o.off", "face 0 (vertices 0, 1, 2) is degenerate"},
      {"incircle degenerate.off -o o.off", "is degenerate"},
      {"wellcentered garbage.off -o o.off", "cannot read 'garbage.off'"},
      {"incircle missing.off -o o.off", "no such file"},
      {"wellcentered ok.off -o o.stl", "unsupported mesh format '.stl'"},
      {"incircle ok.off -o o.txt", "unsupported mesh format '.txt'"},
      {"wellcentered ok.off --iterations -3 -o o.off", "--iterations -3"},
      {"incircle ok.off -o missing_dir/o.off", "cannot write"},
      {"wellcentered ok.off -o o.off --weights missing_dir/w.txt", "cannot write 'missing_dir/w.txt'"},
      {"incircle ok.off", "--out is required", true},
      {"wellcentered ok.off --iterations many -o o.off", "--iterations", true},
  };
  for (const auto& c : cases) {
    const auto r = run(c.args);
    if (c.cli_error)
      EXPECT_NE(r.status, 0) << c.args << "\n" << r.err;
    else
      EXPECT_EQ(r.status, 1) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
}
