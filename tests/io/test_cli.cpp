// The `pdm` command-line tool (examples/pdm), run as a separate process:
// `pdm cells` output parses and matches the library's values for the same
// input, volumes sum to |Ω|, every input error exits non-zero with one line
// naming the input line and the problem, --help works, `pdm diagram` writes
// its pictures and summary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pdm/power/clipped_power_diagram.hpp"
#include "pdm/power/power_diagram.hpp"
#include "support/tool_run.hpp"

namespace {

namespace fs = std::filesystem;

using pdm_test::slurp;
using pdm_test::ToolRun;

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

/// One line per site: index volume c_1..c_D neighbours.
struct CellRow {
  long index = -1;
  double volume = 0;
  std::vector<double> centroid;
  long neighbours = -1;
};

std::vector<std::vector<std::string>> split_lines(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    rows.push_back(tok);
  }
  return rows;
}

double to_double(const std::string& s) {
  std::size_t used = 0;
  const double x = std::stod(s, &used);
  EXPECT_EQ(used, s.size()) << "not a number: " << s;
  return x;
}

std::vector<CellRow> parse_cells(const std::string& text, int dim) {
  std::vector<CellRow> rows;
  for (const auto& tok : split_lines(text)) {
    EXPECT_EQ(tok.size(), std::size_t(dim + 3)) << "cells row with " << tok.size() << " columns";
    if (tok.size() != std::size_t(dim + 3)) continue;
    CellRow r;
    r.index = std::stol(tok[0]);
    r.volume = to_double(tok[1]);
    for (int k = 0; k < dim; ++k) r.centroid.push_back(tok[2 + k] == "nan" ? NAN : to_double(tok[2 + k]));
    r.neighbours = std::stol(tok[dim + 2]);
    rows.push_back(r);
  }
  return rows;
}

using Cli = pdm_test::ToolTest;

template <int D>
struct Sites {
  pdm::PointList<D> points;
  std::vector<double> weights;
  std::string text;
};

/// n random sites in [lo, hi]^D (strictly inside), weights in [0, wmax),
/// written with 17 digits so the tool reads exactly these doubles.
template <int D>
Sites<D> random_sites(int n, double lo, double hi, double wmax, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(lo, hi), w(0, wmax);
  Sites<D> s;
  std::ostringstream text;
  text << "# " << n << " random sites\n";
  for (int i = 0; i < n; ++i) {
    pdm::Vec<D> p;
    for (int k = 0; k < D; ++k) p[k] = x(rng);
    s.points.push_back(p);
    s.weights.push_back(wmax > 0 ? w(rng) : 0.0);
    for (int k = 0; k < D; ++k) text << num(p[k]) << (k + 1 < D ? " " : "");
    if (wmax > 0) text << "  " << num(s.weights.back());
    text << "\n";
  }
  s.text = text.str();
  return s;
}

/// Tool output equals the library's diagram of the same sites, bit for bit
/// (17 significant digits round-trip a double), and Σ V_i = |Ω|.
template <class Diagram>
void expect_matches_library(const Diagram& pd, const std::string& cells, const std::string& facets) {
  constexpr int D = Diagram::dimension;
  const auto rows = parse_cells(cells, D);
  ASSERT_EQ(rows.size(), std::size_t(pd.size()));
  double total = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    const auto& r = rows[i];
    EXPECT_EQ(r.index, i);
    EXPECT_EQ(r.volume, pd.volume(i)) << "site " << i;
    for (int k = 0; k < D; ++k) {
      if (pd.is_hidden(i))
        EXPECT_TRUE(std::isnan(r.centroid[k])) << "hidden site " << i;
      else
        EXPECT_EQ(r.centroid[k], pd.centroid(i)[k]) << "site " << i;
    }
    EXPECT_EQ(r.neighbours, pd.neighbour_count(i)) << "site " << i;
    total += r.volume;
  }
  EXPECT_NEAR(total, pd.domain_volume(), 1e-12 * pd.domain_volume());

  const auto frows = split_lines(facets);
  ASSERT_EQ(frows.size(), pd.facets().size());
  for (std::size_t k = 0; k < frows.size(); ++k) {
    const auto& t = frows[k];
    const auto& f = pd.facets()[k];
    ASSERT_EQ(t.size(), std::size_t(D + 3));
    EXPECT_EQ(std::stol(t[0]), f.i);
    EXPECT_EQ(std::stol(t[1]), f.j);
    EXPECT_LE(f.i, f.j);
    EXPECT_EQ(to_double(t[2]), f.area);
    for (int m = 0; m < D; ++m) EXPECT_EQ(to_double(t[3 + m]), f.centroid[m]);
  }
}

