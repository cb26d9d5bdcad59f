#ifndef PDM_POWER_CLIPPED_POWER_DIAGRAM_HPP
#define PDM_POWER_CLIPPED_POWER_DIAGRAM_HPP
// ClippedPowerDiagram<3>: the power diagram of weighted sites in a 3D domain
// (Box, ConvexPolytope, PeriodicBox) built cell by cell by clipping (the
// construction of voro++, geogram and Ray et al. 2018), with the measures of
// PowerDiagram<3> (detail::DiagramMeasures: V_i, b_i, ∫|x-q_i|², A_ij, b_ij,
// l_ij, the boundary part V_i ∩ ∂Ω, neighbour counts, hidden sites). Models
// MovableComplex, EmbeddedComplex and SpatiallyOrderedComplex, so the solvers
// (solve_capacities, lloyd_step, measure with the uniform density) take it as
// they take PowerDiagram<3>.
//
// For each site i, independently (TBB over chunks of cells in grid order,
// one clipping::ConvexCell per thread):
//  1. the starting cell: the box, or the convex polytope (its bounding box,
//     grown, clipped by its half-spaces), or on a torus the box q_i ± P/2 cut
//     out by the bisectors of i's own periodic images;
//  2. clipping by the power bisectors of the other sites (periodic images):
//     those of the 27 grid cells around q_i's own (clipping::SiteGrid) sorted
//     by distance, then grid cells in the order of voro++'s offset table,
//     until the security radius below proves that no further site can cut
//     the cell (each site and grid cell is also tested with its own largest
//     weight before its plane is built);
//  3. the measures of the final polytope (fans of its faces from a corner).
// Each cell's computation is sequential and depends on the input alone, so the
// results are bitwise independent of the number of threads.
//
// Security radius (the restricted power diagrams of Basselin, Alonso, Ray,
// Sokolov, Lefebvre, Lévy, "Restricted power diagrams on the GPU", Computer
// Graphics Forum 40(2), 2021; geogram's ConvexCell): let the cell of i lie in
// the ball B(q_i, R), and let every site not yet clipped be at distance
// d >= d_min from q_i with weight <= W (the largest weight of all sites). For x
// in the cell, |x - q_i|² - w_i <= R² - w_i, and |x - q_j| >= d - R >= 0 when
// d >= R, so |x - q_j|² - w_j >= (d - R)² - W. Hence site j cannot cut the cell
// (take power below i's anywhere on it) as soon as
//     d_min >= R   and   (d_min - R)² >= R² - w_i + W,
// i.e. d_min >= R + sqrt(max(0, R² - w_i + W)); with equal weights the familiar
// d_min >= 2R. R is the largest corner distance in floating point, grown by
// a relative 1e-9: this test, and the quick rejection of planes that miss the
// corners' bounding ball or box, are the places where the construction
// trusts rounded corners rather than exact predicates.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "pdm/core/concepts.hpp"
#include "pdm/core/errors.hpp"
#include "pdm/domain/any_domain_fwd.hpp"
#include "pdm/power/clipping/convex_cell.hpp"
#include "pdm/power/clipping/site_grid.hpp"
#include "pdm/power/detail/diagram_measures.hpp"

namespace pdm {

template <int D = 3>
class ClippedPowerDiagram {
  static_assert(D == 3, "ClippedPowerDiagram is the 3D clipping construction");

 public:
  static constexpr int dimension = D;
  using Scalar = double;
  using Point = Vec<3, double>;
  using FacetType = Facet<3, double>;

  template <class Dom>
    requires DiagramDomain<Dom, 3>
  ClippedPowerDiagram(const Dom& domain, std::span<const Point> sites, std::span<const Scalar> weights = {})
      : domain_(domain) {
    set_sites(sites);
    if (!weights.empty()) set_weights(weights);
    update();
  }
  /// Takes the domain, sites and weights but computes nothing: call update()
  /// or update_streaming_facets() before any measure.
  struct Deferred {};
  template <class Dom>
    requires DiagramDomain<Dom, 3>
  ClippedPowerDiagram(const Dom& domain, std::span<const Point> sites, std::span<const Scalar> weights, Deferred)
      : domain_(domain) {
    set_sites(sites);
    if (!weights.empty()) set_weights(weights);
  }
  template <class Dom>
    requires DiagramDomain<Dom, 3>
  ClippedPowerDiagram(const Dom& domain, const PointList<3, Scalar>& sites, const std::vector<Scalar>& weights = {})
      : ClippedPowerDiagram(domain, std::span<const Point>(sites), std::span<const Scalar>(weights)) {}

