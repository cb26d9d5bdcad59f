// ImageDensity: exact integration against an independent brute force (every
// cell clipped against every pixel square, polygon moments by the shoelace
// formulas; every facet clipped against every pixel), against supersampling,
// on boxes larger than the image, on a torus, with zero pixels; placement and
// loading (PGM, PPM, PNG, JPEG through stb).
#include <gtest/gtest.h>

#include <stb/stb_image_write.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "pdm/density/image.hpp"
#include "pdm/density/image_io.hpp"
#include "pdm/density/uniform.hpp"
#include "pdm/power/power_diagram.hpp"
#include "support/solvers_fixtures.hpp"

using pdm::Index;
using P2 = pdm::Vec<2>;

namespace {

pdm::ImageDensity random_image(int w, int h, unsigned seed, double zero_fraction = 0.2) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> v(std::size_t(w) * h);
  for (auto& x : v) x = u(rng) < zero_fraction ? 0.0 : 0.1 + u(rng);
  return pdm::ImageDensity(w, h, std::move(v));
}

struct Moments {
  double area = 0;
  P2 moment = P2::Zero();
  double second = 0;  // ∫|x - o|²
};

// Shoelace moments of a counter-clockwise polygon about o.
Moments polygon_moments(const std::vector<P2>& poly, const P2& o) {
  Moments m;
  const std::size_t k = poly.size();
  for (std::size_t a = 0; a < k; ++a) {
    const P2 p = poly[a] - o, q = poly[(a + 1) % k] - o;
    const double cr = p[0] * q[1] - q[0] * p[1];
    m.area += cr / 2;
    m.moment += cr * (p + q) / 6;
    m.second += cr * (p[0] * p[0] + p[0] * q[0] + q[0] * q[0] + p[1] * p[1] + p[1] * q[1] + q[1] * q[1]) / 12;
  }
  return m;
}

// Sutherland-Hodgman against the axis-aligned square [x0,x1] x [y0,y1].
std::vector<P2> clip_to_rect(std::vector<P2> poly, double x0, double x1, double y0, double y1) {
  auto clip = [&](int axis, double v, bool keep_greater) {
    std::vector<P2> out;
    for (std::size_t a = 0; a < poly.size(); ++a) {
      const P2 p = poly[a], q = poly[(a + 1) % poly.size()];
      const bool ip = keep_greater ? p[axis] >= v : p[axis] <= v;
      const bool iq = keep_greater ? q[axis] >= v : q[axis] <= v;
      if (ip) out.push_back(p);
      if (ip != iq) out.push_back(p + (v - p[axis]) / (q[axis] - p[axis]) * (q - p));
    }
    poly = out;
  };
  clip(0, x0, true);
  if (!poly.empty()) clip(0, x1, false);
  if (!poly.empty()) clip(1, y0, true);
  if (!poly.empty()) clip(1, y1, false);
  return poly;
}

// Brute force: every pixel (and every periodic copy of the image when `tiles`).
Moments brute_cell(const pdm::ImageDensity& img, const std::vector<P2>& poly, const P2& o, int tiles = 0) {
  Moments total;
  const P2 span = img.upper() - img.lower();
  for (int tx = -tiles; tx <= tiles; ++tx)
    for (int ty = -tiles; ty <= tiles; ++ty)
      for (int r = 0; r < img.height(); ++r)
        for (int c = 0; c < img.width(); ++c) {
          const double rho = img.pixel(r, c);
          if (rho == 0) continue;
          const double x0 = img.lower()[0] + c * img.pixel_size()[0] + tx * span[0];
          const double y1 = img.upper()[1] - r * img.pixel_size()[1] + ty * span[1];
          const auto piece = clip_to_rect(poly, x0, x0 + img.pixel_size()[0], y1 - img.pixel_size()[1], y1);
          if (piece.size() < 3) continue;
          const Moments m = polygon_moments(piece, o);
          total.area += rho * m.area;
          total.moment += rho * m.moment;
          total.second += rho * m.second;
        }
  return total;
}

struct SegMoments {
  double mass = 0;
  P2 moment = P2::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
};

