// Power diagrams of random weighted sites in the unit box, in one binary:
//   CGAL_RT{2,3}      raw CGAL regular triangulation insertion (the floor:
//                     spatially sorted range insertion with info, as pdm does);
//   CGAL_RT3_parallel the same with CGAL's parallel insertion (Parallel_tag +
//                     lock grid), the second argument is the thread count;
//   CGAL_RT3_cells    the insertion plus one read of its result: every finite
//                     cell's four vertices and four neighbours (numbered by
//                     cell info), the least any computation of the power
//                     cells from CGAL's triangulation reads (pdm's 3D floor);
//   pdm_PowerDiagram  pdm's full clipped diagram with all measures (V_i, b_i,
//                     second moments, A_ij, b_ij, l_ij, boundary parts), built
//                     from scratch (constructor, site validation included);
//   pdm_ClippedPowerDiagram_3D  the same measures by ClippedPowerDiagram<3>,
//                     the per-cell clipping construction (no triangulation);
//   pdm_update        set_weights + update() on an existing diagram (weights
//                     halved and doubled: a rebuild);
//   pdm_reweight_2D   small weight steps (Newton) on well-spaced sites: the
//                     repair by flips against the rebuild;
//   pdm_move_2D       Lloyd-sized moves of the sites: the repair (in stages
//                     when triangles turn over) against the rebuild;
//   voro_container_poly  voro++ radical tessellation: volume, centroid, face
//                     areas and neighbours of every cell (voronoicell_neighbor).
// Sites: uniform in [0,1]^D. Weights: uniform in [0, 0.1 h^2], h = n^(-1/D)
// the mean spacing (power radii up to ~0.3 h): a realistic spread for
// sampling / capacity problems that hides very few sites (counter "hidden").
// Every benchmark includes the destruction of what it built.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_2.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_vertex_base_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "pdm/instances.hpp"  // PowerDiagram<2, 3> is compiled once, in pdm_instances
#include "pdm/power/clipped_power_diagram.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/centroidal.hpp"

#if __has_include(<voro++.hh>)
#include <voro++.hh>
#define PDM_BENCH_HAVE_VORO 1
#endif

