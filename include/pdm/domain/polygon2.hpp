#ifndef PDM_DOMAIN_POLYGON2_HPP
#define PDM_DOMAIN_POLYGON2_HPP
// Polygon2: a non-convex polygon with holes in R^2 (closed set), the domain
// Ω of a PowerDiagram<2> that is not convex.
//
// A PowerDiagram<2> first clips every cell to the bounding box of Ω (exact
// mirror ghosts across halfspaces(), which are the box's), then calls
// clip_cell_measures on each box-clipped convex cell: the cell is intersected
// with Ω by Boost.Geometry and the measures V_i, ∫x, ∫|x-q_i|², the facet
// pieces A_ij and the boundary part V_i ∩ ∂Ω are summed over the edges of the
// pieces (a cell may split into several pieces and may contain holes).
// Cells whose bounding box meets no edge of Ω (found with an R-tree) skip the
// boolean: they are entirely inside (measured as they are) or outside.
// GCC 12 reports a false -Wmaybe-uninitialized inside Boost.Geometry's rescale
// policy (get_rescale_policy 'factor') wherever a boolean is inlined, also into
// other headers' functions: the warning is located in Boost's header, so the
// pragma must be in force where that header is read.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <boost/geometry/policies/robustness/no_rescale_policy.hpp>
#include <boost/version.hpp>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>
#include <fstream>
#include <istream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "pdm/core/types.hpp"
#include "pdm/domain/halfspace.hpp"
#include "pdm/io/text.hpp"

// GCC 12 reports a false -Wmaybe-uninitialized inside Boost.Geometry's rescale
// policy (boostorg/geometry: get_rescale_policy 'factor') wherever a boolean is
// inlined; the pragma covers the call sites in this header only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace pdm {

namespace detail {
/// a ∩ b -> out without the integer rescaling that Boost.Geometry < 1.79 applies
/// by default: it snaps output vertices to a grid of about 1e-7 of the inputs'
/// extent, far from "exact up to rounding". Boost 1.79 made no-rescaling the
/// default and 1.84 removed rescaling.
template <class G1, class G2, class Out>
void exact_intersection(const G1& a, const G2& b, Out& out) {
#if BOOST_VERSION < 107700
  using Strategy = typename boost::geometry::strategy::relate::services::default_strategy<G1, G2>::type;
  boost::geometry::dispatch::intersection<G1, G2>::apply(a, b, boost::geometry::detail::no_rescale_policy(), out,
                                                         Strategy());
#else
#if BOOST_VERSION < 108400 && !defined(BOOST_GEOMETRY_NO_ROBUSTNESS)
#error "pdm::Polygon2 needs Boost.Geometry without rescaling: define BOOST_GEOMETRY_NO_ROBUSTNESS"
#endif
  boost::geometry::intersection(a, b, out);
#endif
}
}  // namespace detail

/// A piece of a cell's boundary on the facet shared with site `label`.
struct Polygon2Segment {
  Index label = 0;      ///< the neighbouring site (index < number of sites)
  double length = 0;    ///< A_ij contribution
  Vec<2> moment = Vec<2>::Zero();  ///< ∫ x along the piece
};

/// Measures of (convex cell) ∩ Ω, returned by Polygon2::clip_cell_measures.
struct Polygon2CellMeasures {
  double area = 0;                              ///< V_i
  Vec<2> moment = Vec<2>::Zero();               ///< ∫_{V_i} x
  double second_moment = 0;                     ///< ∫_{V_i} |x - q_i|²
  double boundary_length = 0;                   ///< |V_i ∩ ∂Ω|
  Vec<2> boundary_moment = Vec<2>::Zero();      ///< ∫_{V_i ∩ ∂Ω} x
  Vec<2> boundary_normal = Vec<2>::Zero();      ///< ∫_{V_i ∩ ∂Ω} n (outward)
  std::vector<Polygon2Segment> segments;        ///< one per neighbour label, pieces merged
  int pieces = 0;                               ///< connected components of the clipped cell
  int holes = 0;                                ///< holes inside those components
};