TEST_F(Cli, CellsBox2DMatchesLibrary) {
  const auto s = random_sites<2>(60, 0.0, 2.0, 0.05, 1);
  const auto in = write("sites.txt", s.text);
  const auto r = run("cells --dim 2 --domain box:0,2,-1,3 --facets facets.txt " + in);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const pdm::PowerDiagram<2> pd(pdm::Box<2>(pdm::Vec<2>(0, -1), pdm::Vec<2>(2, 3)), s.points, s.weights);
  expect_matches_library(pd, r.out, slurp(dir / "facets.txt"));
}

TEST_F(Cli, CellsTorus2DMatchesLibrary) {
  const auto s = random_sites<2>(40, 0.0, 1.5, 0.02, 2);
  const auto in = write("sites.txt", s.text);
  const auto r = run("cells --dim 2 --domain torus:1.5 " + in + " --facets facets.txt -o cells.txt");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "");  // -o: nothing on stdout
  const pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(1.5), s.points, s.weights);
  expect_matches_library(pd, slurp(dir / "cells.txt"), slurp(dir / "facets.txt"));
}

TEST_F(Cli, CellsBox3DMatchesLibraryAndThreadCount) {
  const auto s = random_sites<3>(80, 0.0, 1.0, 0.01, 3);
  const auto in = write("sites.txt", s.text);
  const auto r1 = run("--threads 1 cells --dim 3 --domain box:0,1,0,1,0,1 --facets f1.txt " + in);
  const auto r2 = run("cells --dim 3 --domain box:0,1,0,1,0,1 --threads 2 --facets f2.txt " + in);
  ASSERT_EQ(r1.status, 0) << r1.err;
  ASSERT_EQ(r2.status, 0) << r2.err;
  EXPECT_EQ(r1.out, r2.out);
  EXPECT_EQ(slurp(dir / "f1.txt"), slurp(dir / "f2.txt"));
  const pdm::PowerDiagram<3> pd(pdm::Box<3>(), s.points, s.weights);
  expect_matches_library(pd, r1.out, slurp(dir / "f1.txt"));
}

TEST_F(Cli, CellsTorus3DFromStdinMatchesLibrary) {
  const auto s = random_sites<3>(50, 0.0, 2.0, 0.0, 4);  // unweighted: `x y z` lines
  const auto in = write("sites.txt", s.text);
  const auto r = run("cells --dim 3 --domain torus:2 --facets facets.txt -", in);
  ASSERT_EQ(r.status, 0) << r.err;
  const pdm::PowerDiagram<3> pd(pdm::PeriodicBox<3>(2.0), s.points);
  expect_matches_library(pd, r.out, slurp(dir / "facets.txt"));
}

/// --construction clipping: the library's ClippedPowerDiagram<3>, bit for bit
/// (facets streamed in the order facets() keeps them), the same for 1 and 2
/// threads, in a box and a torus.
TEST_F(Cli, CellsClipping3DMatchesLibrary) {
  const auto s = random_sites<3>(300, 0.0, 1.0, 0.002, 5);
  const auto in = write("sites.txt", s.text);
  const auto r1 = run("--threads 1 cells --dim 3 --domain box:0,1,0,1,0,1 --construction clipping --facets f1.txt " + in);
  const auto r2 = run("cells --dim 3 --domain box:0,1,0,1,0,1 --construction clipping --threads 2 --facets f2.txt " + in);
  ASSERT_EQ(r1.status, 0) << r1.err;
  ASSERT_EQ(r2.status, 0) << r2.err;
  EXPECT_EQ(r1.out, r2.out);
  EXPECT_EQ(slurp(dir / "f1.txt"), slurp(dir / "f2.txt"));
  const pdm::ClippedPowerDiagram<3> pd(pdm::Box<3>(), s.points, s.weights);
  expect_matches_library(pd, r1.out, slurp(dir / "f1.txt"));
  const auto t = run("cells --dim 3 --domain torus:1 --construction clipping --facets ft.txt " + in);
  ASSERT_EQ(t.status, 0) << t.err;
  const pdm::ClippedPowerDiagram<3> torus(pdm::PeriodicBox<3>(1.0), s.points, s.weights);
  expect_matches_library(torus, t.out, slurp(dir / "ft.txt"));
  const auto bad = run("cells --dim 2 --domain box:0,1,0,1 --construction clipping " + in);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("--dim 3"), std::string::npos) << bad.err;
}

