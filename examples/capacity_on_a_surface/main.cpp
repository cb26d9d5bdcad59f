// Capacity-constrained weights on a surface (thesis Ch. 5, Theorem 6.4.4):
// a WeightedTriangulation of a mesh is a Complex like a power diagram, so the
// same generic calls serve it. Here:
//   1. read a triangle mesh (OFF, OBJ or PLY; CGAL's data set has many) and
//      make it intrinsically Delaunay, so that its circumcentric cells are positive;
//   2. prescribe vertex areas V̄_i: those of known weights w* (a valid weighted metric);
//   3. pdm::solve_capacities finds weights with V_i(w) = V̄_i from zero (Newton on 2.22,
//      Hessian ½Δ), the call that also solves a power diagram's capacities;
//   4. the DEC Laplacian of the result (surface/dec.hpp, 5.9) equals the
//      generic laplacian(c) of operators/operators.hpp (2.17), entry by entry.
// Usage: capacity_on_a_surface MESH    (exit status 0 when every check holds)
#include <pdm/io/mesh_io.hpp>
#include <pdm/operators/operators.hpp>
#include <pdm/solvers/capacity.hpp>
#include <pdm/surface/dec.hpp>
#include <pdm/surface/delaunay.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <vector>

int main(int argc, char** argv) try {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s MESH.off|.obj|.ply\n", argv[0]);
    return 2;
  }
  pdm::WeightedTriangulation<> wt(pdm::read_surface_mesh(argv[1]));
  pdm::make_weighted_delaunay(wt);  // intrinsic flips: positive circumcentric cells
  const pdm::Index n = wt.size();

  // Targets: the vertex areas of known weights w* with |w*_i - w*_j| <= l_min²/4,
  // a valid weighted metric (6.2); the solve starts from zero weights.
  double l_min = std::numeric_limits<double>::infinity();
  for (pdm::Index e = 0; e < wt.mesh().num_edges(); ++e) l_min = std::min(l_min, wt.edge_length(e));
  std::vector<double> w_true(n);
  for (pdm::Index i = 0; i < n; ++i) w_true[i] = 0.125 * l_min * l_min * (1 + std::sin(7.0 * double(i)));
  wt.set_weights(w_true);
  wt.update();
  const std::vector<double> target(wt.volumes().begin(), wt.volumes().end());
  wt.set_weights(std::vector<double>(n, 0.0));
  wt.update();

  pdm::CapacityOptions options;
  options.tolerance = 1e-10;  // max_i |V_i - V̄_i| / mean(V̄)
  const pdm::CapacityResult result = pdm::solve_capacities(wt, std::span<const double>(target), pdm::Uniform{}, options);
  double worst = 0;
  for (pdm::Index i = 0; i < n; ++i) worst = std::max(worst, std::abs(wt.volume(i) - target[i]) / target[i]);
  double shift = 0, weight_error = 0;  // weights are determined up to a constant
  for (pdm::Index i = 0; i < n; ++i) shift += (wt.weight(i) - w_true[i]) / double(n);
  for (pdm::Index i = 0; i < n; ++i) weight_error = std::max(weight_error, std::abs(wt.weight(i) - shift - w_true[i]));
  std::printf("%s: %lld vertices, %lld faces; solve_capacities: %s in %d Newton steps, max |V_i - V̄_i|/V̄_i = %.2e\n",
              argv[1], (long long)n, (long long)wt.mesh().num_faces(), result.converged ? "converged" : "FAILED",
              result.iterations, worst);
  std::printf("weights recovered up to a constant: max error %.2e (l_min² = %.2e)\n", weight_error, l_min * l_min);

  // The DEC Laplacian d0^T ⋆1 d0 against the generic one built from the facets.
  const pdm::SparseMatrix<double> dec = pdm::dec::laplacian(wt), generic = pdm::laplacian(wt);
  const double difference = (dec - generic).norm(), size = generic.norm();
  std::printf("DEC Laplacian vs generic laplacian(c): |difference| = %.2e of |L| = %.3e\n", difference, size);

  const bool ok = result.converged && worst <= 1e-9 && weight_error <= 1e-6 * l_min * l_min && difference <= 1e-12 * size;
  std::printf(ok ? "checks hold\n" : "a check FAILED\n");
  return ok ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "capacity_on_a_surface: %s\n", e.what());
  return 1;
}
