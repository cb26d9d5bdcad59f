// Power-particle fluids (Algorithm 2): milliseconds per step with the phase
// split, Taylor–Green on the periodic unit square (2D, 5K / 20K / 250K
// particles, dt = 0.005) and four vortices in the unit cube (3D, 32K, 80% of
// the particles in the top half, dt = 0.01), on 1 and 2 threads.
//
// Counters (ms per step): forces, pressure, advection, volumes, capacity
// (of which update and measure: diagram updates and measures of lines 8 and
// 12), recentering, heat; newton = capacity Newton steps per step; cg =
// pressure CG iterations per step; recentered = fraction of steps that ran
// lines 9-12. The initial particles are built once per size (not timed).
// Arguments: particles, threads, pressure preconditioner (1 multigrid, the
// default; 0 the Cholesky factor of an earlier step).
//
//   build/release/bench/bench_fluid --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>

#include "pdm/fluid/fluid.hpp"
#include "pdm/instances.hpp"  // the diagrams and solvers are compiled once, in pdm_instances

namespace {

constexpr double pi = std::numbers::pi;

pdm::FluidParticles<2> taylor_green(long n) {
  pdm::FluidFields<2> f;
  f.velocity = [](const pdm::Vec<2>& x) {
    return pdm::Vec<2>(-std::cos(2 * pi * x[0]) * std::sin(2 * pi * x[1]),
                       std::sin(2 * pi * x[0]) * std::cos(2 * pi * x[1]));
  };
  pdm::FluidInitOptions o;
  o.alternations = 5;
  o.capacity_tolerance = 1e-6;
  return pdm::centroidal_particles<2>(pdm::PeriodicBox<2>(), n, f, o);
}

/// Four vortices in the unit cube, 80% of the particles in its top half
/// (importance sampling: density 4 above z = 1/2, 1 below).
pdm::FluidParticles<3> vortex3d(long n) {
  pdm::FluidFields<3> f;
  f.velocity = [](const pdm::Vec<3>& x) {
    return pdm::Vec<3>(std::sin(2 * pi * x[0]) * std::cos(2 * pi * x[1]),
                       -std::cos(2 * pi * x[0]) * std::sin(2 * pi * x[1]), 0.0);
  };
  pdm::FluidInitOptions o;
  o.alternations = 3;
  return pdm::sampled_particles<3>(pdm::Box<3>(), n,
                                   [](const pdm::Vec<3>& x) { return 1 + 3 / (1 + std::exp(-40 * (x[2] - 0.5))); },
                                   f, o);
}

template <int D>
const pdm::FluidParticles<D>& cached(long n, pdm::FluidParticles<D> (*make)(long)) {
  static std::map<long, std::unique_ptr<pdm::FluidParticles<D>>> cache;
  auto& p = cache[n];
  if (!p) p = std::make_unique<pdm::FluidParticles<D>>(make(n));
  return *p;
}

template <int D>
void run(benchmark::State& state, const pdm::AnyDomain<D>& domain, const pdm::FluidParticles<D>& particles,
         double dt) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(1)));
  pdm::FluidOptions<D> options;
  options.pressure_preconditioner = state.range(2) ? pdm::Preconditioner::multigrid : pdm::Preconditioner::cholesky;
  pdm::FluidSolver<D> solver(domain, particles, options);
  pdm::FluidTimings sum;
  double newton = 0, cg = 0, recentered = 0, steps = 0;
  for (auto _ : state) {
    const auto r = solver.step(dt);
    sum.forces += r.seconds.forces, sum.pressure += r.seconds.pressure, sum.advection += r.seconds.advection;
    sum.volumes += r.seconds.volumes, sum.capacity += r.seconds.capacity, sum.recentering += r.seconds.recentering;
    sum.heat += r.seconds.heat, sum.diagram_updates += r.seconds.diagram_updates, sum.measures += r.seconds.measures;
    newton += r.capacity_iterations, cg += r.pressure_cg_iterations, recentered += r.recentered, steps += 1;
  }
  auto ms = [&](double s) { return benchmark::Counter(1e3 * s / steps); };
  state.counters["forces"] = ms(sum.forces);
  state.counters["pressure"] = ms(sum.pressure);
  state.counters["advection"] = ms(sum.advection);
  state.counters["volumes"] = ms(sum.volumes);
  state.counters["capacity"] = ms(sum.capacity);
  state.counters["recentering"] = ms(sum.recentering);
  state.counters["heat"] = ms(sum.heat);
  state.counters["update"] = ms(sum.diagram_updates);
  state.counters["measure"] = ms(sum.measures);
  state.counters["newton"] = newton / steps;
  state.counters["cg"] = cg / steps;
  state.counters["recentered"] = recentered / steps;
}

void BM_TaylorGreen2D(benchmark::State& state) {
  run<2>(state, pdm::PeriodicBox<2>(), cached<2>(state.range(0), taylor_green), 0.005);
}
BENCHMARK(BM_TaylorGreen2D)
    ->ArgsProduct({{5000, 20000}, {1, 2}, {0, 1}})
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TaylorGreen2D)->Args({250000, 2, 1})->Iterations(3)->Unit(benchmark::kMillisecond);

void BM_Vortex3D(benchmark::State& state) {
  run<3>(state, pdm::Box<3>(), cached<3>(state.range(0), vortex3d), 0.01);
}
BENCHMARK(BM_Vortex3D)->ArgsProduct({{32000}, {1, 2}, {1}})->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
