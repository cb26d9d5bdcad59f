// Capacity solves (2.22): damped Newton to 1e-9 max relative error, from zero
// weights, with equal and 1:10 random targets, uniform and image densities,
// 2D (10^4-10^6 sites) and 3D (10^4-10^5).
//
// Counters: newton = Newton iterations; updates = diagram builds (line-search
// trials included); build_s = one diagram build at the solution's size;
// iter_s = solve time / iterations; iter_per_build = iter_s / build_s (target
// <= 3); err = final max relative error; analyses = CHOLMOD symbolic analyses.
//
//   build-solvers/bench/bench_capacity --benchmark_filter=... --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

#include "pdm/density/image.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/instances.hpp"  // the diagrams and solvers are compiled once, in pdm_instances
#include "pdm/operators/operators.hpp"
#include "pdm/solvers/capacity.hpp"

namespace {

template <int D>
pdm::PointList<D> uniform_sites(long n, double side, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(1e-6 * side, side * (1 - 1e-6));
  pdm::PointList<D> q(n);
  for (auto& p : q)
    for (int k = 0; k < D; ++k) p[k] = u(rng);
  return q;
}

std::vector<double> targets_1_to_10(long n, double total, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(1, 10);
  std::vector<double> t(n);
  double s = 0;
  for (auto& x : t) s += x = u(rng);
  for (auto& x : t) x *= total / s;
  return t;
}

/// A smooth positive test image (1024 x 1024): two Gaussian blobs on a ramp.
pdm::ImageDensity test_image(int size) {
  std::vector<double> v(std::size_t(size) * size);
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      const double x = (c + 0.5) / size, y = 1 - (r + 0.5) / size;
      v[std::size_t(r) * size + c] = 0.2 + 0.5 * x + std::exp(-40 * ((x - 0.3) * (x - 0.3) + (y - 0.6) * (y - 0.6))) +
                                     0.7 * std::exp(-80 * ((x - 0.7) * (x - 0.7) + (y - 0.3) * (y - 0.3)));
    }
  return pdm::ImageDensity(size, size, std::move(v), pdm::Vec<2>(0, 0), pdm::Vec<2>(1, 1));
}

using LinearSolver = pdm::CapacityOptions::LinearSolver;

template <int D, class Rho>
void run(benchmark::State& state, bool ratio_targets, const Rho& rho,
         LinearSolver linear_solver = LinearSolver::automatic) {
  const long n = state.range(0);
  const auto sites = uniform_sites<D>(n, 1.0, 1);
  pdm::CapacityOptions opt;
  opt.tolerance = 1e-9;
  opt.linear_solver = linear_solver;
  pdm::CapacityResult r;
  double build = 0;
  for (auto _ : state) {
    state.PauseTiming();
    pdm::PowerDiagram<D> pd(pdm::Box<D>(), sites);
    const double total = pdm::measure(pd, rho, pdm::MeasureParts::mass).total_mass();
    const auto targets = ratio_targets ? targets_1_to_10(n, total, 2) : std::vector<double>(n, total / n);
    state.ResumeTiming();
    r = pdm::solve_capacities(pd, std::span<const double>(targets), rho, opt);
    state.PauseTiming();
    const pdm::PointList<D> q(pd.sites().begin(), pd.sites().end());
    const std::vector<double> w(pd.weights().begin(), pd.weights().end());
    const auto t0 = std::chrono::steady_clock::now();
    {
      // One diagram built from scratch at the solution (an update() after
      // set_weights or set_sites would repair the last one).
      const pdm::PowerDiagram<D> rebuilt(pdm::Box<D>(), q, w);
      benchmark::DoNotOptimize(rebuilt.volume(0));
    }
    build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.ResumeTiming();
  }
  state.counters["newton"] = r.iterations;
  state.counters["updates"] = r.diagram_updates;
  state.counters["hidden_trials"] = r.trials_with_hidden_sites;
  state.counters["skipped_trials"] = r.trials_skipped;
  state.counters["err"] = r.max_relative_error;
  state.counters["build_s"] = build;
  state.counters["iter_s"] = r.seconds_total / std::max(1, r.iterations);
  state.counters["iter_per_build"] = r.seconds_total / std::max(1, r.iterations) / build;
  state.counters["precond_s"] = r.timings.preconditioner;
  state.counters["linsolve_s"] = r.timings.solve;
  state.counters["update_s"] = r.timings.update;
  state.counters["measure_s"] = r.timings.measure;
  state.counters["analyses"] = r.symbolic_analyses;
  state.counters["factorizations"] = r.factorizations;
  state.counters["mg_setups"] = r.multigrid_setups;
  state.counters["mg_refreshes"] = r.multigrid_refreshes;
  state.counters["cg"] = r.cg_iterations;
}

