#ifndef PDM_CORE_CONCEPTS_HPP
#define PDM_CORE_CONCEPTS_HPP
// The concepts of pdm (see concepts/*.md for the requirement tables).
//
//   Domain ......... a region Ω of R^D that cells are clipped to.
//   Complex ........ an orthogonal primal-dual complex: sites q_i, weights w_i,
//                    signed dual cell measures V_i and dual facets (A_ij, l_ij).
//   EmbeddedComplex  a Complex whose cells are flat regions of R^D, so that
//                    centroids b_i, b_ij and second moments make sense (power
//                    diagrams; not weighted triangulations of curved surfaces).
//   MutableComplex . set_weights + update (weights change, sites stay).
//   MovableComplex . set_sites + update (sites move too).
#include <concepts>
#include <cstddef>
#include <ranges>
#include <span>
#include <type_traits>

#include "pdm/core/types.hpp"
#include "pdm/domain/halfspace.hpp"

namespace pdm {

/// One dual facet A_ij between primal vertices i and j (each unordered pair
/// once, i < j, except on periodic domains where two sites may share several
/// facets through different periodic images; `shift` then tells them apart).
template <int D, class Scalar = double>
struct Facet {
  Index i = 0, j = 0;
  Scalar area = 0;             ///< A_ij: (D-1)-measure of the facet (signed on surfaces)
  Scalar length = 0;           ///< l_ij = |q_j + shift - q_i|
  Vec<D, Scalar> centroid;     ///< b_ij, in the frame of site i
  Vec<D, Scalar> shift;        ///< image of q_j seen by i is q_j + shift (0 unless periodic)
};

/// An Eigen column vector (or expression) of exactly D rows. Plain
/// std::convertible_to<Vec<D>> would also accept vectors of another size:
/// Eigen's converting constructor only checks sizes when instantiated.
template <class T, int D, class Scalar>
concept VectorOf = std::convertible_to<T, Vec<D, Scalar>> &&
    requires { requires std::remove_cvref_t<T>::RowsAtCompileTime == D && std::remove_cvref_t<T>::ColsAtCompileTime == 1; };

template <class T>
concept Domain = requires(const T& d, const Vec<T::dimension, typename T::Scalar>& x) {
  { T::dimension } -> std::convertible_to<int>;
  typename T::Scalar;
  { d.contains(x) } -> std::same_as<bool>;
  { d.volume() } -> std::convertible_to<typename T::Scalar>;
  { d.lower() } -> VectorOf<T::dimension, typename T::Scalar>;
  { d.upper() } -> VectorOf<T::dimension, typename T::Scalar>;
  { T::is_periodic } -> std::convertible_to<bool>;
};

/// A non-periodic Domain inside the convex region cut out by halfspaces()
/// (Ω itself when convex): mirror sites across these planes clip the cells.
template <class T>
concept BoundedDomain = Domain<T> && !T::is_periodic && requires(const T& d) {
  { d.halfspaces() } -> std::ranges::input_range;
  requires std::convertible_to<std::ranges::range_value_t<decltype(d.halfspaces())>,
                               HalfSpace<T::dimension, typename T::Scalar>>;
};

/// A flat torus [lower, lower + period) with opposite faces identified.
template <class T>
concept PeriodicDomain = Domain<T> && T::is_periodic && requires(const T& d, const Vec<T::dimension, typename T::Scalar>& x) {
  { d.period() } -> VectorOf<T::dimension, typename T::Scalar>;
  { d.wrap(x) } -> VectorOf<T::dimension, typename T::Scalar>;
  { d.displacement(x, x) } -> VectorOf<T::dimension, typename T::Scalar>;
};

template <class C>
concept Complex = requires(const C& c, Index i) {
  { C::dimension } -> std::convertible_to<int>;
  typename C::Scalar;
  { c.size() } -> std::convertible_to<Index>;
  { c.site(i) } -> VectorOf<C::dimension, typename C::Scalar>;
  { c.weight(i) } -> std::convertible_to<typename C::Scalar>;
  { c.volume(i) } -> std::convertible_to<typename C::Scalar>;
  { c.is_hidden(i) } -> std::same_as<bool>;
  { c.facets() } -> std::convertible_to<std::span<const Facet<C::dimension, typename C::Scalar>>>;
};

template <class C>
concept EmbeddedComplex = Complex<C> && requires(const C& c, Index i) {
  { c.centroid(i) } -> VectorOf<C::dimension, typename C::Scalar>;
  { c.second_moment(i) } -> std::convertible_to<typename C::Scalar>;
  { c.boundary_area(i) } -> std::convertible_to<typename C::Scalar>;
  { c.boundary_centroid(i) } -> VectorOf<C::dimension, typename C::Scalar>;
  { c.boundary_normal_integral(i) } -> VectorOf<C::dimension, typename C::Scalar>;
};

template <class C>
concept MutableComplex = Complex<C> && requires(C& c, std::span<const typename C::Scalar> w) {
  c.set_weights(w);
  c.update();
};

template <class C>
concept MovableComplex = MutableComplex<C> &&
    requires(C& c, std::span<const Vec<C::dimension, typename C::Scalar>> q) { c.set_sites(q); };

/// Visit every facet once: f(const Facet&).
template <Complex C, class F>
void for_each_facet(const C& c, F&& f) {
  for (const auto& facet : c.facets()) f(facet);
}

}  // namespace pdm

#endif  // PDM_CORE_CONCEPTS_HPP
