#ifndef PDM_DENSITY_IMAGE_HPP
#define PDM_DENSITY_IMAGE_HPP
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
// Exact integration (BoundaryIntegrator). By Green's theorem each cell
// integral is a line integral over the cell's boundary (a convex polygon,
// cell_polygon(i)) of an x-antiderivative of ρ, ρx, ρy, ρ|x|²; in each pixel
// band these antiderivatives are prefix sums over the pixel columns plus a
// polynomial inside the pixel. Split where it crosses pixel edges, every
// boundary piece lies in one pixel, where the integrands are polynomials of
// degree <= 3 in the edge parameter, integrated in closed form. Facets are
// integrated in the same walk. Cost per cell: O(pixels of its bounding box +
// boundary length in pixels).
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
#include "pdm/domain/visit.hpp"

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
  Vec<2> offset = origin - image.lower();                         // o - lower
  Vec<2> inverse = image.pixel_size().cwiseInverse();  // pixels per unit length
  // Grid line k along axis a, relative to o.
  double line(int axis, long k) const { return image.lower()[axis] + k * image.pixel_size()[axis] - origin[axis]; }
  // The grid cell containing `relative` (a multiplication, not a division:
  // near a grid line it may name either side, which every caller allows).
  long cell_of(int axis, double relative) const {
    const double v = (relative + offset[axis]) * inverse[axis];
    const long k = long(v);  // floor, inline (std::floor is a library call without SSE4.1)
    return k - long(double(k) > v);
  }
  long count(int axis) const { return axis == 0 ? image.width() : image.height(); }
};

/// Exact integrals of the image over a convex cell by Green's theorem,
/// ∫_P g dA = ∮_∂P G dy with ∂G/∂x = g, for g = ρ, ρx, ρy, ρ|x|² (coordinates
/// relative to grid.origin). In pixel band b the x-antiderivatives
/// G_k(x) = ∫ρ s^k ds (k = 0, 1, 2) are prefix sums over the columns of the
/// cell's bounding box plus a polynomial term inside the pixel; along a
/// boundary piece within one pixel, G_0, G_1, y G_0 and G_2 + y² G_0 are
/// polynomials of degree <= 3 in the edge parameter, integrated in closed form
/// (the means of x^a y^b over a segment from its midpoint and extent). The
/// walk also integrates the facets asked for, to the order asked for.
class BoundaryIntegrator {
 public:
  /// What edge() integrates along a facet: ∫ρ; also ∫ρ(x - o); also ∫ρ(x - o)(x - o)^T.
  enum class SegmentParts { mass, moment, second };

