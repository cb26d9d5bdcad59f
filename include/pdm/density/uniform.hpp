#ifndef PDM_DENSITY_UNIFORM_HPP
#define PDM_DENSITY_UNIFORM_HPP
// The uniform density ρ = 1: its measures are the complex's own (V_i, b_i,
// ∫|x - q_i|², A_ij, b_ij), copied, so it costs nothing extra. The facet
// covariances (Hessian 2.25) are integrated exactly over the signed
// orthoschemes of each cell.
#include <string>

#include "pdm/density/cell_geometry.hpp"
#include "pdm/density/measures.hpp"

namespace pdm {

/// ρ(x) = 1 on Ω.
struct Uniform {
  template <int D, class Scalar>
  Scalar value(const Vec<D, Scalar>&) const {
    return Scalar(1);
  }
};

namespace detail {

/// ∫_S (x - r)(x - r)^T over the (K-1)-simplex (p_1..p_K) of a flag, times its
/// signed measure a: a/(K(K+1)) (Σ y y^T + (Σy)(Σy)^T), y = p - r.
template <int K, int N, class Scalar>
Mat<N, Scalar> facet_piece_second_moment(const Flag<K, N, Scalar>& flag, const Vec<N, Scalar>& r) {
  Mat<N, Scalar> s = Mat<N, Scalar>::Zero();
  Vec<N, Scalar> sum = Vec<N, Scalar>::Zero();
  for (int k = 1; k <= K; ++k) {
    const Vec<N, Scalar> y = flag.p[k] - r;
    s += y * y.transpose();
    sum += y;
  }
  s += sum * sum.transpose();
  return flag.facet_measure() / Scalar(K * (K + 1)) * s;
}

/// Facet covariances about b_ij for ρ = 1, from the flags of each owner cell.
template <SimplicialCells C>
void uniform_facet_covariance(const C& c, DensityMeasures<C::dimension, typename C::Scalar>& m) {
  constexpr int D = C::dimension;
  using Scalar = typename C::Scalar;
  using Point = Vec<D, Scalar>;
  const FacetLocator<D, Scalar> locate(c);
  const auto facets = c.facets();
  for_each_cell(c, 64, [&](Index i, Index slot, NoScratch&) {
    const Point qi = c.site(i);
    c.for_each_cell_simplex(i, [&](const Flag<D, D, Scalar>& flag) {
      const Index facet = locate.owned_extended(c, slot, flag.neighbour);
      if (facet < 0) return;
      m.facet_covariance[facet] += facet_piece_second_moment<D, D, Scalar>(flag, qi);
    });
    locate.for_each_owned(slot, [&](Index k) {
      const Point d = facets[k].centroid - qi;
      m.facet_covariance[k] -= facets[k].area * d * d.transpose();  // about b_ij
    });
  });
}

}  // namespace detail

/// Measures of ρ = 1: straight from the complex. Moments need an
/// EmbeddedComplex, facet covariances a complex with cell simplices.
template <Complex C>
DensityMeasures<C::dimension, typename C::Scalar> measure(const C& c, const Uniform&,
                                                          MeasureParts parts = MeasureParts::standard) {
  constexpr int D = C::dimension;
  using Scalar = typename C::Scalar;
  DensityMeasures<D, Scalar> m;
  const Index n = c.size();
  const auto facets = c.facets();
  m.resize(n, Index(facets.size()), parts);
  parts = m.parts;
  for (Index i = 0; i < n; ++i) m.mass[i] = c.is_hidden(i) ? Scalar(0) : Scalar(c.volume(i));
  if (has(parts, MeasureParts::moments)) {
    if constexpr (EmbeddedComplex<C>) {
      for (Index i = 0; i < n; ++i) {
        if (!(m.mass[i] > 0)) continue;
        m.centroid[i] = c.centroid(i);
        m.second_moment[i] = c.second_moment(i);
      }
    } else {
      throw invalid_input("measure(Uniform): cell moments need an EmbeddedComplex (flat cells)");
    }
  }
  if (has(parts, MeasureParts::facets))
    for (std::size_t k = 0; k < facets.size(); ++k) m.facet_mass[k] = facets[k].area;
  if (has(parts, MeasureParts::facet_moments))
    for (std::size_t k = 0; k < facets.size(); ++k) m.facet_centroid[k] = facets[k].centroid;
  if (has(parts, MeasureParts::facet_covariance)) {
    if constexpr (SimplicialCells<C>) {
      detail::uniform_facet_covariance(c, m);
    } else {
      throw invalid_input("measure(Uniform): facet covariances need the cell simplices (for_each_cell_simplex)");
    }
  }
  m.collect_zero_mass();
  return m;
}

}  // namespace pdm

#endif  // PDM_DENSITY_UNIFORM_HPP
