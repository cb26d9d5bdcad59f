#ifndef PDM_DENSITY_MEASURES_HPP
#define PDM_DENSITY_MEASURES_HPP
// Cell and facet measures of a complex under a density ρ (3.4):
//   V_i^ρ = ∫_{V_i} ρ,  b_i^ρ = ∫_{V_i} ρx / V_i^ρ,  ∫_{V_i} ρ|x - q_i|²,
//   A_ij^ρ = ∫_{A_ij} ρ,  b_ij^ρ,  ∫_{A_ij} ρ (x - b_ij^ρ)(x - b_ij^ρ)^T,
// one value per cell (parallel to the sites) and per facet (parallel to
// c.facets()). Every density model provides
//   measure(c, density, parts) -> DensityMeasures<D, Scalar>
// (density/uniform.hpp, image.hpp, function.hpp); operators and solvers take
// the result, so a new density only has to integrate.
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "pdm/core/concepts.hpp"
#include "pdm/core/large_vector.hpp"

namespace pdm {

/// Which measures to compute (bit flags). Masses are always computed.
enum class MeasureParts : unsigned {
  mass = 1u,               ///< V_i^ρ
  moments = 2u,            ///< b_i^ρ and ∫ρ|x - q_i|²
  facets = 4u,             ///< A_ij^ρ
  facet_moments = 8u,      ///< b_ij^ρ
  facet_covariance = 16u,  ///< ∫_{A_ij} ρ (x - b_ij^ρ)(x - b_ij^ρ)^T (for the Hessian 2.25)
  standard = 1u | 2u | 4u | 8u,
  all = 31u,
};
constexpr MeasureParts operator|(MeasureParts a, MeasureParts b) { return MeasureParts(unsigned(a) | unsigned(b)); }
constexpr bool has(MeasureParts set, MeasureParts part) { return (unsigned(set) & unsigned(part)) == unsigned(part); }
/// Adds what a part depends on (facet moments need facet masses, ...).
constexpr MeasureParts normalized(MeasureParts p) {
  if (has(p, MeasureParts::facet_covariance)) p = p | MeasureParts::facet_moments;
  if (has(p, MeasureParts::facet_moments)) p = p | MeasureParts::facets;
  return p | MeasureParts::mass;
}
/// What the capacity solver needs: V^ρ and A^ρ.
inline constexpr MeasureParts capacity_parts = MeasureParts::mass | MeasureParts::facets;

template <int D, class Scalar = double>
struct DensityMeasures {
  using Point = Vec<D, Scalar>;
  using Matrix = Mat<D, Scalar>;
  MeasureParts parts = MeasureParts::mass;
  // LargeVector: a solver measures ~100 MB per call at 10^6 cells; on huge
  // pages that fresh memory costs 1/512 of the page faults.
  LargeVector<Scalar> mass;             ///< V_i^ρ
  LargeVector<Point> centroid;          ///< b_i^ρ; NaN where V_i^ρ = 0 (moments)
  LargeVector<Scalar> second_moment;    ///< ∫_{V_i} ρ |x - q_i|² (moments)
  LargeVector<Scalar> facet_mass;       ///< A_ij^ρ, parallel to c.facets() (facets)
  LargeVector<Point> facet_centroid;    ///< b_ij^ρ in the frame of site i (facet_moments)
  LargeVector<Matrix> facet_covariance;  ///< about b_ij^ρ (facet_covariance)
  /// Cells whose mass is not positive (hidden sites, cells inside zero-density
  /// regions): reported here, never divided by (their centroid is NaN).
  std::vector<Index> zero_mass;

  Index size() const { return Index(mass.size()); }
  /// Σ_i V_i^ρ = |Ω|^ρ (the cells partition Ω).
  Scalar total_mass() const {
    Scalar s = 0;
    for (Scalar m : mass) s += m;
    return s;
  }
  /// Sizes every requested array for n cells and f facets (zeros; NaN centroids).
  void resize(Index n, Index f, MeasureParts p) {
    p = normalized(p);
    parts = p;
    const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
    mass.assign(n, Scalar(0));
    centroid.assign(has(p, MeasureParts::moments) ? n : 0, Point::Constant(nan));
    second_moment.assign(has(p, MeasureParts::moments) ? n : 0, Scalar(0));
    facet_mass.assign(has(p, MeasureParts::facets) ? f : 0, Scalar(0));
    facet_centroid.assign(has(p, MeasureParts::facet_moments) ? f : 0, Point::Constant(nan));
    facet_covariance.assign(has(p, MeasureParts::facet_covariance) ? f : 0, Matrix::Zero());
    zero_mass.clear();
  }
  void collect_zero_mass() {
    zero_mass.clear();
    for (Index i = 0; i < size(); ++i)
      if (!(mass[i] > 0)) zero_mass.push_back(i);
  }
};

/// A density of R^D: a non-negative field with a point value. Its measures on
/// a complex come from measure(c, density, parts) (see DensityFor).
template <class R, int D, class Scalar = double>
concept Density = requires(const R& r, const Vec<D, Scalar>& x) {
  { r.value(x) } -> std::convertible_to<Scalar>;
};

/// R can be integrated over the cells and facets of complex C.
template <class R, class C>
concept DensityFor = Complex<C> && Density<R, C::dimension, typename C::Scalar> &&
                     requires(const C& c, const R& r, MeasureParts p) {
                       { measure(c, r, p) } -> std::same_as<DensityMeasures<C::dimension, typename C::Scalar>>;
                     };

}  // namespace pdm

#endif  // PDM_DENSITY_MEASURES_HPP
