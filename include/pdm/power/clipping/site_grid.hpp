#ifndef PDM_POWER_CLIPPING_SITE_GRID_HPP
#define PDM_POWER_CLIPPING_SITE_GRID_HPP
// A uniform grid of the sites of a 3D power diagram over the domain's
// bounding box (or periodic box), for the nearest-first neighbour search of
// the clipping construction: the sites of each grid cell contiguous (counting
// sort, so in index order within a cell), with their positions and weights,
// and rings of grid cells around a site with the radius they are certain to
// cover. On a torus the rings run on in the universal cover: a grid cell
// beyond the box is a periodic image, reported with its integer shift.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/core/types.hpp"

namespace pdm::clipping {

class SiteGrid {
 public:
  using Vec3 = Vec<3, double>;
  struct Entry {
    Vec3 q;
    double w;
    Index id;
  };

  /// Sites q (weights w) in [lower, lower + extent]; about `per_cell` per
  /// grid cell. Coinciding sites are invalid_input.
  void build(std::span<const Vec3> q, std::span<const double> w, const Vec3& lower, const Vec3& extent,
             bool periodic, double per_cell = 2.0) {
    periodic_ = periodic;
    lower_ = lower;
    const Index n = Index(q.size());
    const double side = std::cbrt(extent.prod() * per_cell / double(std::max<Index>(n, 1)));
    for (int k = 0; k < 3; ++k) {
      resolution_[k] = int(std::clamp(std::floor(extent[k] / side), 1.0, 1024.0));
      cell_size_[k] = extent[k] / resolution_[k];
    }
    const std::size_t cells = std::size_t(resolution_[0]) * std::size_t(resolution_[1]) * std::size_t(resolution_[2]);
    start_.assign(cells + 1, 0);
    cell_of_site_.resize(std::size_t(n));
    for (Index i = 0; i < n; ++i) {
      const Index c = flat(cell_of(q[std::size_t(i)]));
      cell_of_site_[std::size_t(i)] = c;
      ++start_[std::size_t(c) + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    entries_.resize(std::size_t(n));
    std::vector<Index> fill(start_.begin(), start_.end() - 1);
    max_weight_ = -std::numeric_limits<double>::infinity();
    cell_max_weight_.assign(cells, -std::numeric_limits<double>::infinity());
    for (Index i = 0; i < n; ++i) {
      const std::size_t c = std::size_t(cell_of_site_[std::size_t(i)]);
      entries_[std::size_t(fill[c]++)] = {q[std::size_t(i)], w[std::size_t(i)], i};
      max_weight_ = std::max(max_weight_, w[std::size_t(i)]);
      cell_max_weight_[c] = std::max(cell_max_weight_[c], w[std::size_t(i)]);
    }
    build_offsets();
    for (std::size_t c = 0; c < cells; ++c)
      for (Index a = start_[c]; a < start_[c + 1]; ++a)
        for (Index b = a + 1; b < start_[c + 1]; ++b)
          if (entries_[std::size_t(a)].q == entries_[std::size_t(b)].q)
            throw invalid_input("ClippedPowerDiagram: sites " + std::to_string(entries_[std::size_t(a)].id) + " and " +
                                std::to_string(entries_[std::size_t(b)].id) + " coincide at " +
                                to_string(entries_[std::size_t(a)].q));
  }

  /// The grid cells at Chebyshev distance <= offset_reach from a cell, as
  /// offsets sorted by a lower bound on the distance between a point of the
  /// centre cell and a point of the offset cell (voro++'s search order).
  struct Offset {
    std::array<std::int16_t, 3> o;
    double lower_bound;
  };
  static constexpr int offset_reach = 8;
  std::span<const Offset> offsets() const { return offsets_; }

  /// Squared distance from x to grid cell c + o (of the universal cover on a torus).
  double squared_distance_to(const std::array<int, 3>& c, const std::array<std::int16_t, 3>& o, const Vec3& x) const {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double lo = lower_[k] + double(c[k] + o[k]) * cell_size_[k], hi = lo + cell_size_[k];
      const double gap = std::max({lo - x[k], x[k] - hi, 0.0});
      d2 += gap * gap;
    }
    return d2;
  }
  /// Grid cell c + o as a cell of the grid and the periodic image it lies in;
  /// false off the grid (no torus).
  bool resolve(const std::array<int, 3>& c, const std::array<std::int16_t, 3>& o, Index& cell,
               std::array<std::int16_t, 3>& image) const {
    std::array<int, 3> t;
    for (int k = 0; k < 3; ++k) {
      t[k] = c[k] + o[k];
      image[k] = 0;
      if (t[k] >= 0 && t[k] < resolution_[k]) continue;
      if (!periodic_) return false;
      const int m = int(std::floor(double(t[k]) / resolution_[k]));
      image[k] = std::int16_t(m);
      t[k] -= m * resolution_[k];
    }
    cell = flat(t);
    return true;
  }
  /// Whether the offsets reach every grid cell (off a torus, from any cell).
  bool offsets_cover_grid() const {
    return !periodic_ && std::max({resolution_[0], resolution_[1], resolution_[2]}) <= offset_reach + 1;
  }

  std::array<int, 3> cell_of(const Vec3& x) const {
    std::array<int, 3> c;
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp(int(std::floor((x[k] - lower_[k]) / cell_size_[k])), 0, resolution_[k] - 1);
    return c;
  }
  Index flat(const std::array<int, 3>& c) const {
    return (Index(c[2]) * resolution_[1] + c[1]) * resolution_[0] + c[0];
  }
  std::span<const Entry> entries() const { return entries_; }
  std::span<const Entry> entries_of(Index cell) const {
    return std::span<const Entry>(entries_).subspan(std::size_t(start_[std::size_t(cell)]),
                                                    std::size_t(start_[std::size_t(cell) + 1] - start_[std::size_t(cell)]));
  }
  double max_weight() const { return max_weight_; }
  /// The largest weight in one grid cell (-∞ when it is empty).
  double max_weight_of(Index cell) const { return cell_max_weight_[std::size_t(cell)]; }

  /// Every grid cell at Chebyshev distance exactly r from `centre`:
  /// visit(cell, image), image the integer periodic shift (0 off a torus;
  /// cells off the grid are skipped there).
  template <class Visit>
  void for_each_in_ring(const std::array<int, 3>& centre, int r, Visit&& visit) const {
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy) {
        const bool face = std::abs(dz) == r || std::abs(dy) == r;
        for (int dx = -r; dx <= r; dx += (face || r == 0) ? 1 : 2 * r) {
          std::array<int, 3> c{centre[0] + dx, centre[1] + dy, centre[2] + dz};
          std::array<std::int16_t, 3> image{0, 0, 0};
          bool inside = true;
          for (int k = 0; k < 3; ++k) {
            if (c[k] >= 0 && c[k] < resolution_[k]) continue;
            if (!periodic_) {
              inside = false;
              break;
            }
            const int m = int(std::floor(double(c[k]) / resolution_[k]));
            image[k] = std::int16_t(m);
            c[k] -= m * resolution_[k];
          }
          if (inside) visit(flat(c), image);
        }
      }
  }