// Brute force along a segment: Liang-Barsky against every pixel square.
SegMoments brute_segment(const pdm::ImageDensity& img, const P2& a, const P2& b) {
  SegMoments s;
  const P2 d = b - a;
  for (int r = 0; r < img.height(); ++r)
    for (int c = 0; c < img.width(); ++c) {
      const double x0 = img.lower()[0] + c * img.pixel_size()[0], x1 = x0 + img.pixel_size()[0];
      const double y1 = img.upper()[1] - r * img.pixel_size()[1], y0 = y1 - img.pixel_size()[1];
      double t0 = 0, t1 = 1;
      const double lo[2] = {x0, y0}, hi[2] = {x1, y1};
      for (int k = 0; k < 2; ++k) {
        if (d[k] == 0) {
          if (a[k] < lo[k] || a[k] > hi[k]) t1 = -1;
          continue;
        }
        double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (!(t1 > t0)) continue;
      const double l = img.pixel(r, c) * d.norm() * (t1 - t0);
      const P2 mid = a + 0.5 * (t0 + t1) * d, piece = (t1 - t0) * d;
      s.mass += l;
      s.moment += l * mid;
      s.second += l * (mid * mid.transpose() + piece * piece.transpose() / 12);
    }
  return s;
}

void expect_exact_against_brute_force(const pdm::PowerDiagram<2>& pd, const pdm::ImageDensity& img, int tiles) {
  const auto m = pdm::measure(pd, img, pdm::MeasureParts::all);
  double scale = img.total_mass();
  for (Index i = 0; i < pd.size(); ++i) {
    if (pd.is_hidden(i)) continue;
    const auto [poly, labels] = pd.cell_polygon(i);
    const Moments b = brute_cell(img, poly, pd.site(i), tiles);
    EXPECT_NEAR(m.mass[i], b.area, 1e-13 * scale) << "cell " << i;
    if (b.area > 1e-12 * scale) {
      EXPECT_LT((m.centroid[i] - (pd.site(i) + b.moment / b.area)).norm(), 1e-10) << "cell " << i;
      EXPECT_NEAR(m.second_moment[i], b.second, 1e-12 * scale) << "cell " << i;
    } else {
      EXPECT_TRUE(std::isnan(m.centroid[i][0]) || b.area > 0) << "cell " << i;
    }
  }
}

}  // namespace

TEST(ImageDensity, PlacementPixelZeroIsTopLeftAndYPointsUp) {
  pdm::ImageDensity img(3, 2, {1, 2, 3, 4, 5, 6});
  EXPECT_EQ(img.value(P2(0.5, 1.5)), 1);  // top-left
  EXPECT_EQ(img.value(P2(2.5, 1.5)), 3);  // top-right
  EXPECT_EQ(img.value(P2(0.5, 0.5)), 4);  // bottom-left
  EXPECT_EQ(img.value(P2(5, 5)), 0);      // outside
  EXPECT_DOUBLE_EQ(img.total_mass(), 21);
  const auto placed = img.placed(P2(-1, 0), P2(2, 1));
  EXPECT_EQ(placed.value(P2(-0.9, 0.9)), 1);
  EXPECT_DOUBLE_EQ(placed.total_mass(), 21 * 0.5);
  EXPECT_THROW(pdm::ImageDensity(2, 2, {1, 2, 3}), pdm::invalid_input);
  try {
    pdm::ImageDensity(2, 2, {1, 2, -3, 4});
    ADD_FAILURE();
  } catch (const pdm::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("row 1, column 0"), std::string::npos) << e.what();
  }
}

