#ifndef PDM_SAMPLING_BLUE_NOISE_HPP
#define PDM_SAMPLING_BLUE_NOISE_HPP
// Blue-noise sampling through optimal transport (Ch. 3, Algorithm 1), as an
// instantiation of the generic pieces: PowerDiagram<D>, solve_capacities and
// centroidal (schedule: Lloyd, then Armijo gradient descent, each alternating
// with the capacity solve) for any density model, then regularity detection
// and breaking (3.4.6) and restart.
//
// Thresholds (Algorithm 1, with m = |Ω|^ρ / n and h = (|Ω|/n)^{1/D}):
//   capacities  ‖∇_w F^ρ‖ = ‖V^ρ - m‖₂ <= 0.1 m in the inner solves
//               (CapacityOptions::residual_tolerance); before each regularity
//               test, one more solve to the stronger max_i |V_i^ρ - m| / m <=
//               0.1 / √n, so that the test's second moments are those of
//               accurate capacities (with the 2-norm alone it misses aliased
//               points: 789 valence-6 cells of 1024 were left once);
//   Lloyd       ‖∇_q F^ρ‖ <= 0.03 √n m h, then gradient descent to 0.015 √n m h
//               (for ρ = 1 in 2D, √n m h = √(n m³)). The thesis writes 0.2 and
//               0.1, reports ~5 Lloyd + ~10 descent steps and δ_X ∈ [0.71, 0.76];
//               with these units a capacity-constrained random start meets 0.2
//               after one Lloyd step and 0.1 after two or three, leaving
//               δ_X ≈ 0.57–0.64 for 1024 points (measured). 0.02 and 0.01
//               went too deep: hexagonal patches (valence-6 share 0.72, radial
//               peak 4.8 over seeds 1–12 at 1024 points, BNOT's sets 0.63–0.66
//               and 3.6–4.1); 0.03 and 0.015 stop at BNOT's shallower extrema
//               (0.66, 3.9, δ_X ∈ [0.76, 0.81]; docs/benchmarks.md, BNOT);
//   regularity  r_i < τ_i = regularity_threshold · m s_i² / n, the authors'
//               normalization of the thesis' τ = 0.25 m² (see regularity.hpp);
//   end         one more capacity solve to final_tolerance (max relative).
// Jitter (3.4.6): each aliased point and its neighbours move by a Gaussian of
// standard deviation jitter · s_i, at most s_i, with s_i = (m / ρ(q_i))^{1/D}
// the local spacing (the thesis' variance 1/ρ and maximum √m, in pixel units
// where ρ <= 1, made scale-free); 1% of the aliased points (at least one) are
// relocated to fresh samples of ρ.
#include <chrono>
#include <functional>
#include <random>
#include <string>

#include "pdm/density/uniform.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/sampling/initial_points.hpp"
#include "pdm/sampling/regularity.hpp"
#include "pdm/solvers/centroidal.hpp"