// D = 4, 5: Σ V_i = |Ω| and Σ V_i b_i = ∫_Ω x = |Ω| · (box centre).
template <int D>
void expect_box_identities(Cli& t, const ToolRun& r, double lo, double hi) {
  (void)t;
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = parse_cells(r.out, D);
  const double omega = std::pow(hi - lo, D), centre = (lo + hi) / 2;
  double total = 0;
  std::vector<double> moment(D, 0.0);
  for (const auto& c : rows) {
    total += c.volume;
    if (c.volume > 0)
      for (int k = 0; k < D; ++k) moment[k] += c.volume * c.centroid[k];
    EXPECT_GT(c.neighbours, 0);
  }
  EXPECT_NEAR(total, omega, 1e-12 * omega);
  for (int k = 0; k < D; ++k) EXPECT_NEAR(moment[k], omega * centre, 1e-12 * omega * std::abs(centre) + 1e-13);
}

TEST_F(Cli, CellsBox4DAnd5DVolumesSumToDomain) {
  const auto s4 = random_sites<4>(60, -1.0, 1.0, 0.05, 5);
  const auto r4 = run("cells --dim 4 --domain box:-1,1,-1,1,-1,1,-1,1 " + write("s4.txt", s4.text));
  expect_box_identities<4>(*this, r4, -1.0, 1.0);
  EXPECT_EQ(split_lines(r4.out).size(), 60u);
  const auto s5 = random_sites<5>(50, 0.0, 1.0, 0.0, 6);
  const auto r5 = run("cells --dim 5 --domain box:0,1,0,1,0,1,0,1,0,1 " + write("s5.txt", s5.text));
  expect_box_identities<5>(*this, r5, 0.0, 1.0);
  EXPECT_EQ(split_lines(r5.out).size(), 50u);
}

TEST_F(Cli, HiddenSitePrintsNanCentroid) {
  // Site 1 sits inside the power circle of the heavy site 0: its cell is empty.
  const std::string text = "0.5 0.5 0.2\n0.55 0.5 0\n0.1 0.1 0\n0.9 0.9 0\n";
  const auto r = run("cells --dim 2 --domain box:0,1,0,1 " + write("s.txt", text));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = split_lines(r.out);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[1], (std::vector<std::string>{"1", "0", "nan", "nan", "0"}));
  const pdm::PointList<2> q = {{0.5, 0.5}, {0.55, 0.5}, {0.1, 0.1}, {0.9, 0.9}};
  const pdm::PowerDiagram<2> pd(pdm::Box<2>(), q, std::vector<double>{0.2, 0, 0, 0});
  EXPECT_TRUE(pd.is_hidden(1));
  double total = 0;
  for (const auto& row : rows) total += to_double(row[1]);
  EXPECT_NEAR(total, 1.0, 1e-12);
}

// ------------------------------------------------------------------ errors
struct ErrorCase {
  std::string name, args, input;  ///< input written to in.txt (args refer to it)
  std::vector<std::string> expect;  ///< substrings of the one-line message
};

