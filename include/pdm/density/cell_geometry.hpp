#ifndef PDM_DENSITY_CELL_GEOMETRY_HPP
#define PDM_DENSITY_CELL_GEOMETRY_HPP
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
#include "pdm/core/large_vector.hpp"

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
/// Calls f(i, slot, scratch) for every cell i of c, in parallel (chunks of
/// `grain` cells), in c.spatial_order() when the complex has one; `slot` is
/// the cell's position in that order (i without one), the key of a
/// FacetLocator. `scratch` is one Scratch per thread, reused across its cells
/// (no allocation per cell once warmed up). f must only write what belongs to
/// cell i, so the results do not depend on the order or the thread count.
template <class Scratch = NoScratch, Complex C, class F>
void for_each_cell(const C& c, Index grain, F&& f) {
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(tbb::blocked_range<Index>(0, c.size(), grain), [&](const tbb::blocked_range<Index>& r) {
    Scratch& s = scratch.local();
    for (Index k = r.begin(); k != r.end(); ++k) {
      if constexpr (requires { c.spatial_order(); })
        f(c.spatial_order()[std::size_t(k)], k, s);
      else
        f(k, k, s);
    }
  });
}

/// Position of cell i in the order for_each_cell visits the cells.
template <Complex C>
Index cell_slot(const C& c, Index i) {
  if constexpr (requires { c.spatial_rank(); })
    return c.spatial_rank()[std::size_t(i)];
  else
    return i;
}
}  // namespace detail

/// Facet lookup by (cell, neighbour across, periodic shift). A cell is named
/// by its slot (detail::for_each_cell, detail::cell_slot): the facets of the
/// cells are stored in the order a loop over the cells visits them. Refers to
/// the complex's facets: valid until the complex is updated.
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
    // by the slots of both cells of every facet (the facets of a diagram come
    // in its spatial order, so these writes are nearly sequential)
    for (const auto& f : facets_)
      ++begin_[detail::cell_slot(c, f.i) + 1], ++begin_[detail::cell_slot(c, f.j) + 1];  // a periodic self-facet: twice
    for (Index i = 0; i < n; ++i) begin_[i + 1] += begin_[i];
    sides_.resize(std::size_t(begin_[n]));  // fresh memory on huge pages: few page faults
    std::vector<Index> fill(begin_.begin(), begin_.end() - 1);
    for (Index k = 0; k < Index(facets_.size()); ++k) {
      const auto& f = facets_[k];
      shifted_ = shifted_ || f.shift != Point::Zero();
      sides_[std::size_t(fill[detail::cell_slot(c, f.i)]++)] = {f.j, 2 * k + 1};
      sides_[std::size_t(fill[detail::cell_slot(c, f.j)]++)] = {f.i, 2 * k};
    }
  }

  /// The facet of the cell at `slot` towards real site o seen at q_o + shift
  /// (in the cell's frame).
  Hit locate(Index slot, Index o, const Point& shift) const {
    Hit best;
    Scalar best_d = std::numeric_limits<Scalar>::infinity();
    for (Index k = begin_[slot]; k < begin_[slot + 1]; ++k) {
      const Side& s = sides_[k];
      if (s.other != o) continue;
      const Index facet = s.facet_owner / 2;
      const bool owner = s.facet_owner % 2;
      if (!shifted_) return {facet, owner};  // one facet per neighbour
      const Point& f = facets_[std::size_t(facet)].shift;  // q_o's copy across is at q_o ± f
      const Scalar d = (owner ? Point(f - shift) : Point(-f - shift)).squaredNorm();
      if (d < best_d) best_d = d, best = {facet, owner};
    }
    return best;
  }

  /// For extended index g of complex c seen from the cell at `slot`: the
  /// facet it bounds.
  template <SimplicialCells C>
  Hit locate_extended(const C& c, Index slot, Index g) const {
    if (g < c.size()) return locate(slot, g, Point::Zero());
    const Index o = c.ghost_origin(g);
    if (o < 0) return {};
    return locate(slot, o, Point(c.extended_point(g) - c.site(o)));
  }

  /// f(k) for each facet k that the cell at `slot` owns (facets[k].i is that
  /// cell), in facet order.
  template <class F>
  void for_each_owned(Index slot, F&& f) const {
    for (Index k = begin_[slot]; k < begin_[slot + 1]; ++k)
      if (sides_[k].facet_owner % 2) f(sides_[k].facet_owner / 2);
  }

 private:
  struct Side {          // a facet seen from one of its two cells (16 bytes: one cache line holds a cell's)
    Index other;         ///< the cell across
    Index facet_owner;   ///< 2 · (index into c.facets()) + (this cell is facets[facet].i)
  };
  std::span<const Facet<D, Scalar>> facets_;  // valid until the complex is updated
  std::vector<Index> begin_;
  bool shifted_ = false;  // some facet joins periodic copies: a neighbour may be across several facets
  LargeVector<Side> sides_;  // per cell, contiguous: one cache line or two per lookup
};

}  // namespace pdm

#endif  // PDM_DENSITY_CELL_GEOMETRY_HPP
