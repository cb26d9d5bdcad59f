#ifndef PDM_CORE_TYPES_HPP
#define PDM_CORE_TYPES_HPP
// Basic vocabulary types shared by every part of pdm.
#include <Eigen/Dense>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"

namespace pdm {

using Index = std::int64_t;

template <int D, class Scalar = double>
using Vec = Eigen::Matrix<Scalar, D, 1>;

template <int D, class Scalar = double>
using Mat = Eigen::Matrix<Scalar, D, D>;

/// Sites stored as an array of fixed-size vectors (aligned-free: fixed sizes
/// that are not multiples of 16 bytes need no aligned allocator).
template <int D, class Scalar = double>
using PointList = std::vector<Vec<D, Scalar>, Eigen::aligned_allocator<Vec<D, Scalar>>>;

template <int D, class Scalar>
std::string to_string(const Vec<D, Scalar>& v) {
  std::ostringstream s;
  s.precision(17);
  s << '(';
  for (int k = 0; k < D; ++k) s << (k ? ", " : "") << v[k];
  s << ')';
  return s.str();
}

template <int D, class Scalar>
bool is_finite(const Vec<D, Scalar>& v) {
  for (int k = 0; k < D; ++k)
    if (!std::isfinite(v[k])) return false;
  return true;
}

}  // namespace pdm

#endif  // PDM_CORE_TYPES_HPP
