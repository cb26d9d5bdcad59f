#ifndef PDM_POWER_POWER_DIAGRAM_HPP
#define PDM_POWER_POWER_DIAGRAM_HPP
// PowerDiagram<D>: the power diagram of weighted sites clipped to a domain,
// with every measure of Chapter 2 (V_i, b_i, ∫|x-q_i|^2, A_ij, b_ij, l_ij and
// the boundary part V_i ∩ ∂Ω). Models MovableComplex and EmbeddedComplex.
//
// Construction (exact up to rounding, any D):
//  1. the regular triangulation of the sites (CGAL 2D/3D/dD);
//  2. clipping by ghost sites: for a convex domain, the mirror image of q_i
//     across a bounding hyperplane has, for every x of Ω, a power distance no
//     smaller than q_i's, and exactly bisects along that hyperplane; so adding
//     the mirrors of the sites whose cells cross each hyperplane turns cell i
//     into V_i ∩ Ω exactly. For a periodic box, translated copies play that
//     role (added until they provably cover every cell, whatever the weights);
//  3. the measures, by the flag decomposition of core/flag_measures.hpp, one
//     independent task per site (TBB), in an order that the input fixes, so
//     results are bitwise independent of the number of threads.
// In 2D, update() after new weights or sites (same number of sites) repairs
// the last triangulation by flips instead of rebuilding it
// (repair_triangulation): sites are hidden and shown again as their weights
// say, moved sites move their ghosts, and four far frame points keep the
// triangulation's convex hull fixed.
// Internally the sites are numbered in Morton (Z-curve) order, so that the
// cells around nearby sites are nearby in memory; every public index is the
// caller's.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <variant>

#include "pdm/core/concepts.hpp"
#include "pdm/core/flag_measures.hpp"
#include "pdm/domain/any_domain.hpp"
#include "pdm/power/cell_assembly.hpp"
#include "pdm/power/regular_triangulation.hpp"

namespace pdm {

template <int D, class Traits = EpickTraits<D>>
class PowerDiagram {
 public:
  static constexpr int dimension = D;
  using Scalar = typename Traits::Scalar;
  using Point = Vec<D, Scalar>;
  using FacetType = Facet<D, Scalar>;

  template <class Dom>
    requires std::constructible_from<AnyDomain<D>, Dom>
  PowerDiagram(const Dom& domain, std::span<const Point> sites, std::span<const Scalar> weights = {})
      : domain_(domain) {
    set_sites(sites);
    if (weights.empty())
      weights_.assign(sites.size(), Scalar(0));
    else
      set_weights(weights);
    update();
  }
  template <class Dom>
    requires std::constructible_from<AnyDomain<D>, Dom>
  PowerDiagram(const Dom& domain, const PointList<D, Scalar>& sites, const std::vector<Scalar>& weights = {})
      : PowerDiagram(domain, std::span<const Point>(sites), std::span<const Scalar>(weights)) {}

  // ---- Complex ------------------------------------------------------------
  Index size() const { return Index(sites_.size()); }
  const Point& site(Index i) const { return sites_[i]; }
  Scalar weight(Index i) const { return weights_[i]; }
  Scalar volume(Index i) const { return measured(), volume_[i]; }
  bool is_hidden(Index i) const { return hidden_[i] != 0; }
  std::span<const FacetType> facets() const { return measured(), std::span<const FacetType>(facets_); }
  // ---- EmbeddedComplex ----------------------------------------------------
  /// b_i; NaN for a hidden site.
  const Point& centroid(Index i) const { return measured(), centroid_[i]; }
  /// ∫_{V_i} |x - q_i|^2 dx.
  Scalar second_moment(Index i) const { return measured(), second_moment_[i]; }
  /// Measure of V_i ∩ ∂Ω.
  Scalar boundary_area(Index i) const { return measured(), boundary_area_[i]; }
  /// Centroid of V_i ∩ ∂Ω (NaN when the cell does not touch ∂Ω).
  const Point& boundary_centroid(Index i) const { return measured(), boundary_centroid_[i]; }
  /// ∫_{V_i ∩ ∂Ω} n dx (outward normal n); Σ_j A_ij (q_j-q_i)/l_ij + this = 0.
  const Point& boundary_normal_integral(Index i) const { return measured(), boundary_normal_[i]; }
  /// Number of sites sharing with i a facet of positive measure.
  Index neighbour_count(Index i) const { return measured(), neighbour_count_[i]; }

  const AnyDomain<D>& domain() const { return domain_; }
  std::span<const Point> sites() const { return sites_; }
  std::span<const Scalar> weights() const { return weights_; }
  std::span<const Scalar> volumes() const { return measured(), std::span<const Scalar>(volume_); }
  Scalar domain_volume() const { return std::visit([](const auto& d) { return Scalar(d.volume()); }, domain_); }

  // ---- MutableComplex / MovableComplex --------------------------------------
  void set_weights(std::span<const Scalar> w) {
    if (w.size() != sites_.size())
      throw invalid_input("PowerDiagram: " + std::to_string(w.size()) + " weights for " +
                          std::to_string(sites_.size()) + " sites");
    for (std::size_t i = 0; i < w.size(); ++i)
      if (!std::isfinite(w[i])) throw invalid_input("PowerDiagram: weight " + std::to_string(i) + " is not finite");
    weights_.assign(w.begin(), w.end());
  }
  void set_sites(std::span<const Point> q) {
    validate_sites(q);
    sorted_order_ = sort_spatially(q);  // adopted by the next rebuild; a repair keeps the last order
    sites_.assign(q.begin(), q.end());
    sites_changed_ = true;
    if (weights_.size() != sites_.size()) weights_.assign(sites_.size(), Scalar(0));
  }
  /// Recomputes the diagram and all measures for the current sites and
  /// weights. In 2D the last triangulation is first repaired by edge flips
  /// (detail::flip_to_regular), which is several times faster than a rebuild
  /// when the weights (Newton steps) or the sites (Lloyd steps, with the same
  /// number of sites) moved little; it falls back on the rebuild whenever
  /// flips cannot do it alone. Both give the same diagram.
  void update();
  /// update(), except when some site ends up without a cell: then the result
  /// is false and only the hidden flags are computed, not the measures.
  /// Until the next update() (or update_unless_hidden() that returns true),
  /// size(), site(), weight(), is_hidden() and the setters work, and every
  /// measure or cell accessor throws pdm::numerical_error. For line searches
  /// that reject any state with a hidden site (solve_capacities): such a
  /// trial costs the triangulation alone. Non-convex domains (Polygon2, whose
  /// clipping may hide more sites) always measure, and return false when a
  /// site is hidden.
  bool update_unless_hidden();
  /// How many update() calls repaired the last triangulation instead of
  /// rebuilding it (for benchmarks and tests).
  std::size_t repaired_updates() const { return repaired_updates_; }
  /// How many of those moved sites so far that some triangles turned over,
  /// and were repaired in stages (2D; see repair_triangulation).
  std::size_t staged_repairs() const { return staged_repairs_; }
  /// Each site's position in the internal numbering (a Morton order of the
  /// sites of the last rebuild): sites close in it are close in space, and
  /// facets() comes in that order. Solvers number their unknowns by it for
  /// memory locality (solve_capacities).
  std::span<const Index> spatial_rank() const { return rank_; }

