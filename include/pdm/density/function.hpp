#ifndef PDM_DENSITY_FUNCTION_HPP
#define PDM_DENSITY_FUNCTION_HPP
// FunctionDensity: an analytic density ρ(x), integrated by quadrature over
// the signed orthoschemes (p_0 = q_i, ..., p_D) whose signed sum is each cell
// (for_each_cell_simplex; any dimension), and over their top faces for the
// facet integrals.
//
// Accuracy. A Grundmann-Möller rule of degree d (default 5) is exact on every
// orthoscheme for polynomials of degree <= d, and the orthoschemes add up to
// the cell exactly, so for a polynomial ρ of degree p:
//   V_i^ρ, A_ij^ρ exact if p <= d;  b_i^ρ, b_ij^ρ if p <= d - 1;
//   ∫ρ|x - q_i|² and facet covariances if p <= d - 2 (up to rounding).
// For a smooth ρ the error of each quantity is O(h^{d+1}) relative to it,
// h the size of a cell (tests/density: a Gaussian bump, 2D and 3D).
// The orthoschemes are signed and some of their points (weighted circumcenters
// of faces) may lie a little outside the cell or even outside Ω, so ρ must be
// defined and smooth on a neighbourhood of Ω. On a periodic domain ρ is
// evaluated at the periodic representative of each point.
#include <optional>
#include <type_traits>
#include <utility>
#include <variant>

#include "pdm/density/cell_geometry.hpp"
#include "pdm/density/measures.hpp"
#include "pdm/density/quadrature.hpp"
#include "pdm/domain/periodic_box.hpp"
#include "pdm/domain/visit.hpp"

namespace pdm {

template <int D, class F, class Scalar_ = double>
class FunctionDensity {
 public:
  static constexpr int dimension = D;
  using Scalar = Scalar_;
  using Point = Vec<D, Scalar>;

  explicit FunctionDensity(F f, int degree = 5)
      : f_(std::move(f)), cell_rule_(grundmann_moller_rule(D, degree)), facet_rule_(grundmann_moller_rule(D - 1, degree)) {}

  Scalar value(const Point& x) const { return Scalar(f_(x)); }
  int degree() const { return cell_rule_.degree; }
  const SimplexRule& cell_rule() const { return cell_rule_; }
  const SimplexRule& facet_rule() const { return facet_rule_; }

 private:
  F f_;
  SimplexRule cell_rule_, facet_rule_;
};

/// FunctionDensity<D> from any callable Scalar(const Vec<D>&).
template <int D, class F>
FunctionDensity<D, std::decay_t<F>> function_density(F&& f, int degree = 5) {
  return FunctionDensity<D, std::decay_t<F>>(std::forward<F>(f), degree);
}

namespace detail {
/// The periodic box of a complex's domain, if it has one.
template <class C>
std::optional<PeriodicBox<C::dimension, typename C::Scalar>> periodic_box_of(const C& c) {
  if constexpr (ComplexWithDomain<C>) {
    return visit_domain(c.domain(), [](const auto& d) -> std::optional<PeriodicBox<C::dimension, typename C::Scalar>> {
      if constexpr (std::decay_t<decltype(d)>::is_periodic)
        return PeriodicBox<C::dimension, typename C::Scalar>(d.lower(), d.period());
      else
        return std::nullopt;
    });
  } else {
    return std::nullopt;
  }
}
}  // namespace detail

template <SimplicialCells C, class F>
DensityMeasures<C::dimension, typename C::Scalar> measure(const C& c,
                                                          const FunctionDensity<C::dimension, F, typename C::Scalar>& rho,
                                                          MeasureParts parts = MeasureParts::standard) {
  constexpr int D = C::dimension;
  using Scalar = typename C::Scalar;
  using Point = Vec<D, Scalar>;
  DensityMeasures<D, Scalar> m;
  const Index n = c.size();
  const auto facets = c.facets();
  m.resize(n, Index(facets.size()), parts);
  parts = m.parts;
  const bool moments = has(parts, MeasureParts::moments), want_facets = has(parts, MeasureParts::facets),
             facet_moments = has(parts, MeasureParts::facet_moments),
             covariance = has(parts, MeasureParts::facet_covariance);
  const auto torus = detail::periodic_box_of(c);
  auto eval = [&](const Point& x) { return torus ? rho.value(torus->wrap(x)) : rho.value(x); };
  const SimplexRule& cr = rho.cell_rule();
  const SimplexRule& fr = rho.facet_rule();
  std::optional<FacetLocator<D, Scalar>> locate;
  if (want_facets) locate.emplace(c);
  // Facet sums in the frame of the owner, about q_i: mass, ∫ρ(x - q_i), ∫ρ(x - q_i)(x - q_i)^T.
  PointList<D, Scalar> facet_moment(facet_moments ? facets.size() : 0, Point::Zero());

  detail::for_each_cell(c, 16, [&](Index i, Index slot, detail::NoScratch&) {
    const Point qi = c.site(i);
    Scalar mass = 0, second = 0;
    Point moment = Point::Zero();
    c.for_each_cell_simplex(i, [&](const Flag<D, D, Scalar>& flag) {
      const Scalar vol = flag.volume();
      if (vol != 0) {
        for (std::size_t q = 0; q < cr.size(); ++q) {
          Point y = Point::Zero();  // x - q_i
          for (int k = 0; k <= D; ++k) y += cr.barycentric[q * (D + 1) + k] * (flag.p[k] - qi);
          const Scalar r = vol * cr.weights[q] * eval(Point(qi + y));
          mass += r;
          if (moments) {
            moment += r * y;
            second += r * y.squaredNorm();
          }
        }
      }
      if (!want_facets) return;
      const Scalar a = flag.facet_measure();
      if (a == 0) return;
      const Index facet = locate->owned_extended(c, slot, flag.neighbour);
      if (facet < 0) return;
      for (std::size_t q = 0; q < fr.size(); ++q) {
        Point y = Point::Zero();
        for (int k = 0; k < D; ++k) y += fr.barycentric[q * D + k] * (flag.p[k + 1] - qi);
        const Scalar r = a * fr.weights[q] * eval(Point(qi + y));
        m.facet_mass[facet] += r;
        if (facet_moments) facet_moment[facet] += r * y;
        if (covariance) m.facet_covariance[facet] += r * y * y.transpose();
      }
    });
    m.mass[i] = mass;
    if (moments && mass > 0) {
      m.centroid[i] = qi + moment / mass;
      m.second_moment[i] = second;
    }
  });
  if (facet_moments)
    for (std::size_t k = 0; k < facets.size(); ++k) {
      const Scalar a = m.facet_mass[k];
      if (a == 0) continue;
      const Point y = facet_moment[k] / a;  // b_ij - q_i
      m.facet_centroid[k] = Point(c.site(facets[k].i)) + y;
      if (covariance) m.facet_covariance[k] -= a * y * y.transpose();
    }
  m.collect_zero_mass();
  return m;
}

}  // namespace pdm

#endif  // PDM_DENSITY_FUNCTION_HPP
