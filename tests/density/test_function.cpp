// FunctionDensity: Grundmann-Möller exactness on simplices, exact integration
// of polynomial densities (checked against closed-form polygon integrals and
// the complex's own moments), documented accuracy for a smooth density, torus.
#include <gtest/gtest.h>

#include <cmath>

#include "pdm/density/function.hpp"
#include "pdm/density/quadrature.hpp"
#include "pdm/density/uniform.hpp"
#include "pdm/power/power_diagram.hpp"
#include "support/solvers_fixtures.hpp"

using pdm::Index;
using P2 = pdm::Vec<2>;

namespace {

double factorial(int k) {
  double f = 1;
  for (int j = 2; j <= k; ++j) f *= j;
  return f;
}

// ∫ over the unit triangle {s, t >= 0, s + t <= 1} of s^k t^l = k! l! / (k + l + 2)!.
double triangle_monomial(int k, int l) { return factorial(k) * factorial(l) / factorial(k + l + 2); }

// Exact ∫ x^p y^q over the triangle (o, a, b) (signed), by expanding
// x = o + s (a - o) + t (b - o).
double triangle_integral(const P2& o, const P2& a, const P2& b, int p, int q) {
  const P2 u = a - o, v = b - o;
  const double jac = u[0] * v[1] - u[1] * v[0];
  double sum = 0;
  // x = o_x + s u_x + t v_x; expand the three-term powers.
  for (int i0 = 0; i0 <= p; ++i0)
    for (int i1 = 0; i1 <= p - i0; ++i1) {
      const int i2 = p - i0 - i1;
      const double cx = factorial(p) / (factorial(i0) * factorial(i1) * factorial(i2)) * std::pow(o[0], i0) *
                        std::pow(u[0], i1) * std::pow(v[0], i2);
      for (int j0 = 0; j0 <= q; ++j0)
        for (int j1 = 0; j1 <= q - j0; ++j1) {
          const int j2 = q - j0 - j1;
          const double cy = factorial(q) / (factorial(j0) * factorial(j1) * factorial(j2)) * std::pow(o[1], j0) *
                            std::pow(u[1], j1) * std::pow(v[1], j2);
          sum += cx * cy * triangle_monomial(i1 + j1, i2 + j2);
        }
    }
  return jac * sum;
}

// ∫ over a convex polygon of a polynomial given as coefficients c[p][q] of x^p y^q.
double polygon_integral(const std::vector<P2>& poly, const std::vector<std::vector<double>>& c) {
  double s = 0;
  for (std::size_t k = 1; k + 1 < poly.size(); ++k)
    for (std::size_t p = 0; p < c.size(); ++p)
      for (std::size_t q = 0; q < c[p].size(); ++q)
        if (c[p][q] != 0) s += c[p][q] * triangle_integral(poly[0], poly[k], poly[k + 1], int(p), int(q));
  return s;
}

// Polynomial product helpers on coefficient grids.
using Poly = std::vector<std::vector<double>>;
Poly mul(const Poly& a, const Poly& b) {
  Poly r(a.size() + b.size(), std::vector<double>(a[0].size() + b[0].size(), 0.0));
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < a[i].size(); ++j)
      for (std::size_t k = 0; k < b.size(); ++k)
        for (std::size_t l = 0; l < b[k].size(); ++l) r[i + k][j + l] += a[i][j] * b[k][l];
  return r;
}

}  // namespace

TEST(Quadrature, GrundmannMollerIsExactForMonomials) {
  for (int m = 1; m <= 4; ++m)
    for (int degree : {1, 3, 5, 7, 9}) {
      const auto rule = pdm::grundmann_moller_rule(m, degree);
      EXPECT_EQ(rule.degree, degree);
      double wsum = 0;
      for (double w : rule.weights) wsum += w;
      EXPECT_NEAR(wsum, 1, 1e-13);
      // Monomials λ_1^a1 ... λ_m^am of total degree <= d: mean over the simplex = m! Π a_k! / (m + Σa)!.
      std::vector<int> a(m, 0);
      for (;;) {
        int total = 0;
        for (int x : a) total += x;
        if (total <= degree) {
          double q = 0;
          for (std::size_t k = 0; k < rule.size(); ++k) {
            double f = 1;
            for (int j = 0; j < m; ++j) f *= std::pow(rule.barycentric[k * (m + 1) + j + 1], a[j]);
            q += rule.weights[k] * f;
          }
          double exact = factorial(m) / factorial(m + total);
          for (int x : a) exact *= factorial(x);
          EXPECT_NEAR(q, exact, 1e-13 * (1 + exact)) << "m " << m << " degree " << degree << " total " << total;
        }
        int j = 0;
        while (j < m && ++a[j] > degree) a[j++] = 0;
        if (j == m) break;
      }
    }
  EXPECT_THROW(pdm::grundmann_moller_rule(0, 3), pdm::invalid_input);
}

