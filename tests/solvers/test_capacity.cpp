// solve_capacities (2.22): convergence to 1e-10 checked on the complex itself,
// quadratic convergence (iteration counts recorded as test properties),
// 1:100 target ratios, periodic and convex domains, 3D and 4D, hidden-site
// starts, and rejection of inconsistent targets.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/capacity.hpp"
#include "support/solvers_fixtures.hpp"

using pdm::Index;

namespace {

template <int D>
double domain_measure(const pdm::PowerDiagram<D>& pd) {
  double s = 0;
  for (Index i = 0; i < pd.size(); ++i) s += pd.volume(i);
  return s;
}

template <int D>
double max_relative_error(const pdm::PowerDiagram<D>& pd, const std::vector<double>& targets) {
  double e = 0;
  for (Index i = 0; i < pd.size(); ++i) e = std::max(e, std::abs(pd.volume(i) - targets[i]) / targets[i]);
  return e;
}
/// The error the solver reports: against the targets rescaled to sum to the
/// measure of Ω as measured at the start, Σ V_i of `start` (it differs from
/// |Ω| and from the final Σ V_i by the round-off of the measures).
template <int D>
double reported_error(const pdm::PowerDiagram<D>& pd, const std::vector<double>& targets,
                      const pdm::PowerDiagram<D>& start) {
  double volume = 0, target = 0;
  for (Index i = 0; i < start.size(); ++i) volume += start.volume(i), target += targets[i];
  std::vector<double> rescaled(targets);
  for (double& t : rescaled) t *= volume / target;
  return max_relative_error(pd, rescaled);
}

std::vector<double> ratio_targets(int n, double ratio, double total, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> t(n);
  for (auto& x : t) x = std::exp(std::log(ratio) * u(rng));  // log-uniform in [1, ratio]
  t[0] = 1;
  t[1] = ratio;
  double s = 0;
  for (double x : t) s += x;
  for (auto& x : t) x *= total / s;
  return t;
}

/// Quadratic convergence: once the error is below 1e-2 and the full step is
/// taken, e_{k+1} <= K e_k^2 with a modest K. Steps landing below 1e-10 are
/// not checked: there the round-off of the cell measures (~1e-12 relative for
/// the smallest cells) decides e_{k+1}, not the method.
void expect_quadratic_tail(const pdm::CapacityResult& r) {
  const auto& e = r.error_history;
  int checked = 0;
  for (std::size_t k = 0; k + 1 < e.size(); ++k) {
    if (e[k] > 1e-2 || e[k + 1] < 1e-10 || r.step_history[k] != 1.0) continue;
    EXPECT_LT(e[k + 1], 50 * e[k] * e[k]) << "step " << k << ": " << e[k] << " -> " << e[k + 1];
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

/// Every accepted step meets the Kitagawa-Mérigot-Thibert decrease,
/// ‖V̄ - V‖ <= (1 - t/2) ‖V̄ - V‖ before it, or is a full step that halves the
/// max relative error, whichever order the line search tried its steps in.
void expect_damping_rule(const pdm::CapacityResult& r) {
  ASSERT_EQ(r.residual_history.size(), r.step_history.size() + 1);
  for (std::size_t k = 0; k < r.step_history.size(); ++k) {
    const double t = r.step_history[k];
    EXPECT_TRUE(r.residual_history[k + 1] <= (1 - t / 2) * r.residual_history[k] ||
                (t == 1 && r.error_history[k + 1] <= r.error_history[k] / 2))
        << "step " << k << ": t = " << t << ", residual " << r.residual_history[k] << " -> "
        << r.residual_history[k + 1];
  }
}

std::string history(const pdm::CapacityResult& r) {
  std::string s;
  for (double e : r.error_history) s += std::to_string(e) + " ";
  return s;
}

}  // namespace

TEST(Capacity, EqualTargets2DFromZeroWeightsQuadratically) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(3000, 1));
  const pdm::PowerDiagram<2> start(pdm::Box<2>(), pdm_test::random_sites<2>(3000, 1));
  const std::vector<double> targets(pd.size(), 1.0 / pd.size());
  const auto r = pdm::solve_capacities(pd, std::span<const double>(targets));
  EXPECT_TRUE(r.converged);
  EXPECT_LE(max_relative_error(pd, targets), 1e-10);  // on the complex itself
  EXPECT_NEAR(r.max_relative_error, reported_error(pd, targets, start), 1e-15);
  EXPECT_LE(r.iterations, 8) << history(r);
  expect_quadratic_tail(r);
  expect_damping_rule(r);
  RecordProperty("newton_iterations", r.iterations);
  RecordProperty("error_history", history(r));
  EXPECT_EQ(r.error_history.size(), std::size_t(r.iterations + 1));
  EXPECT_GT(r.seconds_total, 0);
}

