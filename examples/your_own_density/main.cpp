// Your own density (thesis 3.3-3.4): a FunctionDensity made from a lambda,
// and a capacity-constrained centroidal power diagram adapting to it —
// Lloyd steps q_i <- b_i^ρ (2.23) alternating with weights that give every
// cell the same mass V_i^ρ = ∫_{V_i} ρ (2.22), as Algorithm 1 does. Cells
// come out small where ρ is large. The result is drawn as SVG.
// Usage: your_own_density [OUT.svg]    (exit status 0 when the checks hold)
#include <pdm/density/function.hpp>
#include <pdm/power/power_diagram.hpp>
#include <pdm/solvers/centroidal.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <random>
#include <vector>

int main(int argc, char** argv) try {
  const char* svg = argc > 1 ? argv[1] : "your_own_density.svg";
  const pdm::Vec<2> center(0.6, 0.4);
  // ρ: a Gaussian bump on a constant floor (any callable double(const Vec<D>&)).
  const auto density = pdm::function_density<2>(
      [&](const pdm::Vec<2>& x) { return 1.0 + 20.0 * std::exp(-30.0 * (x - center).squaredNorm()); });

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.01, 0.99);
  pdm::PointList<2> sites(500);
  for (auto& q : sites) q = pdm::Vec<2>(u(rng), u(rng));
  pdm::PowerDiagram<2> pd(pdm::Box<2>(pdm::Vec<2>::Zero(), pdm::Vec<2>::Ones()), sites);

  pdm::CentroidalOptions options;
  options.method = pdm::CentroidalMethod::lloyd;
  options.enforce_capacities = true;  // equal masses: V̄_i = ∫_Ω ρ / n
  options.capacity.tolerance = 1e-3;
  // A quadrature density's total ∫_Ω ρ, summed over the cells, changes a little
  // from one diagram to the next; accept the equal shares of whatever it measures.
  options.capacity.target_tolerance = std::numeric_limits<double>::infinity();
  const pdm::CentroidalResult result = pdm::centroidal(pd, density, options);

  // Checks: equal masses, and small cells in the bump against large ones outside.
  const auto m = pdm::measure(pd, density);
  double mean_mass = 0, worst = 0, inside = 0, outside = 0;
  int n_in = 0, n_out = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) mean_mass += m.mass[i] / double(pd.size());
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    worst = std::max(worst, std::abs(m.mass[i] - mean_mass) / mean_mass);
    const double r = (pd.site(i) - center).norm();
    if (r < 0.1) inside += pd.volume(i), ++n_in;
    if (r > 0.4) outside += pd.volume(i), ++n_out;
  }
  const double ratio = (outside / n_out) / (inside / n_in);
  std::printf("centroidal: %s after %d Lloyd steps (%d Newton steps); max mass error %.1e; "
              "mean cell area outside the bump / inside = %.1f\n",
              result.converged ? "converged" : "NOT converged", result.iterations, result.capacity.iterations, worst,
              ratio);

  std::ofstream out(svg);
  out << "<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 1 1' width='600' height='600'>\n"
         "<g fill='none' stroke='black' stroke-width='0.001'>\n";
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    out << "<polygon points='";
    for (const auto& p : pd.cell_polygon(i).first) out << p.x() << ',' << 1 - p.y() << ' ';
    out << "'/>\n";
  }
  out << "</g>\n<g fill='black'>\n";
  for (pdm::Index i = 0; i < pd.size(); ++i)
    out << "<circle cx='" << pd.site(i).x() << "' cy='" << 1 - pd.site(i).y() << "' r='0.003'/>\n";
  out << "</g>\n</svg>\n";
  std::printf("wrote %s\n", svg);

  // The bump is 21x denser at its center; equal masses make the cells there several times smaller.
  const bool ok = result.converged && worst <= 1e-3 && ratio > 3 && out.good();
  std::printf(ok ? "checks hold\n" : "a check FAILED\n");
  return ok ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "your_own_density: %s\n", e.what());
  return 1;
}
