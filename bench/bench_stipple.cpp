// Blue-noise sampling and stippling (Ch. 3, Algorithm 1) with the thesis'
// convergence criteria (pdm::BlueNoiseOptions defaults, as `pdm stipple` and
// `pdm bluenoise` run them):
//   BM_Stipple/N/W/H   N points on a W x H synthetic greyscale image (dark is
//                      dense, pure white regions floored at 1e-4 of the
//                      darkest pixel as in `pdm stipple`): the thesis' 20,000
//                      points on 445 x 419, 100,000 on 512 x 768, 10^6 on
//                      2048 x 2048;
//   BM_BlueNoiseTorus/N  constant density on the periodic unit square.
// Counters: rounds (restarts + 1), steps (Lloyd + gradient), newton (capacity
// iterations), err (final max relative capacity error), factor and cg (the
// capacity solves' Cholesky factorizations and conjugate-gradient iterations),
// restarts (capacity solves that a site hidden by the last move sent back to
// zero weights), hidden_trials (capacity line-search trials rejected without
// measuring: a site lost its cell), shortened (moves halved because they hid
// a few sites),
// cap_s (seconds in capacity solves), update_s, measure_s, linear_s (seconds
// in diagram updates, density measures, linear algebra), predict_s (weights
// following the moves of the sites). Where the time goes
// (diagram, clipping, exact integration, linear solves): run under `perf
// record` (profiles in docs/performance-notes.md).
//
//   build/release/bench/bench_stipple --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "pdm/density/image.hpp"
#include "pdm/domain/periodic_box.hpp"
#include "pdm/instances.hpp"  // the diagrams and solvers are compiled once, in pdm_instances
#include "pdm/sampling/blue_noise.hpp"

namespace {

/// A W x H "portrait": dark blobs and strokes on a light ramp, with pure
/// white margins (darkness 0, as in real images), darkness in [0, 1].
std::vector<double> synthetic_darkness(int w, int h) {
  std::vector<double> v(std::size_t(w) * std::size_t(h));
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const double x = (c + 0.5) / w, y = (r + 0.5) / h;
      auto blob = [&](double cx, double cy, double s) {
        return std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * s * s));
      };
      double d = 0.15 * y + 0.8 * blob(0.5, 0.42, 0.18) + 0.6 * blob(0.35, 0.35, 0.04) +
                 0.6 * blob(0.65, 0.35, 0.04) + 0.5 * std::exp(-std::pow((y - 0.62 - 0.05 * std::sin(9 * x)) / 0.02, 2));
      if (x < 0.06 || x > 0.94 || y < 0.05) d = 0;  // white margins
      v[std::size_t(r) * w + c] = std::min(1.0, d);
    }
  return v;
}

pdm::ImageDensity stipple_density(int w, int h) {
  auto v = synthetic_darkness(w, h);
  for (double& x : v) x = std::max(x, 1e-4);  // pdm stipple's default --floor, relative to the darkest (1)
  return pdm::ImageDensity(w, h, std::move(v));
}

template <int D>
void report(benchmark::State& state, const pdm::BlueNoiseResult<D>& r) {
  state.counters["rounds"] = r.rounds;
  state.counters["steps"] = r.position_steps;
  state.counters["newton"] = r.capacity.iterations;
  state.counters["err"] = r.max_relative_error;
  state.counters["factor"] = r.capacity.factorizations;
  state.counters["cg"] = r.capacity.cg_iterations;
  state.counters["restarts"] = r.capacity.zero_weight_restarts;
  state.counters["hidden_trials"] = r.capacity.trials_with_hidden_sites;
  state.counters["skipped_trials"] = r.capacity.trials_skipped;
  state.counters["shortened"] = r.shortened_moves;
  state.counters["cap_s"] = r.seconds_capacity;
  state.counters["update_s"] = r.timings.update;
  state.counters["measure_s"] = r.timings.measure;
  state.counters["linear_s"] = r.timings.assembly + r.timings.preconditioner + r.timings.solve;
  state.counters["predict_s"] = r.timings.prediction;
}

void BM_Stipple(benchmark::State& state) {
  const long n = state.range(0);
  const auto rho = stipple_density(int(state.range(1)), int(state.range(2)));
  const pdm::AnyDomain<2> domain = rho.rectangle();
  pdm::BlueNoiseResult<2> r;
  for (auto _ : state) r = pdm::blue_noise<2>(domain, rho, n);
  report(state, r);
}

void BM_BlueNoiseTorus(benchmark::State& state) {
  const long n = state.range(0);
  const pdm::AnyDomain<2> domain = pdm::PeriodicBox<2>();
  pdm::BlueNoiseResult<2> r;
  for (auto _ : state) r = pdm::blue_noise<2>(domain, pdm::Uniform{}, n);
  report(state, r);
}

}  // namespace

BENCHMARK(BM_Stipple)->Args({20000, 445, 419})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_Stipple)->Args({100000, 512, 768})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_Stipple)->Args({1000000, 2048, 2048})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_BlueNoiseTorus)->Arg(1024)->Arg(10000)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_BlueNoiseTorus)->Arg(100000)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

BENCHMARK_MAIN();
