#ifndef PDM_DOMAIN_ANY_DOMAIN_HPP
#define PDM_DOMAIN_ANY_DOMAIN_HPP
// The domains a PowerDiagram<D> can be clipped to, chosen at run time.
#include <variant>

#include "pdm/domain/box.hpp"
#include "pdm/domain/convex_polytope.hpp"
#include "pdm/domain/periodic_box.hpp"
#include "pdm/domain/polygon2.hpp"

namespace pdm {

namespace detail {
template <int D>
struct AnyDomainOf {
  using type = std::variant<Box<D>, PeriodicBox<D>>;
};
template <>
struct AnyDomainOf<3> {
  using type = std::variant<Box<3>, PeriodicBox<3>, ConvexPolytope<3>>;
};
template <>
struct AnyDomainOf<2> {
  using type = std::variant<Box<2>, PeriodicBox<2>, ConvexPolytope<2>, Polygon2>;
};
}  // namespace detail

template <int D>
using AnyDomain = typename detail::AnyDomainOf<D>::type;

}  // namespace pdm

#endif  // PDM_DOMAIN_ANY_DOMAIN_HPP
