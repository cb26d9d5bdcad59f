#ifndef PDM_POWER_POWER_DIAGRAM_DECL_HPP
#define PDM_POWER_POWER_DIAGRAM_DECL_HPP
// The declaration of PowerDiagram<D>: the power diagram of weighted sites
// clipped to a domain, with every measure of Chapter 2 (V_i, b_i,
// ∫|x-q_i|^2, A_ij, b_ij, l_ij and the boundary part V_i ∩ ∂Ω). Models
// MovableComplex and EmbeddedComplex.
//
// This header parses neither CGAL nor Boost.Geometry: the triangulation and
// the domain live behind an incomplete type (State), and the members that
// build and measure the diagram are defined in power_diagram_impl.hpp. Most
// code includes power/power_diagram.hpp (both). A translation unit that
// links pdm::instances (PowerDiagram<2..5> of the default traits, compiled)
// needs only this header and the extern declarations of
// pdm/instances/power_diagram.hpp. Member templates (the constructors aside)
// and for_each_cell_simplex need the implementation.
//
// Construction (exact up to rounding, any D):
//  1. the regular triangulation of the sites (CGAL 2D/3D/dD);
//  2. clipping by ghost sites (detail::GhostSet): mirrors across the bounding
//     hyperplanes of a convex domain, translated copies for a periodic box
//     (power/detail/ghost_clipping.hpp);
//  3. the measures, by the flag decomposition of core/flag_measures.hpp, one
//     independent task per chunk of sites (TBB), in an order that the input
//     fixes, so results are bitwise independent of the number of threads
//     (power/detail/measure_pass.hpp).
// In 2D, update() after new weights or sites (same number of sites) repairs
// the last triangulation by flips instead of rebuilding it
// (power/detail/planar_repair.hpp).
// Internally the sites are numbered in Morton (Z-curve) order, so that the
// cells around nearby sites are nearby in memory; every public index is the
// caller's.
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "pdm/core/concepts.hpp"
#include "pdm/core/errors.hpp"
#include "pdm/domain/any_domain_fwd.hpp"
#include "pdm/power/detail/diagram_measures.hpp"
#include "pdm/power/detail/ghost_set.hpp"
#include "pdm/power/traits.hpp"

namespace pdm {

template <int D, class Traits = EpickTraits<D>>
class PowerDiagram {
 public:
  static constexpr int dimension = D;
  using Scalar = typename Traits::Scalar;
  using Point = Vec<D, Scalar>;
  using FacetType = Facet<D, Scalar>;

  template <class Dom>
    requires DiagramDomain<Dom, D>
  PowerDiagram(const Dom& domain, std::span<const Point> sites, std::span<const Scalar> weights = {}) {
    if constexpr (std::is_same_v<Dom, AnyDomain<D>>)
      adopt_any_domain(domain);
    else
      adopt_domain(domain);
    construct(sites, weights);
  }
  template <class Dom>
    requires DiagramDomain<Dom, D>
  PowerDiagram(const Dom& domain, const PointList<D, Scalar>& sites, const std::vector<Scalar>& weights = {})
      : PowerDiagram(domain, std::span<const Point>(sites), std::span<const Scalar>(weights)) {}

  // ---- Complex ------------------------------------------------------------
  Index size() const { return Index(sites_.size()); }
  const Point& site(Index i) const { return sites_[i]; }
  Scalar weight(Index i) const { return weights_[i]; }
  Scalar volume(Index i) const { return measured(), measures_.volume[i]; }
  bool is_hidden(Index i) const { return measures_.hidden[i] != 0; }
  std::span<const FacetType> facets() const { return measured(), std::span<const FacetType>(measures_.facets); }
  // ---- EmbeddedComplex ----------------------------------------------------
  /// b_i; NaN for a hidden site.
  const Point& centroid(Index i) const { return measured(), measures_.centroid[i]; }
  /// ∫_{V_i} |x - q_i|^2 dx.
  Scalar second_moment(Index i) const { return measured(), measures_.second_moment[i]; }
  /// Measure of V_i ∩ ∂Ω.
  Scalar boundary_area(Index i) const { return measured(), measures_.boundary_area[i]; }
  /// Centroid of V_i ∩ ∂Ω (NaN when the cell does not touch ∂Ω).
  const Point& boundary_centroid(Index i) const { return measured(), measures_.boundary_centroid[i]; }
  /// ∫_{V_i ∩ ∂Ω} n dx (outward normal n); Σ_j A_ij (q_j-q_i)/l_ij + this = 0.
  const Point& boundary_normal_integral(Index i) const { return measured(), measures_.boundary_normal[i]; }
  /// Number of sites sharing with i a facet of positive measure.
  Index neighbour_count(Index i) const { return measured(), measures_.neighbour_count[i]; }

  const AnyDomain<D>& domain() const;
  std::span<const Point> sites() const { return sites_; }
  std::span<const Scalar> weights() const { return weights_; }
  std::span<const Scalar> volumes() const { return measured(), std::span<const Scalar>(measures_.volume); }
  Scalar domain_volume() const;

