// Centroidal power diagrams (2.23-2.25, 3.4.3): Lloyd decreases F^ρ at fixed
// weights (uniform and image densities, 2D and 3D, torus), Armijo gradient
// descent and Newton converge (Newton in fewer steps), the alternation with
// the capacity solve (Algorithm 1) ends with q_i = b_i^ρ and exact capacities.
#include <gtest/gtest.h>

#include "pdm/density/image.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/sampling/initial_points.hpp"
#include "pdm/solvers/centroidal.hpp"
#include "support/solvers_fixtures.hpp"

using pdm::Index;
using P2 = pdm::Vec<2>;

namespace {

pdm::ImageDensity smooth_image(int size) {
  std::vector<double> v(std::size_t(size) * size);
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      const double x = (c + 0.5) / size, y = 1 - (r + 0.5) / size;
      v[std::size_t(r) * size + c] = 0.3 + x * x + std::exp(-30 * ((x - 0.6) * (x - 0.6) + (y - 0.4) * (y - 0.4)));
    }
  return pdm::ImageDensity(size, size, std::move(v), P2(0, 0), P2(1, 1));
}

void expect_non_increasing(const std::vector<double>& f) {
  for (std::size_t k = 1; k < f.size(); ++k)
    EXPECT_LE(f[k], f[k - 1] + 1e-14 * std::abs(f[k - 1])) << "step " << k << ": " << f[k - 1] << " -> " << f[k];
}

template <int D, class Rho>
void expect_lloyd_monotone(pdm::PowerDiagram<D>& pd, const Rho& rho, int steps) {
  pdm::CentroidalOptions opt;
  opt.method = pdm::CentroidalMethod::lloyd;
  opt.gradient_tolerance = 1e-12;  // never reached: run all steps
  opt.max_iterations = steps;
  const auto r = pdm::centroidal(pd, rho, opt);
  EXPECT_EQ(r.iterations, steps);
  expect_non_increasing(r.energy_history);
  EXPECT_LT(r.gradient_history.back(), r.gradient_history.front());
}

/// Algorithm 1's loop: Lloyd then gradient descent, alternating with capacities.
pdm::CentroidalOptions algorithm1_options(double gradient_tolerance) {
  pdm::CentroidalOptions opt;
  opt.method = pdm::CentroidalMethod::schedule;
  opt.enforce_capacities = true;
  opt.gradient_tolerance = gradient_tolerance;
  opt.max_iterations = 500;
  return opt;
}

}  // namespace

TEST(Lloyd, DecreasesTheEnergyAtFixedWeights) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(300, 1), pdm_test::random_weights(300, 0.001, 2));
  expect_lloyd_monotone(pd, pdm::Uniform{}, 15);
  pdm::PowerDiagram<2> pi(pdm::Box<2>(), pdm_test::random_sites<2>(200, 3), pdm_test::random_weights(200, 0.001, 4));
  expect_lloyd_monotone(pi, smooth_image(64), 15);
  pdm::PowerDiagram<3> p3(pdm::Box<3>(), pdm_test::random_sites<3>(150, 5), pdm_test::random_weights(150, 0.001, 6));
  expect_lloyd_monotone(p3, pdm::Uniform{}, 8);
  pdm::PowerDiagram<2> pt(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(150, 7, 0, 1, 0),
                          pdm_test::random_weights(150, 0.001, 8));
  expect_lloyd_monotone(pt, pdm::Uniform{}, 15);
  for (Index i = 0; i < pt.size(); ++i) EXPECT_TRUE(pdm::PeriodicBox<2>().contains(pt.site(i)));
}

TEST(Lloyd, KeepsHiddenAndZeroMassSitesInPlace) {
  auto w = pdm_test::random_weights(100, 0.0005, 9);
  for (int k = 0; k < 100; k += 9) w[k] = -0.1;
  const auto q = pdm_test::random_sites<2>(100, 10);
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q, w);
  std::vector<Index> hidden;
  for (Index i = 0; i < pd.size(); ++i)
    if (pd.is_hidden(i)) hidden.push_back(i);
  ASSERT_FALSE(hidden.empty());
  pdm::lloyd_step(pd);
  for (Index i : hidden) EXPECT_EQ(pd.site(i), q[i]);
}

