#ifndef PDM_POWER_POWER_PREDICATES_HPP
#define PDM_POWER_POWER_PREDICATES_HPP
// The 2D power test (is t inside the power circle of p, q, r?, thesis 2.3)
// with a semi-static filter. CGAL 5.5's Epick has static filters for the 3D
// power test but not for the 2D one, whose interval-arithmetic filter was
// 9% of a 10^6-cell capacity solve (the edge tests of every diagram repair).
// Here the determinant is evaluated in double and its sign returned when it
// exceeds a bound on its rounding error; otherwise Epick's exact predicate
// decides. The results are Epick's, bit for bit.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_structural_filtering_traits.h>
#include <CGAL/determinant.h>

#include <algorithm>
#include <cmath>

namespace pdm {

namespace detail {
/// Rounding-error bound of the power test's determinant when every translated
/// coordinate is at most 1 and the weight differences and squared
/// coordinates at most 1, derived with CGAL's Static_filter_error as CGAL's
/// own filters are (1.932731318737837e-14; its last digits depend on how the
/// derivation is compiled, hence rounded up here;
/// tests/power/test_power_predicates.cpp recomputes it).
inline constexpr double power_circle_2_epsilon = 1.93274e-14;
}  // namespace detail

/// Drop-in for CGAL::Epick::Power_side_of_oriented_power_circle_2 with four
/// weighted points: the sign of
///
///   | px-tx  py-ty  (px-tx)²+(py-ty)² - (pw-tw) |
///   | qx-tx  qy-ty  (qx-tx)²+(qy-ty)² - (qw-tw) |
///   | rx-tx  ry-ty  (rx-tx)²+(ry-ty)² - (rw-tw) |
///
/// as an oriented side (ON_POSITIVE_SIDE: t strictly inside the power circle
/// of the counter-clockwise p, q, r).
/// The other arities (collinear and coincident points) are Epick's.
struct PowerSideOfOrientedPowerCircle2 : CGAL::Epick::Power_side_of_oriented_power_circle_2 {
  using Base = CGAL::Epick::Power_side_of_oriented_power_circle_2;
  using Base::operator();
  using Weighted_point_2 = CGAL::Epick::Weighted_point_2;
  using result_type = CGAL::Oriented_side;

  CGAL::Oriented_side operator()(const Weighted_point_2& p, const Weighted_point_2& q, const Weighted_point_2& r,
                                 const Weighted_point_2& t) const {
    const double tx = t.x(), ty = t.y(), tw = t.weight();
    const double dpx = p.x() - tx, dpy = p.y() - ty, dpw = tw - p.weight();
    const double dqx = q.x() - tx, dqy = q.y() - ty, dqw = tw - q.weight();
    const double drx = r.x() - tx, dry = r.y() - ty, drw = tw - r.weight();
    const double dpz = (dpx * dpx + dpy * dpy) + dpw;
    const double dqz = (dqx * dqx + dqy * dqy) + dqw;
    const double drz = (drx * drx + dry * dry) + drw;
    const double det = CGAL::determinant(dpx, dpy, dpz, dqx, dqy, dqz, drx, dry, drz);
    const double max_x = std::max({std::abs(dpx), std::abs(dqx), std::abs(drx)});
    const double max_y = std::max({std::abs(dpy), std::abs(dqy), std::abs(dry)});
    const double max_w = std::max({std::abs(dpw), std::abs(dqw), std::abs(drw)});
    const double low = std::min(max_x, max_y), high = std::max(max_x, max_y);
    // Away from underflow and overflow, the error of det is at most
    // ε · max_x · max_y · max(max_w, high²) (columns scale independently; the
    // third holds squares and weight differences).
    if (low >= 1e-58 && high <= 1e60 && max_w <= 1e120) {
      const double eps = detail::power_circle_2_epsilon * max_x * max_y * std::max(max_w, high * high);
      if (det > eps) return CGAL::ON_POSITIVE_SIDE;
      if (det < -eps) return CGAL::ON_NEGATIVE_SIDE;
    }
    return Base::operator()(p, q, r, t);
  }
};

/// CGAL's Epick with the filtered 2D power test: the geometric traits of
/// pdm's 2D regular triangulations (CGAL's insertion makes most of its
/// power tests through them).
struct EpickFilteredPower2 : CGAL::Epick {
  using Power_side_of_oriented_power_circle_2 = PowerSideOfOrientedPowerCircle2;
  Power_side_of_oriented_power_circle_2 power_side_of_oriented_power_circle_2_object() const { return {}; }
};

}  // namespace pdm

namespace CGAL {
/// Epick's structural filtering (point location by an inexact walk first),
/// so that a triangulation with these traits is Epick's, face for face.
template <>
struct Triangulation_structural_filtering_traits<pdm::EpickFilteredPower2> {
  typedef Tag_true Use_structural_filtering_tag;
};
}  // namespace CGAL

#endif  // PDM_POWER_POWER_PREDICATES_HPP