  // ---- MutableComplex / MovableComplex --------------------------------------
  void set_weights(std::span<const Scalar> w);
  void set_sites(std::span<const Point> q);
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
  /// and were repaired in stages (2D; see detail::PlanarRepair).
  std::size_t staged_repairs() const { return staged_repairs_; }
  /// Each site's position in the internal numbering (a Morton order of the
  /// sites of the last rebuild): sites close in it are close in space, and
  /// facets() comes in that order. Solvers number their unknowns by it for
  /// memory locality (solve_capacities).
  std::span<const Index> spatial_rank() const { return rank_; }
  /// The sites in Morton order (a permutation of 0..size()-1): loops over the
  /// cells in this order touch the diagram's memory nearly sequentially.
  std::span<const Index> spatial_order() const { return order_; }

  /// Visits the signed orthoschemes whose sum is cell i (before non-convex
  /// clipping): visit(const Flag<D, D>&); flag.neighbour >= size() marks a ghost
  /// (the facet lies on ∂Ω, or is a periodic image: see ghost_origin).
  /// Integrals over the cell of any function are the signed sums over these.
  /// (Defined in power_diagram_impl.hpp.)
  template <class Visit>
  void for_each_cell_simplex(Index i, Visit&& visit) const;
  /// For a ghost index g >= size(): the real site it copies (periodic) or -1 (mirror).
  Index ghost_origin(Index g) const {
    const Index o = ghosts_.origin[g];
    return o < 0 ? o : order_[o];
  }
  /// Position of any point of the extended triangulation (site or ghost).
  const Point& extended_point(Index g) const { return g < size() ? sites_[g] : ghosts_.points[g]; }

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
    requires(D == 2);
  /// The cell at position k of spatial_order() (k is not a site index), its
  /// site in `site`: a loop over k reads the diagram's memory sequentially,
  /// where cell_polygon(i) for random i misses the cache on every cell.
  void spatial_cell_polygon(Index k, Point& site, std::vector<Point>& poly, std::vector<Index>& labels) const
    requires(D == 2);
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
    requires(D == 2);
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
  /// Exactly (the predicates of Traits::Kernel, the weights set last): q_site
  /// lies strictly inside the triangle of `by` and its lifted point strictly
  /// above their plane, so no regular triangulation of these weights has the
  /// site.
  bool hidden_by(const HidingWitness& h) const
    requires(D == 2);

 private:
  /// The domain, the triangulation and the measure pass's scratch
  /// (power_diagram_impl.hpp).
  struct State;
  struct StateDeleter {
    void operator()(State* s) const { destroy(s); }
  };
  static void destroy(State* s);

  // ---- construction (power_diagram_impl.hpp) --------------------------------
  void adopt_domain(const Box<D>& d);
  void adopt_domain(const PeriodicBox<D>& d);
  void adopt_domain(const ConvexPolytope<D>& d)
    requires(D == 2 || D == 3);
  void adopt_domain(const Polygon2& d)
    requires(D == 2);
  void adopt_any_domain(const AnyDomain<D>& d);
  void construct(std::span<const Point> sites, std::span<const Scalar> weights);
  void validate_sites(std::span<const Point> q) const;
  static std::vector<Index> sort_spatially(std::span<const Point> q);

  /// Throws after an update_unless_hidden() that skipped the measures.
  void measured() const {
    if (measures_pending_)
      throw numerical_error(
          "PowerDiagram: no measures after update_unless_hidden() found hidden sites; call update() first");
  }
  // ---- triangulation, ghosts, 2D repair, measures (power_diagram_impl.hpp) --
  /// update()'s first part: the triangulation repaired, or rebuilt.
  void triangulate();
  void build_triangulation();
  bool repair_triangulation();
  void compute_measures();
  void clip_to_domain();
  void convex_cell_polygon(Index i, std::vector<Point>& poly, std::vector<Index>& labels) const
    requires(D == 2);
  void rank_polygon(Index k, std::vector<Point>& poly, std::vector<Index>& labels) const
    requires(D == 2);

  std::unique_ptr<State, StateDeleter> state_;
  PointList<D, Scalar> sites_;
  std::vector<Scalar> weights_;
  std::vector<Index> order_, rank_;   // internal index -> caller's, and back
  std::vector<Index> sorted_order_;   // set_sites: the sites' Morton order, for the next rebuild
  detail::GhostSet<D, Scalar> ghosts_;  // sites in the internal order, then ghosts
  detail::DiagramMeasures<D, Scalar> measures_;
  bool sites_changed_ = true;       // set_sites since the last update (a repair moves the points first)
  bool measures_pending_ = false;   // update_unless_hidden() skipped the measures
  std::size_t repaired_updates_ = 0, staged_repairs_ = 0;
};

}  // namespace pdm

#endif  // PDM_POWER_POWER_DIAGRAM_DECL_HPP
