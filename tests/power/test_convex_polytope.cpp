// ConvexPolytope<2/3>: volumes against analytic values, and power diagrams
// clipped to it against independent constructions (Boost.Geometry booleans in
// 2D, CGAL half-space intersection in 3D).
#include <gtest/gtest.h>

#include <CGAL/Convex_hull_3/dual/halfspace_intersection_3.h>
#include <CGAL/Convex_hull_3/dual/halfspace_intersection_interior_point_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <cmath>
#include <numbers>
#include <random>

#include "pdm/domain/convex_polytope.hpp"
#include "pdm/power/power_diagram.hpp"
#include "power/brute_force_2d.hpp"
#include "power/diagram_identities.hpp"

namespace {

using pdm::ConvexPolytope;
using pdm::HalfSpace;
using V2 = pdm::Vec<2>;
using V3 = pdm::Vec<3>;

// Unit right triangle x, y >= 0, x + y <= 1; the last normal is deliberately
// not unit length (the constructor normalises).
ConvexPolytope<2> triangle() {
  return ConvexPolytope<2>({{V2(-1, 0), 0}, {V2(0, -1), 0}, {V2(3, 3), 3}});
}
// Regular hexagon of circumradius r centred at c: its vertices and half-planes.
std::vector<V2> hexagon_vertices(double r, const V2& c) {
  std::vector<V2> v;
  for (int k = 0; k < 6; ++k) v.push_back(c + r * V2(std::cos(k * std::numbers::pi / 3), std::sin(k * std::numbers::pi / 3)));
  return v;
}
ConvexPolytope<2> hexagon(double r, const V2& c) {
  std::vector<HalfSpace<2>> h;
  const double apothem = r * std::sqrt(3.0) / 2;
  for (int k = 0; k < 6; ++k) {
    const double a = k * std::numbers::pi / 3 + std::numbers::pi / 6;
    const V2 n(std::cos(a), std::sin(a));
    h.push_back({n, n.dot(c) + apothem});
  }
  return ConvexPolytope<2>(h);
}
ConvexPolytope<3> tetrahedron() {
  return ConvexPolytope<3>({{V3(-1, 0, 0), 0}, {V3(0, -2, 0), 0}, {V3(0, 0, -1), 0}, {V3(1, 1, 1), 1}});
}
ConvexPolytope<3> cube(const V3& lo, const V3& hi) {
  std::vector<HalfSpace<3>> h;
  for (int k = 0; k < 3; ++k) {
    V3 n = V3::Zero();
    n[k] = -1;
    h.push_back({n, -lo[k]});
    n[k] = 1;
    h.push_back({n, hi[k]});
  }
  return ConvexPolytope<3>(h);
}

TEST(ConvexPolytope, VolumesMatchAnalyticValues) {
  EXPECT_NEAR(triangle().volume(), 0.5, 1e-15);
  const double r = 1.7;
  const auto hex = hexagon(r, V2(0.3, -2));
  EXPECT_NEAR(hex.volume(), 1.5 * std::sqrt(3.0) * r * r, 1e-13);
  EXPECT_NEAR(hex.lower()[0], 0.3 - r, 1e-14);
  EXPECT_NEAR(hex.upper()[1], -2 + r * std::sqrt(3.0) / 2, 1e-14);
  EXPECT_EQ(hex.vertices().size(), 6u);
  EXPECT_NEAR(tetrahedron().volume(), 1.0 / 6, 1e-15);
  const auto c = cube(V3(-1, 0, 2), V3(2, 0.5, 5));
  EXPECT_NEAR(c.volume(), 3 * 0.5 * 3, 1e-13);
  EXPECT_EQ(c.vertices().size(), 8u);
  EXPECT_EQ(c.lower(), V3(-1, 0, 2));
  EXPECT_EQ(c.upper(), V3(2, 0.5, 5));
  // A redundant half-space changes nothing.
  ConvexPolytope<2> t2({{V2(-1, 0), 0}, {V2(0, -1), 0}, {V2(1, 1), 1}, {V2(1, 0), 5}});
  EXPECT_NEAR(t2.volume(), 0.5, 1e-15);
}

TEST(ConvexPolytope, ContainsIsClosed) {
  const auto t = triangle();
  EXPECT_TRUE(t.contains(V2(0.2, 0.2)));
  EXPECT_TRUE(t.contains(V2(0.5, 0.5)));
  EXPECT_TRUE(t.contains(V2(0, 0)));
  EXPECT_FALSE(t.contains(V2(0.6, 0.5)));
  EXPECT_FALSE(t.contains(V2(-1e-9, 0.5)));
  const auto tet = tetrahedron();
  EXPECT_TRUE(tet.contains(V3(0.1, 0.1, 0.1)));
  EXPECT_FALSE(tet.contains(V3(0.5, 0.5, 0.1)));
}

TEST(ConvexPolytope, RejectsBadHalfSpaces) {
  EXPECT_THROW(ConvexPolytope<2>({{V2(-1, 0), 0}, {V2(0, -1), 0}}), pdm::invalid_input);
  EXPECT_THROW(ConvexPolytope<2>({{V2(-1, 0), 0}, {V2(0, 0), 1}, {V2(1, 1), 1}}), pdm::invalid_input);
  EXPECT_THROW(ConvexPolytope<2>({{V2(-1, 0), 0}, {V2(NAN, 0), 1}, {V2(1, 1), 1}}), pdm::invalid_input);
  // Empty: x <= -1 and x >= 0.
  EXPECT_THROW(ConvexPolytope<2>({{V2(1, 0), -1}, {V2(-1, 0), 0}, {V2(0, 1), 1}, {V2(0, -1), 0}}), pdm::invalid_input);
  // Unbounded strip 0 <= y <= 1, x >= 0 cut by x + y >= 0.5: three vertices,
  // but no bounded region.
  EXPECT_THROW(ConvexPolytope<2>({{V2(0, -1), 0}, {V2(0, 1), 1}, {V2(-1, 0), 0}, {V2(-1, -1), -0.5}}),
               pdm::invalid_input);
  // Unbounded in 3D: the positive octant cut by x + y + z >= 1.
  EXPECT_THROW(ConvexPolytope<3>({{V3(-1, 0, 0), 0}, {V3(0, -1, 0), 0}, {V3(0, 0, -1), 0}, {V3(-1, -1, -1), -1}}),
               pdm::invalid_input);
}

template <int D>
pdm::PointList<D> random_sites_in(const ConvexPolytope<D>& dom, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  pdm::PointList<D> q;
  while (int(q.size()) < n) {
    pdm::Vec<D> x;
    for (int k = 0; k < D; ++k) x[k] = dom.lower()[k] + u(rng) * (dom.upper()[k] - dom.lower()[k]);
    bool inside = true;
    for (const auto& h : dom.halfspaces()) inside = inside && h.signed_distance(x) < 0;
    if (inside) q.push_back(x);
  }
  return q;
}

void compare_with_brute_force_2d(const pdm::PowerDiagram<2>& pd, const pdm_test::BMulti& domain, double scale) {
  const pdm::PointList<2> q(pd.sites().begin(), pd.sites().end());
  const std::vector<double> w(pd.weights().begin(), pd.weights().end());
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    const auto ref = pdm_test::brute_force_cell(domain, q, w, std::size_t(i));
    EXPECT_NEAR(pd.volume(i), ref.area, 1e-12 * scale * scale) << "site " << i;
    EXPECT_EQ(pd.is_hidden(i), ref.area == 0) << "site " << i;
    if (ref.area > 1e-9 * scale * scale) {
      EXPECT_LE((pd.centroid(i) - ref.centroid).norm(), 1e-10 * scale) << "site " << i;
      EXPECT_NEAR(pd.second_moment(i), ref.second_moment, 1e-11 * std::pow(scale, 4)) << "site " << i;
    }
  }
}