  // ---- Complex ------------------------------------------------------------
  Index size() const { return Index(sites_.size()); }
  const Point& site(Index i) const { return sites_[std::size_t(i)]; }
  Scalar weight(Index i) const { return weights_[std::size_t(i)]; }
  Scalar volume(Index i) const { return measures_.volume[std::size_t(i)]; }
  bool is_hidden(Index i) const { return measures_.hidden[std::size_t(i)] != 0; }
  /// Each facet once, from the site of smaller index (periodic self-facets:
  /// the lexicographically positive shift); facets of zero area where a
  /// bisector entered the cell and was later cut down to an edge may remain.
  std::span<const FacetType> facets() const { return measures_.facets; }
  // ---- EmbeddedComplex ----------------------------------------------------
  const Point& centroid(Index i) const { return measures_.centroid[std::size_t(i)]; }
  Scalar second_moment(Index i) const { return measures_.second_moment[std::size_t(i)]; }
  Scalar boundary_area(Index i) const { return measures_.boundary_area[std::size_t(i)]; }
  const Point& boundary_centroid(Index i) const { return measures_.boundary_centroid[std::size_t(i)]; }
  const Point& boundary_normal_integral(Index i) const { return measures_.boundary_normal[std::size_t(i)]; }
  Index neighbour_count(Index i) const { return measures_.neighbour_count[std::size_t(i)]; }

  const AnyDomain<3>& domain() const { return domain_; }
  Scalar domain_volume() const {
    return std::visit([](const auto& d) { return Scalar(d.volume()); }, domain_);
  }
  std::span<const Point> sites() const { return sites_; }
  std::span<const Scalar> weights() const { return weights_; }
  std::span<const Scalar> volumes() const { return measures_.volume; }

  /// SpatiallyOrderedComplex: the cells in the grid's order (grid cell by
  /// grid cell), the order facets() comes in by owner; and its inverse.
  std::span<const Index> spatial_order() const { return order_; }
  std::span<const Index> spatial_rank() const { return rank_; }

  // ---- MutableComplex / MovableComplex --------------------------------------
  void set_weights(std::span<const Scalar> w) {
    if (w.size() != sites_.size())
      throw invalid_input("ClippedPowerDiagram: " + std::to_string(w.size()) + " weights for " +
                          std::to_string(sites_.size()) + " sites");
    for (std::size_t i = 0; i < w.size(); ++i)
      if (!std::isfinite(w[i]))
        throw invalid_input("ClippedPowerDiagram: weight " + std::to_string(i) + " is not finite");
    weights_.assign(w.begin(), w.end());
  }
  void set_sites(std::span<const Point> q) {
    if (q.empty()) throw invalid_input("ClippedPowerDiagram: no sites");
    std::visit([&](const auto& d) { validate_sites(d, q); }, domain_);
    sites_.assign(q.begin(), q.end());
    if (weights_.size() != sites_.size()) weights_.assign(sites_.size(), Scalar(0));
  }
  /// Recomputes every cell and measure for the current sites and weights.
  void update();
  /// update(), except that the facets go to sink(std::span<const Facet>) in
  /// batches (owners in grid order, as facets() lists them) instead of being
  /// kept: facets() is then empty. For diagrams whose facets (about 600 bytes
  /// a site) do not fit in memory; the rest is about 200 bytes a site.
  template <class Sink>
  void update_streaming_facets(Sink&& sink);
  /// How each cell finds its neighbours: voro++'s table of grid-cell offsets
  /// (the default; rings when the table runs out), or rings of grid cells in
  /// exact distance order throughout (slower; the same diagram). For tests and
  /// comparisons; takes effect at the next update().
  enum class NeighbourSearch { offset_table, rings };
  void set_neighbour_search(NeighbourSearch s) { search_ = s; }

