#ifndef PDM_DOMAIN_HALFSPACE_HPP
#define PDM_DOMAIN_HALFSPACE_HPP
#include "pdm/core/types.hpp"

namespace pdm {

/// The closed half-space {x : normal·x <= offset}; `normal` has unit length.
template <int D, class Scalar = double>
struct HalfSpace {
  Vec<D, Scalar> normal;
  Scalar offset = 0;

  Scalar signed_distance(const Vec<D, Scalar>& x) const { return normal.dot(x) - offset; }
  /// Mirror image of x across the bounding hyperplane.
  Vec<D, Scalar> reflect(const Vec<D, Scalar>& x) const {
    return x - Scalar(2) * signed_distance(x) * normal;
  }
};

/// Where a site x lies in domain d, whose mirrors' hyperplanes are `planes`
/// (d.halfspaces() for a bounded domain, none for a torus). A site must be
/// strictly inside: on a bounding hyperplane it would coincide with its mirror.
enum class SitePlacement { inside, not_finite, outside, on_boundary };
template <class Dom, class Planes, class Point>
SitePlacement site_placement(const Dom& d, const Planes& planes, const Point& x) {
  if (!is_finite(x)) return SitePlacement::not_finite;
  if (!d.contains(x)) return SitePlacement::outside;
  for (const auto& h : planes)
    if (!(h.signed_distance(x) < 0)) return SitePlacement::on_boundary;
  return SitePlacement::inside;
}

}  // namespace pdm

#endif  // PDM_DOMAIN_HALFSPACE_HPP