TEST(ConvexPolytope, DiagramInTriangleMatchesBruteForce) {
  std::mt19937 rng(11);
  const auto dom = triangle();
  for (int trial = 0; trial < 3; ++trial) {
    auto q = random_sites_in(dom, 25, rng);
    std::vector<double> w(q.size(), 0.0);
    std::uniform_real_distribution<double> uw(0, 0.01);
    if (trial > 0)
      for (auto& x : w) x = uw(rng) * trial;
    pdm::PowerDiagram<2> pd(dom, q, w);
    pdm_test::expect_identities<2>(pd, 0.5, V2(1.0 / 6, 1.0 / 6), 1.0);
    compare_with_brute_force_2d(pd, pdm_test::make_domain({{V2(0, 0), V2(1, 0), V2(0, 1)}}), 1.0);
  }
}

TEST(ConvexPolytope, DiagramInHexagonMatchesBruteForce) {
  std::mt19937 rng(12);
  const double r = 2;
  const V2 c(1, 0.5);
  const auto dom = hexagon(r, c);
  auto q = random_sites_in(dom, 40, rng);
  std::vector<double> w(q.size());
  std::uniform_real_distribution<double> uw(-0.2, 0.2);
  for (auto& x : w) x = uw(rng);
  pdm::PowerDiagram<2> pd(dom, q, w);
  const double area = 1.5 * std::sqrt(3.0) * r * r;
  pdm_test::expect_identities<2>(pd, area, area * c, 2 * r);
  compare_with_brute_force_2d(pd, pdm_test::make_domain({hexagon_vertices(r, c)}), 2 * r);
}

