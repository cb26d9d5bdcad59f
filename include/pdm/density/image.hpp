#pragma once
// ImageDensity: a non-negative piecewise-constant density on a pixel grid
// (zero pixels allowed), integrated EXACTLY over every clipped cell of a 2D
// complex (3.4.4): V_i^ρ, b_i^ρ, ∫ρ|x - q_i|², and along every facet A_ij^ρ,
// b_ij^ρ and the facet covariance.
//
// Placement. The image covers the rectangle [lower, upper] (default
// [0, width] x [0, height]); pixel (row r, column c), row 0 being the TOP row
// of the image as stored in files, covers
//   x ∈ [x0 + c sx, x0 + (c+1) sx],  y ∈ [y1 - (r+1) sy, y1 - r sy],
// with sx = (x1 - x0)/width, sy = (y1 - y0)/height: y points up, so the picture
// appears upright in a y-up plot, and pixel (0, 0) is the top-left one.
// Outside the rectangle ρ = 0; on a periodic domain the rectangle must be the
// periodic box and the image tiles the plane.
//
// Exact integration. Each cell (a convex polygon, cell_polygon(i)) is cut into
// horizontal pixel bands; within a band the piece is a convex polygon whose
// lower and upper chains are linear between breakpoints (its vertices and the
// pixel columns). On every such interval the integrands (U - L), x(U - L),
// (U² - L²)/2 and x²(U - L) + (U³ - L³)/3 are polynomials of degree <= 3 in x,
// so Simpson's rule is exact. Facets are split where they cross pixel edges.
// Cost per cell: O(pixels covered + bands · vertices + facet length in pixels).
// A facet lying exactly on a pixel edge takes the mean of the two pixels.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "pdm/density/cell_geometry.hpp"
#include "pdm/density/measures.hpp"
#include "pdm/domain/box.hpp"

namespace pdm {

class ImageDensity {
 public:
  static constexpr int dimension = 2;
  using Scalar = double;
  using Point = Vec<2>;