  /// Visits the signed orthoschemes whose sum is cell i (before non-convex
  /// clipping): visit(const Flag<D, D>&); flag.neighbour >= size() marks a ghost
  /// (the facet lies on ∂Ω, or is a periodic image: see ghost_origin).
  /// Integrals over the cell of any function are the signed sums over these.
  template <class Visit>
  void for_each_cell_simplex(Index i, Visit&& visit) const {
    measured();
    if (hidden_[i]) return;
    const Index k = rank_[i], n = size();
    auto visit_public = [&](const Flag<D, D, Scalar>& flag) {
      if (flag.neighbour >= n) return visit(flag);
      Flag<D, D, Scalar> f = flag;
      f.neighbour = order_[flag.neighbour];
      visit(std::as_const(f));
    };
    for (Index c = incidence_begin_[k]; c < incidence_begin_[k + 1]; ++c)
      visit_flags<D, D, Scalar>(k, cells_.cells[incidence_[c]], points_, point_weights_, visit_public);
  }
  /// For a ghost index g >= size(): the real site it copies (periodic) or -1 (mirror).
  Index ghost_origin(Index g) const {
    const Index o = origin_[g];
    return o < 0 ? o : order_[o];
  }
  /// Position of any point of the extended triangulation (site or ghost).
  const Point& extended_point(Index g) const { return g < size() ? sites_[g] : points_[g]; }

  /// 2D only: the cell of site i as a counter-clockwise polygon before any
  /// non-convex clipping; `labels[k]` is the site (or ghost, >= size()) across
  /// the edge from vertex k to vertex k+1. Empty for hidden sites.
  std::pair<std::vector<Point>, std::vector<Index>> cell_polygon(Index i) const
    requires(D == 2)
  {
    std::pair<std::vector<Point>, std::vector<Index>> out;
    cell_polygon(i, out.first, out.second);
    return out;
  }
  /// The same into the caller's buffers (cleared first), for loops over cells.
  void cell_polygon(Index i, std::vector<Point>& poly, std::vector<Index>& labels) const
    requires(D == 2)
  {
    measured();
    convex_cell_polygon(i, poly, labels);
  }
  /// The cell at position k of spatial_order() (k is not a site index), its
  /// site in `site`: a loop over k reads the diagram's memory sequentially,
  /// where cell_polygon(i) for random i misses the cache on every cell.
  void spatial_cell_polygon(Index k, Point& site, std::vector<Point>& poly, std::vector<Index>& labels) const
    requires(D == 2)
  {
    measured();
    poly.clear();
    labels.clear();
    if (k < 0 || k >= size()) return;
    site = points_[k];
    if (std::holds_alternative<Polygon2>(domain_) && hidden_[order_[k]]) return;  // outside a non-convex Ω
    rank_polygon(k, poly, labels);
  }
  /// 2D: where a site at x would appear. For a point x of Ω that is not a
  /// vertex of the regular triangulation (a hidden site's position), the
  /// weight above which a site at x has a cell: its lifted point (x, |x|² - w)
  /// must lie below the lower hull of the lifted points (p, |p|² - w_p), i.e.
  /// w > Σ_k λ_k (w_k - |p_k - x|²), λ the barycentric coordinates of x in the
  /// triangle (p_a, p_b, p_c) that contains it. At the threshold + δ the new
  /// cell is a small triangle around that triangle's power vertex, its sides
  /// at δ / (2 |x - p_k|) from it. `hint`: a triangle to start the search from
  /// (the last result's, for a nearby x). Empty when x is outside the
  /// triangulation or the last update did not keep its adjacency.
  struct Appearance {
    Scalar weight = 0;     ///< the threshold
    Index triangle = -1;   ///< a hint for the next call
  };
  std::optional<Appearance> appearance(const Point& x, Index hint = -1) const
    requires(D == 2)
  {
    if (cells_.dimension != 2 || cells_.adjacent.empty() || cells_.cells.empty()) return std::nullopt;
    bool on_edge = false;
    const Index t = detail::locate(cells_, points_, x, hint >= 0 && hint < Index(cells_.cells.size()) ? hint : 0,
                                   on_edge);
    if (t < 0) return std::nullopt;
    const auto& s = cells_.cells[std::size_t(t)];
    auto cross = [](const Point& u, const Point& v) { return u[0] * v[1] - u[1] * v[0]; };
    const Point a = points_[s[0]] - x, b = points_[s[1]] - x, c = points_[s[2]] - x;
    const Scalar area = cross(b - a, c - a);
    const std::array<Scalar, 3> lambda{cross(b, c) / area, cross(c, a) / area, cross(a, b) / area};
    const std::array<Point, 3> corner{a, b, c};
    Appearance out;
    out.triangle = t;
    for (int k = 0; k < 3; ++k) out.weight += lambda[k] * (point_weights_[s[k]] - corner[k].squaredNorm());
    return out;
  }
  /// 2D, a shortcut for line searches on the weights: site `site` is hidden
  /// when its lifted point (q, |q|² - w) lies above the plane through the
  /// lifted points of three sites `by` whose triangle holds q (it is then not
  /// on the lower hull). Along w + t dw the lifted heights are linear in t,
  /// so each such test is passed beyond one t; `step` is the least of them.
  struct HidingWitness {
    Scalar step = std::numeric_limits<Scalar>::infinity();  ///< +∞: none found
    Index site = -1;
    std::array<Index, 3> by{-1, -1, -1};
  };
  /// The witness with the least step along w + t dw, w the weights of the last
  /// update() and dw one value per site, among the triangles of real
  /// neighbours of each site in the current triangulation that fan its link
  /// from the neighbour with the largest dw (whose lifted point drops
  /// fastest). None after an update_unless_hidden() that skipped the
  /// measures. The step is computed in floating point: check a trial with
  /// hidden_by() before trusting it. One pass over the cells, in parallel.
  HidingWitness first_hiding(std::span<const Scalar> dw) const
    requires(D == 2);
  /// Exactly (CGAL's filtered predicates, the weights set last): q_site lies
  /// strictly inside the triangle of `by` and its lifted point strictly above
  /// their plane, so no regular triangulation of these weights has the site.
  bool hidden_by(const HidingWitness& h) const
    requires(D == 2);
  /// The sites in Morton order (a permutation of 0..size()-1): loops over the
  /// cells in this order touch the diagram's memory nearly sequentially.
  std::span<const Index> spatial_order() const { return order_; }

