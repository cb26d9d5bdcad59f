// Stress optimization (7.21) and whole form finding (Algorithm 3) at the
// sizes of thesis Fig. 7.7 (310 to 5951 vertices), 10^4 and 10^5: hemisphere
// (self weight, anchored boundary) on ring meshes of 1 + 3K(K+1) vertices.
// Second argument: the QP solver, 0 = interior point on CHOLMOD normal
// equations (default), 1 = IPOPT (MUMPS). Third argument of BM_FormFinding:
// the shape step, 0 = Ceres (default, 30 iterations), 1 = damped linear
// (100 iterations).
#include <benchmark/benchmark.h>

#include "pdm/masonry/form_finding.hpp"
#include "pdm/masonry/shapes.hpp"

using namespace pdm::masonry;

namespace {

StressOptions options_of(const benchmark::State& state) {
  StressOptions o;
  o.qp.solver = state.range(1) == 0 ? QPSolver::interior_point : QPSolver::ipopt;
  return o;
}

void BM_StressOptimization(benchmark::State& state) {
  const Shape s = hemisphere(int(state.range(0)));
  const StressModel m(Plan(s.positions, s.faces), s.roles);
  const VectorXd loads = self_weight_loads(m.plan(), circumcentric_corner_areas(m.plan()), m.heights());
  const StressOptions options = options_of(state);
  StressResult r;
  for (auto _ : state) {
    r = optimize_stress(m, loads, m.zero_state(), StressUnknowns::weights, options);
    benchmark::DoNotOptimize(r.residual.data());
  }
  state.counters["vertices"] = double(m.num_vertices());
  state.counters["qp_iterations"] = r.iterations;
  state.counters["polished"] = r.polished;
  state.counters["residual"] = r.residual.norm();
  state.SetLabel(r.status);
}

void BM_FormFinding(benchmark::State& state) {
  const Shape s = hemisphere(int(state.range(0)));
  int iterations = 0;
  double residual = 0, stress = 0, shape = 0;
  for (auto _ : state) {
    StressModel m(Plan(s.positions, s.faces), s.roles);
    LoadModel loads;
    loads.corner_areas = circumcentric_corner_areas(m.plan());
    FormFindingOptions options;
    options.stress = options_of(state);
    if (state.range(2) == 1) options.shape.step = ShapeStep::damped_linear, options.max_iterations = 100;
    const FormFindingResult f = find_form(m, loads, options);
    iterations = f.iterations;
    residual = f.final_linf;
    stress = f.seconds_stress + f.seconds_holes, shape = f.seconds_shape;
  }
  state.counters["vertices"] = double(s.positions.size());
  state.counters["iterations"] = iterations;
  state.counters["residual"] = residual;
  state.counters["stress_s"] = stress;
  state.counters["shape_s"] = shape;
}

}  // namespace

BENCHMARK(BM_StressOptimization)
    ->ArgsProduct({{10, 20, 31, 44, 57, 182}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FormFinding)
    ->ArgsProduct({{10, 20, 31, 44, 57, 182}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_MAIN();
