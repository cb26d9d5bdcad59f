// Well-centered meshes (thesis 6.5.1, S_b) and incircle packing (6.5.2, S_i)
// on CGAL's data meshes (Debian libcgal-demo, extracted next to the binary):
// the time of one optimization with the default options (well-centered:
// Delaunay flips first; L-BFGS memory 5,
// at most 200 iterations, function tolerance 1e-10), its iterations and
// Poisson solves, and the quality numbers as counters:
//   inside_before / inside_after   share of dual vertices inside their triangle
//                                  (circumcentric input / optimized)
//   min_angle_before / _after      smallest angle, degrees
//   max_vertex_distance, max/mean_centroid_distance   to the input surface,
//                                  over its bounding-box diagonal
//   residual_before / _after       max tangency residual (incircle)
//
//   ./bench_meshing --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "pdm/io/mesh_io.hpp"
#include "pdm/meshing/dual_mesh.hpp"
#include "pdm/meshing/quality.hpp"

namespace {

namespace fs = std::filesystem;
namespace mesh = pdm::meshing;

const char* const kMeshes[] = {"sphere.off", "eight.off", "mesh_with_border.off", "hand.off"};

std::string cgal_mesh(const std::string& name) {
  const fs::path dir = fs::read_symlink("/proc/self/exe").parent_path() / "cgal-data";
  if (!fs::exists(dir / "data" / "meshes")) {
    fs::create_directories(dir);
    const std::string cmd = "tar xzf /usr/share/doc/libcgal-dev/data.tar.gz -C '" + dir.string() + "' data/meshes";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("cannot extract CGAL's data set (libcgal-demo)");
  }
  return (dir / "data" / "meshes" / name).string();
}

void BM_Optimize(benchmark::State& state, mesh::DualTarget target) {
  const std::string name = kMeshes[state.range(0)];
  const auto input = pdm::read_surface_mesh(cgal_mesh(name));
  state.SetLabel(name);
  mesh::DualMeshResult r;
  for (auto _ : state)
    r = target == mesh::DualTarget::barycenter ? mesh::well_centered_mesh(input) : mesh::optimize_dual_mesh(input, target);
  const pdm::SurfaceMesh<> out(r.positions, r.faces);
  const mesh::SurfaceConstraint surface(input);
  const auto d = mesh::surface_distance(out, surface);
  state.counters["vertices"] = double(input.num_vertices());
  state.counters["iterations"] = r.iterations;
  state.counters["solves"] = r.evaluations;
  state.counters["converged"] = r.converged;
  state.counters["min_angle_before"] = mesh::smallest_angle_degrees(input);
  state.counters["min_angle_after"] = mesh::smallest_angle_degrees(out);
  state.counters["max_vertex_distance"] = d.max_vertex;
  state.counters["max_centroid_distance"] = d.max_centroid;
  state.counters["mean_centroid_distance"] = d.mean_centroid;
  if (target == mesh::DualTarget::barycenter) {
    state.counters["inside_before"] = mesh::share_of_dual_vertices_inside(pdm::WeightedTriangulation<>(input));
    state.counters["inside_after"] = mesh::share_of_dual_vertices_inside(pdm::WeightedTriangulation<>(out, r.weights));
  } else {
    state.counters["residual_before"] = mesh::max_tangency_residual(input);
    state.counters["residual_after"] = mesh::max_tangency_residual(out);
  }
}

void BM_WellCentered(benchmark::State& state) { BM_Optimize(state, mesh::DualTarget::barycenter); }
void BM_Incircle(benchmark::State& state) { BM_Optimize(state, mesh::DualTarget::incenter); }

BENCHMARK(BM_WellCentered)->DenseRange(0, 3)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_Incircle)->DenseRange(0, 3)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
