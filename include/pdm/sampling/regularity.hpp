#ifndef PDM_SAMPLING_REGULARITY_HPP
#define PDM_SAMPLING_REGULARITY_HPP
// Regularity detection (3.4.6): the score of site i is the mean absolute
// deviation of the local transport costs T_i = ∫_{V_i} ρ|x - q_i|² over its
// neighbours,
//   r_i = 1/|N_i| Σ_{j ∈ N_i} |T_i - T_j|,
// and the region around i is *aliased* when r_i < τ.
//
// The threshold's units. The thesis states τ = 0.25 m². Its authors' code
// (periodic unit square, ρ = 1, so m = 1/n) divides the score by m before
// comparing, r_i / m < 0.25 m², i.e. r_i < 0.25 m³: in the natural unit of a
// transport cost, m h² (= m² there, h the spacing), the test reads
//   r_i / (m h²) < 0.25 / n.
// A capacity-constrained cell has T_i ≈ 0.16 m h² (hexagon) to 0.19 m h², so
// at n = 1024 a point is aliased when its neighbours' costs differ from its
// own by less than 0.15% of a cell's on average; a hexagonal lattice scores
// ~1e-15, capacity-constrained Lloyd points 1.7e-4 (min) to 6.6e-3 (max) at
// n = 1024 (tests/sampling). Read as r_i < 0.25 m², the literal text would
// flag every point of every configuration. For any density and domain,
// regularity_thresholds() takes h² = s_i² with s_i = (m / ρ(q_i))^{1/D} the
// local spacing: τ_i = c m s_i² / n with c = 0.25 (scale-free: multiplying ρ
// or the domain's size changes r_i and τ_i alike), which is the authors'
// test exactly for ρ = 1 on the unit square.
#include <cmath>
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

/// Valence of every site: its neighbours across facets longer than 1e-9 of
/// the mean facet (a lattice's zero-length facets of cocircular sites, as in a
/// square grid, do not count). For an unweighted diagram these are the
/// Delaunay valences the blue-noise literature colours cells by (Fig. 3.3).
template <Complex C>
std::vector<Index> valences(const C& c) {
  using Scalar = typename C::Scalar;
  Scalar total = 0;
  Index facets = 0;
  for (const auto& f : c.facets())
    if (f.area > 0 && f.i != f.j) total += f.area, ++facets;
  const Scalar floor = facets ? Scalar(1e-9) * total / Scalar(facets) : Scalar(0);
  std::vector<Index> valence(c.size(), 0);
  for (const auto& f : c.facets())
    if (f.area > floor && f.i != f.j) ++valence[f.i], ++valence[f.j];
  return valence;
}

/// Cells that meet the domain's boundary: their facets do not close up,
/// Σ_j A_ij (q_j + shift_ij - q_i) / l_ij ≠ 0 (divergence theorem; for a cell
/// inside the domain the sum vanishes). Their valences count only the
/// neighbours inside, so valence statistics of clipped diagrams leave them out.
template <Complex C>
std::vector<char> meets_boundary(const C& c) {
  using Scalar = typename C::Scalar;
  constexpr int D = C::dimension;
  std::vector<Vec<D, Scalar>> closure(std::size_t(c.size()), Vec<D, Scalar>::Zero());
  std::vector<Scalar> perimeter(std::size_t(c.size()), Scalar(0));
  for (const auto& f : c.facets()) {
    if (!(f.area > 0) || f.i == f.j || !(f.length > 0)) continue;
    const Vec<D, Scalar> n = (c.site(f.j) + f.shift - c.site(f.i)) / f.length;
    closure[std::size_t(f.i)] += f.area * n;
    closure[std::size_t(f.j)] -= f.area * n;
    perimeter[std::size_t(f.i)] += f.area;
    perimeter[std::size_t(f.j)] += f.area;
  }
  std::vector<char> boundary(std::size_t(c.size()), 0);
  for (std::size_t i = 0; i < boundary.size(); ++i)
    boundary[i] = !(closure[i].norm() <= Scalar(1e-9) * perimeter[i]);
  return boundary;
}

/// τ_i = c m s_i² / n with s_i = (m / ρ(q_i))^{1/D} (see the header comment;
/// c = 0.25 in the thesis); a site where ρ vanishes takes the mean spacing.
template <class C, class Rho>
std::vector<typename C::Scalar> regularity_thresholds(const C& c, const Rho& density, double m, double factor) {
  using Scalar = typename C::Scalar;
  constexpr int D = C::dimension;
  const Index n = c.size();
  const double h_mean = std::pow(c.domain_volume() / double(n), 1.0 / D);
  std::vector<Scalar> tau(n);
  for (Index i = 0; i < n; ++i) {
    const double rho = double(density.value(c.site(i)));
    const double s = rho > 0 ? std::pow(m / rho, 1.0 / D) : h_mean;
    tau[i] = Scalar(factor * m * s * s / double(n));
  }
  return tau;
}

/// Sites with r_i < tau_i (hidden sites excluded).
template <Complex C>
std::vector<Index> aliased_sites(const C& c, std::span<const typename C::Scalar> scores,
                                 std::span<const typename C::Scalar> tau) {
  std::vector<Index> out;
  for (Index i = 0; i < c.size(); ++i)
    if (!c.is_hidden(i) && scores[i] < tau[i]) out.push_back(i);
  return out;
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
