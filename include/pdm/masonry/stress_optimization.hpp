#ifndef PDM_MASONRY_STRESS_OPTIMIZATION_HPP
#define PDM_MASONRY_STRESS_OPTIMIZATION_HPP
// Stress optimization (7.21) and hole-induced stress optimization (7.22):
//
//   argmin ‖∇_w H‖² = ‖r‖² over (w, A∞, τ) or (c, A∞, τ)
//   s.t. ⋆^σ >= margin, τ >= 0, F_u = F_v = 0 at free boundary vertices (7.16)
//
// a convex QP (r, ⋆^σ and F are affine in y, stress_model.hpp) handed to
// least_squares_qp.hpp. The weights' gauge (⋆^σ is invariant under
// w -> w + a + b·u, which translates the dual) is fixed by keeping w at the
// corners of face 0. A∞ of a boundary edge with two anchored endpoints enters
// no equation: it is set afterwards to the smallest value meeting the margin.
#include <chrono>
#include <string>
#include <vector>

#include "pdm/masonry/least_squares_qp.hpp"
#include "pdm/masonry/stress_model.hpp"

namespace pdm::masonry {

enum class NormalStress { free, zero, prescribed };

struct StressOptions {
  double margin = 0;                    ///< ⋆^σ >= margin (7.4.4)
  NormalStress tau = NormalStress::free;
  VectorXd prescribed_tau;              ///< one per model.tau_edges() when tau = prescribed
  QPOptions qp;
};

/// Which unknowns a stress solve moves besides A∞ and τ: w (7.21), c
/// (7.22), or both at once.
enum class StressUnknowns { weights, holes, weights_and_holes };

struct StressResult {
  StressState state;
  VectorXd residual;  ///< r at every vertex (0 at anchored ones)
  bool solved = false, polished = false;
  int iterations = 0;
  double seconds = 0;
  std::string status;
};

namespace stress_detail {

/// Free unknowns of y and their scales (x = y / scale): w ~ l², A∞ ~ l, τ ~ 1.
struct Selection {
  std::vector<Index> index;
  std::vector<double> scale;
  SparseMatrix P;  ///< y = y_fixed + P x
};

inline Selection select_unknowns(const StressModel& m, StressUnknowns which, const StressOptions& opt) {
  const auto& mesh = m.plan().mesh();
  const VectorXd l = m.lengths();
  const double l2 = l.squaredNorm() / double(l.size()), l1 = l.mean();
  Selection s;
  if (which != StressUnknowns::holes) {
    const auto& gauge = mesh.face(0);
    for (Index i = 0; i < m.num_vertices(); ++i)
      if (i != gauge[0] && i != gauge[1] && i != gauge[2]) s.index.push_back(i), s.scale.push_back(l2);
  }
  if (which != StressUnknowns::weights)
    for (Index q = 0; q < m.num_holes(); ++q) s.index.push_back(m.offset_c() + q), s.scale.push_back(l2);
  for (Index b = 0; b < m.num_boundary_edges(); ++b) {
    const auto& ed = mesh.edge(m.boundary_edges()[b]);
    if (m.has_balance(ed[0]) || m.has_balance(ed[1])) s.index.push_back(m.offset_a_inf() + b), s.scale.push_back(l1);
  }
  if (opt.tau == NormalStress::free)
    for (Index q = 0; q < m.num_tau(); ++q) s.index.push_back(m.offset_tau() + q), s.scale.push_back(1);
  std::vector<Eigen::Triplet<double>> t;
  for (std::size_t k = 0; k < s.index.size(); ++k) t.emplace_back(s.index[k], Index(k), s.scale[k]);
  s.P.resize(m.num_unknowns(), Index(s.index.size()));
  s.P.setFromTriplets(t.begin(), t.end());
  return s;
}

/// Rows `rows` of an affine map (M, k) evaluated as M P x + (M y_fixed + k).
inline std::pair<SparseMatrix, VectorXd> restrict_map(const SparseMatrix& M, const VectorXd& k, const std::vector<Index>& rows,
                                                      const Selection& s, const VectorXd& y_fixed) {
  std::vector<Eigen::Triplet<double>> t;
  for (std::size_t r = 0; r < rows.size(); ++r) t.emplace_back(Index(r), rows[r], 1.0);
  SparseMatrix pick(Index(rows.size()), M.rows());
  pick.setFromTriplets(t.begin(), t.end());
  return {pick * M * s.P, pick * (M * y_fixed + k)};
}

/// Edges whose ⋆^σ is constrained: all but boundary edges with two anchored endpoints.
inline std::vector<Index> constrained_edges(const StressModel& m) {
  const auto& mesh = m.plan().mesh();
  std::vector<Index> out;
  for (Index e = 0; e < m.num_edges(); ++e)
    if (!mesh.is_boundary_edge(e) || m.has_balance(mesh.edge(e)[0]) || m.has_balance(mesh.edge(e)[1])) out.push_back(e);
  return out;
}

/// The QP (7.21)/(7.22) in the scaled free unknowns x.
inline LeastSquaresQP build_qp(const StressModel& m, const VectorXd& loads, const Selection& s, const VectorXd& y_fixed,
                               const VectorXd& x0, const StressOptions& opt) {
  std::vector<Index> balanced, free_boundary;
  for (Index i = 0; i < m.num_vertices(); ++i)
    if (m.has_balance(i)) {
      balanced.push_back(i);
      if (m.plan().is_boundary_vertex(i)) free_boundary.push_back(i);
    }
  LeastSquaresQP qp;
  double load_scale = 0;
  for (Index i : balanced) load_scale = std::max(load_scale, std::abs(loads[i]));
  if (load_scale == 0) load_scale = 1;
  const auto& [K, k] = m.balance_map();
  auto [A, a] = restrict_map(K, k, balanced, s, y_fixed);
  VectorXd picked_loads(Index(balanced.size()));
  for (std::size_t r = 0; r < balanced.size(); ++r) picked_loads[Index(r)] = loads[balanced[r]];
  qp.A = A / load_scale;
  qp.b = (picked_loads - a) / load_scale;
  const auto [Du, du] = m.divergence_map(0);
  const auto [Dv, dv] = m.divergence_map(1);
  auto [Eu, eu] = restrict_map(Du, du, free_boundary, s, y_fixed);
  auto [Ev, ev] = restrict_map(Dv, dv, free_boundary, s, y_fixed);
  const double div_scale = 1 / m.lengths().mean();
  qp.E.resize(Eu.rows() + Ev.rows(), Eu.cols());
  {
    std::vector<Eigen::Triplet<double>> t;
    for (const auto* M : {&Eu, &Ev})
      for (Index c = 0; c < M->outerSize(); ++c)
        for (SparseMatrix::InnerIterator it(*M, c); it; ++it)
          t.emplace_back(it.row() + (M == &Eu ? 0 : Eu.rows()), it.col(), it.value() * div_scale);
    qp.E.setFromTriplets(t.begin(), t.end());
  }
  qp.e.resize(qp.E.rows());
  qp.e << -eu * div_scale, -ev * div_scale;
  auto [G, g0] = restrict_map(m.star_map(), m.star_offset(), constrained_edges(m), s, y_fixed);
  qp.G = G;
  qp.g = VectorXd::Constant(G.rows(), opt.margin) - g0;
  const Index n = Index(s.index.size());
  qp.lo = VectorXd::Constant(n, -2e19);
  qp.hi = VectorXd::Constant(n, 2e19);
  for (Index j = 0; j < n; ++j)
    if (s.index[j] >= m.offset_tau()) qp.lo[j] = 0;  // τ >= 0
  qp.x0 = x0;
  return qp;
}

}  // namespace stress_detail

/// (7.21) for which = weights, (7.22) for which = holes; `start` gives the
/// unknowns that stay fixed and the starting point.
inline StressResult optimize_stress(const StressModel& m, const VectorXd& loads, const StressState& start,
                                    StressUnknowns which, const StressOptions& opt = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  StressState init = start;
  if (opt.tau == NormalStress::zero) init.tau.setZero();
  if (opt.tau == NormalStress::prescribed) {
    if (opt.prescribed_tau.size() != m.num_tau())
      throw invalid_input("masonry: " + std::to_string(opt.prescribed_tau.size()) + " prescribed normal stresses for " +
                          std::to_string(m.num_tau()) + " free boundary edges");
    if ((opt.prescribed_tau.array() < 0).any()) throw invalid_input("masonry: a prescribed normal stress is negative");
    init.tau = opt.prescribed_tau;
  }
  const stress_detail::Selection sel = stress_detail::select_unknowns(m, which, opt);
  const VectorXd y_start = m.pack(init);
  VectorXd x0(Index(sel.index.size())), y_fixed = y_start;
  for (std::size_t k = 0; k < sel.index.size(); ++k) {
    x0[Index(k)] = y_start[sel.index[k]] / sel.scale[k];
    y_fixed[sel.index[k]] = 0;
  }
  StressResult out;
  if (sel.index.empty()) {
    out.state = init;
  } else {
    const LeastSquaresQP qp = stress_detail::build_qp(m, loads, sel, y_fixed, x0, opt);
    const QPResult q = solve_least_squares_qp(qp, opt.qp);
    out.state = m.unpack(y_fixed + sel.P * q.x);
    out.solved = q.solved;
    out.polished = q.polished;
    out.iterations = q.iterations;
    out.status = q.status;
  }
  // A∞ of boundary edges between anchored vertices: least value meeting the margin
  const auto& mesh = m.plan().mesh();
  const VectorXd star = m.star(out.state);
  for (Index b = 0; b < m.num_boundary_edges(); ++b) {
    const Index e = m.boundary_edges()[b];
    if (m.has_balance(mesh.edge(e)[0]) || m.has_balance(mesh.edge(e)[1])) continue;
    const double l = mesh.length(e);
    const double triangle_part = star[e] * l - out.state.a_inf[b];
    out.state.a_inf[b] = std::max(0.0, opt.margin * l - triangle_part);
  }
  out.residual = m.balance_residual(out.state, loads);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_STRESS_OPTIMIZATION_HPP