  /// One cell with every face, as seen from its site (for tests and tools):
  /// faces on bisectors (neighbour >= 0, with the periodic image) and on ∂Ω
  /// (neighbour < 0), centroids absolute.
  struct Face {
    Index neighbour = -1;
    std::array<std::int16_t, 3> image{0, 0, 0};
    Scalar area = 0;
    Point centroid = Point::Zero();
  };
  struct Cell {
    bool hidden = true;
    Scalar volume = 0, second_moment = 0;
    Point centroid = Point::Zero();
    std::vector<Face> faces;
  };
  Cell cell(Index i) const {
    Scratch scratch;
    Cell out;
    build(i, scratch);
    out.hidden = scratch.cell.empty();
    if (out.hidden) return out;
    measure(scratch, [&](const clipping::CellPlane& p, Scalar area, const Point& moment) {
      Face f;
      f.neighbour = p.source.neighbour;
      f.image = p.source.image;
      f.area = area;
      f.centroid = area != 0 ? Point(sites_[std::size_t(i)] + moment / area) : sites_[std::size_t(i)];
      out.faces.push_back(f);
    });
    out.volume = scratch.volume;
    out.second_moment = scratch.second_moment;
    out.centroid = sites_[std::size_t(i)] + scratch.moment / scratch.volume;
    return out;
  }

 private:
  struct Candidate {
    double d2;
    Index slot;  // in grid_.entries()
    std::array<std::int16_t, 3> image;
  };
  struct Scratch {
    clipping::ConvexCell cell;
    std::vector<Candidate> candidates;
    std::vector<int> first_corner;
    std::vector<Point> polygon;
    std::vector<Scalar> face_areas;  // of the bisector faces, for the neighbour count
    Scalar volume = 0, second_moment = 0;
    Point moment = Point::Zero();
  };

  // ---- validation ------------------------------------------------------------
  template <class Dom>
  static void validate_sites(const Dom& d, std::span<const Point> q) {
    std::vector<HalfSpace<3, Scalar>> planes;
    if constexpr (!Dom::is_periodic) planes = d.halfspaces();
    for (std::size_t i = 0; i < q.size(); ++i) switch (site_placement(d, planes, q[i])) {
        case SitePlacement::inside:
          break;
        case SitePlacement::not_finite:
          throw invalid_input("ClippedPowerDiagram: site " + std::to_string(i) + " has a non-finite coordinate");
        case SitePlacement::outside:
          throw invalid_input("ClippedPowerDiagram: site " + std::to_string(i) + " at " + to_string(q[i]) +
                              " is outside the domain");
        case SitePlacement::on_boundary:
          throw invalid_input("ClippedPowerDiagram: site " + std::to_string(i) + " at " + to_string(q[i]) +
                              " lies on the boundary of the domain; sites must be strictly inside");
      }
  }

  // ---- the domain's planes -------------------------------------------------------
  /// Box: its six planes (the starting cell). Convex polytope: its half-spaces,
  /// then an auxiliary box around it, grown by a quarter of its extent so that
  /// the half-spaces cut its planes away entirely.
  void prepare_domain() {
    bounding_.clear();
    domain_plane_count_ = 0;
    periodic_ = false;
    std::visit(
        [&](const auto& d) {
          using Dom = std::decay_t<decltype(d)>;
          if constexpr (Dom::is_periodic) {
            periodic_ = true;
            period_ = d.period();
            lower_ = d.lower();
            extent_ = d.period();
          } else {
            for (const auto& h : d.halfspaces()) bounding_.push_back(h);
            domain_plane_count_ = Index(bounding_.size());
            lower_ = d.lower();
            extent_ = d.upper() - d.lower();
            if constexpr (!std::is_same_v<Dom, Box<3>>) {
              const Point grow = extent_ / 4;
              const Box<3> aux(lower_ - grow, lower_ + extent_ + grow);
              for (const auto& h : aux.halfspaces()) bounding_.push_back(h);
            }
          }
        },
        domain_);
    const double h = std::cbrt(extent_.prod() / double(std::max<Index>(size(), 1)));
    plane_scale_ = std::exp2(std::round(std::log2(2 * h)));  // like the bisectors' normals 2(q_j - q_i)
  }

  /// Bounding plane k relative to site q: (s n)·x <= s (c - n·q), s a power of two.
  clipping::CellPlane bounding_plane(Index k, const Point& q) const {
    const auto& h = bounding_[std::size_t(k)];
    clipping::CellPlane p;
    p.normal = plane_scale_ * h.normal;
    const bool axis = (h.normal.array() != 0).count() == 1;
    const double c = h.offset - h.normal.dot(q);
    p.offset = plane_scale_ * c;
    p.normal_magnitude = plane_scale_ * h.normal.cwiseAbs().maxCoeff();
    p.offset_magnitude =
        plane_scale_ * (axis ? std::abs(c) : std::abs(h.offset) + h.normal.cwiseAbs().dot(q.cwiseAbs()));
    p.source.neighbour = -1 - k;
    return p;
  }