/// One Newton system (2.22) of a Voronoi diagram of n random sites, solved
/// to 1e-10 relative residual from scratch: a Cholesky factorization and
/// solve, or a multigrid set-up and preconditioned CG.
template <int D>
void BM_NewtonSystem(benchmark::State& state) {
  const long n = state.range(0);
  const auto preconditioner = state.range(1) ? pdm::Preconditioner::multigrid : pdm::Preconditioner::cholesky;
  pdm::PowerDiagram<D> pd(pdm::Box<D>(), uniform_sites<D>(n, 1.0, 1));
  Eigen::SparseMatrix<double> h = pdm::laplacian(pd);
  h *= 0.5;
  h.coeffRef(0, 0) *= 2;  // one weight pinned
  h.makeCompressed();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  Eigen::VectorXd b(n);
  for (auto& x : b) x = g(rng);
  b.array() -= b.mean();
  Eigen::VectorXd x;
  int cg = 0, levels = 0;
  double complexity = 0;
  for (auto _ : state) {
    pdm::SpdSolver<double> solver(preconditioner);
    if (!solver.solve_near(h, b, x, 1e-10)) state.SkipWithError("not positive definite");
    cg = solver.cg_iterations();
    levels = solver.multigrid().levels();
    complexity = solver.multigrid().operator_complexity();
    state.counters["setup_s"] = solver.setup_seconds();
    state.counters["solve_s"] = solver.solve_seconds();
  }
  state.counters["cg"] = cg;
  state.counters["levels"] = levels;
  state.counters["complexity"] = complexity;
  state.counters["residual"] = (h * x - b).norm() / b.norm();
}
BENCHMARK(BM_NewtonSystem<2>)
    ->ArgsProduct({{10000, 100000, 1000000}, {0, 1}})
    ->ArgNames({"n", "multigrid"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_NewtonSystem<3>)
    ->ArgsProduct({{10000, 100000}, {0, 1}})
    ->ArgNames({"n", "multigrid"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Capacity2D_Equal(benchmark::State& s) { run<2>(s, false, pdm::Uniform{}); }
void BM_Capacity2D_Ratio10(benchmark::State& s) { run<2>(s, true, pdm::Uniform{}); }
// The default picks multigrid from 10^4 cells (CapacityOptions::multigrid_threshold);
// this one keeps Cholesky factors, for comparison.
void BM_Capacity2D_Equal_Cholesky(benchmark::State& s) { run<2>(s, false, pdm::Uniform{}, LinearSolver::cholesky); }
void BM_Capacity2D_Image_Equal(benchmark::State& s) { run<2>(s, false, test_image(1024)); }
void BM_Capacity2D_Image_Ratio10(benchmark::State& s) { run<2>(s, true, test_image(1024)); }
void BM_Capacity3D_Equal(benchmark::State& s) { run<3>(s, false, pdm::Uniform{}); }
void BM_Capacity3D_Ratio10(benchmark::State& s) { run<3>(s, true, pdm::Uniform{}); }

}  // namespace

BENCHMARK(BM_Capacity2D_Equal)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity2D_Equal)->Arg(1000000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity2D_Equal_Cholesky)->Arg(10000)->Arg(30000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity2D_Ratio10)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity2D_Ratio10)->Arg(1000000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity2D_Image_Equal)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity2D_Image_Equal)->Arg(1000000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity2D_Image_Ratio10)->Arg(100000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity3D_Equal)->Arg(10000)->Iterations(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity3D_Equal)->Arg(100000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity3D_Ratio10)->Arg(10000)->Iterations(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Capacity3D_Ratio10)->Arg(100000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