TEST(ImageDensity, TwoCellsKnownAnswer) {
  // 2 x 1 image [1 | 3]; sites at (0.5, 0.5) and (1.5, 0.5): each cell one pixel.
  pdm::ImageDensity img(2, 1, {1, 3});
  pdm::PointList<2> q = {P2(0.5, 0.5), P2(1.5, 0.5)};
  pdm::PowerDiagram<2> pd(img.rectangle(), q);
  const auto m = pdm::measure(pd, img, pdm::MeasureParts::all);
  EXPECT_NEAR(m.mass[0], 1, 1e-15);
  EXPECT_NEAR(m.mass[1], 3, 1e-15);
  EXPECT_NEAR(m.second_moment[1], 3.0 / 6, 1e-15);  // 3 ∫_{[-1/2,1/2]^2} |x|²
  ASSERT_EQ(m.facet_mass.size(), 1u);
  EXPECT_NEAR(m.facet_mass[0], 2, 1e-15);  // on the pixel edge: mean of 1 and 3
  // Shift the boundary: w_0 > w_1 moves it right by (w0 - w1)/2 for unit spacing.
  pd.set_weights(std::vector<double>{0.2, 0});
  pd.update();
  const auto m2 = pdm::measure(pd, img);
  EXPECT_NEAR(m2.mass[0], 1 + 0.1 * 3, 1e-14);
  EXPECT_NEAR(m2.facet_mass[0], 3, 1e-15);
}