  /// Starts a cell: the band antiderivatives over the bounding box of `poly`.
  void start(const ImageGrid& grid, const std::vector<Vec<2>>& poly,
             SegmentParts segment_parts = SegmentParts::second) {
    cell_ = PolygonIntegrals{};
    segment_parts_ = segment_parts;
    double xmin = poly[0][0], xmax = poly[0][0], ymin = poly[0][1], ymax = poly[0][1];
    double area2 = 0;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Vec<2>& p = poly[k];
      const Vec<2>& q = poly[(k + 1) % poly.size()];
      xmin = std::min(xmin, p[0]), xmax = std::max(xmax, p[0]);
      ymin = std::min(ymin, p[1]), ymax = std::max(ymax, p[1]);
      area2 += p[0] * q[1] - q[0] * p[1];
    }
    sign_ = area2 < 0 ? -1 : 1;
    b0_ = grid.cell_of(1, ymin), b1_ = grid.cell_of(1, ymax);
    c0_ = grid.cell_of(0, xmin), c1_ = grid.cell_of(0, xmax);
    if (!grid.periodic) {
      b0_ = std::max(b0_, 0L), b1_ = std::min(b1_, grid.count(1) - 1);
      c0_ = std::max(c0_, 0L), c1_ = std::min(c1_, grid.count(0) - 1);
    }
    columns_ = c1_ >= c0_ ? c1_ - c0_ + 1 : 0;
    if (b1_ < b0_) columns_ = 0;
    if (columns_ == 0) return;
    // powers of the column lines, X, X², X³, and each column's ∫ s^k ds (k = 0, 1, 2)
    lines_.resize(3 * std::size_t(columns_ + 1));
    spans_.resize(3 * std::size_t(columns_));
    for (long j = 0; j <= columns_; ++j) {
      const double x = grid.line(0, c0_ + j);
      lines_[3 * j] = x, lines_[3 * j + 1] = x * x, lines_[3 * j + 2] = x * x * x;
      if (j == 0) continue;
      const double* x0 = &lines_[3 * (j - 1)];
      const double* x1 = x0 + 3;
      spans_[3 * (j - 1)] = x1[0] - x0[0];
      spans_[3 * (j - 1) + 1] = (x1[1] - x0[1]) / 2;
      spans_[3 * (j - 1) + 2] = (x1[2] - x0[2]) / 3;
    }
    const std::size_t stride = 3 * std::size_t(columns_ + 1);
    prefix_.resize(std::size_t(b1_ - b0_ + 1) * stride);
    rho_.resize(std::size_t(b1_ - b0_ + 1) * std::size_t(columns_));
    for (long b = b0_; b <= b1_; ++b) {
      double* s = &prefix_[std::size_t(b - b0_) * stride];
      double* r = &rho_[std::size_t(b - b0_) * columns_];
      for (long j = 0; j < columns_; ++j) r[j] = grid.image.band_value(b, c0_ + j, grid.periodic);
      s[0] = s[1] = s[2] = 0;
      for (long j = 0; j < columns_; ++j) {
        const double v = r[j];
        s[3 * j + 3] = s[3 * j] + v * spans_[3 * j];
        s[3 * j + 4] = s[3 * j + 1] + v * spans_[3 * j + 1];
        s[3 * j + 5] = s[3 * j + 2] + v * spans_[3 * j + 2];
      }
    }
  }

  /// Adds the edge a -> b of the cell; with `segment`, also its integrals
  /// along the edge, to the order start() was given (ρ on a pixel edge: the
  /// mean of the two pixels).
  void edge(const ImageGrid& grid, const Vec<2>& a, const Vec<2>& b, SegmentIntegrals* segment) {
    const Vec<2> d = b - a;
    const bool green = d[1] != 0 && columns_ > 0;
    if (!green && !segment) return;
    // the parameters t in (0, 1) where the edge crosses grid lines, per axis
    // in increasing order and ended by 1, then walked through as one merged
    // sequence
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<double>& ts = ts_[axis];
      ts.clear();
      if (d[axis] != 0) {
        const double per = 1 / d[axis];
        if (d[axis] > 0) {
          for (long k = grid.cell_of(axis, a[axis]); grid.line(axis, k) < b[axis]; ++k) {
            const double t = (grid.line(axis, k) - a[axis]) * per;
            if (t > 0 && t < 1) ts.push_back(t);
          }
        } else {
          for (long k = grid.cell_of(axis, a[axis]) + 1; grid.line(axis, k) > b[axis]; --k) {
            const double t = (grid.line(axis, k) - a[axis]) * per;
            if (t > 0 && t < 1) ts.push_back(t);
          }
        }
      }
      ts.push_back(1);  // a sentinel
    }
    const double len = segment ? d.norm() : 0;
    std::size_t next[2] = {0, 0};
    for (double t0 = 0; t0 < 1;) {
      const double tx = ts_[0][next[0]], ty = ts_[1][next[1]];
      const double t1 = std::min(tx, ty);  // 1 once both are used up
      if (tx == t1 && next[0] + 1 < ts_[0].size()) ++next[0];
      if (ty == t1 && next[1] + 1 < ts_[1].size()) ++next[1];
      if (!(t1 > t0)) continue;  // two lines crossed at the same point
      const double dt = t1 - t0;
      const Vec<2> piece = dt * d, mid = a + (t0 + 0.5 * dt) * d;
      t0 = t1;
      const long band = grid.cell_of(1, mid[1]), column = grid.cell_of(0, mid[0]);  // the piece's pixel
      if (green) add_green(band, column, mid, piece);
      if (!segment) continue;
      const double rho = segment_value(grid, a, d, band, column);
      if (rho == 0) continue;
      const double l = rho * len * dt;
      segment->mass += l;
      if (segment_parts_ == SegmentParts::mass) continue;
      segment->moment += l * mid;
      if (segment_parts_ == SegmentParts::second)
        segment->second += l * (mid * mid.transpose() + piece * piece.transpose() / 12);
    }
  }

  /// The cell's integrals, once every edge was added.
  PolygonIntegrals cell() const {
    PolygonIntegrals out = cell_;
    out.mass *= sign_, out.moment *= sign_, out.second *= sign_;
    return out;
  }

 private:
  /// ρ of grid cell (band, column): from the bounding box's copy when inside it.
  double value(const ImageGrid& grid, long band, long column) const {
    if (band >= b0_ && band <= b1_ && column >= c0_ && column < c0_ + columns_)
      return rho_[std::size_t(band - b0_) * std::size_t(columns_) + std::size_t(column - c0_)];
    return grid.image.band_value(band, column, grid.periodic);
  }
  /// ρ on the piece of the edge a + t d inside grid cell (b, c) (the cell of
  /// its midpoint); a piece lying on a grid line takes the mean of the two grid
  /// cells it separates.
  double segment_value(const ImageGrid& grid, const Vec<2>& a, const Vec<2>& d, long b, long c) const {
    const double v = value(grid, b, c);
    if (d[0] == 0) {  // on a vertical grid line?
      if (grid.line(0, c) == a[0]) return 0.5 * (v + value(grid, b, c - 1));
      if (grid.line(0, c + 1) == a[0]) return 0.5 * (v + value(grid, b, c + 1));
    }
    if (d[1] == 0) {  // on a horizontal grid line?
      if (grid.line(1, b) == a[1]) return 0.5 * (v + value(grid, b - 1, c));
      if (grid.line(1, b + 1) == a[1]) return 0.5 * (v + value(grid, b + 1, c));
    }
    return v;
  }

  // ∫ G dy over one piece inside one pixel, G_k = S_k + v (x^{k+1} - X^{k+1})/(k+1)
  // in column j of band b: dy times the means E[.] over the piece, with
  // x = m_x + u Δx, y = m_y + u Δy, u uniform on [-1/2, 1/2] (E[u²] = 1/12).
  void add_green(long b, long column, const Vec<2>& mid, const Vec<2>& piece) {
    if (b < b0_ || b > b1_) return;  // outside the image: ρ = 0, G = 0
    const long j = column - c0_;
    if (j < 0) return;  // left of the bounding box: G = 0
    const double* s = &prefix_[std::size_t(b - b0_) * 3 * std::size_t(columns_ + 1)];
    const double mx = mid[0], my = mid[1], dx = piece[0], dy = piece[1];
    const double ey2 = my * my + dy * dy / 12;  // E[y²]
    const long at = std::min(j, columns_);      // right of the box: G = S at its right edge
    const double S0 = s[3 * at], S1 = s[3 * at + 1], S2 = s[3 * at + 2];
    double g0 = S0, g1 = S1, gy = S0 * my, g2 = S2 + S0 * ey2;
    if (j < columns_) {
      const double v = rho_[std::size_t(b - b0_) * std::size_t(columns_) + std::size_t(j)];
      const double X = lines_[3 * j], X2 = lines_[3 * j + 1], X3 = lines_[3 * j + 2];
      const double dx2 = dx * dx;
      const double ex2 = mx * mx + dx2 / 12, ex3 = mx * (mx * mx + dx2 / 4);  // E[x²], E[x³]
      const double exy = mx * my + dx * dy / 12, exy2 = mx * ey2 + my * dx * dy / 6;  // E[xy], E[xy²]
      g0 += v * (mx - X);
      g1 += v * (ex2 - X2) / 2;
      gy += v * (exy - X * my);
      g2 += v * ((ex3 - X3) / 3 + exy2 - X * ey2);
    }
    cell_.mass += dy * g0;
    cell_.moment += dy * Vec<2>(g1, gy);
    cell_.second += dy * g2;
  }

  PolygonIntegrals cell_;
  SegmentParts segment_parts_ = SegmentParts::second;
  int sign_ = 1;
  long b0_ = 0, b1_ = -1, c0_ = 0, c1_ = -1, columns_ = 0;
  std::vector<double> lines_;   // X_j, X_j², X_j³ for the column lines c0 .. c1 + 1
  std::vector<double> spans_;   // per column: ∫ s^k ds over it, k = 0, 1, 2
  std::vector<double> prefix_;  // per band: G_0, G_1, G_2 at each column line
  std::vector<double> rho_;     // per band: ρ of each column
  std::vector<double> ts_[2];   // edge(): the grid lines crossed, per axis
};

