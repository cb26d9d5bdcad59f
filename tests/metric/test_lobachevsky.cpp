// The Lobachevsky function Л(x) = -∫_0^x log|2 sin t| dt against references
// computed independently of its Clausen series:
//  - quadrature: log(2 sin t) = log 2 + log t + log(π - t) + log(sin t / (t (π - t))),
//    the first three integrated in closed form, the last (analytic on [0, π])
//    by composite 24-point Gauss–Legendre (8 panels);
//  - closed values: Л(π/4) = G/2 (Catalan's constant G = Cl_2(π/2)),
//    Л(π/6) = Gi/2 (Gieseking's constant Gi = Cl_2(π/3)), Л(π/2) = 0,
//    and Л(π/6) = (3/2) Л(π/3) from the duplication formula;
//  - the identities Л(-x) = -Л(x), Л(x + π) = Л(x), Л(2x) = 2Л(x) + 2Л(x + π/2),
//    and Л'(x) = -log|2 sin x|.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "pdm/metric/inversive.hpp"  // the Gauss–Legendre rule
#include "pdm/metric/lobachevsky.hpp"

namespace {

using pdm::metric::lobachevsky;
constexpr long double pi = std::numbers::pi_v<long double>;

long double reference(long double x) {  // 0 < x < π
  static const auto rule = pdm::metric::detail::gauss_legendre_unit(24);  // on [0, 1]
  auto smooth = [](long double t) {
    return t == 0 ? -std::log(pi) : std::log(std::sin(t) / (t * (pi - t)));  // analytic on [0, π)
  };
  constexpr int panels = 8;
  long double integral = 0;
  for (int p = 0; p < panels; ++p) {
    const long double a = x * p / panels, b = x * (p + 1) / panels;
    for (const auto& [node, w] : rule) integral += w * (b - a) * smooth(a + (b - a) * node);
  }
  const long double log_t = x * std::log(x) - x;                                              // ∫ log t
  const long double log_pi_t = pi * std::log(pi) - pi - (pi - x) * std::log(pi - x) + (pi - x);  // ∫ log(π - t)
  return -(x * std::log(2.0L) + log_t + log_pi_t + integral);
}

TEST(Lobachevsky, MatchesQuadratureToMachinePrecision) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(1e-6, std::numbers::pi - 1e-6);
  double worst = 0;
  for (int k = 0; k < 400; ++k) {
    const double x = k < 200 ? u(rng) : std::numbers::pi * (k - 199) / 202.0;
    worst = std::max(worst, double(std::abs((long double)lobachevsky(x) - reference(x))));
  }
  EXPECT_LT(worst, 1e-15);
}

TEST(Lobachevsky, KnownValues) {
  const double catalan = 0.91596559417721901505460351493238411;
  const double gieseking = 1.01494160640965362502120255427452028;
  EXPECT_NEAR(lobachevsky(std::numbers::pi / 4), catalan / 2, 4e-16);
  EXPECT_NEAR(lobachevsky(std::numbers::pi / 6), gieseking / 2, 4e-16);
  EXPECT_NEAR(lobachevsky(std::numbers::pi / 6), 1.5 * lobachevsky(std::numbers::pi / 3), 4e-16);
  EXPECT_NEAR(lobachevsky(std::numbers::pi / 2), 0.0, 1e-16);
  EXPECT_EQ(lobachevsky(0), 0.0);
  EXPECT_NEAR(lobachevsky(std::numbers::pi), 0.0, 1e-15);
  // the reference agrees with the constants too (it is independent of them)
  EXPECT_NEAR(double(reference(pi / 4)), catalan / 2, 4e-16);
  EXPECT_NEAR(double(reference(pi / 6)), gieseking / 2, 4e-16);
}

TEST(Lobachevsky, Identities) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int k = 0; k < 200; ++k) {
    const double x = u(rng);
    EXPECT_NEAR(lobachevsky(-x), -lobachevsky(x), 1e-15);
    EXPECT_NEAR(lobachevsky(x + std::numbers::pi), lobachevsky(x), 4e-15);
    EXPECT_NEAR(lobachevsky(2 * x), 2 * lobachevsky(x) + 2 * lobachevsky(x + std::numbers::pi / 2), 4e-15);
  }
}

TEST(Lobachevsky, DerivativeIsMinusLogTwoSine) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.2, std::numbers::pi - 0.2);
  for (int k = 0; k < 100; ++k) {
    // five-point stencil: truncation h^4 |Л^(5)| / 30 < 2e-10 on [0.2, π - 0.2]
    const double x = u(rng), h = 1e-3;
    const double fd = (8 * (lobachevsky(x + h) - lobachevsky(x - h)) - (lobachevsky(x + 2 * h) - lobachevsky(x - 2 * h))) / (12 * h);
    EXPECT_NEAR(fd, -std::log(2 * std::sin(x)), 1e-9) << x;
  }
}

}  // namespace