TEST(ImageDensity, ExactAgainstBruteForceClipping) {
  const auto img = random_image(13, 9, 1);
  pdm::PointList<2> q = pdm_test::random_sites<2>(40, 2);
  for (auto& p : q) p = P2(13 * p[0], 9 * p[1]);
  pdm::PowerDiagram<2> pd(img.rectangle(), q, pdm_test::random_weights(40, 0.5, 3));
  expect_exact_against_brute_force(pd, img, 0);
  // Facets: compare with Liang-Barsky clipping of the facet segment.
  const auto m = pdm::measure(pd, img, pdm::MeasureParts::all);
  int checked = 0;
  for (std::size_t k = 0; k < pd.facets().size(); ++k) {
    const auto& f = pd.facets()[k];
    const auto [poly, labels] = pd.cell_polygon(f.i);
    for (std::size_t e = 0; e < poly.size(); ++e) {
      if (labels[e] != f.j) continue;
      const SegMoments s = brute_segment(img, poly[e], poly[(e + 1) % poly.size()]);
      EXPECT_NEAR(m.facet_mass[k], s.mass, 1e-12) << "facet " << k;
      if (s.mass > 1e-9) {
        const P2 b = s.moment / s.mass;
        EXPECT_LT((m.facet_centroid[k] - b).norm(), 1e-10) << "facet " << k;
        const Eigen::Matrix2d cov = s.second - s.mass * b * b.transpose();
        EXPECT_LT((m.facet_covariance[k] - cov).cwiseAbs().maxCoeff(), 1e-10) << "facet " << k;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 60);
}

TEST(ImageDensity, FacetIntegralsToTheOrderAsked) {
  // The walk integrates facets only as far as the parts ask (A_ij^ρ; b_ij^ρ;
  // the covariance): every lower part is the same as in the full measure, and
  // the facet masses alone still match the brute force.
  const auto img = random_image(12, 10, 41);
  pdm::PointList<2> q = pdm_test::random_sites<2>(50, 42);
  for (auto& p : q) p = P2(12 * p[0], 10 * p[1]);
  pdm::PowerDiagram<2> pd(img.rectangle(), q, pdm_test::random_weights(50, 0.4, 43));
  const auto all = pdm::measure(pd, img, pdm::MeasureParts::all);
  const auto masses = pdm::measure(pd, img, pdm::capacity_parts);
  const auto moments = pdm::measure(pd, img, pdm::MeasureParts::mass | pdm::MeasureParts::facet_moments);
  ASSERT_EQ(masses.facet_mass.size(), pd.facets().size());
  EXPECT_TRUE(masses.facet_centroid.empty() && masses.facet_covariance.empty());
  EXPECT_TRUE(moments.facet_covariance.empty());
  int checked = 0;
  for (std::size_t k = 0; k < pd.facets().size(); ++k) {
    EXPECT_EQ(masses.facet_mass[k], all.facet_mass[k]) << "facet " << k;
    EXPECT_EQ(moments.facet_mass[k], all.facet_mass[k]) << "facet " << k;
    if (all.facet_mass[k] > 0) {
      EXPECT_EQ(moments.facet_centroid[k], all.facet_centroid[k]) << "facet " << k;
    }
    const auto& f = pd.facets()[k];
    const auto [poly, labels] = pd.cell_polygon(f.i);
    for (std::size_t e = 0; e < poly.size(); ++e) {
      if (labels[e] != f.j) continue;
      EXPECT_NEAR(masses.facet_mass[k], brute_segment(img, poly[e], poly[(e + 1) % poly.size()]).mass, 1e-12);
      ++checked;
    }
  }
  EXPECT_GT(checked, 80);
  for (Index i = 0; i < pd.size(); ++i) EXPECT_EQ(masses.mass[i], all.mass[i]) << "cell " << i;
}

TEST(ImageDensity, ExactOnAnOffsetImageWithOblongPixels) {
  // Far from the origin, pixels 0.7 x 1.3: integration relative to each site.
  const auto img = random_image(11, 7, 21).placed(P2(100, -50), P2(100 + 11 * 0.7, -50 + 7 * 1.3));
  pdm::PointList<2> q = pdm_test::random_sites<2>(30, 22);
  for (auto& p : q) p = P2(100 + 11 * 0.7 * p[0], -50 + 7 * 1.3 * p[1]);
  pdm::PowerDiagram<2> pd(img.rectangle(), q, pdm_test::random_weights(30, 0.3, 23));
  expect_exact_against_brute_force(pd, img, 0);
}

TEST(ImageDensity, SpatialCellPolygonsAreTheCellsInSpatialOrder) {
  // The image integration reads cells by slot (position in spatial_order()):
  // the same polygons, labels and sites as cell_polygon(i), hidden cells empty.
  pdm::PointList<2> q = pdm_test::random_sites<2>(200, 31);
  std::vector<double> w = pdm_test::random_weights(200, 0.02, 32);
  w[7] = -0.05;  // hidden
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q, w);
  ASSERT_TRUE(pd.is_hidden(7));
  std::vector<P2> poly;
  std::vector<Index> labels;
  P2 site;
  for (Index k = 0; k < pd.size(); ++k) {
    const Index i = pd.spatial_order()[std::size_t(k)];
    EXPECT_EQ(pd.spatial_rank()[std::size_t(i)], k);
    pd.spatial_cell_polygon(k, site, poly, labels);
    const auto [expect_poly, expect_labels] = pd.cell_polygon(i);
    EXPECT_EQ(site, pd.site(i)) << "slot " << k;
    ASSERT_EQ(poly.size(), expect_poly.size()) << "slot " << k;
    EXPECT_EQ(labels, expect_labels) << "slot " << k;
    for (std::size_t e = 0; e < poly.size(); ++e) EXPECT_EQ(poly[e], expect_poly[e]) << "slot " << k;
    EXPECT_EQ(poly.empty(), pd.is_hidden(i)) << "slot " << k;
  }
}

TEST(ImageDensity, SegmentOnAPixelLineOfAnInexactGridTakesTheMean) {
  // Pixels 1/3 wide (not a binary fraction), coordinates relative to an
  // origin off the grid: the pixel lookup multiplies by 3 and may name either
  // side of the line; a segment on the line still takes the mean of both.
  pdm::ImageDensity img(3, 1, {1, 5, 2}, P2(0, 0), P2(1, 1));
  for (const P2& origin : {P2(0.05, 0.1), P2(0.3, 0.7), P2(0.9, 0.35)}) {
    const pdm::detail::ImageGrid grid{img, false, origin};
    for (long line : {1L, 2L}) {
      const double x = grid.line(0, line);
      const std::vector<P2> poly = {P2(x - 0.1, 0.2 - origin[1]), P2(x, 0.2 - origin[1]), P2(x, 0.7 - origin[1])};
      pdm::detail::BoundaryIntegrator integrator;
      integrator.start(grid, poly);
      pdm::SegmentIntegrals up, down;
      integrator.edge(grid, poly[1], poly[2], &up);
      integrator.edge(grid, poly[2], poly[1], &down);
      const double mean = 0.5 * (img.pixel(0, int(line) - 1) + img.pixel(0, int(line)));
      EXPECT_NEAR(up.mass, 0.5 * mean, 1e-15) << "line " << line;
      EXPECT_NEAR(down.mass, 0.5 * mean, 1e-15) << "line " << line;
    }
  }
}

TEST(ImageDensity, AgreesWithSupersampling) {
  const auto img = random_image(8, 8, 4, 0.3);
  pdm::PointList<2> q = pdm_test::random_sites<2>(12, 5);
  for (auto& p : q) p *= 8;
  pdm::PowerDiagram<2> pd(img.rectangle(), q);
  const auto m = pdm::measure(pd, img);
  const int s = 200;  // samples per pixel side
  std::vector<double> mass(pd.size(), 0);
  for (int a = 0; a < 8 * s; ++a)
    for (int b = 0; b < 8 * s; ++b) {
      const P2 x((a + 0.5) / s, (b + 0.5) / s);
      Index best = 0;
      double pw = 1e300;
      for (Index i = 0; i < pd.size(); ++i) {
        const double d = (x - pd.site(i)).squaredNorm() - pd.weight(i);
        if (d < pw) pw = d, best = i;
      }
      mass[best] += img.value(x) / (s * s);
    }
  for (Index i = 0; i < pd.size(); ++i) EXPECT_NEAR(m.mass[i], mass[i], 0.02) << "cell " << i;
}

TEST(ImageDensity, BoxLargerThanTheImageAndZeroMassCells) {
  // The image covers [0,6]x[0,4] inside the domain [-2,8]x[-1,5]; most of it is zero.
  std::vector<double> v(24, 0.0);
  v[7] = 2;
  v[8] = 1;
  const pdm::ImageDensity img(6, 4, v);
  pdm::PointList<2> q = pdm_test::random_sites<2>(30, 6);
  for (auto& p : q) p = P2(-2 + 10 * p[0], -1 + 6 * p[1]);
  pdm::PowerDiagram<2> pd(pdm::Box<2>(P2(-2, -1), P2(8, 5)), q);
  expect_exact_against_brute_force(pd, img, 0);
  const auto m = pdm::measure(pd, img);
  EXPECT_NEAR(m.total_mass(), img.total_mass(), 1e-13);
  EXPECT_FALSE(m.zero_mass.empty());
  for (Index i : m.zero_mass) {
    EXPECT_EQ(m.mass[i], 0);
    EXPECT_TRUE(std::isnan(m.centroid[i][0]));
  }
  for (Index i = 0; i < pd.size(); ++i) EXPECT_TRUE(std::isfinite(m.mass[i]));
}

TEST(ImageDensity, PeriodicDomainTilesTheImage) {
  const auto img = random_image(10, 6, 7, 0.1).placed(P2(0, 0), P2(2, 1.2));
  pdm::PointList<2> q = pdm_test::random_sites<2>(25, 8, 0, 1, 0);
  for (auto& p : q) p = P2(2 * p[0], 1.2 * p[1]);
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(P2(0, 0), P2(2, 1.2)), q, pdm_test::random_weights(25, 0.01, 9));
  expect_exact_against_brute_force(pd, img, 1);
  EXPECT_NEAR(pdm::measure(pd, img).total_mass(), img.total_mass(), 1e-13);
  // The image must be the periodic box.
  pdm::PowerDiagram<2> other(pdm::PeriodicBox<2>(P2(0, 0), P2(2, 1)), pdm_test::random_sites<2>(5, 10));
  EXPECT_THROW(pdm::measure(other, img), pdm::invalid_input);
}

