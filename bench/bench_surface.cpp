// Assembly of the DEC operators of a weighted triangulation (d0, d1, ⋆0, ⋆1,
// Δ = d0^T ⋆1 d0) against the plain cotan Laplacian a user would otherwise
// write: CGAL's Weights package (CGAL::Weights::cotangent_weight, per edge,
// from the vertex positions) assembled with Eigen triplets. A second
// baseline fills the same cotan weights into pdm's cached Laplacian pattern,
// which isolates the cost of the weights (flag decomposition, dual areas,
// facets) from the cost of the sparse assembly.
//
// Meshes: icosphere subdivided k times (20·4^k faces: 20480 ... 1310720),
// vertices radially perturbed so no two triangles are congruent.
// Single-threaded by default (PDM_BENCH_THREADS=n to change).
//
//   ./bench_surface --benchmark_min_time=1 --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Weights/cotangent_weights.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <random>

#include "pdm/surface/dec.hpp"

namespace {

using pdm::Index;
using V3 = pdm::Vec<3>;

pdm::SurfaceMesh<> icosphere(int levels) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  pdm::PointList<3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<Index, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                         {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                         {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                         {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::vector<std::vector<std::pair<Index, Index>>> mid(p.size());  // per low vertex: (high, midpoint)
    auto midpoint = [&](Index a, Index b) {
      const Index lo = std::min(a, b), hi = std::max(a, b);
      for (const auto& [h, m] : mid[lo])
        if (h == hi) return m;
      p.push_back((p[lo] + p[hi]) / 2);
      mid[lo].push_back({hi, Index(p.size()) - 1});
      return Index(p.size()) - 1;
    };
    std::vector<std::array<Index, 3>> g;
    g.reserve(4 * f.size());
    for (auto [a, b, c] : f) {
      const Index ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({c, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = std::move(g);
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  const double h = 1.0 / (1 << levels);
  for (auto& x : p) x = x.normalized() * (1 + 0.1 * h * u(rng));
  return pdm::SurfaceMesh<>(std::move(p), std::move(f));
}

struct Fixture {
  pdm::SurfaceMesh<> mesh;
  std::vector<double> weights;
  std::unique_ptr<pdm::WeightedTriangulation<>> wt;
};

Fixture& fixture(int levels) {
  static std::map<int, std::unique_ptr<Fixture>> cache;
  auto& f = cache[levels];
  if (!f) {
    f = std::make_unique<Fixture>();
    f->mesh = icosphere(levels);
    double lmin = 1e300;
    for (Index e = 0; e < f->mesh.num_edges(); ++e) lmin = std::min(lmin, f->mesh.length(e));
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-0.4 * lmin * lmin, 0.4 * lmin * lmin);  // valid dual metric (6.2)
    f->weights.resize(f->mesh.num_vertices());
    for (auto& w : f->weights) w = u(rng);
    f->wt = std::make_unique<pdm::WeightedTriangulation<>>(f->mesh, f->weights);
  }
  return *f;
}

void counters(benchmark::State& state, const pdm::SurfaceMesh<>& m) {
  state.counters["faces"] = double(m.num_faces());
  state.counters["faces/s"] = benchmark::Counter(double(m.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}

// ---- pdm ----------------------------------------------------------------------
/// The whole pipeline for new weights: measures (flag decomposition) + Δ.
void BM_WeightedLaplacian(benchmark::State& state) {
  auto& fx = fixture(int(state.range(0)));
  auto& wt = *fx.wt;
  for (auto _ : state) {
    wt.set_weights(fx.weights);
    wt.update();
    auto L = pdm::dec::laplacian(wt);
    benchmark::DoNotOptimize(L.valuePtr());
  }
  counters(state, fx.mesh);
}

/// Measures only: per-face flags, A_ij, V_i, facets (with centroids).
void BM_WeightedUpdate(benchmark::State& state) {
  auto& fx = fixture(int(state.range(0)));
  for (auto _ : state) {
    fx.wt->update();
    benchmark::DoNotOptimize(fx.wt->volumes().data());
  }
  counters(state, fx.mesh);
}

/// update + d0, d1, ⋆0, ⋆1, Δ.
void BM_AllOperators(benchmark::State& state) {
  auto& fx = fixture(int(state.range(0)));
  auto& wt = *fx.wt;
  for (auto _ : state) {
    wt.update();
    auto d0 = pdm::dec::d0(wt);
    auto d1 = pdm::dec::d1(wt);
    auto s0 = pdm::dec::star0(wt);
    auto s1 = pdm::dec::star1(wt);
    auto L = pdm::dec::laplacian(wt);
    benchmark::DoNotOptimize(d0.valuePtr());
    benchmark::DoNotOptimize(d1.valuePtr());
    benchmark::DoNotOptimize(s0.valuePtr());
    benchmark::DoNotOptimize(s1.valuePtr());
    benchmark::DoNotOptimize(L.valuePtr());
  }
  counters(state, fx.mesh);
}

template <class Op>
void assembly(benchmark::State& state, Op op) {
  auto& fx = fixture(int(state.range(0)));
  for (auto _ : state) {
    auto m = op(*fx.wt);
    benchmark::DoNotOptimize(m.valuePtr());
  }
  counters(state, fx.mesh);
}
void BM_d0(benchmark::State& s) { assembly(s, [](const auto& wt) { return pdm::dec::d0(wt); }); }
void BM_d1(benchmark::State& s) { assembly(s, [](const auto& wt) { return pdm::dec::d1(wt); }); }
void BM_star0(benchmark::State& s) { assembly(s, [](const auto& wt) { return pdm::dec::star0(wt); }); }
void BM_star1(benchmark::State& s) { assembly(s, [](const auto& wt) { return pdm::dec::star1(wt); }); }
void BM_LaplacianFill(benchmark::State& s) { assembly(s, [](const auto& wt) { return pdm::dec::laplacian(wt); }); }

// ---- baseline: CGAL Weights cotangent weights ------------------------------------
/// ½ (cot α + cot β) of every edge, with CGAL::Weights (which returns
/// 2 (cot α + cot β) for an interior edge, and 2 cot α from half_cotangent_weight).
std::vector<double> cgal_cotan_weights(const pdm::SurfaceMesh<>& m) {
  using K = CGAL::Epick;
  auto P = [&](Index v) {
    const V3& x = m.position(v);
    return K::Point_3(x[0], x[1], x[2]);
  };
  std::vector<double> s(m.num_edges());
  for (Index e = 0; e < m.num_edges(); ++e) {
    const auto& he = m.edge_halfedges(e);
    const Index q = m.tail(he[0]), r = m.head(he[0]), t = m.opposite_vertex(he[0]);
    if (he[1] >= 0) {
      const Index p = m.opposite_vertex(he[1]);
      s[e] = CGAL::Weights::cotangent_weight(P(t), P(r), P(p), P(q)) / 4;
    } else {
      s[e] = CGAL::Weights::half_cotangent_weight(CGAL::Weights::internal::cotangent_3(K(), P(q), P(t), P(r))) / 4;
    }
  }
  return s;
}

/// What a user writes: cotan weights per edge + setFromTriplets.
void BM_CotanCgalTriplets(benchmark::State& state) {
  auto& fx = fixture(int(state.range(0)));
  const auto& m = fx.mesh;
  for (auto _ : state) {
    const auto s = cgal_cotan_weights(m);
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(4 * m.num_edges());
    for (Index e = 0; e < m.num_edges(); ++e) {
      const auto [i, j] = m.edge(e);
      t.emplace_back(int(i), int(j), -s[e]);
      t.emplace_back(int(j), int(i), -s[e]);
      t.emplace_back(int(i), int(i), s[e]);
      t.emplace_back(int(j), int(j), s[e]);
    }
    Eigen::SparseMatrix<double> L(m.num_vertices(), m.num_vertices());
    L.setFromTriplets(t.begin(), t.end());
    benchmark::DoNotOptimize(L.valuePtr());
  }
  counters(state, m);
}

/// The same weights filled into pdm's cached pattern (as dec::laplacian does).
void BM_CotanCgalPattern(benchmark::State& state) {
  auto& fx = fixture(int(state.range(0)));
  const auto& m = fx.mesh;
  const auto& p = fx.wt->laplacian_pattern();
  for (auto _ : state) {
    const auto s = cgal_cotan_weights(m);
    Eigen::SparseMatrix<double> L(m.num_vertices(), m.num_vertices());
    L.resizeNonZeros(Index(p.inner.size()));
    std::copy(p.outer.begin(), p.outer.end(), L.outerIndexPtr());
    std::copy(p.inner.begin(), p.inner.end(), L.innerIndexPtr());
    double* v = L.valuePtr();
    std::fill(v, v + p.inner.size(), 0.0);
    for (Index e = 0; e < m.num_edges(); ++e) {
      const auto& ed = m.edge(e);
      v[p.edge_pos[e][0]] -= s[e];
      v[p.edge_pos[e][1]] -= s[e];
      v[p.diag_pos[ed[0]]] += s[e];
      v[p.diag_pos[ed[1]]] += s[e];
    }
    benchmark::DoNotOptimize(L.valuePtr());
  }
  counters(state, m);
}

#define PDM_SURFACE_SIZES ->Arg(5)->Arg(6)->Arg(7)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_WeightedLaplacian) PDM_SURFACE_SIZES;
BENCHMARK(BM_CotanCgalTriplets) PDM_SURFACE_SIZES;
BENCHMARK(BM_CotanCgalPattern) PDM_SURFACE_SIZES;
BENCHMARK(BM_WeightedUpdate) PDM_SURFACE_SIZES;
BENCHMARK(BM_LaplacianFill) PDM_SURFACE_SIZES;
BENCHMARK(BM_AllOperators) PDM_SURFACE_SIZES;
BENCHMARK(BM_d0) PDM_SURFACE_SIZES;
BENCHMARK(BM_d1) PDM_SURFACE_SIZES;
BENCHMARK(BM_star0) PDM_SURFACE_SIZES;
BENCHMARK(BM_star1) PDM_SURFACE_SIZES;

}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("PDM_BENCH_THREADS");
  const int threads = env ? std::max(1, std::atoi(env)) : 1;
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  benchmark::AddCustomContext("pdm_threads", std::to_string(threads));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
