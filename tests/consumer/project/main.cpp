// The README's example (keep them identical): PowerDiagram<3> through find_package(pdm).
#include <pdm/pdm.hpp>

#include <iostream>
#include <random>

int main() {
  // 1000 random weighted sites in the unit cube.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  pdm::PointList<3> sites;
  std::vector<double> weights;
  for (int i = 0; i < 1000; ++i) {
    sites.push_back({u(rng), u(rng), u(rng)});
    weights.push_back(0.001 * u(rng));
  }
  const pdm::Box<3> box(pdm::Vec<3>::Zero(), pdm::Vec<3>::Ones());
  pdm::PowerDiagram<3> pd(box, sites, weights);  // cells clipped to the box

  double total = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) total += pd.volume(i);  // Σ V_i = |Ω| = 1
  const auto& f = pd.facets().front();  // A_ij, l_ij, b_ij of one dual facet
  std::cout << "total volume " << total << ", facet " << f.i << "-" << f.j << " area " << f.area
            << ", cell 0 centroid " << pd.centroid(0).transpose() << "\n";

  weights.assign(weights.size(), 0.0);  // w = 0: the Voronoi diagram
  pd.set_weights(weights);
  pd.update();
}
