#ifndef PDM_DENSITY_CELL_GEOMETRY_HPP
#define PDM_DENSITY_CELL_GEOMETRY_HPP
// What density integration needs from a complex beyond the Complex concept:
// the cell geometry itself. PowerDiagram<D> provides it as
//   for_each_cell_simplex(i, visit)  the signed orthoschemes (p_0 = q_i, ..., p_D)
//                                    whose signed sum is cell i (any D), and
//   cell_polygon(i, poly, labels)    (2D) the cell as a counter-clockwise polygon,
//                                    into the caller's buffers (cell_polygon(i)
//                                    returns fresh ones),
// each piece labelled with what lies across it (LabelledCellPieces,
// concepts/LabelledCellPieces.md: a real site, ∂Ω, or a periodic copy of a
// site); FacetLocator maps (i, label) back to the facet of c.facets() it lies
// on. A SpatiallyOrderedComplex (concepts/SpatiallyOrderedComplex.md;
// PowerDiagram: Morton order) is integrated in its spatial_order(), so that
// neighbouring cells are integrated together (their geometry shares cache
// lines), and FacetLocator's slots are its spatial_rank().
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <vector>

#include "pdm/core/concepts.hpp"
#include "pdm/core/flag_measures.hpp"
#include "pdm/core/large_vector.hpp"

namespace pdm {

/// The labels of the pieces of a complex's cells (concepts/LabelledCellPieces.md):
/// a label g < size() is the real site across the piece; a label g >= size()
/// names a ghost, g's copy of the real site ghost_origin(g) at
/// extended_point(g) (a periodic copy), or ∂Ω when ghost_origin(g) < 0 (a
/// mirror image, as PowerDiagram clips). piece_neighbour(c, g) reads a label.
template <class C>
concept LabelledCellPieces = Complex<C> && requires(const C& c, Index g) {
  { c.ghost_origin(g) } -> std::convertible_to<Index>;
  { c.extended_point(g) } -> VectorOf<C::dimension, typename C::Scalar>;
};

/// What lies across a cell piece: the real site `site` seen at
/// c.site(site) + shift, or ∂Ω (site < 0).
template <int D, class Scalar>
struct PieceNeighbour {
  Index site = -1;
  Vec<D, Scalar> shift = Vec<D, Scalar>::Zero();
  bool on_boundary() const { return site < 0; }
};

/// The neighbour across the piece labelled g.
template <LabelledCellPieces C>
PieceNeighbour<C::dimension, typename C::Scalar> piece_neighbour(const C& c, Index g) {
  using Point = Vec<C::dimension, typename C::Scalar>;
  if (g < c.size()) return {g, Point::Zero()};
  const Index o = c.ghost_origin(g);
  if (o < 0) return {};
  return {o, Point(c.extended_point(g) - c.site(o))};
}

template <class C>
concept SimplicialCells = EmbeddedComplex<C> && LabelledCellPieces<C> && requires(const C& c, Index i) {
  c.for_each_cell_simplex(i, [](const Flag<C::dimension, C::dimension, typename C::Scalar>&) {});
};

template <class C>
concept PolygonalCells = SimplicialCells<C> && (C::dimension == 2) &&
                         requires(const C& c, Index i, std::vector<Vec<2, typename C::Scalar>>& poly,
                                  std::vector<Index>& labels) {
  c.cell_polygon(i, poly, labels);
};

/// PolygonalCells in a spatial order that also reads each polygon in that
/// order (concepts/LabelledCellPieces.md): spatial_cell_polygon(k, site, poly,
/// labels) is cell_polygon(spatial_order()[k], poly, labels) with that cell's
/// site in `site` (a polygon of fewer than three vertices: no area).
template <class C>
concept SpatialPolygonalCells = PolygonalCells<C> && SpatiallyOrderedComplex<C> &&
    requires(const C& c, Index k, Vec<2, typename C::Scalar>& site, std::vector<Vec<2, typename C::Scalar>>& poly,
             std::vector<Index>& labels) { c.spatial_cell_polygon(k, site, poly, labels); };

namespace detail {
struct NoScratch {};
/// Calls f(i, slot, scratch) for every cell i of c, in parallel (chunks of
/// `grain` cells), in c.spatial_order() for a SpatiallyOrderedComplex; `slot` is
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
      if constexpr (SpatiallyOrderedComplex<C>)
        f(c.spatial_order()[std::size_t(k)], k, s);
      else
        f(k, k, s);
    }
  });
}

/// Position of cell i in the order for_each_cell visits the cells.
template <Complex C>
Index cell_slot(const C& c, Index i) {
  if constexpr (SpatiallyOrderedComplex<C>)
    return c.spatial_rank()[std::size_t(i)];
  else
    return i;
}
/// The cell at position `slot` of that order.
template <Complex C>
Index slot_site(const C& c, Index slot) {
  if constexpr (SpatiallyOrderedComplex<C>)
    return c.spatial_order()[std::size_t(slot)];
  else
    return slot;
}
}  // namespace detail

