#ifndef PDM_POWER_DETAIL_GHOST_CLIPPING_HPP
#define PDM_POWER_DETAIL_GHOST_CLIPPING_HPP
// The ghosts that clip a PowerDiagram's cells to its domain, per kind of
// domain (thesis 2.3, the clipped power diagram V_i ∩ Ω):
//  - convex domains: the mirror image of q_i across a bounding hyperplane has,
//    for every x of Ω, a power distance no smaller than q_i's, and exactly
//    bisects along that hyperplane; the mirrors of the sites whose cells
//    cross each hyperplane turn cell i into V_i ∩ Ω exactly;
//  - a periodic box: translated copies, added until they provably cover
//    every cell whatever the weights (periodic coverage).
// Each domain has add_ghosts (after a rebuild), ghosts_still_clip and
// add_missing_mirrors (after a 2D repair).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/power/detail/extended_triangulation.hpp"

namespace pdm::detail {

// --------------------------------------------------------- convex: mirrors
/// How close to a bounding hyperplane a cell must come to get mirrors there:
/// a tenth of the mean spacing (see add_ghosts), plus round-off.
template <int D, class Scalar, class Dom>
Scalar mirror_reach(const Dom& d, Index n) {
  const Scalar h = std::pow(Scalar(d.volume()) / Scalar(n), Scalar(1) / D);
  return Scalar(1e-12) * (d.upper() - d.lower()).norm() + Scalar(0.1) * h;
}

/// Convex domains: mirrors across the hyperplanes each cell crosses, inserted.
template <class Dom, int D, class Traits>
  requires(!Dom::is_periodic)
void add_ghosts(const Dom& d, ExtendedTriangulation<D, Traits>& tri,
                GhostSet<D, typename Traits::Scalar>& ghosts, const std::vector<typename Traits::Scalar>&,
                typename Traits::Scalar&) {
  using Scalar = typename Traits::Scalar;
  const Index n = ghosts.sites();
  const auto planes = d.halfspaces();
  const auto& cells = tri.cells;
  // crossed[i * words + p / 64] bit p: a vertex of cell i lies on, beyond or
  // within `reach` of plane p. One circumcenter per simplex, or'ed into its
  // real vertices. The slack of a tenth of the mean spacing h costs a few
  // more mirrors and lets the 2D repair keep them while the weights move the
  // cells a little.
  const Scalar reach = mirror_reach<D, Scalar>(d, n);
  const std::size_t words = (planes.size() + 63) / 64;
  auto& crossed = tri.crossed;
  crossed.assign(std::size_t(n) * words, 0);
  if (cells.dimension == D)
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.cells.size(), 1024), [&](const auto& r) {
      std::vector<std::uint64_t> mask(words);
      for (std::size_t c = r.begin(); c != r.end(); ++c) {
        const auto& cell = cells.cells[c];
        const Vec<D, Scalar> x = weighted_circumcenter<D, D, Scalar>(cell, ghosts.points, ghosts.weights);
        std::fill(mask.begin(), mask.end(), 0);
        for (std::size_t p = 0; p < planes.size(); ++p)
          if (planes[p].signed_distance(x) > -reach) mask[p / 64] |= std::uint64_t(1) << (p % 64);
        for (Index v : cell)
          for (std::size_t w = 0; w < words; ++w)
            if (mask[w]) std::atomic_ref<std::uint64_t>(crossed[std::size_t(v) * words + w]).fetch_or(mask[w]);
      }
    });
  for (Index i = 0; i < n; ++i) {
    if (!cells.present[i]) continue;
    const bool all = cells.on_hull[i] || cells.dimension < D;
    for (std::size_t p = 0; p < planes.size(); ++p)
      if (all || (crossed[std::size_t(i) * words + p / 64] >> (p % 64) & 1))
        ghosts.add_mirror(planes[p].reflect(ghosts.points[i]), i, int(p));
  }
  tri.insert_ghosts(ghosts, n, d.lower(), d.upper());
}

/// Convex domains: every real cell lies in Ω, i.e. the circumcenters of the
/// triangles around real sites are not beyond any bounding hyperplane (see
/// add_ghosts: inside Ω the mirrors never take anything from a site).
template <class Dom, int D, class Traits>
  requires(!Dom::is_periodic)
