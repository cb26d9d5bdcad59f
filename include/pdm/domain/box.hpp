#ifndef PDM_DOMAIN_BOX_HPP
#define PDM_DOMAIN_BOX_HPP
// Axis-aligned box [lower, upper] in R^D: the default domain, any D.
#include <vector>

#include "pdm/domain/halfspace.hpp"

namespace pdm {

template <int D, class Scalar_ = double>
class Box {
 public:
  static constexpr int dimension = D;
  static constexpr bool is_periodic = false;
  static constexpr bool is_convex = true;  ///< cells are clipped by halfspaces() (or wrapped) alone
  using Scalar = Scalar_;
  using Point = Vec<D, Scalar>;

  Box() : Box(Point::Zero(), Point::Ones()) {}
  Box(const Point& lower, const Point& upper) : lower_(lower), upper_(upper) {
    for (int k = 0; k < D; ++k)
      if (!(std::isfinite(lower[k]) && std::isfinite(upper[k]) && lower[k] < upper[k]))
        throw invalid_input("Box: need finite lower < upper in every coordinate, got lower " +
                            to_string(lower) + " upper " + to_string(upper));
  }
  static Box unit() { return Box(); }

  const Point& lower() const { return lower_; }
  const Point& upper() const { return upper_; }
  bool contains(const Point& x) const {
    return (x.array() >= lower_.array()).all() && (x.array() <= upper_.array()).all();
  }
  bool contains_strictly(const Point& x) const {
    return (x.array() > lower_.array()).all() && (x.array() < upper_.array()).all();
  }
  Scalar volume() const { return (upper_ - lower_).prod(); }
  Point centroid() const { return (lower_ + upper_) / 2; }
  /// The 2D bounding planes, in the order -x0, +x0, -x1, +x1, ...
  std::vector<HalfSpace<D, Scalar>> halfspaces() const {
    std::vector<HalfSpace<D, Scalar>> h;
    for (int k = 0; k < D; ++k) {
      Point n = Point::Zero();
      n[k] = -1;
      h.push_back({n, -lower_[k]});
      n[k] = 1;
      h.push_back({n, upper_[k]});
    }
    return h;
  }

 private:
  Point lower_, upper_;
};

}  // namespace pdm

#endif  // PDM_DOMAIN_BOX_HPP