 private:
  /// Throws after an update_unless_hidden() that skipped the measures.
  void measured() const {
    if (measures_pending_)
      throw numerical_error(
          "PowerDiagram: no measures after update_unless_hidden() found hidden sites; call update() first");
  }
  // ------------------------------------------------------------- validation
  void validate_sites(std::span<const Point> q) const {
    if (q.empty()) throw invalid_input("PowerDiagram: no sites");
    std::visit([&](const auto& d) { check_inside(d, q); }, domain_);
  }
  /// The sites in Morton order of their coordinates in the bounding box (ties
  /// by index), which also brings coinciding sites together (invalid_input).
  static std::vector<Index> sort_spatially(std::span<const Point> q) {
    const Index n = Index(q.size());
    Point lo = q[0], hi = q[0];
    for (const auto& p : q) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    constexpr int bits = std::min(32, 64 / D);
    const Scalar cells = Scalar((std::uint64_t(1) << bits) - 1);
    std::vector<std::pair<std::uint64_t, Index>> key(q.size());
    tbb::parallel_for(Index(0), n, [&](Index i) {
      std::array<std::uint64_t, D> x;
      for (int k = 0; k < D; ++k)
        x[k] = hi[k] > lo[k] ? std::uint64_t((q[i][k] - lo[k]) / (hi[k] - lo[k]) * cells) : 0;
      std::uint64_t code = 0;
      for (int b = bits - 1; b >= 0; --b)
        for (int k = 0; k < D; ++k) code = code << 1 | (x[k] >> b & 1);
      key[i] = {code, i};
    });
    tbb::parallel_sort(key.begin(), key.end());
    for (std::size_t a = 0; a < key.size();) {  // coinciding sites share a key
      std::size_t b = a + 1;
      while (b < key.size() && key[b].first == key[a].first) ++b;
      for (std::size_t u = a; u < b; ++u)
        for (std::size_t v = u + 1; v < b; ++v)
          if (q[key[u].second] == q[key[v].second])
            throw invalid_input("PowerDiagram: sites " + std::to_string(key[u].second) + " and " +
                                std::to_string(key[v].second) + " coincide at " + to_string(q[key[u].second]));
      a = b;
    }
    std::vector<Index> order(q.size());
    for (Index k = 0; k < n; ++k) order[k] = key[k].second;
    return order;
  }
  template <class Dom>
  static void check_inside(const Dom& d, std::span<const Point> q) {
    std::vector<HalfSpace<D, Scalar>> planes;  // the mirrors' hyperplanes (convex clipping)
    if constexpr (!Dom::is_periodic) planes = d.halfspaces();
    for (std::size_t i = 0; i < q.size(); ++i) {
      const Point& x = q[i];
      switch (site_placement(d, planes, x)) {
        case SitePlacement::inside:
          break;
        case SitePlacement::not_finite:
          throw invalid_input("PowerDiagram: site " + std::to_string(i) + " has a non-finite coordinate");
        case SitePlacement::outside:
          throw invalid_input("PowerDiagram: site " + std::to_string(i) + " at " + to_string(x) +
                              (Dom::is_periodic ? " is outside the periodic box [lower, lower + period)"
                                                : " is outside the domain"));
        case SitePlacement::on_boundary:
          throw invalid_input("PowerDiagram: site " + std::to_string(i) + " at " + to_string(x) +
                              " lies on the boundary of the domain; sites must be strictly inside");
      }
    }
  }

  // ---------------------------------------------------------- triangulation
  // tbb::global_control limits the threads but not max_concurrency().
  bool parallel() const {
    return std::min<std::size_t>(std::size_t(tbb::this_task_arena::max_concurrency()),
                                 tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)) > 1;
  }

  void build_triangulation() {
    const Index n = size();
    points_.resize(n);
    point_weights_.resize(n);
    origin_.resize(n);
    source_.resize(n);
    for (Index k = 0; k < n; ++k) {
      points_[k] = sites_[order_[k]];
      point_weights_[k] = weights_[order_[k]];
      origin_[k] = source_[k] = k;
    }
    ghost_plane_.clear();
    ghost_shift_.clear();
    framed_ = false;
    rt_.clear();
    rt_.insert(std::span<const Point>(points_), std::span<const Scalar>(point_weights_), 0, parallel());
    rt_.extract(cells_, n, detail::keep_all, /*adjacency=*/false);  // enough to place the ghosts
    centers_current_ = false;
    std::visit([&](const auto& d) { add_ghosts(d); }, domain_);
  }

  /// A ghost copying the weight of internal site `source`; origin: see origin_.
  /// 2D: four points far outside Ω and every ghost (8 times Ω's size away),
  /// the corners of the triangulation's convex hull, which then never changes
  /// when the sites move a little (repair_triangulation). They never own
  /// anything near Ω, so they change no measure.
  void add_frame() {
    const auto [lo, hi] = std::visit([](const auto& d) { return std::pair<Point, Point>(d.lower(), d.upper()); }, domain_);
    const Point c = (lo + hi) / 2;
    const Scalar r = Scalar(8) * (hi - lo).maxCoeff();
    for (const Point& corner : {Point(-1, -1), Point(1, -1), Point(1, 1), Point(-1, 1)}) {
      const Index g = Index(points_.size());
      add_ghost(c + r * corner, 0, -1, fixed_ghost, Point::Zero());
      source_[std::size_t(g)] = g;  // its own weight, 0
      point_weights_[std::size_t(g)] = 0;
    }
    framed_ = true;
  }
  static constexpr int fixed_ghost = -2;  // ghost_plane_ of a frame point
  /// plane: the mirror's hyperplane in the domain's halfspaces(), or -1 for a
  /// periodic copy at points_[source] + shift (moved sites move their ghosts).
  void add_ghost(const Point& p, Index source, Index origin, int plane, const Point& shift) {
    ghost_plane_.push_back(plane);
    ghost_shift_.push_back(shift);
    points_.push_back(p);
    point_weights_.push_back(point_weights_[source]);
    origin_.push_back(origin);
    source_.push_back(source);
  }
  void insert_ghosts_from(Index first) {
    if constexpr (D == 2)
      if (!framed_) add_frame();
    const Index total = Index(points_.size());
    rt_.insert(std::span<const Point>(points_).subspan(first), std::span<const Scalar>(point_weights_).subspan(first),
               first, parallel());
    // Cells of ghosts only are never measured; 2D keeps them for repair_triangulation.
    rt_.extract(cells_, total, D == 2 ? detail::keep_all : size());
    centers_current_ = false;
  }

