#ifndef PDM_SOLVERS_CAPACITY_HPP
#define PDM_SOLVERS_CAPACITY_HPP
// Capacity-constrained complexes (2.19-2.22, 3.4.2): the weights w that give
// every cell its target measure V̄_i under a density ρ, by damped Newton on
// the concave energy F (2.19/3.6), whose gradient is V̄ - V^ρ (2.20) and
// Hessian -½Δ^ρ (2.21):
//
//   ½Δ^ρ δw = V̄ - V^ρ                                        (2.22)
//
// solved by conjugate gradients preconditioned by a sparse Cholesky factor
// (SpdSolver: CHOLMOD, or Eigen's LDLT) or, for large n, by an aggregation
// multigrid cycle (multigrid.hpp), the
// additive gauge fixed by pinning one weight per connected component, and the
// step damped by the rule of Kitagawa, Mérigot & Thibert (JEMS 2019): t
// halved until every cell keeps a mass >= ε0 = ½ min(min V̄, min V^ρ(w_0)) and
// ‖V̄ - V^ρ‖ has decreased by the factor (1 - t/2) (or, for t = 1, the max
// relative error by 2: at the round-off floor of ‖V̄ - V^ρ‖). This converges globally
// (for a density whose support is connected) and quadratically near the
// solution. When t = 1 fails, the halving goes on from 4 times the last step
// taken if that is smaller than ½: far from the solution, where steps of
// 1/512 follow one another (10^6 cells after a restart from zero weights), the
// trials in between would fail anyway, and each costs a diagram update and a
// measure. The accepted steps meet the same conditions.
//
// Starting points: the current weights, or zero (options.start_from_zero).
// A start with hidden sites or empty cells falls back to zero weights; if some
// cell still has no mass (a zero-density region), the solver continues on
// ρ + ε ρ̄ (ρ̄ = mean density, ε = 1, 0.1, ...) and returns to ρ as soon as
// every cell has mass, which also rescues a line search that stalls on a
// density with disconnected support.
//
// The steps (detail::CapacitySolver):
//   newton_stage      damped Newton on ρ (or ρ + ερ̄) until the tolerance
//   newton_direction  the system (2.22), gauge fixed, solved inexactly
//   newton_forcing    its relative residual (inexact Newton)
//   line_search       the damping of Kitagawa, Mérigot & Thibert
//   continuation      the stages on ρ + ερ̄
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "pdm/density/measures.hpp"
#include "pdm/density/uniform.hpp"
#include "pdm/operators/operators.hpp"
#include "pdm/solvers/spd_solver.hpp"

