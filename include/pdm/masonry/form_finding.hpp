#ifndef PDM_MASONRY_FORM_FINDING_HPP
#define PDM_MASONRY_FORM_FINDING_HPP
// Algorithm 3 (form-finding solver):
//   repeat
//     stress optimization (7.21)                 optimize_stress(weights)
//     hole-induced stress optimization (7.22)    optimize_stress(holes), if β1 > 0
//     shape optimization (7.4.3)                 optimize_shape
//   until ‖r‖_∞ at non-anchored vertices <= tolerance · max_i m_i
// The criterion of 7.4.5 (1e-6) made relative to the largest vertex load so
// that it does not depend on the units.
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "pdm/masonry/odt.hpp"
#include "pdm/masonry/shape_optimization.hpp"
#include "pdm/masonry/stress_optimization.hpp"

namespace pdm::masonry {

struct FormFindingOptions {
  StressOptions stress;
  ShapeOptions shape;
  int max_iterations = 30;
  double tolerance = 1e-6;
  bool optimize_holes = true;  ///< false: c stays 0 (for comparisons)
  bool optimize_shape = true;  ///< false: stress optimization only
  /// ODT smoothing of the plan (7.4.3, optional; odt.hpp): the shape steps
  /// of the first `odt_iterations` iterations are each followed by one ODT
  /// sweep of the interior plan positions; the model is rebuilt on the
  /// smoothed plan (a self weight on its circumcentric cells) and the next
  /// stress phase starts afresh. Later iterations keep the plan, so that
  /// the equilibrium criterion can be met.
  int odt_iterations = 0;
};

struct FormFindingResult {
  std::vector<double> heights;
  StressState state;
  VectorXd loads, residual;
  double initial_linf = 0, initial_l2 = 0, final_linf = 0, final_l2 = 0;  ///< relative to max load
  std::vector<double> history;  ///< relative L∞ residual after each stress phase
  int iterations = 0;
  bool converged = false;
  double seconds_stress = 0, seconds_holes = 0, seconds_shape = 0;
  std::string message;
};

namespace form_detail {
struct Norms {
  double linf, l2;
};
inline Norms relative_norms(const StressModel& m, const VectorXd& r, const VectorXd& loads) {
  double scale = 0;
  for (Index i = 0; i < m.num_vertices(); ++i)
    if (m.has_balance(i)) scale = std::max(scale, std::abs(loads[i]));
  if (scale == 0) scale = 1;
  return {r.cwiseAbs().maxCoeff() / scale, r.norm() / scale};
}
}  // namespace form_detail

/// Stress phases of one iteration: (7.21), then (7.22) if the plan has
/// holes; each result is kept only if it lowers the residual of the current
/// (admissible) dual, except on the first iteration, whose start (w = 0,
/// the circumcentric dual) need not be compressive.
inline StressState find_best_force_diagram(const StressModel& m, const VectorXd& loads, StressState s, bool first,
                                           const FormFindingOptions& opt, FormFindingResult& out) {
  double best = first ? std::numeric_limits<double>::infinity() : m.balance_residual(s, loads).norm();
  const StressResult w = optimize_stress(m, loads, s, StressUnknowns::weights, opt.stress);
  out.seconds_stress += w.seconds;
  if (w.residual.norm() < best) s = w.state, best = w.residual.norm();
  if (m.num_holes() > 0 && opt.optimize_holes) {
    const StressResult c = optimize_stress(m, loads, s, StressUnknowns::holes, opt.stress);
    out.seconds_holes += c.seconds;
    if (c.residual.norm() < best) s = c.state;
  }
  return s;
}

/// Algorithm 3 from the heights of `m`; `m` ends with the result's heights
/// (and, with ODT sweeps, its smoothed plan).
inline FormFindingResult find_form(StressModel& m, const LoadModel& input_loads, const FormFindingOptions& opt = {}) {
  FormFindingResult out;
  LoadModel loads = input_loads;
  bool new_plan = false;
  StressState s = m.zero_state();
  VectorXd m_i = loads.evaluate(m.plan(), m.heights());
  auto relative = [&](const StressState& st) { return form_detail::relative_norms(m, m.balance_residual(st, m_i), m_i); };
  for (int it = 0; it < opt.max_iterations; ++it) {
    out.iterations = it + 1;
    if (it > 0 && !new_plan && relative(s).linf <= opt.tolerance) {  // the shape step reached equilibrium
      out.converged = true;
      break;
    }
    // on a new (smoothed) plan the last dual need not be compressive: start afresh
    s = find_best_force_diagram(m, m_i, s, it == 0 || new_plan, opt, out);
    new_plan = false;
    const auto nr = relative(s);
    if (it == 0) out.initial_linf = nr.linf, out.initial_l2 = nr.l2;  // the input's best force diagram
    out.history.push_back(nr.linf);
    if (nr.linf <= opt.tolerance) {
      out.converged = true;
      break;
    }
    if (!opt.optimize_shape) break;
    ShapeOptions so = opt.shape;
    so.proximal = opt.shape.proximal / std::pow(4.0, std::min(it, 20));
    const ShapeResult z = optimize_shape(m, s, loads, so);
    out.seconds_shape += z.seconds;
    m.set_heights(z.heights);
    if (it < opt.odt_iterations) {
      const auto& faces = m.plan().mesh().faces();
      m = StressModel(Plan(odt_smoothed_positions(m.plan(), 1), {faces.begin(), faces.end()}), m.roles());
      if (loads.self_weight) loads.corner_areas = circumcentric_corner_areas(m.plan());
      new_plan = true;
    }
    m_i = loads.evaluate(m.plan(), m.heights());
  }
  out.heights = m.heights();
  out.state = s;
  out.loads = m_i;
  out.residual = m.balance_residual(s, m_i);
  const auto nf = relative(s);
  out.final_linf = nf.linf;
  out.final_l2 = nf.l2;
  out.message = out.converged ? "converged" : "the equilibrium criterion was not reached in " +
                                                  std::to_string(out.iterations) + " iterations";
  return out;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_FORM_FINDING_HPP
