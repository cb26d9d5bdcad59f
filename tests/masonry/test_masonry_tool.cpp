// `pdm masonry` and `pdm cmc` as a user runs them: outputs, and one clear
// error line with a non-zero exit for every bad input.
#include <gtest/gtest.h>

#include "pdm/io/mesh_io.hpp"
#include "pdm/masonry/shapes.hpp"
#include "pdm/masonry/stress_model.hpp"
#include "support/tool_run.hpp"

using namespace pdm_test;

namespace {
class MasonryTool : public ToolTest {
 protected:
  std::string shape(const pdm::masonry::Shape& s, const std::string& name) const {
    const std::string p = (dir / name).string();
    pdm::write_surface_mesh(p, s.positions, s.faces);
    return p;
  }
  static int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }
};
}  // namespace

TEST_F(MasonryTool, HemisphereReportAndOutputs) {
  shape(pdm::masonry::hemisphere(5), "h.off");
  const auto r = run("masonry h.off -o out.off --dual dual.svg --stress stress.txt --report report.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string report = slurp(dir / "report.json");
  for (const char* key : {"\"converged\": true", "\"residual_before\"", "\"residual_after\"", "\"hausdorff\"",
                          "\"seconds\"", "\"min_star\""})
    EXPECT_NE(report.find(key), std::string::npos) << key << " in " << report;
  EXPECT_NE(slurp(dir / "dual.svg").find("<svg"), std::string::npos);
  EXPECT_GT(lines(slurp(dir / "stress.txt")), 100);
  EXPECT_EQ(pdm::read_triangle_soup((dir / "out.off").string()).positions.size(), 91u);
}

TEST_F(MasonryTool, CmcWritesASurface) {
  auto s = pdm::masonry::paraboloid_dome(5);
  for (auto& p : s.positions) p[2] = 0;
  shape(s, "plan.off");
  const auto r = run("cmc plan.off --load uniform --curvature 5 -o out.ply");
  ASSERT_EQ(r.status, 0) << r.err;
  double top = 0;
  for (const auto& p : pdm::read_triangle_soup((dir / "out.ply").string()).positions) top = std::max(top, p[2]);
  EXPECT_GT(top, 0);
}

TEST_F(MasonryTool, ErrorsAreOneLineAndNonZero) {
  auto s = pdm::masonry::paraboloid_dome(3);
  shape(s, "dome.off");
  auto folded = s;
  pdm::Index centre = 0;
  for (pdm::Index i = 0; i < pdm::Index(folded.positions.size()); ++i)
    if (folded.positions[i].head<2>().norm() < folded.positions[centre].head<2>().norm()) centre = i;
  folded.positions[centre][0] += 0.6;
  shape(folded, "folded.off");
  // two fans glued at one vertex: non-manifold
  write("bowtie.off", "OFF\n5 2 0\n0 0 0\n1 0 0\n0 1 0\n-1 0 0\n0 -1 0\n3 0 1 2\n3 0 3 4\n");
  write("interior.txt", std::to_string(centre) + "\n");
  write("missing.txt", "100000\n");
  write("nan.off", "OFF\n3 1 0\n0 0 nan\n1 0 0\n0 1 0\n3 0 1 2\n");
  struct Case {
    std::string args, needle;
  };
  for (const Case& c : {Case{"masonry folded.off -o o.off", "folds"}, Case{"masonry dome.off --free interior.txt -o o.off", "not on the boundary"},
                        Case{"masonry dome.off --anchored missing.txt -o o.off", "does not exist"},
                        Case{"masonry bowtie.off -o o.off", "'bowtie.off'"}, Case{"masonry nan.off -o o.off", "nan.off"},
                        Case{"masonry dome.off -o o.txt", "-o"}, Case{"masonry missing.off -o o.off", "missing.off"},
                        Case{"cmc folded.off --load uniform --curvature 2 -o o.off", "folds"},
                        Case{"cmc dome.off --load uniform --curvature -1 -o o.off", "curvature"}}) {
    const auto r = run(c.args);
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_EQ(lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << ": " << r.err;
  }
}

// --tau VALUE|FILE (7.4.4): the report's τ is the prescribed one; a negative
// value, an edge that is not a free boundary edge or a missing edge is one
// error line.
TEST_F(MasonryTool, PrescribedNormalStress) {
  const auto doors = pdm::masonry::dome_with_doors(5);
  shape(doors, "doors.off");
  const pdm::masonry::StressModel m(pdm::masonry::Plan(doors.positions, doors.faces), doors.roles);
  std::string free_list;
  for (std::size_t i = 0; i < doors.roles.size(); ++i)
    if (doors.roles[i] == pdm::masonry::Role::free) free_list += std::to_string(i) + "\n";
  write("free.txt", free_list);
  const auto free_run = run("masonry doors.off --free free.txt -o free.off --report free.json");
  ASSERT_EQ(free_run.status, 0) << free_run.err;
  auto number_after = [](const std::string& text, const std::string& key) {
    const auto at = text.find("\"" + key + "\": ");
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + key.size() + 4));
  };
  const std::string free_report = slurp(dir / "free.json");
  const double tau = std::round(5e5 * (number_after(free_report, "min_tau") + number_after(free_report, "max_tau"))) / 1e6;
  ASSERT_GT(tau, 0);
  const auto r = run("masonry doors.off --free free.txt -o out.off --report report.json --tau " + std::to_string(tau));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string report = slurp(dir / "report.json");
  EXPECT_NEAR(number_after(report, "min_tau"), tau, 1e-6 * tau);
  EXPECT_NEAR(number_after(report, "max_tau"), tau, 1e-6 * tau);
  EXPECT_NE(report.find("\"converged\": true"), std::string::npos) << report;
  // the same through a file, one line per free boundary edge
  std::string lines_text;
  const auto& mesh = m.plan().mesh();
  for (pdm::Index e : m.tau_edges())
    lines_text += std::to_string(mesh.edge(e)[0]) + " " + std::to_string(mesh.edge(e)[1]) + " " + std::to_string(tau) + "\n";
  write("tau.txt", lines_text);
  const auto f = run("masonry doors.off --free free.txt -o file.off --report file.json --tau tau.txt");
  ASSERT_EQ(f.status, 0) << f.err;
  EXPECT_NEAR(number_after(slurp(dir / "file.json"), "max_tau"), tau, 1e-6 * tau);
  write("missing_edge.txt", lines_text.substr(lines_text.find('\n') + 1));
  pdm::Index interior = 0;
  while (m.plan().is_boundary_vertex(interior)) ++interior;
  write("not_free.txt", lines_text + std::to_string(interior) + " " + std::to_string(mesh.faces()[0][0]) + " 0.1\n");
  struct Case {
    std::string args, needle;
  };
  for (const Case& c : {Case{"--tau -0.5", ">= 0"}, Case{"--tau missing_edge.txt", "no value"},
                        Case{"--tau not_free.txt", "not a boundary edge"}, Case{"--tau nothing.txt", "nothing.txt"}}) {
    const auto e = run("masonry doors.off --free free.txt -o o.off " + c.args);
    EXPECT_NE(e.status, 0) << c.args;
    EXPECT_EQ(lines(e.err), 1) << c.args << ": " << e.err;
    EXPECT_NE(e.err.find(c.needle), std::string::npos) << c.args << ": " << e.err;
  }
}