namespace pdm {

struct CapacityOptions {
  /// Stop when max_i |V_i^ρ - V̄_i| / V̄_i <= tolerance,
  double tolerance = 1e-10;
  /// or when ‖V^ρ - V̄‖₂ = ‖∇_w F^ρ‖ (2.20) <= residual_tolerance · mean_i V̄_i
  /// (Algorithm 1's criterion; 0: off).
  double residual_tolerance = 0;
  /// Newton iterations, all continuation stages included.
  int max_iterations = 60;
  /// Start from w = 0 instead of the complex's current weights.
  bool start_from_zero = false;
  /// Targets are accepted when |Σ V̄ - |Ω|^ρ| <= target_tolerance |Ω|^ρ (then
  /// rescaled to sum to |Ω|^ρ exactly); otherwise pdm::invalid_input.
  double target_tolerance = 1e-8;
  /// Step halvings before a line search gives up.
  int max_halvings = 40;
  /// Throw pdm::numerical_error when the solve does not converge (otherwise
  /// return with converged = false and a message).
  bool throw_on_failure = true;
  /// Preconditioner of the Newton systems: `automatic` takes multigrid from
  /// multigrid_threshold cells on, Cholesky factors below.
  enum class LinearSolver { automatic, cholesky, multigrid } linear_solver = LinearSolver::automatic;
  Index multigrid_threshold = 10000;
};

/// Where a solve's time went, in seconds.
struct SolverTimings {
  double update = 0;         ///< complex updates (diagram repairs and rebuilds)
  double measure = 0;        ///< density measures (exact integration)
  double assembly = 0;       ///< Laplacians and Hessians
  double preconditioner = 0;  ///< Cholesky factorizations and multigrid set-ups
  double solve = 0;           ///< conjugate gradients and triangular solves
  double prediction = 0;      ///< weights following moved sites (weights_following_sites, in centroidal)
  SolverTimings& operator+=(const SolverTimings& o) {
    update += o.update, measure += o.measure, assembly += o.assembly;
    preconditioner += o.preconditioner, solve += o.solve, prediction += o.prediction;
    return *this;
  }
};

/// The work of capacity solves: of one (CapacityResult), or summed over the
/// solves of a longer computation (CentroidalResult::capacity,
/// BlueNoiseResult::capacity) with +=.
struct SolverCounts {
  int iterations = 0;              ///< Newton steps taken (accepted)
  int diagram_updates = 0;         ///< complex updates, line-search trials included
  int continuation_stages = 0;     ///< stages on ρ + ερ̄ (0: plain Newton on ρ)
  int symbolic_analyses = 0;       ///< sparsity-pattern analyses by the linear solver
  int factorizations = 0;          ///< Cholesky factorizations (the other steps: conjugate gradients)
  int multigrid_setups = 0;        ///< multigrid hierarchies built
  int multigrid_refreshes = 0;     ///< hierarchies refreshed for a later Newton matrix (AggregationMultigrid::refresh)
  int cg_iterations = 0;           ///< preconditioned conjugate-gradient iterations
  int zero_weight_restarts = 0;    ///< starts with an empty cell that fell back to zero weights
  int trials_with_hidden_sites = 0;  ///< line-search trials rejected unmeasured: a site lost its cell
  int trials_skipped = 0;  ///< line-search trials rejected without an update: a site certainly hidden (HidingWitness)
  SolverTimings timings;
  SolverCounts& operator+=(const SolverCounts& o) {
    iterations += o.iterations, diagram_updates += o.diagram_updates, continuation_stages += o.continuation_stages;
    symbolic_analyses += o.symbolic_analyses, factorizations += o.factorizations;
    multigrid_setups += o.multigrid_setups, multigrid_refreshes += o.multigrid_refreshes;
    cg_iterations += o.cg_iterations, zero_weight_restarts += o.zero_weight_restarts;
    trials_with_hidden_sites += o.trials_with_hidden_sites, trials_skipped += o.trials_skipped;
    timings += o.timings;
    return *this;
  }
};

/// One capacity solve: its counts (the SolverCounts fields) and its outcome.
struct CapacityResult : SolverCounts {
  bool converged = false;
  double max_relative_error = 0;   ///< max_i |V_i^ρ - V̄_i| / V̄_i at the end, V̄ rescaled to sum to |Ω|^ρ as measured at the start
  std::vector<double> error_history;     ///< max relative error before each step, and at the end
  std::vector<double> residual_history;  ///< ‖V̄ - V^ρ‖₂, same points
  std::vector<double> step_history;      ///< accepted damping factor t of each step
  double seconds_total = 0;
  std::string message;
};

namespace detail {

inline std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", x);
  return buf;
}

struct Stopwatch {
  using clock = std::chrono::steady_clock;
  clock::time_point t0 = clock::now();
  double lap() {
    const auto t = clock::now();
    const double s = std::chrono::duration<double>(t - t0).count();
    t0 = t;
    return s;
  }
};

/// root[k]: the smallest unknown of k's connected component in the graph of
/// the negative off-diagonal entries of the Laplacian l (facets with positive
/// mass). Walks l's columns in order: local in a spatial numbering.
template <class Scalar>
void laplacian_components(const SparseMatrix<Scalar>& l, std::vector<Index>& root) {
  const Index n = l.rows();
  root.resize(std::size_t(n));
  std::iota(root.begin(), root.end(), Index(0));
  auto find = [&](Index i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  for (Index c = 0; c < n; ++c)
    for (typename SparseMatrix<Scalar>::InnerIterator it(l, c); it; ++it) {
      if (it.index() >= c || !(it.value() < 0)) continue;
      const Index a = find(c), b = find(it.index());
      if (a != b) root[std::max(a, b)] = std::min(a, b);
    }
  for (Index i = 0; i < n; ++i) root[i] = find(i);
}

/// A system ½Δ^ρ x = rhs in numbered unknowns, made definite: rhs projected
/// onto the range (zero mean per connected component of the facet graph),
/// and one unknown per component pinned to 0 (its diagonal doubled: with a
/// projected rhs the solution has x = 0 there). The work arrays keep their
/// storage from one system to the next.
template <class Scalar>
struct GaugedSystem {
  SparseMatrix<Scalar> h;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> rhs;
  std::vector<Index> root, count, pin;
  std::vector<Scalar> sum, best;

  /// h = ½Δ^ρ of (c, m) in the numbering `number` (empty: the cells').
  template <class C, int D>
  void assemble(const C& c, const DensityMeasures<D, Scalar>& m, std::span<const Index> number) {
    assemble_laplacian(h, c.size(), facet_view(c, m, false), {}, number);
    h *= Scalar(0.5);
  }
  /// Call after filling rhs.
  void fix_gauge() {
    const Index n = h.rows();
    laplacian_components(h, root);
    // Σ_k rhs_k vanishes only up to the round-off of the measures: projected
    // onto the range of Δ^ρ, this noise is spread over all cells instead of
    // landing on the pinned one.
    sum.assign(n, Scalar(0)), count.assign(n, 0);
    for (Index k = 0; k < n; ++k) sum[root[k]] += rhs[k], ++count[root[k]];
    for (Index k = 0; k < n; ++k) rhs[k] -= sum[root[k]] / Scalar(count[root[k]]);
    pin.assign(n, -1);  // per component root: the unknown with the largest diagonal
    best.assign(n, Scalar(-1));
    for (Index k = 0; k < n; ++k) {
      const Scalar d = h.coeff(k, k);
      if (d > best[root[k]]) best[root[k]] = d, pin[root[k]] = k;
    }
    for (Index k = 0; k < n; ++k) {
      if (root[k] != k) continue;
      const Index p = pin[k];
      if (best[k] > 0) {
        h.coeffRef(p, p) += best[k];
      } else {  // an isolated cell: Newton cannot move it
        h.coeffRef(p, p) = Scalar(1);
        rhs[p] = 0;
      }
    }
    h.makeCompressed();
  }
};

}  // namespace detail

/// What a sequence of capacity solves on one complex carries from one solve to
/// the next (Algorithm 1 solves once per position step).
template <int D, class Scalar = double>
struct CapacityState {
  /// On entry, unless empty (size() == 0) or options.start_from_zero, the
  /// measures of the complex's current state (saves measuring it again); on
  /// return, those of the solution. Every trial computes measures.parts (at
  /// least capacity_parts), so a caller that needs the moments afterwards asks
  /// for them here and gets them without another pass.
  DensityMeasures<D, Scalar> measures;
  /// The last Cholesky factor or multigrid hierarchy: the next solve starts
  /// with conjugate gradients preconditioned by it (SpdSolver::solve_near).
  SpdSolver<Scalar> linear;
  /// The numbering of the unknowns of the Newton systems (the complex's
  /// spatial_rank() when it has one; empty: the cells' indices).
  std::vector<Index> numbering;
  /// The last Newton system: its storage serves the next one (at 10^6 cells,
  /// fresh pages for a new one cost twice its assembly).
  detail::GaugedSystem<Scalar> system;
};

namespace detail {

/// How many sites of c have no cell.
template <Complex C>
Index hidden_site_count(const C& c) {
  Index hidden = 0;
  for (Index i = 0; i < c.size(); ++i) hidden += c.is_hidden(i);
  return hidden;
}

/// Damped line searches: the witness (HidingWitness: c.first_hiding) of the
/// least step along dw from c's current weights that certainly hides a site,
/// for a complex that can tell; steps beyond it are rejected without an update.
struct NoHidingWitness {
  double step = std::numeric_limits<double>::infinity();
};
template <Complex C>
auto first_hiding(const C& c, std::span<const typename C::Scalar> dw) {
  if constexpr (HidingWitness<C>)
    return c.first_hiding(dw);
  else
    return NoHidingWitness{};
}
/// Whether the trial weights w, t along the direction of `h`, certainly hide
/// h's site (exact predicates); sets them as c's weights when it tests.
template <Complex C, class Witness, class Scalar>
bool certainly_hidden(C& c, const Witness& h, Scalar t, const std::vector<Scalar>& w) {
  if constexpr (HidingWitness<C>) {
    if (!(t > h.step)) return false;
    c.set_weights(std::span<const Scalar>(w));
    return c.hidden_by(h);
  } else {
    return false;
  }
}

/// Unknown of cell i in a numbering (empty: the cells' own).
inline Index unknown_of(std::span<const Index> number, Index i) {
  return number.empty() ? i : number[std::size_t(i)];
}

/// The numbering of the unknowns for c (its spatial_rank(), for a
/// SpatiallyOrderedComplex), kept in state.numbering; a change drops the
/// preconditioner built for the old one. A spatial numbering needs no
/// breadth-first renumbering for the multigrid.
template <Complex C, int D, class Scalar>
std::span<const Index> sync_numbering(const C& c, CapacityState<D, Scalar>& state) {
  state.linear.set_renumbering(!SpatiallyOrderedComplex<C>);  // no-op when unchanged
  if constexpr (SpatiallyOrderedComplex<C>) {
    const auto r = c.spatial_rank();
    if (!std::equal(r.begin(), r.end(), state.numbering.begin(), state.numbering.end())) {
      state.numbering.assign(r.begin(), r.end());
      state.linear.drop_preconditioner();  // built for another numbering
    }
  } else if (!state.numbering.empty()) {  // a state used with a diagram before
    state.numbering.clear();
    state.linear.drop_preconditioner();
  }
  return state.numbering;
}

}  // namespace detail

/// The first-order change δw of the weights that keeps every mass V_i^ρ of c
/// when its sites move by dq: differentiating V^ρ(q, w) = const, with
/// ∂V^ρ/∂q = D^ρ (2.8, density-weighted) and ∂V^ρ/∂w = ½Δ^ρ (2.21),
///
///   ½Δ^ρ δw = -D^ρ δq,
///
/// solved to the relative residual `tolerance` by the linear solver of
/// `state` (the last capacity solve's factor or hierarchy preconditions it).
/// m: the measures of c, with facet masses and centroids. The additive gauge
/// (one constant per connected component of the facet graph) is fixed by
/// δw = 0 at one site per component. Zero when the system cannot be solved.
template <Complex C>
std::vector<typename C::Scalar> weights_following_sites(const C& c,
                                                        const DensityMeasures<C::dimension, typename C::Scalar>& m,
                                                        std::span<const Vec<C::dimension, typename C::Scalar>> dq,
                                                        CapacityState<C::dimension, typename C::Scalar>& state,
                                                        typename C::Scalar tolerance = 1e-3) {
  using Scalar = typename C::Scalar;
  using Point = Vec<C::dimension, Scalar>;
  const Index n = c.size();
  if (Index(dq.size()) != n)
    throw invalid_input("weights_following_sites: " + std::to_string(dq.size()) + " moves for " + std::to_string(n) +
                        " sites");
  const auto v = detail::facet_view(c, m, true);
  // -D^ρ δq, facet by facet: a facet of mass A^ρ and centroid b^ρ passes
  // (A^ρ / l) ((q_j - b^ρ)·δq_j - (q_i - b^ρ)·δq_i) from cell j to cell i.
  std::vector<Scalar> change(std::size_t(n), Scalar(0));
  for (std::size_t k = 0; k < v.facets.size(); ++k) {
    const auto& f = v.facets[k];
    const Scalar a = v.area(k);
    if (a == 0) continue;
    const Point& b = v.center(k);
    const Scalar s = a / f.length *
                     ((Point(c.site(f.j)) + f.shift - b).dot(dq[f.j]) - (Point(c.site(f.i)) - b).dot(dq[f.i]));
    change[f.i] += s, change[f.j] -= s;
  }
  const std::span<const Index> number = detail::sync_numbering(c, state);
  detail::GaugedSystem<Scalar>& system = state.system;
  system.assemble(c, m, number);
  system.rhs.resize(n);
  for (Index i = 0; i < n; ++i) system.rhs[detail::unknown_of(number, i)] = -change[i];
  system.fix_gauge();
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> x;
  std::vector<Scalar> dw(std::size_t(n), Scalar(0));
  if (!state.linear.solve_near(system.h, system.rhs, x, tolerance)) return dw;
  for (Index i = 0; i < n; ++i) dw[i] = x[detail::unknown_of(number, i)];
  return dw;
}

namespace detail {

/// Checks that there is one positive, finite target per cell; their sum.
template <class Scalar>
Scalar checked_target_sum(std::span<const Scalar> targets, Index n) {
  if (Index(targets.size()) != n)
    throw invalid_input("solve_capacities: " + std::to_string(targets.size()) + " targets for " + std::to_string(n) +
                        " cells");
  Scalar sum = 0;
  for (Index i = 0; i < n; ++i) {
    if (!std::isfinite(targets[i]) || !(targets[i] > 0))
      throw invalid_input("solve_capacities: target " + std::to_string(i) + " is " + std::to_string(targets[i]) +
                          "; targets must be positive and finite");
    sum += targets[i];
  }
  return sum;
}

/// The stopping criterion: max_i |V_i - V̄_i| / V̄_i.
template <class Scalar>
Scalar max_relative_error(std::span<const Scalar> mass, std::span<const Scalar> target) {
  Scalar e = 0;
  for (std::size_t i = 0; i < target.size(); ++i) e = std::max(e, std::abs(mass[i] - target[i]) / target[i]);
  return e;
}
/// ‖V̄ - V‖₂ = ‖∇_w F‖ (2.20), which every damped step decreases.
template <class Scalar>
Scalar residual_norm(std::span<const Scalar> mass, std::span<const Scalar> target) {
  Scalar s = 0;
  for (std::size_t i = 0; i < target.size(); ++i) s += (target[i] - mass[i]) * (target[i] - mass[i]);
  return std::sqrt(s);
}
template <class Scalar>
Scalar min_mass(std::span<const Scalar> mass) {
  return *std::min_element(mass.begin(), mass.end());
}

/// The relative linear residual η asked of the Newton system (2.22) (inexact
/// Newton, Eisenstat & Walker, SISC 17, 1996): 1% of the capacity tolerance
/// (relative, or of residual_tol against ‖V̄ - V^ρ‖; between 1e-10 and 1e-4)
/// costs no Newton steps; far from the solution, 1% of the current max
/// relative error `err` (at most 1e-4) keeps the convergence quadratic for
/// fewer CG iterations. (10% and 1e-2 cost 10 Newton steps instead of 6 at
/// 10^6 cells.)
template <class Scalar>
Scalar newton_forcing(Scalar tol, Scalar residual_tol, Scalar norm, Scalar err) {
  const Scalar final_forcing = std::clamp(
      Scalar(1e-2) * std::max(tol, residual_tol > 0 ? residual_tol / norm : Scalar(0)), Scalar(1e-10), Scalar(1e-4));
  return std::max(final_forcing, std::min(Scalar(1e-4), Scalar(1e-2) * err));
}

/// The damping factor tried after t along a Newton step: t/2, except that
/// after a full step (t = 1) fails the halving goes on from 4 times the last
/// step taken when that is smaller than ½.
template <class Scalar>
Scalar next_damping(Scalar t, Scalar last_step) {
  return t == 1 && 4 * last_step < Scalar(0.5) ? 4 * last_step : t / 2;
}

/// One capacity solve (see solve_capacities): the complex, the density and
/// what the steps share (counters, work arrays, the weights being tried).
template <MutableComplex C, class Rho>
class CapacitySolver {
 public:
  using Scalar = typename C::Scalar;
  using Measures = DensityMeasures<C::dimension, Scalar>;
  using State = CapacityState<C::dimension, Scalar>;