TEST(ConvexPolytope, FacetsMatchWeightDerivatives2D) {
  std::mt19937 rng(13);
  const auto dom = hexagon(1, V2(0, 0));
  auto q = random_sites_in(dom, 12, rng);
  std::vector<double> w(q.size());
  std::uniform_real_distribution<double> uw(-0.05, 0.05);
  for (auto& x : w) x = uw(rng);
  pdm_test::expect_facets_match_weight_derivatives<2>(pdm::PowerDiagram<2>(dom, q, w), 1e-6);
}

// ---- 3D: CGAL's half-space intersection of the domain and all bisectors.
using K = CGAL::Epick;
struct RefCell3 {
  double volume = 0;
  V3 centroid = V3::Zero();
};
RefCell3 brute_force_cell_3d(const std::vector<HalfSpace<3>>& domain, const pdm::PointList<3>& q,
                             const std::vector<double>& w, std::size_t i) {
  std::vector<K::Plane_3> planes;  // negative side = kept half-space
  for (const auto& h : domain) planes.emplace_back(h.normal[0], h.normal[1], h.normal[2], -h.offset);
  for (std::size_t j = 0; j < q.size(); ++j) {
    if (j == i) continue;
    // 2 x·(q_j - q_i) - (|q_j|² - |q_i|² - w_j + w_i) <= 0
    const V3 d = 2 * (q[j] - q[i]);
    planes.emplace_back(d[0], d[1], d[2], -(q[j].squaredNorm() - q[i].squaredNorm() - w[j] + w[i]));
  }
  RefCell3 ref;
  const auto inside = CGAL::halfspace_intersection_interior_point_3(planes.begin(), planes.end());
  if (!inside) return ref;
  CGAL::Surface_mesh<K::Point_3> mesh;
  CGAL::halfspace_intersection_3(planes.begin(), planes.end(), mesh, inside);
  const K::Point_3 o = *inside;
  V3 moment = V3::Zero();
  for (auto f : mesh.faces()) {  // fan of tetrahedra (o, v0, v_k, v_k+1)
    std::vector<V3> v;
    for (auto h : CGAL::halfedges_around_face(mesh.halfedge(f), mesh)) {
      const auto& p = mesh.point(mesh.target(h));
      v.emplace_back(p.x() - o.x(), p.y() - o.y(), p.z() - o.z());
    }
    for (std::size_t k = 1; k + 1 < v.size(); ++k) {
      const double vol = v[0].dot(v[k].cross(v[k + 1])) / 6;
      ref.volume += vol;
      moment += vol * (v[0] + v[k] + v[k + 1]) / 4;
    }
  }
  if (ref.volume < 0) ref.volume = -ref.volume, moment = -moment;  // inward-oriented faces
  if (ref.volume > 0) ref.centroid = V3(o.x(), o.y(), o.z()) + moment / ref.volume;
  return ref;
}

