// The filtered 2D power test (power/power_predicates.hpp) against the same
// determinant in exact rational arithmetic, on random, near-degenerate and
// exactly degenerate quadruples at scales from 2^-200 to 2^200; CGAL's
// regular triangulation with the filtered traits against Epick's.
#include <gtest/gtest.h>

#include <CGAL/Filtered_kernel/internal/Static_filters/Static_filter_error.h>
#include <CGAL/Gmpq.h>
#include <CGAL/Regular_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "pdm/power/power_predicates.hpp"

namespace {

using WP = pdm::PowerSideOfOrientedPowerCircle2::Weighted_point_2;
using Point = CGAL::Epick::Point_2;

/// The sign of the determinant of power_predicates.hpp, in rationals.
CGAL::Oriented_side exact_side(const WP& p, const WP& q, const WP& r, const WP& t) {
  using Q = CGAL::Gmpq;
  auto row = [&](const WP& a) {
    const Q x = Q(a.x()) - Q(t.x()), y = Q(a.y()) - Q(t.y());
    return std::array<Q, 3>{x, y, x * x + y * y - (Q(a.weight()) - Q(t.weight()))};
  };
  const auto a = row(p), b = row(q), c = row(r);
  const Q det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                a[2] * (b[0] * c[1] - b[1] * c[0]);
  return CGAL::Oriented_side(CGAL::sign(det));
}

/// The determinant evaluated naively in double.
double naive_determinant(const WP& p, const WP& q, const WP& r, const WP& t) {
  auto row = [&](const WP& a) {
    const double x = a.x() - t.x(), y = a.y() - t.y();
    return std::array<double, 3>{x, y, (x * x + y * y) + (t.weight() - a.weight())};
  };
  const auto a = row(p), b = row(q), c = row(r);
  return CGAL::determinant(a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]);
}
/// Its sign: what the filter must not return unchecked.
CGAL::Oriented_side naive_side(const WP& p, const WP& q, const WP& r, const WP& t) {
  return CGAL::Oriented_side(CGAL::sign(naive_determinant(p, q, r, t)));
}

WP scaled(const WP& a, int k) {
  return WP(Point(std::ldexp(a.x(), k), std::ldexp(a.y(), k)), std::ldexp(a.weight(), 2 * k));
}

TEST(PowerPredicates, EpsilonIsTheStaticFilterErrorOfTheDeterminant) {
  using F = CGAL::internal::Static_filter_error;
  const F x(1, F::ulp() / 2), y(1, F::ulp() / 2);  // translated coordinates
  const F w(1, F::ulp() / 2, 2);                     // weight differences (degree 2)
  const F z = (x * x + y * y) + w;
  const F det = CGAL::determinant(x, y, z, x, y, z, x, y, z);
  double err = det.error();
  err += err * 3 * F::ulp();  // the three products of the bound itself
  EXPECT_LE(err, pdm::detail::power_circle_2_epsilon);
  EXPECT_GT(err, 0.9999 * pdm::detail::power_circle_2_epsilon);  // and not much more
}

