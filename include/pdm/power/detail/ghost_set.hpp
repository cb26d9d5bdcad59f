#ifndef PDM_POWER_DETAIL_GHOST_SET_HPP
#define PDM_POWER_DETAIL_GHOST_SET_HPP
// The points of a PowerDiagram's extended triangulation: the sites (in the
// diagram's internal, Morton, order) followed by the ghosts that clip their
// cells to the domain. A ghost is a mirror image of a site across a bounding
// hyperplane, a translated copy of a site (periodic box), or one of four far
// frame points (2D) that fix the triangulation's convex hull.
#include <cstddef>
#include <vector>

#include "pdm/core/large_vector.hpp"
#include "pdm/core/types.hpp"
#include "pdm/domain/halfspace.hpp"

namespace pdm::detail {

enum class GhostKind : signed char {
  mirror,         ///< a site reflected across one of the domain's halfspaces()
  periodic_copy,  ///< a site translated by a multiple of the period
  frame,          ///< 2D: a far corner of the triangulation's convex hull
};

template <int D, class Scalar>
struct GhostSet {
  using Point = Vec<D, Scalar>;

  // every point: sites first (internal indices 0..n-1), then the ghosts
  LargeVector<Point> points;
  LargeVector<Scalar> weights;
  /// The real site a point stands for: itself for a site, the copied site for
  /// a periodic copy, -1 for a mirror or frame point (a facet on ∂Ω).
  std::vector<Index> origin;
  /// The site whose weight the point carries (a frame point: itself, weight 0).
  std::vector<Index> source;
  // per ghost (point n + k)
  std::vector<GhostKind> kind;
  std::vector<int> plane;   ///< a mirror's hyperplane in the domain's halfspaces()
  PointList<D, Scalar> shift;  ///< a periodic copy's translation
  bool framed = false;         ///< 2D: the frame points are in

  Index sites() const { return Index(points.size() - kind.size()); }
  bool is_site(Index g) const { return g < sites(); }
  const GhostKind& kind_of(Index g) const { return kind[std::size_t(g - sites())]; }

  /// Only the sites, site k at sites[order[k]] with weights[order[k]].
  template <class Sites, class Weights>
  void assign_sites(const Sites& q, const Weights& w, const std::vector<Index>& order) {
    const std::size_t n = order.size();
    points.resize(n);
    weights.resize(n);
    origin.resize(n);
    source.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      points[k] = q[std::size_t(order[k])];
      weights[k] = w[std::size_t(order[k])];
      origin[k] = source[k] = Index(k);
    }
    kind.clear();
    plane.clear();
    shift.clear();
    framed = false;
  }
  /// The mirror of site `site` across hyperplane `p`.
  void add_mirror(const Point& x, Index site, int p) { add(x, site, -1, GhostKind::mirror, p, Point::Zero()); }
  /// The copy of site `site` at its position + t.
  void add_copy(const Point& x, Index site, const Point& t) { add(x, site, site, GhostKind::periodic_copy, -1, t); }
  /// 2D: four points 8 times the box [lo, hi]'s size away from its centre.
  /// They never own anything near Ω, so they change no measure.
  void add_frame(const Point& lo, const Point& hi)
    requires(D == 2)
  {
    const Point c = (lo + hi) / 2;
    const Scalar r = Scalar(8) * (hi - lo).maxCoeff();
    for (const Point& corner : {Point(-1, -1), Point(1, -1), Point(1, 1), Point(-1, 1)}) {
      const Index g = Index(points.size());
      add(c + r * corner, 0, -1, GhostKind::frame, -1, Point::Zero());
      source[std::size_t(g)] = g;  // its own weight, 0
      weights[std::size_t(g)] = 0;
    }
    framed = true;
  }
  /// Every ghost's weight from its source (after new site weights).
  void copy_weights() {
    for (std::size_t g = std::size_t(sites()); g < points.size(); ++g) weights[g] = weights[std::size_t(source[g])];
  }
  /// Every mirror and copy to where its (moved) site now puts it.
  void follow_sites(const std::vector<HalfSpace<D, Scalar>>& planes) {
    const std::size_t n = std::size_t(sites());
    for (std::size_t g = n; g < points.size(); ++g) {
      const std::size_t k = g - n;
      const Point& p = points[std::size_t(source[g])];
      if (kind[k] == GhostKind::mirror)
        points[g] = planes[std::size_t(plane[k])].reflect(p);
      else if (kind[k] == GhostKind::periodic_copy)
        points[g] = p + shift[k];
    }
  }

 private:
  void add(const Point& x, Index from, Index stands_for, GhostKind k, int p, const Point& t) {
    kind.push_back(k);
    plane.push_back(p);
    shift.push_back(t);
    points.push_back(x);
    weights.push_back(weights[std::size_t(from)]);
    origin.push_back(stands_for);
    source.push_back(from);
  }
};

}  // namespace pdm::detail

#endif  // PDM_POWER_DETAIL_GHOST_SET_HPP