  /// `values` row-major, width * height, row 0 = top row; on [0, width] x [0, height].
  ImageDensity(int width, int height, std::vector<double> values)
      : ImageDensity(width, height, std::move(values), Point(0, 0), Point(width, height)) {}
  ImageDensity(int width, int height, std::vector<double> values, const Point& lower, const Point& upper)
      : width_(width), height_(height), values_(std::move(values)), lower_(lower), upper_(upper) {
    if (width <= 0 || height <= 0)
      throw invalid_input("ImageDensity: size " + std::to_string(width) + " x " + std::to_string(height) +
                          " is empty");
    if (values_.size() != std::size_t(width) * std::size_t(height))
      throw invalid_input("ImageDensity: " + std::to_string(values_.size()) + " values for " + std::to_string(width) +
                          " x " + std::to_string(height) + " pixels");
    for (std::size_t k = 0; k < values_.size(); ++k)
      if (!std::isfinite(values_[k]) || values_[k] < 0)
        throw invalid_input("ImageDensity: pixel (row " + std::to_string(k / width) + ", column " +
                            std::to_string(k % width) + ") has value " + std::to_string(values_[k]) +
                            "; densities must be finite and non-negative");
    (void)Box<2>(lower, upper);  // validates the rectangle
    pixel_ = Point((upper[0] - lower[0]) / width, (upper[1] - lower[1]) / height);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  const Point& lower() const { return lower_; }
  const Point& upper() const { return upper_; }
  const Point& pixel_size() const { return pixel_; }
  Box<2> rectangle() const { return Box<2>(lower_, upper_); }
  const std::vector<double>& values() const { return values_; }
  /// ρ of pixel (row, column), row 0 at the top.
  double pixel(int row, int column) const { return values_[std::size_t(row) * width_ + column]; }
  /// The same pixels placed on another rectangle.
  ImageDensity placed(const Point& lower, const Point& upper) const {
    return ImageDensity(width_, height_, values_, lower, upper);
  }
  /// ∫ρ over the rectangle: Σ pixels · pixel area.
  double total_mass() const {
    double s = 0;
    for (double v : values_) s += v;
    return s * pixel_[0] * pixel_[1];
  }
  /// Point value: the pixel containing x (0 outside the rectangle).
  double value(const Point& x) const {
    if (!(x[0] >= lower_[0] && x[0] <= upper_[0] && x[1] >= lower_[1] && x[1] <= upper_[1])) return 0;
    const int c = std::min(width_ - 1, int((x[0] - lower_[0]) / pixel_[0]));
    const int b = std::min(height_ - 1, int((x[1] - lower_[1]) / pixel_[1]));
    return pixel(height_ - 1 - b, c);
  }
  /// ρ on grid cell (band b from the bottom, column c), wrapping when `periodic`.
  double band_value(long b, long c, bool periodic) const {
    if (periodic) {
      b = ((b % height_) + height_) % height_;
      c = ((c % width_) + width_) % width_;
    } else if (b < 0 || b >= height_ || c < 0 || c >= width_) {
      return 0;
    }
    return values_[std::size_t(height_ - 1 - b) * width_ + std::size_t(c)];
  }

 private:
  int width_, height_;
  std::vector<double> values_;
  Point lower_, upper_, pixel_;
};

/// Integrals of ρ over a convex polygon, relative to an origin o.
struct PolygonIntegrals {
  double mass = 0;
  Vec<2> moment = Vec<2>::Zero();  ///< ∫ρ (x - o)
  double second = 0;               ///< ∫ρ |x - o|²
};

/// Integrals of ρ along a segment, relative to an origin o.
struct SegmentIntegrals {
  double mass = 0;
  Vec<2> moment = Vec<2>::Zero();         ///< ∫ρ (x - o)
  Mat<2> second = Mat<2>::Zero();         ///< ∫ρ (x - o)(x - o)^T
};

namespace detail {

struct ImageGrid {
  const ImageDensity& image;
  bool periodic;
  Vec<2> origin;  // o, subtracted from every coordinate
  // Grid line k along axis a, relative to o.
  double line(int axis, long k) const { return image.lower()[axis] + k * image.pixel_size()[axis] - origin[axis]; }
  long cell_of(int axis, double relative) const {
    return long(std::floor((relative + origin[axis] - image.lower()[axis]) / image.pixel_size()[axis]));
  }
  long count(int axis) const { return axis == 0 ? image.width() : image.height(); }
};

/// Clips a convex polygon to y >= y0 (keep_above) or y <= y0.
inline void clip_y(const std::vector<Vec<2>>& in, double y0, bool keep_above, std::vector<Vec<2>>& out) {
  out.clear();
  const std::size_t m = in.size();
  for (std::size_t k = 0; k < m; ++k) {
    const Vec<2>& a = in[k];
    const Vec<2>& b = in[(k + 1) % m];
    const bool ia = keep_above ? a[1] >= y0 : a[1] <= y0;
    const bool ib = keep_above ? b[1] >= y0 : b[1] <= y0;
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double t = (y0 - a[1]) / (b[1] - a[1]);
      out.push_back(Vec<2>(a[0] + t * (b[0] - a[0]), y0));
    }
  }
}

/// Work buffers of integrate_polygon, reused across cells.
struct PolygonScratch {
  std::vector<Vec<2>> above, band, lower, upper;
};

/// Exact integrals of the image over the convex polygon `poly` (coordinates
/// relative to grid.origin, either orientation).
inline PolygonIntegrals integrate_polygon(const ImageGrid& grid, const std::vector<Vec<2>>& poly,
                                          PolygonScratch& scratch) {
  PolygonIntegrals out;
  if (poly.size() < 3) return out;
  double ymin = poly[0][1], ymax = poly[0][1];
  for (const auto& p : poly) ymin = std::min(ymin, p[1]), ymax = std::max(ymax, p[1]);
  long b0 = grid.cell_of(1, ymin), b1 = grid.cell_of(1, ymax);
  if (!grid.periodic) b0 = std::max(b0, 0L), b1 = std::min(b1, grid.count(1) - 1);
  auto& [above, band, lower, upper] = scratch;
  for (long b = b0; b <= b1; ++b) {
    const double ya = grid.line(1, b), yb = grid.line(1, b + 1);
    clip_y(poly, ya, true, above);
    clip_y(above, yb, false, band);
    if (band.size() < 3) continue;
    // Lower and upper chains, by increasing x, between the extreme vertices.
    const std::size_t m = band.size();
    std::size_t left = 0, right = 0;
    for (std::size_t k = 1; k < m; ++k) {
      if (band[k][0] < band[left][0] || (band[k][0] == band[left][0] && band[k][1] < band[left][1])) left = k;
      if (band[k][0] > band[right][0] || (band[k][0] == band[right][0] && band[k][1] > band[right][1])) right = k;
    }
    const double xmin = band[left][0], xmax = band[right][0];
    if (!(xmax > xmin)) continue;
    // Orientation decides which way round is the lower chain.
    double area2 = 0;
    for (std::size_t k = 0; k < m; ++k) area2 += band[k][0] * band[(k + 1) % m][1] - band[(k + 1) % m][0] * band[k][1];
    if (area2 == 0) continue;
    const int step_lower = area2 > 0 ? 1 : int(m) - 1;  // counter-clockwise: left -> right along the bottom
    lower.clear();
    upper.clear();
    for (std::size_t k = left;; k = (k + step_lower) % m) {
      lower.push_back(band[k]);
      if (k == right) break;
    }
    for (std::size_t k = left;; k = (k + m - step_lower) % m) {
      upper.push_back(band[k]);
      if (k == right) break;
    }
    double xs = xmin, xe = xmax;
    if (!grid.periodic) {
      xs = std::max(xs, grid.line(0, 0));
      xe = std::min(xe, grid.line(0, grid.count(0)));
    }
    if (!(xe > xs)) continue;
    // Sweep the breakpoints: chain vertices and column lines. Between two
    // breakpoints both chains are straight: l(x), u(x) from their end values.
    std::size_t il = 0, iu = 0;
    struct Line {
      double x0, y0, slope;
      double at(double x) const { return y0 + (x - x0) * slope; }
    };
    auto line_of = [](const std::vector<Vec<2>>& chain, std::size_t k) {
      const Vec<2>& p = chain[k];
      const Vec<2>& q = chain[k + 1];
      const double dx = q[0] - p[0];
      if (!(dx > 0)) return Line{p[0], 0.5 * (p[1] + q[1]), 0.0};
      return Line{p[0], p[1], (q[1] - p[1]) / dx};
    };
    Line ll = line_of(lower, 0), lu = line_of(upper, 0);
    long c = grid.cell_of(0, xs);
    double xa = xs;
    constexpr double third = 1.0 / 3;
    while (xa < xe) {
      if (il + 2 < lower.size() && lower[il + 1][0] <= xa) {
        while (il + 2 < lower.size() && lower[il + 1][0] <= xa) ++il;
        ll = line_of(lower, il);
      }
      if (iu + 2 < upper.size() && upper[iu + 1][0] <= xa) {
        while (iu + 2 < upper.size() && upper[iu + 1][0] <= xa) ++iu;
        lu = line_of(upper, iu);
      }
      while (grid.line(0, c + 1) <= xa) ++c;
      while (grid.line(0, c) > xa) --c;
      const double xb = std::min({xe, lower[il + 1][0], upper[iu + 1][0], grid.line(0, c + 1)});
      if (!(xb > xa)) break;  // cannot happen: both chains end at x = xmax >= xe
      const double rho = grid.image.band_value(b, c, grid.periodic);
      if (rho != 0) {
        // Simpson on [xa, xb], exact for the cubics; l and u are linear, so
        // their midpoint values are the means of the end values.
        const double la = ll.at(xa), lb = ll.at(xb), ua = lu.at(xa), ub = lu.at(xb);
        const double xs3[3] = {xa, 0.5 * (xa + xb), xb}, ls[3] = {la, 0.5 * (la + lb), lb},
                     us[3] = {ua, 0.5 * (ua + ub), ub}, ws[3] = {1, 4, 1};
        double fm = 0, fx = 0, fy = 0, fr = 0;
        for (int k = 0; k < 3; ++k) {
          const double x = xs3[k], l = ls[k], u = us[k], d = u - l;
          fm += ws[k] * d;
          fx += ws[k] * x * d;
          fy += ws[k] * (u * u - l * l);
          fr += ws[k] * (x * x * d + (u * u * u - l * l * l) * third);
        }
        const double k = rho * (xb - xa) / 6;
        out.mass += k * fm;
        out.moment += k * Vec<2>(fx, 0.5 * fy);
        out.second += k * fr;
      }
      xa = xb;
    }
  }
  return out;
}

/// ρ at a point of a facet piece inside grid cell (b, c); a piece lying on a
/// grid line takes the mean of the two grid cells it separates.
inline double segment_value(const ImageGrid& grid, const Vec<2>& a, const Vec<2>& d, const Vec<2>& mid) {
  const long c = grid.cell_of(0, mid[0]), b = grid.cell_of(1, mid[1]);
  const double v = grid.image.band_value(b, c, grid.periodic);
  if (d[0] == 0 && grid.line(0, c) == a[0])  // on a vertical grid line
    return 0.5 * (v + grid.image.band_value(b, c - 1, grid.periodic));
  if (d[1] == 0 && grid.line(1, b) == a[1])  // on a horizontal grid line
    return 0.5 * (v + grid.image.band_value(b - 1, c, grid.periodic));
  return v;
}

/// Exact integrals of the image along the segment a -> b (relative coordinates).
inline SegmentIntegrals integrate_segment(const ImageGrid& grid, const Vec<2>& a, const Vec<2>& b,
                                          std::vector<double>& ts) {
  SegmentIntegrals out;
  const Vec<2> d = b - a;
  const double len = d.norm();
  if (!(len > 0)) return out;
  ts.clear();
  ts.push_back(0);
  ts.push_back(1);
  for (int axis = 0; axis < 2; ++axis) {
    if (d[axis] == 0) continue;
    const double lo = std::min(a[axis], b[axis]), hi = std::max(a[axis], b[axis]);
    for (long k = grid.cell_of(axis, lo) + 1; grid.line(axis, k) < hi; ++k) {
      const double t = (grid.line(axis, k) - a[axis]) / d[axis];
      if (t > 0 && t < 1) ts.push_back(t);
    }
  }
  std::sort(ts.begin(), ts.end());
  for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
    const double t0 = ts[k], t1 = ts[k + 1];
    if (!(t1 > t0)) continue;
    const Vec<2> mid = a + 0.5 * (t0 + t1) * d;
    const double rho = segment_value(grid, a, d, mid);
    if (rho == 0) continue;
    const double l = rho * len * (t1 - t0);
    const Vec<2> piece = (t1 - t0) * d;
    out.mass += l;
    out.moment += l * mid;
    out.second += l * (mid * mid.transpose() + piece * piece.transpose() / 12);
  }
  return out;
}

template <class C>
bool image_domain_check(const C& c, const ImageDensity& image) {
  if constexpr (requires { c.domain(); }) {
    return std::visit(
        [&](const auto& d) {
          using Dom = std::decay_t<decltype(d)>;
          if constexpr (requires { d.clip_cell_measures(Vec<2>(), std::vector<Vec<2>>(), std::vector<Index>()); }) {
            throw invalid_input("measure(ImageDensity): non-convex domains are not supported (clip to a box or a "
                                "convex polygon)");
            return false;
          } else if constexpr (Dom::is_periodic) {
            const double tol = 1e-9 * (image.upper() - image.lower()).norm();
            if ((Vec<2>(d.lower()) - image.lower()).norm() > tol || (Vec<2>(d.upper()) - image.upper()).norm() > tol)
              throw invalid_input("measure(ImageDensity): on a periodic domain the image must cover the periodic box "
                                  "exactly (image " + to_string(image.lower()) + " - " + to_string(image.upper()) +
                                  ", box " + to_string(Vec<2>(d.lower())) + " - " + to_string(Vec<2>(d.upper())) + ")");
            return true;
          } else {
            return false;
          }
        },
        c.domain());
  } else {
    return false;
  }
}

}  // namespace detail