  CapacitySolver(C& c, const Rho& density, const CapacityOptions& options, State& state)
      : c_(c), density_(density), options_(options), state_(state), n_(c.size()) {}

  CapacityResult solve(std::span<const Scalar> targets) {
    const Scalar target_sum = checked_target_sum(targets, n_);
    w_.resize(n_);
    for (Index i = 0; i < n_; ++i) w_[i] = options_.start_from_zero ? Scalar(0) : Scalar(c_.weight(i));
    parts_ = normalized(state_.measures.parts | capacity_parts);
    if (options_.start_from_zero && update(w_) == Update::failed)
      throw numerical_error("solve_capacities: the complex cannot be built with zero weights");
    Measures& m = state_.measures;
    if (options_.start_from_zero || m.size() != n_ || !has(m.parts, capacity_parts)) m = measure_now();
    rescale_targets(targets, target_sum, m.total_mass());
    start_linear_solver();
    restart_if_a_cell_is_empty();
    if (min_mass<Scalar>(m.mass) > 0) {
      const Outcome o = newton_stage(m, 0, target_, Scalar(options_.tolerance));
      if (o == Outcome::converged) return finish(true, "converged");
      if (o == Outcome::out_of_iterations)
        return finish(false, "no convergence in " + std::to_string(options_.max_iterations) +
                                 " Newton iterations (max relative error " + sci(double(final_error())) + ")");
    }
    if constexpr (std::is_same_v<Rho, Uniform>) {
      if (min_mass<Scalar>(m.mass) <= 0)
        return finish(false, "cell " + std::to_string(std::min_element(m.mass.begin(), m.mass.end()) - m.mass.begin()) +
                                 " has no volume even with zero weights");
      return finish(false, "the Newton line search stalled (max relative error " + sci(double(final_error())) + ")");
    } else {
      return continuation();
    }
  }