TEST(Capacity, OneToTenAndOneToHundredTargets) {
  for (double ratio : {10.0, 100.0}) {
    pdm::PowerDiagram<2> pd(pdm::Box<2>(pdm::Vec<2>(0, 0), pdm::Vec<2>(2, 1)), [] {
      auto q = pdm_test::random_sites<2>(1500, 2);
      for (auto& p : q) p[0] *= 2;
      return q;
    }());
    const auto targets = ratio_targets(1500, ratio, 2.0, 3);
    const auto r = pdm::solve_capacities(pd, std::span<const double>(targets));
    EXPECT_TRUE(r.converged);
    EXPECT_LE(max_relative_error(pd, targets), 1e-10) << "ratio " << ratio;
    expect_quadratic_tail(r);
    expect_damping_rule(r);
    RecordProperty(ratio == 10 ? "iterations_1_to_10" : "iterations_1_to_100", r.iterations);
    // Trials rejected because a site lost its cell are a subset of the
    // rejected trials; at 1:100 the line search meets some.
    EXPECT_LE(r.trials_with_hidden_sites, r.diagram_updates - r.iterations);
    if (ratio == 100) {
      EXPECT_GT(r.trials_with_hidden_sites + r.trials_skipped, 0) << history(r);
    }
    if (ratio == 10) {
      EXPECT_LE(r.iterations, 10) << history(r);
    }
  }
}

/// A power diagram whose line searches cannot skip a trial: without the
/// HidingWitness hook, solve_capacities builds every one. (Both members go:
/// a type with only one of them is not a Complex.)
struct DiagramBuildingEveryTrial : pdm::PowerDiagram<2> {
  using pdm::PowerDiagram<2>::PowerDiagram;
  template <class... A>
  void first_hiding(A&&...) const = delete;
  template <class... A>
  void hidden_by(A&&...) const = delete;
};
static_assert(pdm::MutableComplex<DiagramBuildingEveryTrial> && !pdm::HidingWitness<DiagramBuildingEveryTrial>);

// The trials skipped unbuilt (PowerDiagram::first_hiding) are trials that
// would have hidden a site: the same steps, the same weights, and each
// skipped trial is one update fewer and one hidden trial fewer.
TEST(Capacity, SkippedTrialsAreTrialsThatHideASite) {
  const auto sites = [] {
    auto q = pdm_test::random_sites<2>(1500, 2);
    for (auto& p : q) p[0] *= 2;
    return q;
  }();
  const pdm::Box<2> box(pdm::Vec<2>(0, 0), pdm::Vec<2>(2, 1));
  const auto targets = ratio_targets(1500, 100, 2.0, 3);
  pdm::PowerDiagram<2> skipping(box, sites);
  DiagramBuildingEveryTrial building(box, sites);
  const auto a = pdm::solve_capacities(skipping, std::span<const double>(targets));
  const auto b = pdm::solve_capacities(building, std::span<const double>(targets));
  ASSERT_TRUE(a.converged);
  ASSERT_TRUE(b.converged);
  EXPECT_GT(a.trials_skipped, 0);
  EXPECT_EQ(b.trials_skipped, 0);
  EXPECT_EQ(a.step_history, b.step_history);
  EXPECT_EQ(a.trials_with_hidden_sites + a.trials_skipped, b.trials_with_hidden_sites);
  EXPECT_EQ(a.diagram_updates + a.trials_skipped, b.diagram_updates);
  for (Index i = 0; i < skipping.size(); ++i) EXPECT_NEAR(skipping.weight(i), building.weight(i), 1e-12) << i;
}