/// Exact measures of an image density on a 2D complex with polygonal cells.
template <PolygonalCells C>
DensityMeasures<2, double> measure(const C& c, const ImageDensity& image, MeasureParts parts = MeasureParts::standard) {
  using Point = Vec<2>;
  DensityMeasures<2, double> m;
  const Index n = c.size();
  const auto facets = c.facets();
  m.resize(n, Index(facets.size()), parts);
  parts = m.parts;
  const bool periodic = detail::image_domain_check(c, image);
  const bool moments = has(parts, MeasureParts::moments), want_facets = has(parts, MeasureParts::facets),
             facet_moments = has(parts, MeasureParts::facet_moments),
             covariance = has(parts, MeasureParts::facet_covariance);
  std::optional<FacetLocator<2, double>> locate;
  if (want_facets) locate.emplace(c);
  if (facet_moments) std::fill(m.facet_centroid.begin(), m.facet_centroid.end(), Point::Zero());
  struct Scratch {
    std::vector<Point> poly;
    std::vector<Index> labels;
    detail::PolygonScratch polygon;
    std::vector<double> ts;
  };
  // chunks of cells: one task per cell costs more in scheduling than small cells in integration
  detail::for_each_cell<Scratch>(c, 64, [&](Index i, Scratch& s) {
    if (c.is_hidden(i)) return;
    const Point qi = c.site(i);
    auto& [poly, labels, polygon, ts] = s;
    c.cell_polygon(i, poly, labels);
    for (auto& p : poly) p -= qi;
    const detail::ImageGrid grid{image, periodic, qi};
    const PolygonIntegrals cell = detail::integrate_polygon(grid, poly, polygon);
    m.mass[i] = cell.mass;
    if (moments && cell.mass > 0) {
      m.centroid[i] = qi + cell.moment / cell.mass;
      m.second_moment[i] = cell.second;
    }
    if (!want_facets) return;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const auto hit = locate->locate_extended(c, i, labels[k]);
      if (hit.facet < 0 || !hit.owner) continue;  // ∂Ω, or integrated by the owner
      const SegmentIntegrals seg = detail::integrate_segment(grid, poly[k], poly[(k + 1) % poly.size()], ts);
      m.facet_mass[hit.facet] += seg.mass;
      if (facet_moments) m.facet_centroid[hit.facet] += seg.moment;  // ∫ρ(x - q_i), finished below
      if (covariance) m.facet_covariance[hit.facet] += seg.second;
    }
  });
  if (facet_moments) {
    // Raw moments about the owner's site -> centroids, covariances about them.
    for (std::size_t k = 0; k < facets.size(); ++k) {
      const double a = m.facet_mass[k];
      const Point raw = m.facet_centroid[k];
      if (!(a > 0) || !is_finite(raw)) {
        m.facet_centroid[k] = Point::Constant(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      const Point y = raw / a;
      m.facet_centroid[k] = Point(c.site(facets[k].i)) + y;
      if (covariance) m.facet_covariance[k] -= a * y * y.transpose();
    }
  }
  m.collect_zero_mass();
  return m;
}

}  // namespace pdm
