#ifndef PDM_DENSITY_QUADRATURE_HPP
#define PDM_DENSITY_QUADRATURE_HPP
// Grundmann-Möller quadrature on the m-simplex, any m >= 1 and any odd degree
// d = 2s + 1 (A. Grundmann, H. M. Möller, SIAM J. Numer. Anal. 15, 1978):
//   ∫_T f ≈ |T| m! Σ_{i=0..s} (-1)^i 2^{-2s} (d+m-2i)^d / (i! (d+m-i)!)
//                    Σ_{|β| = s-i} f(Σ_k (2β_k + 1)/(d+m-2i) v_k),
// β ranging over (m+1)-tuples of non-negative integers. Exact for every
// polynomial of degree <= d; some weights are negative for s >= 1.
#include <cmath>
#include <vector>

#include "pdm/core/errors.hpp"

namespace pdm {

struct SimplexRule {
  int dimension = 0;                        ///< m
  int degree = 0;                           ///< d (odd)
  std::vector<double> barycentric;          ///< points: (m + 1) barycentric coordinates each
  std::vector<double> weights;              ///< sum to 1 (multiply by the simplex measure)
  std::size_t size() const { return weights.size(); }
};

/// The Grundmann-Möller rule of degree >= `degree` (rounded up to odd) on the m-simplex.
inline SimplexRule grundmann_moller_rule(int m, int degree) {
  if (m < 1) throw invalid_input("grundmann_moller_rule: dimension " + std::to_string(m) + " < 1");
  if (degree < 1 || degree > 21)
    throw invalid_input("grundmann_moller_rule: degree " + std::to_string(degree) + " outside 1..21");
  const int s = degree / 2;  // smallest s with 2s + 1 >= degree
  const int d = 2 * s + 1;
  SimplexRule rule;
  rule.dimension = m;
  rule.degree = d;
  auto factorial = [](int k) {
    double f = 1;
    for (int j = 2; j <= k; ++j) f *= j;
    return f;
  };
  std::vector<int> beta(m + 1);
  for (int i = 0; i <= s; ++i) {
    const double denominator = d + m - 2 * i;
    const double weight = (i % 2 ? -1.0 : 1.0) * std::pow(2.0, -2.0 * s) * std::pow(denominator, d) /
                          (factorial(i) * factorial(d + m - i)) * factorial(m);
    // Every composition of s - i into m + 1 non-negative parts.
    auto recurse = [&](auto&& self, int k, int left) -> void {
      if (k == m) {
        beta[m] = left;
        for (int j = 0; j <= m; ++j) rule.barycentric.push_back((2 * beta[j] + 1) / denominator);
        rule.weights.push_back(weight);
        return;
      }
      for (int b = 0; b <= left; ++b) {
        beta[k] = b;
        self(self, k + 1, left - b);
      }
    };
    recurse(recurse, 0, s - i);
  }
  return rule;
}

}  // namespace pdm

#endif  // PDM_DENSITY_QUADRATURE_HPP
