// The `pdm capacity`, `pdm cpd` and `pdm operators` subcommands, run as a
// user would: output format, the solution checked against an independent
// diagram, and error messages naming the input line or file.
#include <gtest/gtest.h>

#include <unsupported/Eigen/SparseExtra>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "pdm/operators/operators.hpp"
#include "pdm/power/power_diagram.hpp"
#include "support/solvers_fixtures.hpp"
#include "support/tool_run.hpp"

namespace fs = std::filesystem;

namespace {

/// The sites written with 17 digits, so that the tool reads exactly these doubles.
std::string sites_text(const pdm::PointList<2>& q) {
  std::ostringstream f;
  f.precision(17);
  for (const auto& x : q) f << x[0] << " " << x[1] << "\n";
  return f.str();
}

using CliSolvers = pdm_test::ToolTest;

std::vector<std::vector<double>> rows(const std::string& text) {
  std::vector<std::vector<double>> r;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::vector<double> v;
    double x;
    while (l >> x) v.push_back(x);
    if (!v.empty()) r.push_back(v);
  }
  return r;
}

}  // namespace

TEST_F(CliSolvers, CapacityEqualTargetsOutputIsTheSolution) {
  ASSERT_TRUE(fs::exists(PDM_TOOL)) << "build the pdm tool first";
  const auto q = pdm_test::random_sites<2>(200, 1, 0, 2);
  const auto input = write("cap.txt", sites_text(q));
  const auto r = run("capacity --dim 2 --domain box:0,2,0,2 --targets equal " + input);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("Newton iterations"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("max relative error"), std::string::npos) << r.err;
  const auto out = rows(r.out);
  ASSERT_EQ(out.size(), q.size());
  // Rebuild the diagram from the printed sites and weights: every cell has area 4/200.
  pdm::PointList<2> sites;
  std::vector<double> w;
  for (const auto& row : out) {
    ASSERT_EQ(row.size(), 4u);
    sites.push_back(pdm::Vec<2>(row[0], row[1]));
    w.push_back(row[2]);
  }
  pdm::PowerDiagram<2> pd(pdm::Box<2>(pdm::Vec<2>(0, 0), pdm::Vec<2>(2, 2)), sites, w);
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    EXPECT_EQ(sites[i], q[i]);
    EXPECT_NEAR(pd.volume(i), 0.02, 1e-11);
    EXPECT_NEAR(out[i][3], 0.02, 1e-11);
  }
}

TEST_F(CliSolvers, CapacityTargetFileErrorsNameTheLine) {
  const auto q = pdm_test::random_sites<2>(3, 2);
  const auto input = write("cap3.txt", sites_text(q));
  const auto t = write("t.txt", "0.5\n# comment\n-0.25\n0.75\n");
  auto r = run("capacity --dim 2 --domain box:0,1,0,1 --targets " + t + " " + input);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
  write("t.txt", "0.5\n0.25\n0.5\n");  // sums to 1.25 on a unit square
  r = run("capacity --dim 2 --domain box:0,1,0,1 --targets " + t + " " + input);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("sum to"), std::string::npos) << r.err;
}

TEST_F(CliSolvers, CpdLloydWithEqualCapacities) {
  const auto q = pdm_test::random_sites<2>(100, 3);
  const auto input = write("cpd.txt", sites_text(q));
  const auto r = run("cpd --dim 2 --domain torus:1 --method schedule --capacity equal --tol 0.05 " + input);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("steps"), std::string::npos) << r.err;
  const auto out = rows(r.out);
  ASSERT_EQ(out.size(), 100u);
  for (const auto& row : out) EXPECT_NEAR(row[3], 0.01, 1e-11);
}

TEST_F(CliSolvers, OperatorsWritesMatrixMarketFilesMatchingTheLibrary) {
  const auto q = pdm_test::random_sites<2>(30, 4);
  const auto input = write("ops.txt", sites_text(q));
  const auto r = run("operators --dim 2 --domain box:0,1,0,1 " + input + " --out ops");
  ASSERT_EQ(r.status, 0) << r.err;
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q);
  Eigen::SparseMatrix<double> d, g, l;
  ASSERT_TRUE(Eigen::loadMarket(d, (dir / "ops" / "D.mtx").string()));
  ASSERT_TRUE(Eigen::loadMarket(g, (dir / "ops" / "G.mtx").string()));
  ASSERT_TRUE(Eigen::loadMarket(l, (dir / "ops" / "L.mtx").string()));
  EXPECT_EQ(d.rows(), 30);
  EXPECT_EQ(d.cols(), 60);
  EXPECT_LT((Eigen::MatrixXd(d) - Eigen::MatrixXd(pdm::divergence(pd))).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((Eigen::MatrixXd(g) - Eigen::MatrixXd(pdm::gradient(pd))).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((Eigen::MatrixXd(l) - Eigen::MatrixXd(pdm::laplacian(pd))).cwiseAbs().maxCoeff(), 1e-12);
  std::ifstream v(dir / "ops" / "volumes.txt");
  double sum = 0, x;
  int count = 0;
  while (v >> x) sum += x, ++count;
  EXPECT_EQ(count, 30);
  EXPECT_NEAR(sum, 1, 1e-13);
}
