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

namespace fs = std::filesystem;

namespace {

struct Run {
  int status = -1;
  std::string out, err;
};

Run run(const std::string& args) {
  const fs::path dir = fs::temp_directory_path() / ("pdm_cli_solvers_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  Run r;
  r.status = std::system((std::string(PDM_TOOL) + " " + args + " >" + out + " 2>" + err).c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

fs::path write_sites(const std::string& name, const pdm::PointList<2>& q) {
  const fs::path p = fs::temp_directory_path() / ("pdm_cli_solvers_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream f(p);
  f.precision(17);
  for (const auto& x : q) f << x[0] << " " << x[1] << "\n";
  return p;
}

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

TEST(CliCapacity, EqualTargetsOutputIsTheSolution) {
  ASSERT_TRUE(fs::exists(PDM_TOOL)) << "build the pdm tool first";
  const auto q = pdm_test::random_sites<2>(200, 1, 0, 2);
  const auto input = write_sites("cap.txt", q);
  const Run r = run("capacity --dim 2 --domain box:0,2,0,2 --targets equal " + input.string());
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

TEST(CliCapacity, TargetFileErrorsNameTheLine) {
  const auto q = pdm_test::random_sites<2>(3, 2);
  const auto input = write_sites("cap3.txt", q);
  const fs::path t = fs::temp_directory_path() / ("pdm_cli_solvers_" + std::to_string(::getpid()) + "_t.txt");
  {
    std::ofstream f(t);
    f << "0.5\n# comment\n-0.25\n0.75\n";
  }
  Run r = run("capacity --dim 2 --domain box:0,1,0,1 --targets " + t.string() + " " + input.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
  {
    std::ofstream f(t);
    f << "0.5\n0.25\n0.5\n";  // sums to 1.25 on a unit square
  }
  r = run("capacity --dim 2 --domain box:0,1,0,1 --targets " + t.string() + " " + input.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("sum to"), std::string::npos) << r.err;
}

TEST(CliCpd, LloydWithEqualCapacities) {
  const auto q = pdm_test::random_sites<2>(100, 3);
  const auto input = write_sites("cpd.txt", q);
  const Run r = run("cpd --dim 2 --domain torus:1 --method schedule --capacity equal --tol 0.05 " + input.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("steps"), std::string::npos) << r.err;
  const auto out = rows(r.out);
  ASSERT_EQ(out.size(), 100u);
  for (const auto& row : out) EXPECT_NEAR(row[3], 0.01, 1e-11);
}

TEST(CliOperators, WritesMatrixMarketFilesMatchingTheLibrary) {
  const auto q = pdm_test::random_sites<2>(30, 4);
  const auto input = write_sites("ops.txt", q);
  const fs::path dir = fs::temp_directory_path() / ("pdm_cli_solvers_" + std::to_string(::getpid()) + "_ops");
  const Run r = run("operators --dim 2 --domain box:0,1,0,1 " + input.string() + " --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q);
  Eigen::SparseMatrix<double> d, g, l;
  ASSERT_TRUE(Eigen::loadMarket(d, (dir / "D.mtx").string()));
  ASSERT_TRUE(Eigen::loadMarket(g, (dir / "G.mtx").string()));
  ASSERT_TRUE(Eigen::loadMarket(l, (dir / "L.mtx").string()));
  EXPECT_EQ(d.rows(), 30);
  EXPECT_EQ(d.cols(), 60);
  EXPECT_LT((Eigen::MatrixXd(d) - Eigen::MatrixXd(pdm::divergence(pd))).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((Eigen::MatrixXd(g) - Eigen::MatrixXd(pdm::gradient(pd))).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((Eigen::MatrixXd(l) - Eigen::MatrixXd(pdm::laplacian(pd))).cwiseAbs().maxCoeff(), 1e-12);
  std::ifstream v(dir / "volumes.txt");
  double sum = 0, x;
  int count = 0;
  while (v >> x) sum += x, ++count;
  EXPECT_EQ(count, 30);
  EXPECT_NEAR(sum, 1, 1e-13);
  fs::remove_all(dir);
}