  /// The power bisector of site i and the image q_j + image ⊙ P of site j:
  /// 2d·x <= |d|² + w_i - w_j, d = q_j + image ⊙ P - q_i.
  clipping::CellPlane bisector(Index i, const Point& qj, double wj, Index j,
                               const std::array<std::int16_t, 3>& image) const {
    const Point& qi = sites_[std::size_t(i)];
    Point d = qj - qi, magnitude = d.cwiseAbs();
    if (periodic_)
      for (int k = 0; k < 3; ++k)
        if (image[std::size_t(k)] != 0) {
          const double shift = double(image[std::size_t(k)]) * period_[k];
          d[k] += shift;
          magnitude[k] += std::abs(shift);
        }
    clipping::CellPlane p;
    p.normal = 2 * d;
    p.offset = d.squaredNorm() + weights_[std::size_t(i)] - wj;
    p.normal_magnitude = 2 * magnitude.maxCoeff();
    p.offset_magnitude = magnitude.squaredNorm() + std::abs(weights_[std::size_t(i)]) + std::abs(wj);
    p.source.neighbour = j;
    p.source.image = image;
    return p;
  }

  /// The exact coefficients of a plane of cell i (CGAL::Mpzf), from the input.
  clipping::ExactPlane<CGAL::Mpzf> exact_plane(Index i, const clipping::PlaneSource& s) const {
    using Q = CGAL::Mpzf;
    const Point& qi = sites_[std::size_t(i)];
    clipping::ExactPlane<Q> e;
    if (s.is_domain()) {
      const auto& h = bounding_[std::size_t(s.domain_plane())];
      Q c = Q(h.offset);
      for (int k = 0; k < 3; ++k) c = c - Q(h.normal[k]) * Q(qi[k]);
      for (int k = 0; k < 3; ++k) e.normal[std::size_t(k)] = Q(plane_scale_) * Q(h.normal[k]);
      e.offset = Q(plane_scale_) * c;
      return e;
    }
    const Point& qj = sites_[std::size_t(s.neighbour)];
    Q off = Q(weights_[std::size_t(i)]) - Q(weights_[std::size_t(s.neighbour)]);
    for (int k = 0; k < 3; ++k) {
      Q d = Q(qj[k]) - Q(qi[k]);
      if (s.image[std::size_t(k)] != 0) d = d + Q(double(s.image[std::size_t(k)])) * Q(period_[k]);
      e.normal[std::size_t(k)] = Q(2.0) * d;
      off = off + d * d;
    }
    e.offset = off;
    return e;
  }

  // ---- one cell -----------------------------------------------------------------
  void starting_cell(Index i, Scratch& s) const {
    auto exact = [&](const clipping::PlaneSource& src) { return exact_plane(i, src); };
    const Point& q = sites_[std::size_t(i)];
    std::array<clipping::CellPlane, 6> box;
    if (periodic_) {
      for (int k = 0; k < 6; ++k) {
        std::array<std::int16_t, 3> image{0, 0, 0};
        image[std::size_t(k / 2)] = std::int16_t(k % 2 ? 1 : -1);
        box[std::size_t(k)] = bisector(i, q, weights_[std::size_t(i)], i, image);
      }
      s.cell.reset_to_box(box);
      return;
    }
    const Index first_box = Index(bounding_.size()) - 6;  // the Box's own planes, or the auxiliary box
    for (int k = 0; k < 6; ++k) box[std::size_t(k)] = bounding_plane(first_box + k, q);
    s.cell.reset_to_box(box);
    if (first_box > 0)
      for (Index k = 0; k < domain_plane_count_; ++k) s.cell.clip(bounding_plane(k, q), exact);
  }

  /// r + sqrt(max(0, r² - w_i + W)), r the corner radius grown by 1e-9: no
  /// site at this distance or more can cut the cell (the security radius of
  /// the header comment).
  double security_distance(double squared_radius, double wi) const {
    const double r = std::sqrt(squared_radius) * (1 + 1e-9);
    return r + std::sqrt(std::max(0.0, r * r - wi + grid_.max_weight()));
  }

