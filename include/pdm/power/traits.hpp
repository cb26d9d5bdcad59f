#ifndef PDM_POWER_TRAITS_HPP
#define PDM_POWER_TRAITS_HPP
// The default traits of RegularTriangulation and PowerDiagram, without CGAL's
// headers: the kernels are only named here (forward declarations), so that
// the declaration of PowerDiagram (power_diagram_decl.hpp) parses no CGAL.
#include <type_traits>

namespace CGAL {
class Epick;
template <class Dim>
struct Epick_d;
template <int dim>
struct Dimension_tag;
}  // namespace CGAL

namespace pdm {

/// Default traits: CGAL's Epick kernel (exact predicates, double constructions).
template <int D>
struct EpickTraits {
  using Scalar = double;
  using Kernel = std::conditional_t<(D <= 3), CGAL::Epick, CGAL::Epick_d<CGAL::Dimension_tag<D>>>;
};

}  // namespace pdm

#endif  // PDM_POWER_TRAITS_HPP
