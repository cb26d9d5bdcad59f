#ifndef PDM_DOMAIN_ANY_DOMAIN_FWD_HPP
#define PDM_DOMAIN_ANY_DOMAIN_FWD_HPP
// AnyDomain<D>, the domains a PowerDiagram<D> can be clipped to, named
// without Polygon2's definition (Boost.Geometry): enough to declare functions
// that take or return one. domain/any_domain.hpp completes it.
#include <type_traits>
#include <variant>

#include "pdm/domain/box.hpp"
#include "pdm/domain/convex_polytope.hpp"
#include "pdm/domain/periodic_box.hpp"

namespace pdm {

class Polygon2;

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

/// Dom is one of AnyDomain<D>'s alternatives (decided without completing it).
template <class Dom, class Variant>
struct is_alternative_of : std::false_type {};
template <class Dom, class... Alternatives>
struct is_alternative_of<Dom, std::variant<Alternatives...>>
    : std::bool_constant<(std::is_same_v<Dom, Alternatives> || ...)> {};
}  // namespace detail

template <int D>
using AnyDomain = typename detail::AnyDomainOf<D>::type;

/// A domain a PowerDiagram<D> takes: AnyDomain<D> or one of its alternatives.
template <class Dom, int D>
concept DiagramDomain = std::is_same_v<Dom, AnyDomain<D>> || detail::is_alternative_of<Dom, AnyDomain<D>>::value;

}  // namespace pdm

#endif  // PDM_DOMAIN_ANY_DOMAIN_FWD_HPP