/// Facet lookup by (cell, neighbour across, periodic shift). A cell is named
/// by its slot (detail::for_each_cell, detail::cell_slot). Each cell keeps the
/// facets it owns (facets[k].i is its site); a facet seen from its other cell
/// is found among the owned facets of the cell across. Refers to the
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
    const std::size_t f = facets_.size();
    constexpr std::size_t grain = 16384;
    auto owner_slot = [&](std::size_t k) { return detail::cell_slot(c, facets_[k].i); };
    begin_.resize(std::size_t(n) + 1);
    // A diagram lists its facets by owner in its spatial order: then a cell's
    // owned facets are the range begin_[slot] .. begin_[slot + 1] of c.facets(),
    // found where the owner slot changes (in parallel, each entry written once).
    std::atomic<bool> sorted = true, shifted = false;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, f + 1, grain), [&](const auto& r) {
      bool any_shift = false, in_order = true;
      for (std::size_t k = r.begin(); k != r.end() && in_order; ++k) {
        const Index from = k == 0 ? -1 : owner_slot(k - 1), to = k == f ? n : owner_slot(k);
        in_order = from <= to;
        for (Index slot = from + 1; slot <= to && in_order; ++slot) begin_[std::size_t(slot)] = Index(k);
        if (k < f) any_shift = any_shift || facets_[k].shift != Point::Zero();
      }
      if (!in_order) sorted.store(false, std::memory_order_relaxed);
      if (any_shift) shifted.store(true, std::memory_order_relaxed);
    });
    shifted_ = shifted.load();
    if (sorted.load()) return;
    // Other complexes: the facet ids by owner slot (a stable counting sort).
    // The pass above may have stopped early: shifted_ from every facet.
    shifted_ = std::any_of(facets_.begin(), facets_.end(), [](const auto& x) { return x.shift != Point::Zero(); });
    std::fill(begin_.begin(), begin_.end(), Index(0));
    for (std::size_t k = 0; k < f; ++k) ++begin_[std::size_t(owner_slot(k)) + 1];
    for (Index i = 0; i < n; ++i) begin_[i + 1] += begin_[i];
    owned_.resize(f);
    std::vector<Index> fill(begin_.begin(), begin_.end() - 1);
    for (std::size_t k = 0; k < f; ++k) owned_[std::size_t(fill[std::size_t(owner_slot(k))]++)] = Index(k);
  }

  /// For the piece label g (LabelledCellPieces) of complex c seen from the
  /// cell at `slot`: the facet it bounds.
  template <LabelledCellPieces C>
  Hit locate_extended(const C& c, Index slot, Index g) const {
    const auto across = piece_neighbour(c, g);
    if (across.on_boundary()) return {};
    return locate(c, slot, across.site, across.shift);
  }

  /// The facet locate_extended finds if this cell owns it, else -1 (what the
  /// measures integrate from each cell). Without periodic copies, a search of
  /// the cell's own facets only.
  template <LabelledCellPieces C>
  Index owned_extended(const C& c, Index slot, Index g) const {
    if (!shifted_ && g < c.size()) {  // a real site (LabelledCellPieces)
      for (Index r = begin_[slot]; r < begin_[slot + 1]; ++r)
        if (facets_[std::size_t(owned(r))].j == g) return owned(r);
      return -1;
    }
    const Hit hit = locate_extended(c, slot, g);
    return hit.owner ? hit.facet : -1;
  }

  /// The facet of the cell at `slot` towards real site o seen at q_o + shift
  /// (in the cell's frame): one owned by this cell towards o, or one owned by
  /// o's cell towards this one; with periodic copies, the one whose shift
  /// (+f owned, -f across) is nearest.
  template <Complex C>
  Hit locate(const C& c, Index slot, Index o, const Point& shift) const {
    Hit best;
    Scalar best_d = std::numeric_limits<Scalar>::infinity();
    for (Index r = begin_[slot]; r < begin_[slot + 1]; ++r) {
      const Index k = owned(r);
      if (facets_[std::size_t(k)].j != o) continue;
      if (!shifted_) return {k, true};  // one facet per neighbour
      const Scalar d = (facets_[std::size_t(k)].shift - shift).squaredNorm();
      if (d < best_d) best_d = d, best = {k, true};
    }
    const Index self = detail::slot_site(c, slot), across = detail::cell_slot(c, o);
    for (Index r = begin_[across]; r < begin_[across + 1]; ++r) {
      const Index k = owned(r);
      if (facets_[std::size_t(k)].j != self) continue;
      if (!shifted_) return {k, false};
      const Scalar d = (facets_[std::size_t(k)].shift + shift).squaredNorm();
      if (d < best_d) best_d = d, best = {k, false};
    }
    return best;
  }

  /// f(k) for each facet k that the cell at `slot` owns (facets[k].i is that
  /// cell), in facet order.
  template <class F>
  void for_each_owned(Index slot, F&& f) const {
    for (Index r = begin_[slot]; r < begin_[slot + 1]; ++r) f(owned(r));
  }

 private:
  Index owned(Index r) const { return owned_.empty() ? r : owned_[std::size_t(r)]; }
  std::span<const Facet<D, Scalar>> facets_;  // valid until the complex is updated
  LargeVector<Index> begin_;   // per slot, its owned facets: owned(begin_[slot] .. begin_[slot + 1] - 1)
  LargeVector<Index> owned_;   // facet ids by owner slot; empty when c.facets() already comes so
  bool shifted_ = false;       // some facet joins periodic copies: a neighbour may be across several facets
};

}  // namespace pdm

#endif  // PDM_DENSITY_CELL_GEOMETRY_HPP
