// `pdm stipple IMAGE -n N -o OUT.svg`, run as a separate process: the SVG is
// well-formed XML (expat) with one <circle> per dot whose centres are the
// dots of --points (y flipped to the image's rows) in the same order; with
// --dot-size MIN:MAX the radii follow the darkness under each dot; with
// --order path the dots are the same set, reordered along a path no longer
// than the input order and the nearest-neighbour path, as reported; bad
// option values exit non-zero with one line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "pdm/sampling/pen_path.hpp"
#include "support/tool_run.hpp"
#include "support/xml_tree.hpp"

namespace {

using pdm_test::slurp;
using StippleTool = pdm_test::ToolTest;

constexpr int W = 40, H = 30;

/// Grey level of pixel (row from the top, column): a horizontal ramp and a dark disc.
int grey(int row, int col) {
  if (std::hypot(col - 12.5, row - 14.5) < 8) return 20;
  return int(std::lround(255 * (0.15 + 0.85 * col / double(W - 1))));
}

std::string pgm() {
  std::string s = "P5\n" + std::to_string(W) + " " + std::to_string(H) + "\n255\n";
  for (int row = 0; row < H; ++row)
    for (int col = 0; col < W; ++col) s.push_back(char(grey(row, col)));
  return s;
}

struct Dot {
  double cx, cy, r;
};

/// The circles of the SVG, after checking its page.
std::vector<Dot> read_svg(const std::string& text) {
  const auto svg = pdm_test::parse_xml(text);
  EXPECT_EQ(svg.name, "svg");
  EXPECT_EQ(std::stod(svg.attribute("width")), W);
  EXPECT_EQ(std::stod(svg.attribute("height")), H);
  EXPECT_EQ(svg.attribute("viewBox"), "0 0 40 30");
  EXPECT_TRUE(svg.descendants("path").empty()) << "dots drawn as paths";
  std::vector<Dot> dots;
  for (const auto* c : svg.descendants("circle"))
    dots.push_back({std::stod(c->attribute("cx")), std::stod(c->attribute("cy")), std::stod(c->attribute("r"))});
  return dots;
}

pdm::PointList<2> read_points(const std::string& text) {
  std::istringstream in(text);
  pdm::PointList<2> p;
  for (double x, y; in >> x >> y;) p.push_back({x, y});
  return p;
}

/// Circle centres = points with y flipped, to the SVG's 1e-4 rounding.
void expect_same_dots(const std::vector<Dot>& dots, const pdm::PointList<2>& p) {
  ASSERT_EQ(dots.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(dots[i].cx, p[i][0], 5.1e-5) << "dot " << i;
    EXPECT_NEAR(dots[i].cy, H - p[i][1], 5.1e-5) << "dot " << i;
    EXPECT_GT(dots[i].r, 0) << "dot " << i;
  }
}

/// The numbers in `line` after `label`.
double number_after(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  EXPECT_NE(at, std::string::npos) << "'" << label << "' not in: " << text;
  if (at == std::string::npos) return NAN;
  return std::stod(text.substr(at + label.size()));
}

}  // namespace

TEST_F(StippleTool, SvgHoldsOneCirclePerDotAtThePoints) {
  const auto image = write("image.pgm", pgm());
  const auto r = run("stipple " + image + " -n 300 --seed 2 -o s.svg --points p.txt --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto points = read_points(slurp(dir / "p.txt"));
  ASSERT_EQ(points.size(), 300u);
  const auto dots = read_svg(slurp(dir / "s.svg"));
  EXPECT_EQ(dots.size(), 300u);
  expect_same_dots(dots, points);
  for (const auto& x : points) {
    EXPECT_GT(x[0], 0);
    EXPECT_LT(x[0], W);
    EXPECT_GT(x[1], 0);
    EXPECT_LT(x[1], H);
  }
}

TEST_F(StippleTool, DotSizeRangeFollowsTheDarknessUnderTheDot) {
  const auto image = write("image.pgm", pgm());
  const auto r = run("stipple " + image + " -n 300 --seed 2 --dot-size 0.5:1.5 -o s.svg --points p.txt --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto points = read_points(slurp(dir / "p.txt"));
  const auto dots = read_svg(slurp(dir / "s.svg"));
  expect_same_dots(dots, points);
  const double darkest = 1 - 20 / 255.0;
  for (std::size_t i = 0; i < dots.size(); ++i) {
    const int col = int(points[i][0]), row = H - 1 - int(points[i][1]);
    const double t = (1 - grey(row, col) / 255.0) / darkest;
    EXPECT_NEAR(dots[i].r, 0.5 + 1.0 * t, 5.1e-5) << "dot " << i << " at pixel " << row << "," << col;
  }
}

TEST_F(StippleTool, PathOrderIsAShortPermutation) {
  const auto image = write("image.pgm", pgm());
  const auto in = run("stipple " + image + " -n 300 --seed 2 -o in.svg --points in.txt --quiet");
  ASSERT_EQ(in.status, 0) << in.err;
  const auto r = run("stipple " + image + " -n 300 --seed 2 --order path -o s.svg --points p.txt --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto input = read_points(slurp(dir / "in.txt"));
  const auto path = read_points(slurp(dir / "p.txt"));
  expect_same_dots(read_svg(slurp(dir / "s.svg")), path);
  // The same dots, reordered.
  auto sorted = [](pdm::PointList<2> p) {
    std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
      return std::pair(a[0], a[1]) < std::pair(b[0], b[1]);
    });
    return p;
  };
  ASSERT_EQ(path.size(), input.size());
  EXPECT_EQ(sorted(path), sorted(input));
  EXPECT_NE(path, input);
  // Travel lengths: the report's, against the files'.
  std::vector<pdm::Index> identity(input.size());
  for (std::size_t i = 0; i < identity.size(); ++i) identity[i] = pdm::Index(i);
  const double input_length = pdm::path_length<2>(input, identity);
  const double path_length = pdm::path_length<2>(path, identity);
  const double greedy = pdm::path_length<2>(input, pdm::nearest_neighbour_path<2>(input));
  EXPECT_NEAR(number_after(r.out, "input order "), input_length, 1e-5 * input_length);
  EXPECT_NEAR(number_after(r.out, "nearest-neighbour path "), greedy, 1e-5 * greedy);
  EXPECT_NEAR(number_after(r.out, "2-opt path "), path_length, 1e-5 * path_length);
  EXPECT_LE(path_length, greedy);
  EXPECT_LT(path_length, 0.5 * input_length);
}

TEST_F(StippleTool, BadOptionValuesExitWithOneLine) {
  const auto image = write("image.pgm", pgm());
  for (const std::string bad : {"--dot-size 3", "--dot-size 0:2", "--dot-size 3:1", "--dot-size a:b",
                                "--dot-size 1:nan", "--dot-size 1:2:3", "--order tsp", "--order"}) {
    SCOPED_TRACE(bad);
    const auto r = run("stipple " + image + " -n 50 -o s.svg --quiet " + bad);
    EXPECT_GT(r.status, 0);
    ASSERT_FALSE(r.err.empty());
    if (bad == "--order") continue;  // a missing value: the command-line parser's own message
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
    EXPECT_EQ(r.err.rfind("pdm: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(bad.substr(0, bad.find(' '))), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "s.svg")) << "wrote a picture before rejecting " << bad;
  }
}