void compare_with_brute_force_3d(const pdm::PowerDiagram<3>& pd, const ConvexPolytope<3>& dom, double scale) {
  const pdm::PointList<3> q(pd.sites().begin(), pd.sites().end());
  const std::vector<double> w(pd.weights().begin(), pd.weights().end());
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    const auto ref = brute_force_cell_3d(dom.halfspaces(), q, w, std::size_t(i));
    EXPECT_NEAR(pd.volume(i), ref.volume, 1e-12 * std::pow(scale, 3)) << "site " << i;
    if (ref.volume > 1e-9 * std::pow(scale, 3)) {
      EXPECT_FALSE(pd.is_hidden(i));
      EXPECT_LE((pd.centroid(i) - ref.centroid).norm(), 1e-10 * scale) << "site " << i;
    }
  }
}

TEST(ConvexPolytope, DiagramInTetrahedronMatchesBruteForce) {
  std::mt19937 rng(21);
  const auto dom = tetrahedron();
  for (int trial = 0; trial < 2; ++trial) {
    auto q = random_sites_in(dom, 20, rng);
    std::vector<double> w(q.size(), 0.0);
    std::uniform_real_distribution<double> uw(0, 0.01);
    if (trial == 1)
      for (auto& x : w) x = uw(rng);
    pdm::PowerDiagram<3> pd(dom, q, w);
    pdm_test::expect_identities<3>(pd, 1.0 / 6, V3::Constant(1.0 / 24), 1.0);
    compare_with_brute_force_3d(pd, dom, 1.0);
  }
}

TEST(ConvexPolytope, DiagramInCubeAsHalfSpacesMatchesBruteForceAndBox) {
  std::mt19937 rng(22);
  const V3 lo(-1, 0, 0.5), hi(1, 1.5, 2);
  const auto dom = cube(lo, hi);
  auto q = random_sites_in(dom, 30, rng);
  std::vector<double> w(q.size());
  std::uniform_real_distribution<double> uw(-0.02, 0.02);
  for (auto& x : w) x = uw(rng);
  pdm::PowerDiagram<3> pd(dom, q, w);
  const double vol = (hi - lo).prod();
  pdm_test::expect_identities<3>(pd, vol, vol * (lo + hi) / 2, 2.0);
  compare_with_brute_force_3d(pd, dom, 2.0);
}

TEST(ConvexPolytope, FacetsMatchWeightDerivatives3D) {
  std::mt19937 rng(23);
  const auto dom = tetrahedron();
  auto q = random_sites_in(dom, 10, rng);
  std::vector<double> w(q.size(), 0.0);
  pdm_test::expect_facets_match_weight_derivatives<3>(pdm::PowerDiagram<3>(dom, q, w), 1e-7);
}

TEST(ConvexPolytope, SitesOutsideOrOnTheBoundaryAreRejected) {
  const auto dom = triangle();
  pdm::PointList<2> outside = {{0.2, 0.2}, {0.6, 0.6}};
  EXPECT_THROW(pdm::PowerDiagram<2>(dom, outside), pdm::invalid_input);
  pdm::PointList<2> on = {{0.2, 0.2}, {0.5, 0.5}};
  EXPECT_THROW(pdm::PowerDiagram<2>(dom, on), pdm::invalid_input);
}

}  // namespace
