#ifndef PDM_TESTS_POWER_BRUTE_FORCE_2D_HPP
#define PDM_TESTS_POWER_BRUTE_FORCE_2D_HPP
// Independent reference for 2D power cells: cell i is the domain intersected,
// one Boost.Geometry boolean at a time, with the half-plane
//   { x : |x - q_i|² - w_i <= |x - q_j|² - w_j }   for every other site j
// (brute force over all pairs; no triangulation, no mirrors, no classification).
#include <boost/geometry.hpp>

#include <cmath>
#include <vector>

#include "pdm/core/types.hpp"
#include "pdm/domain/polygon2.hpp"  // pdm::detail::exact_intersection (Boost.Geometry without rescaling)

// GCC 12 reports a false -Wmaybe-uninitialized inside Boost.Geometry's rescale
// policy (boostorg/geometry: get_rescale_policy 'factor') wherever a boolean is
// inlined; the pragma covers the call sites in this header only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace pdm_test {

namespace bg = boost::geometry;
using BPoint = bg::model::point<double, 2, bg::cs::cartesian>;
using BPolygon = bg::model::polygon<BPoint, false, true>;
using BMulti = bg::model::multi_polygon<BPolygon>;

/// A polygon from rings (outer first, then holes), orientation fixed by correct().
inline BMulti make_domain(const std::vector<std::vector<pdm::Vec<2>>>& rings) {
  BPolygon p;
  for (std::size_t k = 0; k < rings.size(); ++k) {
    auto& r = k == 0 ? p.outer() : (p.inners().emplace_back(), p.inners().back());
    for (const auto& v : rings[k]) r.push_back(BPoint(v[0], v[1]));
    r.push_back(BPoint(rings[k][0][0], rings[k][0][1]));
  }
  bg::correct(p);
  return BMulti{p};
}

struct RefCell {
  double area = 0;
  pdm::Vec<2> centroid = pdm::Vec<2>::Zero();
  double second_moment = 0;  // ∫ |x - q_i|²
  int pieces = 0;
};

/// Exact (up to rounding) moments of a multipolygon by Green's theorem on its
/// ring edges (the region is on the left of every ring once corrected).
inline RefCell moments(const BMulti& m, const pdm::Vec<2>& q) {
  RefCell c;
  pdm::Vec<2> moment = pdm::Vec<2>::Zero();
  auto ring = [&](const auto& r) {
    for (std::size_t k = 0; k + 1 < r.size(); ++k) {
      const double ax = bg::get<0>(r[k]) - q[0], ay = bg::get<1>(r[k]) - q[1];
      const double bx = bg::get<0>(r[k + 1]) - q[0], by = bg::get<1>(r[k + 1]) - q[1];
      const double cr = ax * by - ay * bx;
      c.area += cr / 2;
      moment += cr / 6 * pdm::Vec<2>(ax + bx, ay + by);
      c.second_moment += cr / 12 * (ax * ax + ay * ay + bx * bx + by * by + ax * bx + ay * by);
    }
  };
  for (const auto& p : m) {
    ring(p.outer());
    for (const auto& h : p.inners()) ring(h);
  }
  c.pieces = int(m.size());
  c.centroid = c.area > 0 ? pdm::Vec<2>(q + moment / c.area) : pdm::Vec<2>::Constant(NAN);
  return c;
}

/// The clipped power cell of site i, as a multipolygon.
inline BMulti brute_cell(const BMulti& domain, const pdm::PointList<2>& q, const std::vector<double>& w,
                         std::size_t i) {
  double extent = 1;
  for (const auto& p : domain)
    for (const auto& v : p.outer()) extent = std::max({extent, std::abs(bg::get<0>(v)), std::abs(bg::get<1>(v))});
  BMulti cell = domain;
  for (std::size_t j = 0; j < q.size() && !cell.empty(); ++j) {
    if (j == i) continue;
    const pdm::Vec<2> d = q[j] - q[i];
    const double len = d.norm();
    const pdm::Vec<2> u = d / len, t(-u[1], u[0]);
    // 2 x·(q_j - q_i) <= |q_j|² - |q_i|² - w_j + w_i
    const double c = (q[j].squaredNorm() - q[i].squaredNorm() - w[j] + w[i]) / (2 * len);
    const pdm::Vec<2> p0 = c * u;
    const double R = 4 * (extent + std::abs(c));
    BPolygon half;
    for (const pdm::Vec<2>& v : {pdm::Vec<2>(p0 - R * t), pdm::Vec<2>(p0 + R * t), pdm::Vec<2>(p0 + R * t - 2 * R * u),
                                 pdm::Vec<2>(p0 - R * t - 2 * R * u), pdm::Vec<2>(p0 - R * t)})
      half.outer().push_back(BPoint(v[0], v[1]));
    bg::correct(half);
    BMulti next;
    pdm::detail::exact_intersection(cell, half, next);
    cell = std::move(next);
  }
  return cell;
}

inline RefCell brute_force_cell(const BMulti& domain, const pdm::PointList<2>& q, const std::vector<double>& w,
                                std::size_t i) {
  return moments(brute_cell(domain, q, w, i), q[i]);
}

}  // namespace pdm_test

#pragma GCC diagnostic pop

#endif  // PDM_TESTS_POWER_BRUTE_FORCE_2D_HPP