  /// 2D: the last triangulation, with the points (when the sites moved) and
  /// weights updated, flipped to regularity (detail::flip_to_regular hides
  /// and reinserts points as the weights say). A move that turns triangles
  /// over is done in stages (move_in_stages). A cell that grew past a
  /// bounding hyperplane gets the mirrors it lacks, inserted the same way.
  /// False (then the caller rebuilds) when the number of sites changed, when
  /// the stages do not get the points to their new positions, when flips
  /// cannot do it, or when the ghosts still do not clip every cell to the
  /// domain.
  bool repair_triangulation() {
    if constexpr (D != 2) {
      return false;
    } else {
      if (cells_.dimension != 2 || cells_.adjacent.empty() || Index(order_.size()) != size()) return false;
      if (sites_changed_) moved_from_.assign(points_.begin(), points_.end());
      const bool embedded = !sites_changed_ || std::visit([&](const auto& d) { return move_points(d); }, domain_);
      tbb::parallel_for(tbb::blocked_range<Index>(0, size(), 8192), [&](const auto& r) {
        for (Index k = r.begin(); k < r.end(); ++k) point_weights_[k] = weights_[order_[k]];
      });
      for (std::size_t g = std::size_t(size()); g < points_.size(); ++g) point_weights_[g] = point_weights_[source_[g]];
      if (!embedded && !move_in_stages()) return false;
      centers_current_ = false;
      if (!detail::flip_to_regular(cells_, points_, point_weights_)) return false;
      for (int round = 0; !std::visit([&](const auto& d) { return ghosts_still_clip(d); }, domain_); ++round) {
        if (round == 3 || !std::visit([&](const auto& d) { return add_missing_mirrors(d); }, domain_)) return false;
        centers_current_ = false;
        if (!detail::flip_to_regular(cells_, points_, point_weights_, /*regular=*/true)) return false;
      }
      staged_repairs_ += !embedded;
      return true;
    }
  }
  /// Lawson's flips need an embedded triangulation. When the points' move
  /// (from moved_from_ to points_) turns some triangles over, the points go
  /// there in up to three stages: each along the largest fraction 1/2, 1/4,
  /// 1/8 or 1/16 of the remaining way that keeps every triangle's orientation
  /// (is_embedded, exact), where the triangulation is flipped to regular. The
  /// triangles that were about to turn over are flipped away first, as in a
  /// kinetic triangulation, in a few steps instead of one per event. True
  /// when the triangulation is embedded at the points' new positions
  /// (points_). A Lloyd step at 10^6 sites: 0.3–0.8 s, against 1.0–1.4 s for
  /// a rebuild.
  bool move_in_stages() {
    if constexpr (D == 2) {
      // A site that crossed a periodic boundary (wrapped) or moved across a
      // quarter of Ω goes back to the rebuild at once.
      const Scalar far =
          std::visit([](const auto& d) { return Scalar((d.upper() - d.lower()).maxCoeff()); }, domain_) / 4;
      const bool jumped = tbb::parallel_reduce(
          tbb::blocked_range<std::size_t>(0, points_.size(), 8192), false,
          [&](const auto& r, bool j) {
            for (std::size_t k = r.begin(); k < r.end() && !j; ++k)
              j = (points_[k] - moved_from_[k]).cwiseAbs().maxCoeff() > far;
            return j;
          },
          std::logical_or<>());
      if (jumped) return false;
      const LargeVector<Point> to(points_.begin(), points_.end());
      auto go = [&](Scalar t) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, to.size(), 8192), [&](const auto& r) {
          for (std::size_t k = r.begin(); k < r.end(); ++k) points_[k] = moved_from_[k] + t * (to[k] - moved_from_[k]);
        });
        return detail::is_embedded(cells_, points_);
      };
      for (int stage = 0; stage < 3; ++stage) {
        Scalar t = Scalar(0.5);
        while (!go(t))
          if ((t /= 2) < Scalar(1) / 16) return false;
        centers_current_ = false;
        if (!detail::flip_to_regular(cells_, points_, point_weights_)) return false;
        std::copy(points_.begin(), points_.end(), moved_from_.begin());
        if (go(1)) return true;
      }
    }
    return false;
  }
  /// The sites at their new positions, in the internal order of the last
  /// build, and their ghosts with them; true if the triangulation still is one.
  template <class Dom>
  bool move_points(const Dom& d) {
    std::vector<HalfSpace<D, Scalar>> planes;
    if constexpr (!Dom::is_periodic) planes = d.halfspaces();
    const Index n = size();
    tbb::parallel_for(tbb::blocked_range<Index>(0, n, 8192), [&](const auto& r) {
      for (Index k = r.begin(); k < r.end(); ++k) points_[k] = sites_[order_[k]];
    });
    for (std::size_t g = std::size_t(n); g < points_.size(); ++g) {
      const std::size_t k = g - std::size_t(n);
      if (ghost_plane_[k] == fixed_ghost) continue;
      const Point& p = points_[source_[g]];
      points_[g] = ghost_plane_[k] >= 0 ? planes[std::size_t(ghost_plane_[k])].reflect(p) : Point(p + ghost_shift_[k]);
    }
    centers_current_ = false;
    return detail::is_embedded(cells_, points_);
  }
  /// Convex domains: every real cell lies in Ω, i.e. the circumcenters of the
  /// triangles around real sites are not beyond any bounding hyperplane (see
  /// add_ghosts: inside Ω the mirrors never take anything from a site).
  template <class Dom>
    requires(!Dom::is_periodic)
  bool ghosts_still_clip(const Dom& d) {
    const Index n = size();
    const auto planes = d.halfspaces();
    const Scalar tol = Scalar(1e-12) * (d.upper() - d.lower()).norm();
    compute_centers();  // the measures use them next
    std::atomic<bool> inside = true;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells_.cells.size(), 1024), [&](const auto& r) {
      for (std::size_t c = r.begin(); c != r.end() && inside.load(std::memory_order_relaxed); ++c) {
        if (!detail::has_vertex_below(cells_.cells[c], n)) continue;
        const Point& x = centers_[c];
        for (const auto& h : planes)
          if (h.signed_distance(x) > tol) inside.store(false, std::memory_order_relaxed);
      }
    });
    return inside.load();
  }
  /// Convex domains, after ghosts_still_clip failed: a mirror across each
  /// hyperplane that a real site's cell reaches (within add_ghosts' slack)
  /// when the site has none there, appended as a point that is not a vertex
  /// yet. False when none is missing.
  template <class Dom>
    requires(!Dom::is_periodic)
  bool add_missing_mirrors(const Dom& d) {
    const Index n = size();
    const auto planes = d.halfspaces();
    const std::size_t m = planes.size();
    const Scalar reach = mirror_reach(d);
    std::vector<char> mirrored(std::size_t(n) * m, 0);
    for (std::size_t g = std::size_t(n); g < points_.size(); ++g)
      if (const int p = ghost_plane_[g - std::size_t(n)]; p >= 0) mirrored[std::size_t(source_[g]) * m + std::size_t(p)] = 1;
    const std::size_t before = points_.size();
    for (std::size_t c = 0; c < cells_.cells.size(); ++c) {  // centers_ is current: ghosts_still_clip computed it
      if (!detail::has_vertex_below(cells_.cells[c], n)) continue;
      for (std::size_t p = 0; p < m; ++p) {
        if (planes[p].signed_distance(centers_[c]) <= -reach) continue;
        for (Index v : cells_.cells[c])
          if (v < n && !mirrored[std::size_t(v) * m + p]) {
            mirrored[std::size_t(v) * m + p] = 1;
            add_ghost(planes[p].reflect(points_[v]), v, -1, int(p), Point::Zero());
          }
      }
    }
    cells_.present.resize(points_.size(), 0);
    cells_.on_hull.resize(points_.size(), 0);
    return points_.size() > before;
  }
  template <class Dom>
    requires(Dom::is_periodic)
  bool add_missing_mirrors(const Dom&) {
    return false;  // the periodic copies' margin is fixed per build
  }
  template <class Dom>
    requires(Dom::is_periodic)
  bool ghosts_still_clip(const Dom& d) {
    const Scalar w_max = *std::max_element(weights_.begin(), weights_.end());
    return periodic_copies_cover(d.lower(), d.upper(), periodic_margin_, w_max);
  }

  /// How close to a bounding hyperplane a cell must come to get mirrors there:
  /// a tenth of the mean spacing (see add_ghosts), plus round-off.
  template <class Dom>
  Scalar mirror_reach(const Dom& d) const {
    const Scalar h = std::pow(Scalar(d.volume()) / Scalar(size()), Scalar(1) / D);
    return Scalar(1e-12) * (d.upper() - d.lower()).norm() + Scalar(0.1) * h;
  }
  /// Convex domains: mirrors across the hyperplanes each cell crosses.
  template <class Dom>
    requires(!Dom::is_periodic)
  void add_ghosts(const Dom& d) {
    const Index n = size();
    const auto planes = d.halfspaces();
    // crossed_[i * words + p / 64] bit p: a vertex of cell i lies on, beyond or
    // within `reach` of plane p. One circumcenter per simplex, or'ed into its
    // real vertices. The slack of a tenth of the mean spacing h costs a few
    // more mirrors and lets repair_triangulation keep them while the weights
    // move the cells a little.
    const Scalar reach = mirror_reach(d);
    const std::size_t words = (planes.size() + 63) / 64;
    crossed_.assign(std::size_t(n) * words, 0);
    if (cells_.dimension == D)
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells_.cells.size(), 1024), [&](const auto& r) {
        std::vector<std::uint64_t> mask(words);
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
          const auto& cell = cells_.cells[c];
          const Point x = weighted_circumcenter<D, D, Scalar>(cell, points_, point_weights_);
          std::fill(mask.begin(), mask.end(), 0);
          for (std::size_t p = 0; p < planes.size(); ++p)
            if (planes[p].signed_distance(x) > -reach) mask[p / 64] |= std::uint64_t(1) << (p % 64);
          for (Index v : cell)
            for (std::size_t w = 0; w < words; ++w)
              if (mask[w]) std::atomic_ref<std::uint64_t>(crossed_[std::size_t(v) * words + w]).fetch_or(mask[w]);
        }
      });
    for (Index i = 0; i < n; ++i) {
      if (!cells_.present[i]) continue;
      const bool all = cells_.on_hull[i] || cells_.dimension < D;
      for (std::size_t p = 0; p < planes.size(); ++p)
        if (all || (crossed_[std::size_t(i) * words + p / 64] >> (p % 64) & 1))
          add_ghost(planes[p].reflect(points_[i]), i, -1, int(p), Point::Zero());
    }
    insert_ghosts_from(n);
  }

  /// Periodic box: translated copies within a margin that grows until every
  /// power ball of a real site's cell provably contains no missing copy:
  /// a copy at distance >= d from a vertex c has power >= d^2 - w_max, so
  /// d^2 >= |c - q_i|^2 - w_i + w_max suffices.
  template <class Dom>
    requires(Dom::is_periodic)
  void add_ghosts(const Dom& d) {
    const Index n = size();
    const Point L = d.period(), lo = d.lower(), hi = d.upper();
    const Scalar w_max = *std::max_element(weights_.begin(), weights_.end());
    const Scalar w_min = *std::min_element(weights_.begin(), weights_.end());
    Scalar margin = Scalar(2.5) * std::pow(d.volume() / Scalar(n), Scalar(1) / D) + std::sqrt(w_max - w_min);
    margin = std::min(margin, L.maxCoeff());
    Scalar added_margin = 0;  // copies within this margin are already inserted
    const Scalar max_margin = Scalar(2) * L.maxCoeff();
    for (;;) {
      const Index first = Index(points_.size());
      const int reach = int(std::ceil(margin / L.minCoeff()));
      std::array<int, D> z;
      z.fill(-reach);
      for (;;) {
        Point t;
        bool zero = true;
        for (int k = 0; k < D; ++k) {
          t[k] = z[k] * L[k];
          zero = zero && z[k] == 0;
        }
        if (!zero)
          for (Index i = 0; i < n; ++i) {
            const Point y = points_[i] + t;
            auto dist_out = [&](Scalar m) {  // distance from y to the outside of the box grown by m
              Scalar dd = std::numeric_limits<Scalar>::max();
              for (int k = 0; k < D; ++k) dd = std::min({dd, y[k] - (lo[k] - m), (hi[k] + m) - y[k]});
              return dd;
            };
            // Inserted by an earlier round: within the closed box grown by
            // added_margin. The first round adds every copy, also those on an
            // upper face (the sites themselves lie in [lo, hi)).
            const bool inserted = added_margin > 0 && dist_out(added_margin) >= 0;
            if (dist_out(margin) >= 0 && !inserted) add_ghost(y, i, i, -1, t);
          }
        int k = 0;
        while (k < D && ++z[k] > reach) z[k++] = -reach;
        if (k == D) break;
      }
      added_margin = margin;
      insert_ghosts_from(first);
      periodic_margin_ = margin;
      if (periodic_copies_cover(lo, hi, margin, w_max)) return;
      if (margin >= max_margin)
        throw numerical_error("PowerDiagram: periodic copies within twice the period do not cover every cell; "
                              "the weights are too spread for a periodic power diagram with non-empty cells");
      margin = std::min(Scalar(2) * margin, max_margin);
    }
  }
  bool periodic_copies_cover(const Point& lo, const Point& hi, Scalar margin, Scalar w_max) {
    if (cells_.dimension < D) return false;
    for (Index i = 0; i < size(); ++i)
      if (cells_.present[i] && cells_.on_hull[i]) return false;
    // One circumcenter per simplex, checked against each of its real vertices.
    compute_centers();  // D <= 3: kept for the measures
    std::atomic<bool> covered = true;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells_.cells.size(), 1024), [&](const auto& r) {
      for (std::size_t k = r.begin(); k != r.end() && covered.load(std::memory_order_relaxed); ++k) {
        const auto& cell = cells_.cells[k];
        const Point c = D <= 3 ? centers_[k] : weighted_circumcenter<D, D, Scalar>(cell, points_, point_weights_);
        Scalar dd = std::numeric_limits<Scalar>::max();
        for (int m = 0; m < D; ++m) dd = std::min({dd, c[m] - (lo[m] - margin), (hi[m] + margin) - c[m]});
        for (Index i : cell)
          if (i < size() && (dd <= 0 || dd * dd < (c - points_[i]).squaredNorm() - point_weights_[i] + w_max))
            covered.store(false, std::memory_order_relaxed);
      }
    });
    return covered.load();
  }

  /// vertex -> incident cells, for the real sites, each list in the cells' order.
  void build_incidence() {
    const Index n = size();
    incidence_begin_.assign(n + 1, 0);
    for (const auto& c : cells_.cells)
      for (Index v : c)
        if (v < n) ++incidence_begin_[v + 1];
    for (Index i = 0; i < n; ++i) incidence_begin_[i + 1] += incidence_begin_[i];
    incidence_.resize(incidence_begin_[n]);
    LargeVector<Index> fill(incidence_begin_.begin(), incidence_begin_.end() - 1);
    for (Index c = 0; c < Index(cells_.cells.size()); ++c)
      for (Index v : cells_.cells[c])
        if (v < n) incidence_[fill[v]++] = c;
  }

  // --------------------------------------------------------------- measures
  /// D <= 3: c_σ once per simplex of cells_ (for the fast 2D/3D assembly and
  /// the checks of the ghosts), unless still current.
  void compute_centers() {
    if constexpr (D == 2 || D == 3) {
      if (centers_current_) return;
      centers_.resize(cells_.cells.size());
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells_.cells.size(), 4096), [&](const auto& r) {
        for (std::size_t c = r.begin(); c != r.end(); ++c)
          centers_[c] = weighted_circumcenter<D, D, Scalar>(cells_.cells[c], points_, point_weights_);
      });
      centers_current_ = true;
    }
  }

  /// update()'s first part: the triangulation repaired, or rebuilt.
  void triangulate();
  void compute_measures() {
    const Index n = size();
    build_incidence();  // here, not in triangulate(): a trial with hidden sites never needs it
    cell_measures_.resize(n);
    compute_centers();
    constexpr Index grain = 256;
    const Index chunks = (n + grain - 1) / grain;
    auto& chunk_facets = chunk_facets_;  // kept: rebuilds reuse the storage
    chunk_facets.resize(chunks);
    tbb::enumerable_thread_specific<MeasureScratch> scratches;  // per thread: no allocation per chunk
    tbb::parallel_for(Index(0), chunks, [&](Index chunk) {
      MeasureScratch& scratch = scratches.local();
      auto& out = chunk_facets[chunk];
      out.clear();
      for (Index i = chunk * grain; i < std::min(n, (chunk + 1) * grain); ++i) measure_cell(i, scratch, out);
    });
    std::vector<std::size_t> offset(chunks + 1, 0);
    for (Index c = 0; c < chunks; ++c) offset[c + 1] = offset[c] + chunk_facets[c].size();
    facets_.resize(offset[chunks]);
    tbb::parallel_for(Index(0), chunks, [&](Index c) {
      std::copy(chunk_facets[c].begin(), chunk_facets[c].end(), facets_.begin() + offset[c]);
    });
    publish_measures();
    std::visit([&](const auto& d) { clip_to_domain(d); }, domain_);
  }

  /// The measures of one cell, in the internal order: measure_cell writes one
  /// record per site sequentially, publish_measures gathers them.
  struct CellMeasures {
    Scalar volume = 0, second_moment = 0, boundary_area = 0;
    Point centroid = Point::Constant(std::numeric_limits<Scalar>::quiet_NaN());  // NaN: hidden
    Point boundary_centroid = Point::Constant(std::numeric_limits<Scalar>::quiet_NaN());  // NaN: off ∂Ω
    Point boundary_normal = Point::Zero();
    Index neighbours = 0;
    bool hidden = true;
  };
  /// Per-site results from internal to the caller's order: one gather of a
  /// record per site (sequential writes).
  void publish_measures() {
    const Index n = size();
    for (auto* a : {&volume_, &second_moment_, &boundary_area_}) a->resize(n);
    for (auto* a : {&centroid_, &boundary_centroid_, &boundary_normal_}) a->resize(n);
    hidden_.resize(n);
    neighbour_count_.resize(n);
    tbb::parallel_for(tbb::blocked_range<Index>(0, n, 4096), [&](const auto& r) {
      for (Index i = r.begin(); i != r.end(); ++i) {
        const CellMeasures& m = cell_measures_[rank_[i]];
        volume_[i] = m.volume;
        second_moment_[i] = m.second_moment;
        boundary_area_[i] = m.boundary_area;
        centroid_[i] = m.centroid;
        boundary_centroid_[i] = m.boundary_centroid;
        boundary_normal_[i] = m.boundary_normal;
        hidden_[i] = m.hidden;
        neighbour_count_[i] = m.neighbours;
      }
    });
  }

  struct MeasureScratch {
    CellAccumulator<D, Scalar> acc;
    std::conditional_t<(D == 2 || D == 3), CellAssembler<D, Scalar>, char> assembler;
  };
  /// Measures of the cell of internal site k (into cell_measures_[k]).
  void measure_cell(Index k, MeasureScratch& scratch, std::vector<FacetType>& out) {
    auto& acc = scratch.acc;
    const Index i = order_[k];
    CellMeasures& m = cell_measures_[k];
    m = CellMeasures{};
    if (!cells_.present[k]) return;
    m.hidden = false;
    if (cells_.on_hull[k])
      throw numerical_error("PowerDiagram: site " + std::to_string(i) + " has an unbounded clipped cell (internal error)");
    acc.reset();
    const std::span<const Index> incident(incidence_.data() + incidence_begin_[k],
                                          std::size_t(incidence_begin_[k + 1] - incidence_begin_[k]));
    if constexpr (D == 2 || D == 3) {
      scratch.assembler.assemble(k, incident, cells_, centers_, points_, point_weights_, acc);
    } else {
      for (Index c : incident) accumulate_flags<D, D, Scalar>(k, cells_.cells[c], points_, point_weights_, acc);
    }
    m.volume = acc.volume;
    m.second_moment = acc.second_moment;
    m.centroid = acc.moment / acc.volume;
    const Scalar area_tol = Scalar(1e-12) * std::pow(std::abs(acc.volume), Scalar(D - 1) / D);
    const Point qi = points_[k];
    Scalar b_area = 0;
    Point b_moment = Point::Zero(), b_normal = Point::Zero();
    const std::size_t first = out.size();
    for (const auto& f : acc.facets) {
      const Point qj = points_[f.j];
      const Point diff = qj - qi;
      const Scalar l = diff.norm();
      if (origin_[f.j] < 0) {  // mirror ghost: this facet lies on ∂Ω
        b_area += f.area;
        b_moment += f.moment;
        b_normal += f.area * diff / l;
        continue;
      }
      if (std::abs(f.area) > area_tol) ++m.neighbours;
      const Index o = order_[origin_[f.j]];
      const Point shift = qj - points_[origin_[f.j]];
      // each facet once, from its site of smaller index (periodic self-facets: positive shift)
      const bool mine = o > i || (o == i && std::lexicographical_compare(Point::Zero().eval().data(),
                                                                       Point::Zero().eval().data() + D,
                                                                       shift.data(), shift.data() + D));
      if (!mine) continue;
      FacetType facet;
      facet.i = i;
      facet.j = o;
      facet.area = f.area;
      facet.length = l;
      facet.centroid = f.area != 0 ? Point(f.moment / f.area) : Point(qi + diff / 2);
      facet.shift = shift;
      out.push_back(facet);
    }
    std::sort(out.begin() + first, out.end(), [](const FacetType& a, const FacetType& b) {
      if (a.j != b.j) return a.j < b.j;
      return std::lexicographical_compare(a.shift.data(), a.shift.data() + D, b.shift.data(), b.shift.data() + D);
    });
    m.boundary_area = b_area;
    m.boundary_normal = b_normal;
    if (b_area != 0) m.boundary_centroid = b_moment / b_area;
  }

  template <class Dom>
  void clip_to_domain(const Dom& d) {
    if constexpr (requires { d.clip_cell_measures(Point(), std::vector<Point>(), std::vector<Index>()); }) {
      clip_cells_nonconvex(d);
    }
  }

  /// Non-convex domains (Polygon2): intersect every bounding-box-clipped cell
  /// with the domain and recompute its measures from the pieces.
  template <class Dom>
  void clip_cells_nonconvex(const Dom& d)
    requires(D == 2)
  {
    const Index n = size();
    std::vector<std::vector<FacetType>> per_site(n);
    tbb::parallel_for(Index(0), n, [&](Index i) {
      if (hidden_[i]) return;
      std::vector<Point> poly;
      std::vector<Index> labels;
      convex_cell_polygon(i, poly, labels);
      for (auto& l : labels)
        if (l >= n) l = -1;  // mirror ghost: an edge on the bounding box
      const auto m = d.clip_cell_measures(sites_[i], poly, labels);
      hidden_[i] = m.area > 0 ? 0 : 1;  // the cell may lie outside Ω (weights)
      volume_[i] = m.area;
      second_moment_[i] = m.second_moment;
      centroid_[i] = m.area > 0 ? Point(m.moment / m.area) : Point::Constant(std::numeric_limits<Scalar>::quiet_NaN());
      boundary_area_[i] = m.boundary_length;
      boundary_normal_[i] = m.boundary_normal;
      boundary_centroid_[i] = m.boundary_length > 0 ? Point(m.boundary_moment / m.boundary_length)
                                                    : Point::Constant(std::numeric_limits<Scalar>::quiet_NaN());
      neighbour_count_[i] = 0;
      const Scalar length_tol = Scalar(1e-12) * std::sqrt(std::abs(m.area));
      for (const auto& s : m.segments) {  // one segment per neighbour (pieces merged)
        if (s.label < 0 || s.label >= n) continue;
        if (s.length > length_tol) ++neighbour_count_[i];
        if (s.label < i) continue;
        FacetType f;
        f.i = i;
        f.j = s.label;
        f.area = s.length;
        f.length = (sites_[s.label] - sites_[i]).norm();
        f.centroid = s.length > 0 ? Point(s.moment / s.length) : Point((sites_[i] + sites_[s.label]) / 2);
        f.shift = Point::Zero();
        per_site[i].push_back(f);
      }
    });
    facets_.clear();
    for (auto& v : per_site) facets_.insert(facets_.end(), v.begin(), v.end());
  }
  template <class Dom>
  void clip_cells_nonconvex(const Dom&)
    requires(D != 2)
  {}

  void convex_cell_polygon(Index i, std::vector<Point>& poly, std::vector<Index>& labels) const
    requires(D == 2)
  {
    poly.clear();
    labels.clear();
    if (i < 0 || i >= size() || hidden_[i]) return;
    rank_polygon(rank_[i], poly, labels);
  }
  /// convex_cell_polygon of internal site k (buffers cleared by the caller).
  void rank_polygon(Index k, std::vector<Point>& poly, std::vector<Index>& labels) const
    requires(D == 2)
  {
    const Index n = size();
    const Index count = incidence_begin_[k + 1] - incidence_begin_[k];
    if (count == 0) return;
    // Counter-clockwise around q_k: triangle (k, a, b), positively oriented,
    // hands over to its neighbour across edge (k, b), the one opposite a; the
    // cell's vertex is the triangle's circumcenter, its edge to the next
    // vertex separates k from b.
    const Index start = incidence_[incidence_begin_[k]];
    Index t = start;
    for (Index step = 0; step < count; ++step) {
      const auto& s = cells_.cells[t];
      const auto ccw = detail::counter_clockwise_from(k, s, cells_.orientation[t], t);
      const int pa = ccw[1], pb = ccw[2];
      poly.push_back(centers_[t]);
      labels.push_back(s[pb] < n ? order_[s[pb]] : s[pb]);
      t = cells_.adjacent[t][pa];
      if (t < 0 || (t == start) != (step + 1 == count))
        throw numerical_error("PowerDiagram: cell " + std::to_string(order_[k]) + " is not closed (internal error)");
    }
  }

  AnyDomain<D> domain_;
  PointList<D, Scalar> sites_;
  std::vector<Scalar> weights_;
  // sites followed by ghosts; origin_[k] = real site a ghost copies, -1 for mirrors
  LargeVector<Point> points_;
  LargeVector<Point> moved_from_;  // repair_triangulation: the points before a move
  LargeVector<Scalar> point_weights_;
  std::vector<Index> origin_;  // (internal indices)
  std::vector<Index> source_;  // every point: the internal site whose weight it carries
  std::vector<int> ghost_plane_;      // per ghost (points_[n + k]): its mirror plane, -1 for a periodic copy, fixed_ghost
  bool framed_ = false;               // 2D: add_frame done for this build
  PointList<D, Scalar> ghost_shift_;  // per ghost: a periodic copy's translation
  Scalar periodic_margin_ = 0;  // periodic box: the copies cover the box grown by this
  bool sites_changed_ = true;   // set_sites since the last update (a repair moves the points first)
  std::vector<Index> sorted_order_;  // set_sites: the sites' Morton order, for the next rebuild
  std::size_t repaired_updates_ = 0, staged_repairs_ = 0;
  std::vector<Index> order_, rank_;  // internal index -> caller's, and back
  RegularTriangulation<D, Traits> rt_;
  TriangulationCells<D> cells_;
  LargeVector<Index> incidence_begin_, incidence_;
  LargeVector<std::uint64_t> crossed_;  // add_ghosts: planes crossed by each cell
  LargeVector<Point> centers_;          // D <= 3: weighted circumcenter of cells_.cells[c]
  bool centers_current_ = false;        // centers_ match cells_ and the weights (reset where they change)
  bool measures_pending_ = false;       // update_unless_hidden() skipped the measures
  std::vector<std::vector<FacetType>> chunk_facets_;  // compute_measures: facets per chunk of sites
  LargeVector<CellMeasures> cell_measures_;           // compute_measures: per internal index
  // results
  LargeVector<Scalar> volume_, second_moment_, boundary_area_;
  LargeVector<Point> centroid_, boundary_centroid_, boundary_normal_;
  LargeVector<char> hidden_;
  LargeVector<Index> neighbour_count_;
  LargeVector<FacetType> facets_;
};