TEST(Centroidal, GradientDescentAndNewtonConverge) {
  const auto q = pdm_test::random_sites<2>(200, 11);
  int lloyd_steps = 0, newton_steps = 0;
  for (auto method : {pdm::CentroidalMethod::lloyd, pdm::CentroidalMethod::gradient_descent,
                      pdm::CentroidalMethod::newton, pdm::CentroidalMethod::schedule}) {
    pdm::PowerDiagram<2> pd(pdm::Box<2>(), q);
    pdm::CentroidalOptions opt;
    opt.method = method;
    opt.gradient_tolerance = method == pdm::CentroidalMethod::newton ? 1e-8 : 1e-3;
    opt.max_iterations = 2000;
    const auto r = pdm::centroidal(pd, pdm::Uniform{}, opt);
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_LE(r.gradient_history.back(), opt.gradient_tolerance);
    expect_non_increasing(r.energy_history);
    const auto m = pdm::measure(pd, pdm::Uniform{});
    double worst = 0;
    for (Index i = 0; i < pd.size(); ++i) worst = std::max(worst, (pd.site(i) - m.centroid[i]).norm());
    EXPECT_LT(worst, 0.05 / std::sqrt(200.0));  // q_i = b_i (2.24), relative to the spacing
    if (method == pdm::CentroidalMethod::lloyd) lloyd_steps = r.iterations;
    if (method == pdm::CentroidalMethod::newton) newton_steps = r.iterations;
    RecordProperty("steps_method_" + std::to_string(int(method)), r.iterations);
  }
  // Newton reaches 1e-8 in fewer steps than Lloyd needs for 1e-3.
  EXPECT_LT(newton_steps, lloyd_steps);
}

TEST(Centroidal, NewtonWithAnImageDensityAndOnATorus) {
  {
    pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(150, 12));
    pdm::CentroidalOptions opt;
    opt.method = pdm::CentroidalMethod::newton;
    opt.gradient_tolerance = 1e-7;
    opt.max_iterations = 300;
    const auto r = pdm::centroidal(pd, smooth_image(48), opt);
    EXPECT_TRUE(r.converged) << r.message;
    expect_non_increasing(r.energy_history);
  }
  {
    pdm::PowerDiagram<2> pd(pdm::PeriodicBox<2>(), pdm_test::random_sites<2>(120, 13, 0, 1, 0));
    pdm::CentroidalOptions opt;
    opt.method = pdm::CentroidalMethod::newton;
    opt.gradient_tolerance = 1e-8;
    opt.max_iterations = 300;
    const auto r = pdm::centroidal(pd, pdm::Uniform{}, opt);
    EXPECT_TRUE(r.converged) << r.message;
  }
}

TEST(Centroidal, AlternatingWithCapacitiesGivesCapacityConstrainedCentroidalDiagrams) {
  const auto image = smooth_image(64);
  for (const bool follow : {true, false}) {  // weights moved with the sites, or fixed during moves
    SCOPED_TRACE(follow ? "weights follow the sites" : "fixed weights during moves");
    pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(150, 14));
    pdm::CentroidalOptions opt = algorithm1_options(0.01);
    opt.weights_follow_sites = follow;
    const auto r = pdm::centroidal(pd, image, opt);
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_GT(r.capacity.iterations, 0);
    // The timings cover the capacity solves and the position steps, within the total.
    const auto& t = r.timings;
    EXPECT_GT(t.update, 0);
    EXPECT_GT(t.measure, 0);
    EXPECT_EQ(t.prediction > 0, follow);
    EXPECT_LE(t.update + t.measure + t.assembly + t.preconditioner + t.solve + t.prediction, r.seconds_total);
    // The capacities were enforced before the last gradient evaluation.
    const auto m = pdm::measure(pd, image);
    const double target = image.total_mass() / pd.size();
    for (Index i = 0; i < pd.size(); ++i) EXPECT_NEAR(m.mass[i], target, 1e-9 * target);
    const double rms = pdm::sites_gradient(pd, m).norm() / (2 * target * std::sqrt(150.0));
    EXPECT_LT(rms, 0.01 / std::sqrt(150.0));  // RMS |q_i - b_i^ρ| well below the spacing
  }
}