namespace {

constexpr double kWeightSpread = 0.1;  // w_i ~ U[0, kWeightSpread * h^2]

template <int D>
struct Sites {
  pdm::PointList<D> q;
  std::vector<double> w;
};

template <int D>
const Sites<D>& sites(long n) {
  static std::map<long, Sites<D>> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Sites<D> s;
  std::mt19937_64 gen(12345 + n * D);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double h2 = std::pow(1.0 / double(n), 2.0 / D);
  s.q.resize(n);
  s.w.resize(n);
  for (auto& p : s.q)
    for (int k = 0; k < D; ++k) {
      do p[k] = u(gen);
      while (!(p[k] > 0.0 && p[k] < 1.0));  // strictly inside (a site on ∂Ω is rejected by pdm)
    }
  for (auto& x : s.w) x = kWeightSpread * h2 * u(gen);
  return cache.emplace(n, std::move(s)).first->second;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// ------------------------------------------------------------ raw CGAL 2D
using K = CGAL::Epick;
using Vb2 = CGAL::Triangulation_vertex_base_with_info_2<pdm::Index, K, CGAL::Regular_triangulation_vertex_base_2<K>>;
using Fb2 = CGAL::Regular_triangulation_face_base_2<K>;
using RT2 = CGAL::Regular_triangulation_2<K, CGAL::Triangulation_data_structure_2<Vb2, Fb2>>;

void CGAL_RT2(benchmark::State& state) {
  const auto& s = sites<2>(state.range(0));
  for (auto _ : state) {
    const auto t0 = Clock::now();
    {
      std::vector<std::pair<RT2::Weighted_point, pdm::Index>> wp;
      wp.reserve(s.q.size());
      for (std::size_t k = 0; k < s.q.size(); ++k)
        wp.emplace_back(RT2::Weighted_point(K::Point_2(s.q[k][0], s.q[k][1]), s.w[k]), pdm::Index(k));
      RT2 rt;
      rt.insert(wp.begin(), wp.end());
      benchmark::DoNotOptimize(rt.number_of_vertices());
    }
    state.SetIterationTime(seconds_since(t0));
  }
  state.counters["sites/s"] = benchmark::Counter(double(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
}

// ------------------------------------------------------------ raw CGAL 3D
using Vb3 = CGAL::Triangulation_vertex_base_with_info_3<pdm::Index, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
using Cb3 = CGAL::Regular_triangulation_cell_base_3<K>;
using RT3 = CGAL::Regular_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb3, Cb3, CGAL::Sequential_tag>>;
using RT3p = CGAL::Regular_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb3, Cb3, CGAL::Parallel_tag>>;

template <class RT>
std::vector<std::pair<typename RT::Weighted_point, pdm::Index>> weighted_points_3(const Sites<3>& s) {
  std::vector<std::pair<typename RT::Weighted_point, pdm::Index>> wp;
  wp.reserve(s.q.size());
  for (std::size_t k = 0; k < s.q.size(); ++k)
    wp.emplace_back(typename RT::Weighted_point(K::Point_3(s.q[k][0], s.q[k][1], s.q[k][2]), s.w[k]), pdm::Index(k));
  return wp;
}

void CGAL_RT3(benchmark::State& state) {
  const auto& s = sites<3>(state.range(0));
  for (auto _ : state) {
    const auto t0 = Clock::now();
    {
      auto wp = weighted_points_3<RT3>(s);
      RT3 rt;
      rt.insert(wp.begin(), wp.end());
      benchmark::DoNotOptimize(rt.number_of_vertices());
    }
    state.SetIterationTime(seconds_since(t0));
  }
  state.counters["sites/s"] = benchmark::Counter(double(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
}

void CGAL_RT3_parallel(benchmark::State& state) {
  const auto& s = sites<3>(state.range(0));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(1)));
  for (auto _ : state) {
    const auto t0 = Clock::now();
    {
      auto wp = weighted_points_3<RT3p>(s);
      RT3p::Lock_data_structure lock(CGAL::Bbox_3(0, 0, 0, 1, 1, 1), 50);
      RT3p rt(&lock);
      rt.insert(wp.begin(), wp.end());
      benchmark::DoNotOptimize(rt.number_of_vertices());
    }
    state.SetIterationTime(seconds_since(t0));
  }
  state.counters["sites/s"] = benchmark::Counter(double(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
}

using Cb3i = CGAL::Triangulation_cell_base_with_info_3<pdm::Index, K, CGAL::Regular_triangulation_cell_base_3<K>>;
using RT3i = CGAL::Regular_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb3, Cb3i, CGAL::Sequential_tag>>;

void CGAL_RT3_cells(benchmark::State& state) {
  const auto& s = sites<3>(state.range(0));
  std::size_t cell_count = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    {
      auto wp = weighted_points_3<RT3i>(s);
      RT3i rt;
      rt.insert(wp.begin(), wp.end());
      pdm::Index next = 0;
      for (auto c : rt.all_cell_handles()) c->info() = rt.is_infinite(c) ? -1 : next++;
      std::vector<std::array<pdm::Index, 4>> cells, adjacent;
      cells.reserve(std::size_t(next));
      adjacent.reserve(std::size_t(next));
      for (auto c : rt.finite_cell_handles()) {
        cells.push_back({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()});
        adjacent.push_back({c->neighbor(0)->info(), c->neighbor(1)->info(), c->neighbor(2)->info(),
                            c->neighbor(3)->info()});
      }
      cell_count = cells.size();
      benchmark::DoNotOptimize(cells.data());
      benchmark::DoNotOptimize(adjacent.data());
    }
    state.SetIterationTime(seconds_since(t0));
  }
  state.counters["cells"] = double(cell_count);
  state.counters["sites/s"] = benchmark::Counter(double(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
}

// ------------------------------------------------------------ pdm
template <int D>
void set_counters(benchmark::State& state, const pdm::PowerDiagram<D>& pd) {
  long hidden = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) hidden += pd.is_hidden(i);
  state.counters["hidden"] = double(hidden);
  state.counters["facets"] = double(pd.facets().size());
  state.counters["sites/s"] = benchmark::Counter(double(pd.size()), benchmark::Counter::kIsIterationInvariantRate);
}

template <int D>
void check_total_volume(const pdm::PowerDiagram<D>& pd) {
  double v = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) v += pd.volume(i);
  if (std::abs(v - 1.0) > 1e-9) {
    std::fprintf(stderr, "bench_power: pdm total volume %.17g != 1\n", v);
    std::abort();
  }
}

template <int D>
void pdm_PowerDiagram(benchmark::State& state) {
  const auto& s = sites<D>(state.range(0));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(1)));
  for (auto _ : state) {
    const auto t0 = Clock::now();
    {
      pdm::PowerDiagram<D> pd(pdm::Box<D>(), s.q, s.w);
      benchmark::DoNotOptimize(pd.facets().data());
    }
    state.SetIterationTime(seconds_since(t0));
  }
  pdm::PowerDiagram<D> pd(pdm::Box<D>(), s.q, s.w);
  check_total_volume(pd);
  set_counters(state, pd);
}

void pdm_ClippedPowerDiagram_3D(benchmark::State& state) {
  const auto& s = sites<3>(state.range(0));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(1)));
  for (auto _ : state) {
    const auto t0 = Clock::now();
    {
      pdm::ClippedPowerDiagram<3> pd(pdm::Box<3>(), s.q, s.w);
      benchmark::DoNotOptimize(pd.facets().data());
    }
    state.SetIterationTime(seconds_since(t0));
  }
  pdm::ClippedPowerDiagram<3> pd(pdm::Box<3>(), s.q, s.w);
  double v = 0;
  long hidden = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) v += pd.volume(i), hidden += pd.is_hidden(i);
  if (std::abs(v - 1.0) > 1e-9) {
    std::fprintf(stderr, "bench_power: clipped total volume %.17g != 1\n", v);
    std::abort();
  }
  state.counters["hidden"] = double(hidden);
  state.counters["facets"] = double(pd.facets().size());
  state.counters["sites/s"] = benchmark::Counter(double(pd.size()), benchmark::Counter::kIsIterationInvariantRate);
}