template <int D, class Traits>
void PowerDiagram<D, Traits>::update() {
  triangulate();
  compute_measures();
}

template <int D, class Traits>
bool PowerDiagram<D, Traits>::update_unless_hidden() {
  triangulate();
  const Index n = size();
  bool polygon = false;
  if constexpr (D == 2) polygon = std::holds_alternative<Polygon2>(domain_);
  const bool hidden = std::find(cells_.present.begin(), cells_.present.begin() + n, 0) != cells_.present.begin() + n;
  if (!hidden || polygon) {
    compute_measures();  // Polygon2's clipping may hide more sites
    return std::find(hidden_.begin(), hidden_.end(), 1) == hidden_.end();
  }
  hidden_.resize(n);  // as compute_measures sets them: a site without triangles has no cell
  for (Index k = 0; k < n; ++k) hidden_[order_[k]] = !cells_.present[k];
  measures_pending_ = true;
  return false;
}

template <int D, class Traits>
auto PowerDiagram<D, Traits>::first_hiding(std::span<const Scalar> dw) const -> HidingWitness
  requires(D == 2)
{
  const Index n = size();
  if (Index(dw.size()) != n)
    throw invalid_input("PowerDiagram::first_hiding: " + std::to_string(dw.size()) + " weight steps for " +
                        std::to_string(n) + " sites");
  HidingWitness none;
  if (measures_pending_ || cells_.dimension != 2 || cells_.orientation.size() != cells_.cells.size() ||
      Index(incidence_begin_.size()) != n + 1)
    return none;
  constexpr Index grain = 2048;
  const Index chunks = (n + grain - 1) / grain;
  // dw in the internal order, read once per site instead of once per link
  // vertex (0.115 s against 0.135 s a pass at 10^6)
  LargeVector<Scalar> rate(static_cast<std::size_t>(n));
  tbb::parallel_for(tbb::blocked_range<Index>(0, n, 8192), [&](const auto& r) {
    for (Index k = r.begin(); k < r.end(); ++k) rate[std::size_t(k)] = dw[std::size_t(order_[k])];
  });
  // the best per chunk, merged in order: the same whatever the number of threads
  std::vector<HidingWitness> best(static_cast<std::size_t>(chunks));
  auto cross = [](const Point& u, const Point& v) { return u[0] * v[1] - u[1] * v[0]; };
  tbb::parallel_for(Index(0), chunks, [&](Index chunk) {
    struct End {
      Index v;
      Point u;        // position relative to the site
      Scalar h, dh;   // lifted height |u|² - w, and its rate -dw
    };
    std::vector<std::array<End, 2>> edge;  // the link's edges, counter-clockwise around the site
    HidingWitness& out = best[std::size_t(chunk)];
    for (Index k = chunk * grain; k < std::min(n, (chunk + 1) * grain); ++k) {
      if (!cells_.present[std::size_t(k)]) continue;
      const Point& q = points_[k];
      auto end = [&](Index v) {  // ghosts (v >= n) are only placeholders: the tests use real sites
        const Point u = points_[v] - q;
        return End{v, u, u.squaredNorm() - point_weights_[v], v < n ? -rate[std::size_t(v)] : Scalar(0)};
      };
      edge.clear();
      for (Index c = incidence_begin_[k]; c < incidence_begin_[k + 1]; ++c) {
        const Index t = incidence_[c];
        const auto& s = cells_.cells[std::size_t(t)];
        const auto ccw = detail::counter_clockwise_from(k, s, cells_.orientation[std::size_t(t)], t);
        edge.push_back({end(s[ccw[1]]), end(s[ccw[2]])});
      }
      // The apex: the real neighbour whose lifted point drops fastest (every
      // link vertex starts one edge); the fan from it over the link.
      const End* x = nullptr;
      for (const auto& e : edge)
        if (e[0].v < n && (!x || e[0].dh < x->dh)) x = &e[0];
      if (!x) continue;
      const Scalar h = -point_weights_[k], dh = -rate[std::size_t(k)];
      for (const auto& [b, c] : edge) {
        if (b.v >= n || c.v >= n || b.v == x->v || c.v == x->v) continue;
        // q inside (x, b, c): barycentric weights cross(u_b, u_c), cross(u_c, u_x), cross(u_x, u_b) > 0
        const Scalar lx = cross(b.u, c.u), lb = cross(c.u, x->u), lc = cross(x->u, b.u);
        if (!(lx > 0 && lb > 0 && lc > 0)) continue;
        const Scalar sum = lx + lb + lc;
        // above the plane: g(t) = h(t) - Σ λ h_v(t) > 0, linear in t
        const Scalar g0 = h - (lx * x->h + lb * b.h + lc * c.h) / sum;
        const Scalar g1 = dh - (lx * x->dh + lb * b.dh + lc * c.dh) / sum;
        if (!(g1 > 0)) continue;
        const Scalar t = std::max(Scalar(0), -g0 / g1);
        if (t < out.step) out = {t, order_[k], {order_[x->v], order_[b.v], order_[c.v]}};
      }
    }
  });
  for (const auto& b : best)
    if (b.step < none.step) none = b;
  return none;
}

