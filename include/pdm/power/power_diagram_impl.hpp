#ifndef PDM_POWER_POWER_DIAGRAM_IMPL_HPP
#define PDM_POWER_POWER_DIAGRAM_IMPL_HPP
// The members of PowerDiagram<D, Traits> (power_diagram_decl.hpp) that build
// and measure the diagram; they parse CGAL. Included by power_diagram.hpp
// (header-only use) and by the compiled instances (examples/instances).
// Sections: the state; construction and validation; the triangulation
// (rebuild with ghosts, 2D repair); the measure pass and non-convex
// clipping; cells and line-search oracles (2D).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <variant>

#include "pdm/core/flag_measures.hpp"
#include "pdm/domain/any_domain.hpp"
#include "pdm/domain/visit.hpp"
#include "pdm/power/cell_assembly.hpp"
#include "pdm/power/detail/extended_triangulation.hpp"
#include "pdm/power/detail/ghost_clipping.hpp"
#include "pdm/power/detail/measure_pass.hpp"
#include "pdm/power/detail/planar_repair.hpp"
#include "pdm/power/power_diagram_decl.hpp"
#include "pdm/power/regular_triangulation.hpp"

namespace pdm {

// ------------------------------------------------------------------ state
template <int D, class Traits>
struct PowerDiagram<D, Traits>::State {
  explicit State(AnyDomain<D> d) : domain(std::move(d)) {}
  AnyDomain<D> domain;
  detail::ExtendedTriangulation<D, Traits> triangulation;
  std::conditional_t<D == 2, detail::PlanarRepair<Traits>, char> repair;
  detail::MeasurePass<D, Scalar> measure_pass;
  Scalar periodic_margin = 0;  // periodic box: the copies cover the box grown by this
};

template <int D, class Traits>
void PowerDiagram<D, Traits>::destroy(State* s) {
  delete s;
}

// --------------------------------------------- construction and validation
template <int D, class Traits>
void PowerDiagram<D, Traits>::adopt_domain(const Box<D>& d) {
  state_.reset(new State(AnyDomain<D>(d)));
}
template <int D, class Traits>
void PowerDiagram<D, Traits>::adopt_domain(const PeriodicBox<D>& d) {
  state_.reset(new State(AnyDomain<D>(d)));
}
template <int D, class Traits>
void PowerDiagram<D, Traits>::adopt_domain(const ConvexPolytope<D>& d)
  requires(D == 2 || D == 3)
{
  state_.reset(new State(AnyDomain<D>(d)));
}
template <int D, class Traits>
void PowerDiagram<D, Traits>::adopt_domain(const Polygon2& d)
  requires(D == 2)
{
  state_.reset(new State(AnyDomain<D>(d)));
}
template <int D, class Traits>
void PowerDiagram<D, Traits>::adopt_any_domain(const AnyDomain<D>& d) {
  state_.reset(new State(d));
}

template <int D, class Traits>
void PowerDiagram<D, Traits>::construct(std::span<const Point> sites, std::span<const Scalar> weights) {
  set_sites(sites);
  if (weights.empty())
    weights_.assign(sites.size(), Scalar(0));
  else
    set_weights(weights);
  update();
}

template <int D, class Traits>
const AnyDomain<D>& PowerDiagram<D, Traits>::domain() const {
  return state_->domain;
}
template <int D, class Traits>
auto PowerDiagram<D, Traits>::domain_volume() const -> Scalar {
  return std::visit([](const auto& d) { return Scalar(d.volume()); }, state_->domain);
}

template <int D, class Traits>
void PowerDiagram<D, Traits>::set_weights(std::span<const Scalar> w) {
  if (w.size() != sites_.size())
    throw invalid_input("PowerDiagram: " + std::to_string(w.size()) + " weights for " +
                        std::to_string(sites_.size()) + " sites");
  for (std::size_t i = 0; i < w.size(); ++i)
    if (!std::isfinite(w[i])) throw invalid_input("PowerDiagram: weight " + std::to_string(i) + " is not finite");
  weights_.assign(w.begin(), w.end());
}
template <int D, class Traits>
void PowerDiagram<D, Traits>::set_sites(std::span<const Point> q) {
  validate_sites(q);
  sorted_order_ = sort_spatially(q);  // adopted by the next rebuild; a repair keeps the last order
  sites_.assign(q.begin(), q.end());
  sites_changed_ = true;
  if (weights_.size() != sites_.size()) weights_.assign(sites_.size(), Scalar(0));
}

namespace detail {
/// Every site strictly inside the domain d, or invalid_input naming it.
template <int D, class Scalar, class Dom>
void check_inside(const Dom& d, std::span<const Vec<D, Scalar>> q) {
  using Point = Vec<D, Scalar>;
  std::vector<HalfSpace<D, Scalar>> planes;  // the mirrors' hyperplanes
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
}  // namespace detail

template <int D, class Traits>
void PowerDiagram<D, Traits>::validate_sites(std::span<const Point> q) const {
  if (q.empty()) throw invalid_input("PowerDiagram: no sites");
  std::visit([&](const auto& d) { detail::check_inside<D, Scalar>(d, q); }, state_->domain);
}

/// The sites in Morton order of their coordinates in the bounding box (ties
/// by index), which also brings coinciding sites together (invalid_input).
template <int D, class Traits>
std::vector<Index> PowerDiagram<D, Traits>::sort_spatially(std::span<const Point> q) {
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

// ------------------------------------------------------------ triangulation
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
  polygon = !is_convex(state_->domain);
  const auto& present = state_->triangulation.cells.present;
  const bool hidden = std::find(present.begin(), present.begin() + n, 0) != present.begin() + n;
  if (!hidden || polygon) {
    compute_measures();  // Polygon2's clipping may hide more sites
    return std::find(measures_.hidden.begin(), measures_.hidden.end(), 1) == measures_.hidden.end();
  }
  measures_.hidden.resize(n);  // as compute_measures sets them: a site without triangles has no cell
  for (Index k = 0; k < n; ++k) measures_.hidden[order_[k]] = !present[k];
  measures_pending_ = true;
  return false;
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

/// The regular triangulation of the sites, then of the ghosts that clip
/// their cells to the domain (detail::add_ghosts).
template <int D, class Traits>
void PowerDiagram<D, Traits>::build_triangulation() {
  auto& s = *state_;
  ghosts_.assign_sites(sites_, weights_, order_);
  s.triangulation.rebuild(ghosts_);
  std::visit([&](const auto& d) { detail::add_ghosts(d, s.triangulation, ghosts_, weights_, s.periodic_margin); },
             s.domain);
}

/// 2D: the last triangulation, with the points (when the sites moved) and
/// weights updated, flipped to regularity (detail::PlanarRepair). A cell that
/// grew past a bounding hyperplane gets the mirrors it lacks, inserted the
/// same way. False (then the caller rebuilds) when the number of sites
/// changed, when the stages do not get the points to their new positions,
/// when flips cannot do it, or when the ghosts still do not clip every cell
/// to the domain.
template <int D, class Traits>
bool PowerDiagram<D, Traits>::repair_triangulation() {
  if constexpr (D != 2) {
    return false;
  } else {
    auto& s = *state_;
    auto& tri = s.triangulation;
    if (tri.cells.dimension != 2 || tri.cells.adjacent.empty() || Index(order_.size()) != size()) return false;
    if (sites_changed_) s.repair.remember(ghosts_);
    const bool embedded =
        !sites_changed_ ||
        std::visit([&](const auto& d) { return s.repair.move_points(d, tri, ghosts_, sites_, order_); }, s.domain);
    tbb::parallel_for(tbb::blocked_range<Index>(0, size(), 8192), [&](const auto& r) {
      for (Index k = r.begin(); k < r.end(); ++k) ghosts_.weights[k] = weights_[order_[k]];
    });
    ghosts_.copy_weights();
    const Scalar far =
        std::visit([](const auto& d) { return Scalar((d.upper() - d.lower()).maxCoeff()); }, s.domain) / 4;
    if (!embedded && !s.repair.move_in_stages(tri, ghosts_, far)) return false;
    if (!s.repair.flip(tri, ghosts_)) return false;
    auto still_clip = [&](const auto& d) {
      return detail::ghosts_still_clip(d, tri, ghosts_, weights_, s.periodic_margin);
    };
    for (int round = 0; !std::visit(still_clip, s.domain); ++round) {
      if (round == 3 ||
          !std::visit([&](const auto& d) { return detail::add_missing_mirrors(d, tri, ghosts_); }, s.domain))
        return false;
      if (!s.repair.flip(tri, ghosts_, /*regular_already=*/true)) return false;
    }
    staged_repairs_ += !embedded;
    return true;
  }
}

// ------------------------------------------- measures, non-convex clipping
template <int D, class Traits>
void PowerDiagram<D, Traits>::compute_measures() {
  auto& tri = state_->triangulation;
  tri.build_incidence(size());  // here, not in triangulate(): a trial with hidden sites never needs it
  tri.compute_centers(ghosts_);
  state_->measure_pass.run(tri, ghosts_, order_, rank_, measures_);
  clip_to_domain();
}

namespace detail {
/// Non-convex domains (Polygon2): the measures of every bounding-box-clipped
/// cell intersected with the domain, from the pieces. The polygons come from
/// `polygon(i, poly, labels)`.
template <class Polygon, class Sites, class Measures, class CellPolygon>
void clip_cells_nonconvex(const Polygon& d, const Sites& sites, Measures& out, const CellPolygon& polygon) {
  using Point = Vec<2>;
  using Scalar = double;
  const Index n = Index(sites.size());
  std::vector<std::vector<Facet<2>>> per_site(n);
  tbb::parallel_for(Index(0), n, [&](Index i) {
    if (out.hidden[i]) return;
    std::vector<Point> poly;
    std::vector<Index> labels;
    polygon(i, poly, labels);
    for (auto& l : labels)
      if (l >= n) l = -1;  // mirror ghost: an edge on the bounding box
    const auto m = d.clip_cell_measures(sites[i], poly, labels);
    out.hidden[i] = m.area > 0 ? 0 : 1;  // the cell may lie outside Ω (weights)
    out.volume[i] = m.area;
    out.second_moment[i] = m.second_moment;
    out.centroid[i] = m.area > 0 ? Point(m.moment / m.area) : Point::Constant(std::numeric_limits<Scalar>::quiet_NaN());
    out.boundary_area[i] = m.boundary_length;
    out.boundary_normal[i] = m.boundary_normal;
    out.boundary_centroid[i] = m.boundary_length > 0 ? Point(m.boundary_moment / m.boundary_length)
                                                     : Point::Constant(std::numeric_limits<Scalar>::quiet_NaN());
    out.neighbour_count[i] = 0;
    const Scalar length_tol = Scalar(1e-12) * std::sqrt(std::abs(m.area));
    for (const auto& s : m.segments) {  // one segment per neighbour (pieces merged)
      if (s.label < 0 || s.label >= n) continue;
      if (s.length > length_tol) ++out.neighbour_count[i];
      if (s.label < i) continue;
      Facet<2> f;
      f.i = i;
      f.j = s.label;
      f.area = s.length;
      f.length = (sites[s.label] - sites[i]).norm();
      f.centroid = s.length > 0 ? Point(s.moment / s.length) : Point((sites[i] + sites[s.label]) / 2);
      f.shift = Point::Zero();
      per_site[i].push_back(f);
    }
  });
  out.facets.clear();
  for (auto& v : per_site) out.facets.insert(out.facets.end(), v.begin(), v.end());
}
}  // namespace detail

template <int D, class Traits>
void PowerDiagram<D, Traits>::clip_to_domain() {
  if constexpr (D == 2) {
    if (const auto* d = std::get_if<Polygon2>(&state_->domain))
      detail::clip_cells_nonconvex(*d, sites_, measures_, [&](Index i, auto& poly, auto& labels) {
        convex_cell_polygon(i, poly, labels);
      });
  }
}

// -------------------------------------------------------------------- cells
template <int D, class Traits>
template <class Visit>
void PowerDiagram<D, Traits>::for_each_cell_simplex(Index i, Visit&& visit) const {
  measured();
  if (measures_.hidden[i]) return;
  const auto& tri = state_->triangulation;
  const Index k = rank_[i], n = size();
  auto visit_public = [&](const Flag<D, D, Scalar>& flag) {
    if (flag.neighbour >= n) return visit(flag);
    Flag<D, D, Scalar> f = flag;
    f.neighbour = order_[flag.neighbour];
    visit(std::as_const(f));
  };
  for (Index c : tri.incident(k))
    visit_flags<D, D, Scalar>(k, tri.cells.cells[c], ghosts_.points, ghosts_.weights, visit_public);
}

template <int D, class Traits>
void PowerDiagram<D, Traits>::cell_polygon(Index i, std::vector<Point>& poly, std::vector<Index>& labels) const
  requires(D == 2)
{
  measured();
  convex_cell_polygon(i, poly, labels);
}

template <int D, class Traits>
void PowerDiagram<D, Traits>::spatial_cell_polygon(Index k, Point& site, std::vector<Point>& poly,
                                                   std::vector<Index>& labels) const
  requires(D == 2)
{
  measured();
  poly.clear();
  labels.clear();
  if (k < 0 || k >= size()) return;
  site = ghosts_.points[k];
  if (!is_convex(state_->domain) && measures_.hidden[order_[k]]) return;  // outside a non-convex Ω
  rank_polygon(k, poly, labels);
}

template <int D, class Traits>
void PowerDiagram<D, Traits>::convex_cell_polygon(Index i, std::vector<Point>& poly, std::vector<Index>& labels) const
  requires(D == 2)
{
  poly.clear();
  labels.clear();
  if (i < 0 || i >= size() || measures_.hidden[i]) return;
  rank_polygon(rank_[i], poly, labels);
}

/// convex_cell_polygon of internal site k (buffers cleared by the caller).
template <int D, class Traits>
void PowerDiagram<D, Traits>::rank_polygon(Index k, std::vector<Point>& poly, std::vector<Index>& labels) const
  requires(D == 2)
{
  const auto& tri = state_->triangulation;
  const auto& cells = tri.cells;
  const Index n = size();
  const Index count = tri.incidence_begin[k + 1] - tri.incidence_begin[k];
  if (count == 0) return;
  // Counter-clockwise around q_k: triangle (k, a, b), positively oriented,
  // hands over to its neighbour across edge (k, b), the one opposite a; the
  // cell's vertex is the triangle's circumcenter, its edge to the next
  // vertex separates k from b.
  const Index start = tri.incidence[tri.incidence_begin[k]];
  Index t = start;
  for (Index step = 0; step < count; ++step) {
    const auto& s = cells.cells[t];
    const auto ccw = detail::counter_clockwise_from(k, s, cells.orientation[t], t);
    const int pa = ccw[1], pb = ccw[2];
    poly.push_back(tri.centers[t]);
    labels.push_back(s[pb] < n ? order_[s[pb]] : s[pb]);
    t = cells.adjacent[t][pa];
    if (t < 0 || (t == start) != (step + 1 == count))
      throw numerical_error("PowerDiagram: cell " + std::to_string(order_[k]) + " is not closed (internal error)");
  }
}

// ------------------------------------------------- line-search oracles (2D)
template <int D, class Traits>
auto PowerDiagram<D, Traits>::appearance(const Point& x, Index hint) const -> std::optional<Appearance>
  requires(D == 2)
{
  const auto& cells = state_->triangulation.cells;
  if (cells.dimension != 2 || cells.adjacent.empty() || cells.cells.empty()) return std::nullopt;
  bool on_edge = false;
  const auto& points = ghosts_.points;
  const Index t =
      detail::locate(cells, points, x, hint >= 0 && hint < Index(cells.cells.size()) ? hint : 0, on_edge);
  if (t < 0) return std::nullopt;
  const auto& s = cells.cells[std::size_t(t)];
  auto cross = [](const Point& u, const Point& v) { return u[0] * v[1] - u[1] * v[0]; };
  const Point a = points[s[0]] - x, b = points[s[1]] - x, c = points[s[2]] - x;
  const Scalar area = cross(b - a, c - a);
  const std::array<Scalar, 3> lambda{cross(b, c) / area, cross(c, a) / area, cross(a, b) / area};
  const std::array<Point, 3> corner{a, b, c};
  Appearance out;
  out.triangle = t;
  for (int k = 0; k < 3; ++k) out.weight += lambda[k] * (ghosts_.weights[s[k]] - corner[k].squaredNorm());
  return out;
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
  const auto& tri = state_->triangulation;
  const auto& cells = tri.cells;
  if (measures_pending_ || cells.dimension != 2 || cells.orientation.size() != cells.cells.size() ||
      Index(tri.incidence_begin.size()) != n + 1)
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
  const auto& points = ghosts_.points;
  const auto& point_weights = ghosts_.weights;
  tbb::parallel_for(Index(0), chunks, [&](Index chunk) {
    struct End {
      Index v;
      Point u;        // position relative to the site
      Scalar h, dh;   // lifted height |u|² - w, and its rate -dw
    };
    std::vector<std::array<End, 2>> edge;  // the link's edges, counter-clockwise around the site
    HidingWitness& out = best[std::size_t(chunk)];
    for (Index k = chunk * grain; k < std::min(n, (chunk + 1) * grain); ++k) {
      if (!cells.present[std::size_t(k)]) continue;
      const Point& q = points[k];
      auto end = [&](Index v) {  // ghosts (v >= n) are only placeholders: the tests use real sites
        const Point u = points[v] - q;
        return End{v, u, u.squaredNorm() - point_weights[v], v < n ? -rate[std::size_t(v)] : Scalar(0)};
      };
      edge.clear();
      for (Index t : tri.incident(k)) {
        const auto& s = cells.cells[std::size_t(t)];
        const auto ccw = detail::counter_clockwise_from(k, s, cells.orientation[std::size_t(t)], t);
        edge.push_back({end(s[ccw[1]]), end(s[ccw[2]])});
      }
      // The apex: the real neighbour whose lifted point drops fastest (every
      // link vertex starts one edge); the fan from it over the link.
      const End* x = nullptr;
      for (const auto& e : edge)
        if (e[0].v < n && (!x || e[0].dh < x->dh)) x = &e[0];
      if (!x) continue;
      const Scalar h = -point_weights[k], dh = -rate[std::size_t(k)];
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

namespace detail {
/// The 2D power test of a kernel: Epick's through the semi-static filter of
/// power_predicates.hpp (the same signs), any other kernel's own.
template <class K>
auto power_side_of_oriented_power_circle_2() {
  if constexpr (std::is_same_v<K, CGAL::Epick>)
    return PowerSideOfOrientedPowerCircle2();
  else
    return K().power_side_of_oriented_power_circle_2_object();
}
}  // namespace detail

template <int D, class Traits>
bool PowerDiagram<D, Traits>::hidden_by(const HidingWitness& h) const
  requires(D == 2)
{
  const Index n = size();
  if (h.site < 0 || h.site >= n) return false;
  for (Index v : h.by)
    if (v < 0 || v >= n || v == h.site) return false;
  using K = typename Traits::Kernel;
  const auto orientation = K().orientation_2_object();
  auto bare = [&](Index i) { return typename K::Point_2(sites_[i][0], sites_[i][1]); };
  auto weighted = [&](Index i) { return typename K::Weighted_point_2(bare(i), weights_[i]); };
  auto [x, b, c] = h.by;
  const auto turn = orientation(bare(x), bare(b), bare(c));
  if (turn == CGAL::COLLINEAR) return false;
  if (turn == CGAL::RIGHT_TURN) std::swap(b, c);
  const auto q = bare(h.site);
  if (orientation(bare(x), bare(b), q) != CGAL::LEFT_TURN || orientation(bare(b), bare(c), q) != CGAL::LEFT_TURN ||
      orientation(bare(c), bare(x), q) != CGAL::LEFT_TURN)
    return false;
  const auto power_side = detail::power_side_of_oriented_power_circle_2<K>();
  return power_side(weighted(x), weighted(b), weighted(c), weighted(h.site)) == CGAL::ON_NEGATIVE_SIDE;
}

}  // namespace pdm

#endif  // PDM_POWER_POWER_DIAGRAM_IMPL_HPP