bool ghosts_still_clip(const Dom& d, ExtendedTriangulation<D, Traits>& tri,
                       const GhostSet<D, typename Traits::Scalar>& ghosts,
                       const std::vector<typename Traits::Scalar>&, typename Traits::Scalar) {
  using Scalar = typename Traits::Scalar;
  const Index n = ghosts.sites();
  const auto planes = d.halfspaces();
  const Scalar tol = Scalar(1e-12) * (d.upper() - d.lower()).norm();
  tri.compute_centers(ghosts);  // the measures use them next
  std::atomic<bool> inside = true;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tri.cells.cells.size(), 1024), [&](const auto& r) {
    for (std::size_t c = r.begin(); c != r.end() && inside.load(std::memory_order_relaxed); ++c) {
      if (!has_vertex_below(tri.cells.cells[c], n)) continue;
      const auto& x = tri.centers[c];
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
template <class Dom, int D, class Traits>
  requires(!Dom::is_periodic)
bool add_missing_mirrors(const Dom& d, ExtendedTriangulation<D, Traits>& tri,
                         GhostSet<D, typename Traits::Scalar>& ghosts) {
  using Scalar = typename Traits::Scalar;
  const Index n = ghosts.sites();
  const auto planes = d.halfspaces();
  const std::size_t m = planes.size();
  const Scalar reach = mirror_reach<D, Scalar>(d, n);
  std::vector<char> mirrored(std::size_t(n) * m, 0);
  for (std::size_t g = std::size_t(n); g < ghosts.points.size(); ++g)
    if (ghosts.kind[g - std::size_t(n)] == GhostKind::mirror)
      mirrored[std::size_t(ghosts.source[g]) * m + std::size_t(ghosts.plane[g - std::size_t(n)])] = 1;
  const std::size_t before = ghosts.points.size();
  auto& cells = tri.cells;
  for (std::size_t c = 0; c < cells.cells.size(); ++c) {  // centers is current: ghosts_still_clip computed it
    if (!has_vertex_below(cells.cells[c], n)) continue;
    for (std::size_t p = 0; p < m; ++p) {
      if (planes[p].signed_distance(tri.centers[c]) <= -reach) continue;
      for (Index v : cells.cells[c])
        if (v < n && !mirrored[std::size_t(v) * m + p]) {
          mirrored[std::size_t(v) * m + p] = 1;
          ghosts.add_mirror(planes[p].reflect(ghosts.points[v]), v, int(p));
        }
    }
  }
  cells.present.resize(ghosts.points.size(), 0);
  cells.on_hull.resize(ghosts.points.size(), 0);
  return ghosts.points.size() > before;
}

// ------------------------------------------- periodic box: periodic coverage
/// Every cell of a real site is covered by the copies within `margin` of the
/// box [lo, hi]: a copy at distance >= d from a vertex c has power >= d^2 -
/// w_max, so d^2 >= |c - q_i|^2 - w_i + w_max suffices.
template <int D, class Traits>
bool periodic_copies_cover(ExtendedTriangulation<D, Traits>& tri, const GhostSet<D, typename Traits::Scalar>& ghosts,
                           const Vec<D, typename Traits::Scalar>& lo, const Vec<D, typename Traits::Scalar>& hi,
                           typename Traits::Scalar margin, typename Traits::Scalar w_max) {
  using Scalar = typename Traits::Scalar;
  const Index n = ghosts.sites();
  const auto& cells = tri.cells;
  if (cells.dimension < D) return false;
  for (Index i = 0; i < n; ++i)
    if (cells.present[i] && cells.on_hull[i]) return false;
  // One circumcenter per simplex, checked against each of its real vertices.
  tri.compute_centers(ghosts);  // D <= 3: kept for the measures
  std::atomic<bool> covered = true;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.cells.size(), 1024), [&](const auto& r) {
    for (std::size_t k = r.begin(); k != r.end() && covered.load(std::memory_order_relaxed); ++k) {
      const auto& cell = cells.cells[k];
      const Vec<D, Scalar> c =
          D <= 3 ? tri.centers[k] : weighted_circumcenter<D, D, Scalar>(cell, ghosts.points, ghosts.weights);
      Scalar dd = std::numeric_limits<Scalar>::max();
      for (int m = 0; m < D; ++m) dd = std::min({dd, c[m] - (lo[m] - margin), (hi[m] + margin) - c[m]});
      for (Index i : cell)
        if (i < n && (dd <= 0 || dd * dd < (c - ghosts.points[i]).squaredNorm() - ghosts.weights[i] + w_max))
          covered.store(false, std::memory_order_relaxed);
    }
  });
  return covered.load();
}

