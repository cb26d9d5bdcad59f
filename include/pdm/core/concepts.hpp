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
//
// Optional hooks, each a concept of its own that generic code asks for with
// `if constexpr` or `requires` (never by probing a member name):
//   SpatiallyOrderedComplex  spatial_order() and spatial_rank(): a permutation
//                    of the cells with spatial locality and its inverse.
//   TrialUpdatableComplex    update_unless_hidden(): an update that stops
//                    before measuring when some site lost its cell.
//   HidingWitness .. first_hiding(dw) and hidden_by(h): certificates that a
//                    weight step hides a site (damped Newton line searches).
// A Complex offers each hook whole or not at all: a type that has only part
// of one (spatial_order() without spatial_rank(), first_hiding() without
// hidden_by(), ...) is not a Complex, so generic code rejects it at compile
// time instead of silently taking the path for complexes without the hook.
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

namespace detail {
// The members of each optional hook, checked without the concept it refines
// (Complex itself requires that they come whole).
template <class C>
concept names_spatial_order = requires(const C& c) { c.spatial_order(); };
template <class C>
concept names_spatial_rank = requires(const C& c) { c.spatial_rank(); };
template <class C>
concept spatial_order_members = requires(const C& c) {
  { c.spatial_order() } -> std::convertible_to<std::span<const Index>>;
  { c.spatial_rank() } -> std::convertible_to<std::span<const Index>>;
};

template <class C>
concept names_update_unless_hidden = requires(C& c) { c.update_unless_hidden(); };
template <class C>
concept trial_update_members = requires(C& c) {
  { c.update_unless_hidden() } -> std::same_as<bool>;
};

template <class C>
concept names_first_hiding = requires(const C& c, std::span<const typename C::Scalar> dw) { c.first_hiding(dw); };
template <class C>
concept names_hidden_by = requires { &C::hidden_by; };
template <class C>
concept hiding_witness_members = requires(const C& c, std::span<const typename C::Scalar> dw) {
  { c.first_hiding(dw).step } -> std::convertible_to<typename C::Scalar>;
  { c.hidden_by(c.first_hiding(dw)) } -> std::same_as<bool>;
};

/// Each optional hook is offered whole or not at all.
template <class C>
concept hooks_whole_or_absent =
    (!(names_spatial_order<C> || names_spatial_rank<C>) || spatial_order_members<C>) &&
    (!names_update_unless_hidden<C> || trial_update_members<C>) &&
    (!(names_first_hiding<C> || names_hidden_by<C>) || hiding_witness_members<C>);
}  // namespace detail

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
} && detail::hooks_whole_or_absent<C>;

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

/// A Complex whose cells come with a spatial numbering (concepts/SpatiallyOrderedComplex.md):
/// spatial_order()[k] is the cell at position k of an order with spatial
/// locality (neighbours in space are close in it), spatial_rank()[i] the
/// position of cell i, its inverse. Cell loops follow the order (density
/// integration, FacetLocator's slots) and solvers number their unknowns by
/// the rank: both must describe the same permutation.
template <class C>
concept SpatiallyOrderedComplex = Complex<C> && detail::spatial_order_members<C>;

/// A MutableComplex with a cheaper update for trials that are rejected as soon
/// as a site has no cell (concepts/TrialUpdatableComplex.md):
/// update_unless_hidden() does update() and returns true, or returns false
/// when some site is hidden, possibly without the measures (then only size,
/// sites, weights, is_hidden and the setters may be used before the next
/// update()).
template <class C>
concept TrialUpdatableComplex = MutableComplex<C> && detail::trial_update_members<C>;

/// A MutableComplex that certifies hidden sites along a weight step
/// (concepts/HidingWitness.md): h = first_hiding(dw) is a witness whose
/// h.step (+∞: none) is the least t found at which weights w + t dw (w the
/// current ones) hide a site, computed in floating point; after
/// set_weights(w + t dw) with t > h.step, hidden_by(h) tells exactly whether
/// the witness holds, i.e. the site is certainly hidden at those weights.
template <class C>
concept HidingWitness = MutableComplex<C> && detail::hiding_witness_members<C>;

/// Visit every facet once: f(const Facet&).
template <Complex C, class F>
void for_each_facet(const C& c, F&& f) {
  for (const auto& facet : c.facets()) f(facet);
}

}  // namespace pdm

#endif  // PDM_CORE_CONCEPTS_HPP
