#pragma once
// What density integration needs from a complex beyond the Complex concept:
// the cell geometry itself. PowerDiagram<D> provides it as
//   for_each_cell_simplex(i, visit)  the signed orthoschemes (p_0 = q_i, ..., p_D)
//                                    whose signed sum is cell i (any D), and
//   cell_polygon(i, poly, labels)    (2D) the cell as a counter-clockwise polygon,
//                                    into the caller's buffers (cell_polygon(i)
//                                    returns fresh ones),
// each piece labelled with the extended index g of the site across it (a real
// site, or a ghost: a mirror image for ∂Ω, a periodic copy). FacetLocator maps
// (i, g) back to the facet of c.facets() it lies on. A complex may also offer
//   spatial_order()                  a permutation of its cells with spatial
//                                    locality (PowerDiagram: Morton order),
// which for_each_cell follows so that neighbouring cells are integrated
// together (their geometry shares cache lines).
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "pdm/core/concepts.hpp"
#include "pdm/core/flag_measures.hpp"

namespace pdm {

template <class C>
concept SimplicialCells = EmbeddedComplex<C> && requires(const C& c, Index i) {
  { c.ghost_origin(i) } -> std::convertible_to<Index>;
  { c.extended_point(i) } -> std::convertible_to<Vec<C::dimension, typename C::Scalar>>;
  c.for_each_cell_simplex(i, [](const Flag<C::dimension, C::dimension, typename C::Scalar>&) {});
};

template <class C>
concept PolygonalCells = SimplicialCells<C> && (C::dimension == 2) &&
                         requires(const C& c, Index i, std::vector<Vec<2, typename C::Scalar>>& poly,
                                  std::vector<Index>& labels) {
  c.cell_polygon(i, poly, labels);
};

namespace detail {
struct NoScratch {};
/// Calls f(i, scratch) for every cell i of c, in parallel (chunks of `grain`
/// cells), in c.spatial_order() when the complex has one; `scratch` is one
/// Scratch per thread, reused across its cells (no allocation per cell once
/// warmed up). f must only write what belongs to cell i, so the results do not
/// depend on the order or the thread count.
template <class Scratch = NoScratch, Complex C, class F>
void for_each_cell(const C& c, Index grain, F&& f) {
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(tbb::blocked_range<Index>(0, c.size(), grain), [&](const tbb::blocked_range<Index>& r) {
    Scratch& s = scratch.local();
    for (Index k = r.begin(); k != r.end(); ++k) {
      if constexpr (requires { c.spatial_order(); })
        f(c.spatial_order()[std::size_t(k)], s);
      else
        f(k, s);
    }
  });
}
}  // namespace detail

/// Facet lookup by (cell, neighbour across, periodic shift). Refers to the
/// complex's facets: valid until the complex is updated.
template <int D, class Scalar = double>
class FacetLocator {
 public:
  using Point = Vec<D, Scalar>;
  struct Hit {
    Index facet = -1;    ///< index into c.facets(), -1 for ∂Ω or no facet
    bool owner = false;  ///< true when cell i is facets[facet].i seen through +shift
  };

  template <Complex C>
  explicit FacetLocator(const C& c) : facets_(c.facets()) {
    const Index n = c.size();
    begin_.assign(n + 1, 0);
    for (const auto& f : facets_) ++begin_[f.i + 1], ++begin_[f.j + 1];  // a periodic self-facet: twice
    for (Index i = 0; i < n; ++i) begin_[i + 1] += begin_[i];
    sides_.resize(begin_[n]);
    std::vector<Index> fill(begin_.begin(), begin_.end() - 1);
    for (Index k = 0; k < Index(facets_.size()); ++k) {
      const auto& f = facets_[k];
      sides_[fill[f.i]++] = {f.j, k, true, f.shift};
      sides_[fill[f.j]++] = {f.i, k, false, Point(-f.shift)};
    }
  }

  /// The facet of cell i towards real site o seen at q_o + shift (in i's frame).
  Hit locate(Index i, Index o, const Point& shift) const {
    Hit best;
    Scalar best_d = std::numeric_limits<Scalar>::infinity();
    for (Index k = begin_[i]; k < begin_[i + 1]; ++k) {
      const Side& s = sides_[k];
      if (s.other != o) continue;
      const Scalar d = (s.shift - shift).squaredNorm();
      if (d < best_d) best_d = d, best = {s.facet, s.owner};
    }
    return best;
  }

  /// For extended index g of complex c seen from cell i: the facet it bounds.
  template <SimplicialCells C>
  Hit locate_extended(const C& c, Index i, Index g) const {
    if (g < c.size()) return locate(i, g, Point::Zero());
    const Index o = c.ghost_origin(g);
    if (o < 0) return {};
    return locate(i, o, Point(c.extended_point(g) - c.site(o)));
  }

  /// f(k) for each facet k that cell i owns (facets[k].i == i), in facet order.
  template <class F>
  void for_each_owned(Index i, F&& f) const {
    for (Index k = begin_[i]; k < begin_[i + 1]; ++k)
      if (sides_[k].owner) f(sides_[k].facet);
  }

 private:
  struct Side {  // a facet seen from one of its two cells
    Index other;   ///< the cell across
    Index facet;   ///< index into c.facets()
    bool owner;    ///< this cell is facets[facet].i
    Point shift;   ///< q_other's copy across is at q_other + shift
  };
  std::span<const Facet<D, Scalar>> facets_;  // valid until the complex is updated
  std::vector<Index> begin_;
  std::vector<Side> sides_;  // per cell, contiguous: one cache line or two per lookup
};

}  // namespace pdm