template <int D>
void pdm_update(benchmark::State& state) {
  const auto& s = sites<D>(state.range(0));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(1)));
  pdm::PowerDiagram<D> pd(pdm::Box<D>(), s.q, s.w);
  std::vector<double> w = s.w;
  int flip = 0;
  for (auto _ : state) {
    // alternate between two weight vectors so every update changes the diagram
    for (auto& x : w) x *= (flip ? 2.0 : 0.5);
    flip ^= 1;
    const auto t0 = Clock::now();
    pd.set_weights(w);
    pd.update();
    state.SetIterationTime(seconds_since(t0));
  }
  check_total_volume(pd);
  set_counters(state, pd);
}

/// Newton-like weight steps in 2D: well-spaced sites (a jittered grid, as in
/// sampling and capacity problems) whose weights move by ~1e-2 h^2 per update.
/// `repair` 1: set_weights + update (the flips of repair_triangulation);
/// 0: the same diagram rebuilt (set_sites first). Counter "repaired": the
/// fraction of updates that were repairs.
void pdm_reweight_2D(benchmark::State& state) {
  const long side = std::lround(std::sqrt(double(state.range(0))));
  const bool repair = state.range(1) != 0;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(2)));
  std::mt19937_64 gen(777);
  std::uniform_real_distribution<double> u(0.25, 0.75);
  pdm::PointList<2> q;
  const double h = 1.0 / double(side);
  for (long a = 0; a < side; ++a)
    for (long b = 0; b < side; ++b) q.push_back(pdm::Vec<2>((double(a) + u(gen)) * h, (double(b) + u(gen)) * h));
  const pdm::Index n = pdm::Index(q.size());
  std::uniform_real_distribution<double> step(-1e-2 * h * h, 1e-2 * h * h);
  std::vector<double> w(q.size(), 0.0), dw(q.size());
  for (auto& x : dw) x = step(gen);
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q, w);
  int sign = 1;
  for (auto _ : state) {
    for (std::size_t i = 0; i < w.size(); ++i) w[i] += sign * dw[i];  // alternate: every update changes
    sign = -sign;
    const auto t0 = Clock::now();
    if (!repair) pd.set_sites(q);
    pd.set_weights(w);
    pd.update();
    state.SetIterationTime(seconds_since(t0));
  }
  check_total_volume(pd);
  state.counters["repaired"] = double(pd.repaired_updates()) / double(state.iterations());
  state.counters["sites/s"] = benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate);
}

