#ifndef PDM_POWER_DETAIL_DIAGRAM_MEASURES_HPP
#define PDM_POWER_DETAIL_DIAGRAM_MEASURES_HPP
// What a PowerDiagram's measure pass produces, per site in the caller's
// numbering (thesis 2.2-2.3): V_i, ∫|x-q_i|^2, b_i, the boundary part
// V_i ∩ ∂Ω, the neighbour counts, and the dual facets (A_ij, l_ij, b_ij).
#include "pdm/core/concepts.hpp"
#include "pdm/core/large_vector.hpp"
#include "pdm/core/types.hpp"

namespace pdm::detail {

template <int D, class Scalar>
struct DiagramMeasures {
  LargeVector<Scalar> volume, second_moment, boundary_area;
  LargeVector<Vec<D, Scalar>> centroid, boundary_centroid, boundary_normal;
  LargeVector<char> hidden;
  LargeVector<Index> neighbour_count;
  LargeVector<Facet<D, Scalar>> facets;

  void resize(Index n) {
    for (auto* a : {&volume, &second_moment, &boundary_area}) a->resize(n);
    for (auto* a : {&centroid, &boundary_centroid, &boundary_normal}) a->resize(n);
    hidden.resize(n);
    neighbour_count.resize(n);
  }
};

}  // namespace pdm::detail

#endif  // PDM_POWER_DETAIL_DIAGRAM_MEASURES_HPP