  /// A radius that the rings 0..r around `centre` cover for a site at x: every
  /// site outside them is at least this far from x (+∞ when they cover the
  /// whole grid off a torus). Shrunk by 1e-9 of a grid cell for the rounding
  /// of cell_of.
  double covered_radius(const std::array<int, 3>& centre, const Vec3& x, int r) const {
    double radius = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      if (periodic_ || centre[k] - r > 0)
        radius = std::min(radius, x[k] - (lower_[k] + double(centre[k] - r) * cell_size_[k]));
      if (periodic_ || centre[k] + r < resolution_[k] - 1)
        radius = std::min(radius, lower_[k] + double(centre[k] + r + 1) * cell_size_[k] - x[k]);
    }
    return radius - 1e-9 * cell_size_.maxCoeff();
  }

 private:
  void build_offsets() {
    offsets_.clear();
    const int r = offset_reach;
    for (int z = -r; z <= r; ++z)
      for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x) {
          const std::array<int, 3> o{x, y, z};
          double d2 = 0;
          for (int k = 0; k < 3; ++k) {
            const double gap = double(std::max(0, std::abs(o[k]) - 1)) * cell_size_[k];
            d2 += gap * gap;
          }
          offsets_.push_back({{std::int16_t(x), std::int16_t(y), std::int16_t(z)}, std::sqrt(d2)});
        }
    std::stable_sort(offsets_.begin(), offsets_.end(),
                     [](const Offset& a, const Offset& b) { return a.lower_bound < b.lower_bound; });
    // the reach of the table: every cell beyond it is at least this far
    reach_bound_ = double(r) * cell_size_.minCoeff();
  }

 public:
  /// Every site outside the offset table is at least this far from a site of the centre cell.
  double reach_bound() const { return reach_bound_; }

 private:
  std::vector<Offset> offsets_;
  double reach_bound_ = 0;
  bool periodic_ = false;
  Vec3 lower_ = Vec3::Zero(), cell_size_ = Vec3::Ones();
  std::array<int, 3> resolution_{1, 1, 1};
  std::vector<Index> start_, cell_of_site_;
  std::vector<Entry> entries_;
  std::vector<double> cell_max_weight_;
  double max_weight_ = 0;
};

}  // namespace pdm::clipping

#endif  // PDM_POWER_CLIPPING_SITE_GRID_HPP
