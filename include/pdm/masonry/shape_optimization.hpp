#ifndef PDM_MASONRY_SHAPE_OPTIMIZATION_HPP
#define PDM_MASONRY_SHAPE_OPTIMIZATION_HPP
// Shape optimization (7.4.3): for a fixed stress-induced dual (⋆^σ, τ), the
// heights of the non-anchored vertices minimizing, in Ceres,
//
//   Σ_i (r_i(z) / m̄)² + Σ_i κ_i (z_i - z_i^k)²,
//   r_i(z) = Σ_j ⋆_ij (z_i - z_j) - ½ Σ_τ τ_e B_e(z) - m_i(z)        (7.9)
//
// where the self-weight load m_i(z) depends on z through the face area
// ratios (7.2) (automatic differentiation), and the proximal weight is
// inversely related to the local residual, κ_i = (β Δ_ii / m̄)² / (1 + |r_i^k| / r̄):
// vertices far from balance get leeway, balanced ones barely move. This is
// how we read "each vertex weighted inversely proportional to its local
// balance residual" (with the proximal term alone the weighting of a square,
// solvable system would not change its solution).
#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "pdm/masonry/loads.hpp"
#include "pdm/masonry/stress_model.hpp"
#include "pdm/solvers/spd_solver.hpp"

namespace pdm::masonry {

/// ceres: the proximal least squares above. damped_linear: one linear
/// least-squares step with the loads frozen at z^k,
///   min ‖d1ᵀ⋆d0 (z^k + δz) − m(z^k)‖² + (μ Δ̄)² ‖δz‖²,  μ = damping · min(1, ‖r^k‖∞ / damping_scale),
/// Δ̄ the mean diagonal of d1ᵀ⋆d0: well posed when ⋆^σ has zeros (the
/// fixed-stress system is then singular); see docs/benchmarks.md (masonry).
enum class ShapeStep { ceres, damped_linear };

struct ShapeOptions {
  double proximal = 0.1;  ///< β (divided by 4 at every iteration of Algorithm 3)
  int max_iterations = 20;
  ShapeStep step = ShapeStep::ceres;
  double damping = 0.1, damping_scale = 0.3;  ///< μ of damped_linear (relative L∞ residual scale)
};

/// Loads: the self weight (heights-dependent) or a fixed map m_i.
struct LoadModel {
  bool self_weight = true;
  VectorXd fixed;                     ///< used when !self_weight
  std::vector<double> corner_areas;  ///< circumcentric |V_i ∩ t| (self weight)
  VectorXd evaluate(const Plan& plan, const std::vector<double>& z) const {
    return self_weight ? self_weight_loads(plan, corner_areas, z) : fixed;
  }
};

namespace shape_detail {

/// The balance residual of vertex i as a function of the heights of its
/// closed 1-ring (vertices[0] = i).
struct BalanceStencil {
  std::vector<Index> vertices;
  std::vector<double> coefficient;  ///< linear part: ⋆ and τ terms
  struct Corner {
    Index face;
    int a, b, c;  ///< positions in `vertices` of the face's corners
    double area;  ///< |V_i ∩ face|
  };
  std::vector<Corner> corners;
  double fixed_load = 0, scale = 1;
  const Plan* plan = nullptr;
  bool self_weight = true;

