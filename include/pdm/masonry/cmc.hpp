#ifndef PDM_MASONRY_CMC_HPP
#define PDM_MASONRY_CMC_HPP
// Isotropic constant-mean-curvature self-supporting surfaces (thesis 7.5):
// prescribe the stress-induced cell areas V^σ_i = m_i / H (m_i: vertex loads,
// H: relative mean curvature), find the dual metric by the capacity solver
// on the planar weighted triangulation, and the heights from (7.9) with the
// boundary anchored at z = 0.
//
// The planar cells sum to the plan's area |U|, the prescribed ones to
// Σ m_i / H: the capacity targets are V̄_i = m_i / (H s²) with s² = Σ m_i / (H |U|),
// and the stress-induced dual is the capacity dual scaled by s about the
// origin, w^σ = (1 - s)|u|² + s w (every power centre becomes s times itself):
// dual lengths s A_ij, ⋆^σ = s A_ij / l_ij, closed cells s² V_i.
#include <Eigen/SparseLU>
#include <cmath>
#include <string>
#include <vector>

#include "pdm/masonry/stress_model.hpp"
#include "pdm/solvers/capacity.hpp"

namespace pdm::masonry {

struct CmcResult {
  std::vector<double> heights;
  VectorXd stress_weights;  ///< w^σ (the reduced coordinates of the dual, c = 0)
  double scale = 1;         ///< s
  double min_star = 0;      ///< min ⋆^σ (negative: some dual edges are reversed)
  CapacityResult capacity;
};

/// Loads per vertex (all > 0), curvature H > 0.
inline CmcResult cmc_surface(const Plan& plan, const VectorXd& loads, double curvature,
                             const CapacityOptions& options = {}) {
  const Index n = plan.size();
  if (!(curvature > 0) || !std::isfinite(curvature))
    throw invalid_input("cmc: the curvature must be positive and finite");
  if (loads.size() != n) throw invalid_input("cmc: " + std::to_string(loads.size()) + " loads for " + std::to_string(n) + " vertices");
  for (Index i = 0; i < n; ++i)
    if (!(loads[i] > 0) || !std::isfinite(loads[i]))
      throw invalid_input("cmc: the load of vertex " + std::to_string(i) + " is not positive (" + std::to_string(loads[i]) + ")");
  WeightedTriangulation<> wt(plan.mesh());
  const double s2 = loads.sum() / (curvature * wt.total_area());
  std::vector<double> targets(n);
  for (Index i = 0; i < n; ++i) targets[i] = loads[i] / (curvature * s2);
  CmcResult out;
  out.capacity = solve_capacities(wt, std::span<const double>(targets), Uniform{}, options);  // (6.6)
  out.scale = std::sqrt(s2);
  out.stress_weights.resize(n);
  for (Index i = 0; i < n; ++i)
    out.stress_weights[i] = (1 - out.scale) * plan.mesh().position(i).squaredNorm() + out.scale * wt.weight(i);
  // (7.9) at interior vertices, z = 0 on the anchored boundary
  const SparseMatrix lap = out.scale * dec::laplacian(wt);
  std::vector<Index> interior_index(n, -1);
  Index ni = 0;
  for (Index i = 0; i < n; ++i)
    if (!plan.is_boundary_vertex(i)) interior_index[i] = ni++;
  std::vector<Eigen::Triplet<double>> t;
  for (Index k = 0; k < lap.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(lap, k); it; ++it)
      if (interior_index[it.row()] >= 0 && interior_index[it.col()] >= 0)
        t.emplace_back(interior_index[it.row()], interior_index[it.col()], it.value());
  SparseMatrix a(ni, ni);
  a.setFromTriplets(t.begin(), t.end());
  VectorXd rhs(ni);
  for (Index i = 0; i < n; ++i)
    if (interior_index[i] >= 0) rhs[interior_index[i]] = loads[i];
  Eigen::SparseLU<SparseMatrix> lu(a);
  if (lu.info() != Eigen::Success) throw numerical_error("cmc: the stress Laplacian is singular");
  const VectorXd zi = lu.solve(rhs);
  out.heights.assign(n, 0.0);
  for (Index i = 0; i < n; ++i)
    if (interior_index[i] >= 0) out.heights[i] = zi[interior_index[i]];
  out.min_star = (out.scale * Eigen::Map<const VectorXd>(wt.dual_lengths().data(), wt.mesh().num_edges()).array() /
                  Eigen::Map<const VectorXd>(wt.mesh().lengths().data(), wt.mesh().num_edges()).array())
                     .minCoeff();
  return out;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_CMC_HPP