template <class C>
bool image_domain_check(const C& c, const ImageDensity& image) {
  if constexpr (ComplexWithDomain<C>) {
    return visit_domain(c.domain(), [&](const auto& d) {
      using Dom = std::decay_t<decltype(d)>;
      if constexpr (!Dom::is_convex) {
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
    });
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
    detail::BoundaryIntegrator integrator;
  };
  // chunks of cells: one task per cell costs more in scheduling than small cells in integration
  detail::for_each_cell<Scratch>(c, 64, [&](Index i, Index slot, Scratch& s) {
    auto& [poly, labels, integrator] = s;
    Point qi;
    if constexpr (SpatialPolygonalCells<C>) {
      c.spatial_cell_polygon(slot, qi, poly, labels);  // reads the diagram sequentially
    } else {
      if (c.is_hidden(i)) return;
      qi = c.site(i);
      c.cell_polygon(i, poly, labels);
    }
    if (poly.size() < 3) return;
    for (auto& p : poly) p -= qi;
    const detail::ImageGrid grid{image, periodic, qi};
    integrator.start(grid, poly, covariance      ? detail::BoundaryIntegrator::SegmentParts::second
                                 : facet_moments ? detail::BoundaryIntegrator::SegmentParts::moment
                                                 : detail::BoundaryIntegrator::SegmentParts::mass);
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Index facet = want_facets ? locate->owned_extended(c, slot, labels[k]) : -1;
      const bool owned = facet >= 0;  // else ∂Ω, or integrated by the owner
      SegmentIntegrals seg;
      integrator.edge(grid, poly[k], poly[(k + 1) % poly.size()], owned ? &seg : nullptr);
      if (!owned) continue;
      m.facet_mass[facet] += seg.mass;
      if (facet_moments) m.facet_centroid[facet] += seg.moment;  // ∫ρ(x - q_i), finished below
      if (covariance) m.facet_covariance[facet] += seg.second;
    }
    const PolygonIntegrals cell = integrator.cell();
    m.mass[i] = cell.mass;
    if (moments && cell.mass > 0) {
      m.centroid[i] = qi + cell.moment / cell.mass;
      m.second_moment[i] = cell.second;
    }
  });
  if (facet_moments) {
    // Raw moments about the owner's site -> centroids, covariances about them.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, facets.size(), 16384), [&](const auto& r) {
      for (std::size_t k = r.begin(); k != r.end(); ++k) {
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
    });
  }
  m.collect_zero_mass();
  return m;
}

}  // namespace pdm

#endif  // PDM_DENSITY_IMAGE_HPP