TEST_F(Cli, ErrorsExitNonZeroWithOneLineNamingTheProblem) {
  const std::string box = "cells --dim 2 --domain box:0,1,0,1 ";
  const std::vector<ErrorCase> cases = {
      {"unreadable file", box + "missing.txt", "", {"missing.txt", "No such file"}},
      {"directory", box + ".", "", {"directory"}},
      {"NaN coordinate", box + "in.txt", "0.1 0.2\n0.3 nan\n", {"in.txt line 2", "coordinate 2", "not finite"}},
      {"infinite coordinate", box + "in.txt", "0.1 0.2\n\n# c\ninf 0.5\n", {"line 4", "coordinate 1", "not finite"}},
      {"NaN weight", box + "in.txt", "0.1 0.2 1\n0.3 0.4 NaN\n", {"line 2", "weight", "not finite"}},
      {"not a number", box + "in.txt", "0.1 0.2\n0.3 0.4x\n", {"line 2", "'0.4x'", "not a number"}},
      {"too many columns", box + "in.txt", "0.1 0.2\n0.3 0.4 0.5 0.6\n", {"line 2", "4 columns", "expected 2"}},
      {"too few columns", box + "in.txt", "0.1 0.2\n0.3\n", {"line 2", "1 columns"}},
      {"mixed columns", box + "in.txt", "0.1 0.2 0\n0.3 0.4\n", {"line 2", "2 columns", "line 1 has 3"}},
      {"empty input", box + "in.txt", "", {"in.txt", "no sites"}},
      {"comments only", box + "in.txt", "# nothing\n\n", {"in.txt", "no sites"}},
      {"empty stdin", box + "-", "", {"<stdin>", "no sites"}},
      {"duplicate sites", box + "in.txt", "0.1 0.2\n0.5 0.5\n# c\n0.5 0.5\n",
       {"in.txt line 4", "(line 2)", "(line 4)", "coincide"}},
      {"site outside box", box + "in.txt", "0.1 0.2\n1.5 0.5\n", {"in.txt line 2", "outside"}},
      {"site on the boundary", box + "in.txt", "0 0.5\n0.5 0.5\n", {"line 1", "boundary"}},
      {"site outside torus", "cells --dim 2 --domain torus:1 in.txt", "0.5 0.5\n0.2 0.3\n0.5 1\n",
       {"line 3", "outside"}},
      {"3D site outside", "cells --dim 3 --domain box:0,1,0,1,0,1 in.txt", "0.5 0.5 0.5\n\n0.5 0.5 2\n",
       {"line 3", "outside"}},
      {"box with too few numbers", "cells --dim 2 --domain box:0,1 in.txt", "0.5 0.5\n", {"box", "4 numbers"}},
      {"box upside down", "cells --dim 2 --domain box:1,0,0,1 in.txt", "0.5 0.5\n", {"axis 0", "lower bound"}},
      {"unknown domain", "cells --dim 2 --domain disk:1 in.txt", "0.5 0.5\n", {"unknown domain kind"}},
      {"bad domain number", "cells --dim 2 --domain torus:x in.txt", "0.5 0.5\n", {"'x'", "not a number"}},
      {"polygon in 3D", "cells --dim 3 --domain polygon:p.txt in.txt", "0.5 0.5 0.5\n", {"polygon", "dimension 2"}},
      {"unwritable output", box + "in.txt -o /nonexistent-dir/out.txt", "0.5 0.5\n", {"cannot write"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    write("in.txt", c.input);
    const auto r = run(c.args, dir / "in.txt");
    EXPECT_NE(r.status, 0);
    EXPECT_GT(r.status, 0) << "killed by a signal";
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
    EXPECT_EQ(r.err.rfind("pdm: ", 0), 0u) << r.err;
    for (const auto& e : c.expect) EXPECT_NE(r.err.find(e), std::string::npos) << "'" << e << "' not in: " << r.err;
  }
}

TEST_F(Cli, CommandLineErrorsExitNonZero) {
  write("in.txt", "0.5 0.5\n");
  for (const std::string args : {"cells --dim 7 --domain box:0,1,0,1 in.txt", "cells --domain box:0,1,0,1 in.txt",
                                 "cells --dim 2 in.txt", "cells --dim 2 --domain box:0,1,0,1", "nosuchcommand",
                                 "cells --dim 2 --domain box:0,1,0,1 --threads -1 in.txt"}) {
    SCOPED_TRACE(args);
    const auto r = run(args);
    EXPECT_GT(r.status, 0);
    EXPECT_FALSE(r.err.empty());
  }
}

TEST_F(Cli, HelpWorksForEverySubcommand) {
  const auto top = run("--help");
  EXPECT_EQ(top.status, 0);
  EXPECT_NE(top.out.find("cells"), std::string::npos);
  EXPECT_NE(top.out.find("diagram"), std::string::npos);
  const auto cells = run("cells --help");
  EXPECT_EQ(cells.status, 0);
  for (const char* s : {"--dim", "--domain", "--threads", "--facets", "INPUT", "-o", "nan", "periodic"})
    EXPECT_NE(cells.out.find(s), std::string::npos) << s;
  const auto diagram = run("diagram --help");
  EXPECT_EQ(diagram.status, 0);
  for (const char* s : {"--domain", "--size", "-o", ".svg", ".png"})
    EXPECT_NE(diagram.out.find(s), std::string::npos) << s;
}

#if __has_include("pdm/domain/polygon2.hpp")
TEST_F(Cli, CellsPolygonDomainSumsToItsArea) {
  // L-shaped outer ring with a square hole: area 3 - 0.25 = 2.75.
  write("poly.txt", "0 0\n2 0\n2 1\n1 1\n1 2\n0 2\n\n0.25 0.25\n0.75 0.25\n0.75 0.75\n0.25 0.75\n");
  std::string text;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.01, 1.99);
  int n = 0;
  while (n < 40) {
    const double x = u(rng), y = u(rng);
    if ((x > 1 && y > 1) || (x > 0.2 && x < 0.8 && y > 0.2 && y < 0.8)) continue;
    text += num(x) + " " + num(y) + "\n";
    ++n;
  }
  const auto r = run("cells --dim 2 --domain polygon:poly.txt " + write("s.txt", text));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = parse_cells(r.out, 2);
  ASSERT_EQ(rows.size(), 40u);
  double total = 0;
  for (const auto& c : rows) total += c.volume;
  EXPECT_NEAR(total, 2.75, 1e-12);
}
#endif

// ----------------------------------------------------------------- diagram
TEST_F(Cli, DiagramWritesPicturesAndSummary) {
  const auto s = random_sites<2>(100, 0.0, 1.0, 0.003, 8);
  const auto in = write("sites.txt", s.text);
  const auto r = run("diagram --domain box:0,1,0,1 " + in + " -o d.svg -o d.png -o d.pdf --size 300");
  ASSERT_EQ(r.status, 0) << r.err;
  const pdm::PowerDiagram<2> pd(pdm::Box<2>(), s.points, s.weights);
  pdm::Index hidden = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) hidden += pd.is_hidden(i);
  EXPECT_NE(r.out.find("sites            100 (" + std::to_string(hidden) + " hidden"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sum of areas"), std::string::npos);
  EXPECT_NE(r.out.find("mean neighbours"), std::string::npos);
  EXPECT_NE(slurp(dir / "d.svg").find("<svg"), std::string::npos);
  EXPECT_EQ(slurp(dir / "d.png").substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(slurp(dir / "d.pdf").substr(0, 5), "%PDF-");

  const auto torus = run("diagram --domain torus:1 " + in + " -o t.png --size 200");
  ASSERT_EQ(torus.status, 0) << torus.err;
  EXPECT_EQ(slurp(dir / "t.png").substr(0, 4), std::string("\x89PNG", 4));

  const auto bad = run("diagram " + in + " -o picture.bmp");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("unknown picture format"), std::string::npos) << bad.err;
}

}  // namespace

// The README's C++ example is the consumer test's program (tests/consumer),
// which is built against an installed pdm: keep the two identical.
TEST(Readme, ExampleIsTheConsumerTestProgram) {
  const std::string readme = slurp(fs::path(PDM_SOURCE_DIR) / "README.md");
  const auto begin = readme.find("```cpp\n");
  ASSERT_NE(begin, std::string::npos);
  const auto end = readme.find("```", begin + 7);
  ASSERT_NE(end, std::string::npos);
  const std::string example = readme.substr(begin + 7, end - begin - 7);
  std::string program = slurp(fs::path(PDM_SOURCE_DIR) / "tests/consumer/project/main.cpp");
  ASSERT_EQ(program.rfind("//", 0), 0u);
  program.erase(0, program.find('\n') + 1);  // the first line says where the example lives
  EXPECT_EQ(example, program);
}