 private:
  enum class Update { failed, hidden, built };
  enum class Outcome { converged, stalled, out_of_iterations };
  struct Step {
    Scalar t, residual;  ///< damping factor taken, ‖V̄ - V‖₂ after it
  };

  /// Sets the weights and updates the complex. `trial`: a line-search trial,
  /// where a hidden site has mass 0 < ε0 and the trial fails whatever the
  /// measures say, so it is rejected before measuring them (a
  /// TrialUpdatableComplex does not even measure its cells).
  Update update(const std::vector<Scalar>& weights, bool trial = false) {
    watch_.lap();
    ++result_.diagram_updates;
    Update outcome = Update::built;
    try {
      c_.set_weights(std::span<const Scalar>(weights));
      if constexpr (TrialUpdatableComplex<C>) {
        if (!trial)
          c_.update();
        else if (!c_.update_unless_hidden())
          outcome = Update::hidden;
      } else {
        c_.update();
        if (trial && hidden_site_count(c_) > 0) outcome = Update::hidden;
      }
    } catch (const numerical_error&) {  // e.g. weights too spread for a periodic diagram
      outcome = Update::failed;
    }
    result_.timings.update += watch_.lap();
    if (outcome == Update::hidden) ++result_.trials_with_hidden_sites;
    return outcome;
  }
  void rebuild(const std::vector<Scalar>& weights, const char* what) {
    if (update(weights) == Update::failed) throw numerical_error(std::string("solve_capacities: ") + what);
  }
  Measures measure_now() {
    watch_.lap();
    auto m = measure(c_, density_, parts_);
    result_.timings.measure += watch_.lap();
    return m;
  }