class Polygon2 {
 public:
  static constexpr int dimension = 2;
  static constexpr bool is_periodic = false;
  static constexpr bool is_convex = false;  ///< cells are finished by clip_cell_measures
  using Scalar = double;
  using Point = Vec<2>;
  using Ring = std::vector<Point>;

  /// Rings: the outer boundary first, then the holes; any orientation (they
  /// are normalised: outer counter-clockwise, holes clockwise), closing point
  /// optional, consecutive duplicate points dropped. Throws invalid_input,
  /// naming the ring, for a ring with fewer than 3 distinct points, a
  /// non-finite coordinate, a self-intersection or spike, zero area, a hole
  /// not inside the outer ring, or overlapping holes.
  explicit Polygon2(std::vector<Ring> rings) : Polygon2(std::move(rings), {}, "Polygon2: ") {}

  /// Reads the text format: one `x y` per line, rings separated by one or more
  /// blank lines, outer ring first; lines starting with `#` are comments.
  /// Throws io_error for an unreadable file or a line that is not `x y`
  /// (naming the line), invalid_input for an invalid polygon (naming the ring
  /// and its lines).
  static Polygon2 read(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw io_error("Polygon2: cannot open '" + path + "'");
    return parse(in, path);
  }
  /// As read(), from a stream; `source` names it in messages.
  static Polygon2 parse(std::istream& in, const std::string& source = "<stream>") {
    std::vector<Ring> rings;
    std::vector<std::pair<long, long>> lines;
    std::string line;
    long number = 0;
    bool in_ring = false;
    while (std::getline(in, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      const auto first = line.find_first_not_of(" \t");
      if (first == std::string::npos) {
        in_ring = false;
        continue;
      }
      if (line[first] == '#') continue;
      const auto fields = io::split_whitespace(line);
      if (fields.size() != 2)
        throw io_error("Polygon2 " + source + " line " + std::to_string(number) + ": expected two numbers 'x y', got " +
                       (fields.size() < 2 ? "one" : "more") + ": '" + line + "'");
      double xy[2];
      for (int k = 0; k < 2; ++k)
        if (!io::parse_double(fields[k], xy[k]))
          throw io_error("Polygon2 " + source + " line " + std::to_string(number) + ": '" + line +
                         "' is not a pair of numbers 'x y'");
      if (!std::isfinite(xy[0]) || !std::isfinite(xy[1]))
        throw io_error("Polygon2 " + source + " line " + std::to_string(number) + ": non-finite coordinate in '" +
                       line + "'");
      if (!in_ring) {
        rings.emplace_back();
        lines.push_back({number, number});
        in_ring = true;
      }
      rings.back().push_back(Point(xy[0], xy[1]));
      lines.back().second = number;
    }
    if (in.bad()) throw io_error("Polygon2 " + source + ": read error after line " + std::to_string(number));
    if (rings.empty()) throw io_error("Polygon2 " + source + ": no rings (the file has no 'x y' lines)");
    return Polygon2(std::move(rings), std::move(lines), "Polygon2 " + source + ": ");
  }

  // ---- Domain ---------------------------------------------------------------
  /// Closed: points on ∂Ω are contained.
  bool contains(const Point& x) const {
    if (!(x.array() >= lower_.array()).all() || !(x.array() <= upper_.array()).all()) return false;
    const int gx = std::clamp(int((x[0] - lower_[0]) / cell_[0]), 0, grid_ - 1);
    const int gy = std::clamp(int((x[1] - lower_[1]) / cell_[1]), 0, grid_ - 1);
    const char s = grid_state_[std::size_t(gy) * grid_ + gx];
    if (s == inside) return true;
    if (s == outside) return false;
    return boost::geometry::covered_by(bpoint(x), polygon_);
  }
  double volume() const { return area_; }
  const Point& lower() const { return lower_; }
  const Point& upper() const { return upper_; }
  /// The bounding box's four half-planes (-x, +x, -y, +y, as Box): the
  /// PowerDiagram clips to it exactly before clip_cell_measures.
  std::vector<HalfSpace<2>> halfspaces() const {
    return {{Point(-1, 0), -lower_[0]}, {Point(1, 0), upper_[0]}, {Point(0, -1), -lower_[1]}, {Point(0, 1), upper_[1]}};
  }
  /// The normalised rings (outer counter-clockwise, holes clockwise, open).
  const std::vector<Ring>& rings() const { return rings_; }
  /// Perimeter |∂Ω|, holes included.
  double boundary_length() const {
    double s = 0;
    for (const auto& e : edges_) s += (e.second - e.first).norm();
    return s;
  }

  /// (cell ∩ Ω) for a convex counter-clockwise cell `poly` of site q already
  /// clipped to the bounding box; labels[k] is the site across the edge from
  /// vertex k to vertex k+1, or < 0 for an edge on the box (a mirror ghost).
  /// An edge of the result that lies on an edge of Ω is boundary; otherwise it
  /// lies on a cell edge and is a facet piece of that edge's label (or
  /// boundary if the label is a ghost).
  Polygon2CellMeasures clip_cell_measures(const Point& q, const std::vector<Point>& poly,
                                          const std::vector<Index>& labels) const {
    namespace bg = boost::geometry;
    Polygon2CellMeasures m;
    // Snap to the box (mirror bisectors are on it up to rounding) and drop
    // duplicate vertices, keeping the label of the edge that survives.
    std::vector<Point> p;
    std::vector<Index> lab;
    p.reserve(poly.size());
    lab.reserve(poly.size());
    for (std::size_t k = 0; k < poly.size(); ++k) {
      Point v = poly[k];
      for (int a = 0; a < 2; ++a) {
        if (std::abs(v[a] - lower_[a]) <= snap_tol_ || v[a] < lower_[a]) v[a] = lower_[a];
        if (std::abs(v[a] - upper_[a]) <= snap_tol_ || v[a] > upper_[a]) v[a] = upper_[a];
      }
      if (!p.empty() && (v - p.back()).norm() <= snap_tol_) {
        lab.back() = labels[k];
        continue;
      }
      p.push_back(v);
      lab.push_back(labels[k]);
    }
    while (p.size() > 1 && (p.back() - p.front()).norm() <= snap_tol_) {
      p.pop_back();
      lab.pop_back();
    }
    if (p.size() < 3) return m;

    Point lo = p[0], hi = p[0];
    for (const auto& v : p) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    const BBox query(bpoint(lo - Point::Constant(tol_)), bpoint(hi + Point::Constant(tol_)));
    std::vector<std::size_t> near;
    for (auto it = rtree_.qbegin(boost::geometry::index::intersects(query)); it != rtree_.qend(); ++it)
      near.push_back(it->second);

    if (near.empty()) {  // ∂Ω does not meet the cell: all inside or all outside
      Point c = Point::Zero();
      for (const auto& v : p) c += v;
      if (!contains(c / double(p.size()))) return m;
      m.pieces = 1;
      for (std::size_t k = 0; k < p.size(); ++k) {
        const Point &a = p[k], &b = p[(k + 1) % p.size()];
        add_edge(m, q, a, b, lab[k] < 0 ? -1 : lab[k]);
      }
      return m;
    }

    BPolygon cell;
    for (const auto& v : p) cell.outer().push_back(bpoint(v));
    cell.outer().push_back(bpoint(p.front()));
    bg::correct(cell);
    BMultiPolygon out;
    if (nonempty(cell)) detail::exact_intersection(cell, polygon_, out);

    // Split points: the cell's and the nearby domain edges' vertices.
    std::vector<Point> cuts(p.begin(), p.end());
    for (std::size_t s : near) cuts.push_back(edges_[s].first), cuts.push_back(edges_[s].second);
    std::vector<double> ts;
    auto emit = [&](const Point& a, const Point& b) {
      Index label = -1;
      bool on_domain = false;
      for (std::size_t s : near)
        if (on_segment(a, edges_[s]) && on_segment(b, edges_[s])) {
          on_domain = true;
          break;
        }
      if (!on_domain)
        for (std::size_t k = 0; k < p.size(); ++k) {
          const std::pair<Point, Point> e(p[k], p[(k + 1) % p.size()]);
          if (on_segment(a, e) && on_segment(b, e)) {
            label = lab[k] < 0 ? -1 : lab[k];
            break;
          }
        }
      add_edge(m, q, a, b, label);
    };
    for (const auto& piece : out) {
      ++m.pieces;
      m.holes += int(piece.inners().size());
      auto ring_edges = [&](const BRing& r) {
        for (std::size_t k = 0; k + 1 < r.size(); ++k) {
          const Point a(bg::get<0>(r[k]), bg::get<1>(r[k])), b(bg::get<0>(r[k + 1]), bg::get<1>(r[k + 1]));
          const Point d = b - a;
          const double len2 = d.squaredNorm();
          if (len2 == 0) continue;
          ts.clear();
          for (const auto& c : cuts) {
            const double t = (c - a).dot(d) / len2;
            if (t <= 0 || t >= 1) continue;
            const double l = std::sqrt(len2);
            if ((a + t * d - c).norm() > tol_ || t * l <= tol_ || (1 - t) * l <= tol_) continue;
            ts.push_back(t);
          }
          std::sort(ts.begin(), ts.end());
          const double len = std::sqrt(len2);
          Point prev = a;
          double t_prev = 0;
          for (double t : ts) {
            if ((t - t_prev) * len <= tol_) continue;  // coincident cuts: no zero-length pieces
            const Point c = a + t * d;
            emit(prev, c);
            prev = c;
            t_prev = t;
          }
          emit(prev, b);
        }
      };
      ring_edges(piece.outer());
      for (const auto& inner : piece.inners()) ring_edges(inner);
    }
    return m;
  }

 private:
  using BPoint = boost::geometry::model::point<double, 2, boost::geometry::cs::cartesian>;
  using BBox = boost::geometry::model::box<BPoint>;
  using BPolygon = boost::geometry::model::polygon<BPoint, false, true>;  // CCW outer, closed
  using BRing = typename BPolygon::ring_type;
  using BMultiPolygon = boost::geometry::model::multi_polygon<BPolygon>;
  using RTree = boost::geometry::index::rtree<std::pair<BBox, std::size_t>, boost::geometry::index::quadratic<16>>;
  static constexpr char boundary = 0, inside = 1, outside = 2;

  static BPoint bpoint(const Point& x) { return BPoint(x[0], x[1]); }
  /// Guards every Boost.Geometry call on two geometries: Boost's rescale policy
  /// leaves its factor unset when both inputs are empty, and GCC 12 warns
  /// (-Wmaybe-uninitialized, also through precompiled headers, where the
  /// pragma above is lost) unless it can see that one of them is not.
  template <class G>
  static bool nonempty(const G& g) {
    return !boost::geometry::is_empty(g);
  }

  Polygon2(std::vector<Ring> rings, std::vector<std::pair<long, long>> lines, const std::string& prefix) {
    namespace bg = boost::geometry;
    auto name = [&](std::size_t k) {
      std::string s = "ring " + std::to_string(k) + (k == 0 ? " (outer" : " (hole " + std::to_string(k));
      if (k < lines.size()) s += ", lines " + std::to_string(lines[k].first) + "-" + std::to_string(lines[k].second);
      return s + ")";
    };
    if (rings.empty()) throw invalid_input(prefix + "no rings");
    std::vector<BPolygon> solid;
    for (std::size_t k = 0; k < rings.size(); ++k) {
      Ring& r = rings[k];
      for (std::size_t v = 0; v < r.size(); ++v)
        if (!is_finite(r[v]))
          throw invalid_input(prefix + name(k) + ": point " + std::to_string(v) + " has a non-finite coordinate");
      Ring clean;
      for (const auto& v : r)
        if (clean.empty() || v != clean.back()) clean.push_back(v);
      while (clean.size() > 1 && clean.back() == clean.front()) clean.pop_back();
      if (clean.size() < 3)
        throw invalid_input(prefix + name(k) + " has " + std::to_string(clean.size()) +
                            " distinct points; a ring needs at least 3");
      double a = 0;  // shoelace about the first point
      for (std::size_t v = 1; v + 1 < clean.size(); ++v) {
        const Point e1 = clean[v] - clean[0], e2 = clean[v + 1] - clean[0];
        a += e1[0] * e2[1] - e1[1] * e2[0];
      }
      if ((a < 0) == (k == 0)) std::reverse(clean.begin(), clean.end());
      Point lo = clean[0], hi = clean[0];
      for (const auto& v : clean) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
      const double zero_area = 1e-14 * (hi - lo).squaredNorm();
      // Each ring alone, as a counter-clockwise polygon (for holes too).
      BPolygon& s = solid.emplace_back();
      auto& ring = k == 0 ? polygon_.outer() : polygon_.inners().emplace_back();
      for (std::size_t v = 0; v <= clean.size(); ++v) {
        const Point& x = clean[v % clean.size()];
        ring.push_back(bpoint(x));
        s.outer().push_back(bpoint(k == 0 ? x : clean[(clean.size() - v) % clean.size()]));
      }
      bg::validity_failure_type failure;
      if (nonempty(s) && !bg::is_valid(s, failure)) {
        if (failure == bg::failure_self_intersections)
          throw invalid_input(prefix + name(k) + " self-intersects");
        if (!(std::abs(a) / 2 > zero_area))  // e.g. a bow tie whose two lobes cancel
          throw invalid_input(prefix + name(k) + (bg::intersects(s) ? " self-intersects" : " has zero area"));
        if (failure == bg::failure_spikes)
          throw invalid_input(prefix + name(k) + " has a spike (an edge doubling back on the previous one)");
        throw invalid_input(prefix + name(k) + " is not a simple ring (" + bg::validity_failure_type_message(failure) + ")");
      }
      if (!(std::abs(a) / 2 > zero_area)) throw invalid_input(prefix + name(k) + " has zero area");
      rings[k] = std::move(clean);
    }
    // Holes inside the outer ring and disjoint from each other.
    for (std::size_t k = 1; k < rings.size(); ++k) {
      if (!(nonempty(solid[k]) && bg::covered_by(solid[k], solid[0])))
        throw invalid_input(prefix + name(k) + " is not inside the outer ring");
      for (std::size_t j = 1; j < k; ++j)  // DE-9IM: the interiors intersect
        if (nonempty(solid[k]) && bg::relate(solid[j], solid[k], bg::de9im::mask("T********")))
          throw invalid_input(prefix + name(j) + " and " + name(k) + " overlap");
    }
    bg::validity_failure_type failure;
    if (nonempty(polygon_) && !bg::is_valid(polygon_, failure))
      throw invalid_input(prefix + "the rings do not form a valid polygon with holes (" +
                          bg::validity_failure_type_message(failure) + ")");
    rings_ = std::move(rings);
    area_ = bg::area(polygon_);
    lower_ = upper_ = rings_[0][0];
    for (const auto& v : rings_[0]) lower_ = lower_.cwiseMin(v), upper_ = upper_.cwiseMax(v);
    const double scale = std::max((upper_ - lower_).norm(), std::max(lower_.cwiseAbs().maxCoeff(), upper_.cwiseAbs().maxCoeff()));
    tol_ = 1e-10 * scale;
    snap_tol_ = 1e-12 * scale;
    std::vector<std::pair<BBox, std::size_t>> boxes;
    for (const auto& r : rings_)
      for (std::size_t v = 0; v < r.size(); ++v) {
        const Point &a = r[v], &b = r[(v + 1) % r.size()];
        boxes.push_back({BBox(bpoint(a.cwiseMin(b)), bpoint(a.cwiseMax(b))), edges_.size()});
        edges_.push_back({a, b});
      }
    rtree_ = RTree(boxes.begin(), boxes.end());
    build_grid();
  }

  /// Point-location grid: cells that no edge's box touches are wholly inside
  /// or outside; each 4-connected component of them is classified once.
  void build_grid() {
    grid_ = std::clamp(int(2 * std::sqrt(double(edges_.size()))), 8, 128);
    cell_ = (upper_ - lower_) / grid_;
    grid_state_.assign(std::size_t(grid_) * grid_, outside);
    std::vector<char> marked(grid_state_.size(), 0);
    auto index = [&](double x, int a) { return std::clamp(int(std::floor((x - lower_[a]) / cell_[a])), 0, grid_ - 1); };
    for (const auto& e : edges_) {
      const Point lo = e.first.cwiseMin(e.second) - Point::Constant(tol_);
      const Point hi = e.first.cwiseMax(e.second) + Point::Constant(tol_);
      // a closed grid cell [i, i+1] touches [lo, hi] for i in floor(lo)-1 .. floor(hi)
      for (int y = std::max(0, index(lo[1], 1) - 1); y <= index(hi[1], 1); ++y)
        for (int x = std::max(0, index(lo[0], 0) - 1); x <= index(hi[0], 0); ++x) marked[std::size_t(y) * grid_ + x] = 1;
    }
    std::vector<char> done(marked);
    std::vector<std::size_t> stack;
    for (std::size_t g = 0; g < grid_state_.size(); ++g) {
      if (marked[g]) grid_state_[g] = boundary;
      if (done[g]) continue;
      const Point c = lower_ + Point((g % grid_ + 0.5) * cell_[0], (g / grid_ + 0.5) * cell_[1]);
      const char s = boost::geometry::covered_by(bpoint(c), polygon_) ? inside : outside;
      stack.assign(1, g);
      done[g] = 1;
      while (!stack.empty()) {
        const std::size_t h = stack.back();
        stack.pop_back();
        grid_state_[h] = s;
        const int hx = int(h % grid_), hy = int(h / grid_);
        const int nb[4][2] = {{hx - 1, hy}, {hx + 1, hy}, {hx, hy - 1}, {hx, hy + 1}};
        for (const auto& n : nb) {
          if (n[0] < 0 || n[1] < 0 || n[0] >= grid_ || n[1] >= grid_) continue;
          const std::size_t k = std::size_t(n[1]) * grid_ + n[0];
          if (!done[k]) done[k] = 1, stack.push_back(k);
        }
      }
    }
  }

  bool on_segment(const Point& x, const std::pair<Point, Point>& s) const {
    const Point d = s.second - s.first;
    const double len2 = d.squaredNorm();
    const double t = len2 > 0 ? std::clamp((x - s.first).dot(d) / len2, 0.0, 1.0) : 0.0;
    return (s.first + t * d - x).norm() <= tol_;
  }

  /// Adds edge a -> b (region on its left) to the measures; label >= 0 makes
  /// it a facet piece, -1 a piece of ∂Ω.
  static void add_edge(Polygon2CellMeasures& m, const Point& q, const Point& a, const Point& b, Index label) {
    const Point ya = a - q, yb = b - q;
    const double c = ya[0] * yb[1] - ya[1] * yb[0];
    const double area = c / 2;
    m.area += area;
    m.moment += area * (q + (ya + yb) / 3);  // triangle (q, a, b)
    m.second_moment += c * (ya.squaredNorm() + yb.squaredNorm() + ya.dot(yb)) / 12;
    const Point d = b - a;
    const double len = d.norm();
    const Point mid = (a + b) / 2;
    if (label < 0) {
      m.boundary_length += len;
      m.boundary_moment += len * mid;
      m.boundary_normal += Point(d[1], -d[0]);
      return;
    }
    for (auto& s : m.segments)
      if (s.label == label) {
        s.length += len;
        s.moment += len * mid;
        return;
      }
    m.segments.push_back({label, len, len * mid});
  }

  std::vector<Ring> rings_;
  BPolygon polygon_;
  double area_ = 0;
  Point lower_, upper_;
  double tol_ = 0, snap_tol_ = 0;
  std::vector<std::pair<Point, Point>> edges_;
  RTree rtree_;
  int grid_ = 1;
  Point cell_;
  std::vector<char> grid_state_;
};

}  // namespace pdm

#pragma GCC diagnostic pop

#endif  // PDM_DOMAIN_POLYGON2_HPP