  /// The clipping of one cell by candidate sites, with the cell's bounds and
  /// security distance kept current.
  struct CellClipper {
    const ClippedPowerDiagram& diagram;
    Index i;
    Scratch& s;
    double wi, r2 = 0, security = 0;
    Point lo, hi;
    CellClipper(const ClippedPowerDiagram& d, Index site, Scratch& scratch)
        : diagram(d), i(site), s(scratch), wi(d.weights_[std::size_t(site)]) {
      refresh();
    }
    void refresh() {
      s.cell.bounds(r2, lo, hi);
      security = diagram.security_distance(r2, wi);
    }
    /// Whether sites at squared distance >= d2 with weights <= w cannot cut
    /// the cell: the security radius with w for W.
    bool beyond(double d2, double w) const {
      const double r = std::sqrt(r2) * (1 + 1e-9), t = r * r - wi + w;
      if (t <= 0) return d2 >= r * r;
      const double reach = r + std::sqrt(t);
      return d2 >= reach * reach;
    }
    /// Clips by the site of entry e (image `image`, at squared distance d2),
    /// unless it is beyond the security distance (for the largest weight,
    /// then for its own) or its plane misses the ball B(0, R) or the bounding
    /// box of the corners (with a relative margin of 1e-9). False once the
    /// cell is empty.
    bool offer(const clipping::SiteGrid::Entry& e, double d2, const std::array<std::int16_t, 3>& image) {
      if (d2 >= security * security || beyond(d2, e.w)) return true;
      const auto plane = diagram.bisector(i, e.q, e.w, e.id, image);
      const Point& n = plane.normal;
      const double n2 = n.squaredNorm();
      if (plane.offset > 0 && plane.offset * plane.offset > r2 * (1 + 1e-9) * n2) return true;
      const double support = std::max(n[0] * lo[0], n[0] * hi[0]) + std::max(n[1] * lo[1], n[1] * hi[1]) +
                             std::max(n[2] * lo[2], n[2] * hi[2]);
      if (support + 1e-9 * std::sqrt(n2 * r2) < plane.offset) return true;
      auto exact = [&](const clipping::PlaneSource& src) { return diagram.exact_plane(i, src); };
      if (s.cell.clip(plane, exact)) {
        if (s.cell.empty()) return false;
        refresh();
      }
      return true;
    }
  };

  static bool nearer(const Candidate& a, const Candidate& b) {
    if (a.d2 != b.d2) return a.d2 < b.d2;
    if (a.slot != b.slot) return a.slot < b.slot;
    return a.image < b.image;
  }

  /// The cell of site i: the grid cells in the order of the offset table (no
  /// sort per site), each site's plane unless it is beyond the security
  /// distance; when the table runs out first (few grid cells on a torus
  /// against huge weights), the nearest-first rings of build_cell_by_rings.
  void build_cell(Index i, Scratch& s) const {
    starting_cell(i, s);
    const Point& q = sites_[std::size_t(i)];
    const auto centre = grid_.cell_of(q);
    CellClipper clipper(*this, i, s);
    const double& security = clipper.security;
    // the sites of grid cell centre + offset: visit(entry, d2, image)
    auto for_each_site = [&](const clipping::SiteGrid::Offset& off, auto&& visit) {
      Index c;
      std::array<std::int16_t, 3> image;
      if (!grid_.resolve(centre, off.o, c, image)) return true;
      const double cell_d2 = grid_.squared_distance_to(centre, off.o, q);
      if (cell_d2 >= security * security || clipper.beyond(cell_d2, grid_.max_weight_of(c))) return true;
      Point shift = Point::Zero();
      if (periodic_)
        for (int k = 0; k < 3; ++k) shift[k] = double(image[std::size_t(k)]) * period_[k];
      const bool own_image = image == std::array<std::int16_t, 3>{0, 0, 0};
      for (const auto& e : grid_.entries_of(c)) {
        if (e.id == i && own_image) continue;
        if (!visit(e, (e.q + shift - q).squaredNorm(), image)) return false;
      }
      return true;
    };
    // first the 27 grid cells around q's own (lower bound 0), nearest first,
    // so that the cell shrinks fast; then the rest of the table in its order
    const auto offsets = grid_.offsets();
    std::size_t k = 0;
    auto& cand = s.candidates;
    cand.clear();
    for (; k < offsets.size() && offsets[k].lower_bound == 0; ++k)
      for_each_site(offsets[k], [&](const clipping::SiteGrid::Entry& e, double d2, const std::array<std::int16_t, 3>& image) {
        cand.push_back({d2, Index(&e - grid_.entries().data()), image});
        return true;
      });
    std::sort(cand.begin(), cand.end(), nearer);
    for (const auto& c : cand)
      if (!clipper.offer(grid_.entries()[std::size_t(c.slot)], c.d2, c.image)) return;
    auto offer = [&](const clipping::SiteGrid::Entry& e, double d2, const std::array<std::int16_t, 3>& image) {
      return clipper.offer(e, d2, image);
    };
    for (; k < offsets.size(); ++k) {
      if (offsets[k].lower_bound >= security) return;
      if (!for_each_site(offsets[k], offer)) return;
    }
    if (grid_.offsets_cover_grid() || grid_.reach_bound() >= security) return;
    build_cell_by_rings(i, s);
  }