/// A move that hides sites sends the next capacity solve back to zero
/// weights, unless it is shortened (CentroidalOptions::shorten_moves_hiding):
/// with every such move halved, no solve restarts.
TEST(Centroidal, MovesThatHideSitesAreShortened) {
  constexpr int size = 64, n = 500;
  std::vector<double> v(std::size_t(size) * size);  // a dark blob, white margins floored at 1e-4
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      const double x = (c + 0.5) / size, y = (r + 0.5) / size;
      const bool margin = x < 0.1 || x > 0.9 || y < 0.1;
      v[std::size_t(r) * size + c] = margin ? 1e-4 : 0.2 + 0.8 * std::exp(-((x - 0.5) * (x - 0.5) + (y - 0.45) * (y - 0.45)) / 0.02);
    }
  const pdm::ImageDensity image(size, size, std::move(v), P2(0, 0), P2(1, 1));
  const pdm::AnyDomain<2> domain = pdm::Box<2>();
  const auto sites = pdm::initial_points<2>(domain, image, n, 7);
  for (const double shorten : {0.0, 1.0}) {
    SCOPED_TRACE("shorten_moves_hiding = " + std::to_string(shorten));
    pdm::PowerDiagram<2> pd(pdm::Box<2>(), sites);
    pdm::CentroidalOptions opt = algorithm1_options(0.1);
    opt.shorten_moves_hiding = shorten;
    const auto r = pdm::centroidal(pd, image, opt);
    ASSERT_TRUE(r.converged) << r.message;
    if (shorten == 0) {
      EXPECT_EQ(r.shortened_moves, 0);
      EXPECT_GE(r.capacity.zero_weight_restarts, 1) << "the case must have a move that hides sites";
    } else {
      EXPECT_GE(r.shortened_moves, 1);
      EXPECT_EQ(r.capacity.zero_weight_restarts, 0);
    }
    const auto m = pdm::measure(pd, image);
    const double target = image.total_mass() / n;
    for (Index i = 0; i < n; ++i) EXPECT_NEAR(m.mass[i], target, 1e-9 * target);
  }
}

TEST(Centroidal, CarriesTheCapacityStateInAndOut) {
  const auto image = smooth_image(64);
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(300, 16));
  pdm::CentroidalOptions opt = algorithm1_options(0.02);
  opt.capacity.tolerance = 1e-4;
  pdm::CapacityState<2> state;
  const auto r = pdm::centroidal(pd, image, opt, state);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_GE(r.capacity.factorizations, 1);
  // On return the state holds the measures of the final diagram, bit for bit.
  const auto fresh = pdm::measure(pd, image, pdm::MeasureParts::standard);
  ASSERT_EQ(state.measures.size(), fresh.size());
  ASSERT_TRUE(state.measures.parts == fresh.parts);
  int mismatches = 0;
  for (Index i = 0; i < pd.size(); ++i)
    mismatches += state.measures.mass[i] != fresh.mass[i] || state.measures.centroid[i] != fresh.centroid[i] ||
                  state.measures.second_moment[i] != fresh.second_moment[i];
  EXPECT_EQ(mismatches, 0);
  // ... and the last factor, which the next solve tries first (conjugate
  // gradients before any factorization).
  ASSERT_TRUE(state.linear.ok());
  const std::vector<double> targets(300, image.total_mass() / 300);
  const auto tight = pdm::solve_capacities(pd, std::span<const double>(targets), image, {}, state);
  ASSERT_TRUE(tight.converged);
  EXPECT_GT(tight.cg_iterations, 0) << "a fresh state factorizes at once";
  const auto m = pdm::measure(pd, image, pdm::capacity_parts);
  for (Index i = 0; i < pd.size(); ++i) EXPECT_LE(std::abs(m.mass[i] - targets[i]) / targets[i], 1e-10);
}

TEST(Centroidal, RejectsBadTargets) {
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), pdm_test::random_sites<2>(20, 15));
  pdm::CentroidalOptions opt;
  opt.targets.assign(19, 1.0 / 19);
  EXPECT_THROW(pdm::centroidal(pd, pdm::Uniform{}, opt), pdm::invalid_input);
}