/// The same solve with the Newton systems preconditioned by multigrid and by
/// Cholesky factors: both converge quadratically to the same weights (up to
/// the additive gauge), the multigrid one without any factorization.
template <int D, class Rho>
void expect_multigrid_matches_cholesky(const auto& domain, int n, const Rho& rho) {
  const auto sites = pdm_test::random_sites<D>(n, 31);
  pdm::PowerDiagram<D> probe(domain, sites);
  const double total = pdm::measure(probe, rho, pdm::MeasureParts::mass).total_mass();
  const auto targets = ratio_targets(n, 10, total, 32);
  std::vector<std::vector<double>> weights;
  for (auto solver : {pdm::CapacityOptions::LinearSolver::multigrid, pdm::CapacityOptions::LinearSolver::cholesky}) {
    pdm::PowerDiagram<D> pd(domain, sites);
    pdm::CapacityOptions options;
    options.linear_solver = solver;
    const auto r = pdm::solve_capacities(pd, std::span<const double>(targets), rho, options);
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.max_relative_error, 1e-10);
    expect_quadratic_tail(r);
    if (solver == pdm::CapacityOptions::LinearSolver::multigrid) {
      EXPECT_GE(r.multigrid_setups, 1);
      EXPECT_EQ(r.factorizations, 0);
      ::testing::Test::RecordProperty("multigrid_cg_iterations_" + std::to_string(D) + "d", r.cg_iterations);
    } else {
      EXPECT_EQ(r.multigrid_setups, 0);
    }
    std::vector<double> w(pd.weights().begin(), pd.weights().end());
    const double mean = std::accumulate(w.begin(), w.end(), 0.0) / n;
    for (double& x : w) x -= mean;
    weights.push_back(w);
  }
  const double h2 = std::pow(1.0 / n, 2.0 / D);  // weights are O(h²)
  for (int i = 0; i < n; ++i) ASSERT_NEAR(weights[0][i], weights[1][i], 1e-8 * h2) << "cell " << i;
}

TEST(Capacity, MultigridAndCholeskyReachTheSameWeights) {
  expect_multigrid_matches_cholesky<2>(pdm::Box<2>(), 4000, pdm::Uniform{});
  expect_multigrid_matches_cholesky<2>(pdm::Box<2>(), 3000, pdm_test::random_image(40, 33, 0.2));
  expect_multigrid_matches_cholesky<3>(pdm::Box<3>(), 2000, pdm::Uniform{});
}

TEST(Capacity, ThreeDimensionsBoxAndTorus) {
  {
    pdm::PowerDiagram<3> pd(pdm::Box<3>(), pdm_test::random_sites<3>(800, 4));
    const auto targets = ratio_targets(800, 10, 1.0, 5);
    const auto r = pdm::solve_capacities(pd, std::span<const double>(targets));
    EXPECT_LE(max_relative_error(pd, targets), 1e-10);
    expect_quadratic_tail(r);
    RecordProperty("iterations_3d_box_1_to_10", r.iterations);
  }
  {
    pdm::PowerDiagram<3> pd(pdm::PeriodicBox<3>(), pdm_test::random_sites<3>(500, 6, 0, 1, 0));
    const std::vector<double> targets(pd.size(), 1.0 / pd.size());
    const auto r = pdm::solve_capacities(pd, std::span<const double>(targets));
    EXPECT_LE(max_relative_error(pd, targets), 1e-10);
    RecordProperty("iterations_3d_torus_equal", r.iterations);
  }
}

TEST(Capacity, PeriodicSquareWithOneToHundredTargets) {
  pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(1000, 7, 0, 1, 0));
  const auto targets = ratio_targets(1000, 100, 1.0, 8);
  const auto r = pdm::solve_capacities(pd, std::span<const double>(targets));
  EXPECT_LE(max_relative_error(pd, targets), 1e-10);
  EXPECT_NEAR(domain_measure(pd), 1.0, 1e-12);
  RecordProperty("iterations_torus_1_to_100", r.iterations);
}

TEST(Capacity, ConvexPolygonAndFourDimensions) {
  std::vector<pdm::HalfSpace<2>> h;
  for (int k = 0; k < 5; ++k) {
    const double a = 2 * M_PI * k / 5;
    h.push_back({pdm::Vec<2>(std::cos(a), std::sin(a)), 1.0});
  }
  const pdm::ConvexPolytope<2> pentagon(h);
  pdm::PointList<2> q;
  for (const auto& p : pdm_test::random_sites<2>(900, 9, -1, 1))
    if (pentagon.contains(p) && p.norm() < 0.78) q.push_back(p);
  pdm::PowerDiagram<2> pd(pentagon, q);
  const auto targets = ratio_targets(int(q.size()), 10, pentagon.volume(), 10);
  pdm::solve_capacities(pd, std::span<const double>(targets));
  EXPECT_LE(max_relative_error(pd, targets), 1e-10);

  pdm::PowerDiagram<4> pd4(pdm::Box<4>(), pdm_test::random_sites<4>(150, 11));
  const std::vector<double> t4(150, 1.0 / 150);
  const auto r4 = pdm::solve_capacities(pd4, std::span<const double>(t4));
  EXPECT_LE(max_relative_error(pd4, t4), 1e-10);
  RecordProperty("iterations_4d_equal", r4.iterations);
}