  void build(Index i, Scratch& s) const {
    if (search_ == NeighbourSearch::rings)
      build_cell_by_rings(i, s);
    else
      build_cell(i, s);
  }

  /// The same by rings of grid cells around q's own, every site of a ring
  /// sorted by distance, until the covered radius passes the security distance.
  void build_cell_by_rings(Index i, Scratch& s) const {
    starting_cell(i, s);
    const Point& q = sites_[std::size_t(i)];
    const auto centre = grid_.cell_of(q);
    const auto entries = grid_.entries();
    CellClipper clipper(*this, i, s);
    auto& cand = s.candidates;
    cand.clear();
    std::size_t next = 0;
    for (int ring = 0;; ++ring) {
      grid_.for_each_in_ring(centre, ring, [&](Index c, const std::array<std::int16_t, 3>& image) {
        const auto cell_entries = grid_.entries_of(c);
        const Index base = Index(cell_entries.data() - entries.data());
        const bool own_image = image == std::array<std::int16_t, 3>{0, 0, 0};
        for (Index a = 0; a < Index(cell_entries.size()); ++a) {
          const auto& e = cell_entries[std::size_t(a)];
          if (e.id == i && own_image) continue;
          Point p = e.q;
          if (periodic_)
            for (int k = 0; k < 3; ++k) p[k] += double(image[std::size_t(k)]) * period_[k];
          cand.push_back({(p - q).squaredNorm(), base + a, image});
        }
      });
      std::sort(cand.begin() + std::ptrdiff_t(next), cand.end(), nearer);
      const double covered = grid_.covered_radius(centre, q, ring);
      for (; next < cand.size() && cand[next].d2 <= covered * covered; ++next) {
        const Candidate& c = cand[next];
        if (c.d2 >= clipper.security * clipper.security) return;
        if (!clipper.offer(entries[std::size_t(c.slot)], c.d2, c.image)) return;
      }
      if (covered >= clipper.security) return;
      if (next < cand.size() && cand[next].d2 >= clipper.security * clipper.security) return;
    }
  }