TEST(FunctionDensity, QuadraticDensityIsIntegratedExactly2D) {
  // ρ = 1 + x + 2 x y + 3 y²  (degree 2); default rule degree 5.
  const Poly rho = {{1, 0, 3}, {1, 2, 0}, {0, 0, 0}};
  auto f = [](const P2& x) { return 1 + x[0] + 2 * x[0] * x[1] + 3 * x[1] * x[1]; };
  const auto density = pdm::function_density<2>(f);
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(40, 1), pdm_test::random_weights(40, 0.002, 2));
  const auto m = pdm::measure(pd, density, pdm::MeasureParts::all);
  double total = 0;
  for (Index i = 0; i < pd.size(); ++i) {
    if (pd.is_hidden(i)) continue;
    const auto [poly, labels] = pd.cell_polygon(i);
    const P2 q = pd.site(i);
    const double mass = polygon_integral(poly, rho);
    const double mx = polygon_integral(poly, mul(rho, {{0}, {1}})), my = polygon_integral(poly, mul(rho, {{0, 1}}));
    // |x - q|² = x² - 2 q_x x + q_x² + y² - 2 q_y y + q_y²
    const Poly r2 = {{q.squaredNorm(), -2 * q[1], 1}, {-2 * q[0], 0, 0}, {1, 0, 0}};
    const double second = polygon_integral(poly, mul(rho, r2));
    EXPECT_NEAR(m.mass[i], mass, 1e-13 * mass) << "cell " << i;
    EXPECT_LT((m.centroid[i] - P2(mx, my) / mass).norm(), 1e-13) << "cell " << i;
    EXPECT_NEAR(m.second_moment[i], second, 1e-13 * second) << "cell " << i;
    total += mass;
  }
  EXPECT_NEAR(m.total_mass(), 1 + 0.5 + 0.5 + 1, 1e-14);  // ∫_[0,1]² ρ
  // Facets of degree-2 density, exact by the 1D rule (polynomial of degree <= 5 on segments).
  for (std::size_t k = 0; k < pd.facets().size(); ++k) {
    const auto& fc = pd.facets()[k];
    const auto [poly, labels] = pd.cell_polygon(fc.i);
    for (std::size_t e = 0; e < poly.size(); ++e) {
      if (labels[e] != fc.j) continue;
      const P2 a = poly[e], b = poly[(e + 1) % poly.size()];
      // Gauss-Legendre 3 points: exact to degree 5 along the segment.
      const double g[3] = {-std::sqrt(0.6), 0, std::sqrt(0.6)}, gw[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
      double mass = 0;
      for (int s = 0; s < 3; ++s) mass += gw[s] / 2 * f(P2(0.5 * (a + b) + 0.5 * g[s] * (b - a)));
      mass *= (b - a).norm();
      EXPECT_NEAR(m.facet_mass[k], mass, 1e-14) << "facet " << k;
    }
  }
}

TEST(FunctionDensity, LinearDensityIn3DMatchesTheComplexMoments) {
  // ∫_{V_i} (a + c·x) = V_i (a + c·b_i): exact for any degree >= 1.
  const pdm::Vec<3> c(0.3, -0.2, 0.5);
  const auto density = pdm::function_density<3>([&](const pdm::Vec<3>& x) { return 1.0 + c.dot(x); }, 3);
  pdm::PowerDiagram<3> pd(pdm::Box<3>(), pdm_test::random_sites<3>(60, 3));
  const auto m = pdm::measure(pd, density);
  for (Index i = 0; i < pd.size(); ++i)
    EXPECT_NEAR(m.mass[i], pd.volume(i) * (1 + c.dot(pd.centroid(i))), 1e-15) << "cell " << i;
  // ρ = 1: every measure is the complex's (second moments and facet
  // covariances are quadratic in x: exact from degree 2 on).
  const auto one = pdm::function_density<3>([](const pdm::Vec<3>&) { return 1.0; }, 3);
  const auto m1 = pdm::measure(pd, one, pdm::MeasureParts::all);
  const auto u = pdm::measure(pd, pdm::Uniform{}, pdm::MeasureParts::all);
  for (Index i = 0; i < pd.size(); ++i) {
    EXPECT_NEAR(m1.mass[i], u.mass[i], 1e-15);
    EXPECT_NEAR(m1.second_moment[i], u.second_moment[i], 1e-15);
  }
  for (std::size_t k = 0; k < u.facet_mass.size(); ++k) {
    EXPECT_NEAR(m1.facet_mass[k], u.facet_mass[k], 1e-14);
    if (u.facet_mass[k] > 1e-8) {
      EXPECT_LT((m1.facet_covariance[k] - u.facet_covariance[k]).cwiseAbs().maxCoeff(), 1e-13) << "facet " << k;
    }
  }
}

TEST(FunctionDensity, SmoothDensityAccuracyByDegree) {
  // A Gaussian bump; reference: degree 15. Relative errors must fall with the
  // degree, reaching the documented level at degree 5 with 400 cells.
  auto bump = [](const P2& x) { return 0.05 + std::exp(-20 * (x - P2(0.4, 0.6)).squaredNorm()); };
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(400, 4));
  const auto ref = pdm::measure(pd, pdm::function_density<2>(bump, 15));
  double previous = 1;
  for (int degree : {1, 3, 5, 7}) {
    const auto m = pdm::measure(pd, pdm::function_density<2>(bump, degree));
    double err = 0, cerr = 0;
    for (Index i = 0; i < pd.size(); ++i) {
      err = std::max(err, std::abs(m.mass[i] - ref.mass[i]) / ref.mass[i]);
      cerr = std::max(cerr, (m.centroid[i] - ref.centroid[i]).norm() * std::sqrt(pd.size()));
    }
    RecordProperty("max_relative_mass_error_degree_" + std::to_string(degree), std::to_string(err));
    EXPECT_LT(err, previous);
    previous = err;
    if (degree == 5) {
      EXPECT_LT(err, 1e-5);
      EXPECT_LT(cerr, 1e-4);  // centroid error relative to the mean spacing
    }
  }
}

TEST(FunctionDensity, PeriodicDomainEvaluatesTheRepresentative) {
  // ρ = 2 + cos(2πx) sin(2πy) on the unit torus: total mass 2.
  auto wave = [](const P2& x) { return 2 + std::cos(2 * M_PI * x[0]) * std::sin(2 * M_PI * x[1]); };
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(200, 5, 0, 1, 0));
  const auto m = pdm::measure(pd, pdm::function_density<2>(wave, 7));
  EXPECT_NEAR(m.total_mass(), 2, 1e-7);
}
