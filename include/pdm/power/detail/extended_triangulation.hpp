#ifndef PDM_POWER_DETAIL_EXTENDED_TRIANGULATION_HPP
#define PDM_POWER_DETAIL_EXTENDED_TRIANGULATION_HPP
// The regular triangulation of a PowerDiagram's sites and ghosts (GhostSet),
// its finite cells, the cells around each site, and (D <= 3) each cell's
// weighted circumcenter c_σ, the vertex of the power diagram it is dual to.
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>
#include <span>

#include "pdm/core/flag_measures.hpp"
#include "pdm/power/detail/ghost_set.hpp"
#include "pdm/power/regular_triangulation.hpp"

namespace pdm::detail {

/// tbb::global_control limits the threads but not max_concurrency().
inline bool parallel_allowed() {
  return std::min<std::size_t>(std::size_t(tbb::this_task_arena::max_concurrency()),
                               tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)) > 1;
}

template <int D, class Traits>
struct ExtendedTriangulation {
  using Scalar = typename Traits::Scalar;
  using Point = Vec<D, Scalar>;

  RegularTriangulation<D, Traits> rt;
  TriangulationCells<D> cells;
  LargeVector<Index> incidence_begin, incidence;  // site -> incident cells
  LargeVector<Point> centers;    // D <= 3: weighted circumcenter of cells.cells[c]
  bool centers_current = false;  // centers match cells and the weights (reset where they change)
  LargeVector<std::uint64_t> crossed;  // add_ghosts (mirrors): the planes each site's cell crosses

  /// A new triangulation of the sites alone (ghosts.points[0, n)), cells
  /// without adjacency: enough to place the ghosts.
  void rebuild(const GhostSet<D, Scalar>& ghosts) {
    const Index n = ghosts.sites();
    rt.clear();
    rt.insert(std::span<const Point>(ghosts.points), std::span<const Scalar>(ghosts.weights), 0, parallel_allowed());
    rt.extract(cells, n, keep_all, /*adjacency=*/false);
    centers_current = false;
  }
  /// Inserts the points from `first` on (2D: the frame first, around [lo, hi])
  /// and extracts the cells with their adjacency.
  void insert_ghosts(GhostSet<D, Scalar>& ghosts, Index first, const Point& lo, const Point& hi) {
    if constexpr (D == 2)
      if (!ghosts.framed) ghosts.add_frame(lo, hi);
    const Index total = Index(ghosts.points.size());
    rt.insert(std::span<const Point>(ghosts.points).subspan(std::size_t(first)),
              std::span<const Scalar>(ghosts.weights).subspan(std::size_t(first)), first, parallel_allowed());
    // Cells of ghosts only are never measured; 2D keeps them for the repair.
    rt.extract(cells, total, D == 2 ? keep_all : ghosts.sites());
    centers_current = false;
  }
  /// vertex -> incident cells, for the real sites, each list in the cells' order.
  void build_incidence(Index n) {
    incidence_begin.assign(n + 1, 0);
    for (const auto& c : cells.cells)
      for (Index v : c)
        if (v < n) ++incidence_begin[v + 1];
    for (Index i = 0; i < n; ++i) incidence_begin[i + 1] += incidence_begin[i];
    incidence.resize(incidence_begin[n]);
    LargeVector<Index> fill(incidence_begin.begin(), incidence_begin.end() - 1);
    for (Index c = 0; c < Index(cells.cells.size()); ++c)
      for (Index v : cells.cells[c])
        if (v < n) incidence[fill[v]++] = c;
  }
  std::span<const Index> incident(Index k) const {
    return {incidence.data() + incidence_begin[k], std::size_t(incidence_begin[k + 1] - incidence_begin[k])};
  }
  /// D <= 3: c_σ once per simplex (for the fast 2D/3D assembly and the checks
  /// of the ghosts), unless still current.
  void compute_centers(const GhostSet<D, Scalar>& ghosts) {
    if constexpr (D == 2 || D == 3) {
      if (centers_current) return;
      centers.resize(cells.cells.size());
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.cells.size(), 4096), [&](const auto& r) {
        for (std::size_t c = r.begin(); c != r.end(); ++c)
          centers[c] = weighted_circumcenter<D, D, Scalar>(cells.cells[c], ghosts.points, ghosts.weights);
      });
      centers_current = true;
    }
  }
};

}  // namespace pdm::detail

#endif  // PDM_POWER_DETAIL_EXTENDED_TRIANGULATION_HPP
