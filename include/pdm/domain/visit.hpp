#ifndef PDM_DOMAIN_VISIT_HPP
#define PDM_DOMAIN_VISIT_HPP
// The domain of a complex, whether c.domain() returns one domain type or a
// std::variant of several (PowerDiagram's AnyDomain), and whether it is convex
// (concepts/ConvexityAwareDomain.md):
//
//   ConvexityAwareDomain<T>   a Domain with a constant T::is_convex
//   NonConvexDomain<T>        ... false, and the domain clips convex 2D cells itself
//                             (clip_cell_measures, as Polygon2)
//   DomainOf<T>               a ConvexityAwareDomain, or a std::variant of them
//   ComplexWithDomain<C>      a Complex whose c.domain() is a DomainOf
//   visit_domain(d, f)        f(the domain itself): std::visit for a variant
//   is_convex(d)              T::is_convex of the domain held
//
// Generic code asks `if constexpr (ComplexWithDomain<C>)` and visits; a
// non-convex domain is recognised by is_convex alone.
#include <concepts>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "pdm/core/concepts.hpp"

namespace pdm {

template <class T>
concept ConvexityAwareDomain = Domain<T> && requires {
  { T::is_convex } -> std::convertible_to<bool>;
  typename std::bool_constant<T::is_convex>;  // a constant expression
};

template <class T>
concept NonConvexDomain = ConvexityAwareDomain<T> && BoundedDomain<T> && !T::is_convex && (T::dimension == 2) &&
    requires(const T& d, const Vec<2, typename T::Scalar>& q, const std::vector<Vec<2, typename T::Scalar>>& poly,
             const std::vector<Index>& labels) { d.clip_cell_measures(q, poly, labels); };

namespace detail {
template <class T>
struct DomainVariant : std::false_type {};
template <class... T>
struct DomainVariant<std::variant<T...>> : std::bool_constant<(ConvexityAwareDomain<T> && ...)> {};
}  // namespace detail

/// A domain, or a std::variant of domains chosen at run time.
template <class T>
concept DomainOf = ConvexityAwareDomain<T> || detail::DomainVariant<T>::value;

/// A Complex clipped to a domain: c.domain() is a DomainOf (either kind).
template <class C>
concept ComplexWithDomain =
    Complex<C> && requires(const C& c) { requires DomainOf<std::remove_cvref_t<decltype(c.domain())>>; };

/// f(d) with the domain d holds: std::visit for a variant, a plain call otherwise.
template <DomainOf T, class F>
decltype(auto) visit_domain(const T& d, F&& f) {
  if constexpr (ConvexityAwareDomain<T>)
    return std::forward<F>(f)(d);
  else
    return std::visit(std::forward<F>(f), d);
}

/// Whether the domain held is convex (T::is_convex).
template <DomainOf T>
bool is_convex(const T& d) {
  return visit_domain(d, [](const auto& x) { return std::remove_cvref_t<decltype(x)>::is_convex; });
}

}  // namespace pdm

#endif  // PDM_DOMAIN_VISIT_HPP
