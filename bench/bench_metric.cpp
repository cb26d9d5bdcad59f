// Round trips of the metric characterizations of thesis 6.4: measure the
// targets of a known (l, w), then time the solve from lengths jittered by
// 10% (angles-areas, inversive: radii of half the shortest edge; stars-angles:
// lengths jittered by 2%, Levenberg–Marquardt being a local method).
// Counters: Newton / LM iterations, the final relative gradient, the
// recovered lengths' max relative error after the scale gauge, and the
// stages' seconds.
//
// Meshes: jittered planar grids of n x n vertices (n = 100, 316, 1000),
// alternating diagonals, weights uniform in ±0.1 l_min².
//
//   ./bench_metric --benchmark_counters_tabular=true
//   ./bench_metric --benchmark_filter='/1000$'   # the 10^6-vertex meshes
#include <benchmark/benchmark.h>

#include <random>

#include "pdm/metric/angles_areas.hpp"
#include "pdm/metric/inversive.hpp"
#include "pdm/metric/stars_angles.hpp"
#include "pdm/surface/grid_faces.hpp"

namespace {

using pdm::Index;
namespace pm = pdm::metric;

pdm::SurfaceMesh<> grid(int n, double jitter = 0.15, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  pdm::PointList<3> p;
  p.reserve(std::size_t(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      pdm::Vec<3> x(i, j, 0);
      if (i > 0 && i < n - 1 && j > 0 && j < n - 1) x += pdm::Vec<3>(u(rng), u(rng), 0);
      p.push_back(x / (n - 1));
    }
  std::vector<std::array<Index, 3>> f;
  f.reserve(2 * std::size_t(n - 1) * (n - 1));
  pdm::split_grid_quads(f, n - 1, n - 1, [n](int i, int j) { return Index(j) * n + i; });
  return pdm::SurfaceMesh<>(std::move(p), std::move(f));
}

std::vector<double> jittered(std::span<const double> x, double a, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(1 - a, 1 + a);
  std::vector<double> out(x.begin(), x.end());
  for (auto& v : out) v *= u(rng);
  return out;
}

std::vector<double> weights(const pdm::SurfaceMesh<>& m, double frac) {
  double l = 1e300;
  for (double x : m.lengths()) l = std::min(l, x);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-frac * l * l, frac * l * l);
  std::vector<double> w(m.num_vertices());
  for (auto& x : w) x = u(rng);
  return w;
}

double length_error(std::span<const double> l, std::span<const double> truth) {
  double num = 0, den = 0, worst = 0;
  for (std::size_t e = 0; e < l.size(); ++e) num += l[e] * truth[e], den += l[e] * l[e];
  for (std::size_t e = 0; e < l.size(); ++e) worst = std::max(worst, std::abs(num / den * l[e] - truth[e]) / truth[e]);
  return worst;
}

void report(benchmark::State& state, const pm::MetricResult& r, const char* prefix) {
  state.counters[std::string(prefix) + "iters"] = r.iterations;
  state.counters[std::string(prefix) + "s"] = r.seconds;
  state.counters[std::string(prefix) + "relgrad"] = r.relative_gradient;
  if (!r.converged) state.SkipWithError((std::string(prefix) + " did not converge: " + r.message).c_str());
}

void BM_AnglesAreas(benchmark::State& state) {
  const auto mesh = grid(int(state.range(0)));
  const pdm::WeightedTriangulation<> ref(mesh, weights(mesh, 0.1));
  const std::vector<double> area(ref.volumes().begin(), ref.volumes().end());
  const auto phi = pm::edge_angle_sums(mesh);
  const auto start = jittered(mesh.lengths(), 0.1, 3);
  pm::AnglesAreasResult r;
  for (auto _ : state) r = pm::solve_angles_areas(mesh, phi, area, start);
  report(state, r.lengths, "P_");
  report(state, r.weights, "C_");
  state.counters["l_err"] = length_error(r.metric.lengths, mesh.lengths());
  state.counters["vertices"] = double(mesh.num_vertices());
}

void BM_Inversive(benchmark::State& state) {
  const auto mesh = grid(int(state.range(0)));
  Eigen::VectorXd u = pm::default_scalings(mesh);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> c(0.5, 0.9);
  std::vector<double> w(mesh.num_vertices());
  for (Index v = 0; v < mesh.num_vertices(); ++v) w[v] = std::exp(2 * (u[v] + std::log(c(rng))));
  const auto eta = pm::inversive_distances(mesh, mesh.lengths(), w);
  const auto theta = pm::vertex_angle_sums(mesh);
  pm::InversiveResult r;
  for (auto _ : state) r = pm::solve_inversive(mesh, theta, eta);
  report(state, r.solve, "E_");
  state.counters["l_err"] = length_error(r.metric.lengths, mesh.lengths());
  state.counters["vertices"] = double(mesh.num_vertices());
}

void BM_StarsAngles(benchmark::State& state) {
  const auto mesh = grid(int(state.range(0)));
  const pdm::WeightedTriangulation<> ref(mesh, weights(mesh, 0.1));
  const auto stars = pm::edge_stars(ref);
  const auto theta = pm::vertex_angle_sums(mesh);
  const auto start = jittered(mesh.lengths(), 0.02, 3);
  pm::StarsAnglesResult r;
  for (auto _ : state) r = pm::solve_stars_angles(mesh, stars, theta, start);
  report(state, r.solve, "LM_");
  state.counters["l_err"] = length_error(r.metric.lengths, mesh.lengths());
  state.counters["vertices"] = double(mesh.num_vertices());
}

BENCHMARK(BM_AnglesAreas)->Arg(100)->Arg(316)->Arg(1000)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_Inversive)->Arg(100)->Arg(316)->Arg(1000)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_StarsAngles)->Arg(100)->Arg(316)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