  /// V̄ rescaled to sum to |Ω|^ρ exactly, after checking that it nearly does.
  void rescale_targets(std::span<const Scalar> targets, Scalar target_sum, Scalar total_mass) {
    if (!(total_mass > 0) || !std::isfinite(total_mass))
      throw invalid_input("solve_capacities: the density has no mass over the domain (|Ω|^ρ = " +
                          std::to_string(total_mass) + ")");
    if (std::abs(target_sum - total_mass) > options_.target_tolerance * total_mass)
      throw invalid_input("solve_capacities: the targets sum to " + std::to_string(target_sum) +
                          " but the domain has measure |Ω|^ρ = " + std::to_string(total_mass) +
                          " (relative difference " + std::to_string(std::abs(target_sum - total_mass) / total_mass) +
                          ", tolerance " + std::to_string(options_.target_tolerance) + ")");
    total_mass_ = total_mass;
    target_.resize(n_);
    for (Index i = 0; i < n_; ++i) target_[i] = targets[i] * (total_mass / target_sum);
  }

  void start_linear_solver() {
    SpdSolver<Scalar>& solver = state_.linear;
    using LinearSolver = CapacityOptions::LinearSolver;
    solver.set_preconditioner(options_.linear_solver == LinearSolver::multigrid ||
                                      (options_.linear_solver == LinearSolver::automatic &&
                                       n_ >= options_.multigrid_threshold)
                                  ? Preconditioner::multigrid
                                  : Preconditioner::cholesky);
    analyses0_ = solver.analyses(), factorizations0_ = solver.factorizations();
    multigrid_setups0_ = solver.multigrid_setups(), multigrid_refreshes0_ = solver.multigrid_refreshes();
    cg_iterations0_ = solver.cg_iterations();
  }

