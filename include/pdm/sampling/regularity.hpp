#ifndef PDM_SAMPLING_REGULARITY_HPP
#define PDM_SAMPLING_REGULARITY_HPP
// Regularity detection (3.4.6): the score of site i is the mean absolute
// deviation of the local transport costs T_i = ∫_{V_i} ρ|x - q_i|² over its
// neighbours,
//   r_i = 1/|N_i| Σ_{j ∈ N_i} |T_i - T_j|,
// and the region around i is *aliased* when r_i < τ. The thesis states
// τ = 0.25 m². Read literally that flags every point of every configuration:
// a capacity-constrained cell of a uniform density has T_i = G_i m² with a
// normalised second moment G_i ≈ 0.160 (hexagon) to 0.19, so |T_i - T_j|
// stays far below 0.25 m². Measured on 1024 capacity-constrained Lloyd
// points in the unit torus (tests/sampling), r_i/m² has quantiles
// 1.7e-4 (min), 3.3e-4 (1%), 1.5e-3 (median), 6.6e-3 (max), while a lattice
// scores ~1e-15. We read the threshold in units of 10⁻³ m²: the default is
// τ = 0.25e-3 m² (BlueNoiseOptions::regularity_threshold, in units of m²).
#include <span>
#include <vector>

#include "pdm/core/concepts.hpp"

namespace pdm {

/// r_i for every site (0 for sites without neighbours). `transport[i]` = T_i.
template <Complex C>
std::vector<typename C::Scalar> regularity_scores(const C& c, std::span<const typename C::Scalar> transport) {
  using Scalar = typename C::Scalar;
  const Index n = c.size();
  if (Index(transport.size()) != n)
    throw invalid_input("regularity_scores: " + std::to_string(transport.size()) + " transport costs for " +
                        std::to_string(n) + " sites");
  std::vector<Scalar> sum(n, 0);
  std::vector<Index> count(n, 0);
  for (const auto& f : c.facets()) {
    if (!(f.area > 0) || f.i == f.j) continue;
    const Scalar d = std::abs(transport[f.i] - transport[f.j]);
    sum[f.i] += d, sum[f.j] += d;
    ++count[f.i], ++count[f.j];
  }
  for (Index i = 0; i < n; ++i) sum[i] = count[i] ? sum[i] / Scalar(count[i]) : Scalar(0);
  return sum;
}

/// Sites with r_i < tau (hidden sites excluded).
template <Complex C>
std::vector<Index> aliased_sites(const C& c, std::span<const typename C::Scalar> scores, typename C::Scalar tau) {
  std::vector<Index> out;
  for (Index i = 0; i < c.size(); ++i)
    if (!c.is_hidden(i) && scores[i] < tau) out.push_back(i);
  return out;
}

}  // namespace pdm

#endif  // PDM_SAMPLING_REGULARITY_HPP