TEST(PowerPredicates, AgreeWithExactArithmeticOnRandomAndNearDegenerateInput) {
  const pdm::PowerSideOfOrientedPowerCircle2 filtered;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int naive_wrong = 0, zeros = 0, checked = 0;
  for (int k : {-200, -90, -20, 0, 20, 90, 200}) {
    for (int trial = 0; trial < 4000; ++trial) {
      std::array<WP, 4> v;
      for (auto& a : v) a = WP(Point(u(rng), u(rng)), 0.01 * u(rng));
      if (trial % 4 == 1) {
        // t on the power circle of p, q, r, up to the rounding of its weight:
        // the determinant is linear in t's weight with coefficient the
        // orientation of p, q, r.
        const double o = CGAL::determinant(v[1].x() - v[0].x(), v[1].y() - v[0].y(), v[2].x() - v[0].x(),
                                           v[2].y() - v[0].y());
        const double det = naive_determinant(v[0], v[1], v[2], WP(v[3].point(), 0));
        v[3] = WP(v[3].point(), -det / o);
      } else if (trial % 4 == 2) {
        // Four points on a circle of the integer grid (3-4-5 triangles) with
        // equal weights: exactly degenerate; then one coordinate moved by an ulp.
        const double c = std::floor(1000 * u(rng));
        v = {WP(Point(c + 5, c), 1), WP(Point(c, c + 5), 1), WP(Point(c - 3, c - 4), 1), WP(Point(c + 4, c - 3), 1)};
        if (trial % 8 == 6) v[3] = WP(Point(std::nextafter(v[3].x(), 1e9), v[3].y()), 1);
      } else if (trial % 4 == 3) {
        // Far from the origin: large cancellations in the translation.
        for (auto& a : v) a = WP(Point(1e6 + 1e-3 * u(rng), 1e6 + 1e-3 * u(rng)), 1e-8 * u(rng));
      }
      for (auto& a : v) a = scaled(a, k);
      const auto expected = exact_side(v[0], v[1], v[2], v[3]);
      EXPECT_EQ(filtered(v[0], v[1], v[2], v[3]), expected) << "scale 2^" << k << ", trial " << trial;
      naive_wrong += naive_side(v[0], v[1], v[2], v[3]) != expected;
      zeros += expected == CGAL::ON_ORIENTED_BOUNDARY;
      ++checked;
    }
  }
  // The input has teeth: plain double arithmetic gets some signs wrong, and
  // some quadruples are exactly degenerate.
  EXPECT_GT(naive_wrong, 100);
  EXPECT_GT(zeros, 100);
  EXPECT_EQ(checked, 7 * 4000);
}

TEST(PowerPredicates, LargeWeightsAndCoincidentCoordinates) {
  const pdm::PowerSideOfOrientedPowerCircle2 filtered;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20000; ++trial) {
    std::array<WP, 4> v;
    for (auto& a : v) a = WP(Point(u(rng), u(rng)), 1e6 * u(rng));
    if (trial % 3 == 0)
      for (auto& a : v) a = WP(Point(a.x(), v[0].y()), a.weight());  // collinear on a horizontal line
    if (trial % 5 == 0) v[3] = WP(v[0].point(), v[0].weight());  // t = p
    EXPECT_EQ(filtered(v[0], v[1], v[2], v[3]), exact_side(v[0], v[1], v[2], v[3])) << "trial " << trial;
  }
}

/// The faces of CGAL's regular triangulation of `sites` with traits K, in
/// CGAL's storage order, as insertion indices.
template <class K>
std::vector<std::array<int, 3>> regular_faces(const std::vector<std::array<double, 3>>& sites) {
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K, CGAL::Regular_triangulation_vertex_base_2<K>>;
  using Fb = CGAL::Regular_triangulation_face_base_2<K>;
  using RT = CGAL::Regular_triangulation_2<K, CGAL::Triangulation_data_structure_2<Vb, Fb>>;
  RT rt;
  typename RT::Face_handle hint;
  for (int k = 0; k < int(sites.size()); ++k) {
    const auto v = rt.insert(typename RT::Weighted_point(typename K::Point_2(sites[k][0], sites[k][1]), sites[k][2]), hint);
    if (v == typename RT::Vertex_handle()) continue;
    v->info() = k;
    hint = v->face();
  }
  std::vector<std::array<int, 3>> faces;
  for (auto f : rt.finite_face_handles())
    faces.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  return faces;
}

TEST(PowerPredicates, TriangulationWithTheFilteredTraitsIsEpicksFaceForFace) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::array<double, 3>> random, grid;
  for (int k = 0; k < 20000; ++k) random.push_back({u(rng), u(rng), k % 3 == 0 ? 0.0 : 1e-5 * u(rng)});
  std::sort(random.begin(), random.end());
  for (int i = 0; i < 60; ++i)  // cocircular quadruples everywhere; some sites hidden
    for (int j = 0; j < 60; ++j) grid.push_back({double(i), double(j), (i * 7 + j * 3) % 5 == 0 ? 0.3 : 0.0});
  for (const auto& sites : {random, grid}) {
    const auto epick = regular_faces<CGAL::Epick>(sites);
    EXPECT_GT(epick.size(), sites.size());
    EXPECT_EQ(regular_faces<pdm::EpickFilteredPower2>(sites), epick);
  }
}

}  // namespace