  /// A start where some cell has no mass (hidden sites, or cells in a region
  /// of zero density) falls back to zero weights, unless it is there already.
  void restart_if_a_cell_is_empty() {
    Measures& m = state_.measures;
    if (!(min_mass<Scalar>(m.mass) <= 0) || std::all_of(w_.begin(), w_.end(), [](Scalar x) { return x == 0; }))
      return;
    std::fill(w_.begin(), w_.end(), Scalar(0));
    ++result_.zero_weight_restarts;
    rebuild(w_, "the complex cannot be built with zero weights");
    m = measure_now();
  }

  /// Volumes and facet areas of the current complex: the measures of ρ = 1.
  void measure_uniform() {
    volume_.resize(n_);
    for (Index i = 0; i < n_; ++i) volume_[i] = c_.is_hidden(i) ? Scalar(0) : Scalar(c_.volume(i));
    const auto facets = c_.facets();
    area_.resize(facets.size());
    for (std::size_t k = 0; k < facets.size(); ++k) area_[k] = facets[k].area;
  }
  /// The measures of ρ made those of ρ + floor (floor = ερ̄), in place.
  void add_floor(Measures& mm, Scalar floor) {
    if (floor == 0) return;
    measure_uniform();
    for (Index i = 0; i < n_; ++i) mm.mass[i] += floor * volume_[i];
    for (std::size_t k = 0; k < area_.size(); ++k) mm.facet_mass[k] += floor * area_[k];
  }

  /// Continuation on ρ + ερ̄, ε = 1, 0.1, ..., 1e-12 (every cell has mass for
  /// ε > 0): after each stage, a plain stage on ρ from there, kept if it
  /// converges.
  CapacityResult continuation() {
    Measures& m = state_.measures;
    restart_if_a_cell_is_empty();
    measure_uniform();
    const Scalar domain_volume = std::accumulate(volume_.begin(), volume_.end(), Scalar(0));
    const Scalar mean_density = total_mass_ / domain_volume;
    for (Scalar eps = 1; eps >= Scalar(1e-12); eps /= 10) {
      ++result_.continuation_stages;
      // the targets of ρ + floor: V̄ scaled to its total |Ω|^ρ + floor |Ω|
      const Scalar floor = eps * mean_density;
      std::vector<Scalar> floored(n_);
      for (Index i = 0; i < n_; ++i) floored[i] = target_[i] * (total_mass_ + floor * domain_volume) / total_mass_;
      const Outcome o = newton_stage(m, floor, floored, std::max(Scalar(options_.tolerance), Scalar(1e-2) * eps));
      m = measure_now();  // of ρ alone
      if (o == Outcome::out_of_iterations) break;
      if (o == Outcome::stalled || min_mass<Scalar>(m.mass) <= 0) continue;
      const std::vector<Scalar> saved = w_;
      const Outcome plain = newton_stage(m, 0, target_, Scalar(options_.tolerance));
      if (plain == Outcome::converged)
        return finish(true, "converged (after " + std::to_string(result_.continuation_stages) +
                                " continuation stages on rho + eps)");
      if (plain == Outcome::out_of_iterations) break;
      w_ = saved;
      rebuild(w_, "cannot rebuild the complex at accepted weights");
      m = measure_now();
    }
    return finish(false, "no convergence: some cells cannot reach their targets (zero-density regions or a "
                         "density with disconnected support); max relative error " +
                             sci(double(final_error())));
  }