template <int D, class Traits>
bool PowerDiagram<D, Traits>::hidden_by(const HidingWitness& h) const
  requires(D == 2)
{
  const Index n = size();
  if (h.site < 0 || h.site >= n) return false;
  for (Index v : h.by)
    if (v < 0 || v >= n || v == h.site) return false;
  using K = CGAL::Epick;
  const auto orientation = K().orientation_2_object();
  auto bare = [&](Index i) { return K::Point_2(sites_[i][0], sites_[i][1]); };
  auto weighted = [&](Index i) { return K::Weighted_point_2(bare(i), weights_[i]); };
  auto [x, b, c] = h.by;
  const auto turn = orientation(bare(x), bare(b), bare(c));
  if (turn == CGAL::COLLINEAR) return false;
  if (turn == CGAL::RIGHT_TURN) std::swap(b, c);
  const auto q = bare(h.site);
  if (orientation(bare(x), bare(b), q) != CGAL::LEFT_TURN || orientation(bare(b), bare(c), q) != CGAL::LEFT_TURN ||
      orientation(bare(c), bare(x), q) != CGAL::LEFT_TURN)
    return false;
  return PowerSideOfOrientedPowerCircle2()(weighted(x), weighted(b), weighted(c), weighted(h.site)) ==
         CGAL::ON_NEGATIVE_SIDE;
}

template <int D, class Traits>
void PowerDiagram<D, Traits>::triangulate() {
  measures_pending_ = false;  // set again by update_unless_hidden
  if (repair_triangulation()) {
    ++repaired_updates_;
  } else {
    if (!sorted_order_.empty()) {  // the order of the sites set last
      order_ = std::move(sorted_order_);
      sorted_order_.clear();
      rank_.resize(order_.size());
      for (Index k = 0; k < Index(order_.size()); ++k) rank_[order_[k]] = k;
    }
    build_triangulation();
  }
  sites_changed_ = false;
}

}  // namespace pdm

#endif  // PDM_POWER_POWER_DIAGRAM_HPP