  template <class T>
  bool operator()(T const* const* z, T* residual) const {
    T r(0);
    for (std::size_t k = 0; k < vertices.size(); ++k) r += coefficient[k] * z[k][0];
    if (self_weight)
      for (const Corner& c : corners) r -= c.area * area_ratio(*plan, c.face, z[c.a][0], z[c.b][0], z[c.c][0]);
    else
      r -= T(fixed_load);
    residual[0] = r / scale;
    return true;
  }
};

inline std::vector<BalanceStencil> build_stencils(const StressModel& m, const StressState& s, const LoadModel& loads,
                                                  double scale) {
  const Plan& plan = m.plan();
  const auto& mesh = plan.mesh();
  const Index n = m.num_vertices();
  std::vector<BalanceStencil> st(n);
  auto slot = [&](BalanceStencil& b, Index v) {
    auto it = std::find(b.vertices.begin(), b.vertices.end(), v);
    if (it != b.vertices.end()) return int(it - b.vertices.begin());
    b.vertices.push_back(v);
    b.coefficient.push_back(0);
    return int(b.vertices.size()) - 1;
  };
  for (Index i = 0; i < n; ++i) slot(st[i], i), st[i].scale = scale, st[i].plan = &plan, st[i].self_weight = loads.self_weight;
  const VectorXd star = m.star(s);
  for (Index e = 0; e < m.num_edges(); ++e) {
    const Index a = mesh.edge(e)[0], b = mesh.edge(e)[1];
    st[a].coefficient[0] += star[e], st[a].coefficient[slot(st[a], b)] -= star[e];
    st[b].coefficient[0] += star[e], st[b].coefficient[slot(st[b], a)] -= star[e];
  }
  for (Index q = 0; q < m.num_tau(); ++q) {
    const Index h = mesh.edge_halfedges(m.tau_edges()[q])[0];
    const double ct = plan.cot(Plan::Mesh::next(h)), ch = plan.cot(h), t = 0.5 * s.tau[q];
    for (Index i : {mesh.tail(h), mesh.head(h)}) {  // -½ τ (ct (z_tail - z_k) + ch (z_head - z_k))
      st[i].coefficient[slot(st[i], mesh.tail(h))] -= t * ct;
      st[i].coefficient[slot(st[i], mesh.head(h))] -= t * ch;
      st[i].coefficient[slot(st[i], mesh.opposite_vertex(h))] += t * (ct + ch);
    }
  }
  for (Index f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      BalanceStencil& b = st[mesh.face(f)[k]];
      const auto& t = mesh.face(f);
      b.corners.push_back({f, slot(b, t[0]), slot(b, t[1]), slot(b, t[2]),
                           loads.self_weight ? loads.corner_areas[3 * f + k] : 0.0});
    }
  if (!loads.self_weight)
    for (Index i = 0; i < n; ++i) st[i].fixed_load = loads.fixed[i];
  return st;
}

/// κ_i (z_i - z_i^k)², as a residual.
struct Proximal {
  double weight, target;
  template <class T>
  bool operator()(const T* z, T* r) const {
    r[0] = weight * (z[0] - T(target));
    return true;
  }
};

}  // namespace shape_detail

struct ShapeResult {
  std::vector<double> heights;
  double seconds = 0;
  int iterations = 0;
};

namespace shape_detail {

/// The damped linear step (ShapeStep::damped_linear) from the heights of `m`.
inline std::vector<double> damped_linear_heights(const StressModel& m, const StressState& s, const LoadModel& loads,
                                                 const ShapeOptions& opt) {
  const Index n = m.num_vertices();
  std::vector<double> z = m.heights();
  const VectorXd current_loads = loads.evaluate(m.plan(), z);
  const VectorXd r = m.balance_residual(s, current_loads);
  std::vector<Index> unknown(n, -1);
  Index nu = 0;
  double scale = 0, linf = 0;
  for (Index i = 0; i < n; ++i)
    if (m.has_balance(i)) unknown[i] = nu++, scale = std::max(scale, std::abs(current_loads[i])), linf = std::max(linf, std::abs(r[i]));
  if (nu == 0 || linf == 0) return z;  // nothing to balance (μ would be 0)
  if (scale == 0) scale = 1;
  const auto stencils = build_stencils(m, s, loads, 1.0);
  double mean_diag = 0;
  std::vector<Eigen::Triplet<double>> t;
  VectorXd rhs(nu);
  for (Index i = 0; i < n; ++i) {
    if (unknown[i] < 0) continue;
    mean_diag += std::abs(stencils[i].coefficient[0]);
    for (std::size_t k = 0; k < stencils[i].vertices.size(); ++k)
      if (unknown[stencils[i].vertices[k]] >= 0) t.emplace_back(unknown[i], unknown[stencils[i].vertices[k]], stencils[i].coefficient[k]);
    rhs[unknown[i]] = -r[i];
  }
  mean_diag /= double(nu);
  SparseMatrix J(nu, nu);
  J.setFromTriplets(t.begin(), t.end());
  const double mu = opt.damping * std::min(1.0, linf / scale / opt.damping_scale) * mean_diag;
  SparseMatrix N = SparseMatrix(J.transpose()) * J;
  for (Index k = 0; k < nu; ++k) N.coeffRef(k, k) += mu * mu;
  N.makeCompressed();
  SpdSolver<double> factor;
  if (!factor.factorize(N))
    throw numerical_error("optimize_shape: the damped height system is not positive definite (damping " +
                          std::to_string(mu) + ")");
  const VectorXd dz = factor.solve(J.transpose() * rhs);
  for (Index i = 0; i < n; ++i)
    if (unknown[i] >= 0) z[i] += dz[unknown[i]];
  return z;
}

}  // namespace shape_detail

/// One shape optimization step from the current heights of `m`.
inline ShapeResult optimize_shape(const StressModel& m, const StressState& s, const LoadModel& loads,
                                  const ShapeOptions& opt = {}) {
  if (opt.step == ShapeStep::damped_linear) {
    const auto t0 = std::chrono::steady_clock::now();
    ShapeResult out;
    out.heights = shape_detail::damped_linear_heights(m, s, loads, opt);
    out.iterations = 1;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  const Index n = m.num_vertices();
  std::vector<double> z = m.heights();
  const VectorXd current_loads = loads.evaluate(m.plan(), z);
  const VectorXd r = m.balance_residual(s, current_loads);
  double scale = 0, mean_r = 0;
  Index nb = 0;
  for (Index i = 0; i < n; ++i)
    if (m.has_balance(i)) scale = std::max(scale, std::abs(current_loads[i])), mean_r += std::abs(r[i]), ++nb;
  if (scale == 0) scale = 1;
  mean_r = nb ? mean_r / double(nb) : 0;
  const auto stencils = shape_detail::build_stencils(m, s, loads, scale);
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (Index i = 0; i < n; ++i) problem.AddParameterBlock(&z[i], 1);
  for (Index i = 0; i < n; ++i) {
    if (!m.has_balance(i)) {
      problem.SetParameterBlockConstant(&z[i]);
      continue;
    }
    auto* cost = new ceres::DynamicAutoDiffCostFunction<shape_detail::BalanceStencil, 8>(
        new shape_detail::BalanceStencil(stencils[i]));
    std::vector<double*> blocks;
    for (Index v : stencils[i].vertices) cost->AddParameterBlock(1), blocks.push_back(&z[v]);
    cost->SetNumResiduals(1);
    problem.AddResidualBlock(cost, nullptr, blocks);
    const double diag = std::max(std::abs(stencils[i].coefficient[0]), 1e-12);
    const double w = opt.proximal * diag / scale / std::sqrt(1 + (mean_r > 0 ? std::abs(r[i]) / mean_r : 0));
    if (w > 0)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<shape_detail::Proximal, 1, 1>(
                                   new shape_detail::Proximal{w, z[i]}),
                               nullptr, &z[i]);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = opt.max_iterations;
  so.function_tolerance = 1e-16;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  ShapeResult out;
  out.heights = std::move(z);
  out.seconds = summary.total_time_in_seconds;
  out.iterations = int(summary.iterations.size());
  return out;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_SHAPE_OPTIMIZATION_HPP