/// Lloyd-sized moves in 2D: the sites alternate between two consecutive
/// Lloyd iterates of random sites (the third and fourth), so every update
/// moves each site by a fraction of the spacing and turns some triangles over.
/// `repair` 1: set_sites + update (repair_triangulation, in stages when
/// triangles turn over); 0: the diagram of the same sites built from scratch.
/// Counters "repaired" and "staged": the fractions of updates repaired, and
/// repaired in stages.
void pdm_move_2D(benchmark::State& state) {
  const bool repair = state.range(1) != 0;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(2)));
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), sites<2>(state.range(0)).q);
  for (int k = 0; k < 3; ++k) pdm::lloyd_step(pd);
  const pdm::PointList<2> a(pd.sites().begin(), pd.sites().end());
  pdm::lloyd_step(pd);
  const pdm::PointList<2> b(pd.sites().begin(), pd.sites().end());
  const std::size_t repaired0 = pd.repaired_updates(), staged0 = pd.staged_repairs();
  bool to_a = true;
  for (auto _ : state) {
    const pdm::PointList<2>& target = to_a ? a : b;
    to_a = !to_a;
    const auto t0 = Clock::now();
    if (repair) {
      pd.set_sites(target);
      pd.update();
    } else {
      const pdm::PowerDiagram<2> fresh(pdm::Box<2>(), target);
      benchmark::DoNotOptimize(fresh.volume(0));
    }
    state.SetIterationTime(seconds_since(t0));
  }
  if (repair) check_total_volume(pd);
  state.counters["repaired"] = double(pd.repaired_updates() - repaired0) / double(state.iterations());
  state.counters["staged"] = double(pd.staged_repairs() - staged0) / double(state.iterations());
}

#ifdef PDM_BENCH_HAVE_VORO
// ------------------------------------------------------------ voro++
struct VoroTotals {
  double volume = 0, moment[3] = {0, 0, 0}, face_area = 0;
  long cells = 0;
};

VoroTotals voro_cells(const Sites<3>& s, std::vector<double>* volumes = nullptr) {
  const int n = int(s.q.size());
  // About 5 particles per block (voro++'s recommendation is a few per block).
  const int blocks = std::max(1, int(std::round(std::cbrt(n / 5.0))));
  voro::container_poly con(0, 1, 0, 1, 0, 1, blocks, blocks, blocks, false, false, false, 8);
  for (int i = 0; i < n; ++i) con.put(i, s.q[i][0], s.q[i][1], s.q[i][2], std::sqrt(s.w[i]));  // w = r^2
  voro::voronoicell_neighbor c;
  voro::c_loop_all cl(con);
  std::vector<double> areas;
  std::vector<int> neighbours;
  VoroTotals t;
  if (volumes) volumes->assign(n, 0.0);
  if (cl.start()) do {
      if (!con.compute_cell(c, cl)) continue;
      double x, y, z, cx, cy, cz;
      cl.pos(x, y, z);
      const double v = c.volume();
      c.centroid(cx, cy, cz);  // relative to the particle
      c.face_areas(areas);
      c.neighbors(neighbours);
      t.volume += v;
      t.moment[0] += v * (x + cx);
      t.moment[1] += v * (y + cy);
      t.moment[2] += v * (z + cz);
      for (double a : areas) t.face_area += a;
      ++t.cells;
      if (volumes) (*volumes)[cl.pid()] = v;
    } while (cl.inc());
  return t;
}