  /// The measures of the built cell: volume, moment and second moment about
  /// q_i into s; face(plane, area, moment relative to q_i) for every face.
  template <class FaceVisit>
  void measure(Scratch& s, FaceVisit&& face) const {
    const auto& corners = s.cell.corners();
    const auto& planes = s.cell.planes();
    s.first_corner.assign(planes.size(), -1);
    for (int t = 0; t < int(corners.size()); ++t)
      for (int p : corners[std::size_t(t)].planes)
        if (s.first_corner[std::size_t(p)] < 0) s.first_corner[std::size_t(p)] = t;
    const Point apex = corners[0].point;  // moments about it, then about the site
    Scalar volume = 0, second = 0;
    Point moment = Point::Zero();
    for (int p = 0; p < int(planes.size()); ++p) {
      const int start = s.first_corner[std::size_t(p)];
      if (start < 0) continue;
      // the corners around face p, counter-clockwise seen from outside
      s.polygon.clear();
      int t = start;
      do {
        const auto& v = corners[std::size_t(t)].planes;
        const int at = v[0] == p ? 0 : (v[1] == p ? 1 : 2);
        s.polygon.push_back(corners[std::size_t(t)].point);
        t = s.cell.corner_with_edge(p, v[std::size_t((at + 2) % 3)]);
      } while (t != start && s.polygon.size() <= corners.size());
      // fans from the face's first corner (the face), and from the cell's
      // first corner (the volume): no cancellation when the cell lies far
      // from its site (large weights)
      const Point unit = planes[std::size_t(p)].normal.normalized();
      Scalar area = 0;
      Point face_moment = Point::Zero();
      const Point a = s.polygon[0] - apex;
      for (std::size_t k = 1; k + 1 < s.polygon.size(); ++k) {
        const Point b = s.polygon[k] - apex, c = s.polygon[k + 1] - apex;
        const Scalar tri = (b - a).cross(c - a).dot(unit) / 2;
        area += tri;
        face_moment += tri * (b + c - 2 * a) / 3;
        const Scalar tet = a.dot(b.cross(c)) / 6;
        volume += tet;
        moment += tet * (a + b + c) / 4;
        second += tet / 10 * (a.squaredNorm() + b.squaredNorm() + c.squaredNorm() + a.dot(b) + b.dot(c) + c.dot(a));
      }
      const Point moment_about_site = area * s.polygon[0] + face_moment;
      face(planes[std::size_t(p)], area, moment_about_site);
    }
    // ∫|x|² = ∫|y|² + 2 apex·∫y + |apex|² V, x = apex + y
    s.volume = volume;
    s.moment = moment + volume * apex;
    s.second_moment = second + 2 * apex.dot(moment) + apex.squaredNorm() * volume;
  }

  void measure_into(Index i, Scratch& s, std::vector<FacetType>& facets);
  void prepare_cells();
  void measure_chunks(Index first, Index last);
  static constexpr Index cell_grain = 256;

