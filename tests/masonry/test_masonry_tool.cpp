// `pdm masonry` and `pdm cmc` as a user runs them: outputs, and one clear
// error line with a non-zero exit for every bad input.
#include <gtest/gtest.h>

#include "pdm/io/mesh_io.hpp"
#include "pdm/masonry/shapes.hpp"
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