// Guard (not a test): pdm and voro++ compute the same diagram.
void check_against_voro(long n) {
  static std::map<long, bool> done;
  if (done[n]) return;
  done[n] = true;
  const auto& s = sites<3>(n);
  std::vector<double> vv;
  const VoroTotals t = voro_cells(s, &vv);
  pdm::PowerDiagram<3> pd(pdm::Box<3>(), s.q, s.w);
  const pdm::ClippedPowerDiagram<3> clipped(pdm::Box<3>(), s.q, s.w);
  double total = 0, worst = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    total += pd.volume(i);
    worst = std::max({worst, std::abs(pd.volume(i) - vv[i]), std::abs(clipped.volume(i) - vv[i])});
  }
  if (std::abs(total - t.volume) > 1e-9 || std::abs(t.volume - 1.0) > 1e-9 || worst > 1e-9 / double(n) * 1e3) {
    std::fprintf(stderr, "bench_power: pdm (total %.17g) and voro++ (total %.17g) disagree, worst cell %.3g\n", total,
                 t.volume, worst);
    std::abort();
  }
}

void voro_container_poly(benchmark::State& state) {
  const long n = state.range(0);
  check_against_voro(n);
  const auto& s = sites<3>(n);
  VoroTotals t;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    t = voro_cells(s);
    benchmark::DoNotOptimize(t.volume);
    state.SetIterationTime(seconds_since(t0));
  }
  state.counters["hidden"] = double(n - t.cells);
  state.counters["sites/s"] = benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate);
}
#endif

// Few iterations at 10^6 (seconds each); Google Benchmark picks the rest.
void sizes(benchmark::internal::Benchmark* b, bool threads) {
  for (long n : {10000L, 100000L, 1000000L})
    for (long t : {1L, 2L}) {
      if (!threads && t == 2) continue;
      threads ? b->Args({n, t}) : b->Arg(n);
    }
  b->Unit(benchmark::kMillisecond)->UseManualTime();
}
void one(benchmark::internal::Benchmark* b) { sizes(b, false); }
void two(benchmark::internal::Benchmark* b) { sizes(b, true); }

}  // namespace

BENCHMARK(CGAL_RT2)->Apply(one);
BENCHMARK(pdm_PowerDiagram<2>)->Apply(two);
BENCHMARK(CGAL_RT3)->Apply(one);
BENCHMARK(CGAL_RT3_cells)->Apply(one);
BENCHMARK(CGAL_RT3_parallel)->Args({100000, 2})->Args({1000000, 2})->Unit(benchmark::kMillisecond)->UseManualTime();
BENCHMARK(pdm_PowerDiagram<3>)->Apply(two);
BENCHMARK(pdm_ClippedPowerDiagram_3D)->Apply(two);
#ifdef PDM_BENCH_HAVE_VORO
BENCHMARK(voro_container_poly)->Apply(one);
#endif
BENCHMARK(pdm_update<2>)->Args({100000, 1})->Args({100000, 2})->Unit(benchmark::kMillisecond)->UseManualTime();
BENCHMARK(pdm_reweight_2D)
    ->ArgsProduct({{10000, 100000, 1000000}, {0, 1}, {1}})
    ->Args({1000000, 1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime();
BENCHMARK(pdm_move_2D)
    ->ArgsProduct({{100000, 1000000}, {0, 1}, {2}})
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime();
BENCHMARK(pdm_update<3>)->Args({100000, 1})->Args({100000, 2})->Unit(benchmark::kMillisecond)->UseManualTime();

BENCHMARK_MAIN();
