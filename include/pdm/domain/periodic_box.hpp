#ifndef PDM_DOMAIN_PERIODIC_BOX_HPP
#define PDM_DOMAIN_PERIODIC_BOX_HPP
// Flat torus: the box [lower, lower + period) with opposite faces identified.
#include "pdm/core/types.hpp"

namespace pdm {

template <int D, class Scalar_ = double>
class PeriodicBox {
 public:
  static constexpr int dimension = D;
  static constexpr bool is_periodic = true;
  static constexpr bool is_convex = true;  ///< cells are clipped by halfspaces() (or wrapped) alone
  using Scalar = Scalar_;
  using Point = Vec<D, Scalar>;

  PeriodicBox() : PeriodicBox(Point::Zero(), Point::Ones()) {}
  explicit PeriodicBox(Scalar side) : PeriodicBox(Point::Zero(), Point::Constant(side)) {}
  PeriodicBox(const Point& lower, const Point& period) : lower_(lower), period_(period) {
    for (int k = 0; k < D; ++k)
      if (!(std::isfinite(lower[k]) && std::isfinite(period[k]) && period[k] > 0))
        throw invalid_input("PeriodicBox: need finite lower and positive period, got lower " +
                            to_string(lower) + " period " + to_string(period));
  }
  const Point& lower() const { return lower_; }
  Point upper() const { return lower_ + period_; }
  const Point& period() const { return period_; }
  bool contains(const Point& x) const {
    return (x.array() >= lower_.array()).all() && (x.array() < (lower_ + period_).array()).all();
  }
  Scalar volume() const { return period_.prod(); }
  /// The representative of x in [lower, lower + period).
  Point wrap(Point x) const {
    for (int k = 0; k < D; ++k) {
      x[k] = lower_[k] + std::fmod(x[k] - lower_[k], period_[k]);
      if (x[k] < lower_[k]) x[k] += period_[k];
      if (x[k] >= lower_[k] + period_[k]) x[k] = lower_[k];
    }
    return x;
  }
  /// Shortest periodic displacement from a to b.
  Point displacement(const Point& a, const Point& b) const {
    Point d = b - a;
    for (int k = 0; k < D; ++k) d[k] -= period_[k] * std::round(d[k] / period_[k]);
    return d;
  }

 private:
  Point lower_, period_;
};

}  // namespace pdm

#endif  // PDM_DOMAIN_PERIODIC_BOX_HPP
