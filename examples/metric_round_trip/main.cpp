// A discrete metric round trip (thesis 6.4.1, Theorems 6.4.2 and 6.4.4):
// measures in, metric out. An augmented metric (l, w) of a triangle mesh
// (one length per edge, one weight per vertex) determines the edge angle
// sums φ_ij and the dual (vertex) areas V_i; conversely φ̄ and V̄ determine
// (l, w) again, with w up to a constant:
//   1. read a mesh, make it intrinsically Delaunay, give it known weights w*
//      (|w*_i − w*_j| <= l_min²/4, a valid weighted metric, 6.2);
//   2. measure φ_ij (edge_angle_sums) and V_i (the weighted triangulation's);
//   3. solve_angles_areas from lengths jittered by ±20%: Newton on the circle
//      pattern energy P (6.3, ∇P = φ − φ̄), the scale from Σ a_ijk = Σ V̄_i
//      (6.5), then the weights from V̄ through solve_capacities (6.6);
//   4. compare with (l, w*): lengths to 1e-9 relative; weights, up to their
//      constant, to 1e-6 l_min² (|w*| <= l_min²/4; they come from V̄ through
//      the Laplacian, whose condition number grows with the mesh).
// Usage: metric_round_trip MESH    (exit status 0 when every check holds)
#include <pdm/io/mesh_io.hpp>
#include <pdm/metric/angles_areas.hpp>
#include <pdm/surface/delaunay.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <random>
#include <vector>

int main(int argc, char** argv) try {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s MESH.off|.obj|.ply\n", argv[0]);
    return 2;
  }
  pdm::WeightedTriangulation<> wt(pdm::read_surface_mesh(argv[1]));
  pdm::make_weighted_delaunay(wt);  // intrinsic flips: positive circumcentric cells
  const pdm::SurfaceMesh<>& mesh = wt.mesh();
  const pdm::Index n = wt.size(), ne = mesh.num_edges();
  double l_min = INFINITY;
  for (pdm::Index e = 0; e < ne; ++e) l_min = std::min(l_min, mesh.length(e));
  std::vector<double> w_true(n);
  for (pdm::Index i = 0; i < n; ++i) w_true[i] = 0.125 * l_min * l_min * (1 + std::sin(7.0 * double(i)));
  wt.set_weights(w_true);
  wt.update();

  // The measures of (l, w*).
  const std::vector<double> phi = pdm::metric::edge_angle_sums(mesh);
  const std::vector<double> area(wt.volumes().begin(), wt.volumes().end());
  if (*std::min_element(area.begin(), area.end()) <= 0) {
    std::fprintf(stderr, "metric_round_trip: a dual area is not positive; no round trip from these weights\n");
    return 1;
  }

  // Back from the measures, starting away from the answer.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> jitter(0.8, 1.2);
  std::vector<double> start(mesh.lengths().begin(), mesh.lengths().end());
  for (double& l : start) l *= jitter(rng);
  const pdm::metric::AnglesAreasResult r = pdm::metric::solve_angles_areas(mesh, phi, area, start);

  double length_error = 0, shift = 0, weight_error = 0;
  for (pdm::Index e = 0; e < ne; ++e)
    length_error = std::max(length_error, std::abs(r.metric.lengths[e] - mesh.length(e)) / mesh.length(e));
  for (pdm::Index i = 0; i < n; ++i) shift += (r.metric.weights[i] - w_true[i]) / double(n);
  for (pdm::Index i = 0; i < n; ++i)
    weight_error = std::max(weight_error, std::abs(r.metric.weights[i] - shift - w_true[i]));
  std::printf("%s: %lld vertices, %lld edges, %lld faces\n", argv[1], (long long)n, (long long)ne,
              (long long)mesh.num_faces());
  std::printf("lengths: %s in %d Newton steps, |∇P|/|φ̄| = %.1e, %.3f s\n", r.lengths.converged ? "converged" : "FAILED",
              r.lengths.iterations, r.lengths.relative_gradient, r.lengths.seconds);
  std::printf("weights: %s in %d Newton steps, |V - V̄|/|V̄| = %.1e, %.3f s\n", r.weights.converged ? "converged" : "FAILED",
              r.weights.iterations, r.weights.relative_gradient, r.weights.seconds);
  std::printf("max |l - l*|/l* = %.2e, max |w - w* - c| = %.2e (l_min² = %.2e)\n", length_error, weight_error,
              l_min * l_min);
  const bool ok = r.converged() && r.lengths.iterations >= 2 && length_error <= 1e-9 &&
                  weight_error <= 1e-6 * l_min * l_min;
  std::printf(ok ? "round trip holds\n" : "a check FAILED\n");
  return ok ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "metric_round_trip: %s\n", e.what());
  return 1;
}
