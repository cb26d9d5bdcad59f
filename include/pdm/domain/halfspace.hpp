#pragma once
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

}  // namespace pdm