TEST(ImageDensity, UniformImageGivesTheComplexsOwnMeasures) {
  const pdm::ImageDensity img(7, 5, std::vector<double>(35, 1.0));
  pdm::PointList<2> q = pdm_test::random_sites<2>(30, 11);
  for (auto& p : q) p = P2(7 * p[0], 5 * p[1]);
  pdm::PowerDiagram<2> pd(img.rectangle(), q, pdm_test::random_weights(30, 0.3, 12));
  const auto m = pdm::measure(pd, img, pdm::MeasureParts::all);
  const auto u = pdm::measure(pd, pdm::Uniform{}, pdm::MeasureParts::all);
  for (Index i = 0; i < pd.size(); ++i) {
    EXPECT_NEAR(m.mass[i], u.mass[i], 1e-12);
    if (u.mass[i] > 0) {
      EXPECT_LT((m.centroid[i] - u.centroid[i]).norm(), 1e-11);
      EXPECT_NEAR(m.second_moment[i], u.second_moment[i], 1e-11);
    }
  }
  for (std::size_t k = 0; k < u.facet_mass.size(); ++k) {
    EXPECT_NEAR(m.facet_mass[k], u.facet_mass[k], 1e-12);
    if (u.facet_mass[k] > 1e-9) {
      EXPECT_LT((m.facet_centroid[k] - u.facet_centroid[k]).norm(), 1e-10);
      EXPECT_LT((m.facet_covariance[k] - u.facet_covariance[k]).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
}

// ------------------------------------------------------------------ loading
namespace {
std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("pdm_test_image_" + std::to_string(::getpid()) + "_" + name);
}
}  // namespace

TEST(ImageLoading, GreyPgmColourPpmPngAndInversion) {
  // 3 x 2 binary PGM: rows top to bottom.
  const auto pgm = temp_file("a.pgm");
  {
    std::ofstream f(pgm, std::ios::binary);
    f << "P5\n3 2\n255\n";
    const unsigned char px[6] = {0, 51, 255, 102, 153, 204};
    f.write(reinterpret_cast<const char*>(px), 6);
  }
  const auto img = pdm::load_image_density(pgm.string());
  EXPECT_EQ(img.width(), 3);
  EXPECT_EQ(img.height(), 2);
  EXPECT_DOUBLE_EQ(img.pixel(0, 1), 0.2);
  EXPECT_DOUBLE_EQ(img.value(P2(2.5, 1.5)), 1.0);  // top-right pixel, 255
  EXPECT_DOUBLE_EQ(img.value(P2(0.5, 0.5)), 0.4);  // bottom-left pixel, 102
  pdm::ImageLoadOptions inv;
  inv.invert = true;
  EXPECT_DOUBLE_EQ(pdm::load_image_density(pgm.string(), inv).pixel(0, 0), 1.0);  // dark is dense

  // Colour PPM: luma 0.299 R + 0.587 G + 0.114 B.
  const auto ppm = temp_file("b.ppm");
  {
    std::ofstream f(ppm, std::ios::binary);
    f << "P6\n2 1\n255\n";
    const unsigned char px[6] = {255, 0, 0, 0, 0, 255};
    f.write(reinterpret_cast<const char*>(px), 6);
  }
  const auto colour = pdm::load_image_density(ppm.string());
  EXPECT_NEAR(colour.pixel(0, 0), 0.299, 1e-12);
  EXPECT_NEAR(colour.pixel(0, 1), 0.114, 1e-12);

  // PNG (lossless, RGBA: alpha ignored) and JPEG (lossy: roughly).
  const auto png = temp_file("c.png");
  const unsigned char rgba[8] = {0, 255, 0, 7, 255, 255, 255, 255};
  ASSERT_TRUE(stbi_write_png(png.string().c_str(), 2, 1, 4, rgba, 8));
  const auto p = pdm::load_image_density(png.string());
  EXPECT_NEAR(p.pixel(0, 0), 0.587, 1e-12);
  EXPECT_NEAR(p.pixel(0, 1), 1.0, 1e-12);
  const auto jpg = temp_file("d.jpg");
  std::vector<unsigned char> grey(16 * 16, 128);
  ASSERT_TRUE(stbi_write_jpg(jpg.string().c_str(), 16, 16, 1, grey.data(), 95));
  EXPECT_NEAR(pdm::load_image_density(jpg.string()).pixel(8, 8), 128.0 / 255, 0.02);

  for (const auto& f : {pgm, ppm, png, jpg}) std::filesystem::remove(f);
}

TEST(ImageLoading, UnreadableFilesNameTheFile) {
  const auto bad = temp_file("bad.png");
  {
    std::ofstream f(bad);
    f << "not an image";
  }
  for (const std::string& path : {bad.string(), std::string("/nonexistent/pdm.png")}) {
    try {
      pdm::load_image_density(path);
      ADD_FAILURE() << path;
    } catch (const pdm::io_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove(bad);
}
