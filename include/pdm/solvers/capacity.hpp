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
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>
#include <numeric>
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

struct CapacityResult {
  bool converged = false;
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
  int trials_skipped = 0;  ///< line-search trials rejected without an update: a site certainly hidden (first_hiding)
  double max_relative_error = 0;   ///< max_i |V_i^ρ - V̄_i| / V̄_i at the end, V̄ rescaled to sum to |Ω|^ρ as measured at the start
  std::vector<double> error_history;     ///< max relative error before each step, and at the end
  std::vector<double> residual_history;  ///< ‖V̄ - V^ρ‖₂, same points
  std::vector<double> step_history;      ///< accepted damping factor t of each step
  double seconds_total = 0;
  SolverTimings timings;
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

/// Damped line searches: the witness (PowerDiagram::first_hiding) of the least
/// step along dw from c's current weights that certainly hides a site, for a
/// complex that can tell; steps beyond it are rejected without an update.
struct NoHidingWitness {
  double step = std::numeric_limits<double>::infinity();
};
template <class C, class Scalar>
auto first_hiding(const C& c, std::span<const Scalar> dw) {
  if constexpr (requires { c.first_hiding(dw); })
    return c.first_hiding(dw);
  else
    return NoHidingWitness{};
}
/// Whether the trial weights w, t along the direction of `h`, certainly hide
/// h's site (exact predicates); sets them as c's weights when it tests.
template <class C, class Witness, class Scalar>
bool certainly_hidden(C& c, const Witness& h, Scalar t, const std::vector<Scalar>& w) {
  if constexpr (requires { c.hidden_by(h); }) {
    if (!(t > h.step)) return false;
    c.set_weights(std::span<const Scalar>(w));
    return c.hidden_by(h);
  } else {
    return false;
  }
}

/// The numbering of the unknowns for c (its spatial_rank(), when it has one),
/// kept in state.numbering; a change drops the preconditioner built for the
/// old one. A spatial numbering needs no breadth-first renumbering for the
/// multigrid.
template <class C, int D, class Scalar>
std::span<const Index> sync_numbering(const C& c, CapacityState<D, Scalar>& state) {
  state.linear.set_renumbering(!requires { c.spatial_rank(); });  // no-op when unchanged
  if constexpr (requires { c.spatial_rank(); }) {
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
  auto at = [&](Index i) { return number.empty() ? i : number[std::size_t(i)]; };
  detail::GaugedSystem<Scalar>& system = state.system;
  system.assemble(c, m, number);
  system.rhs.resize(n);
  for (Index i = 0; i < n; ++i) system.rhs[at(i)] = -change[i];
  system.fix_gauge();
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> x;
  std::vector<Scalar> dw(std::size_t(n), Scalar(0));
  if (!state.linear.solve_near(system.h, system.rhs, x, tolerance)) return dw;
  for (Index i = 0; i < n; ++i) dw[i] = x[at(i)];
  return dw;
}

/// Solves for the weights of `c` that give cell i the mass targets[i] under
/// `density`; leaves c updated at the solution. Targets must be positive and
/// sum to |Ω|^ρ (relative tolerance options.target_tolerance). `state` carries
/// measures and the linear solver's factor between solves (CapacityState).
template <MutableComplex C, class Rho = Uniform>
  requires DensityFor<Rho, C>
CapacityResult solve_capacities(C& c, std::span<const typename C::Scalar> targets, const Rho& density,
                                const CapacityOptions& options, CapacityState<C::dimension, typename C::Scalar>& state) {
  using Scalar = typename C::Scalar;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  constexpr bool uniform = std::is_same_v<Rho, Uniform>;
  detail::Stopwatch total, watch;
  CapacityResult result;
  const Index n = c.size();

  // ---- targets
  if (Index(targets.size()) != n)
    throw invalid_input("solve_capacities: " + std::to_string(targets.size()) + " targets for " + std::to_string(n) +
                        " cells");
  Scalar target_sum = 0;
  for (Index i = 0; i < n; ++i) {
    if (!std::isfinite(targets[i]) || !(targets[i] > 0))
      throw invalid_input("solve_capacities: target " + std::to_string(i) + " is " + std::to_string(targets[i]) +
                          "; targets must be positive and finite");
    target_sum += targets[i];
  }

  std::vector<Scalar> w(n);
  for (Index i = 0; i < n; ++i) w[i] = options.start_from_zero ? Scalar(0) : Scalar(c.weight(i));
  // An update of the complex; `trial`: a line-search trial, where a hidden
  // site has mass 0 < eps0 and the trial fails whatever the measures say, so
  // it is rejected before measuring them (and a complex with
  // update_unless_hidden() does not even measure its cells).
  enum class Update { failed, hidden, built };
  auto update = [&](const std::vector<Scalar>& weights, bool trial = false) {
    watch.lap();
    ++result.diagram_updates;
    Update outcome = Update::built;
    try {
      c.set_weights(std::span<const Scalar>(weights));
      if constexpr (requires { { c.update_unless_hidden() } -> std::same_as<bool>; }) {
        if (!trial)
          c.update();
        else if (!c.update_unless_hidden())
          outcome = Update::hidden;
      } else {
        c.update();
        if (trial && detail::hidden_site_count(c) > 0) outcome = Update::hidden;
      }
    } catch (const numerical_error&) {  // e.g. weights too spread for a periodic diagram
      outcome = Update::failed;
    }
    result.timings.update += watch.lap();
    if (outcome == Update::hidden) ++result.trials_with_hidden_sites;
    return outcome;
  };
  const MeasureParts parts = normalized(state.measures.parts | capacity_parts);
  auto measure_now = [&]() {
    watch.lap();
    auto mm = measure(c, density, parts);
    result.timings.measure += watch.lap();
    return mm;
  };
  if (options.start_from_zero && update(w) == Update::failed)
    throw numerical_error("solve_capacities: the complex cannot be built with zero weights");
  auto& m = state.measures;
  if (options.start_from_zero || m.size() != n || !has(m.parts, capacity_parts)) m = measure_now();

  const Scalar total_mass = m.total_mass();
  if (!(total_mass > 0) || !std::isfinite(total_mass))
    throw invalid_input("solve_capacities: the density has no mass over the domain (|Ω|^ρ = " +
                        std::to_string(total_mass) + ")");
  if (std::abs(target_sum - total_mass) > options.target_tolerance * total_mass)
    throw invalid_input("solve_capacities: the targets sum to " + std::to_string(target_sum) +
                        " but the domain has measure |Ω|^ρ = " + std::to_string(total_mass) +
                        " (relative difference " + std::to_string(std::abs(target_sum - total_mass) / total_mass) +
                        ", tolerance " + std::to_string(options.target_tolerance) + ")");
  std::vector<Scalar> target(n);
  for (Index i = 0; i < n; ++i) target[i] = targets[i] * (total_mass / target_sum);

  // Uniform measures of the current complex, for the ρ + ερ̄ continuation.
  std::vector<Scalar> volume, area;
  Scalar domain_volume = 0;
  auto uniform_parts = [&]() {
    volume.resize(n);
    for (Index i = 0; i < n; ++i) volume[i] = c.is_hidden(i) ? Scalar(0) : Scalar(c.volume(i));
    const auto facets = c.facets();
    area.resize(facets.size());
    for (std::size_t k = 0; k < facets.size(); ++k) area[k] = facets[k].area;
  };

  SpdSolver<Scalar>& solver = state.linear;
  using LinearSolver = CapacityOptions::LinearSolver;
  solver.set_preconditioner(options.linear_solver == LinearSolver::multigrid ||
                                    (options.linear_solver == LinearSolver::automatic && n >= options.multigrid_threshold)
                                ? Preconditioner::multigrid
                                : Preconditioner::cholesky);
  const int analyses0 = solver.analyses(), factorizations0 = solver.factorizations(),
            multigrid_setups0 = solver.multigrid_setups(), multigrid_refreshes0 = solver.multigrid_refreshes(),
            cg_iterations0 = solver.cg_iterations();
  // The Newton system and its work arrays, their storage reused from step to step.
  detail::GaugedSystem<Scalar>& system = state.system;
  Vector dw;
  std::vector<Scalar> w0(n), step(n);
  auto max_error = [&](std::span<const Scalar> mass, std::span<const Scalar> tgt) {
    Scalar e = 0;
    for (Index i = 0; i < n; ++i) e = std::max(e, std::abs(mass[i] - tgt[i]) / tgt[i]);
    return e;
  };
  auto residual_norm = [&](std::span<const Scalar> mass, std::span<const Scalar> tgt) {
    Scalar s = 0;
    for (Index i = 0; i < n; ++i) s += (tgt[i] - mass[i]) * (tgt[i] - mass[i]);
    return std::sqrt(s);
  };
  auto min_mass = [&](std::span<const Scalar> mass) { return *std::min_element(mass.begin(), mass.end()); };

  // Measures of ρ + floor (floor = ερ̄), in place.
  auto add_floor = [&](DensityMeasures<C::dimension, Scalar>& mm, Scalar floor) {
    if (floor == 0) return;
    uniform_parts();
    for (Index i = 0; i < n; ++i) mm.mass[i] += floor * volume[i];
    for (std::size_t k = 0; k < area.size(); ++k) mm.facet_mass[k] += floor * area[k];
  };

  enum class Outcome { converged, stalled, out_of_iterations };
  // Damped Newton on ρ + floor from the complex's current state; mm holds the
  // measures of ρ on entry, of ρ + floor on exit.
  auto newton = [&](DensityMeasures<C::dimension, Scalar>& mm, Scalar floor, Scalar tol) -> Outcome {
    std::vector<Scalar> tgt = target;
    if (floor != 0) {
      for (Index i = 0; i < n; ++i) tgt[i] = target[i] * (total_mass + floor * domain_volume) / total_mass;
    }
    add_floor(mm, floor);
    const Scalar eps0 = Scalar(0.5) * std::min(*std::min_element(tgt.begin(), tgt.end()), min_mass(mm.mass));
    const Scalar residual_tol =
        Scalar(options.residual_tolerance) * std::accumulate(tgt.begin(), tgt.end(), Scalar(0)) / Scalar(n);
    Scalar norm = residual_norm(mm.mass, tgt);
    Scalar last_step = 1;
    bool first_step = true;
    for (;;) {
      const Scalar err = max_error(mm.mass, tgt);
      if (floor == 0) {
        result.error_history.push_back(double(err));
        result.residual_history.push_back(double(norm));
      }
      if (err <= tol || norm <= residual_tol) return Outcome::converged;
      if (result.iterations >= options.max_iterations) return Outcome::out_of_iterations;
      // (2.22) ½Δ^ρ δw = V̄ - V^ρ, one weight pinned per component; cell i
      // is unknown at(i) (the complex's spatial numbering, when it has one).
      // Unknown k = at(i) from here on: every loop walks the numbered arrays in
      // order (at 10^6 cells, loops that jump through them cost more than the
      // assembly).
      watch.lap();
      const std::span<const Index> number = detail::sync_numbering(c, state);
      auto at = [&](Index i) { return number.empty() ? i : number[std::size_t(i)]; };
      system.assemble(c, mm, number);
      system.rhs.resize(n);
      detail::parallel_entries(n, [&](Index i) { system.rhs[at(i)] = tgt[i] - mm.mass[i]; });
      system.fix_gauge();
      result.timings.assembly += watch.lap();
      // Nearby systems: CG preconditioned by the last factor, or a new one.
      // Inexact Newton: a relative linear residual of 1% of the capacity
      // tolerance (relative, or of residual_tol against ‖V̄ - V^ρ‖; between
      // 1e-10 and 1e-4) costs no Newton steps; far from the solution, 1% of
      // the current max relative error (at most 1e-4) keeps the convergence
      // quadratic (Eisenstat & Walker, SISC 17, 1996) for fewer CG
      // iterations. (10% and 1e-2 cost 10 Newton steps instead of 6 at 10^6.)
      const double setup0 = solver.setup_seconds(), solve0 = solver.solve_seconds();
      const Scalar final_forcing =
          std::clamp(Scalar(1e-2) * std::max(tol, residual_tol > 0 ? residual_tol / norm : Scalar(0)), Scalar(1e-10),
                     Scalar(1e-4));
      const Scalar forcing = std::max(final_forcing, std::min(Scalar(1e-4), Scalar(1e-2) * err));
      const bool solved = solver.solve_near(system.h, system.rhs, dw, forcing);
      watch.lap();
      result.timings.preconditioner += solver.setup_seconds() - setup0;
      result.timings.solve += solver.solve_seconds() - solve0;
      if (!solved) return Outcome::stalled;
      // Kitagawa-Mérigot-Thibert damping.
      w0 = w;
      detail::parallel_entries(n, [&](Index i) { step[i] = dw[at(i)]; });
      Scalar t = 1;
      bool accepted = false;
      // In damped phases (the last step, or the first of a solve), the trials
      // beyond the first step that certainly hides a site are not even built.
      watch.lap();
      const std::span<const Scalar> direction(step);
      using Witness = decltype(detail::first_hiding(std::as_const(c), direction));
      const Witness hiding =
          last_step < 1 || first_step ? detail::first_hiding(std::as_const(c), direction) : Witness{};
      first_step = false;
      result.timings.update += watch.lap();
      // after a full step fails, the halving jumps to 4 times the last step
      auto next_t = [&](Scalar x) { return x == 1 && 4 * last_step < Scalar(0.5) ? 4 * last_step : x / 2; };
      for (int halving = 0; halving <= options.max_halvings; ++halving, t = next_t(t)) {
        for (Index i = 0; i < n; ++i) w[i] = w0[i] + t * step[i];
        if (detail::certainly_hidden(c, hiding, t, w)) {
          ++result.trials_skipped;
          continue;
        }
        if (update(w, /*trial=*/true) != Update::built) continue;
        mm = measure_now();
        add_floor(mm, floor);
        const Scalar trial = residual_norm(mm.mass, tgt);
        // Near the solution ‖V̄ - V^ρ‖₂ reaches the round-off of the measures
        // (at 10^6 cells, ~1e-17 per cell) while a few cells still miss the
        // relative tolerance: a full step that halves the max relative error
        // is accepted then too.
        if (min_mass(mm.mass) >= eps0 &&
            (trial <= (1 - t / 2) * norm || (t == 1 && max_error(mm.mass, tgt) <= err / 2))) {
          norm = trial;
          accepted = true;
          break;
        }
      }
      if (!accepted) {
        w = w0;
        if (update(w) == Update::failed) throw numerical_error("solve_capacities: cannot rebuild the complex at accepted weights");
        mm = measure_now();
        return Outcome::stalled;
      }
      ++result.iterations;
      result.step_history.push_back(double(t));
      last_step = t;
    }
    return Outcome::converged;
  };
  // The measures of ρ alone at the current state, after a stage on ρ + floor.
  auto remeasure = [&]() { m = measure_now(); };

  auto finish = [&](bool ok, std::string message) {
    result.converged = ok;
    result.max_relative_error = double(max_error(m.mass, target));
    result.symbolic_analyses = solver.analyses() - analyses0;
    result.factorizations = solver.factorizations() - factorizations0;
    result.multigrid_setups = solver.multigrid_setups() - multigrid_setups0;
    result.multigrid_refreshes = solver.multigrid_refreshes() - multigrid_refreshes0;
    result.cg_iterations = solver.cg_iterations() - cg_iterations0;
    result.message = std::move(message);
    if (!ok) {
      result.message += "; error history:";
      for (double e : result.error_history) result.message.append(" ").append(detail::sci(e));
    }
    result.seconds_total = total.lap();
    if (!ok && options.throw_on_failure) throw numerical_error("solve_capacities: " + result.message);
    return result;
  };

  // ---- a start where every cell has mass
  if (min_mass(m.mass) <= 0) {
    const bool zero = std::all_of(w.begin(), w.end(), [](Scalar x) { return x == 0; });
    if (!zero) {
      std::fill(w.begin(), w.end(), Scalar(0));
      ++result.zero_weight_restarts;
      if (update(w) == Update::failed) throw numerical_error("solve_capacities: the complex cannot be built with zero weights");
      m = measure_now();
    }
  }
  if (min_mass(m.mass) > 0) {
    const Outcome o = newton(m, 0, Scalar(options.tolerance));
    if (o == Outcome::converged) return finish(true, "converged");
    if (o == Outcome::out_of_iterations)
      return finish(false, "no convergence in " + std::to_string(options.max_iterations) +
                               " Newton iterations (max relative error " +
                               detail::sci(double(max_error(m.mass, target))) + ")");
  }
  if constexpr (uniform) {
    if (min_mass(m.mass) <= 0)
      return finish(false, "cell " + std::to_string(std::min_element(m.mass.begin(), m.mass.end()) - m.mass.begin()) +
                               " has no volume even with zero weights");
    return finish(false, "the Newton line search stalled (max relative error " +
                             detail::sci(double(max_error(m.mass, target))) + ")");
  } else {
    // ---- continuation on ρ + ερ̄: every cell has mass for ε > 0.
    if (std::any_of(w.begin(), w.end(), [](Scalar x) { return x != 0; }) && min_mass(m.mass) <= 0) {
      std::fill(w.begin(), w.end(), Scalar(0));
      ++result.zero_weight_restarts;
      if (update(w) == Update::failed) throw numerical_error("solve_capacities: the complex cannot be built with zero weights");
      m = measure_now();
    }
    uniform_parts();
    domain_volume = std::accumulate(volume.begin(), volume.end(), Scalar(0));
    const Scalar mean_density = total_mass / domain_volume;
    for (Scalar eps = 1; eps >= Scalar(1e-12); eps /= 10) {
      ++result.continuation_stages;
      std::vector<Scalar> saved = w;
      const Outcome o = newton(m, eps * mean_density, std::max(Scalar(options.tolerance), Scalar(1e-2) * eps));
      remeasure();
      if (o == Outcome::out_of_iterations) break;
      if (o == Outcome::stalled) continue;
      if (min_mass(m.mass) <= 0) continue;
      saved = w;
      const Outcome plain = newton(m, 0, Scalar(options.tolerance));
      if (plain == Outcome::converged) return finish(true, "converged (after " +
                                                               std::to_string(result.continuation_stages) +
                                                               " continuation stages on rho + eps)");
      if (plain == Outcome::out_of_iterations) break;
      w = saved;
      if (update(w) == Update::failed) throw numerical_error("solve_capacities: cannot rebuild the complex at accepted weights");
      remeasure();
    }
    return finish(false, "no convergence: some cells cannot reach their targets (zero-density regions or a "
                         "density with disconnected support); max relative error " +
                             detail::sci(double(max_error(m.mass, target))));
  }
}

namespace detail {
/// Adds the counts of one capacity solve to a caller's totals (the
/// capacity_* fields of CentroidalResult and BlueNoiseResult); the caller
/// adds the seconds it attributes to the solve.
template <class Totals>
void add_capacity_counts(Totals& t, const CapacityResult& r) {
  t.capacity_iterations += r.iterations;
  t.factorizations += r.factorizations;
  t.cg_iterations += r.cg_iterations;
  t.capacity_restarts += r.zero_weight_restarts;
  t.capacity_trials_with_hidden_sites += r.trials_with_hidden_sites;
  t.capacity_trials_skipped += r.trials_skipped;
  t.timings += r.timings;
}
}  // namespace detail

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