TEST(Capacity, SurvivesAStartWithHiddenSites) {
  auto w = pdm_test::random_weights(400, 0.0005, 12);
  for (int k = 0; k < 400; k += 5) w[k] = -0.05;  // far below: hidden
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(400, 13), w);
  int hidden = 0;
  for (Index i = 0; i < pd.size(); ++i) hidden += pd.is_hidden(i);
  ASSERT_GT(hidden, 10);
  const std::vector<double> targets(400, 1.0 / 400);
  const auto r = pdm::solve_capacities(pd, std::span<const double>(targets));
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.zero_weight_restarts, 1);
  EXPECT_LE(max_relative_error(pd, targets), 1e-10);
  for (Index i = 0; i < pd.size(); ++i) EXPECT_FALSE(pd.is_hidden(i));
}

TEST(Capacity, WarmStartFromCurrentWeights) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(1000, 14));
  auto targets = ratio_targets(1000, 10, 1.0, 15);
  const auto cold = pdm::solve_capacities(pd, std::span<const double>(targets));
  // Nudge the targets by 1e-3 relative: the warm start needs fewer steps.
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  double s = 0;
  for (auto& t : targets) s += t *= 1 + u(rng);
  for (auto& t : targets) t /= s;
  const auto warm = pdm::solve_capacities(pd, std::span<const double>(targets));
  EXPECT_LE(max_relative_error(pd, targets), 1e-10);
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_EQ(warm.zero_weight_restarts, 0);
  EXPECT_LE(warm.iterations, 3);
  // And from zero weights on request.
  pdm::CapacityOptions opt;
  opt.start_from_zero = true;
  const auto again = pdm::solve_capacities(pd, std::span<const double>(targets), pdm::Uniform{}, opt);
  EXPECT_GT(again.iterations, warm.iterations);
}

// CapacityState (a sequence of solves, as in Algorithm 1): the measures it
// returns are those of the solution, with the parts the caller asked for, bit
// for bit a fresh measurement; a second solve after a small change of the
// targets starts from them and reuses the factor through conjugate gradients.
TEST(Capacity, StateCarriesMeasuresAndTheFactorBetweenSolves) {
  const pdm::ImageDensity rho = pdm_test::random_image(16, 31);
  std::mt19937_64 rng(32);
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(800, 32));
  auto targets = ratio_targets(800, 10, rho.total_mass(), 33);
  pdm::CapacityState<2> state;
  state.measures.parts = pdm::MeasureParts::standard;
  const auto first = pdm::solve_capacities(pd, std::span<const double>(targets), rho, {}, state);
  ASSERT_TRUE(first.converged);
  EXPECT_GE(first.factorizations, 1);
  auto expect_fresh = [&] {
    const auto fresh = pdm::measure(pd, rho, pdm::MeasureParts::standard);
    const auto& m = state.measures;
    ASSERT_TRUE(m.parts == fresh.parts);
    ASSERT_EQ(m.size(), fresh.size());
    ASSERT_EQ(m.facet_mass.size(), fresh.facet_mass.size());
    int mismatches = 0;
    for (Index i = 0; i < pd.size(); ++i)
      mismatches += m.mass[i] != fresh.mass[i] || m.centroid[i] != fresh.centroid[i] ||
                    m.second_moment[i] != fresh.second_moment[i];
    for (std::size_t k = 0; k < m.facet_mass.size(); ++k) mismatches += m.facet_mass[k] != fresh.facet_mass[k];
    EXPECT_EQ(mismatches, 0);
  };
  expect_fresh();

  std::uniform_real_distribution<double> nudge(-1e-3, 1e-3);
  double s = 0;
  for (auto& t : targets) s += t *= 1 + nudge(rng);
  for (auto& t : targets) t *= rho.total_mass() / s;
  const auto second = pdm::solve_capacities(pd, std::span<const double>(targets), rho, {}, state);
  ASSERT_TRUE(second.converged);
  EXPECT_EQ(second.factorizations, 0) << "the first solve's factor preconditions the second";
  EXPECT_GT(second.cg_iterations, 0);
  EXPECT_EQ(second.diagram_updates, second.iterations) << "full Newton steps: no halving";
  expect_fresh();
  const auto m = pdm::measure(pd, rho, pdm::capacity_parts);
  for (Index i = 0; i < pd.size(); ++i) EXPECT_LE(std::abs(m.mass[i] - targets[i]) / targets[i], 1e-10);
}