  /// A damped Newton stage on ρ + floor (floor 0: ρ itself) towards targets
  /// `tgt`, from the complex's current state: Newton steps (2.22) damped by
  /// line_search. mm holds the measures of ρ on entry, of ρ + floor on exit.
  Outcome newton_stage(Measures& mm, Scalar floor, const std::vector<Scalar>& tgt, Scalar tol) {
    add_floor(mm, floor);
    const std::span<const Scalar> target(tgt);
    // ε0 of the damping rule
    const Scalar eps0 = Scalar(0.5) * std::min(*std::min_element(tgt.begin(), tgt.end()), min_mass<Scalar>(mm.mass));
    const Scalar residual_tol =
        Scalar(options_.residual_tolerance) * std::accumulate(tgt.begin(), tgt.end(), Scalar(0)) / Scalar(n_);
    Scalar norm = residual_norm<Scalar>(mm.mass, target);
    Scalar last_step = 1;
    for (bool first_step = true;; first_step = false) {
      const Scalar err = max_relative_error<Scalar>(mm.mass, target);
      if (floor == 0) {
        result_.error_history.push_back(double(err));
        result_.residual_history.push_back(double(norm));
      }
      if (err <= tol || norm <= residual_tol) return Outcome::converged;
      if (result_.iterations >= options_.max_iterations) return Outcome::out_of_iterations;
      if (!newton_direction(mm, target, newton_forcing(tol, residual_tol, norm, err))) return Outcome::stalled;
      const std::optional<Step> step =
          line_search(mm, floor, target, eps0, norm, err, last_step, last_step < 1 || first_step);
      if (!step) {
        rebuild(w_, "cannot rebuild the complex at accepted weights");
        mm = measure_now();
        return Outcome::stalled;
      }
      norm = step->residual;
      ++result_.iterations;
      result_.step_history.push_back(double(step->t));
      last_step = step->t;
    }
  }

  /// The Newton direction δw of (2.22), ½Δ^ρ δw = V̄ - V^ρ with one weight
  /// pinned per connected component, solved to the relative residual
  /// `forcing` into step_ (cell order); w0_ <- w_, the weights it starts from.
  /// False when the system cannot be solved.
  bool newton_direction(const Measures& mm, std::span<const Scalar> tgt, Scalar forcing) {
    // Unknown k = unknown_of(number, i) (the complex's spatial numbering, when
    // it has one): every loop walks the numbered arrays in order (at 10^6
    // cells, loops that jump through them cost more than the assembly).
    watch_.lap();
    const std::span<const Index> number = sync_numbering(c_, state_);
    GaugedSystem<Scalar>& system = state_.system;
    system.assemble(c_, mm, number);
    system.rhs.resize(n_);
    parallel_entries(n_, [&](Index i) { system.rhs[unknown_of(number, i)] = tgt[i] - mm.mass[i]; });
    system.fix_gauge();
    result_.timings.assembly += watch_.lap();
    // nearby systems: CG preconditioned by the last factor, or a new one
    SpdSolver<Scalar>& solver = state_.linear;
    const double setup0 = solver.setup_seconds(), solve0 = solver.solve_seconds();
    const bool solved = solver.solve_near(system.h, system.rhs, dw_, forcing);
    watch_.lap();
    result_.timings.preconditioner += solver.setup_seconds() - setup0;
    result_.timings.solve += solver.solve_seconds() - solve0;
    if (!solved) return false;
    w0_ = w_;
    step_.resize(n_);
    parallel_entries(n_, [&](Index i) { step_[i] = dw_[unknown_of(number, i)]; });
    return true;
  }

