// Stress optimization (7.21) and whole form finding (Algorithm 3) at the
// sizes of thesis Fig. 7.7 (310 to 5951 vertices) and 10^4: hemisphere
// (self weight, anchored boundary) on ring meshes of 1 + 3K(K+1) vertices.
#include <benchmark/benchmark.h>

#include "pdm/masonry/form_finding.hpp"
#include "pdm/masonry/shapes.hpp"

using namespace pdm::masonry;

namespace {

void BM_StressOptimization(benchmark::State& state) {
  const Shape s = hemisphere(int(state.range(0)));
  const StressModel m(Plan(s.positions, s.faces), s.roles);
  const VectorXd loads = self_weight_loads(m.plan(), circumcentric_corner_areas(m.plan()), m.heights());
  for (auto _ : state) {
    const StressResult r = optimize_stress(m, loads, m.zero_state(), StressUnknowns::weights);
    benchmark::DoNotOptimize(r.residual.data());
  }
  state.counters["vertices"] = double(m.num_vertices());
}

void BM_FormFinding(benchmark::State& state) {
  const Shape s = hemisphere(int(state.range(0)));
  int iterations = 0;
  double residual = 0;
  for (auto _ : state) {
    StressModel m(Plan(s.positions, s.faces), s.roles);
    LoadModel loads;
    loads.corner_areas = circumcentric_corner_areas(m.plan());
    const FormFindingResult f = find_form(m, loads);
    iterations = f.iterations;
    residual = f.final_linf;
  }
  state.counters["vertices"] = double(s.positions.size());
  state.counters["iterations"] = iterations;
  state.counters["residual"] = residual;
}

}  // namespace

BENCHMARK(BM_StressOptimization)->Arg(10)->Arg(20)->Arg(31)->Arg(44)->Arg(57)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FormFinding)->Arg(10)->Arg(20)->Arg(31)->Arg(44)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_MAIN();