/// The copies of every site translated by t, within `margin` of the box and
/// not within `inserted_margin` (inserted by an earlier round).
template <int D, class Scalar>
void add_copies(GhostSet<D, Scalar>& ghosts, const Vec<D, Scalar>& t, const Vec<D, Scalar>& lo,
                const Vec<D, Scalar>& hi, Scalar margin, Scalar inserted_margin) {
  for (Index i = 0; i < ghosts.sites(); ++i) {
    const Vec<D, Scalar> y = ghosts.points[i] + t;
    auto dist_out = [&](Scalar m) {  // distance from y to the outside of the box grown by m
      Scalar dd = std::numeric_limits<Scalar>::max();
      for (int k = 0; k < D; ++k) dd = std::min({dd, y[k] - (lo[k] - m), (hi[k] + m) - y[k]});
      return dd;
    };
    // Inserted by an earlier round: within the closed box grown by
    // inserted_margin. The first round adds every copy, also those on an
    // upper face (the sites themselves lie in [lo, hi)).
    const bool inserted = inserted_margin > 0 && dist_out(inserted_margin) >= 0;
    if (dist_out(margin) >= 0 && !inserted) ghosts.add_copy(y, i, t);
  }
}

/// Periodic box: translated copies within a margin that grows until they
/// cover every cell (periodic_copies_cover); the margin reached in `margin`.
template <class Dom, int D, class Traits>
  requires(Dom::is_periodic)
void add_ghosts(const Dom& d, ExtendedTriangulation<D, Traits>& tri, GhostSet<D, typename Traits::Scalar>& ghosts,
                const std::vector<typename Traits::Scalar>& weights, typename Traits::Scalar& periodic_margin) {
  using Scalar = typename Traits::Scalar;
  using Point = Vec<D, Scalar>;
  const Index n = ghosts.sites();
  const Point L = d.period(), lo = d.lower(), hi = d.upper();
  const Scalar w_max = *std::max_element(weights.begin(), weights.end());
  const Scalar w_min = *std::min_element(weights.begin(), weights.end());
  Scalar margin = Scalar(2.5) * std::pow(d.volume() / Scalar(n), Scalar(1) / D) + std::sqrt(w_max - w_min);
  margin = std::min(margin, L.maxCoeff());
  Scalar added_margin = 0;  // copies within this margin are already inserted
  const Scalar max_margin = Scalar(2) * L.maxCoeff();
  for (;;) {
    const Index first = Index(ghosts.points.size());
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
      if (!zero) add_copies(ghosts, t, lo, hi, margin, added_margin);
      int k = 0;
      while (k < D && ++z[k] > reach) z[k++] = -reach;
      if (k == D) break;
    }
    added_margin = margin;
    tri.insert_ghosts(ghosts, first, lo, hi);
    periodic_margin = margin;
    if (periodic_copies_cover(tri, ghosts, lo, hi, margin, w_max)) return;
    if (margin >= max_margin)
      throw numerical_error("PowerDiagram: periodic copies within twice the period do not cover every cell; "
                            "the weights are too spread for a periodic power diagram with non-empty cells");
    margin = std::min(Scalar(2) * margin, max_margin);
  }
}

template <class Dom, int D, class Traits>
  requires(Dom::is_periodic)
bool ghosts_still_clip(const Dom& d, ExtendedTriangulation<D, Traits>& tri,
                       const GhostSet<D, typename Traits::Scalar>& ghosts,
                       const std::vector<typename Traits::Scalar>& weights, typename Traits::Scalar periodic_margin) {
  const auto w_max = *std::max_element(weights.begin(), weights.end());
  return periodic_copies_cover(tri, ghosts, d.lower(), d.upper(), periodic_margin, w_max);
}

template <class Dom, int D, class Traits>
  requires(Dom::is_periodic)
bool add_missing_mirrors(const Dom&, ExtendedTriangulation<D, Traits>&, GhostSet<D, typename Traits::Scalar>&) {
  return false;  // the periodic copies' margin is fixed per build
}

}  // namespace pdm::detail

#endif  // PDM_POWER_DETAIL_GHOST_CLIPPING_HPP
