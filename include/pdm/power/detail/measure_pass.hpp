#ifndef PDM_POWER_DETAIL_MEASURE_PASS_HPP
#define PDM_POWER_DETAIL_MEASURE_PASS_HPP
// The measure pass of a PowerDiagram: every measure of every cell from the
// extended triangulation, by the flag decomposition (core/flag_measures.hpp;
// 2D/3D by CellAssembler), one independent task per chunk of sites (TBB) in
// the internal order, so that results are bitwise independent of the number
// of threads; then gathered into the caller's order.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "pdm/power/cell_assembly.hpp"
#include "pdm/power/detail/diagram_measures.hpp"
#include "pdm/power/detail/extended_triangulation.hpp"

namespace pdm::detail {

template <int D, class Scalar>
class MeasurePass {
 public:
  using Point = Vec<D, Scalar>;
  using FacetType = Facet<D, Scalar>;

  /// Measures every cell of tri (its incidence and centers current) into out.
  template <class Traits>
  void run(const ExtendedTriangulation<D, Traits>& tri, const GhostSet<D, Scalar>& ghosts,
           const std::vector<Index>& order, const std::vector<Index>& rank, DiagramMeasures<D, Scalar>& out) {
    const Index n = ghosts.sites();
    cell_measures_.resize(n);
    constexpr Index grain = 256;
    const Index chunks = (n + grain - 1) / grain;
    chunk_facets_.resize(chunks);  // kept: rebuilds reuse the storage
    tbb::enumerable_thread_specific<Scratch> scratches;  // per thread: no allocation per chunk
    tbb::parallel_for(Index(0), chunks, [&](Index chunk) {
      Scratch& scratch = scratches.local();
      auto& facets = chunk_facets_[chunk];
      facets.clear();
      for (Index k = chunk * grain; k < std::min(n, (chunk + 1) * grain); ++k)
        measure_cell(k, tri, ghosts, order, scratch, facets);
    });
    std::vector<std::size_t> offset(chunks + 1, 0);
    for (Index c = 0; c < chunks; ++c) offset[c + 1] = offset[c] + chunk_facets_[c].size();
    out.facets.resize(offset[chunks]);
    tbb::parallel_for(Index(0), chunks, [&](Index c) {
      std::copy(chunk_facets_[c].begin(), chunk_facets_[c].end(), out.facets.begin() + offset[c]);
    });
    publish(rank, out);
  }

 private:
  /// The measures of one cell, in the internal order: measure_cell writes one
  /// record per site sequentially, publish gathers them.
  struct CellMeasures {
    Scalar volume = 0, second_moment = 0, boundary_area = 0;
    Point centroid = Point::Constant(std::numeric_limits<Scalar>::quiet_NaN());           // NaN: hidden
    Point boundary_centroid = Point::Constant(std::numeric_limits<Scalar>::quiet_NaN());  // NaN: off ∂Ω
    Point boundary_normal = Point::Zero();
    Index neighbours = 0;
    bool hidden = true;
  };
  struct Scratch {
    CellAccumulator<D, Scalar> acc;
    std::conditional_t<(D == 2 || D == 3), CellAssembler<D, Scalar>, char> assembler;
  };

  /// Per-site results from internal to the caller's order: one gather of a
  /// record per site (sequential writes).
  void publish(const std::vector<Index>& rank, DiagramMeasures<D, Scalar>& out) const {
    const Index n = Index(rank.size());
    out.resize(n);
    tbb::parallel_for(tbb::blocked_range<Index>(0, n, 4096), [&](const auto& r) {
      for (Index i = r.begin(); i != r.end(); ++i) {
        const CellMeasures& m = cell_measures_[rank[i]];
        out.volume[i] = m.volume;
        out.second_moment[i] = m.second_moment;
        out.boundary_area[i] = m.boundary_area;
        out.centroid[i] = m.centroid;
        out.boundary_centroid[i] = m.boundary_centroid;
        out.boundary_normal[i] = m.boundary_normal;
        out.hidden[i] = m.hidden;
        out.neighbour_count[i] = m.neighbours;
      }
    });
  }

  /// V_i, its moments and its facets from the accumulated flags (2.2).
  template <class Traits>
  void measure_cell(Index k, const ExtendedTriangulation<D, Traits>& tri, const GhostSet<D, Scalar>& ghosts,
                    const std::vector<Index>& order, Scratch& scratch, std::vector<FacetType>& out) {
    auto& acc = scratch.acc;
    const Index i = order[k];
    CellMeasures& m = cell_measures_[k];
    m = CellMeasures{};
    if (!tri.cells.present[k]) return;
    m.hidden = false;
    if (tri.cells.on_hull[k])
      throw numerical_error("PowerDiagram: site " + std::to_string(i) + " has an unbounded clipped cell (internal error)");
    acc.reset();
    const std::span<const Index> incident = tri.incident(k);
    if constexpr (D == 2 || D == 3) {
      scratch.assembler.assemble(k, incident, tri.cells, tri.centers, ghosts.points, ghosts.weights, acc);
    } else {
      for (Index c : incident)
        accumulate_flags<D, D, Scalar>(k, tri.cells.cells[c], ghosts.points, ghosts.weights, acc);
    }
    m.volume = acc.volume;
    m.second_moment = acc.second_moment;
    m.centroid = acc.moment / acc.volume;
    const std::size_t first = out.size();
    split_facets(k, i, acc, ghosts, order, m, out);
    std::sort(out.begin() + first, out.end(), [](const FacetType& a, const FacetType& b) {
      if (a.j != b.j) return a.j < b.j;
      return std::lexicographical_compare(a.shift.data(), a.shift.data() + D, b.shift.data(), b.shift.data() + D);
    });
  }

  /// The accumulated facets of internal site k (caller's index i): those
  /// with mirrors make V_i ∩ ∂Ω, the others go to `out`, each once, from its
  /// site of smaller index (periodic self-facets: positive shift).
  static void split_facets(Index k, Index i, const CellAccumulator<D, Scalar>& acc, const GhostSet<D, Scalar>& ghosts,
                           const std::vector<Index>& order, CellMeasures& m, std::vector<FacetType>& out) {
    const Scalar area_tol = Scalar(1e-12) * std::pow(std::abs(acc.volume), Scalar(D - 1) / D);
    const Point qi = ghosts.points[k];
    Scalar b_area = 0;
    Point b_moment = Point::Zero(), b_normal = Point::Zero();
    for (const auto& f : acc.facets) {
      const Point qj = ghosts.points[f.j];
      const Point diff = qj - qi;
      const Scalar l = diff.norm();
      const Index origin = ghosts.origin[f.j];
      if (origin < 0) {  // mirror ghost: this facet lies on ∂Ω
        b_area += f.area;
        b_moment += f.moment;
        b_normal += f.area * diff / l;
        continue;
      }
      if (std::abs(f.area) > area_tol) ++m.neighbours;
      const Index o = order[origin];
      const Point shift = qj - ghosts.points[origin];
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
    m.boundary_area = b_area;
    m.boundary_normal = b_normal;
    if (b_area != 0) m.boundary_centroid = b_moment / b_area;
  }

  std::vector<std::vector<FacetType>> chunk_facets_;  // facets per chunk of sites
  LargeVector<CellMeasures> cell_measures_;           // per internal index
};

}  // namespace pdm::detail

#endif  // PDM_POWER_DETAIL_MEASURE_PASS_HPP
