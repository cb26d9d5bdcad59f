#ifndef PDM_SOLVERS_CENTROIDAL_HPP
#define PDM_SOLVERS_CENTROIDAL_HPP
// Centroidal power diagrams (2.23-2.25, 3.4.3): sites q minimising F^ρ(q, w)
// at fixed weights, i.e. q_i = b_i^ρ, optionally alternating with the capacity
// solve (the loop of Algorithm 1, lines 3-18, without regularity breaking):
//
//   lloyd             q_i <- b_i^ρ (F^ρ decreases at fixed weights)
//   gradient_descent  q <- q - β ∇_q F^ρ, β adapted by Armijo backtracking (3.4.3)
//   newton            (Hess_q F^ρ) δq = -∇_q F^ρ with the closed-form Hessian
//                     (2.25), shifted when not positive definite, Armijo damping
//   schedule          Algorithm 1: Lloyd until ‖∇_q F‖ <= lloyd_tolerance, then
//                     gradient descent
//
// With capacities enforced, every move q0 -> q0 + t δq carries the weights
// along to first order, w0 + t δw with ½Δ^ρ δw = -D^ρ δq
// (weights_following_sites, capacity.hpp).
//
// Stopping: ‖∇_q F^ρ‖ <= gradient_tolerance · √n · m · h, with m = |Ω|^ρ / n
// the mean capacity and h = (|Ω| / n)^{1/D} the mean spacing; for ρ = 1 in 2D
// this is exactly Algorithm 1's ‖∇_q F‖ <= 0.1 √(n m³). The normalised value
// ‖∇_q F‖ / (√n m h) is about twice the RMS distance |q_i - b_i| in units of h.
#include <chrono>
#include <cmath>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "pdm/domain/halfspace.hpp"
#include "pdm/domain/visit.hpp"
#include "pdm/solvers/capacity.hpp"
#include "pdm/solvers/energy.hpp"

