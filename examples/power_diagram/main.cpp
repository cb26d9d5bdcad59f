// Power diagrams of random weighted sites clipped to a convex polytope, in the
// dimension chosen at compile time (thesis Ch. 2): every measure of a few
// cells, then the identities every power diagram satisfies:
//   Σ_i V_i = |Ω|                                   (2.7: the cells tile Ω)
//   Σ_i V_i b_i = |Ω| b_Ω                           (the moments add up too)
//   Σ_j A_ij (q_j − q_i)/l_ij + ∫_{V_i ∩ ∂Ω} n = 0  (divergence theorem, 2.12)
// The program exits non-zero if one of them fails.
//
// Build: see CMakeLists.txt next to this file (find_package(pdm)).
#include <pdm/domain/convex_polytope.hpp>
#include <pdm/power/power_diagram.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

// The cross-polytope |x_1| + ... + |x_D| <= 1 (a square in 2D, an octahedron in 3D).
template <int D>
pdm::ConvexPolytope<D> cross_polytope() {
  std::vector<pdm::HalfSpace<D>> planes;
  for (int signs = 0; signs < (1 << D); ++signs) {
    pdm::Vec<D> normal;
    for (int k = 0; k < D; ++k) normal[k] = (signs >> k & 1) ? -1.0 : 1.0;
    planes.push_back({normal, 1.0});  // n·x <= 1
  }
  return pdm::ConvexPolytope<D>(planes);
}

template <int D>
bool run(int n) {
  const auto domain = cross_polytope<D>();
  std::mt19937 rng(D);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  pdm::PointList<D> sites;
  std::vector<double> weights;
  const double spacing2 = domain.volume() / n;  // squared mean spacing, roughly
  while (int(sites.size()) < n) {  // uniform in Ω by rejection
    pdm::Vec<D> x;
    for (int k = 0; k < D; ++k) x[k] = u(rng);
    if (x.template lpNorm<1>() < 0.999) sites.push_back(x), weights.push_back(0.2 * spacing2 * std::abs(u(rng)));
  }
  pdm::PowerDiagram<D> pd(domain, sites, weights);

  std::printf("PowerDiagram<%d>: %d sites in the cross-polytope (|Ω| = %.6f), %zu facets\n", D, n,
              domain.volume(), pd.facets().size());
  for (pdm::Index i = 0; i < 3; ++i)
    std::printf("  cell %lld: V = %.6f, b = (%.4f, %.4f%s), ∫|x-q|² = %.3e, boundary %.4f%s\n", (long long)i,
                pd.volume(i), pd.centroid(i)[0], pd.centroid(i)[1], D > 2 ? ", ..." : "", pd.second_moment(i),
                pd.boundary_area(i), pd.is_hidden(i) ? " (hidden)" : "");

  // The identities, with the facets summed into both of their cells.
  double total = 0;
  pdm::Vec<D> moment = pdm::Vec<D>::Zero();
  std::vector<pdm::Vec<D>> flux(n, pdm::Vec<D>::Zero());
  for (pdm::Index i = 0; i < n; ++i) {
    total += pd.volume(i);
    if (!pd.is_hidden(i)) moment += pd.volume(i) * pd.centroid(i);  // a hidden cell has no centroid
    flux[i] = pd.boundary_normal_integral(i);
  }
  for (const auto& f : pd.facets()) {
    const pdm::Vec<D> normal = (pd.site(f.j) + f.shift - pd.site(f.i)) / f.length;
    flux[f.i] += f.area * normal;
    flux[f.j] -= f.area * normal;
  }
  double worst_flux = 0;
  for (const auto& v : flux) worst_flux = std::max(worst_flux, v.norm());
  const double volume_error = std::abs(total - domain.volume());
  const double moment_error = moment.norm();  // b_Ω = 0 by symmetry
  std::printf("  |Σ V_i - |Ω|| = %.2e, |Σ V_i b_i| = %.2e, max_i |Σ_j A_ij n_ij + ∂ term| = %.2e\n",
              volume_error, moment_error, worst_flux);
  return volume_error < 1e-12 && moment_error < 1e-12 && worst_flux < 1e-12;
}

int main() {
  const bool ok = run<2>(1000) && run<3>(1000);
  std::printf(ok ? "identities hold\n" : "an identity FAILED\n");
  return ok ? 0 : 1;
}