  AnyDomain<3> domain_;
  PointList<3, Scalar> sites_;
  std::vector<Scalar> weights_;
  detail::DiagramMeasures<3, Scalar> measures_;
  clipping::SiteGrid grid_;
  std::vector<HalfSpace<3, Scalar>> bounding_;  // domain half-spaces, then the auxiliary box
  Index domain_plane_count_ = 0;
  bool periodic_ = false;
  Point period_ = Point::Ones(), lower_ = Point::Zero(), extent_ = Point::Ones();
  double plane_scale_ = 1;
  NeighbourSearch search_ = NeighbourSearch::offset_table;
  std::vector<Index> order_, rank_;  // grid order -> site, and back
  std::vector<std::vector<FacetType>> chunk_facets_;
  tbb::enumerable_thread_specific<Scratch> scratches_;
};

/// The measures of cell i into the diagram's arrays, its facets (each once)
/// into `facets`.
template <int D>
void ClippedPowerDiagram<D>::measure_into(Index i, Scratch& s, std::vector<FacetType>& facets) {
  const std::size_t u = std::size_t(i);
  const Point& qi = sites_[u];
  auto& m = measures_;
  build(i, s);
  const Point nan = Point::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  m.boundary_centroid[u] = nan;
  m.boundary_normal[u] = Point::Zero();
  m.boundary_area[u] = 0;
  m.neighbour_count[u] = 0;
  if (s.cell.empty()) {
    m.hidden[u] = 1;
    m.volume[u] = m.second_moment[u] = 0;
    m.centroid[u] = nan;
    return;
  }
  m.hidden[u] = 0;
  const std::size_t first = facets.size();
  Scalar b_area = 0;
  Point b_moment = Point::Zero(), b_normal = Point::Zero();
  s.face_areas.clear();
  measure(s, [&](const clipping::CellPlane& p, Scalar area, const Point& moment) {
    if (p.source.is_domain()) {
      b_area += area;
      b_moment += moment;
      b_normal += area * bounding_[std::size_t(p.source.domain_plane())].normal;
      return;
    }
    s.face_areas.push_back(area);
    const Index j = p.source.neighbour;
    const auto& img = p.source.image;
    const bool mine = j > i || (j == i && img > std::array<std::int16_t, 3>{0, 0, 0});
    if (mine) {
      FacetType f;
      f.i = i;
      f.j = j;
      f.area = area;
      f.shift = Point::Zero();
      if (periodic_)
        for (int k = 0; k < 3; ++k) f.shift[k] = double(img[std::size_t(k)]) * period_[k];
      const Point d = p.normal / 2;  // q_j + shift - q_i
      f.length = d.norm();
      f.centroid = area != 0 ? Point(qi + moment / area) : Point(qi + d / 2);
      facets.push_back(f);
    }
  });
  m.volume[u] = s.volume;
  m.second_moment[u] = s.second_moment;
  m.centroid[u] = qi + s.moment / s.volume;
  m.boundary_area[u] = b_area;
  m.boundary_normal[u] = b_normal;
  if (b_area != 0) m.boundary_centroid[u] = qi + b_moment / b_area;
  // neighbours: faces of non-negligible area, as PowerDiagram counts them
  const Scalar area_tol = Scalar(1e-12) * std::pow(std::abs(s.volume), Scalar(2) / 3);
  m.neighbour_count[u] =
      Index(std::count_if(s.face_areas.begin(), s.face_areas.end(), [&](Scalar a) { return std::abs(a) > area_tol; }));
  std::sort(facets.begin() + std::ptrdiff_t(first), facets.end(), [](const FacetType& a, const FacetType& b) {
    if (a.j != b.j) return a.j < b.j;
    return std::lexicographical_compare(a.shift.data(), a.shift.data() + 3, b.shift.data(), b.shift.data() + 3);
  });
}

template <int D>
void ClippedPowerDiagram<D>::update() {
  prepare_cells();
  const Index n = size(), chunks = (n + cell_grain - 1) / cell_grain;
  chunk_facets_.resize(std::size_t(chunks));
  measure_chunks(0, chunks);
  std::vector<std::size_t> offset(std::size_t(chunks) + 1, 0);
  for (Index c = 0; c < chunks; ++c) offset[std::size_t(c) + 1] = offset[std::size_t(c)] + chunk_facets_[std::size_t(c)].size();
  measures_.facets.resize(offset[std::size_t(chunks)]);
  tbb::parallel_for(Index(0), chunks, [&](Index c) {
    std::copy(chunk_facets_[std::size_t(c)].begin(), chunk_facets_[std::size_t(c)].end(),
              measures_.facets.begin() + std::ptrdiff_t(offset[std::size_t(c)]));
  });
}

template <int D>
template <class Sink>
void ClippedPowerDiagram<D>::update_streaming_facets(Sink&& sink) {
  prepare_cells();
  measures_.facets.clear();
  const Index n = size(), chunks = (n + cell_grain - 1) / cell_grain;
  constexpr Index batch = 64;  // chunks measured in parallel before their facets are handed over
  chunk_facets_.resize(std::size_t(std::min(chunks, batch)));
  for (Index first = 0; first < chunks; first += batch) {
    const Index last = std::min(chunks, first + batch);
    measure_chunks(first, last);
    for (Index c = first; c < last; ++c) {
      auto& facets = chunk_facets_[std::size_t(c - first)];
      sink(std::span<const FacetType>(facets));
    }
  }
}

/// The domain's planes, the grid, the per-site arrays and the spatial order.
template <int D>
void ClippedPowerDiagram<D>::prepare_cells() {
  prepare_domain();
  grid_.build(sites_, weights_, lower_, extent_, periodic_);
  const Index n = size();
  measures_.resize(n);
  order_.resize(std::size_t(n));
  rank_.resize(std::size_t(n));
  for (Index k = 0; k < n; ++k) {
    order_[std::size_t(k)] = grid_.entries()[std::size_t(k)].id;
    rank_[std::size_t(order_[std::size_t(k)])] = k;
  }
}

/// Chunks [first, last) of cell_grain cells in grid order (spatial locality),
/// in parallel, chunk c's facets into chunk_facets_[c - first].
template <int D>
void ClippedPowerDiagram<D>::measure_chunks(Index first, Index last) {
  const Index n = size();
  const auto entries = grid_.entries();
  tbb::parallel_for(first, last, [&](Index chunk) {
    Scratch& s = scratches_.local();
    auto& facets = chunk_facets_[std::size_t(chunk - first)];
    facets.clear();
    for (Index k = chunk * cell_grain; k < std::min(n, (chunk + 1) * cell_grain); ++k)
      measure_into(entries[std::size_t(k)].id, s, facets);
  });
}

}  // namespace pdm

#endif  // PDM_POWER_CLIPPED_POWER_DIAGRAM_HPP