TEST(Capacity, StopsOnTheCallersTolerance) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(500, 17));
  const auto targets = ratio_targets(500, 10, 1.0, 18);
  pdm::CapacityOptions opt;
  opt.tolerance = 1e-3;
  const auto r = pdm::solve_capacities(pd, std::span<const double>(targets), pdm::Uniform{}, opt);
  EXPECT_LE(r.max_relative_error, 1e-3);
  EXPECT_LE(max_relative_error(pd, targets), 1e-3);
  EXPECT_GT(r.error_history[r.error_history.size() - 2], 1e-3);
}

TEST(Capacity, StopsOnTheResidualCriterionOfAlgorithm1) {
  // ‖V̄ - V‖₂ <= r · mean(V̄) alone (tolerance 0): the first iterate below it.
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(500, 19));
  const auto targets = ratio_targets(500, 10, 1.0, 20);
  pdm::CapacityOptions opt;
  opt.tolerance = 0;
  opt.residual_tolerance = 1e-4;
  opt.start_from_zero = true;
  const auto r = pdm::solve_capacities(pd, std::span<const double>(targets), pdm::Uniform{}, opt);
  ASSERT_TRUE(r.converged) << r.message;
  const double bound = 1e-4 / 500;  // r · mean target (Σ V̄ = |Ω| = 1)
  double residual = 0;              // on the complex itself
  for (Index i = 0; i < pd.size(); ++i) residual += std::pow(pd.volume(i) - targets[i], 2);
  EXPECT_LE(std::sqrt(residual), bound * (1 + 1e-9));
  const auto& h = r.residual_history;
  ASSERT_GE(h.size(), 2u);
  EXPECT_LE(h.back(), bound);
  EXPECT_GT(h[h.size() - 2], bound);
  // Where the time went: every part accounted for, within the total.
  const auto& t = r.timings;
  EXPECT_GT(t.update, 0);
  EXPECT_GT(t.measure, 0);
  EXPECT_GT(t.assembly, 0);
  EXPECT_GT(t.preconditioner + t.solve, 0);
  EXPECT_LE(t.update + t.measure + t.assembly + t.preconditioner + t.solve, r.seconds_total);
}

TEST(Capacity, RejectsInconsistentTargets) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(50, 19));
  auto expect_message = [&](std::vector<double> t, const std::string& needle) {
    try {
      pdm::solve_capacities(pd, std::span<const double>(t));
      ADD_FAILURE() << "accepted targets, expected an error containing " << needle;
    } catch (const pdm::invalid_input& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  std::vector<double> good(50, 1.0 / 50);
  auto wrong_sum = good;
  wrong_sum[0] *= 2;
  expect_message(wrong_sum, "sum to");
  auto negative = good;
  negative[7] = -negative[7];
  expect_message(negative, "target 7");
  auto zero = good;
  zero[3] = 0;
  expect_message(zero, "target 3");
  auto nan = good;
  nan[11] = std::nan("");
  expect_message(nan, "target 11");
  expect_message(std::vector<double>(49, 1.0 / 49), "49 targets");
  // Within tolerance: accepted (and rescaled).
  auto close = good;
  close[0] *= 1 + 1e-10;
  EXPECT_NO_THROW(pdm::solve_capacities(pd, std::span<const double>(close)));
}

TEST(Capacity, ReportsNonConvergenceClearly) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(300, 20));
  const auto targets = ratio_targets(300, 100, 1.0, 21);
  pdm::CapacityOptions opt;
  opt.max_iterations = 1;
  EXPECT_THROW(pdm::solve_capacities(pd, std::span<const double>(targets), pdm::Uniform{}, opt),
               pdm::numerical_error);
  opt.throw_on_failure = false;
  pdm::PowerDiagram<2> pd2(pdm::Box<2>(), pdm_test::random_sites<2>(300, 20));
  const auto r = pdm::solve_capacities(pd2, std::span<const double>(targets), pdm::Uniform{}, opt);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("1 Newton"), std::string::npos) << r.message;
}

