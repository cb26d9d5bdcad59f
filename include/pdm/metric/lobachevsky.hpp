#ifndef PDM_METRIC_LOBACHEVSKY_HPP
#define PDM_METRIC_LOBACHEVSKY_HPP
// The Lobachevsky function Л(x) = -∫_0^x log|2 sin t| dt (thesis, proof of
// Theorem 6.4.2; Milnor 1982), to machine precision.
//
// Л is odd and π-periodic, so x is reduced to [0, π/2] (Л(π - x) = -Л(x)).
// There Л(x) = ½ Cl_2(2x) and the Clausen function has the expansion
//   Cl_2(θ) = θ - θ log θ + θ Σ_{k>=1} ζ(2k) / (k (2k+1)) (θ / 2π)^{2k},
// (from log(sin t / t) = -Σ ζ(2k) t^{2k} / (k π^{2k})), convergent for
// |θ| < 2π; on θ = 2x <= π its terms fall by 4 per k, so 30 terms are
// below 1e-20. The coefficients are computed once in long double.
#include <array>
#include <cmath>
#include <numbers>

namespace pdm::metric {

namespace detail {

/// ζ(s) for even s >= 2: closed forms up to s = 8, else Σ_{n<=N} n^-s plus the Euler–Maclaurin tail
/// N^{1-s}/(s-1) - N^{-s}/2 + s N^{-s-1}/12 - s(s+1)(s+2) N^{-s-3}/720.
inline long double zeta_even(int s) {
  const long double pi2 = std::numbers::pi_v<long double> * std::numbers::pi_v<long double>;
  if (s == 2) return pi2 / 6;  // exact values where the tail formula is least accurate
  if (s == 4) return pi2 * pi2 / 90;
  if (s == 6) return pi2 * pi2 * pi2 / 945;
  if (s == 8) return pi2 * pi2 * pi2 * pi2 / 9450;
  constexpr int N = 40;
  long double sum = 0;
  for (int n = N - 1; n >= 1; --n) sum += std::pow((long double)n, -(long double)s);
  const long double x = N, ls = s;
  sum += std::pow(x, 1 - ls) / (ls - 1) + std::pow(x, -ls) / 2 + ls * std::pow(x, -ls - 1) / 12 -
         ls * (ls + 1) * (ls + 2) * std::pow(x, -ls - 3) / 720;
  return sum;
}

constexpr int clausen_terms = 30;

/// c_k = ζ(2k) / (k (2k+1) (2π)^{2k}), k = 1..clausen_terms.
inline const std::array<long double, clausen_terms>& clausen_coefficients() {
  static const std::array<long double, clausen_terms> c = [] {
    std::array<long double, clausen_terms> a{};
    const long double two_pi = 2 * std::numbers::pi_v<long double>;
    for (int k = 1; k <= clausen_terms; ++k)
      a[k - 1] = zeta_even(2 * k) / ((long double)k * (2 * k + 1) * std::pow(two_pi, (long double)(2 * k)));
    return a;
  }();
  return c;
}

/// Cl_2(θ) for θ in [0, π].
inline double clausen2_reduced(double theta) {
  if (theta == 0) return 0;
  const auto& c = clausen_coefficients();
  const long double t = theta, t2 = t * t;
  long double series = 0;
  for (int k = clausen_terms - 1; k >= 0; --k) series = (series + c[k]) * t2;  // Horner in θ²
  return double(t - t * std::log(t) + t * series);
}

}  // namespace detail

/// Л(x) = -∫_0^x log|2 sin t| dt for any finite x.
inline double lobachevsky(double x) {
  constexpr double pi = std::numbers::pi;
  double r = std::remainder(x, pi);  // r in [-π/2, π/2], Л(x) = Л(r)
  const double sign = r < 0 ? -1.0 : 1.0;
  r = std::abs(r);
  return sign * 0.5 * detail::clausen2_reduced(2 * r);
}

}  // namespace pdm::metric

#endif  // PDM_METRIC_LOBACHEVSKY_HPP