  /// The damping of Kitagawa, Mérigot & Thibert (JEMS 2019): w = w0 + t δw
  /// for t = 1, then next_damping, until every cell keeps a mass >= ε0 and
  /// ‖V̄ - V‖₂ has decreased from `norm` by the factor (1 - t/2) (or, for t =
  /// 1, the max relative error `err` halved: at the round-off floor of the
  /// norm). In damped phases (`damped`: after a damped step, or the first of
  /// a stage) the trials beyond the first step that certainly hides a site
  /// are not even built. Empty when no trial is accepted (w_ is w0_ again,
  /// the complex not yet rebuilt).
  std::optional<Step> line_search(Measures& mm, Scalar floor, std::span<const Scalar> tgt, Scalar eps0, Scalar norm,
                                  Scalar err, Scalar last_step, bool damped) {
    watch_.lap();
    const std::span<const Scalar> direction(step_);
    using Witness = decltype(first_hiding(std::as_const(c_), direction));
    const Witness hiding = damped ? first_hiding(std::as_const(c_), direction) : Witness{};
    result_.timings.update += watch_.lap();
    Scalar t = 1;
    for (int halving = 0; halving <= options_.max_halvings; ++halving, t = next_damping(t, last_step)) {
      for (Index i = 0; i < n_; ++i) w_[i] = w0_[i] + t * step_[i];
      if (certainly_hidden(c_, hiding, t, w_)) {
        ++result_.trials_skipped;
        continue;
      }
      if (update(w_, /*trial=*/true) != Update::built) continue;
      mm = measure_now();
      add_floor(mm, floor);
      const Scalar trial = residual_norm<Scalar>(mm.mass, tgt);
      // Near the solution ‖V̄ - V^ρ‖₂ reaches the round-off of the measures
      // (at 10^6 cells, ~1e-17 per cell) while a few cells still miss the
      // relative tolerance: a full step that halves the max relative error
      // is accepted then too.
      if (min_mass<Scalar>(mm.mass) >= eps0 &&
          (trial <= (1 - t / 2) * norm || (t == 1 && max_relative_error<Scalar>(mm.mass, tgt) <= err / 2)))
        return Step{t, trial};
    }
    w_ = w0_;
    return std::nullopt;
  }

  Scalar final_error() const { return max_relative_error<Scalar>(state_.measures.mass, target_); }

  CapacityResult finish(bool ok, std::string message) {
    const SpdSolver<Scalar>& solver = state_.linear;
    result_.converged = ok;
    result_.max_relative_error = double(final_error());
    result_.symbolic_analyses = solver.analyses() - analyses0_;
    result_.factorizations = solver.factorizations() - factorizations0_;
    result_.multigrid_setups = solver.multigrid_setups() - multigrid_setups0_;
    result_.multigrid_refreshes = solver.multigrid_refreshes() - multigrid_refreshes0_;
    result_.cg_iterations = solver.cg_iterations() - cg_iterations0_;
    result_.message = std::move(message);
    if (!ok) {
      result_.message += "; error history:";
      for (double e : result_.error_history) result_.message.append(" ").append(sci(e));
    }
    result_.seconds_total = total_.lap();
    if (!ok && options_.throw_on_failure) throw numerical_error("solve_capacities: " + result_.message);
    return std::move(result_);
  }

  C& c_;
  const Rho& density_;
  const CapacityOptions& options_;
  State& state_;
  const Index n_;
  Stopwatch total_, watch_;
  CapacityResult result_;
  MeasureParts parts_ = capacity_parts;
  Scalar total_mass_ = 0;                  ///< |Ω|^ρ, as measured at the start
  std::vector<Scalar> target_;             ///< V̄, rescaled to sum to |Ω|^ρ
  std::vector<Scalar> w_, w0_, step_;      ///< the weights tried, the step's start, δw (cell order)
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> dw_;  ///< δw in the numbered unknowns
  std::vector<Scalar> volume_, area_;      ///< the uniform measures of add_floor
  int analyses0_ = 0, factorizations0_ = 0, multigrid_setups0_ = 0, multigrid_refreshes0_ = 0, cg_iterations0_ = 0;
};

}  // namespace detail

/// Solves for the weights of `c` that give cell i the mass targets[i] under
/// `density`; leaves c updated at the solution. Targets must be positive and
/// sum to |Ω|^ρ (relative tolerance options.target_tolerance). `state` carries
/// measures and the linear solver's factor between solves (CapacityState).
template <MutableComplex C, class Rho = Uniform>
  requires DensityFor<Rho, C>
CapacityResult solve_capacities(C& c, std::span<const typename C::Scalar> targets, const Rho& density,
                                const CapacityOptions& options, CapacityState<C::dimension, typename C::Scalar>& state) {
  return detail::CapacitySolver<C, Rho>(c, density, options, state).solve(targets);
}

/// The same from a fresh state (measures the current state first).
template <MutableComplex C, class Rho = Uniform>
  requires DensityFor<Rho, C>
CapacityResult solve_capacities(C& c, std::span<const typename C::Scalar> targets, const Rho& density = {},
                                const CapacityOptions& options = {}) {
  CapacityState<C::dimension, typename C::Scalar> state;
  return solve_capacities(c, targets, density, options, state);
}

/// Convenience: equal targets |Ω|^ρ / n for every cell.
template <MutableComplex C, class Rho = Uniform>
  requires DensityFor<Rho, C>
CapacityResult solve_equal_capacities(C& c, const Rho& density = {}, const CapacityOptions& options = {}) {
  using Scalar = typename C::Scalar;
  const Scalar total = measure(c, density, MeasureParts::mass).total_mass();
  std::vector<Scalar> targets(c.size(), total / Scalar(c.size()));
  return solve_capacities(c, std::span<const Scalar>(targets), density, options);
}

}  // namespace pdm

#endif  // PDM_SOLVERS_CAPACITY_HPP
