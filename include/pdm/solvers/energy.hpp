#ifndef PDM_SOLVERS_ENERGY_HPP
#define PDM_SOLVERS_ENERGY_HPP
// The energy of constrained power diagrams and its derivatives, from the
// density measures of a complex (density/measures.hpp), so that users can plug
// them into any optimiser:
//
//   F^ρ(q, w) = Σ_i ∫_{V_i} ρ |x - q_i|² - Σ_i w_i (V_i^ρ - V̄_i)     (2.19, 3.6)
//   ∇_w F^ρ   = V̄ - V^ρ                                              (2.20)
//   Hess_w    = -½ Δ^ρ                                               (2.21)
//   ∇_q F^ρ   = 2 V^ρ (q - b^ρ)                                      (2.23)
//   Hess_q    = blocks (2.25), with ρ inside the facet integrals
//
// Site vectors are stacked: entry i*D + k is component k of site i.
#include <Eigen/Sparse>
#include <span>
#include <string>
#include <vector>

#include "pdm/density/measures.hpp"
#include "pdm/operators/operators.hpp"

namespace pdm {

namespace detail {
template <Complex C>
void check_measures(const C& c, const DensityMeasures<C::dimension, typename C::Scalar>& m, MeasureParts need,
                    const char* who) {
  if (m.size() != c.size())
    throw invalid_input(std::string(who) + ": measures of " + std::to_string(m.size()) + " cells for a complex of " +
                        std::to_string(c.size()));
  if (!has(m.parts, need))
    throw invalid_input(std::string(who) + ": the density measures lack a needed part (measure with MeasureParts " +
                        std::to_string(unsigned(need)) + ")");
}
template <class Scalar>
void check_targets(std::span<const Scalar> targets, Index n, const char* who) {
  if (!targets.empty() && Index(targets.size()) != n)
    throw invalid_input(std::string(who) + ": " + std::to_string(targets.size()) + " targets for " +
                        std::to_string(n) + " cells");
}
}  // namespace detail

/// Transport cost T = Σ_i ∫_{V_i} ρ |x - q_i|² (3.2).
template <int D, class Scalar>
Scalar transport_cost(const DensityMeasures<D, Scalar>& m) {
  Scalar s = 0;
  for (Scalar x : m.second_moment) s += x;
  return s;
}

/// F^ρ (2.19/3.6). Empty targets mean V̄ = 0, i.e. E(q, w) of (2.1) with ρ.
template <Complex C>
typename C::Scalar capacity_energy(const C& c, const DensityMeasures<C::dimension, typename C::Scalar>& m,
                                   std::span<const typename C::Scalar> targets = {}) {
  using Scalar = typename C::Scalar;
  detail::check_measures(c, m, MeasureParts::moments, "capacity_energy");
  detail::check_targets(targets, c.size(), "capacity_energy");
  Scalar f = transport_cost(m);
  for (Index i = 0; i < c.size(); ++i) f -= c.weight(i) * (m.mass[i] - (targets.empty() ? Scalar(0) : targets[i]));
  return f;
}

/// ∇_w F^ρ = V̄ - V^ρ (2.20).
template <Complex C>
Eigen::Matrix<typename C::Scalar, Eigen::Dynamic, 1> weights_gradient(
    const C& c, const DensityMeasures<C::dimension, typename C::Scalar>& m,
    std::span<const typename C::Scalar> targets) {
  detail::check_measures(c, m, MeasureParts::mass, "weights_gradient");
  detail::check_targets(targets, c.size(), "weights_gradient");
  Eigen::Matrix<typename C::Scalar, Eigen::Dynamic, 1> g(c.size());
  for (Index i = 0; i < c.size(); ++i) g[i] = (targets.empty() ? 0 : targets[i]) - m.mass[i];
  return g;
}

/// Hess_w F^ρ = -½ Δ^ρ (2.21).
template <Complex C>
SparseMatrix<typename C::Scalar> weights_hessian(const C& c,
                                                 const DensityMeasures<C::dimension, typename C::Scalar>& m) {
  SparseMatrix<typename C::Scalar> h = laplacian(c, m);
  h *= typename C::Scalar(-0.5);
  return h;
}

/// ∇_q F^ρ = 2 V^ρ (q - b^ρ) (2.23); zero for cells of zero mass.
template <Complex C>
Eigen::Matrix<typename C::Scalar, Eigen::Dynamic, 1> sites_gradient(
    const C& c, const DensityMeasures<C::dimension, typename C::Scalar>& m) {
  constexpr int D = C::dimension;
  detail::check_measures(c, m, MeasureParts::moments, "sites_gradient");
  Eigen::Matrix<typename C::Scalar, Eigen::Dynamic, 1> g = Eigen::Matrix<typename C::Scalar, Eigen::Dynamic, 1>::Zero(c.size() * D);
  for (Index i = 0; i < c.size(); ++i)
    if (m.mass[i] > 0) g.template segment<D>(i * D) = 2 * m.mass[i] * (Vec<D, typename C::Scalar>(c.site(i)) - m.centroid[i]);
  return g;
}

/// Hess_q F^ρ (2.25), nD x nD, symmetric:
///   ∂²F/∂q_i² = 2V_i^ρ I - Σ_j (2/l_ij) ∫_{A_ij} ρ (q_i - x)(q_i - x)^T
///   ∂²F/∂q_i∂q_j = (2/l_ij) ∫_{A_ij} ρ (q_i - x)(q_j - x)^T
/// Needs MeasureParts::facet_covariance.
template <Complex C>
SparseMatrix<typename C::Scalar> sites_hessian(const C& c, const DensityMeasures<C::dimension, typename C::Scalar>& m) {
  constexpr int D = C::dimension;
  using Scalar = typename C::Scalar;
  using Point = Vec<D, Scalar>;
  using Matrix = Mat<D, Scalar>;
  detail::check_measures(c, m, MeasureParts::facet_covariance | MeasureParts::mass, "sites_hessian");
  const auto facets = c.facets();
  if (m.facet_covariance.size() != facets.size())
    throw invalid_input("sites_hessian: facet covariances do not match the complex's facets");
  std::vector<Eigen::Triplet<Scalar>> t;
  t.reserve(facets.size() * 4 * D * D + c.size() * D);
  auto add = [&](Index a, Index b, const Matrix& x) {
    for (int r = 0; r < D; ++r)
      for (int k = 0; k < D; ++k) t.emplace_back(a * D + r, b * D + k, x(r, k));
  };
  for (Index i = 0; i < c.size(); ++i)
    for (int k = 0; k < D; ++k) t.emplace_back(i * D + k, i * D + k, 2 * m.mass[i]);
  for (std::size_t k = 0; k < facets.size(); ++k) {
    const auto& f = facets[k];
    const Scalar a = m.facet_mass[k];
    if (a == 0) continue;
    const Point& b = m.facet_centroid[k];
    const Point u = Point(c.site(f.i)) - b, v = Point(c.site(f.j)) + f.shift - b;
    const Matrix& cov = m.facet_covariance[k];
    const Scalar s = Scalar(2) / f.length;
    const Matrix kij = s * (cov + a * u * v.transpose());
    add(f.i, f.i, Matrix(-s * (cov + a * u * u.transpose())));
    add(f.j, f.j, Matrix(-s * (cov + a * v * v.transpose())));
    add(f.i, f.j, kij);
    add(f.j, f.i, Matrix(kij.transpose()));
  }
  SparseMatrix<Scalar> h(c.size() * D, c.size() * D);
  h.setFromTriplets(t.begin(), t.end());
  return h;
}

}  // namespace pdm

#endif  // PDM_SOLVERS_ENERGY_HPP