namespace pdm {

struct BlueNoiseProgress {
  int round = 0;                 ///< optimisation rounds (restarts + 1)
  int position_steps = 0;        ///< Lloyd + gradient steps so far
  double gradient = 0;           ///< ‖∇_q F^ρ‖ / (√n m h) at the end of the round
  Index aliased = 0;             ///< aliased points found after the round
  double capacity_error = 0;     ///< max_i |V_i^ρ - m| / m of the diagram the regularity test measured
  double seconds = 0;
};

struct BlueNoiseOptions {
  std::uint64_t seed = 1;
  double capacity_tolerance = 0.1;    ///< inner solves: ‖∇_w F‖₂ <= this · m (Algorithm 1)
  double lloyd_tolerance = 0.03;      ///< Lloyd until ‖∇_q F‖ <= this · √n m h
  double gradient_tolerance = 0.015;  ///< gradient descent until <= this · √n m h
  double regularity_threshold = 0.25;  ///< c in τ_i = c m s_i² / n (regularity.hpp; thesis: τ = 0.25 m²)
  double jitter = 1.0 / 3;            ///< Gaussian deviation, in local spacings
  double relocate_fraction = 0.01;
  int max_restarts = 6;
  int max_iterations = 300;           ///< position steps per round
  double final_tolerance = 1e-10;     ///< max relative capacity error at the end
  std::function<void(const BlueNoiseProgress&)> progress;
};

template <int D>
struct BlueNoiseResult {
  PointList<D> points;
  std::vector<double> weights;
  int rounds = 0;
  int position_steps = 0;
  SolverCounts capacity;           ///< every capacity solve (in centroidal and on its own), summed
  int shortened_moves = 0;         ///< moves of the sites halved because they hid a few sites
  double seconds_capacity = 0;     ///< time in capacity solves (the rest: position steps, regularity)
  SolverTimings timings;           ///< where the solves' time went (capacity solves and position steps)
  std::vector<Index> aliased_per_round;
  double max_relative_error = 0;   ///< max_i |V_i^ρ - m| / m at the end
  bool converged = false;          ///< gradient criterion met in the last round
  double seconds = 0;
  std::string message;
};

/// Runs Algorithm 1 from the sites of `pd` (Algorithm 1 line 3 onwards). For
/// power diagrams: the jitter and the relocation of aliased points use the
/// diagram's domain and sites.
template <int D, class Traits, class Rho>
BlueNoiseResult<D> blue_noise(PowerDiagram<D, Traits>& pd, const Rho& density, const BlueNoiseOptions& o = {}) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const Index n = pd.size();
  BlueNoiseResult<D> result;
  std::mt19937_64 rng(o.seed ^ 0x9e3779b97f4a7c15ull);
  std::normal_distribution<double> gauss(0, 1);
  std::uniform_int_distribution<Index> pick(0, std::numeric_limits<Index>::max());

  const double total_mass = measure(pd, density, MeasureParts::mass).total_mass();
  if (!(total_mass > 0)) throw invalid_input("blue_noise: the density has no mass over the domain");
  const double m = total_mass / double(n);

  CentroidalOptions co;
  co.method = CentroidalMethod::schedule;
  co.enforce_capacities = true;
  co.gradient_tolerance = o.gradient_tolerance;
  co.lloyd_tolerance = o.lloyd_tolerance;
  co.max_iterations = o.max_iterations;
  co.capacity.residual_tolerance = o.capacity_tolerance;
  // max-norm form of the same bound: implies the 2-norm one, so it stops
  // nothing earlier, but sets the inexact Newton steps' linear tolerance
  co.capacity.tolerance = o.capacity_tolerance / std::sqrt(double(n));
  co.capacity.throw_on_failure = true;
  // The targets are equal shares of |Ω|^ρ, whatever it measures on the
  // current diagram: a quadrature density's total (FunctionDensity) changes a
  // little from diagram to diagram, and the solver rescales the targets to it.
  co.capacity.target_tolerance = std::numeric_limits<double>::infinity();
  CapacityOptions strict = co.capacity;  // before the regularity tests
  strict.residual_tolerance = 0;
  const std::vector<double> targets(n, m);