// weights_following_sites: ½Δ^ρ δw = -D^ρ δq is the derivative of the
// capacity-constrained weights w(q) (implicit function theorem on
// V^ρ(q, w) = V̄). Checked against central differences of exact solves at
// q ± ε δq (from w, targets = the masses at (q, w)), up to the additive gauge;
// and the masses after a move of ε δq with the predicted weights are off by
// O(ε²), against O(ε) at fixed weights. The start is a capacity-constrained
// diagram (equal masses), as between the steps of Algorithm 1.
template <int D, class Rho>
void expect_weights_follow_sites(const pdm::AnyDomain<D>& domain, const pdm::PointList<D>& q, const Rho& rho,
                                 unsigned seed) {
  const Index n = Index(q.size());
  pdm::PowerDiagram<D> pd(domain, q);
  ASSERT_TRUE(pdm::solve_equal_capacities(pd, rho).converged);
  const std::vector<double> w(pd.weights().begin(), pd.weights().end());
  const auto m = pdm::measure(pd, rho, pdm::MeasureParts::standard);
  const std::vector<double> targets(m.mass.begin(), m.mass.end());
  const double h = std::pow(pd.domain_volume() / double(n), 1.0 / D);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 0.1 * h);
  pdm::PointList<D> dq(q.size());
  for (auto& d : dq)
    for (int k = 0; k < D; ++k) d[k] = g(rng);
  pdm::CapacityState<D> state;
  const auto dw = pdm::weights_following_sites(pd, m, std::span<const pdm::Vec<D>>(dq), state, 1e-13);

  // w(q) is smooth only between combinatorial changes of the diagram: the 2D
  // case has a facet collapse between ε = 3e-5 and 1e-4 along δq (central
  // differences off by 6e-7 at 1e-4, 1.6e-5 at 1e-3). At 1e-5 the difference
  // is 1e-9, the noise of solves to 1e-13.
  const double eps = 1e-5;
  auto moved = [&](double t, bool predicted) {
    pdm::PointList<D> qt(q);
    for (Index i = 0; i < n; ++i) qt[i] += t * dq[i];
    std::vector<double> wt(w);
    if (predicted)
      for (Index i = 0; i < n; ++i) wt[i] += t * dw[i];
    return pdm::PowerDiagram<D>(domain, qt, wt);
  };
  auto solved_weights = [&](double t) {
    auto p = moved(t, false);
    pdm::CapacityOptions opt;
    opt.tolerance = 1e-13;
    const auto r = pdm::solve_capacities(p, std::span<const double>(targets), rho, opt);
    EXPECT_EQ(r.zero_weight_restarts, 0);
    return std::vector<double>(p.weights().begin(), p.weights().end());
  };
  const auto plus = solved_weights(eps), minus = solved_weights(-eps);
  Eigen::VectorXd fd(n), predicted(n);
  for (Index i = 0; i < n; ++i) fd[i] = (plus[i] - minus[i]) / (2 * eps), predicted[i] = dw[i];
  fd.array() -= fd.mean();
  predicted.array() -= predicted.mean();
  ASSERT_GT(predicted.norm(), 0);
  EXPECT_LE((fd - predicted).norm(), 1e-7 * predicted.norm());

  auto mass_error = [&](bool with_prediction) {
    const auto p = moved(eps, with_prediction);
    const auto mm = pdm::measure(p, rho, pdm::MeasureParts::mass);
    double e = 0;
    for (Index i = 0; i < n; ++i) e = std::max(e, std::abs(mm.mass[i] - targets[i]) / targets[i]);
    return e;
  };
  const double fixed = mass_error(false), followed = mass_error(true);
  EXPECT_GT(fixed, 0);
  EXPECT_LE(followed, 1e-2 * fixed) << "fixed weights: " << fixed << ", predicted: " << followed;
}

TEST(Capacity, WeightsFollowingSitesAreTheDerivativeOfTheConstrainedWeights) {
  expect_weights_follow_sites<2>(pdm::Box<2>(), pdm_test::random_sites<2>(300, 41), pdm_test::random_image(16, 43), 44);
  expect_weights_follow_sites<3>(pdm::PeriodicBox<3>(), pdm_test::random_sites<3>(200, 45, 0, 1, 0), pdm::Uniform{},
                                 47);
  // Bad input: a move per site.
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(10, 48));
  const auto m = pdm::measure(pd, pdm::Uniform{}, pdm::MeasureParts::standard);
  pdm::CapacityState<2> state;
  const pdm::PointList<2> three(3, pdm::Vec<2>(0, 0));
  EXPECT_THROW(pdm::weights_following_sites(pd, m, std::span<const pdm::Vec<2>>(three), state), pdm::invalid_input);
}