namespace pdm {

enum class CentroidalMethod { lloyd, gradient_descent, newton, schedule };

struct CentroidalOptions {
  CentroidalMethod method = CentroidalMethod::lloyd;
  /// Alternate every step with solve_capacities (Algorithm 1).
  bool enforce_capacities = false;
  /// Capacity targets V̄ (empty: equal, |Ω|^ρ / n); also the V̄ of F^ρ.
  std::vector<double> targets;
  /// Stop when ‖∇_q F^ρ‖ <= gradient_tolerance · √n m h (Algorithm 1: 0.1).
  double gradient_tolerance = 0.1;
  /// `schedule`: Lloyd steps until ‖∇_q F^ρ‖ <= lloyd_tolerance · √n m h (Algorithm 1: 0.2).
  double lloyd_tolerance = 0.2;
  int max_iterations = 200;
  double armijo = 1e-4;   ///< sufficient-decrease constant c1
  int max_halvings = 30;
  CapacityOptions capacity;
  /// With enforce_capacities: each move of the sites also changes the weights
  /// by the first-order change that keeps the masses (weights_following_sites),
  /// so that the next capacity solve starts near its solution. A move at
  /// fixed weights hides sites, and a solve that starts with a hidden site
  /// starts over from zero weights (stippling 10^5 points: 53 Newton steps
  /// and 2 restarts with fixed weights, 41 and 1 with this).
  bool weights_follow_sites = true;
  /// With enforce_capacities: a move (a Lloyd step or a gradient trial) that
  /// leaves at least one and at most shorten_moves_hiding · n sites without a
  /// cell is halved until it leaves none. A few hidden sites mean that the
  /// prediction failed at a few cells (at density jumps), and each would
  /// send the next capacity solve back to zero weights: about 15 Newton steps
  /// at 10^6 stippled points. A move that hides more is too large for the
  /// prediction (the first ones from random points hide ~9% of the sites);
  /// it is taken whole (measurements in docs/performance-notes.md, centroidal
  /// and Lloyd moves).
  double shorten_moves_hiding = 1e-3;
};

struct CentroidalResult {
  bool converged = false;
  int iterations = 0;                    ///< position steps taken
  SolverCounts capacity;                 ///< the capacity solves, summed (enforce_capacities)
  int shortened_moves = 0;               ///< moves halved because they hid a few sites (shorten_moves_hiding)
  std::vector<double> energy_history;    ///< F^ρ before each step, and at the end
  std::vector<double> gradient_history;  ///< ‖∇_q F^ρ‖ / (√n m h), same points
  double seconds_total = 0, seconds_capacity = 0;
  SolverTimings timings;                 ///< capacity solves and position steps together
  std::string message;
};

namespace detail {

/// Puts trial sites into the domain: wraps on a torus; false if a site left a
/// bounded domain (or touches its boundary).
template <class C, class Points>
bool place_sites(const C& c, Points& q) {
  if constexpr (ComplexWithDomain<C>) {
    return visit_domain(c.domain(), [&](const auto& d) {
      using Dom = std::decay_t<decltype(d)>;
      if constexpr (Dom::is_periodic) {
        for (auto& p : q) {
          if (!is_finite(p)) return false;
          p = d.wrap(p);
        }
      } else {
        const auto planes = d.halfspaces();
        for (const auto& p : q)
          if (site_placement(d, planes, p) != SitePlacement::inside) return false;
      }
      return true;
    });
  } else {
    for (const auto& p : q)
      if (!is_finite(p)) return false;
    return true;
  }
}

}  // namespace detail

/// Moves the sites of `c` towards a centroidal power diagram of `density`.
/// Needs the cell moments b_i^ρ (an EmbeddedComplex); CentroidalMethod::newton
/// also needs the facet covariances, which measure() computes for a complex
/// with cell simplices (SimplicialCells) and refuses otherwise.
/// `capacity` carries the last Cholesky factor of the capacity solves from the
/// caller's earlier solves into this call and out of it; on return its
/// measures are those of the final state (the parts of MeasureParts::standard,
/// MeasureParts::all for Newton), so a caller can go on without measuring.
template <MovableComplex C, class Rho = Uniform>
  requires EmbeddedComplex<C> && DensityFor<Rho, C>
CentroidalResult centroidal(C& c, const Rho& density, const CentroidalOptions& options,
                            CapacityState<C::dimension, typename C::Scalar>& capacity) {
  constexpr int D = C::dimension;
  using Scalar = typename C::Scalar;
  using Point = Vec<D, Scalar>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  detail::Stopwatch total;
  CentroidalResult result;
  const Index n = c.size();
  const bool newton = options.method == CentroidalMethod::newton;
  const MeasureParts parts = newton ? MeasureParts::all : MeasureParts::standard;

  auto m = measure(c, density, parts);
  const Scalar total_mass = m.total_mass();
  if (!(total_mass > 0)) throw invalid_input("centroidal: the density has no mass over the domain");
  std::vector<Scalar> targets(options.targets.begin(), options.targets.end());
  if (targets.empty()) targets.assign(n, total_mass / Scalar(n));
  if (Index(targets.size()) != n)
    throw invalid_input("centroidal: " + std::to_string(targets.size()) + " targets for " + std::to_string(n) +
                        " cells");
  Scalar volume = 0;
  for (Index i = 0; i < n; ++i) volume += c.is_hidden(i) ? Scalar(0) : Scalar(c.volume(i));
  const Scalar scale = std::sqrt(Scalar(n)) * (total_mass / n) * std::pow(volume / n, Scalar(1) / D);
  const std::span<const Scalar> tspan(targets);

  auto current_sites = [&]() {
    PointList<D, Scalar> q(n);
    for (Index i = 0; i < n; ++i) q[i] = c.site(i);
    return q;
  };
  // Builds the diagram at sites q (and weights w, when given; else the
  // current ones) and, with `remeasure`, its measures; false if q is not
  // admissible.
  auto move_to = [&](PointList<D, Scalar> q, bool remeasure = true, const std::vector<Scalar>* w = nullptr) {
    if (!detail::place_sites(c, q)) return false;
    detail::Stopwatch watch;
    try {
      if (w) c.set_weights(std::span<const Scalar>(*w));
      c.set_sites(std::span<const Point>(q));
      c.update();
    } catch (const invalid_input&) {  // e.g. two sites collapsed onto each other
      result.timings.update += watch.lap();
      return false;
    } catch (const numerical_error&) {
      result.timings.update += watch.lap();
      return false;
    }
    result.timings.update += watch.lap();
    if (remeasure) m = measure(c, density, parts);
    result.timings.measure += watch.lap();
    return true;
  };
  auto energy = [&]() { return capacity_energy(c, m, tspan); };
  // Whether the last move left a few sites without a cell (and should be shortened).
  auto hides_few_sites = [&]() {
    if (!options.enforce_capacities) return false;
    const Index hidden = detail::hidden_site_count(c);
    return hidden > 0 && double(hidden) <= options.shorten_moves_hiding * double(n);
  };

  // Gradient step: β = 1/(2 m) is Lloyd's step for a mean cell. Armijo tests F
  // at fixed weights only, so an unbounded step would let a descent step wreck
  // the diagram that the next capacity solve then has to repair (F grows
  // without bound when alternating): β stays within twice Lloyd's step.
  const Scalar beta_lloyd = Scalar(1) / (2 * total_mass / n);
  Scalar beta = beta_lloyd;
  bool lloyd_phase = options.method == CentroidalMethod::schedule;
  bool measured = true;  // m holds the measures of the current state
  for (;;) {
    if (options.enforce_capacities) {
      // m: the measures of the current state (after a Lloyd move: none yet);
      // on return those of the solution, with the moments the next step needs.
      detail::Stopwatch cap;
      if (measured) {
        capacity.measures = std::move(m);
      } else {
        capacity.measures = DensityMeasures<D, Scalar>{};
        capacity.measures.parts = parts;
      }
      const auto r = solve_capacities(c, tspan, density, options.capacity, capacity);
      m = std::move(capacity.measures);
      result.capacity += r;
      result.timings += r.timings;
      result.seconds_capacity += cap.lap();
    }
    measured = true;
    const Vector g = sites_gradient(c, m);
    const Scalar f = energy();
    const Scalar gnorm = g.norm() / scale;
    result.energy_history.push_back(double(f));
    result.gradient_history.push_back(double(gnorm));
    if (gnorm <= options.gradient_tolerance) {
      result.converged = true;
      result.message = "converged";
      break;
    }
    if (result.iterations >= options.max_iterations) {
      result.message = "no convergence in " + std::to_string(options.max_iterations) + " steps (normalised gradient " +
                       std::to_string(double(gnorm)) + ")";
      break;
    }
    if (lloyd_phase && gnorm <= options.lloyd_tolerance) lloyd_phase = false;
    const PointList<D, Scalar> q0 = current_sites();
    // The weights that go with a move q0 -> q0 + t δq: w0 + t δw.
    const bool follow = options.enforce_capacities && options.weights_follow_sites;
    std::vector<Scalar> w0, dw, w;
    auto prepare_weights = [&](const PointList<D, Scalar>& dq) {
      w0.resize(n);
      for (Index i = 0; i < n; ++i) w0[i] = Scalar(c.weight(i));
      detail::Stopwatch watch;
      dw = weights_following_sites(c, m, std::span<const Point>(dq), capacity);
      result.timings.prediction += watch.lap();
    };
    auto weights_at = [&](Scalar t) -> const std::vector<Scalar>* {
      if (!follow) return nullptr;
      w.resize(n);
      for (Index i = 0; i < n; ++i) w[i] = w0[i] + t * dw[i];
      return &w;
    };
    bool moved = false;
    if (options.method == CentroidalMethod::lloyd || lloyd_phase) {
      PointList<D, Scalar> q = q0;
      for (Index i = 0; i < n; ++i)
        if (m.mass[i] > 0) q[i] = m.centroid[i];  // q_i <- b_i^ρ
      if (follow) {
        PointList<D, Scalar> dq(n);
        for (Index i = 0; i < n; ++i) dq[i] = q[i] - q0[i];
        prepare_weights(dq);
      }
      // with capacities enforced, the next capacity solve measures the new
      // diagram; q0 + t (q - q0) with t = 1, 1/2, ... while it hides a few sites
      Scalar t = 1;
      for (int halving = 0; halving <= options.max_halvings; ++halving, t /= 2) {
        PointList<D, Scalar> qt = q;
        if (t != 1)
          for (Index i = 0; i < n; ++i) qt[i] = q0[i] + t * (q[i] - q0[i]);
        moved = move_to(qt, !options.enforce_capacities, weights_at(t));
        if (moved && !hides_few_sites()) break;
        result.shortened_moves += moved;
      }
      measured = !options.enforce_capacities;
    } else {
      // Descent direction: -g, or the (shifted) Newton step (2.25).
      Vector dir = -g;
      bool newton_step = false;
      if (newton) {
        detail::Stopwatch watch;
        SparseMatrix<Scalar> h = sites_hessian(c, m);
        for (Index i = 0; i < n; ++i)
          if (!(m.mass[i] > 0))
            for (int k = 0; k < D; ++k) h.coeffRef(i * D + k, i * D + k) += 1;  // zero-mass cells stay
        h.makeCompressed();
        Scalar diag = 0;
        for (Index k = 0; k < h.rows(); ++k) diag = std::max(diag, std::abs(h.coeff(k, k)));
        SpdSolver<Scalar> solver;
        SparseMatrix<Scalar> id(h.rows(), h.cols());
        id.setIdentity();
        result.timings.assembly += watch.lap();
        for (Scalar shift = 0; shift <= diag; shift = shift == 0 ? Scalar(1e-8) * diag : shift * 10) {
          const bool factorized = solver.factorize(SparseMatrix<Scalar>(h + shift * id));
          result.timings.preconditioner += watch.lap();
          if (!factorized) continue;
          const Vector step = solver.solve(-g);
          result.timings.solve += watch.lap();
          if (step.allFinite() && step.dot(g) < 0) {
            dir = step;
            newton_step = true;
            break;
          }
        }
      }
      const Scalar slope = g.dot(dir);
      if (follow) {
        PointList<D, Scalar> dq(n);
        for (Index i = 0; i < n; ++i) dq[i] = dir.template segment<D>(i * D);
        prepare_weights(dq);
      }
      Scalar t = newton_step ? Scalar(1) : beta;
      for (int halving = 0; halving <= options.max_halvings; ++halving, t /= 2) {
        PointList<D, Scalar> q = q0;
        for (Index i = 0; i < n; ++i) q[i] += t * dir.template segment<D>(i * D);
        if (!move_to(q, true, weights_at(t))) continue;
        if (hides_few_sites()) {
          ++result.shortened_moves;
          continue;
        }
        if (energy() <= f + options.armijo * t * slope) {  // Armijo
          moved = true;
          break;
        }
      }
      if (moved && !newton_step) beta = std::min(2 * t, 2 * beta_lloyd);  // adaptive step, bounded
    }
    if (!moved) {
      move_to(q0, true, follow ? &w0 : nullptr);
      result.message = "no admissible step decreases F (normalised gradient " + std::to_string(double(gnorm)) + ")";
      break;
    }
    ++result.iterations;
  }
  capacity.measures = std::move(m);  // every exit above leaves m up to date
  result.seconds_total = total.lap();
  return result;
}

/// The same with a fresh CapacityState.
template <MovableComplex C, class Rho = Uniform>
  requires EmbeddedComplex<C> && DensityFor<Rho, C>
CentroidalResult centroidal(C& c, const Rho& density = {}, const CentroidalOptions& options = {}) {
  CapacityState<C::dimension, typename C::Scalar> capacity;
  return centroidal(c, density, options, capacity);
}

/// One Lloyd step at fixed weights: q_i <- b_i^ρ (cells of zero mass stay).
template <MovableComplex C, class Rho = Uniform>
  requires EmbeddedComplex<C> && DensityFor<Rho, C>
void lloyd_step(C& c, const Rho& density = {}) {
  const auto m = measure(c, density, MeasureParts::mass | MeasureParts::moments);
  PointList<C::dimension, typename C::Scalar> q(c.size());
  for (Index i = 0; i < c.size(); ++i) q[i] = m.mass[i] > 0 ? m.centroid[i] : c.site(i);
  if (!detail::place_sites(c, q)) throw numerical_error("lloyd_step: a centroid left the domain");
  c.set_sites(std::span<const Vec<C::dimension, typename C::Scalar>>(q));
  c.update();
}

}  // namespace pdm

#endif  // PDM_SOLVERS_CENTROIDAL_HPP