  // One state for every capacity solve: each round starts from the last
  // factor, and the measures of a round's end serve the regularity test and
  // the final solve.
  CapacityState<D, double> capacity;
  auto count = [&](const CapacityResult& r) {
    result.capacity += r;
    result.timings += r.timings;
    result.seconds_capacity += r.seconds_total;
  };
  for (int round = 0;; ++round) {
    const auto cr = centroidal(pd, density, co, capacity);
    result.rounds = round + 1;
    result.position_steps += cr.iterations;
    result.capacity += cr.capacity;
    result.shortened_moves += cr.shortened_moves;
    result.seconds_capacity += cr.seconds_capacity;
    result.timings += cr.timings;
    result.converged = cr.converged;
    result.message = cr.message;
    const auto sr = solve_capacities(pd, std::span<const double>(targets), density, strict, capacity);
    count(sr);
    // Regularity detection (3.4.6) on the local transport costs T_i.
    const auto scores = regularity_scores(pd, std::span<const double>(capacity.measures.second_moment));
    const auto tau = regularity_thresholds(pd, density, m, o.regularity_threshold);
    const auto aliased = aliased_sites(pd, std::span<const double>(scores), std::span<const double>(tau));
    result.aliased_per_round.push_back(Index(aliased.size()));
    if (o.progress)
      o.progress({round + 1, result.position_steps, cr.gradient_history.empty() ? 0.0 : cr.gradient_history.back(),
                  Index(aliased.size()), sr.max_relative_error,
                  std::chrono::duration<double>(clock::now() - t0).count()});
    if (aliased.empty() || round >= o.max_restarts) break;

    // Jitter aliased points and their immediate neighbours.
    std::vector<char> jitter(n, 0);
    for (Index i : aliased) jitter[i] = 1;
    for (const auto& f : pd.facets())
      if (f.area > 0 && (std::binary_search(aliased.begin(), aliased.end(), f.i) ||
                         std::binary_search(aliased.begin(), aliased.end(), f.j)))
        jitter[f.i] = jitter[f.j] = 1;
    PointList<D> q(pd.sites().begin(), pd.sites().end());
    const double h_mean = std::pow(pd.domain_volume() / double(n), 1.0 / D);
    for (Index i = 0; i < n; ++i) {
      if (!jitter[i]) continue;
      const double rho = double(density.value(q[i]));
      const double s = rho > 0 ? std::pow(m / rho, 1.0 / D) : h_mean;
      for (int attempt = 0; attempt < 20; ++attempt) {
        Vec<D> d;
        for (int k = 0; k < D; ++k) d[k] = gauss(rng) * o.jitter * s;
        if (d.norm() > s) d *= s / d.norm();
        PointList<D> trial{Vec<D>(q[i] + d)};
        if (detail::place_sites(pd, trial)) {
          q[i] = trial[0];
          break;
        }
      }
    }
    // Relocate 1% of the aliased points to fresh samples of ρ.
    const Index relocate = std::max<Index>(1, Index(std::llround(o.relocate_fraction * double(aliased.size()))));
    const auto fresh = initial_points<D>(pd.domain(), density, relocate, o.seed + 7919u * std::uint64_t(round + 1));
    for (Index k = 0; k < relocate; ++k) q[aliased[pick(rng) % Index(aliased.size())]] = fresh[k];
    pd.set_sites(std::span<const Vec<D>>(q));
    pd.update();
  }
  // Final capacity enforcement to high accuracy.
  CapacityOptions fin;
  fin.tolerance = o.final_tolerance;
  fin.target_tolerance = co.capacity.target_tolerance;
  const auto fr = solve_capacities(pd, std::span<const double>(targets), density, fin, capacity);
  count(fr);
  result.max_relative_error = fr.max_relative_error;
  result.points.assign(pd.sites().begin(), pd.sites().end());
  result.weights.assign(pd.weights().begin(), pd.weights().end());
  result.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return result;
}

/// Algorithm 1 from scratch: n points drawn from ρ in `domain` (seeded).
template <int D, class Rho>
BlueNoiseResult<D> blue_noise(const AnyDomain<D>& domain, const Rho& density, Index n, const BlueNoiseOptions& o = {}) {
  if (n <= 0) throw invalid_input("blue_noise: the number of points must be positive, got " + std::to_string(n));
  const auto q = initial_points<D>(domain, density, n, o.seed);
  PowerDiagram<D> pd(domain, q);
  return blue_noise(pd, density, o);
}

}  // namespace pdm

#endif  // PDM_SAMPLING_BLUE_NOISE_HPP
